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
3. The nutation mode is the root whose mode shape is the hub's transverse
   rotation: the largest participation (:meth:`RootFinder.participation`),
   among the bracketed roots and the root continued from the rigid-body
   nutation of the rigid composite as the rods' elastic parts are switched on
   (scale 0 -> 1, poles fixed).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import NumericalError
from ..system import RADIAL
from .axial import cantilever_eigenvalues
from .model import ImpedanceModel


@dataclass
class Root:
    """One natural frequency.

    Attributes
    ----------
    s : complex
        Root of det A, rad/s (body frame); Im >= 0.
    kind : {"nutation", "rod", "other"}
    """

    s: complex
    kind: str = "rod"

    @property
    def frequency(self) -> float:
        """Body-frame frequency Im s, rad/s."""
        return float(self.s.imag)

    @property
    def growth_rate(self) -> float:
        """Re s, 1/s (positive: growing)."""
        return float(self.s.real)

    @property
    def damping_ratio(self) -> float:
        """-Re s / |s| (dimensionless)."""
        return float(-self.s.real / abs(self.s)) if self.s != 0 else 0.0

    def to_dict(self) -> dict:
        return {"s": [float(self.s.real), float(self.s.imag)], "frequency": self.frequency,
                "damping_ratio": self.damping_ratio, "kind": self.kind}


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

def decoupled_frequencies(system, count: int = 3) -> list:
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
    model = ImpedanceModel(system, damping_scale=0.0)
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
    """D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f), vectorised over s."""

    def __init__(self, model: ImpedanceModel, elastic_scale: float = 1.0):
        self.model = model
        self.elastic_scale = elastic_scale
        self.W = model.W
        self.free = model.system.translation == "free"
        self.n = len(model.dofs)
        # characteristic scale so that D is O(1)-ish: products of inertia-like entries
        J = model.system.mass_properties.inertia
        M = model.system.mass_properties.mass
        self._scale = (np.trace(J) / 3 * self.W) ** 3 * ((M * self.W) ** 3 if self.free else 1.0)

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        A = self.model.active(s, self.elastic_scale)
        # divide the Omega3~ and c3 columns by s (exact structural zeros at s = 0)
        cols = [2, 5] if self.free else [2]
        A = A.copy()
        for c in cols:
            A[..., :, c] /= np.where(s == 0, 1e-300, s)[..., None]
        d = np.linalg.det(A) / self._scale * self.W ** len(cols)
        if self.free:
            d = d / ((s * s + self.W ** 2) / self.W ** 2)
        return d


def _phase(n_dof: int) -> complex:
    # det of n x n at s = j omega is j^(n - 2) times real (after the two 1/s columns)
    return (-1j) ** (n_dof - 2)


def _band_grid(poles, wmax, n=200):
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
    f0, f1 = f(s0), f(s1)
    for _ in range(maxit):
        if f1 == f0:
            break
        s2 = s1 - f1 * (s1 - s0) / (f1 - f0)
        s0, f0 = s1, f1
        s1, f1 = s2, f(s2)
        if abs(s1 - s0) <= tol * max(abs(s1), 1e-300):
            return s1, True
    return s1, abs(f1) < 1e-10


class RootFinder:
    """Roots of D(s) for one system; see the module docstring."""

    def __init__(self, system, max_frequency: float | None = None):
        self.system = system
        self.W = system.spin_rate
        self.undamped = ImpedanceModel(system, damping_scale=0.0)
        self.damped_any = any(r.damping > 0 for r in system.rods)
        self.decoupled = decoupled_frequencies(system)
        self.poles = sorted(f for d in self.decoupled for f in d["frequencies"])
        J = system.mass_properties.inertia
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

    def _real_function(self, D, omega, on_axis=True):
        poles = np.array(self.poles)
        s = 1j * omega if on_axis else omega + 0j
        v = D(s) * (_phase(D.n) if on_axis else 1.0)
        w2 = -(s * s).real
        fac = np.prod((poles[None, :] ** 2 - np.atleast_1d(w2)[:, None]) / poles[None, :] ** 2, axis=1) \
            if len(poles) else 1.0
        return (v * fac).real, v

    def undamped_roots(self):
        D = CharacteristicFunction(self.undamped)
        out = []
        for on_axis in (True, False):
            grid = _band_grid(self.poles if on_axis else [], self.max_frequency)
            f, raw = self._real_function(D, grid, on_axis)
            if on_axis and len(grid):
                # real up to round-off, which grows next to the poles (A is huge there)
                far = np.ones(grid.size, bool)
                for p in self.poles:
                    far &= np.abs(grid - p) > 1e-6 * p
                ratio = np.abs(raw.imag[far]) / np.maximum(np.abs(raw[far]), 1e-300)
                if ratio.size and ratio.max() > 1e-7:
                    raise NumericalError("det A(j omega) of the undamped system is not real: "
                                         f"{ratio.max():.2e} relative at {grid[far][np.argmax(ratio)]:.6g} rad/s")
            g = lambda w: self._real_function(D, np.array([w]), on_axis)[0][0]
            for a, b, fa, fb in zip(grid[:-1], grid[1:], f[:-1], f[1:]):
                if fa * fb < 0:
                    r = scipy.optimize.brentq(g, a, b, xtol=1e-15 * b, rtol=4 * np.finfo(float).eps)
                    if on_axis and any(abs(r - p) <= 1e-9 * p for p in self.poles):
                        continue  # an uncoupled rod mode cancelling a repeated pole
                    out.append(1j * r if on_axis else r + 0j)
        return out

    # -- continuation ----------------------------------------------------------------------

    def continue_in_damping(self, s_undamped, steps=8):
        """Follow an undamped root to the configured damping; returns (s, converged).

        One secant solve at full damping first (light damping moves roots
        little); accepted when it converges within a tenth of |s| of the
        start, else the damping is stepped up in ``steps`` increments.
        """
        s0 = complex(s_undamped)
        if not self.damped_any:
            return s0, True
        full = CharacteristicFunction(ImpedanceModel(self.system, damping_scale=1.0))
        s, ok = _secant(full, s0, s0 * (1 + 1e-6) + 1e-9 * self.W)
        if ok and abs(s - s0) <= 0.1 * max(abs(s0), 1e-6 * self.W):
            return s, True
        s = s0
        for alpha in np.linspace(0, 1, steps + 1)[1:]:
            D = full if alpha == 1 else CharacteristicFunction(ImpedanceModel(self.system, damping_scale=alpha))
            s, ok = _secant(D, s, s * (1 + 1e-6) + 1e-9 * self.W)
        return s, ok

    def nutation_root(self, steps=16):
        """Continue the rigid-body nutation root in the elastic scale 0 -> 1 (undamped)."""
        s = self.rigid_nutation_frequency()
        if abs(s) < 1e-12 * self.W:
            s = 1e-6j * self.W
        for g in np.linspace(0, 1, steps + 1)[1:]:
            D = CharacteristicFunction(self.undamped, elastic_scale=g)
            s, ok = _secant(D, s, s * (1 + 1e-6) + 1e-9j * self.W)
            if not ok:
                raise NumericalError(f"nutation root lost in the continuation from the rigid body at "
                                     f"elastic scale {g:.3g} (last s = {s:.6g})")
        return s

    def direction(self, s, model) -> str:
        """Prograde/retrograde from the hub's null vector at the root (Im(Omega1 conj Omega2))."""
        if abs(s.imag) <= 1e-9 * abs(s):
            return "divergent"
        A = model.active(s)
        _, _, vh = np.linalg.svd(A)
        v = vh[-1].conj()
        return "prograde" if (v[0] * np.conj(v[1])).imag > 0 else "retrograde"

    def participation(self, s, model) -> float:
        """Hub transverse-rotation participation of the mode at root s (0..1-ish).

        ``|y^T G v| / |y^T A'(s) v|`` (v, y the right and left null vectors of
        A(s), G the rigid composite's inertia metric diag(I1, I2, I3, M, M, M),
        A' = dA/ds: exactly 1 for a rigid-body mode, small for a rod-dominated
        one), times the share of (Omega1, Omega2) in v's kinetic metric.
        """
        A = model.active(s)
        u, _, vh = np.linalg.svd(A)
        v, y = vh[-1].conj(), u[:, -1].conj()
        mp = self.system.mass_properties
        G = np.array([mp.inertia[0, 0], mp.inertia[1, 1], mp.inertia[2, 2]] + [mp.mass] * 3)[list(model.dofs)]
        h = 1e-6 * max(abs(s), 1e-3 * self.W)
        dA = (model.active(s + h) - model.active(s - h)) / (2 * h)
        P = abs(y @ (G * v)) / max(abs(y @ dA @ v), 1e-300)
        metric = G * np.abs(v) ** 2
        return float(P * (metric[0] + metric[1]) / metric.sum())

    def solve(self) -> FrequencyResult:
        undamped = self.undamped_roots()
        # the nutation mode: the root whose mode is the hub's transverse rotation, i.e. the
        # largest participation; the root continued from the rigid body is a candidate too
        try:
            cont = self.nutation_root()
            cont = complex(abs(cont.real), abs(cont.imag))
            if not any(abs(r - cont) <= 1e-8 * max(abs(cont), 1e-9 * self.W) for r in undamped):
                undamped.append(cont)
        except NumericalError:
            pass
        if not undamped:
            raise NumericalError(f"no root of det A below {self.max_frequency:g} rad/s: raise max_frequency")
        scores = [self.participation(r, self.undamped) for r in undamped]
        i_nut = int(np.argmax(scores))
        model = ImpedanceModel(self.system)
        result = []
        for i, r in enumerate(undamped):
            s, ok = self.continue_in_damping(r)
            if not ok:
                raise NumericalError(f"root continuation in damping did not converge from s = {r:.6g}")
            s = complex(s.real, abs(s.imag))
            result.append(Root(s, "nutation" if i == i_nut else "rod"))
        result.sort(key=lambda r: (r.s.imag, r.s.real))
        nut = next(r for r in result if r.kind == "nutation")
        mode = NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                            direction=self.direction(nut.s, model))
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
