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
   geometrically around every pole) bracket the roots, which Brent's method
   refines. Roots at a pole (rod modes that do not couple to the hub, whose
   zeros cancel poles of repeated rods) are not reported as roots. Real
   roots s > 0 (divergence of non-symmetric craft) are bracketed the same
   way on the real axis.
2. Damped system: every undamped root is continued in the damping scale
   0 -> 1 by secant iterations on D in the complex plane (a secant step
   approximates Newton's on log D, which is repelled by poles).
3. The nutation mode is the root continued from the rigid-body nutation of
   the rigid composite as the rods' elastic parts are switched on (scale
   0 -> 1, poles fixed; steps that jump or land on a mode without transverse
   hub rotation are refused and halved); if that fails, the root with the
   largest hub participation (:meth:`RootFinder.participation`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import NumericalError
from ..results import Root
from ..system import RADIAL
from .axial import cantilever_eigenvalues, damped_axial_poles
from .model import ImpedanceModel


@dataclass
class NutationMode:
    """The nutation mode: frequency (rad/s, body frame, >= 0), growth rate (1/s), direction."""

    frequency: float
    growth_rate: float
    direction: str  # "prograde" (with the spin), "retrograde", or "divergent" (real root)

    def to_dict(self) -> dict:
        return {"frequency": self.frequency, "growth_rate": self.growth_rate, "direction": self.direction}


@dataclass
class FrequencyResult:
    """Natural frequencies in a band, the nutation mode and the decoupled rod frequencies."""

    roots: list
    nutation: NutationMode
    decoupled: list
    max_frequency: float
    method: str = "impedance"

    def to_dict(self) -> dict:
        return {"method": self.method, "roots": [r.to_dict() for r in self.roots],
                "nutation": self.nutation.to_dict(), "decoupled": self.decoupled,
                "max_frequency": self.max_frequency}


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
    for kind, fr, solver, _, _ in model._rods:
        if kind == RADIAL:
            for plane in ("meridian", "equatorial"):
                out.append({"rod": fr.index, "plane": plane,
                            "frequencies": sorted((W * solver.decoupled(plane, count)).tolist())})
        else:
            rod = fr.rod
            wn = cantilever_eigenvalues(fr.tip_mass_ratio, count) ** 2 * np.sqrt(
                rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))
            freqs = sorted(np.concatenate([np.abs(wn - W), wn + W]).tolist())
            out.append({"rod": fr.index, "plane": "axial", "frequencies": freqs})
    return out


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
            d = p * np.logspace(-12, -0.5, 16)
            g += [p - d, p + d]
    g = np.concatenate(g)
    g = g[(g > 0) & (g <= wmax)]
    return np.unique(g)


def _secant(f, s0, s1, tol=1e-14, maxit=60):
    """Complex secant iterations from (s0, s1), vectorised: arrays of starts solve together.

    ``f(s, idx)`` evaluates the function of the starts ``idx`` (indices into
    the arrays) at the points s. Returns (s, converged) (arrays, or scalars
    for scalar input). A secant step approximates Newton's step on log f,
    which moves away from poles of f. Steps are limited to half the distance
    of the start from the origin (plus |s1 - s0|), so that a bad start
    cannot send an iterate to frequencies far outside the band.
    """
    scalar = np.ndim(s0) == 0
    s0 = np.atleast_1d(np.asarray(s0, dtype=complex)).copy()
    s1 = np.atleast_1d(np.asarray(s1, dtype=complex)).copy()
    everything = np.arange(s0.size)
    f0, f1 = f(s0, everything), f(s1, everything)
    start = s1.copy()
    done = np.zeros(s0.shape, bool)
    for _ in range(maxit):
        act = ~done & (f1 != f0) & np.isfinite(f1)
        if not act.any():
            break
        step = -f1[act] * (s1[act] - s0[act]) / (f1[act] - f0[act])
        limit = 0.5 * np.abs(start[act]) + np.abs(s1[act] - s0[act])
        big = np.abs(step) > limit
        step[big] *= limit[big] / np.abs(step[big])
        s2 = s1[act] + step
        s0[act], f0[act] = s1[act], f1[act]
        s1[act], f1[act] = s2, f(s2, everything[act])
        conv = np.abs(s1 - s0) <= tol * np.maximum(np.abs(s1), 1e-300)
        done |= act & conv
    # not reaching tol can be round-off in f: accepted when the last step was below 1e-9
    ok = done | (np.abs(f1) < 1e-10) | (np.abs(s1 - s0) <= 1e-9 * np.abs(s1))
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
        bb, ffb = c, fc
        a[act], b[act], fa[act], fb[act] = aa, bb, ffa, ffb
        done[act] = (np.abs(bb - aa) <= xtol * np.abs(bb)) | (fc == 0)
    return b


def _touching(g, x, f, maxit=40):
    """Zeros of real g that touch the axis without a sign change (double roots).

    Successive parabolic interpolation, vectorised over candidates: each row
    of x (k, 3) is a triple x0 < x1 < x2 of a local minimum of |g| with
    g(x0), g(x1), g(x2) of one sign (f, shape (k, 3)); ``g(x, idx)``
    evaluates candidates idx. Returns, per candidate, the minimiser if g
    vanishes there to 1e-9 of the triple's outer values, else NaN; and the
    brackets (candidate, a, b, g(a), g(b)) of pairs of sign changes found
    inside a triple (two close simple roots the scan did not separate).
    """
    brackets = []
    x, f = np.array(x, dtype=float), np.array(f, dtype=float)
    k = x.shape[0]
    scale = np.minimum(np.abs(f[:, 0]), np.abs(f[:, 2]))
    out = np.full(k, np.nan)
    act = np.ones(k, bool)
    for _ in range(maxit):
        idx = np.nonzero(act)[0]
        if not idx.size:
            break
        x0, x1, x2 = x[idx].T
        f0, f1, f2 = f[idx].T
        num = (x1 - x0) ** 2 * (f1 - f2) - (x1 - x2) ** 2 * (f1 - f0)
        den = (x1 - x0) * (f1 - f2) - (x1 - x2) * (f1 - f0)
        with np.errstate(divide="ignore", invalid="ignore"):
            xv = x1 - 0.5 * num / den
        # outside the triple or too close to x1: a golden step into the larger side
        wide = np.where(x2 - x1 > x1 - x0, x2, x0)
        bad = ~np.isfinite(xv) | (xv <= x0) | (xv >= x2) | (np.abs(xv - x1) < 1e-3 * np.abs(wide - x1))
        xv = np.where(bad, x1 + 0.381966 * (wide - x1), xv)
        fv = g(xv, idx)
        hit = np.abs(fv) <= 1e-9 * scale[idx]
        out[idx[hit]] = xv[hit]
        # keep the triple around the smallest |g|
        better = (np.abs(fv) < np.abs(f1)) & (fv * f1 > 0)
        right = xv > x1
        nx0 = np.where(better, np.where(right, x1, x0), np.where(right, x0, xv))
        nx1 = np.where(better, xv, x1)
        nx2 = np.where(better, np.where(right, x2, x1), np.where(right, xv, x2))
        nf0 = np.where(better, np.where(right, f1, f0), np.where(right, f0, fv))
        nf1 = np.where(better, fv, f1)
        nf2 = np.where(better, np.where(right, f2, f1), np.where(right, fv, f2))
        crossed = (fv * f1 <= 0) & ~hit
        for j in np.nonzero(crossed)[0]:  # two sign changes: one on each side of xv
            outer, fo = (x2[j], f2[j]) if right[j] else (x0[j], f0[j])
            brackets += [(idx[j], x1[j], xv[j], f1[j], fv[j]), (idx[j], xv[j], outer, fv[j], fo)]
        x[idx] = np.stack([nx0, nx1, nx2], axis=1)
        f[idx] = np.stack([nf0, nf1, nf2], axis=1)
        conv = (nx2 - nx0) <= 1e-12 * np.abs(nx1)
        act[idx[hit | crossed | conv]] = False
    return out, brackets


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
        self.decoupled = decoupled_frequencies(system, model=self.undamped)
        self.poles = sorted(f for d in self.decoupled for f in d["frequencies"])
        self._pole_array = np.array(self.poles, dtype=float)
        self._damped_pole_cache = {}
        wr = self.rigid_nutation_frequency()
        self.max_frequency = float(max_frequency) if max_frequency else float(
            max(3.0 * self.W, 2.0 * abs(wr)))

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

        The scan grids (imaginary axis, refined around every pole, and the
        real axis) are evaluated once for all decoupled blocks; brackets and
        touching candidates of all blocks are refined together.
        """
        self._dets = _BlockDeterminants(self.undamped, self.blocks)
        nb = len(self.blocks)
        brackets, triples = [], []
        for on_axis in (True, False):
            grid = _band_grid(self.poles if on_axis else [], self.max_frequency)
            if not grid.size:
                continue
            s = 1j * grid if on_axis else grid + 0j
            A = self.undamped.active(s)
            for bi, D in enumerate(self._dets.D):
                with np.errstate(divide="ignore", invalid="ignore"):
                    raw = D.from_matrix(s, A)
                f = self._real_values(raw, s, np.full(s.size, bi), on_axis)
                if on_axis:
                    self._check_real(raw, grid)
                for i in np.nonzero(f[:-1] * f[1:] < 0)[0]:
                    brackets.append((bi, on_axis, grid[i], grid[i + 1], f[i], f[i + 1]))
                # double roots (degenerate pairs of symmetric craft) touch zero without a sign
                # change: local minima of |f|, refined, that reach zero count twice
                a = np.abs(f)
                mins = np.nonzero((a[1:-1] < a[:-2]) & (a[1:-1] < a[2:]) & (f[:-2] * f[2:] > 0))[0] + 1
                for i in mins:
                    triples.append((bi, on_axis, grid[i - 1:i + 2], f[i - 1:i + 2]))

        def g_of(items):
            blk = np.array([it[0] for it in items], dtype=int)
            axis = np.array([it[1] for it in items], dtype=bool)

            def g(x, idx):
                s = np.where(axis[idx], 1j * x, x + 0j)
                return self._real_values(self._dets(s, blk[idx]), s, blk[idx], axis[idx])
            return g

        touching = []
        if triples:
            pts, extra = _touching(g_of(triples), [t[2] for t in triples], [t[3] for t in triples])
            touching = [(triples[i][0], triples[i][1], x) for i, x in enumerate(pts) if np.isfinite(x)]
            brackets += [(triples[j][0], triples[j][1], a, b, fa, fb) for j, a, b, fa, fb in extra]
        crossing = []
        if brackets:
            xs = _illinois(g_of(brackets), [b[2] for b in brackets], [b[3] for b in brackets],
                           [b[4] for b in brackets], [b[5] for b in brackets])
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
        """(undamped frequency, rod index in model._rods, plane) of every decoupled frequency."""
        table = []
        for entry, (rod_i, _) in zip(self._decoupled_by_rod(), enumerate(self.damped._rods)):
            for plane, freqs in entry:
                table += [(f, rod_i, plane) for f in freqs]
        return table

    def _damped_pole(self, wp, rod_i, plane):
        """The damped decoupled root s (rad/s, Im >= 0) of an undamped decoupled frequency wp."""
        key = (wp, rod_i, plane)
        if key in self._damped_pole_cache:
            return self._damped_pole_cache[key]
        kind, fr, solver, _, _ = self.damped._rods[rod_i]
        if kind == RADIAL:
            sp = self.W * solver.damped_pole(wp / self.W, plane)
        else:
            rod = fr.rod
            wn = cantilever_eigenvalues(fr.tip_mass_ratio, 3) ** 2 * np.sqrt(
                rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))
            cands = [c for w in wn for c in damped_axial_poles(w, self.W, rod.damping)]
            c = min(cands, key=lambda z: abs(complex(z.real, abs(z.imag)) - 1j * wp))
            sp = complex(c.real, abs(c.imag))
        self._damped_pole_cache[key] = sp
        return sp

    def damped_poles(self):
        """Pairs (undamped frequency, damped root s) of the decoupled rod frequencies (rad/s)."""
        return [(wp, self._damped_pole(wp, i, plane)) for wp, i, plane in self._pole_table()]

    def _decoupled_by_rod(self):
        by_rod = {}
        for d in self.decoupled:
            by_rod.setdefault(d["rod"], []).append((d["plane"], d["frequencies"]))
        return [by_rod[i] for i in sorted(by_rod)]

    def _pole_order(self, D, wp, side):
        """Effective order of the pole of the undamped D at j wp (0: not a pole), probed on one side."""
        d1, d2 = 1e-9 * wp, 1e-8 * wp
        a = abs(D(np.array([1j * (wp + side * d1)]))[0])
        b = abs(D(np.array([1j * (wp + side * d2)]))[0])
        return int(round(np.log10(a / b)))

    def _near_pole(self, r, block=None, steps=8):
        """Continue an undamped root lying close to a pole: the pole is factored out of D."""
        undampedD = CharacteristicFunction(self.undamped, block=block)
        # the nearest decoupled frequency that is a pole of this block's determinant (a
        # block sees only some rod planes: the c3 block, e.g., only meridian modes); the
        # damped poles are computed only for the frequencies this close to the root
        near = sorted({(wp, i, plane) for wp, i, plane in self._pole_table() if abs(1j * wp - r) <= 0.02 * abs(r)},
                      key=lambda q: abs(1j * q[0] - r))
        for wp, i, plane in near:
            k = self._pole_order(undampedD, wp, -1.0 if r.imag > wp else 1.0)
            if k >= 1:
                sp = self._damped_pole(wp, i, plane)
                break
        else:
            return None, False
        # 1. one solve at full damping with the exact damped pole factored out, from the
        #    damped pole shifted as the undamped root is shifted from its pole
        full = CharacteristicFunction(self.damped, block=block)
        guess = sp + (r - 1j * wp)
        x, ok = _secant(_plain(lambda z: full(z) * ((z - sp) / self.W) ** k), guess,
                        guess + 1e-3 * (r - 1j * wp))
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
        for i in np.nonzero(near)[0]:
            x, xok = self._near_pole(s0[i], blocks[i])
            if x is None:
                near[i] = False  # no pole of this block nearby: the regular path
            else:
                out[i], ok[i] = x, xok
        far = np.nonzero(~near)[0]
        if not far.size:
            return out, ok
        t0, wf = s0[far], which[far]
        # a root may move by at most a quarter of its distance to the nearest other root
        # (undamped roots and poles) in one solve, or it may have jumped to a neighbour
        others = np.concatenate([s0, 1j * poles])
        # (a double root's partner, within 1e-8, moves with it and does not count)
        sep = np.array([np.min(np.abs(others[np.abs(others - x) > 1e-8 * abs(x)] - x), initial=abs(x))
                        for x in t0])
        sep = np.maximum(sep, 1e-6 * self.W)
        full = _BlockDeterminants(self.damped, block_list)
        t, tok = _secant(lambda z, idx: full(z, wf[idx]), t0, t0 * (1 + 1e-6) + 1e-9 * self.W)
        good = tok & (np.abs(t - t0) <= 0.25 * sep)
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

        The rods' elastic parts are switched on gradually (poles stay fixed),
        from steps of 1/``steps`` with a linear predictor; intermediate roots
        are solved to 1e-10, the last one to 1e-14. A step is accepted when
        the secant solve converges, the root moves by less than 30% of its
        modulus from the prediction and the mode stays a transverse rotation
        of the hub (share >= 5%: not a spin-rate, axial or translation mode of
        a decoupled subsystem crossing its path); otherwise the step is halved.
        """
        s = self.rigid_nutation_frequency()
        if abs(s) < 1e-12 * self.W:
            s = 1e-6j * self.W
        g, dg = 0.0, 1.0 / steps
        g_prev, s_prev = None, None
        jumped = False
        while g < 1.0:
            g1 = min(1.0, g + dg)
            # linear predictor: carries the root across a crossing with a root of a
            # decoupled subsystem (there the secant alone may take either branch)
            guess = s if g_prev is None else s + (s - s_prev) * (g1 - g) / (g - g_prev)
            D = CharacteristicFunction(self.undamped, elastic_scale=g1)
            s1, ok = _secant(_plain(D), guess, guess * (1 + 1e-6) + 1e-9j * self.W,
                             tol=1e-14 if g1 == 1.0 else 1e-10)
            if ok and abs(s1 - guess) <= 0.3 * max(abs(s), 1e-3 * self.W):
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

    def solve(self) -> FrequencyResult:
        undamped = np.array(self.undamped_roots(), dtype=complex)
        # the nutation mode: the root continued from the rigid-body nutation as the rods'
        # elastic parts are switched on; if that continuation fails, the root with the
        # largest hub transverse-rotation participation
        try:
            cont = self.nutation_root()
            cont = complex(abs(cont.real), abs(cont.imag))
        except NumericalError:
            cont = None
        if cont is not None:
            dist = np.abs(undamped - cont) if undamped.size else np.array([np.inf])
            if dist.min() <= 1e-7 * max(abs(cont), 1e-9 * self.W):
                i_nut = int(np.argmin(dist))
            else:
                undamped = np.append(undamped, cont)
                self.root_blocks.append(next(b for b in self.blocks if 0 in b))
                i_nut = undamped.size - 1
        elif undamped.size:
            i_nut = int(np.argmax(self.participation(undamped, self.undamped)))
        else:
            raise NumericalError(f"no root of det A below {self.max_frequency:g} rad/s and the rigid-body "
                                 "nutation could not be continued: raise max_frequency")
        s_all, ok = self.continue_in_damping(undamped, self.root_blocks)
        if not np.all(ok):
            bad = undamped[~ok]
            raise NumericalError(f"root continuation in damping did not converge from s = {bad[:3]}")
        result = [Root(complex(x.real, abs(x.imag)), "nutation" if i == i_nut else "rod")
                  for i, x in enumerate(s_all)]
        result.sort(key=lambda r: (r.s.imag, r.s.real))
        nut = next(r for r in result if r.kind == "nutation")
        mode = NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                            direction=nutation_direction(nut.s, self.damped))
        return FrequencyResult(roots=result, nutation=mode, decoupled=self.decoupled,
                               max_frequency=self.max_frequency)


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
        direction) and ``decoupled`` (the poles, per rod and plane).
    """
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
    """

    spin_rates: np.ndarray
    roots: list
    nutation: list
    method: str = "impedance"

    def to_dict(self) -> dict:
        return {"method": self.method, "spin_rates": [float(w) for w in self.spin_rates],
                "roots": [[r.to_dict() for r in rs] for rs in self.roots],
                "nutation": [n.to_dict() for n in self.nutation]}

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


def campbell(system, spin_rates, max_frequency: float | None = None) -> CampbellResult:
    """Natural frequencies of ``system`` at each spin rate (rad/s), in a fixed band.

    Every spin rate is solved from scratch (:func:`natural_frequencies`):
    continuing roots from one spin rate to the next fails for the weakly
    coupled rod modes that sit next to poles moving with the spin, so the
    robust path is taken (about 0.1-0.3 s per spin rate for a few rods).

    Parameters
    ----------
    system : System
    spin_rates : array_like, rad/s
    max_frequency : float, optional
        Band, rad/s; default: that of the highest spin rate.

    Returns
    -------
    CampbellResult
    """
    from ..paths import set_parameter

    speeds = np.asarray(spin_rates, dtype=float)
    if speeds.ndim != 1 or speeds.size == 0 or np.any(~np.isfinite(speeds)) or np.any(speeds <= 0):
        raise NumericalError("campbell: spin rates must be a non-empty 1-d array of positive values")
    if max_frequency is None:
        max_frequency = RootFinder(set_parameter(system, "spin_rate", speeds.max())).max_frequency
    results = [natural_frequencies(set_parameter(system, "spin_rate", w), max_frequency) for w in speeds]
    return CampbellResult(spin_rates=speeds, roots=[r.roots for r in results],
                          nutation=[r.nutation for r in results])
