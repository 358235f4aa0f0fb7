"""Natural frequencies: the zeros of det A(s) (Kulla, "Natural Frequencies and Stability").

The reduced characteristic function is

    D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f)

with A_act the active block (6 dofs free, 3 fixed), the structural double
zero at s = 0 removed (Omega3~ and c3 have zero columns at s = 0: a change of
spin rate and an axial drift are neighbouring steady states) and, for free
translation (f = 1), the uniform inertial drift of the whole craft, which is
an exact root at s = +/- jW in the body frame. The poles of det A are the
rods' decoupled frequencies (:func:`decoupled_frequencies`).

Algorithm:

1. Undamped system (every retardation time 0): D(j omega) is real up to a
   constant phase; multiplied by prod (omega_p^2 - omega^2) over the poles in
   the band it is continuous, so its sign changes on a grid (refined
   geometrically around every pole) bracket the roots, which the Illinois
   method refines. A cell where the function keeps its sign but has an
   extremum on the side of zero (derivative signs at the cell's ends) holds
   two close roots or a double one: the extremum is located and the cell
   split there. Roots at a pole (rod modes that do not couple to the hub,
   whose zeros cancel poles of repeated rods) are not reported as roots.
   Real roots s > 0 (divergence of non-symmetric craft) are bracketed the
   same way on the real axis. The grids are evaluated once for all
   decoupled blocks, and all brackets are refined together.
2. Damped system: every undamped root is continued in the damping scale
   0 -> 1 by secant iterations on D in the complex plane (a secant step
   approximates Newton's on log D, which is repelled by poles).
3. The nutation mode (DERIVATION.md, "The nutation mode on both sides of the
   limit"; the rule in :mod:`spinstab.nutation`): below the limit the root
   continued from the rigid-body nutation of the rigid composite as the rods'
   elastic parts are switched on (scale 0 -> 1, poles fixed; steps that jump
   or land on a mode without transverse hub rotation are refused and
   halved); beyond it (K not positive definite) the hub mode that grows
   (damped) or would grow under a small damping on every rod (undamped), the
   one nearest the quasi-static estimate. Growing modes of supercritical
   axial rods are named in ``FrequencyResult.growing_rod_modes``.

Along a parameter (:func:`campbell`, :func:`track_roots`) the roots are
continued from one value to the next (Newton starts from extrapolated slopes,
the decoupled frequencies followed, poles a root comes close to probed and
factored out, the nutation pair followed through the origin at a stability
limit), with periodic full solves merged in.

Known limitation: two roots closer than one scan cell whose extremum is not
on the side of zero at the cell's ends (e.g. a pair 1e-4 apart next to a
pole of several equal rods) can still be missed by a single full solve; the
continuation along a parameter keeps such a pair once it has been found.
"""

from __future__ import annotations

from collections import Counter

from dataclasses import dataclass, field, replace

import numpy as np

from .. import nutation as _nut
from ..errors import ConfigError, NumericalError
from ..results import Root
from ..system import RADIAL
from .axial import cantilever_eigenvalues, damped_axial_poles
from .model import ImpedanceModel, stability


@dataclass
class NutationMode:
    """The nutation mode: frequency (rad/s, body frame, >= 0), growth rate (1/s), direction."""

    frequency: float
    growth_rate: float
    #: "prograde" (with the spin), "retrograde", "divergent" (real root), or "neutral"
    #: (zero frequency: a rigid craft with K = 0, e.g. a bare hub with I1 = I2 = I3)
    direction: str
    #: another root could carry the name as well (a veering with a rod mode)
    ambiguous: bool = False
    #: the roots it is ambiguous with, as [Re s, Im s] (the chosen one first); empty if unambiguous
    candidates: list = field(default_factory=list)
    #: False where the nutation lies above the band asked for (it is then not among the roots)
    in_band: bool = True

    def to_dict(self) -> dict:
        d = {"frequency": self.frequency, "growth_rate": self.growth_rate, "direction": self.direction,
             "ambiguous": bool(self.ambiguous)}
        if not self.in_band:
            d["in_band"] = False
        if self.ambiguous:
            d["candidates"] = [[float(c[0]), float(c[1])] for c in self.candidates]
        return d


@dataclass
class FrequencyResult:
    """Natural frequencies in a band, the nutation mode and the decoupled rod frequencies."""

    roots: list
    nutation: NutationMode
    decoupled: list
    max_frequency: float
    method: str = "impedance"
    #: growing roots that are not the nutation (rod modes of supercritical axial rods):
    #: dicts {"s": [Re, Im], "rods": [rod indices]}
    growing_rod_modes: list = field(default_factory=list)
    certificate: dict | None = None  # completeness certificate (certify.py), set by a full solve

    def to_dict(self) -> dict:
        d = {"method": self.method, "roots": [r.to_dict() for r in self.roots],
             "nutation": self.nutation.to_dict(), "decoupled": self.decoupled,
             "max_frequency": self.max_frequency}
        if self.growing_rod_modes:
            d["growing_rod_modes"] = self.growing_rod_modes
        if self.certificate is not None:
            d["certificate"] = self.certificate
        return d


# -- decoupled frequencies ------------------------------------------------------------

def decoupled_frequencies(system, count: int = 3, model: ImpedanceModel | None = None) -> list:
    """The poles of det A: each rod's frequencies when clamped to a hub spinning about a fixed axis.

    Radial rods: rotating-cantilever frequencies in the meridian (flapwise)
    and equatorial (in-plane) planes. Axial rods: pairs |omega_n - W|,
    omega_n + W with omega_n the non-rotating bending frequencies (tip mass
    included). Undamped, rad/s, body frame.

    Returns
    -------
    list of dict
        ``{"rod": i, "plane": "meridian" | "equatorial" | "axial", "frequencies": [...]}``
    """
    W = system.spin_rate
    out = []
    model = model or ImpedanceModel(system, damping_scale=0.0)
    for kind, fr, solver, _, _ in model.rods:
        if kind == RADIAL:
            for plane in ("meridian", "equatorial"):
                out.append({"rod": fr.index, "plane": plane,
                            "frequencies": sorted((W * solver.decoupled(plane, count)).tolist())})
        else:
            out.append({"rod": fr.index, "plane": "axial", "frequencies": _axial_decoupled(fr, W, count)})
    return out


def _axial_bending_frequencies(fr, count):
    """omega_n (rad/s), n = 1..count: the axial rod's non-rotating bending frequencies, tip mass included."""
    rod = fr.rod
    return cantilever_eigenvalues(fr.tip_mass_ratio, count) ** 2 * np.sqrt(
        rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))


def _damped_axial_pole(fr, W, damping, near):
    """The damped decoupled root (rad/s, Im >= 0) of an axial rod nearest ``near`` (closed form)."""
    cands = np.array([complex(c.real, abs(c.imag)) for w in _axial_bending_frequencies(fr, 3)
                      for c in damped_axial_poles(w, W, damping)])
    return cands[np.argmin(np.abs(cands - near))]


def _axial_decoupled(fr, W, count):
    """|omega_n - W|, omega_n + W (rad/s, ascending) of an axial rod, n = 1..count."""
    wn = _axial_bending_frequencies(fr, count)
    return sorted(np.concatenate([np.abs(wn - W), wn + W]).tolist())


# -- characteristic function ------------------------------------------------------------

class CharacteristicFunction:
    """D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f), vectorised over s.

    With ``block`` (indices into the six dofs, a block of A that decouples
    from the rest, see :func:`decoupled_blocks`) the determinant of that block
    only, with the structural factors that belong to it: 1/s for each of
    Omega3~ and c3 it contains, 1/(s^2 + W^2) if it contains c1 (free
    translation).
    """

    def __init__(self, model: ImpedanceModel, elastic_scale: float = 1.0, block=None):
        self.model = model
        self.elastic_scale = elastic_scale
        self.W = model.W
        self.free = model.system.translation == "free"
        dofs = list(model.dofs)
        self.block = tuple(dofs if block is None else block)
        self._pos = [dofs.index(d) for d in self.block]
        self.n = len(self.block)
        self.divided = [i for i, d in enumerate(self.block) if d in (2, 5)]
        self.drift = self.free and 3 in self.block
        # characteristic scale so that D is O(1)-ish: products of inertia-like entries
        J = model.system.mass_properties.inertia
        M = model.system.mass_properties.mass
        self._scale = float(np.prod([np.trace(J) / 3 * self.W if d < 3 else M * self.W for d in self.block]))

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        return self.from_matrix(s, self.model.active(s, self.elastic_scale))

    def from_matrix(self, s, A):
        """D at s from the active matrix A(s) (shape np.shape(s) + (n, n)) evaluated by the caller."""
        idx = np.array(self._pos)
        A = A[..., idx[:, None], idx[None, :]]
        # divide the Omega3~ and c3 columns by s (exact structural zeros at s = 0)
        for c in self.divided:
            A[..., :, c] /= np.where(s == 0, 1e-300, s)[..., None]
        d = np.linalg.det(A) / self._scale * self.W ** len(self.divided)
        if self.drift:
            d = d / ((s * s + self.W ** 2) / self.W ** 2)
        return d


class _BlockDeterminants:
    """D of every decoupled block of one model from a single evaluation of A per call.

    ``f(s, which)``: s (1-d) and, per point, the index of its block in
    ``blocks``; the root finders iterate on roots of all blocks together.
    """

    def __init__(self, model, blocks, elastic_scale: float = 1.0):
        self.model, self.scale = model, elastic_scale
        self.D = [CharacteristicFunction(model, elastic_scale, b) for b in blocks]

    def __call__(self, s, which):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        which = np.broadcast_to(np.asarray(which), s.shape)
        A = self.model.active(s, self.scale)
        out = np.empty(s.shape, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            for b in np.unique(which):
                sel = which == b
                out[sel] = self.D[b].from_matrix(s[sel], A[sel])
        return out


def decoupled_blocks(model: ImpedanceModel) -> list:
    """Blocks of the active dofs that A(s) never couples (Kulla's decoupling statements).

    Connected components of the pattern of A at a generic complex s (entries
    below 1e-12 of the largest count as zero): e.g. (Omega3~, c3) for two
    opposite equal radial rods. Their determinants are scanned separately, so
    that roots of decoupled subsystems that cross do not hide each other.
    """
    W = model.W
    A = np.abs(model.active(np.array([W * (0.37 + 0.91j), W * (0.11 + 2.3j)]))).max(axis=0)
    dofs = list(model.dofs)
    link = (A + A.T) > 1e-12 * A.max()
    parent = list(range(len(dofs)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(dofs)):
        for j in range(len(dofs)):
            if link[i, j]:
                parent[root(i)] = root(j)
    groups = {}
    for i, d in enumerate(dofs):
        groups.setdefault(root(i), []).append(d)
    return sorted((tuple(g) for g in groups.values()), key=lambda g: g[0])


def _phase(n_dof: int, n_divided: int) -> complex:
    # det of n x n at s = j omega is j^(n - n_divided) times real (after the 1/s columns)
    return (-1j) ** (n_dof - n_divided)


def _band_grid(poles, wmax, n=600):
    """Grid on (0, wmax], refined geometrically on both sides of every pole."""
    g = [np.linspace(wmax * 1e-4, wmax, n)]
    for p in np.unique(np.round(poles, 12)):
        if 0 < p < wmax * 1.5:
            d = p * np.concatenate([np.logspace(-12, -0.5, 16), np.logspace(-5, -1, 25)])
            g += [p - d, p + d]
    g = np.concatenate(g)
    g = g[(g > 0) & (g <= wmax)]
    return np.unique(g)


def _secant(f, s0, s1, tol=1e-14, maxit=60, slope=None, slopes=None, bound=None):
    """Complex secant iterations from (s0, s1), vectorised: arrays of starts solve together.

    ``f(s, idx)`` evaluates the function of the starts ``idx`` (indices into
    the arrays) at the points s. Returns (s, converged) (arrays, or scalars
    for scalar input). A secant step approximates Newton's step on log f,
    which moves away from poles of f. Steps are limited to half the distance
    of the start from the origin (plus |s1 - s0|), so that a bad start
    cannot send an iterate to frequencies far outside the band.

    ``slope`` (array, finite where known): an estimate of f' at the roots
    (e.g. from the previous parameter value); where given, f is evaluated at
    s1 only (s0 is not used) and the first step is Newton's with that slope. ``slopes`` (an
    array to fill): the last secant slopes taken over a step above 1e-11
    relative (round-off in f then costs ~1e-5 of the slope; for the next
    call's ``slope``). ``bound`` (rad/s, optional): an iterate with |s| above it
    is not evaluated and counts as not converged (a trial point far outside the
    band asked for would demand a rod resolution nobody needs; the caller then
    refuses the step).
    """
    scalar = np.ndim(s0) == 0
    s0 = np.atleast_1d(np.asarray(s0, dtype=complex)).copy()
    s1 = np.atleast_1d(np.asarray(s1, dtype=complex)).copy()
    everything = np.arange(s0.size)
    known = np.zeros(s0.shape, bool) if slope is None else np.isfinite(slope) & (slope != 0)
    f1 = f(s1, everything)
    f0 = np.empty_like(f1)
    if known.any():  # a virtual previous point on the line of the given slope
        s0[known] = s1[known] * (1 - 1e-6) - 1e-9
        f0[known] = f1[known] + (s0[known] - s1[known]) * slope[known]
    if not known.all():
        f0[~known] = f(s0[~known], everything[~known])
    start = s1.copy()
    done = np.zeros(s0.shape, bool)
    lost = np.zeros(s0.shape, bool)  # left the bound: given up
    virtual = known.copy()  # s0 is the virtual point (no measured slope yet)
    for _ in range(maxit):
        act = ~done & (f1 != f0) & np.isfinite(f1)
        if not act.any():
            break
        if slopes is not None:
            far = act & ~virtual & (np.abs(s1 - s0) > 1e-11 * np.abs(s1))
            slopes[far] = (f1[far] - f0[far]) / (s1[far] - s0[far])
        virtual &= ~act
        step = -f1[act] * (s1[act] - s0[act]) / (f1[act] - f0[act])
        limit = 0.5 * np.abs(start[act]) + np.abs(s1[act] - s0[act])
        big = np.abs(step) > limit
        step[big] *= limit[big] / np.abs(step[big])
        s2 = s1[act] + step
        # a step below tol is the last one: its end point is not evaluated
        conv = np.abs(step) <= tol * np.maximum(np.abs(s2), 1e-300)
        idx = everything[act]
        if bound is not None:
            out = ~conv & (np.abs(s2) > bound)
            lost[idx[out]] = True
            done[idx[out]] = True
            conv_or_out = conv | out
        else:
            conv_or_out = conv
        s0[act], f0[act] = s1[act], f1[act]
        s1[act] = s2
        if not conv_or_out.all():
            f1[idx[~conv_or_out]] = f(s2[~conv_or_out], idx[~conv_or_out])
        done[idx[conv]] = True
    # not reaching tol can be round-off in f: accepted when the last step was below 1e-9
    ok = (done | (np.abs(f1) < 1e-10) | (np.abs(s1 - s0) <= 1e-9 * np.abs(s1))) & ~lost
    if scalar:
        return s1[0], bool(ok[0])
    return s1, ok


def _plain(fun):
    """A function of s alone as an indexed function for :func:`_secant` / :func:`_illinois`."""
    return lambda s, idx: fun(s)


def _clusters(crossing, touching, rtol=1e-7):
    """Merge nearby roots: [(x, multiplicity)], crossings counted, a touching cluster at least 2."""
    items = sorted([(x, 0) for x in crossing] + [(x, 1) for x in touching])
    out = []
    for x, t in items:
        if out and abs(x - out[-1][0]) <= rtol * abs(x):
            out[-1][1].append(t)
        else:
            out.append((x, [t]))
    return [(x, max(sum(1 for t in ts if t == 0), 2 if 1 in ts else 0)) for x, ts in out]


def _illinois(g, a, b, fa, fb, xtol=1e-15, maxit=200):
    """Vectorised Illinois (modified regula falsi) refinement of brackets [a, b] of real g.

    ``g(x, idx)`` evaluates the functions of the brackets ``idx`` at x.
    """
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    done = np.zeros(a.shape, bool)
    for _ in range(maxit):
        act = ~done
        if not act.any():
            break
        c = b[act] - fb[act] * (b[act] - a[act]) / (fb[act] - fa[act])
        lo, hi = np.minimum(a[act], b[act]), np.maximum(a[act], b[act])
        # off-centre bisection: the scan grid is symmetric about the poles, whose exact
        # position must never be evaluated (A is infinite there)
        c = np.where((c > lo) & (c < hi), c, lo + 0.4472 * (hi - lo))
        fc = g(c, np.nonzero(act)[0])
        aa, bb, ffa, ffb = a[act], b[act], fa[act], fb[act]
        flip = fc * ffb < 0
        aa = np.where(flip, bb, aa)
        ffa = np.where(flip, ffb, 0.5 * ffa)
        # converged: the bracket closed, or the step was below xtol (the Illinois halving
        # of a retained end prevents the stagnation that makes small steps misleading)
        small = np.abs(c - bb) <= xtol * np.abs(c)
        bb, ffb = c, fc
        a[act], b[act], fa[act], fb[act] = aa, bb, ffa, ffb
        done[act] = (np.abs(bb - aa) <= xtol * np.abs(bb)) | (fc == 0) | small
    return b


def _derivative_sign_cells(f, fp):
    """Cells [i, i+1] of a scan where real f may have two zeros (or a double one) unseen.

    f keeps its sign over the cell but moves towards zero at the left end and
    away from it at the right end (fp = df/dx): f has an extremum inside, on
    the side of zero. Two close simple roots (which the scan cannot separate)
    and a double root both give such a cell.
    """
    same = f[:-1] * f[1:] > 0
    towards = f[:-1] * fp[:-1] < 0
    away = f[1:] * fp[1:] > 0
    return np.nonzero(same & towards & away)[0]


def _transverse_share(v, model) -> float:
    """Share of (Omega1, Omega2) in the kinetic metric diag(I1, I2, I3, M, M, M) of a hub vector."""
    mp = model.system.mass_properties
    G = np.array([mp.inertia[0, 0], mp.inertia[1, 1], mp.inertia[2, 2]] + [mp.mass] * 3)[list(model.dofs)]
    metric = G * np.abs(v) ** 2
    return float((metric[0] + metric[1]) / metric.sum())


def hub_null_vector(s, model):
    """Null vector of A(s) on the active dofs, and its transverse-rotation share.

    Where two roots of decoupled subsystems (e.g. the nutation and an Omega3~
    mode of a symmetric craft) nearly coincide, the near-null space has two
    dimensions and a plain SVD mixes them: the near-null singular vector with
    the largest (Omega1, Omega2) share is taken.
    """
    _, sv, vh = np.linalg.svd(model.active(s))
    cands = [vh[-1].conj()]
    if len(sv) > 1 and sv[-2] <= 1e-7 * sv[0]:
        cands.append(vh[-2].conj())
    shares = [_transverse_share(v, model) for v in cands]
    i = int(np.argmax(shares))
    return cands[i], shares[i]


def nutation_direction(s, model) -> str:
    """Prograde/retrograde from the hub's null vector at the root s (sign of Im(Omega1 conj Omega2)).

    "divergent" for a real root.
    """
    if abs(s.imag) <= 1e-9 * abs(s):
        return "divergent"
    v, _ = hub_null_vector(s, model)
    return "prograde" if (v[0] * np.conj(v[1])).imag > 0 else "retrograde"


class _Scaled:
    """An ImpedanceModel view with the rods' elastic parts scaled (for null vectors)."""

    def __init__(self, model, scale):
        self.model, self.scale = model, scale
        self.system, self.dofs = model.system, model.dofs

    def active(self, s):
        return self.model.active(s, self.scale)


class RootFinder:
    """Roots of D(s) for one system; see the module docstring."""

    def __init__(self, system, max_frequency: float | None = None):
        self.system = system
        self.W = system.spin_rate
        self.undamped = ImpedanceModel(system, damping_scale=0.0)
        self.damped = ImpedanceModel(system)
        self.damped_any = any(r.damping > 0 for r in system.rods)
        self.blocks = decoupled_blocks(self.undamped)
        self.root_blocks = []
        wr = self.rigid_nutation_frequency()
        self.max_frequency = float(max_frequency) if max_frequency else float(
            max(3.0 * self.W, 2.0 * abs(wr)))
        self.decoupled = self._covering_decoupled()
        self.poles = sorted(f for d in self.decoupled for f in d["frequencies"])
        self._pole_array = np.array(self.poles, dtype=float)
        self._damped_pole_cache = {}
        self._poles_near_cache = {}

    #: the decoupled frequencies of every rod and plane are listed up to this multiple of the
    #: band (at least three per plane): every pole in the band is known to the scan, the
    #: tracker and the certificate, also after the poles of a sweep have moved down a little
    POLE_COVER = 1.5

    def _covering_decoupled(self):
        """Decoupled frequencies per rod and plane, enough of them to pass POLE_COVER x the band.

        A fixed three per plane missed the fourth radial poles of long wire booms
        (SciSpin-1 at 0.3 rad/s with a 3 rad/s band): the roots beside them were
        not found.
        """
        count = 3
        while True:
            dec = decoupled_frequencies(self.system, count=count, model=self.undamped)
            lowest_top = min(max(d["frequencies"]) for d in dec) if dec else np.inf
            if lowest_top >= self.POLE_COVER * self.max_frequency or count >= 200:
                return dec
            count = max(count + 1, int(np.ceil(count * 1.5)))

    def rigid_nutation_frequency(self) -> complex:
        """Nutation root of the rigid composite (rad/s): s^2 = -det(K0 W^2 ...)/det(J12) form.

        s = j W sqrt(det K_rigid / det J_transverse), K_rigid the margin matrix
        of the rigid composite with rotors; real s for an indefinite K.
        """
        J = self.system.mass_properties.inertia
        R = self.system.rotor_momentum
        K = np.array([[J[2, 2] - J[0, 0], -J[0, 1]], [-J[0, 1], J[2, 2] - J[1, 1]]]) + R / self.W * np.eye(2)
        q = np.linalg.det(K) / np.linalg.det(J[:2, :2])
        return 1j * self.W * np.sqrt(complex(q))

    # -- undamped roots ---------------------------------------------------------------

    def _real_values(self, v, s, which, on_axis):
        """The real scan function of the undamped blocks from D values v at s (1-d arrays).

        D(j omega) times its constant phase, times prod (1 - omega^2/omega_p^2) over
        all poles: continuous through the poles. ``which``: block index per point.
        """
        phase = np.array([_phase(D.n, len(D.divided)) for D in self._dets.D])[which]
        v = v * np.where(on_axis, phase, 1.0)
        w2 = -(s * s).real
        poles = self._pole_array
        fac = np.prod((poles[None, :] ** 2 - w2[:, None]) / poles[None, :] ** 2, axis=1) if poles.size else 1.0
        # exactly at a pole D is infinite; the pole factors make f vanish there when the pole
        # list counts the pole more often than this block's determinant has it (such a zero is
        # an uncoupled rod mode, dropped by the caller), and only then is a pole approached
        return np.where(np.isfinite(v), (v * fac).real, 0.0)

    def undamped_roots(self):
        """Roots of the undamped system (list of complex); ``self.root_blocks`` their blocks.

        DERIVATION.md, "Root finding (roots.py)": undamped scan, blocks, real axis.

        The scan grids (imaginary axis, refined around every pole, and the
        real axis) are evaluated once for all decoupled blocks; brackets and
        touching candidates of all blocks are refined together.
        """
        self._dets = _BlockDeterminants(self.undamped, self.blocks)
        nb = len(self.blocks)
        eta = 1e-7  # relative step of the one-sided derivative
        brackets, cells = [], []
        # real roots s > 0 (divergence) need an unstable system: where K > 0 and no rod is
        # supercritical (Kulla's criterion) the undamped roots are all on the imaginary axis
        K = self.undamped.margin_matrix()
        real_axis = not (np.linalg.eigvalsh(K)[0] > 0 and not self.undamped.supercritical_rods())
        for on_axis in (True, False) if real_axis else (True,):
            # (the real axis, where divergence roots are few and far apart, on a coarser grid)
            grid = _band_grid(self.poles, self.max_frequency) if on_axis else _band_grid([], self.max_frequency, 200)
            if not grid.size:
                continue
            s = 1j * grid if on_axis else grid + 0j
            both = np.concatenate([s, s * (1 + eta)])
            A = self.undamped.active(both)
            for bi, D in enumerate(self._dets.D):
                with np.errstate(divide="ignore", invalid="ignore"):
                    raw = D.from_matrix(both, A)
                fb = self._real_values(raw, both, np.full(both.size, bi), on_axis)
                f, fp = fb[:grid.size], (fb[grid.size:] - fb[:grid.size]) / (eta * grid)
                if on_axis:
                    self._check_real(raw[:grid.size], grid)
                for i in np.nonzero(f[:-1] * f[1:] < 0)[0]:
                    brackets.append((bi, on_axis, grid[i], grid[i + 1], f[i], f[i + 1]))
                # two close roots in one cell, or a double root (degenerate pairs of symmetric
                # craft touch zero): an extremum of f inside a cell, on the side of zero
                for i in _derivative_sign_cells(f, fp):
                    cells.append((bi, on_axis, grid[i], grid[i + 1], f[i], f[i + 1], fp[i], fp[i + 1]))

        def g_of(items):
            blk = np.array([it[0] for it in items], dtype=int)
            axis = np.array([it[1] for it in items], dtype=bool)

            def g(x, idx):
                s = np.where(axis[idx], 1j * x, x + 0j)
                return self._real_values(self._dets(s, blk[idx]), s, blk[idx], axis[idx])
            return g

        touching = []
        if cells:
            g = g_of(cells)

            def gp(x, idx):
                v = g(np.concatenate([x, x * (1 + eta)]), np.concatenate([idx, idx]))
                return (v[x.size:] - v[:x.size]) / (eta * x)

            # the extremum: a zero of the derivative, bracketed by the cell (to 1e-9: the one-sided
            # difference itself places it only to ~eta / 2 = 5e-8)
            xe = _illinois(gp, [c[2] for c in cells], [c[3] for c in cells], [c[6] for c in cells],
                           [c[7] for c in cells], xtol=1e-9)
            fe = g(xe, np.arange(len(cells)))
            for c, x, fx in zip(cells, xe, fe):
                bi, ax, a, b, fa, fb = c[:6]
                if fx * fa < 0:  # two simple roots, one on each side of the extremum
                    brackets += [(bi, ax, a, x, fa, fx), (bi, ax, x, b, fx, fb)]
                elif abs(fx) <= 1e-9 * min(abs(fa), abs(fb)):
                    touching.append((bi, ax, x))
        # a sign change across a pole (within 1e-9) is an uncoupled rod mode cancelling a
        # repeated pole: dropped below anyway, not refined
        poles = self._pole_array
        brackets = [b for b in brackets if not (b[1] and poles.size and np.any(
            (np.abs(b[2] - poles) <= 1e-9 * poles) & (np.abs(b[3] - poles) <= 1e-9 * poles)))]
        crossing = []
        if brackets:
            # to round-off for an undamped system (final roots); a damped system's roots
            # are only the starts of the damping continuation (solved there to 1e-14): 1e-9
            xs = _illinois(g_of(brackets), [b[2] for b in brackets], [b[3] for b in brackets],
                           [b[4] for b in brackets], [b[5] for b in brackets],
                           xtol=1e-9 if self.damped_any else 1e-15)
            crossing = [(b[0], b[1], x) for b, x in zip(brackets, xs)]
        out, blocks = [], []
        for bi in range(nb):
            for on_axis in (True, False):
                # a double root split by round-off gives two sign changes and may also be seen
                # touching: cluster, and count a touching cluster twice
                cr = [x for b, ax, x in crossing if b == bi and ax == on_axis]
                to = [x for b, ax, x in touching if b == bi and ax == on_axis]
                for x, mult in _clusters(cr, to):
                    if on_axis and np.any(np.abs(x - self._pole_array) <= 1e-9 * x):
                        continue  # an uncoupled rod mode cancelling a repeated pole
                    out += [1j * x if on_axis else x + 0j] * mult
                    blocks += [self.blocks[bi]] * mult
        order = np.argsort([abs(r) for r in out], kind="stable")
        self.root_blocks = [blocks[i] for i in order]
        return [out[i] for i in order]

    def _check_real(self, raw, grid):
        """det A(j omega) of the undamped system must be real up to its phase (round-off)."""
        far = np.ones(grid.size, bool)
        for p in self.poles:
            far &= np.abs(grid - p) > 1e-6 * p
        ok = far & np.isfinite(raw)
        ratio = np.abs(raw.imag[ok]) / np.maximum(np.abs(raw[ok]), 1e-300)
        if ratio.size and ratio.max() > 1e-7:
            raise NumericalError("det A(j omega) of the undamped system is not real: "
                                 f"{ratio.max():.2e} relative at {grid[ok][np.argmax(ratio)]:.6g} rad/s")

    # -- continuation ----------------------------------------------------------------------

    def _pole_table(self):
        """(undamped frequency, rod index in model.rods, plane) of every decoupled frequency."""
        table = []
        for entry, (rod_i, _) in zip(self._decoupled_by_rod(), enumerate(self.damped.rods)):
            for plane, freqs in entry:
                table += [(f, rod_i, plane) for f in freqs]
        return table

    def _damped_pole(self, wp, rod_i, plane):
        """The damped decoupled root s (rad/s, Im >= 0) of an undamped decoupled frequency wp."""
        key = (wp, rod_i, plane)
        if key in self._damped_pole_cache:
            return self._damped_pole_cache[key]
        kind, fr, solver, _, _ = self.damped.rods[rod_i]
        if kind == RADIAL:
            sp = self.W * solver.damped_pole(wp / self.W, plane)
        else:
            sp = _damped_axial_pole(fr, self.W, fr.rod.damping, 1j * wp)
        self._damped_pole_cache[key] = sp
        return sp

    def _decoupled_by_rod(self):
        by_rod = {}
        for d in self.decoupled:
            by_rod.setdefault(d["rod"], []).append((d["plane"], d["frequencies"]))
        return [by_rod[i] for i in sorted(by_rod)]

    @staticmethod
    def _pole_orders(D, wps, sides):
        """Effective orders of the poles of the undamped D at j wps (0: not a pole), probed on one side each.

        One evaluation of D at 1e-9 and 1e-8 (relative) off each frequency: |D| grows by a
        factor 10^k between them for a pole of order k.
        """
        wps, sides = np.asarray(wps, dtype=float), np.asarray(sides, dtype=float)
        v = np.abs(D(1j * np.concatenate([wps * (1 + sides * 1e-9), wps * (1 + sides * 1e-8)])))
        return [int(round(k)) for k in np.log10(v[:wps.size] / v[wps.size:])]

    def pole_near(self, r, block=None):
        """The decoupled frequency within 2% of the undamped root r that is a pole of its block.

        Returns (wp, rod index, plane, order k) or None. A block sees only some
        rod planes (the c3 block, e.g., only meridian modes): the order of the
        pole in the block's determinant is probed (0: not a pole there).
        """
        for wp, i, plane, k in self.poles_near(r, block):
            if k >= 1:
                return wp, i, plane, k
        return None

    def poles_near(self, r, block=None, rtol=0.02):
        """Every decoupled frequency within ``rtol`` of the undamped root r, nearest first.

        List of (wp, rod index, plane, order k of the pole in the block's determinant).
        """
        key = (complex(r), None if block is None else tuple(block), rtol)
        if key in self._poles_near_cache:  # (the tracker asks again for the roots solve() handled)
            return self._poles_near_cache[key]
        near = sorted({(wp, i, plane) for wp, i, plane in self._pole_table() if abs(1j * wp - r) <= rtol * abs(r)},
                      key=lambda q: (abs(1j * q[0] - r), q[1], q[2]))  # ties (equal rods): lowest index
        out = []
        if near:
            undampedD = CharacteristicFunction(self.undamped, block=block)
            orders = self._pole_orders(undampedD, [wp for wp, _, _ in near],
                                       [-1.0 if r.imag > wp else 1.0 for wp, _, _ in near])
            out = [(wp, i, plane, k) for (wp, i, plane), k in zip(near, orders)]
        self._poles_near_cache[key] = out
        return out

    def _near_pole(self, r, block=None, steps=8, first=None):
        """Continue an undamped root lying close to a pole: the pole is factored out of D.

        ``first``: the result of step 1 already computed (by the vectorised
        pass of :meth:`continue_in_damping`): (pole data, x, converged).
        """
        if first is None:
            found = self.pole_near(r, block)
            if found is None:
                return None, False
            # the damped poles are computed only for the frequencies this close to a root
            wp, i, plane, k = found
            sp = self._damped_pole(wp, i, plane)
            # 1. one solve at full damping with the exact damped pole factored out, from the
            #    damped pole shifted as the undamped root is shifted from its pole
            full = CharacteristicFunction(self.damped, block=block)
            guess = sp + (r - 1j * wp)
            x, ok = _secant(_plain(lambda z: full(z) * ((z - sp) / self.W) ** k), guess,
                            guess + 1e-3 * (r - 1j * wp))
        else:
            (wp, k, sp), x, ok = first
            guess = sp + (r - 1j * wp)
        if ok and abs(x - sp) > 1e-3 * abs(r - 1j * wp) and abs(x - guess) <= 0.5 * abs(sp - 1j * wp) + abs(r - 1j * wp):
            return x, True
        # 2. continue in the damping scale alpha, the damped pole following alpha linearly
        #    (first order in the retardation times) and factored out at each step
        x = r
        ok = True
        for alpha in np.linspace(0, 1, steps + 1)[1:]:
            D = CharacteristicFunction(ImpedanceModel(self.system, damping_scale=alpha), block=block)
            sp_a = 1j * wp + alpha * (sp - 1j * wp)

            def Dp(z, idx, D=D, sp_a=sp_a):
                return D(z) * ((z - sp_a) / self.W) ** k

            x, ok = _secant(Dp, x, x + 1e-3 * (r - 1j * wp))
            if not ok or abs(x - sp_a) <= 1e-3 * abs(r - 1j * wp):
                break
        else:
            return x, ok
        # 3. a root within 1e-5 of its pole is a rod mode the hub barely feels: its damped
        #    value is the damped pole shifted as the undamped root is (error ~ that shift)
        if abs(r - 1j * wp) <= 1e-5 * abs(r):
            return guess, True
        return x, False

    def continue_in_damping(self, s_undamped, blocks=None, steps=8):
        """Follow undamped roots (array) to the configured damping; returns (s, converged).

        DERIVATION.md, "Root finding (roots.py)": damping.

        ``blocks``: the decoupled block of each root (the damping keeps the
        symmetry, so each root is followed on its block's determinant). One
        secant solve at full damping first, for the roots of all blocks
        together (light damping moves roots little), accepted where it moves
        less than a quarter of the distance to the nearest other root or pole;
        the others are stepped up in damping. Roots within 2% of a pole are
        continued with the (damped) pole factored out.
        """
        s0 = np.atleast_1d(np.asarray(s_undamped, dtype=complex))
        if blocks is None:
            blocks = [tuple(self.undamped.dofs)] * s0.size
        if not self.damped_any or not s0.size:
            return s0, np.ones(s0.shape, bool)
        block_list = sorted(set(blocks))
        which = np.array([block_list.index(b) for b in blocks], dtype=int)
        poles = self._pole_array
        if poles.size:
            dpole = np.min(np.abs(s0[:, None] - 1j * poles[None, :]), axis=1)
            near = (dpole < 0.02 * np.abs(s0)) & (np.abs(s0.real) == 0)
        else:
            near = np.zeros(s0.shape, bool)
        out, ok = np.empty_like(s0), np.zeros(s0.shape, bool)
        starts = {}
        for i in np.nonzero(near)[0]:
            found = self.pole_near(s0[i], blocks[i])
            if found is None:
                near[i] = False  # no pole of this block nearby: the regular path
            else:
                wp, ri, plane, k = found
                starts[i] = (wp, k, self._damped_pole(wp, ri, plane))
        far = np.nonzero(~near)[0]
        idx = np.array(sorted(starts), dtype=int)
        # one secant solve at full damping for all roots together: the far ones from their
        # undamped values, those next to a pole (step 1 of _near_pole) from the damped pole
        # shifted as the undamped root is shifted from its pole, with the pole factored out
        kk = np.zeros(s0.shape)
        sp = np.zeros(s0.shape, dtype=complex)
        x0, x1 = s0.copy(), s0 * (1 + 1e-6) + 1e-9 * self.W
        for i in idx:
            wp, k, spi = starts[i]
            kk[i], sp[i] = k, spi
            x0[i] = spi + (s0[i] - 1j * wp)
            x1[i] = spi + (s0[i] - 1j * wp) * (1 + 1e-3)
        dets = _BlockDeterminants(self.damped, block_list)

        def f(z, j):
            v = dets(z, which[j])
            h = kk[j] > 0
            if h.any():
                v[h] = v[h] * ((z[h] - sp[j][h]) / self.W) ** kk[j][h]
            return v

        xs, oks = _secant(f, x0, x1)
        for i in idx:
            out[i], ok[i] = self._near_pole(s0[i], blocks[i], first=(starts[i], xs[i], oks[i]))
        if not far.size:
            return out, ok
        t0, wf = s0[far], which[far]
        # a root may move by at most a quarter of its distance to the nearest other root of
        # its block (undamped roots; those of other blocks cannot be reached, each root being
        # solved on its block's determinant) or pole in one solve, or it may have jumped to a
        # neighbour (a double root's partner, within 1e-8, moves with it and does not count)
        def separation(x, b):
            others = np.concatenate([s0[which == b], 1j * poles])
            return max(np.min(np.abs(others[np.abs(others - x) > 1e-8 * abs(x)] - x), initial=abs(x)),
                       1e-6 * self.W)

        sep = np.array([separation(x, b) for x, b in zip(t0, wf)])
        full = dets
        t, tok = xs[far], oks[far]
        good = tok & (np.abs(t - t0) <= 0.25 * sep)
        # Where the test failed: a pole that is not one of the block's (order 0: the
        # Omega3~ block, e.g., sees no meridian modes) cannot disturb the root (probed);
        # and a neighbour root of the block that the damping moved alike is not a risk:
        # a jump to it, or a swap with it, changes their difference by about their
        # separation, so the difference may change by at most a quarter of it
        damped = np.full(s0.shape, np.nan + 0j)
        damped[idx], damped[far] = np.where(ok[idx], out[idx], np.nan), np.where(tok, t, np.nan)
        for m in np.nonzero(tok & ~good)[0]:
            x, d, b = t0[m], abs(t[m] - t0[m]), wf[m]
            reach = 4.0 * d / abs(x)
            if x.real != 0 or reach >= 0.5:
                continue
            quiet = np.array([wp for wp, _, _, k in self.poles_near(x, block_list[b], rtol=reach) if k == 0])
            live = poles[~np.any(np.abs(poles[:, None] - quiet[None, :]) <= 1e-9 * quiet[None, :], axis=1)]
            if np.min(np.abs(1j * live - x), initial=np.inf) * 0.25 < d:
                continue
            close = np.nonzero((which == b) & (np.abs(s0 - x) < 4.0 * d) & (np.abs(s0 - x) > 1e-8 * abs(x)))[0]
            gap = s0[close] - x
            good[m] = bool(np.all(np.abs((damped[close] - t[m]) - gap) <= 0.25 * np.abs(gap)))
        n_steps = steps
        while not good.all():
            bad = np.nonzero(~good)[0]
            u = t0[bad]
            moved_ok = np.ones(u.shape, bool)
            for alpha in np.linspace(0, 1, n_steps + 1)[1:]:
                D = full if alpha == 1 else _BlockDeterminants(
                    ImpedanceModel(self.system, damping_scale=alpha), block_list)
                u1, uok = _secant(lambda z, idx, D=D: D(z, wf[bad][idx]), u, u * (1 + 1e-6) + 1e-9 * self.W)
                moved_ok &= np.abs(u1 - u) <= 0.25 * sep[bad]
                u = u1
            t[bad], tok[bad] = u, uok
            if moved_ok.all() or n_steps >= 256:
                break
            n_steps *= 4
        out[far], ok[far] = t, tok
        return out, ok

    def nutation_root(self, steps=4):
        """Continue the rigid-body nutation root in the elastic scale 0 -> 1 (undamped).

        DERIVATION.md, "Root finding (roots.py)": nutation; which root carries the name:
        "The nutation mode on both sides of the limit".

        The rods' elastic parts are switched on gradually (poles stay fixed),
        from steps of 1/``steps`` with a linear predictor, each root solved to
        1e-7 (it identifies an undamped root; :meth:`solve` refines it where it
        is not among them). A step is accepted when the secant
        solve converges and the mode stays a transverse rotation of the hub
        (share >= 5%: not a spin-rate, axial or translation mode of a
        decoupled subsystem crossing its path); otherwise the step is halved.
        The size of the jump from the prediction is not limited: the path can
        pass through the origin (the pair +/- j omega meets and leaves as
        +/- sigma at an intermediate elastic scale, e.g. the six-rod benchmark
        craft), where a continuation in s cannot follow it smoothly.
        """
        s = self.rigid_nutation_frequency()
        if abs(s) < 1e-12 * self.W:
            s = 1e-6j * self.W
        reach = min([self.W] + [p for p in self.poles if p > 0])  # D is analytic for |s| below
        g, dg = 0.0, 1.0 / steps
        g_prev, s_prev = None, None
        jumped = False
        while g < 1.0:
            g1 = min(1.0, g + dg)
            D = CharacteristicFunction(self.undamped, elastic_scale=g1)
            # to 1e-7: the result identifies one of the undamped roots (or is refined by solve())
            tol = 1e-7
            # linear predictor: carries the root across a crossing with a root of a
            # decoupled subsystem (there the secant alone may take either branch)
            guess = s if g_prev is None else s + (s - s_prev) * (g1 - g) / (g - g_prev)
            # near the origin (the path can pass through it: the pair meets on the real axis)
            # the start is the pair's zero of D in a disk that holds nothing else (radius 3x
            # the moduli, at most half the nearest pole or W; other roots there: no estimate)
            rho = 3.0 * max(abs(s), abs(guess))
            if rho <= 0.5 * reach:
                near = _origin_pair(D, rho)
                guess = guess if near is None else near
            s1, ok = _secant(_plain(D), guess, guess * (1 + 1e-6) + 1e-9j * self.W, tol=tol)
            if ok:
                ok = hub_null_vector(s1, _Scaled(self.undamped, g1))[1] >= 0.05
            if ok:
                g_prev, s_prev, g, s = g, s, g1, s1
                dg = min(2 * dg, 0.25)
                jumped = False
            elif dg > 1e-4:
                dg /= 2
            elif not jumped:
                dg, jumped = 0.02, True   # step over the crossing with the predictor
            else:
                raise NumericalError(f"nutation root lost in the continuation from the rigid body at "
                                     f"elastic scale {g:.3g} (last s = {s:.6g})")
        return s

    def participation(self, s, model) -> np.ndarray:
        """Hub transverse-rotation participation of the modes at roots s (array; 0..1-ish).

        ``|y^T G v| / |y^T A'(s) v|`` (v, y the right and left null vectors of
        A(s), G the rigid composite's inertia metric diag(I1, I2, I3, M, M, M),
        A' = dA/ds: exactly 1 for a rigid-body mode, small for a rod-dominated
        one), times the share of (Omega1, Omega2) in v's kinetic metric.
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        A = model.active(s)
        u, _, vh = np.linalg.svd(A)
        v, y = vh[:, -1, :].conj(), u[:, :, -1].conj()
        mp = self.system.mass_properties
        G = np.array([mp.inertia[0, 0], mp.inertia[1, 1], mp.inertia[2, 2]] + [mp.mass] * 3)[list(model.dofs)]
        h = 1e-6 * np.maximum(np.abs(s), 1e-3 * self.W)
        dA = (model.active(s + h) - model.active(s - h)) / (2 * h)[:, None, None]
        P = np.abs(np.einsum("ri,i,ri->r", y, G, v)) / np.maximum(
            np.abs(np.einsum("ri,rij,rj->r", y, dA, v)), 1e-300)
        metric = G * np.abs(v) ** 2
        return P * (metric[:, 0] + metric[:, 1]) / metric.sum(axis=1)

    def would_grow(self, s) -> np.ndarray:
        """Whether undamped roots s would grow under a small damping on every rod (bool array).

        First-order perturbation of each root by a retardation time tau = 1e-6/W on
        every rod: ds = -(y^H dA v)/(y^H A'(s) v) with v, y the null vectors of the
        undamped A(s). Re ds > 0 marks a mode of negative energy (Krein signature):
        the nutation beyond the limit or a supercritical rod's mode
        (DERIVATION.md, "The nutation mode on both sides of the limit").
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if s.size == 0 or not self.system.rods:
            return np.zeros(s.size, dtype=bool)
        tau = 1e-6 / self.W
        test = ImpedanceModel(replace(self.system, rods=tuple(replace(r, damping=tau) for r in self.system.rods)))
        A = self.undamped.active(s)
        u, _, vh = np.linalg.svd(A)
        v, y = vh[:, -1, :].conj(), u[:, :, -1].conj()
        h = 1e-6 * np.maximum(np.abs(s), 1e-3 * self.W)
        dA = (self.undamped.active(s + h) - self.undamped.active(s - h)) / (2 * h)[:, None, None]
        dT = test.active(s) - A
        ds = -np.einsum("ri,rij,rj->r", y, dT, v) / np.einsum("ri,rij,rj->r", y, dA, v)
        return ds.real > 1e-3 * tau * np.maximum(np.abs(s), 1e-3 * self.W) ** 2

    def _shares(self, s):
        """Transverse hub share of the (undamped) modes at roots s (as :func:`hub_null_vector`)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        _, sv, vh = np.linalg.svd(self.undamped.active(s))
        out = np.empty(s.size)
        for k in range(s.size):
            cands = [vh[k, -1].conj()]
            if sv.shape[1] > 1 and sv[k, -2] <= 1e-7 * sv[k, 0]:
                cands.append(vh[k, -2].conj())
            out[k] = max(_transverse_share(v, self.undamped) for v in cands)
        return out

    def identify_nutation(self, undamped, s_all, cont_index):
        """The nutation among the roots (spinstab.nutation.identify with this model's inputs)."""
        st = stability(self.system, model=self.undamped)
        unstable = st.margin <= 0.0
        share = self._shares(undamped)
        if self.damped_any:
            growing = s_all.real > 1e-10 * self.W
        elif not unstable and not st.supercritical_rods:
            growing = np.zeros(undamped.size, dtype=bool)  # every mode of positive energy
        else:
            growing = self.would_grow(undamped)
            # a real root (divergence) grows in any case
            growing |= np.abs(undamped.imag) <= 1e-9 * np.abs(undamped) + 1e-300
            growing &= ~((undamped.real < 0) & (np.abs(undamped.imag) <= 1e-9 * np.abs(undamped)))
        est = _nut.quasi_static_nutation(st.margin_matrix, self.system.mass_properties.inertia, self.W)
        return _nut.identify(undamped if not self.damped_any else s_all, share, growing, unstable,
                             continued=cont_index, estimate=est), st

    def solve(self) -> FrequencyResult:
        """All roots in the band, the nutation identified (DERIVATION.md, "Root finding").

        The single place where a full solve's roots become a :class:`FrequencyResult`
        (:meth:`result`).
        """
        if not self.system.rods:
            return self._solve_rigid()
        undamped = np.array(self.undamped_roots(), dtype=complex)
        # the root continued from the rigid-body nutation as the rods' elastic parts are
        # switched on (the nutation below the limit); appended if the scan lacks it
        try:
            cont = self.nutation_root()
            cont = complex(abs(cont.real), abs(cont.imag))
        except NumericalError:
            cont = None
        i_cont = None
        if cont is not None:
            dist = np.abs(undamped - cont) if undamped.size else np.array([np.inf])
            if dist.min() <= 1e-5 * max(abs(cont), 1e-9 * self.W):
                i_cont = int(np.argmin(dist))
            else:
                # not among the scanned roots (e.g. below the scan's lowest frequency): refined
                D = CharacteristicFunction(self.undamped)
                ref, ok = _secant(_plain(D), cont, cont * (1 + 1e-6) + 1e-9j * self.W)
                cont = complex(abs(ref.real), abs(ref.imag)) if ok else cont
                undamped = np.append(undamped, cont)
                self.root_blocks.append(next(b for b in self.blocks if 0 in b))
                i_cont = undamped.size - 1
        if not undamped.size:
            raise NumericalError(f"no root of det A below {self.max_frequency:g} rad/s and the rigid-body "
                                 "nutation could not be continued: raise max_frequency")
        s_all, ok = self.continue_in_damping(undamped, self.root_blocks)
        if not np.all(ok):
            bad = undamped[~ok]
            raise NumericalError(f"root continuation in damping did not converge from s = {bad[:3]}")
        ident, st = self.identify_nutation(undamped, s_all, i_cont)
        return self.result(undamped, s_all, ident, st)

    def _solve_rigid(self) -> FrequencyResult:
        """A craft without rods: its one root is the rigid nutation (closed form)."""
        s0 = self.rigid_nutation_frequency()
        s0 = complex(abs(s0.real), abs(s0.imag))
        st = stability(self.system, model=self.undamped)
        self.root_blocks = [next(b for b in self.blocks if 0 in b)]
        if abs(s0) <= 1e-12 * self.W:
            # K = 0 (e.g. a bare hub with I1 = I2 = I3): every axis is a steady spin axis
            self.found = {"s": np.array([0j]), "undamped": np.array([0j]), "blocks": list(self.root_blocks),
                          "nutation": 0}
            mode = NutationMode(frequency=0.0, growth_rate=0.0, direction="neutral",
                                in_band=True)
            return FrequencyResult(roots=[Root(0j, "nutation")], nutation=mode, decoupled=self.decoupled,
                                   max_frequency=self.max_frequency)
        ident = _nut.Identification(index=0, candidates=[0])
        return self.result(np.array([s0]), np.array([s0]), ident, st)

    def result(self, undamped, s_all, ident, st) -> FrequencyResult:
        """The FrequencyResult of a full solve (roots, nutation, decoupled frequencies)."""
        i_nut = ident.index
        # the roots as found (before sorting), for tracking them along a parameter (campbell)
        self.found = {"s": s_all, "undamped": undamped, "blocks": list(self.root_blocks), "nutation": i_nut}
        result = [Root(complex(x.real, abs(x.imag)), "nutation" if i == i_nut else "rod")
                  for i, x in enumerate(s_all)]
        nut = result[i_nut]
        in_band = nut.frequency <= self.max_frequency * (1 + 1e-12)
        # the band is respected: the nutation, if above it, is reported (marked) but not listed
        result = [r for r in result if r.frequency <= self.max_frequency * (1 + 1e-12)]
        result.sort(key=lambda r: (r.s.imag, r.s.real))
        cands = [[float(s_all[k].real), float(abs(s_all[k].imag))] for k in ident.candidates]
        mode = NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                            direction=nutation_direction(nut.s, self.damped),
                            ambiguous=ident.ambiguous, candidates=cands if ident.ambiguous else [],
                            in_band=bool(in_band))
        growing = []
        if st.supercritical_rods:
            growing = [{"s": [float(s_all[k].real), float(abs(s_all[k].imag))],
                        "rods": list(st.supercritical_rods)} for k in ident.growing_other]
        result = FrequencyResult(roots=result, nutation=mode, decoupled=self.decoupled,
                                 max_frequency=self.max_frequency, growing_rod_modes=growing)
        # completeness by the argument principle: located missing roots are added; a list that
        # cannot be reconciled raises NumericalError (certify.py; DERIVATION.md, "Certified completeness")
        from .certify import certified_solve
        return certified_solve(self, result)


def nutation(system) -> NutationMode:
    """The nutation root alone (identified as in :func:`natural_frequencies`), refined to 1e-12.

    DERIVATION.md, "The nutation mode on both sides of the limit": the root
    continued from the rigid composite's nutation in the elastic scale,
    refined on the undamped det A, then continued in damping. With every rod
    subcritical exactly one hub mode grows (or, undamped, would grow under
    damping) beyond the limit and none below it, so the continued root is
    the nutation when it is of the expected kind (and, below the limit, has
    a hub share >= 0.5, where the rule of :func:`spinstab.nutation.identify`
    cannot overrule it); otherwise, and with a supercritical rod, the full
    solve decides (:func:`natural_frequencies`).

    Parameters
    ----------
    system : System

    Returns
    -------
    NutationMode
        Frequency (rad/s, body frame, >= 0), growth rate (1/s), direction.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _nutation(system)


def _nutation(system) -> NutationMode:
    finder = RootFinder(system)
    if not system.rods:
        return finder.solve().nutation
    st = stability(system, model=finder.undamped)
    unstable = st.margin <= 0.0
    try:
        cont = finder.nutation_root()
    except NumericalError:
        return natural_frequencies(system).nutation
    D = _plain(CharacteristicFunction(finder.undamped))
    ref, ok = _secant(D, cont, cont * (1 + 1e-6) + 1e-9j * finder.W, tol=1e-13)
    if ok and not st.supercritical_rods:
        u = np.array([complex(abs(ref.real), abs(ref.imag))])
        block = next(b for b in finder.blocks if 0 in b)
        s_d, ok_d = finder.continue_in_damping(u, [block])
        if ok_d.all():
            if finder.damped_any:
                grows = bool(s_d[0].real > 1e-10 * finder.W)
            else:
                grows = bool(finder.would_grow(u)[0]) if unstable else False
                grows |= bool(abs(u[0].imag) <= 1e-9 * abs(u[0]) and u[0].real > 0)
            # the rule of spinstab.nutation without the other roots: with every rod subcritical
            # exactly the hub mode of K's negative directions grows (or would grow), so a
            # continued root of the expected kind is the nutation; below the limit it stands
            # unless the rule could overrule it (hub share under 0.5 of the best candidate's)
            if grows == unstable and (unstable or finder._shares(u)[0] >= 0.5):
                x = complex(s_d[0].real, abs(s_d[0].imag))
                return NutationMode(frequency=float(x.imag), growth_rate=float(x.real),
                                    direction=nutation_direction(x, finder.damped))
    # a supercritical rod, a continued root of the other kind or a weak one: the full solve decides
    return natural_frequencies(system).nutation


def natural_frequencies(system, max_frequency: float | None = None) -> FrequencyResult:
    """Roots of det A(s) = 0 with Im s in [0, max_frequency] (rad/s), the nutation mode, the poles.

    Parameters
    ----------
    system : System
    max_frequency : float, optional
        Upper end of the band, rad/s; default max(3 W, 2 |rigid nutation|).

    Returns
    -------
    FrequencyResult
        ``roots`` ascending in frequency (s with Im >= 0; Re s is the growth
        rate, negative when damped), ``nutation`` (frequency, growth rate,
        direction), ``decoupled`` (the poles, per rod and plane) and
        ``certificate`` (completeness by the argument principle, certify.py;
        NumericalError if the list cannot be reconciled with the count).
    """
    if max_frequency is not None:
        max_frequency = _band(max_frequency, "natural_frequencies")
    # non-finite values (a trial point on a pole) are handled where they arise (the secant
    # skips them, the scans test them): no floating-point warnings reach the user
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return RootFinder(system, max_frequency).solve()


@dataclass
class CampbellResult:
    """Natural frequencies versus spin rate.

    Attributes
    ----------
    spin_rates : ndarray, shape (n,)
        rad/s.
    roots : list of list of Root
        The roots at each spin rate (Im >= 0, ascending).
    nutation : list of NutationMode
    full_solves : int
        Spin rates solved from scratch (the others were continued).
    gaps : list of dict
        Spin rates that could not be solved (neither continued nor from
        scratch), ``{"value": rad/s, "reason": str}``; they are not in
        ``spin_rates``.
    """

    spin_rates: np.ndarray
    roots: list
    nutation: list
    full_solves: int = 0
    method: str = "impedance"
    gaps: list = field(default_factory=list)
    certificates: list | None = None  # per full solve: {"spin_rate", **certificate} (certify.py)

    def to_dict(self) -> dict:
        out = {"method": self.method, "spin_rates": [float(w) for w in self.spin_rates],
               "roots": [[r.to_dict() for r in rs] for rs in self.roots],
               "nutation": [n.to_dict() for n in self.nutation], "full_solves": self.full_solves,
               "gaps": list(self.gaps)}
        if self.certificates is not None:
            out["certificates"] = self.certificates
        return out

    def plot(self, ax=None, critical=()):
        """Campbell diagram: frequencies vs spin rate coloured by growth rate; returns the Figure.

        ``critical``: spin rates of stability limits (rad/s) to mark.
        """
        import matplotlib.pyplot as plt
        from matplotlib.colors import TwoSlopeNorm

        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 5))
        else:
            fig = ax.figure
        w = np.concatenate([[sr] * len(rs) for sr, rs in zip(self.spin_rates, self.roots)])
        f = np.concatenate([[r.frequency for r in rs] for rs in self.roots])
        g = np.concatenate([[r.growth_rate for r in rs] for rs in self.roots])
        lim = max(np.abs(g).max(), 1e-300)
        sc = ax.scatter(w, f, c=g, cmap="coolwarm", norm=TwoSlopeNorm(0.0, -lim, lim), s=8)
        nut = np.array([n.frequency for n in self.nutation])
        ax.plot(self.spin_rates, nut, "k-", lw=0.8, label="nutation")
        for i, wc in enumerate(critical):
            ax.axvline(wc, color="k", ls="--", lw=0.8, label="stability limit" if i == 0 else None)
        fig.colorbar(sc, ax=ax, label="growth rate [1/s]")
        ax.set_xlabel("spin rate W [rad/s]")
        ax.set_ylabel("body-frame frequency [rad/s]")
        ax.set_title("Campbell diagram (exact impedance model)")
        ax.legend(loc="upper left")
        return fig


class _Tracker:
    """Roots of det A followed along a parameter path by continuation (see :func:`campbell`).

    DERIVATION.md, "Root finding (roots.py)": along a parameter.

    Seeded by a full :class:`RootFinder` solve; at each new parameter value the
    roots (and the damped poles next to them, which are factored out of D)
    are extrapolated linearly from the last two values and refined together
    by secant iterations on their blocks' determinants. A step is refused
    (``step`` returns None) when a solve does not converge, a root moves by
    more than a quarter of its distance to the nearest other root of its
    block (or its mirror images -s, conj s) or pole, or a root comes within 2%
    of a pole that is not factored out: the caller then solves from scratch.
    """

    def __init__(self, finder: RootFinder, x: float, found: dict | None = None):
        found = finder.found if found is None else found
        self.blocks = finder.blocks
        self.wmax = finder.max_frequency
        self.which = np.array([self.blocks.index(b) for b in found["blocks"]], dtype=int)
        self.nutation = found["nutation"]
        self.pole = []  # per root: None or [rod index, plane, order k]
        # per root: the poles (indices into the pole array) within 2% that are not poles
        # of its block (they cannot disturb it), and the factored one
        self.ignore = []
        poles = self._decoupled_array(finder.decoupled)
        # (rod index, plane, count) of each entry of the pole array, to follow the poles
        self.layout = [(d["rod"], d["plane"], len(d["frequencies"])) for d in finder.decoupled]
        sp = np.full(found["s"].shape, np.nan + 0j)
        for j, (r, b) in enumerate(zip(found["undamped"], found["blocks"])):
            near = finder.poles_near(r, b) if r.real == 0 else []
            factored = next((q for q in near if q[3] >= 1), None)
            quiet = [wp for wp, _, _, k in near if k == 0] + ([factored[0]] if factored else [])
            self.ignore.append({int(q) for wp in quiet for q in np.nonzero(np.abs(poles - wp) <= 1e-9 * wp)[0]})
            if factored is None:
                self.pole.append(None)
            else:
                wp, i, plane, k = factored
                self.pole.append((i, plane, k))
                sp[j] = finder._damped_pole(wp, i, plane) if finder.damped_any else 1j * wp
        # per value: (x, roots, damped poles, decoupled frequencies, f' at the roots: NaN
        # where unknown)
        self.history = [(x, found["s"].copy(), sp, poles, np.full(sp.shape, np.nan + 0j))]

    def adopt(self, old):
        """Take over the history of ``old`` (a tracker that reached this one's value).

        Each root that ``old`` holds at this value (same block, within 1e-7)
        keeps its earlier values, so that the next step is extrapolated
        (instead of a constant start after every full solve); other roots, and
        damped poles not factored by both, are held constant in the history.
        """
        x, s_new, sp_new, poles, _ = self.history[-1]
        x_old, s_old, sp_old, _, _ = old.history[-1]
        if x_old != x or len(old.history) < 2:
            return
        match = np.full(s_new.size, -1)
        for j, (z, b) in enumerate(zip(s_new, self.which)):
            d = np.abs(s_old - z)
            d[old.which != b] = np.inf
            k = int(np.argmin(d)) if d.size else -1
            if k >= 0 and d[k] <= 1e-7 * abs(z):
                match[j] = k
        has = match >= 0
        # the same damped pole factored by both (equal rods share poles: compared by value)
        same_pole = np.array([m >= 0 and self.pole[j] is not None and old.pole[m] is not None
                              and abs(sp_old[m] - sp_new[j]) <= 1e-9 * abs(sp_new[j])
                              for j, m in enumerate(match)], dtype=bool)
        history = []
        for xh, sh, sph, ph, slh in old.history:
            s_h, sp_h, sl_h = s_new.copy(), sp_new.copy(), np.full(s_new.shape, np.nan + 0j)
            s_h[has], sl_h[has] = sh[match[has]], slh[match[has]]
            sp_h[same_pole] = sph[match[same_pole]]
            history.append((xh, s_h, sp_h, ph if ph.shape == poles.shape else poles, sl_h))
        # at x itself: this tracker's roots, with old's slopes
        self.history = history[:-1] + [self.history[-1][:4] + (history[-1][4],)]

    @staticmethod
    def _decoupled_array(decoupled):
        return np.array([f for d in decoupled for f in d["frequencies"]], dtype=float)

    def _poles(self, model, estimate):
        """The decoupled frequencies (rad/s) of ``model``, laid out as the pole array.

        Radial rods' from the extrapolated ``estimate`` (Halley refinement,
        :meth:`RadialRodSolver.decoupled_near`; equal rods share the work),
        axial rods' in closed form.
        """
        W = model.W
        out = np.empty(estimate.shape)
        done = {}
        pos = 0
        for rod_i, plane, m in self.layout:
            kind, fr, solver, _, _ = model.rods[rod_i]
            if kind == RADIAL:
                # the meridian frequencies once per solver; omega_eq^2 = omega_mer^2 - W^2
                key = (id(solver), m)
                if key not in done:
                    est = estimate[pos:pos + m] / W
                    done[key] = solver.decoupled_near(est if plane == "meridian" else np.sqrt(est ** 2 + 1.0),
                                                      "meridian")
                mer = done[key]
                out[pos:pos + m] = W * (mer if plane == "meridian" else np.sqrt(mer ** 2 - 1.0))
            else:
                out[pos:pos + m] = _axial_decoupled(fr, W, m // 2)
            pos += m
        return out

    def _weights(self, x):
        """Lagrange weights extrapolating the history (up to 3 values: quadratic) to x."""
        return _lagrange([h[0] for h in self.history], x)

    def _slope_estimate(self, x):
        """f' at the roots extrapolated to x from the values where it is known (NaN: none).

        Per root the latest known values are used, up to three (quadratic in x).
        """
        xs = [h[0] for h in self.history]
        sl = np.array([h[4] for h in self.history])  # (values, roots)
        known = np.isfinite(sl)
        out = np.full(sl.shape[1], np.nan + 0j)
        # roots grouped by the values where their slope is known (a root that converged
        # in one Newton step has none measured there: its earlier ones are used)
        patterns = {}
        for r in range(sl.shape[1]):
            patterns.setdefault(tuple(np.nonzero(known[:, r])[0]), []).append(r)
        for rows, cols in patterns.items():
            if rows:
                w = _lagrange([xs[i] for i in rows], x)
                out[cols] = sum(wi * sl[i, cols] for wi, i in zip(w, rows))
        return out

    def _extrapolate(self, x, k):
        return sum(w * h[k] for w, h in zip(self._weights(x), self.history))

    def step(self, system, x, lenient: bool = False):
        """:meth:`_step`; numerical trouble at a trial point refuses the step (None)."""
        try:
            return self._step(system, x, lenient)
        except NumericalError:
            return None

    def _step(self, system, x, lenient: bool = False):
        """Roots at parameter value x (system = the system there): (s, nutation index).

        None when the step is refused (a smaller step may succeed), "restart"
        when only a full solve can go on (a root came next to a pole).
        ``lenient``: a root whose step fails is dropped instead (for roots
        continued backwards only to add them to earlier values); None when
        every root fails.
        """
        W = system.spin_rate
        model = ImpedanceModel(system)
        pred = np.array(self._extrapolate(x, 1), dtype=complex)  # a copy: history stays intact
        sp = self._extrapolate(x, 2).copy()
        poles = self._poles(model, self._extrapolate(x, 3))
        if len(self.history) == 1:
            self._follow_poles(pred, poles)
        kk = np.zeros(pred.shape)
        # the damped poles factored out, refined from their extrapolation: radial ones per
        # solver in one vectorised solve (roots next to the same pole share it: equal rods
        # share a solver), axial ones in closed form
        requests = {}
        for j, info in enumerate(self.pole):
            if info is not None and model.rods[info[0]].kind == RADIAL:
                solver = model.rods[info[0]].solver
                keys = requests.setdefault(id(solver), (solver, {}))[1]
                keys.setdefault((info[1], np.round(sp[j], 9)), []).append(j)
        for solver, keys in requests.values():
            p, ok = solver.refine_poles([key[1] / W for key in keys], [key[0] for key in keys])
            if not ok.all():
                return None
            for pj, js in zip(p, keys.values()):
                sp[js] = pj * W
        for j, info in enumerate(self.pole):
            if info is None:
                continue
            i, plane, k = info
            kind, fr, _, _, _ = model.rods[i]
            if kind != RADIAL:
                sp[j] = _damped_axial_pole(fr, W, fr.rod.damping * model.damping_scale, sp[j])
            kk[j] = k
            # a root next to a pole moves with it: predicted at its (extrapolated) offset
            offset = sum(w * (h[1][j] - h[2][j]) for w, h in zip(self._weights(x), self.history))
            pred[j] = sp[j] + offset
        dets = _BlockDeterminants(model, self.blocks)
        has_pole = kk > 0
        j = self.nutation
        # (only where extrapolation is suspect: the root moves by over 10% of its modulus)
        if j >= 0 and not has_pole[j] and abs(pred[j] - self.history[-1][1][j]) > 0.1 * abs(self.history[-1][1][j]):
            near = self._origin_pair(dets, j, pred, poles, W)
            if near is not None:
                pred[j] = near

        def f(z, idx):
            v = dets(z, self.which[idx])
            h = has_pole[idx]
            if h.any():
                v[h] = v[h] * ((z[h] - sp[idx][h]) / W) ** kk[idx][h]
            return v

        # from an extrapolated start the secant converges in 3-5 evaluations; one that has
        # not in 15 is passing a double root or a pole (the step is refused and halved)
        # the first step is Newton's with the slope of the last value's final secant (one
        # evaluation of A fewer than a fresh pair of points)
        slopes = np.full(pred.shape, np.nan + 0j)
        slope = self._slope_estimate(x)
        known = np.isfinite(slope)
        # trial points stay within twice the band (and twice the roots' own moduli)
        bound = 2.0 * max(self.wmax, float(np.abs(pred).max(initial=0.0)), W)
        s, ok = _secant(f, pred, np.where(known, pred, pred * (1 + 1e-6) + 1e-9 * W), tol=1e-12,
                        maxit=15, slope=slope, slopes=slopes, bound=bound)
        if not ok.all() and not lenient:
            return None
        bad = ~ok
        # separation: other roots of the block and their mirror images, poles (+/-); a
        # double root's partner (within 1e-8) moves with it and does not count. Poles of the
        # root's block only (those not in it, and the factored one, are left out). Roots of
        # other blocks cross freely: each root is solved on its own block; the root's own
        # mirror images (-s, conj s: the same mode) and the origin (the structural zeros
        # there are divided out) do not count, so that a root can pass through zero at a
        # stability limit. (All pairs at once; then the roots in index order.)
        n = pred.size
        live = np.ones((n, poles.size), dtype=bool)
        for j, ig in enumerate(self.ignore):
            live[j, [q for q in ig if q < poles.size]] = False
        a, b = pred[:, None], pred[None, :]
        d_roots = np.minimum.reduce([np.abs(b - a), np.abs(b.conj() - a), np.abs(-b - a), np.abs(-b.conj() - a)])
        d_roots[~((self.which[:, None] == self.which[None, :]) & ~np.eye(n, dtype=bool))] = np.inf
        d_poles = np.minimum(np.abs(1j * poles[None, :] - a), np.abs(-1j * poles[None, :] - a))
        d_poles[~live] = np.inf
        d = np.concatenate([d_roots, d_poles], axis=1)
        d[d <= 1e-8 * np.abs(pred)[:, None]] = np.inf
        sep = np.minimum(d.min(axis=1, initial=np.inf), np.abs(pred))
        moved = np.abs(s - pred) > 0.25 * sep
        if moved.any():
            moved &= ~self._moved_alike(s, pred, poles, d, sep)
        # two roots of a block that converged to one (or its mirror image) while they were
        # apart at the last value: one of them jumped (the pair next to a pole): refused
        old_s = self.history[-1][1]
        if old_s.shape == s.shape and n > 1:
            a2, b2 = s[:, None], s[None, :]
            dn = np.minimum.reduce([np.abs(b2 - a2), np.abs(b2.conj() - a2), np.abs(-b2 - a2),
                                    np.abs(-b2.conj() - a2)])
            ao, bo = old_s[:, None], old_s[None, :]
            do = np.minimum.reduce([np.abs(bo - ao), np.abs(bo.conj() - ao), np.abs(-bo - ao),
                                    np.abs(-bo.conj() - ao)])
            same_block = (self.which[:, None] == self.which[None, :]) & ~np.eye(n, dtype=bool)
            scale = np.maximum(np.abs(s)[:, None], 1e-300)
            merged = same_block & (dn <= 1e-7 * scale) & (do > 1e-5 * scale)
            moved |= merged.any(axis=1)
        # within 2% of a pole: its order is probed (and it is factored out). A root that has a
        # pole factored out already and hugs it (SciSpin-1: 1e-4 from its equatorial pole,
        # 1.4% from the meridian pole of four equal rods) is not disturbed by a second pole at
        # over 10x that distance (the separation test guards it): within 2% and 10x only
        rel = np.where(has_pole, np.minimum(0.02, 10 * np.abs(s - sp) / np.maximum(np.abs(s), 1e-300)), 0.02)
        close = live & (np.abs(np.abs(s)[:, None] - poles[None, :]) < rel[:, None] * np.abs(s)[:, None])
        for j in np.nonzero((moved | close.any(axis=1)) & ~bad)[0]:
            if moved[j]:
                if not lenient:
                    return None
                bad[j] = True
                continue
            if not self._close_poles(model, j, np.nonzero(close[j])[0], poles, abs(s[j].imag), sp):
                if not lenient:
                    return "restart"  # a root came next to a pole: its order must be found afresh
                bad[j] = True
        keep = (np.abs(s.imag) <= 1.5 * self.wmax) & ~bad
        if (self.nutation >= 0 and not keep[self.nutation] and not lenient) or not keep.any():
            return None
        self.history = self.history[-2:] + [(x, s, sp, poles, slopes)]
        self.model = model  # the damped model at x (reused by the caller)
        if not keep.all():
            self._drop(~keep)
        return self.history[-1][1], self.nutation

    def _follow_poles(self, pred, poles):
        """First step after a full solve (no history to extrapolate): a root within 10% of a pole
        is predicted to scale with that pole (in place).

        The constant prediction leaves such a root on the wrong side of a pole that moved
        (cable-like rods: every frequency ~ W), and the secant from there is repelled to
        another root (SciSpin-1 below 0.6 rad/s: every first step was refused).
        """
        old = self.history[-1][3]
        if np.shape(old) != np.shape(poles) or not poles.size:
            return
        for j in range(pred.size):
            if self.pole[j] is not None:
                continue  # a factored pole: predicted at its offset below
            w = abs(pred[j].imag)
            q = int(np.argmin(np.abs(old - w)))
            if w > 0 and old[q] > 0 and abs(old[q] - w) < 0.1 * w:
                pred[j] = complex(pred[j].real, pred[j].imag * poles[q] / old[q])

    def _moved_alike(self, s, pred, poles, d, sep):
        """Roots whose difference to their nearest neighbour changed by < a quarter of their separation.

        A root next to a pole (or another root of its block) that moves along with
        it (cable-like rods: every frequency scales with W) drifts by more than a
        quarter of its separation per step from a poor prediction (the first step
        after a full solve is predicted constant) without any risk: a jump to the
        neighbour, or across it, changes the difference by about the separation.
        So such a move is accepted when the difference to the binding neighbour
        (same mirror image) changed by less than a quarter of the separation
        since the last value. (DERIVATION.md, "Root finding": along a parameter.)
        """
        n = s.size
        out = np.zeros(n, dtype=bool)
        old_s, old_poles = self.history[-1][1], self.history[-1][3]
        if old_s.shape != s.shape or np.shape(old_poles) != np.shape(poles):
            return out
        k = np.argmin(d, axis=1)
        for j in range(n):
            if not np.isfinite(sep[j]) or sep[j] >= abs(pred[j]):
                continue
            kj = int(k[j])
            if kj < n:
                # the mirror image of root kj nearest root j at the prediction
                forms = (lambda z: z, np.conj, lambda z: -z, lambda z: -np.conj(z))
                fm = min(forms, key=lambda f: abs(f(pred[kj]) - pred[j]))
                new_d, old_d = s[j] - fm(s[kj]), old_s[j] - fm(old_s[kj])
            else:
                q = kj - n
                sgn = 1.0 if abs(1j * poles[q] - pred[j]) <= abs(-1j * poles[q] - pred[j]) else -1.0
                new_d, old_d = s[j] - sgn * 1j * poles[q], old_s[j] - sgn * 1j * old_poles[q]
            out[j] = abs(new_d - old_d) <= 0.25 * sep[j]
        return out

    def _origin_pair(self, dets, j, pred, poles, W, m=16):
        """Root j predicted from the zeros of D next to the origin (None where that does not apply).

        Near a stability limit the nutation pair (s, conj s) closes on the
        origin, meets on the real axis and leaves as a real pair, one root
        passing through zero at the limit: a square-root branch point in the
        parameter that extrapolation cannot follow. Within a disk around the
        origin that holds the pair and nothing else of the block (radius
        rho: 3x the root's last and predicted moduli, at most half the
        distance to the block's other roots, the poles and +/- jW), D is
        analytic: its Taylor coefficients follow from ``m`` values on the
        circle (an FFT; aliasing ~ (rho / R)^m), the polynomial's two zeros in
        the disk are the pair. The root with Im > 0 is predicted, or of a real
        pair the one with the larger real part (as the full solve reports it).
        """
        last = self.history[-1][1][j]
        mine = self.history[-1][1][(self.which == self.which[j]) & (np.arange(pred.size) != j)]
        R = np.min(np.concatenate([np.abs(mine), poles, [W]]))
        rho = 3.0 * max(abs(last), abs(pred[j]))
        if not rho <= 0.5 * R:
            return None
        return _origin_pair(lambda z: dets(z, np.full(z.size, self.which[j])), rho, m)

    def _close_poles(self, model, j, idx, poles, w, sp_step):
        """Handle the poles ``idx`` that root j (at frequency w) came within 2% of; False: restart.

        The order of each in the block's undamped determinant is probed
        (:meth:`RootFinder._pole_orders`; a block sees only some rod planes:
        the Omega3~ block, e.g., no meridian modes). Quiet poles (order 0), and
        the equal poles of equal rods, are ignored by root j from then on (the
        order is structural). One pole of order k >= 1 is factored out of the
        root's function from the next step on, as a full solve would (its
        damped value computed here, its earlier values in the history shifted
        as the undamped pole moved); more than one: the root is solved afresh.
        """
        system = model.system
        D0 = CharacteristicFunction(ImpedanceModel(system, damping_scale=0.0), block=self.blocks[self.which[j]])
        wps = poles[idx]
        orders = RootFinder._pole_orders(D0, wps, np.where(w > wps, -1.0, 1.0))
        active = {round(float(wp), 9) for wp, k in zip(wps, orders) if k != 0}
        if len(active) > 1 or self.pole[j] is not None:
            return False
        self.ignore[j] |= {int(q) for wp in wps for q in np.nonzero(np.abs(poles - wp) <= 1e-9 * wp)[0]}
        if not active:
            return True
        q, k = next((int(q), k) for q, k in zip(idx, orders) if k != 0)
        rod_i, plane = self._pole_owner(q)
        kind, fr, solver, _, _ = model.rods[rod_i]
        W = model.W
        if kind == RADIAL:
            sp = W * solver.damped_pole(poles[q] / W, plane)
        else:
            sp = _damped_axial_pole(fr, W, fr.rod.damping * model.damping_scale, 1j * poles[q])
        self.pole[j] = (rod_i, plane, k)
        for h in self.history:
            h[2][j] = sp + 1j * (h[3][q] - poles[q])
        sp_step[j] = sp  # this step's entry of the history
        return True

    def _pole_owner(self, q):
        """(rod index, plane) of entry q of the pole array."""
        pos = 0
        for rod_i, plane, m in self.layout:
            if q < pos + m:
                return rod_i, plane
            pos += m
        raise IndexError(q)

    def _drop(self, gone):
        keep = np.nonzero(~gone)[0]
        if self.nutation >= 0:
            self.nutation = -1 if gone[self.nutation] else int(np.searchsorted(keep, self.nutation))
        self.which = self.which[keep]
        self.pole = [self.pole[j] for j in keep]
        self.ignore = [self.ignore[j] for j in keep]
        self.history = [(x, s[keep], sp[keep], poles, sl[keep]) for x, s, sp, poles, sl in self.history]


def _origin_pair(D, rho, m=16):
    """The nutation of the pair of zeros of D in the disk |s| < rho (None if not exactly two).

    D (vectorised in s) must be analytic in a disk a little larger than rho
    (no pole): its Taylor coefficients are an FFT of ``m`` values on the
    circle (aliasing ~ (rho / R)^m for the nearest singularity R), and the
    polynomial's zeros within 0.9 rho are taken. Of a complex pair the one
    with Im > 0, of a real pair the one with the larger real part (the
    convention of the full solves). An estimate, for a secant to refine.
    """
    z = rho * np.exp(2j * np.pi * np.arange(m) / m)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = D(z)
    if not np.all(np.isfinite(v)):
        return None
    c = np.fft.fft(v) / m  # c[n] = a_n rho^n: D(rho u) = sum c[n] u^n
    u = np.roots(c[::-1])
    u = u[np.abs(u) < 0.9]
    if u.size != 2:
        return None
    upper = u[u.imag > 1e-9]
    return rho * (upper[0] if upper.size == 1 else u[np.argmax(u.real)].real + 0j)


def _lagrange(xs, x):
    """Lagrange weights of the values at xs for the interpolating polynomial at x."""
    out = []
    for i, xi in enumerate(xs):
        w = 1.0
        for j, xj in enumerate(xs):
            if j != i:
                w *= (x - xj) / (xi - xj)
        out.append(w)
    return out


def _roots_of(s, nutation, wmax):
    """Sorted Root list (Im >= 0, |Im| <= wmax) and the nutation Root from internal roots s."""
    roots = [Root(complex(x.real, abs(x.imag)), "nutation" if i == nutation else "rod")
             for i, x in enumerate(s) if abs(x.imag) <= wmax * (1 + 1e-12) or i == nutation]
    roots.sort(key=lambda r: (r.s.imag, r.s.real))
    return roots


def track_roots(system, path: str, values, max_frequency: float | None = None, check_every: int = 20):
    """Roots of det A along a parameter path, by continuation checked against full solves.

    DERIVATION.md, "Root finding (roots.py)": along a parameter, full solves, gaps.

    The first value, every ``check_every``-th and the last are solved from
    scratch (:class:`RootFinder`); in between the roots are continued from
    the previous values (:class:`_Tracker`; a refused step is retried in
    halves, then that value is solved from scratch and the continuation
    restarts from it). At a full solve the continued roots are merged with
    the fresh ones (a continued root is a converged zero of det A, and the
    scan can miss one of a tight pair next to a pole that the continuation
    kept); fresh roots the continuation did not have (they entered the band,
    or an earlier scan missed them) are continued backwards to the previous
    full solve, and where that fails those values are solved from scratch.
    After a restart, the roots of every block that gained roots are continued
    backwards while that adds roots to the earlier values. The nutation mode
    is the one identified by the full solves (continued from the rigid body)
    and continued in between (through the origin at a stability limit:
    :meth:`_Tracker._origin_pair`).
    Details and the tests behind each rule: DERIVATION.md, "Root finding".

    Parameters
    ----------
    system : System
    path : str
        Parameter path (``spin_rate``, ``rods[*].bending_stiffness``, ...).
    values : array_like, shape (n,)
        Parameter values, SI units, in sweep order.
    max_frequency : float, optional
        Band, rad/s; default: that of the system at the last value.
    check_every : int
        Spacing of the full solves.

    Returns
    -------
    list of (roots, nutation Root, System), int
        Per value: the sorted roots (Im >= 0, ascending), the nutation root and
        the system (None at a value that could be solved neither by continuation
        nor from scratch: a gap; :func:`campbell` reports the reasons); and the
        number of values solved from scratch.

    Raises
    ------
    ConfigError
        Empty, non-finite or non-monotonic values, an unknown path, a band
        max_frequency that is not finite and positive, check_every < 1.
    NumericalError
        No value could be solved.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rows, solved, _, _, _ = _track(system, path, values, max_frequency, check_every)
    return rows, solved


def _track(system, path, values, max_frequency, check_every):
    """:func:`track_roots`, and per value the damped ImpedanceModel built there (for reuse)."""
    from ..paths import set_parameter

    values = _sweep_values(values, "track_roots", path)
    check_every = _check_every(check_every, "track_roots")
    try:
        systems = [set_parameter(system, path, float(v)) for v in values]
    except ConfigError:
        raise
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as err:
        raise ConfigError("path", f"track_roots: cannot set {path!r}: {err}") from None
    if max_frequency is None:
        max_frequency = RootFinder(systems[-1]).max_frequency
    max_frequency = _band(max_frequency, "track_roots")
    out = [None] * len(values)     # per value: (internal roots s, blocks, nutation index)
    models = [None] * len(values)  # per value: the damped model of its system
    solved = set()                 # values solved from scratch
    certificates = {}              # per value solved from scratch: its certificate (certify.py)

    gaps = {}                      # value index -> why it could not be solved

    def full(i):
        """A full solve at value i (certified); None (and a gap with its reason) where it fails."""
        try:
            finder = RootFinder(systems[i], max_frequency)
            finder.solve()  # certified: raises NumericalError if the root list is not complete
        except NumericalError as err:
            gaps.setdefault(i, str(err))
            return None
        gaps.pop(i, None)
        solved.add(i)
        cert = getattr(finder, "certificate", None)  # (none for a craft without rods)
        certificates[i] = cert.to_dict() if cert is not None else None
        models[i] = finder.damped
        return finder

    def advance(tracker, x_from, i, x_to, depth=0):
        # a refused step is retried in halves (intermediate values not reported), 3 levels
        sy = systems[i] if x_to == values[i] else set_parameter(system, path, float(x_to))
        res = tracker.step(sy, x_to)
        if res is not None and not isinstance(res, str) and x_to == values[i]:
            models[i] = tracker.model
        if res is not None or depth >= 3:
            return None if isinstance(res, str) else res
        x_mid = 0.5 * (x_from + x_to)
        if advance(tracker, x_from, i, x_mid, depth + 1) is None:
            return None
        return advance(tracker, x_mid, i, x_to, depth + 1)

    def state(tracker, res):
        s, nut = res
        return {"s": s.copy(), "undamped": 1j * np.abs(s.imag), "nutation": nut,
                "blocks": [tracker.blocks[w] for w in tracker.which]}

    def union(base, extra):
        """base's roots plus extra's roots that base lacks (same block, 1e-7); the new ones' indices."""
        merged = {k: (list(v) if k != "nutation" else v) for k, v in base.items()}
        new = []
        for j, (x, b) in enumerate(zip(extra["s"], extra["blocks"])):
            x_up = complex(x.real, abs(x.imag))
            if not any(bb == b and abs(complex(y.real, abs(y.imag)) - x_up) <= 1e-7 * abs(x_up)
                       for y, bb in zip(merged["s"], merged["blocks"])):
                for key in ("s", "undamped", "blocks"):
                    merged[key].append(extra[key][j])
                new.append(j)
        merged["s"], merged["undamped"] = np.array(merged["s"]), np.array(merged["undamped"])
        return merged, new

    def nutation_of(o):
        return complex(o["s"][o["nutation"]].real, abs(o["s"][o["nutation"]].imag)) if o["nutation"] >= 0 else None

    def same_root(a, b):
        a = complex(a.real, abs(a.imag))
        return b is not None and abs(a - b) <= 1e-7 * max(abs(b), 1e-300)

    def rescan(lo, hi):
        """Values lo..hi-1 solved from scratch (merged with the continued roots; their nutation)."""
        for k in range(lo, hi):
            if k not in solved and out[k] is not None:
                fk = full(k)
                if fk is not None:
                    out[k], _ = union(dict(fk.found), out[k])
                else:
                    gaps.pop(k, None)  # the continued roots stand

    def subset(found, idx):
        return {"s": found["s"][idx], "undamped": np.asarray(found["undamped"])[idx], "nutation": -1,
                "blocks": [found["blocks"][j] for j in idx]}

    tracker, last = None, -1
    for i in range(len(values)):
        if tracker is None:
            # the start, or after a gap: from scratch
            finder = full(i)
            if finder is not None:
                out[i] = dict(finder.found)
                tracker, last = _Tracker(finder, values[i]), i
            continue
        res = advance(tracker, values[i - 1], i, values[i])
        if not (i % check_every == 0 or i == len(values) - 1):
            if res is not None:
                out[i] = state(tracker, res)
                continue
            finder = full(i)
            if finder is None:
                tracker = None  # a gap: the sweep goes on from scratch at the next value
                continue
            out[i] = dict(finder.found)
            # the nutation identified afresh, continued one value back: another root than the
            # continued nutation there means the identity changed branch in between (a veering
            # with a rod mode): that stretch is identified by full solves
            if i - 1 > last and out[i]["nutation"] >= 0:
                probe = _Tracker(finder, values[i], found=subset(out[i], [out[i]["nutation"]]))
                r = probe.step(systems[i - 1], values[i - 1])
                if r is not None and not same_root(r[0][0], nutation_of(out[i - 1])):
                    rescan(last + 1, i)
            # a block with more roots than the continuation held: roots appeared (next to a
            # pole, where the earlier scan missed them, or from above the band); its roots are
            # continued backwards while that adds roots the earlier values lack
            held = Counter(tracker.blocks[w] for w in tracker.which)
            grown = [j for j, b in enumerate(out[i]["blocks"]) if Counter(out[i]["blocks"])[b] > held[b]]
            if grown:
                # (leniently: a root that cannot be continued, such as the nutation pair
                # meeting on the real axis at a stability limit, is dropped from this search)
                back = _Tracker(finder, values[i], found=subset(out[i], grown))
                for j in range(i - 1, last, -1):
                    r = back.step(systems[j], values[j], lenient=True)
                    if r is None:
                        break
                    out[j], added = union(out[j], state(back, r))
                    if not added:
                        break
            tracker, last = _Tracker(finder, values[i]), i
            continue
        # a full solve: the union of the fresh roots and the continued ones (the scan can
        # miss a root of a tight cluster next to a pole that the continuation kept)
        finder = full(i)
        if finder is None:
            if res is None:
                tracker = None
            else:
                # the checkpoint failed, the continued roots stand (not checked here)
                gaps.pop(i, None)
                out[i] = state(tracker, res)
            continue
        fresh = dict(finder.found)
        merged, _ = union(fresh, state(tracker, res)) if res is not None else (fresh, [])
        out[i] = merged
        # the continued nutation is not the one identified afresh (the identity changed
        # branch in between, at a veering with a rod mode): that stretch by full solves
        if res is not None and res[1] >= 0 and not same_root(res[0][res[1]], nutation_of(fresh)):
            rescan(last + 1, i)
        # fresh roots the continuation did not have (they entered the band, or the earlier
        # scan missed them): continued backwards to the previous full solve
        _, new = union(state(tracker, res), fresh) if res is not None else (None, list(range(len(fresh["s"]))))
        if new:
            back = _Tracker(finder, values[i], found=subset(fresh, new))
            for j in range(i - 1, last, -1):
                r = advance(back, values[j + 1], j, values[j]) if j not in solved else None
                if r is None:
                    for k in range(j, last, -1):
                        if k not in solved and out[k] is not None:
                            fk = full(k)
                            if fk is not None:
                                out[k], _ = union(dict(fk.found), out[k])
                            else:
                                gaps.pop(k, None)  # the continued roots stand
                    break
                out[j], _ = union(out[j], state(back, r))
        previous, tracker, last = tracker, _Tracker(finder, values[i], found=merged), i
        if res is not None:
            tracker.adopt(previous)
    if len(gaps) == len(values):
        raise NumericalError(f"no value of {path} could be solved; at {values[0]:g}: {gaps[0]}")
    rows = []
    for o, sy in zip(out, systems):
        if o is None:
            rows.append(None)
            continue
        roots = _roots_of(o["s"], o["nutation"], max_frequency)
        rows.append((roots, next(r for r in roots if r.kind == "nutation"), sy))
    gap_list = [{"value": float(values[i]), "reason": gaps[i]} for i in sorted(gaps)]
    certs = [{"value": float(values[i]), **certificates[i]} for i in sorted(certificates) if certificates[i]]
    return rows, len(solved), models, gap_list, certs


def _sweep_values(values, who, path):
    """The sweep's values as a 1-d float array; ConfigError (input) where they are unusable."""
    try:
        v = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(path, f"{who}: values must be numbers, got {values!r}") from None
    if v.ndim != 1 or v.size == 0:
        raise ConfigError(path, f"{who}: values must be a non-empty 1-d array, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ConfigError(path, f"{who}: values must be finite, got {v[~np.isfinite(v)][:3].tolist()}")
    d = np.diff(v)
    if v.size > 1 and not (np.all(d > 0) or np.all(d < 0)):
        raise ConfigError(path, f"{who}: values must be strictly monotonic (a sweep in one direction)")
    return v


def _check_every(check_every, who):
    try:
        k = int(check_every)
    except (TypeError, ValueError):
        raise ConfigError("check_every", f"{who}: must be an integer >= 1, got {check_every!r}") from None
    if k < 1 or k != check_every:
        raise ConfigError("check_every", f"{who}: must be an integer >= 1, got {check_every!r}")
    return k


def _band(max_frequency, who):
    try:
        w = float(max_frequency)
    except (TypeError, ValueError):
        raise ConfigError("max_frequency", f"{who}: must be a number, got {max_frequency!r}") from None
    if not np.isfinite(w) or w <= 0:
        raise ConfigError("max_frequency", f"{who}: must be finite and > 0 rad/s, got {max_frequency!r}")
    return w



def campbell(system, spin_rates, max_frequency: float | None = None, check_every: int = 20) -> CampbellResult:
    """Natural frequencies of ``system`` at each spin rate (rad/s), in a fixed band.

    DERIVATION.md, "Root finding (roots.py)": along a parameter. A spin rate
    that can be solved neither by continuation nor from scratch is a gap
    (``CampbellResult.gaps``, with its reason); the sweep goes on.

    Roots are continued from one spin rate to the next (:func:`track_roots`):
    the first, every ``check_every``-th and the last spin rate are solved
    from scratch (:func:`natural_frequencies`) and merged with the continued
    roots (roots new at a full solve are continued backwards); where a
    continuation step is refused, that spin rate is solved from scratch.

    Parameters
    ----------
    system : System
    spin_rates : array_like, rad/s
        In sweep order (usually ascending).
    max_frequency : float, optional
        Band, rad/s; default: that of the highest spin rate.
    check_every : int
        Spacing of the full solves (1: every spin rate from scratch).

    Returns
    -------
    CampbellResult
    """
    from ..paths import set_parameter

    speeds = _sweep_values(spin_rates, "campbell", "spin_rate")
    if np.any(speeds <= 0):
        raise ConfigError("spin_rate", "campbell: spin rates must be > 0 rad/s")
    check_every = _check_every(check_every, "campbell")
    if max_frequency is None:
        max_frequency = RootFinder(set_parameter(system, "spin_rate", speeds.max())).max_frequency
    max_frequency = _band(max_frequency, "campbell")
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rows, full_solves, models, gaps, certs = _track(system, "spin_rate", speeds, max_frequency, check_every)
    nutation, kept = [], []
    for k, (row, model) in enumerate(zip(rows, models)):
        if row is None:
            continue
        roots, nut, sy = row
        kept.append(k)
        nutation.append(NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                                     direction=nutation_direction(nut.s, model or ImpedanceModel(sy))))
    return CampbellResult(spin_rates=speeds[kept], roots=[rows[k][0] for k in kept], nutation=nutation,
                          full_solves=full_solves, gaps=gaps,
                          certificates=[{"spin_rate": c.pop("value"), **c} for c in certs])
