"""Assembly of Kulla's impedance matrix A(s) (eq. 1, 2) and the zero-frequency stability test.

``A(s) v = f`` with v = (Omega1, Omega2, Omega3~, c1, c2, c3) the body-frame
angular-velocity perturbation (rad/s) and the velocity (m/s) of the body
point at the composite centre of mass, and f = (M1, M2, M3, K1, K2, K3) the
external moments about the composite centre of mass (N m) and forces (N) on
the hub, body components; s is the Laplace variable in the body frame
(rad/s). The mobility is A(s)^-1.

``A = A_rig + A_rot + sum A_rad + sum A_axi``: the rigid composite (every rod
as a rigid line and every tip mass included, eq. 24 generalised to I12), the
rotors (eq. 25), and the elastic parts of the rods (eq. 18 rotated by eq. 21,
and eq. 20a).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import NumericalError
from ..system import RADIAL, System
from .axial import axial_impedance
from .radial import RadialRodSolver, apply_coefficients, radial_coefficients

#: Active degrees of freedom (indices into the six) for free and fixed translation.
DOFS = {"free": (0, 1, 2, 3, 4, 5), "fixed": (0, 1, 2)}
NAMES_V = ("Omega1", "Omega2", "Omega3", "c1", "c2", "c3")
NAMES_F = ("M1", "M2", "M3", "K1", "K2", "K3")
_J2T = np.array([[0.0, -1.0], [1.0, 0.0]])


def rigid_impedance(system: System, s) -> np.ndarray:
    """A_rig (Kulla eq. 24) of the rigid composite, extended to I12.

    Linearised Euler equations ``J Omega' + Omega x J Omega`` about
    Omega = (0, 0, W) with the composite tensor J (J13 = J23 = 0) and
    ``M (c' + Omega x c)`` for the centre of mass.

    Returns
    -------
    ndarray, complex, shape np.shape(s) + (6, 6)
    """
    s = np.asarray(s, dtype=complex)
    W = system.spin_rate
    J = system.mass_properties.inertia
    M = system.mass_properties.mass
    I1, I2, I3, I12 = J[0, 0], J[1, 1], J[2, 2], J[0, 1]
    A = np.zeros(s.shape + (6, 6), dtype=complex)
    A[..., 0, 0] = s * I1 - W * I12
    A[..., 0, 1] = s * I12 + W * (I3 - I2)
    A[..., 1, 0] = s * I12 - W * (I3 - I1)
    A[..., 1, 1] = s * I2 + W * I12
    A[..., 2, 2] = s * I3
    A[..., 3, 3] = A[..., 4, 4] = A[..., 5, 5] = s * M
    A[..., 3, 4] = -W * M
    A[..., 4, 3] = W * M
    return A


def rotor_impedance(system: System) -> np.ndarray:
    """A_rot (Kulla eq. 25): the gyroscopic term of the rotors' relative momentum R.

    Returns
    -------
    ndarray, shape (6, 6), N m s
    """
    A = np.zeros((6, 6))
    A[0, 1] = system.rotor_momentum
    A[1, 0] = -system.rotor_momentum
    return A


def azimuth_transform(phi: float) -> np.ndarray:
    """T of eq. 21 for a rod at azimuth phi (rad): body = T @ rod-frame components, (6, 6)."""
    c, s = np.cos(phi), np.sin(phi)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T = np.zeros((6, 6))
    T[:3, :3] = R
    T[3:, 3:] = R
    return T


class ImpedanceRod(NamedTuple):
    """One rod of an :class:`ImpedanceModel` (a named record; unpacks as before).

    Attributes
    ----------
    kind : str
        "radial" or "axial".
    frame : RodFrame
        The rod in the body frame (index, eps, rho, tip mass ratio, ...).
    solver : RadialRodSolver or None
        The spectral solver of a radial rod (shared by equal rods); None for axial rods.
    mass : float
        Rod plus tip mass, kg.
    transform : ndarray, shape (6, 6), or None
        Radial rods: eq. 21's azimuth transformation; None for axial rods.
    """

    kind: str
    frame: object
    solver: object
    mass: float
    transform: object


class ImpedanceModel:
    """Kulla's exact model of one :class:`~spinstab.system.System`.

    Rod solvers (and their spectral operators) are built once and reused for
    every s, so repeated evaluations (root finding, sweeps) are cheap.

    Parameters
    ----------
    system : System
    damping_scale : float
        Multiplies every rod's retardation time (1: as configured; 0: the
        undamped system, used to continue roots from the imaginary axis).
    """

    def __init__(self, system: System, damping_scale: float = 1.0):
        self.system = system
        self.damping_scale = float(damping_scale)
        self.W = system.spin_rate
        self.dofs = DOFS[system.translation]
        self._rods = []
        solvers = {}  # equal rods (same eps, rho, beta, damping) share one solver and its Z
        for fr in system.rod_frames:
            rod = fr.rod
            mass = rod.mass + rod.tip_mass
            if rod.kind == RADIAL:
                key = (fr.epsilon, fr.rho, fr.tip_mass_ratio, rod.damping * self.damping_scale * self.W)
                if key not in solvers:
                    solvers[key] = RadialRodSolver(*key)
                self._rods.append(ImpedanceRod("radial", fr, solvers[key], mass, azimuth_transform(fr.phi)))
            else:
                self._rods.append(ImpedanceRod("axial", fr, None, mass, None))
        # A_rig + A_rot = A0 + s A1; the radial rods of one solver summed into one
        # coefficient tensor of eq. 18 (rotated by eq. 21): one product per evaluation
        rig0 = rigid_impedance(self.system, 0.0).real
        self._A0 = rig0 + rotor_impedance(system)
        self._A1 = rigid_impedance(self.system, 1.0).real - rig0
        groups = {}
        for kind, fr, solver, mass, T in self._rods:
            if kind == "radial":
                C = self._rod_coefficients(fr, mass, T)
                if id(solver) in groups:
                    groups[id(solver)][1] += C
                else:
                    groups[id(solver)] = [solver, C]
        self._radial_groups = list(groups.values())
        # equal axial rods (same eps, rho, tip ratio, damping, mass, length) summed: A is
        # affine in the direction sign d (A0 + d A1), so n rods with signs d_i give
        # n A(mean d) from one evaluation (opposite axial booms: one instead of two)
        axial = {}
        for kind, fr, _, mass, _ in self._rods:
            if kind != "radial":
                key = (fr.epsilon, fr.rho, fr.tip_mass_ratio, fr.rod.damping, mass, fr.rod.length)
                axial.setdefault(key, [fr, mass, 0, 0.0])
                axial[key][2] += 1
                axial[key][3] += fr.sign
        self._axial = [(fr, mass, n, d / n) for fr, mass, n, d in axial.values()]

    # -- matrices -----------------------------------------------------------------

    def _rod_coefficients(self, fr, mass, T):
        """Eq. 18's coefficient tensor of a radial rod, rotated to body axes by eq. 21 (T C T^T)."""
        return T @ radial_coefficients(mass, fr.rod.length, fr.h, self.W) @ T.T  # (matmul over the 8 x 4 terms)

    def rod_impedance(self, index: int, s) -> np.ndarray:
        """Elastic impedance of rod ``index`` in body axes, shape np.shape(s) + (6, 6)."""
        kind, fr, solver, mass, T = self._rods[index]
        s = np.asarray(s, dtype=complex)
        if kind == "radial":
            p = s / self.W
            return apply_coefficients(self._rod_coefficients(fr, mass, T), solver.z_integrals(p), p)
        return self._axial_impedance(fr, mass, s)

    def _axial_impedance(self, fr, mass, s, sign=None):
        rod = fr.rod
        return axial_impedance(s, self.W, fr.epsilon, fr.rho, fr.tip_mass_ratio,
                               rod.damping * self.damping_scale, mass, rod.length,
                               fr.sign if sign is None else sign)

    def matrix(self, s, elastic_scale: float = 1.0) -> np.ndarray:
        """The full 6x6 A(s) (free-translation form), shape np.shape(s) + (6, 6).

        ``elastic_scale`` multiplies the rods' elastic parts (0: the rigid
        composite; used to continue the nutation root from the rigid body).
        """
        s = np.asarray(s, dtype=complex)
        A = self._A0 + s[..., None, None] * self._A1
        if elastic_scale != 0.0:
            p = s / self.W
            for solver, C in self._radial_groups:
                try:
                    Z = solver.z_integrals(p)
                except NumericalError as err:
                    rods = [fr.index for kind, fr, sv, _, _ in self._rods if sv is solver]
                    sm = complex(np.ravel(s)[np.argmax(np.abs(np.ravel(s)))]) if np.size(s) else 0j
                    raise NumericalError(f"rod{'s' if len(rods) > 1 else ''} {', '.join(map(str, rods))}, "
                                         f"evaluating A at s = {sm:.4g} rad/s: {err}") from None
                A = A + elastic_scale * apply_coefficients(C, Z, p)
            for fr, mass, n, mean_sign in self._axial:
                A = A + (elastic_scale * n) * self._axial_impedance(fr, mass, s, mean_sign)
        return A

    @property
    def rods(self) -> tuple:
        """The rods as :class:`ImpedanceRod` records, in the system's rod order."""
        return tuple(self._rods)

    def active(self, s, elastic_scale: float = 1.0) -> np.ndarray:
        """A(s) on the active degrees of freedom (6 free, 3 fixed translation)."""
        A = self.matrix(s, elastic_scale)
        idx = np.array(self.dofs)
        return A[..., idx[:, None], idx[None, :]]

    # -- zero frequency ---------------------------------------------------------------

    def margin_matrix(self, A0=None) -> np.ndarray:
        """K (impedance/DERIVATION.md, "The margin matrix K and eq. 26a"), kg m^2, shape (2, 2), from A(0).

        A(0) restricted to (Omega1, Omega2) after eliminating (c1, c2) (free
        translation) equals W [[0, 1], [-1, 0]] K: the transverse moments of
        a spin vector tilted by (t1, t2) = (Omega1, Omega2)/W held fixed in
        the body. (Omega3~ and c3 have zero rows and columns at s = 0.)
        """
        A0 = self.matrix(0.0) if A0 is None else np.array(A0, dtype=complex)
        # A(0) is real (s = 0 is on the real axis); its imaginary part is round-off, which
        # grows with |A| next to a supercritical axial rod's pole: judged against |A(0)|
        if np.abs(A0.imag).max() > 1e-6 * np.abs(A0).max() or not np.all(np.isfinite(A0)):
            at_limit = [i for i, d in axial_subcriticality(self.system).items() if abs(d) < 1e-6]
            if at_limit:
                raise NumericalError(
                    f"axial rod{'s' if len(at_limit) > 1 else ''} {', '.join(map(str, at_limit))} "
                    "at its static stability limit (spin rate equal to its first bending frequency, "
                    "tip mass included): its static deflection, and so K, is unbounded; change the spin "
                    "rate or the rod's stiffness slightly")
            raise NumericalError(f"A(0) is not real: imaginary part {np.abs(A0.imag).max():.3g} "
                                 f"against entries up to {np.abs(A0).max():.3g}")
        A0 = A0.real
        rot, tr = slice(0, 2), slice(3, 5)  # (Omega1, Omega2), (c1, c2): the same entries as index lists
        S = A0[rot, rot]
        if self.system.translation == "free":
            S = S - A0[rot, tr] @ np.linalg.solve(A0[tr, tr], A0[tr, rot])
        K = _J2T @ S / self.W
        # symmetry checked against the inertia scale, not |K| (K vanishes at a stability
        # boundary), and against the rotational entries of A(0) / W (large near a pole)
        scale = max(np.trace(self.system.mass_properties.inertia), np.abs(A0[rot, rot]).max() / self.W)
        asym = abs(K[0, 1] - K[1, 0])
        if asym > 1e-9 * scale:
            raise NumericalError(f"margin matrix not symmetric (|K12 - K21| = {asym:.3g} kg m^2)")
        return 0.5 * (K + K.T)

    def supercritical_rods(self) -> list:
        """Indices of axial rods spinning at or above their first non-rotating bending frequency."""
        return [i for i, d in axial_subcriticality(self.system).items() if d <= 0.0]


# one definition in the core (the modal and exact models share it)
from ..derived import axial_subcriticality  # noqa: E402,F401


@dataclass
class StabilityResult:
    """Zero-frequency stability verdict (Kulla's criterion, with the supercritical-rod test).

    Attributes
    ----------
    stable : bool
        K positive definite and no axial rod supercritical: stable with any
        internal damping.
    margin : float
        Smallest eigenvalue of K, kg m^2 (negative: unstable).
    margin_matrix : ndarray, shape (2, 2)
        K, kg m^2.
    supercritical_rods : list of int
    """

    stable: bool
    margin: float
    margin_matrix: np.ndarray
    supercritical_rods: list = field(default_factory=list)
    method: str = "impedance"

    def to_dict(self) -> dict:
        return {"method": self.method, "stable": bool(self.stable), "margin": float(self.margin),
                "margin_matrix": np.asarray(self.margin_matrix).tolist(),
                "supercritical_rods": list(self.supercritical_rods)}


def impedance_matrix(system: System, s) -> np.ndarray:
    """Kulla's 6x6 impedance matrix A(s) (eq. 1, 2).

    Parameters
    ----------
    system : System
    s : complex or array_like of complex
        Laplace variable, rad/s, body frame (s = j omega on the frequency axis).

    Returns
    -------
    ndarray, complex, shape np.shape(s) + (6, 6)
        Rows (M1, M2, M3 in N m; K1, K2, K3 in N), columns (Omega1, Omega2,
        Omega3~ in rad/s; c1, c2, c3 in m/s). Always the free-translation
        form; with translation = "fixed" only ``A[..., :3, :3]`` applies.
    """
    return ImpedanceModel(system).matrix(s)


def margin_matrix(system: System) -> np.ndarray:
    """The 2x2 margin matrix K (impedance/DERIVATION.md), kg m^2 (see :meth:`ImpedanceModel.margin_matrix`)."""
    return ImpedanceModel(system).margin_matrix()


def stability(system: System, model: ImpedanceModel | None = None, A0=None) -> StabilityResult:
    """Stability with internal damping: K > 0 (eq. 26-28 generalised) and no supercritical rod.

    Parameters
    ----------
    system : System
    model : ImpedanceModel, optional
        Reuse an existing model of the same system.
    A0 : array_like, shape (6, 6), optional
        ``model.matrix(0.0)`` where the caller has evaluated it already (with other points).

    Returns
    -------
    StabilityResult
    """
    model = model or ImpedanceModel(system)
    K = model.margin_matrix(A0)
    margin = float(np.linalg.eigvalsh(K)[0])
    sup = model.supercritical_rods()
    return StabilityResult(stable=bool(margin > 0 and not sup), margin=margin, margin_matrix=K,
                           supercritical_rods=sup)
