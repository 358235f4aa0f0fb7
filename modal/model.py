"""The N-mode truncated (assumed-modes) model of a spinning hub with elastic rods.

The linear equations of the hub's six velocities and the rods' modal
coordinates are derived from a Lagrangian of the whole system in Kulla's body
frame (origin at the composite centre of mass), independently of the
impedance matrices; the derivation, with its sign conventions, is in
``modal/DERIVATION.md``. In the notation used there, with the generalised
velocities ``y = (Omega1, Omega2, Omega3 - W, c1, c2, c3, qdot)`` and the
modal coordinates q (metres):

    Mbar ydot + Cbar y + Kbar q = [f; 0],     qdot = d q / dt,

``f = (M1, M2, M3, K1, K2, K3)`` the loads on the hub (moments about the
composite centre of mass, N m; forces, N). The hub rows reduce to Kulla's
eq. 22-25 for rigid rods and carry the elastic terms of eq. 13 (radial rods)
and eq. 14c-h (axial rods); the modal rows are the Galerkin projections of
eq. 9a/9b and 14a/14b (with tip masses, in-plane softening and Kelvin-Voigt
damping in the body frame).

The state space (python-control) has the states ``(y, q)``, the inputs f and
the outputs v = the hub velocities; its frequency response is the mobility,
the inverse of the N-mode impedance matrix A_N(s), which converges to Kulla's
A(s) (eq. 1, 2) as N grows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import ConfigError, NumericalError
from ..results import Root
from ..system import RADIAL, System, _choice
from .shapes import BASES, modal_integrals

HUB_VELOCITIES = ("Omega1", "Omega2", "Omega3", "c1", "c2", "c3")
HUB_LOADS = ("M1", "M2", "M3", "K1", "K2", "K3")
#: Machine epsilon used in the error bounds.
_U = np.finfo(float).eps
#: Safety factor of the first-order error bound of the refined nutation root.
ROOT_BOUND_FACTOR = 64.0
#: A Newton step below ``ROUNDING_STEP * u * max(|s|, spin rate)`` ends the refinement:
#: the iterate is at the rounding floor of det A~(s).
ROUNDING_STEP = 64.0
#: Default largest number of modes per bending plane accepted.
MAX_MODES = 200

E3 = np.array([0.0, 0.0, 1.0])


def skew(a) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ x == np.cross(a, x)``, shape (3, 3)."""
    a1, a2, a3 = a
    return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [-a2, a1, 0.0]])


SE3 = skew(E3)


def _cross(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow for single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
#: Maps (A(0)[0:2, 0:2]) to the margin matrix: K = P A0 / W (modal/DERIVATION.md).
_P = np.array([[0.0, -1.0], [1.0, 0.0]])


def _check_modes(modes) -> int:
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)):
        raise ConfigError("modes", f"must be an integer >= 1, got {modes!r}")
    modes = int(modes)
    if not 1 <= modes <= MAX_MODES:
        raise ConfigError("modes", f"must be between 1 and {MAX_MODES}, got {modes}")
    return modes


def _check_basis(basis) -> str:
    return _choice("basis", basis, BASES)


@dataclass(frozen=True)
class RodBlock:
    """Where one rod's modal coordinates sit and what its planes are.

    Attributes
    ----------
    index : int
        Rod index in ``System.rods``.
    kind : str
        "radial" or "axial".
    planes : tuple of str
        Names of the two bending planes: radial ("v" equatorial, "w"
        meridian), axial ("d1", "d2": deflection along body axes 1 and 2).
    directions : ndarray, shape (2, 3)
        Deflection unit vectors of the two planes, body axes.
    slices : tuple of slice
        Positions of the planes' N coordinates in q.
    eigenvalues : ndarray, shape (N,)
        Dimensionless eigenvalues of the basis, ``mu omega^2 l^4 / EI``.
    """

    index: int
    kind: str
    planes: tuple
    directions: np.ndarray
    slices: tuple
    eigenvalues: np.ndarray


@dataclass
class StabilityResult:
    """Stability verdict of the N-mode model (same rules as the exact model).

    Attributes
    ----------
    stable : bool
        ``margin_matrix`` positive definite and no supercritical rod.
    margin : float
        Smallest eigenvalue of the margin matrix, kg m^2.
    margin_matrix : ndarray, shape (2, 2)
        K_N, kg m^2 (the margin matrix K of modal/DERIVATION.md from the N-mode static condensation).
    supercritical_rods : list of int
        Rods whose own static stiffness in the rotating frame (clamped to a
        hub spinning about a fixed axis) is not positive definite.
    modes : int
    basis : str
    """

    stable: bool
    margin: float
    margin_matrix: np.ndarray
    supercritical_rods: list
    modes: int
    basis: str

    def to_dict(self) -> dict:
        return {"stable": bool(self.stable), "margin": float(self.margin),
                "margin_matrix": np.asarray(self.margin_matrix).tolist(),
                "supercritical_rods": list(self.supercritical_rods),
                "modes": self.modes, "basis": self.basis}


@dataclass
class NutationResult:
    """The nutation root of the N-mode model, refined to relative accuracy.

    Attributes
    ----------
    s : complex
        Root in the Laplace plane, rad/s, body frame (upper half plane).
    frequency : float
        Body-frame nutation frequency |Im s|, rad/s (>= 0, 0 for a real root).
    direction : str
        "prograde" when the hub's transverse angular velocity rotates in the
        body frame in the sense of the spin (+3), "retrograde" against it,
        "divergent" for a real root (the exact model's convention).
    growth_rate : float or None
        Re(s), 1/s; None when the numerics cannot support its sign
        (``|Re s| <= growth_rate_bound``), except for an undamped system,
        whose complex roots are exactly on the imaginary axis (0.0).
    growth_rate_bound : float
        First-order bound of the rounding error of Re(s), 1/s.
    resolved : bool
        Whether the sign of the growth rate is supported by the numerics.
    participation : float
        Share of the hub's transverse rotation in the mode's (block-diagonal)
        kinetic-energy norm, 0..1 (a diagnostic).
    plain_s : complex
        The nearest root from a plain eigenvalue call on the full state
        matrix, for comparison (nan when not computed).
    iterations : int
        Newton iterations of the refinement.
    """

    s: complex
    frequency: float
    direction: str
    growth_rate: float | None
    growth_rate_bound: float
    resolved: bool
    participation: float
    plain_s: complex
    iterations: int

    @property
    def signed_frequency(self) -> float:
        """Frequency, rad/s, > 0 prograde, < 0 retrograde, 0 divergent."""
        return {"prograde": 1.0, "retrograde": -1.0}.get(self.direction, 0.0) * self.frequency

    def to_dict(self) -> dict:
        return {"s": [self.s.real, self.s.imag], "frequency": float(self.frequency),
                "direction": self.direction, "growth_rate": None if self.growth_rate is None else float(self.growth_rate),
                "growth_rate_bound": float(self.growth_rate_bound), "resolved": bool(self.resolved),
                "participation": float(self.participation),
                "plain_s": [self.plain_s.real, self.plain_s.imag], "iterations": self.iterations}


#: One root of the N-mode model: the exact model's ``Root`` contract.
ModalRoot = Root


class ModalModel:
    """N-mode truncated model of a spinning hub with elastic rods.

    Parameters
    ----------
    system : System
    modes : int
        Number N of assumed modes per rod and bending plane (1..200).
    basis : {"cantilever", "rotating"}
        "cantilever": non-rotating clamped-free eigenfunctions with the tip
        mass (the practitioners' choice). "rotating": centrifugally stiffened
        flapwise eigenfunctions of each radial rod at the system's spin rate
        (used for both its planes); axial rods carry no tension and use the
        cantilever functions in both bases.

    Attributes
    ----------
    n : int
        Number of modal coordinates (2 N per rod).
    rods : list of RodBlock
    mass_matrix, velocity_matrix : ndarray, shape (h + n, h + n)
        Mbar and Cbar of the equations above (h = 6, or 3 with fixed
        translation), SI units.
    stiffness_matrix : ndarray, shape (h + n, n)
        Kbar (columns: q).
    modal_stiffness : ndarray, shape (n, n)
        K_q: elastic + centrifugal (geometric) - in-plane/axial softening,
        N/m (the rods' static stiffness in the rotating frame).
    """

    def __init__(self, system: System, modes: int = 4, basis: str = "cantilever"):
        if not isinstance(system, System):
            raise ConfigError("system", f"must be a System, got {type(system).__name__}")
        self.system = system
        self.modes = _check_modes(modes)
        self.basis = _check_basis(basis)
        self.fixed = system.fixed_translation
        self.hub = (0, 1, 2) if self.fixed else (0, 1, 2, 3, 4, 5)
        self.h = len(self.hub)
        self._assemble()
        self._ss = None

    def __repr__(self) -> str:
        s = self.system
        kinds = [r.kind for r in s.rods]
        rods = ", ".join(f"{kinds.count(k)} {k}" for k in ("radial", "axial") if k in kinds) or "no"
        return (f"ModalModel({s.name or 'unnamed system'!s}: {self.modes} modes per rod and plane, "
                f"{self.basis} basis, {rods} rods, {self.n} modal coordinates, spin {s.spin_rate:g} rad/s, "
                f"{'fixed' if self.fixed else 'free'} translation)")

    # ------------------------------------------------------------------ assembly
    def _assemble(self):
        sysm, N = self.system, self.modes
        W, R = sysm.spin_rate, sysm.rotor_momentum
        mp = sysm.mass_properties
        J0, Mtot = np.array(mp.inertia, dtype=float), mp.mass
        self.J0, self.total_mass = J0, Mtot
        frames = sysm.rod_frames
        n = 2 * N * len(frames)
        self.n = n
        Mqq, Kel, Kq, Dq, G = (np.zeros((n, n)) for _ in range(5))
        S, L, Jv = (np.zeros((n, 3)) for _ in range(3))
        names_q = []
        rods = []
        for k, fr in enumerate(frames):
            rod = fr.rod
            l, mu, EI, m = rod.length, rod.mass_per_length, rod.bending_stiffness, rod.tip_mass
            radial = rod.kind == RADIAL
            e, p0 = np.asarray(fr.direction, float), np.asarray(fr.root_position, float)
            if radial:
                dirs = np.array([_cross(E3, e), E3])
                planes = ("v", "w")
            else:
                dirs = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
                planes = ("d1", "d2")
            mi = modal_integrals(N, self.basis, float(fr.tip_mass_ratio), float(fr.rho),
                                 float(mu * W ** 2 * l ** 4 / EI), radial)
            a = mu * l * mi.first               # int phi dm, kg
            c = mu * l ** 2 * mi.second         # int s phi dm, kg m
            Mr = mu * l * mi.mass               # kg
            Ke = EI / l ** 3 * mi.elastic       # N/m
            Kg = mu * W ** 2 * l * mi.geometric  # N/m
            base = 2 * N * k
            sl = tuple(slice(base + p * N, base + (p + 1) * N) for p in range(2))
            rods.append(RodBlock(k, rod.kind, planes, dirs, sl, mi.eigenvalues))
            for p in range(2):
                b = dirs[p]
                names_q += [f"rod{k}.{planes[p]}{i + 1}" for i in range(N)]
                S[sl[p]] = np.outer(a, b)
                L[sl[p]] = np.outer(a, _cross(p0, b)) + np.outer(c, _cross(e, b))
                Jv[sl[p]] = (np.outer(a, 2 * (p0 @ b) * E3 - p0[2] * b - b[2] * p0)
                             + np.outer(c, -e[2] * b - b[2] * e))
                for pp in range(2):
                    bb = dirs[pp]
                    dot, dotp = b @ bb, b[:2] @ bb[:2]
                    gyro = E3 @ _cross(b, bb)
                    blk = np.s_[sl[p], sl[pp]]
                    Mqq[blk] = dot * Mr
                    Kel[blk] = dot * Ke
                    Kq[blk] = dot * (Ke + Kg) - W ** 2 * dotp * Mr
                    Dq[blk] = rod.damping * dot * Ke
                    G[blk] = gyro * Mr
        self.rods = rods
        self.modal_mass, self.modal_elastic, self.modal_stiffness = Mqq, Kel, Kq
        self.modal_damping, self.modal_gyro = Dq, G
        self.first_moments, self.angular_couplings, self.inertia_couplings = S, L, Jv
        self.coordinate_names = names_q

        # generalised velocities y = (Omega~, c, qdot), hub part first
        I3 = J0[2, 2]
        Mbar = np.zeros((6 + n, 6 + n))
        Cbar = np.zeros((6 + n, 6 + n))
        Kbar = np.zeros((6 + n, n))
        Mbar[:3, :3] = J0
        Mbar[3:6, 3:6] = Mtot * np.eye(3)
        Mbar[:3, 6:] = L.T
        Mbar[6:, :3] = L
        Mbar[3:6, 6:] = S.T
        Mbar[6:, 3:6] = S
        Mbar[6:, 6:] = Mqq
        Cbar[:3, :3] = W * SE3 @ J0 - (W * I3 + R) * SE3
        Cbar[:3, 6:] = W * (Jv.T + SE3 @ L.T)
        Cbar[3:6, 3:6] = Mtot * W * SE3
        Cbar[3:6, 6:] = 2 * W * SE3 @ S.T
        Cbar[6:, :3] = -W * Jv
        Cbar[6:, 3:6] = W * S @ SE3
        Cbar[6:, 6:] = Dq - 2 * W * G
        Kbar[:3] = W ** 2 * SE3 @ Jv.T
        Kbar[3:6] = W ** 2 * SE3 @ SE3 @ S.T
        Kbar[6:] = Kq
        keep = list(self.hub) + list(range(6, 6 + n))
        self.mass_matrix = Mbar[np.ix_(keep, keep)]
        self.velocity_matrix = Cbar[np.ix_(keep, keep)]
        self.stiffness_matrix = Kbar[keep]
        # the s^0 part of the columns Omega3 and c3 vanishes by the equilibrium
        # (I13 = I23 = 0, rods through the spin axis); drop round-off there
        for col in ([2] if self.fixed else [2, 5]):
            self.velocity_matrix[:, col] = 0.0

    # ------------------------------------------------------------ state space
    @property
    def state_names(self) -> list:
        hub = [HUB_VELOCITIES[i] for i in self.hub]
        return hub + [f"{q}_dot" for q in self.coordinate_names] + list(self.coordinate_names)

    def state_matrices(self):
        """``(A, B, C, D)`` of the first-order form ``x = (y, q)``.

        Returns
        -------
        A : ndarray, shape (h + 2n, h + 2n)
        B : ndarray, shape (h + 2n, h)
        C : ndarray, shape (h, h + 2n)
        D : ndarray, shape (h, h)
        """
        h, n = self.h, self.n
        m = h + n
        try:
            cho = scipy.linalg.cho_factor(self.mass_matrix)
        except np.linalg.LinAlgError as exc:
            raise NumericalError(f"mass matrix of the {self.modes}-mode model not positive "
                                 f"definite: {exc}; the assumed modes are nearly dependent at this "
                                 "count: try fewer modes") from exc
        A = np.zeros((m + n, m + n))
        A[:m, :m] = -scipy.linalg.cho_solve(cho, self.velocity_matrix)
        A[:m, m:] = -scipy.linalg.cho_solve(cho, self.stiffness_matrix)
        A[m:, h:m] = np.eye(n)
        F = np.zeros((m, h))
        F[:h] = np.eye(h)
        B = np.zeros((m + n, h))
        B[:m] = scipy.linalg.cho_solve(cho, F)
        C = np.zeros((h, m + n))
        C[:, :h] = np.eye(h)
        return A, B, C, np.zeros((h, h))

    def state_space(self):
        """The python-control ``StateSpace`` of the model.

        Inputs ``M1, M2, M3, K1, K2, K3`` (N m about the composite centre of
        mass, N; body axes), outputs ``Omega1, Omega2, Omega3, c1, c2, c3``
        (rad/s, ``Omega3`` is the perturbation ``Omega3 - W``; m/s), states
        the outputs, the modal velocities ``rod<k>.<plane><i>_dot`` (m/s) and
        the modal coordinates ``rod<k>.<plane><i>`` (m). With fixed
        translation only the first three inputs and outputs.
        """
        if self._ss is None:
            import control

            A, B, C, D = self.state_matrices()
            self._ss = control.ss(A, B, C, D, states=self.state_names,
                                  inputs=[HUB_LOADS[i] for i in self.hub],
                                  outputs=[HUB_VELOCITIES[i] for i in self.hub],
                                  name=f"modal{self.modes}")
        return self._ss

    def poles(self) -> np.ndarray:
        """All poles (python-control ``poles``), rad/s, body frame.

        A plain eigenvalue call on the full state matrix: absolute accuracy
        ~ machine epsilon times the largest modal frequency squared; use
        :meth:`nutation` for the small nutation root.
        """
        import control

        return np.asarray(control.poles(self.state_space()))

    # ------------------------------------------------------------ frequency domain
    def _blocks(self, s):
        """D_hh(s), H(s), Z(s), G(s) of the condensed form (see DERIVATION.md)."""
        h = self.h
        Mb, Cb, Kb = self.mass_matrix, self.velocity_matrix, self.stiffness_matrix
        Dhh = s * Mb[:h, :h] + Cb[:h, :h]
        H = s * s * Mb[:h, h:] + s * Cb[:h, h:] + Kb[:h]
        Z = s * s * Mb[h:, h:] + s * Cb[h:, h:] + Kb[h:]
        G = s * Mb[h:, :h] + Cb[h:, :h]
        return Dhh, H, Z, G

    def impedance(self, s) -> np.ndarray:
        """N-mode impedance matrix A_N(s), the counterpart of Kulla's A (eq. 1).

        Parameters
        ----------
        s : complex or array_like
            Laplace variable, rad/s (body frame).

        Returns
        -------
        ndarray, complex, shape ``np.shape(s) + (h, h)``
            ``A_N(s) v = f`` with v = (Omega1, Omega2, Omega3 - W, c1, c2,
            c3), f = (M1, M2, M3, K1, K2, K3); h = 6, or 3 with fixed
            translation.
        """
        s_arr = np.asarray(s, dtype=complex)
        out = np.empty(s_arr.shape + (self.h, self.h), dtype=complex)
        for idx in np.ndindex(s_arr.shape):
            Dhh, H, Z, G = self._blocks(complex(s_arr[idx]))
            if self.n:
                try:
                    out[idx] = Dhh - H @ np.linalg.solve(Z, G)
                except np.linalg.LinAlgError as exc:
                    raise NumericalError(f"s = {complex(s_arr[idx])} is a decoupled rod frequency of "
                                         f"the {self.modes}-mode model") from exc
            else:
                out[idx] = Dhh
        return out

    def mobility(self, s) -> np.ndarray:
        """Frequency response of the state space at s: the mobility A_N(s)^-1.

        Parameters
        ----------
        s : complex or array_like
            Laplace variable, rad/s.

        Returns
        -------
        ndarray, complex, shape ``np.shape(s) + (h, h)``
            Hub velocities (rad/s, m/s) per unit load (N m, N).
        """
        s_arr = np.asarray(s, dtype=complex)
        ss = self.state_space()
        out = np.empty(s_arr.shape + (self.h, self.h), dtype=complex)
        for idx in np.ndindex(s_arr.shape):
            out[idx] = np.asarray(ss(complex(s_arr[idx]), squeeze=False))[:, :]
        return out

    # ------------------------------------------------------------ zero frequency
    def margin_matrix(self) -> np.ndarray:
        """Margin matrix K_N (modal/DERIVATION.md), kg m^2, shape (2, 2).

        Static condensation (s = 0) of the modal coordinates and, with free
        translation, of c1, c2; Omega3 and c3 decouple at s = 0. With
        ``A0`` the condensed (Omega1, Omega2) block, ``K_N = P A0 / W``,
        ``P = [[0, -1], [1, 0]]``, so that the rigid case gives
        ``[[I3 - I1, -I12], [-I12, I3 - I2]] + R/W``.
        """
        W, h = self.system.spin_rate, self.h
        sel = [0, 1] if self.fixed else [0, 1, 3, 4]
        Cb, Kb = self.velocity_matrix, self.stiffness_matrix
        A0 = Cb[np.ix_(sel, sel)]
        if self.n:
            Kq = Kb[h:]
            try:
                lu = scipy.linalg.lu_factor(Kq, check_finite=True)
            except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover
                raise NumericalError(f"modal stiffness singular ({self.modes} modes): {exc}; a rod at its "
                                     "static stability limit: move the parameter slightly") from exc
            if np.any(np.abs(np.diag(lu[0])) < 1e3 * _U * np.abs(np.diag(Kq)).max()):
                raise NumericalError(f"modal stiffness of the {self.modes}-mode model is singular "
                                     "(a rod at its static stability limit): margin undefined; move the "
                                     "parameter slightly off the limit")
            A0 = A0 - Kb[np.ix_(sel, range(self.n))] @ scipy.linalg.lu_solve(lu, Cb[h:][:, sel])
        if not self.fixed:
            A0 = A0[:2, :2] - A0[:2, 2:] @ np.linalg.solve(A0[2:, 2:], A0[2:, :2])
        K = _P @ A0 / W
        return 0.5 * (K + K.T)

    def margin_asymmetry(self) -> float:
        """Relative antisymmetric part of the unsymmetrised K_N (a self-check)."""
        W, h = self.system.spin_rate, self.h
        sel = [0, 1] if self.fixed else [0, 1, 3, 4]
        Cb, Kb = self.velocity_matrix, self.stiffness_matrix
        A0 = Cb[np.ix_(sel, sel)]
        if self.n:
            A0 = A0 - Kb[np.ix_(sel, range(self.n))] @ np.linalg.solve(Kb[h:], Cb[h:][:, sel])
        if not self.fixed:
            A0 = A0[:2, :2] - A0[:2, 2:] @ np.linalg.solve(A0[2:, 2:], A0[2:, :2])
        K = _P @ A0 / W
        return float(abs(K[0, 1] - K[1, 0]) / np.abs(K).max())

    def supercritical_rods(self) -> list:
        """Rods whose static stiffness in the rotating frame is not positive definite.

        For each rod the block of K_q (elastic + centrifugal - softening);
        an axial rod is supercritical when W exceeds its first (N-mode)
        non-rotating bending frequency. Radial rods never are.
        """
        out = []
        for rb in self.rods:
            idx = np.r_[rb.slices[0], rb.slices[1]]
            Kr = self.modal_stiffness[np.ix_(idx, idx)]
            Mr = self.modal_mass[np.ix_(idx, idx)]
            if scipy.linalg.eigh(Kr, Mr, eigvals_only=True)[0] <= 0:
                out.append(rb.index)
        return out

    def rod_static_indicator(self) -> float:
        """Smallest ``lambda_min(K_q,rod, M_rod)`` over rods, 1/s^2 (inf without rods).

        Positive when no rod is supercritical; continuous in the parameters
        (used to locate supercritical boundaries).
        """
        vals = [np.inf]
        for rb in self.rods:
            idx = np.r_[rb.slices[0], rb.slices[1]]
            vals.append(scipy.linalg.eigh(self.modal_stiffness[np.ix_(idx, idx)],
                                          self.modal_mass[np.ix_(idx, idx)], eigvals_only=True)[0])
        return float(min(vals))

    def stability(self) -> StabilityResult:
        """Stability verdict: K_N positive definite and no supercritical rod."""
        K = self.margin_matrix()
        lam = np.linalg.eigvalsh(K)
        sup = self.supercritical_rods()
        return StabilityResult(stable=bool(lam[0] > 0 and not sup), margin=float(lam[0]),
                               margin_matrix=K, supercritical_rods=sup, modes=self.modes,
                               basis=self.basis)

    # ------------------------------------------------------------ decoupled rods
    def decoupled_frequencies(self, rod: int, damped: bool = False) -> np.ndarray:
        """Decoupled natural frequencies of one rod (hub spinning about a fixed axis).

        Parameters
        ----------
        rod : int
            Rod index.
        damped : bool
            Include the Kelvin-Voigt damping (then complex roots).

        Returns
        -------
        ndarray
            Undamped: the 2N body-frame frequencies, rad/s, ascending
            (radial: flapwise and in-plane interleaved by value; axial: the
            pairs omega_n - W, omega_n + W). Damped: the roots s with
            Im s >= 0, rad/s.
        """
        rb = next((r for r in self.rods if r.index == rod), None)
        if rb is None:
            raise ConfigError("rod", f"no rod with index {rod}")
        idx = np.r_[rb.slices[0], rb.slices[1]]
        ix = np.ix_(idx, idx)
        M, K = self.modal_mass[ix], self.modal_stiffness[ix]
        C = -2 * self.system.spin_rate * self.modal_gyro[ix]
        if damped:
            C = C + self.modal_damping[ix]
        m = len(idx)
        Aq = np.block([[np.zeros((m, m)), np.eye(m)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
        ev = np.linalg.eigvals(Aq)
        if damped:
            ev = ev[ev.imag >= 0]
            return ev[np.argsort(np.abs(ev))]
        w = np.sort(np.abs(ev.imag[ev.imag > -1e-12 * np.abs(ev).max()]))
        return w[-m:] if len(w) >= m else w

    # ------------------------------------------------------------ nutation root
    def _reduced(self, s, derivative=False, scale=1.0, error=False):
        """A~(s): A_N(s) with the Omega3 and c3 columns divided by s.

        Those columns are exactly proportional to s (the spin-rate and axial
        translation perturbations are neutral), so A~ has the same roots as
        det A_N(s) without the two trivial roots at the origin. Returns
        ``(A~, dA~/ds, E)`` with E a componentwise bound on the magnitudes
        entering A~ (for the rounding-error estimate). ``scale`` multiplies
        the rods' part ``H Z^-1 G`` (elastic-coupling continuation).
        """
        h = self.h
        Mb, Cb, Kb = self.mass_matrix, self.velocity_matrix, self.stiffness_matrix
        cols = [2] if self.fixed else [2, 5]
        Dhh, H, Z, G = self._blocks(s)
        dD = Mb[:h, :h].astype(complex).copy()
        dG = Mb[h:, :h].astype(complex).copy()
        Dhh = Dhh.copy()
        G = G.copy()
        for c in cols:
            Dhh[:, c] = Mb[:h, c]
            G[:, c] = Mb[h:, c]
            dD[:, c] = 0.0
            dG[:, c] = 0.0
        if self.n == 0:
            return Dhh, dD, np.abs(Dhh)
        lu = scipy.linalg.lu_factor(Z)
        ZG = scipy.linalg.lu_solve(lu, G)
        if scale != 1.0:
            H = scale * H
        At = Dhh - H @ ZG
        if not derivative:
            return At, None, None
        dH = scale * (2 * s * Mb[:h, h:] + Cb[:h, h:])
        dZ = 2 * s * Mb[h:, h:] + Cb[h:, h:]
        dA = dD - dH @ ZG + H @ scipy.linalg.lu_solve(lu, dZ @ ZG - dG)
        if not error:
            return At, dA, None
        Zi = scipy.linalg.lu_solve(lu, np.eye(self.n))
        E = np.abs(Dhh) + np.abs(H) @ np.abs(Zi) @ (np.abs(Z) @ np.abs(ZG) + np.abs(G))
        return At, dA, E

    def refine_root(self, s0: complex, maxiter: int = 60, scale: float = 1.0, real: bool = False,
                    bound: bool = True):
        """Newton refinement of a root of det A~(s) (see :meth:`_reduced`).

        Parameters
        ----------
        s0 : complex
            Starting estimate, rad/s.
        maxiter : int
        scale : float
            Elastic-coupling scale g of ``A~_g`` (1: the model itself).
        real : bool
            Keep the iterates on the real axis (real roots).
        bound : bool
            Compute the error bound and null vector (else None).

        Returns
        -------
        s : complex
            The root, rad/s.
        bound : float or None
            First-order bound of its rounding error, rad/s: ``64 u |y|^T E
            |x| / |y^H A~' x|`` with x, y the right and left null vectors.
        x : ndarray or None
            Right null vector (Omega1, Omega2, theta3[, c1, c2, z3]).
        iterations : int

        Raises
        ------
        NumericalError
            No convergence in ``maxiter`` steps.
        """
        s = complex(s0.real, 0.0) if real else complex(s0)
        W = self.system.spin_rate
        hist = []
        it = 0
        for it in range(1, maxiter + 1):
            At, dA, _ = self._reduced(s, derivative=True, scale=scale)
            try:
                t = np.trace(np.linalg.solve(At, dA))
            except np.linalg.LinAlgError:
                break  # exactly singular: s is a root
            if t == 0 or not np.isfinite(t):
                break
            delta = -1.0 / t
            if real:
                delta = complex(delta.real, 0.0)
            s = s + delta
            hist.append(abs(delta))
            if abs(delta) <= 4 * _U * max(abs(s), 1e-300) or abs(delta) < 1e-300:
                break
            if abs(delta) <= ROUNDING_STEP * _U * max(abs(s), W):
                # At the rounding floor: the iterates now wander by a few ulps of
                # |s| (the step of SciSpin-1's 2-mode root settles at 1.8e-16
                # rad/s on |s| = 0.084, above 4 u |s| = 7.5e-17).  The step left
                # is far below the rounding-error bound of the root.
                break
            if len(hist) > 4 and hist[-1] >= hist[-2] >= hist[-3] and hist[-1] <= 1e-10 * W:
                break  # stagnated at rounding level
        else:
            raise NumericalError(f"Newton refinement of the nutation root did not converge in "
                                 f"{maxiter} iterations from s0 = {s0} ({self.modes} modes, "
                                 f"basis {self.basis}, elastic scale {scale:g}); last step "
                                 f"{hist[-1] if hist else 0:g} rad/s; try another mode count or basis")
        if not bound:
            return s, None, None, it
        At, dA, E = self._reduced(s, derivative=True, scale=scale, error=True)
        U, sv, Vh = np.linalg.svd(At)
        x, y = Vh[-1].conj(), U[:, -1]
        den = abs(y.conj() @ dA @ x)
        bnd = ROOT_BOUND_FACTOR * _U * float(np.abs(y) @ E @ np.abs(x)) / max(den, 1e-300)
        return s, bnd, x, it

    def _participation(self, vecs):
        """Transverse hub rotation's share of the block-diagonal kinetic-energy norm, 0..1.

        ``(Omega_perp^H J_perp Omega_perp) / (Omega^H J0 Omega + M |c|^2 +
        qdot^H M_qq qdot)`` for each column of ``vecs`` (generalised
        velocities y first).
        """
        h, m = self.h, self.h + self.n
        Y = vecs[:m]
        Mb = self.mass_matrix
        blocks = [slice(0, 3), slice(3, h), slice(h, m)] if h == 6 else [slice(0, 3), slice(h, m)]
        tot = sum(np.real(np.einsum("ij,ik,kj->j", Y[b].conj(), Mb[b, b], Y[b])) for b in blocks)
        hub = np.real(np.einsum("ij,ik,kj->j", Y[:2].conj(), Mb[:2, :2], Y[:2]))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(tot > 0, hub / tot, 0.0)

    def _hub_share(self, vecs):
        """Share of all six (three) hub velocities in the block-diagonal kinetic-energy norm."""
        h, m = self.h, self.h + self.n
        Y = vecs[:m]
        Mb = self.mass_matrix
        hub = np.real(np.einsum("ij,ik,kj->j", Y[:h].conj(), np.diag(np.diag(Mb[:h, :h])), Y[:h]))
        rods = np.real(np.einsum("ij,ik,kj->j", Y[h:].conj(), Mb[h:, h:], Y[h:]))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(hub + rods > 0, hub / (hub + rods), 0.0)

    def _null_vector(self, s, scale):
        """Unit right null vector of A~_g(s) (smallest singular vector)."""
        At = self._reduced(s, scale=scale)[0]
        return np.linalg.svd(At)[2][-1].conj()

    def _mode_vector(self, s, x):
        """Full generalised-velocity vector y of the mode with reduced null vector x."""
        h = self.h
        cols = [2] if self.fixed else [2, 5]
        v = np.array(x, dtype=complex)
        Dhh, H, Z, G = self._blocks(s)
        Gt = G.copy()
        for c in cols:
            Gt[:, c] = self.mass_matrix[h:, c]
        q = -np.linalg.solve(Z, Gt @ v) if self.n else np.zeros(0, complex)
        for c in cols:
            v[c] = s * v[c]
        return np.r_[v, s * q]

    def rigid_nutation_root(self) -> complex:
        """Nutation root of the rigid composite with rotors, rad/s (:func:`spinstab.derived.rigid_nutation_root`)."""
        from ..derived import rigid_nutation_root

        return rigid_nutation_root(self.system)

    def _critical_nutation(self, st):
        """Below the limit: omega* (rad/s) of the nutation on the branch from the critical hub
        inertia (:func:`spinstab.branch.critical_branch` on the undamped model's A~), else None.
        ``st``: this model's :meth:`stability`."""
        from dataclasses import replace as _replace
        from .. import branch as _branch

        if not self.n or st.margin <= 0.0 or st.supercritical_rods:
            return None
        und = self if all(r.damping == 0 for r in self.system.rods) else ModalModel(
            _replace(self.system, rods=tuple(_replace(r, damping=0.0) for r in self.system.rods)),
            modes=self.modes, basis=self.basis)
        try:
            _, found = _branch.branch_from_critical_inertia(st, self.J0, self.system.spin_rate,
                                                            lambda delta: _CriticalPencil(und, delta), 1e-10)
        except (np.linalg.LinAlgError, ValueError):
            return None
        return None if found is None else found[0]

    def nutation(self, compare_plain: bool = True, steps: int = 16) -> NutationResult:
        """The nutation root, refined to relative accuracy.

        The nutation root is defined as in the exact model: below the limit
        the root reached from s = 0 at the critical hub inertia (the branch of
        :func:`spinstab.branch.critical_branch` on the undamped model's ``A~``,
        then refined on this one's; impedance/DERIVATION.md, "The nutation
        below the limit: from the critical hub inertia"); beyond it, and where
        that branch is not followed, the root of the rigid composite
        (:meth:`rigid_nutation_root`) continued as the rods'
        elastic coupling is switched on, ``A~_g = D - g H Z^-1 G`` for
        g = 0 -> 1 (poles fixed, damping included), each step by Newton's
        method on ``det A~_g(s)`` (see :meth:`refine_root`); the candidates
        then identified by :func:`spinstab.nutation.identify`. ``A~`` is the
        N-mode impedance reduced to the hub (the modal coordinates condensed
        exactly at that s, the trivial roots at the origin divided out); its
        entries are of the size of the hub's inertia terms, so that the root
        is determined to about machine epsilon times W instead of machine
        epsilon times the largest modal frequency squared, the accuracy of
        the plain eigenvalues of the full state matrix. The growth rate is
        reported only when its magnitude exceeds the first-order rounding
        bound of the refinement. For a real pair (unsymmetric hub between its
        limits) the larger root is reported.

        Parameters
        ----------
        compare_plain : bool
            Also compute the plain eigenvalues and report the nearest one
            (``plain_s``); False saves the O(n^3) eigenvalue call.
        steps : int
            Continuation steps in g (halved locally where Newton fails).

        Returns
        -------
        NutationResult
        """
        W = self.system.spin_rate
        # below the limit the nutation is the root reached from s = 0 at the critical hub
        # inertia (the exact model's definition, spinstab.branch): on the undamped model's
        # A~, then refined on this one's; else the continuation from the rigid body
        st = self.stability()
        crit = self._critical_nutation(st)
        s = complex(0.0, crit) if crit is not None else self.rigid_nutation_root()
        if abs(s) < 1e-9 * W:
            s = complex(0.0, 1e-6 * W)
        if s.imag == 0.0:
            s = complex(s.real, 1e-9 * abs(s))  # complex Newton may leave the real axis
        g, dg, it = (1.0 if crit is not None else 0.0), 1.0 / steps, 0
        x_prev = self._null_vector(s, 0.0) if g < 1.0 else None
        slope = 0.0  # ds/dg of the last accepted step (secant predictor)
        while g < 1.0:
            g_next = min(1.0, g + dg)
            ok = True
            try:
                s_new, _, _, k = self.refine_root(s + slope * (g_next - g), maxiter=40, scale=g_next,
                                                  bound=False)
            except NumericalError:
                ok = False
            if ok:
                # reject a jump to another root (e.g. of a decoupled block): the hub's null
                # vector must stay close to the previous one
                x_new = self._null_vector(s_new, g_next)
                ok = abs(np.vdot(x_prev, x_new)) >= 0.5
            if not ok and dg < 1e-2 / steps:
                # a branch point at the origin (unsymmetric hub: the pair +-j omega meets
                # at 0 and leaves along the real axis, s ~ sqrt(g - g_c)): switch branch
                for start, real in ((abs(s), True), (-abs(s), True), (1j * abs(s), False)):
                    try:
                        s_new, _, _, k = self.refine_root(complex(start), maxiter=40, scale=g_next,
                                                          real=real, bound=False)
                    except NumericalError:
                        continue
                    x_new = self._null_vector(s_new, g_next)
                    if abs(np.vdot(x_prev, x_new)) >= 0.5:
                        ok = True
                        slope = 0.0
                        break
                if ok:
                    s, g, it, x_prev = s_new, g_next, it + k, x_new
                    continue
            if not ok:
                dg /= 2
                if dg < 1e-5 / steps:
                    raise NumericalError(f"nutation root lost in the continuation from the rigid body "
                                         f"at elastic scale {g:.4g} (s = {s:.6g}; {self.modes} modes, "
                                         f"basis {self.basis})")
                continue
            slope = (s_new - s) / (g_next - g)
            s, g, it, x_prev = s_new, g_next, it + k, x_new
            dg = min(1.0 / steps, 2 * dg)
            if abs(s.imag) < 1e-9 * abs(s) and g < 1.0:
                s = complex(s.real, 1e-9 * abs(s))
        s, bound, x, k = self.refine_root(s)
        it += k
        # which root is the nutation: the rule shared with the exact model (spinstab.nutation;
        # impedance/DERIVATION.md, "The nutation mode on both sides of the limit"): below the
        # limit the continued root; beyond it (or with a supercritical rod) the hub mode that
        # grows with internal damping (undamped: that would grow under a small damping)
        special = st.margin <= 0.0 or bool(st.supercritical_rods)
        # below the limit the continued root stands unless its hub share is under half the
        # best candidate's (the rule's override): with a share >= 0.5 that cannot happen,
        # and the O(n^3) eigenvalues are not needed
        weak = (not special and self.n
                and float(self._participation(self._mode_vector(s, x)[:, None])[0]) < 0.5)
        if self.n and (special or weak):
            from dataclasses import replace as _replace
            from spinstab import nutation as _nut
            ev, V = self.nontrivial_poles()
            share = self._participation(V)
            tol = 1e-9 * max(W, 1.0) + 1e-13 * float(np.max(np.abs(ev)))
            if any(r.damping > 0 for r in self.system.rods):
                growing = ev.real > tol
            elif st.margin > 0.0 and not st.supercritical_rods:
                growing = np.zeros(ev.size, dtype=bool)  # every mode of positive energy
            else:
                tau = 1e-5 / W
                test = ModalModel(_replace(self.system, rods=tuple(_replace(r, damping=tau)
                                                                   for r in self.system.rods)),
                                  modes=self.modes, basis=self.basis)
                evt = test.nontrivial_poles()[0]
                near = evt[np.argmin(np.abs(evt[None, :] - ev[:, None]), axis=1)]
                growing = (near.real - ev.real) > tol
            growing |= ev.real > tol  # a divergent (real) root grows in any case
            ref = complex(abs(s.real), abs(s.imag))
            folded = np.where(ev.imag < 0, ev.conj(), ev)
            cont = int(np.argmin(np.abs(folded - ref)))
            ident = _nut.identify(ev, share, growing, st.margin <= 0.0, continued=cont,
                                  estimate=_nut.quasi_static_nutation(st.margin_matrix, self.J0, W))
            if ident.index != cont:
                s, bound, x, k = self.refine_root(complex(folded[ident.index]))
                it += k
        if abs(s.imag) <= bound:
            # a real root: refine on the real axis, and its partner; report the larger
            cands = []
            for start in (s.real, -s.real):
                try:
                    cands.append(self.refine_root(complex(start, 0.0), maxiter=40, real=True))
                except NumericalError:
                    pass
            if cands:
                s, bound, x, k = max(cands, key=lambda r: r[0].real)
                it += k
        if s.imag < 0:
            s, x = s.conjugate(), x.conjugate()
        if abs(s.imag) <= bound:
            freq, direction = 0.0, "divergent"
        else:
            # Re(x e^{st}) with Im s > 0: (Omega1, Omega2) turns about +3 iff Im(x1 conj x2) > 0
            freq = float(abs(s.imag))
            direction = "prograde" if np.imag(x[0] * np.conj(x[1])) > 0 else "retrograde"
        resolved = abs(s.real) > bound
        undamped = all(r.damping == 0.0 for r in self.system.rods)
        if resolved:
            growth = float(s.real)
        elif undamped and abs(s.imag) > bound:
            growth = 0.0  # Hamiltonian (gyroscopic, conservative) system: exactly imaginary
        else:
            growth = None
        y = self._mode_vector(s, x)
        p = float(self._participation(y[:, None])[0])
        plain = complex("nan")
        if compare_plain:
            ev, _ = self.nontrivial_poles()
            ev = np.where(ev.imag < 0, ev.conj(), ev)
            plain = complex(ev[np.argmin(np.abs(ev - s))])
        return NutationResult(s=complex(s), frequency=freq, direction=direction, growth_rate=growth,
                              growth_rate_bound=float(bound), resolved=bool(resolved),
                              participation=p, plain_s=plain, iterations=it)

    # ------------------------------------------------------------ all roots
    def nontrivial_poles(self):
        """Poles without the structural ones, and the eigenvectors.

        The Omega3 and c3 columns of the state matrix are exactly zero
        (neutral spin-rate and axial-translation perturbations): deleting
        those rows and columns removes the two roots at the origin exactly.
        With free translation the pair s = +-jW of the inertially fixed
        linear momentum (body-frame components rotate) is removed too: the
        pair of eigenvectors with the largest share of linear momentum
        ``M c + W e3 x S + Sdot`` (zero for every other mode).

        Returns
        -------
        poles : ndarray, complex
        vectors : ndarray, complex, shape (h + 2n, len(poles))
            Eigenvectors in the full state ordering.
        """
        A = self.state_matrices()[0]
        drop = [2] if self.fixed else [2, 5]
        keep = [i for i in range(A.shape[0]) if i not in drop]
        ev, Vr = np.linalg.eig(A[np.ix_(keep, keep)])
        V = np.zeros((A.shape[0], len(ev)), dtype=complex)
        V[keep] = Vr
        # the dropped components follow from the corresponding rows of A
        for d in drop:
            with np.errstate(divide="ignore", invalid="ignore"):
                V[d] = np.where(ev != 0, (A[d, keep] @ Vr) / np.where(ev != 0, ev, 1.0), 0.0)
        if not self.fixed and len(ev):
            h, n = self.h, self.n
            W, Mt = self.system.spin_rate, self.total_mass
            S = self.first_moments
            c, qd, q = V[3:6], V[h:h + n], V[h + n:]
            P = Mt * c + W * SE3 @ (S.T @ q) + S.T @ qd
            norm = Mt * np.abs(c).sum(0) + np.abs(S.T) .sum(1).max() * (np.abs(qd).sum(0) + W * np.abs(q).sum(0))
            share = np.abs(P).sum(0) / np.where(norm > 0, norm, 1.0)
            idx = np.argsort(-share)[:2]
            mask = np.ones(len(ev), bool)
            mask[idx] = False
            ev, V = ev[mask], V[:, mask]
        return ev, V

    def roots(self, max_frequency: float | None = None, nutation: NutationResult | None = None) -> list:
        """Natural frequencies with 0 <= Im s <= max_frequency, nutation refined.

        Parameters
        ----------
        max_frequency : float, optional
            Upper end of the band, rad/s; default ``max(3 W, 2 |rigid
            nutation|)`` (the exact model's default).
        nutation : NutationResult, optional
            A nutation result of this model already computed.

        Returns
        -------
        list of ModalRoot
            Roots with Im s >= 0 and |s| <= max_frequency (|s|: the natural
            frequency, so that overdamped high modes stay out), ascending in
            frequency; kind "nutation", "rod", or "uncoupled" for rod modes
            that do not move the hub (equal rods whose motions cancel at the
            hub: det A does not see them, the exact model does not list
            them). The structural roots (0, and +-jW with
            free translation) are not reported; rod roots are the plain
            eigenvalues (absolute accuracy ~ u times the largest modal
            frequency squared), the nutation root the refined one.
        """
        W = self.system.spin_rate
        if max_frequency is None:
            wr = abs(self.rigid_nutation_root())
            max_frequency = max(3 * W, 2 * wr)
        ev, V = self.nontrivial_poles()
        nut = nutation if nutation is not None else self.nutation(compare_plain=False)
        hub = self._hub_share(V)
        out = []
        evu = np.where(ev.imag < 0, ev.conj(), ev)
        j_nut = int(np.argmin(np.abs(evu - nut.s))) if len(ev) else -1
        tol = 1e-12 * max(np.abs(ev).max() if len(ev) else 1.0, W)
        for j, e in enumerate(ev):
            if j == j_nut or e.imag < -tol or abs(e) > max_frequency:
                continue
            kind = "uncoupled" if hub[j] < 1e-12 else "rod"
            out.append(ModalRoot(complex(e.real, abs(e.imag)), kind))
        out.append(ModalRoot(nut.s, "nutation"))
        out.sort(key=lambda r: (r.s.imag, r.s.real))
        return out

    def decoupled(self, count: int = 3) -> list:
        """Decoupled rod frequencies per rod and plane (the exact model's format).

        Returns
        -------
        list of dict
            ``{"rod": i, "plane": "meridian" | "equatorial" | "axial",
            "frequencies": [...]}``, rad/s, undamped, body frame; radial:
            the lowest ``min(count, N)`` per plane, axial: the pairs
            ``|omega_n - W|, omega_n + W`` of the lowest ``min(count, N)``.
        """
        out = []
        k = min(count, self.modes)
        for rb in self.rods:
            if rb.kind == RADIAL:
                for plane, sl in (("meridian", rb.slices[1]), ("equatorial", rb.slices[0])):
                    ix = np.ix_(np.r_[sl], np.r_[sl])
                    lam = scipy.linalg.eigh(self.modal_stiffness[ix], self.modal_mass[ix],
                                            eigvals_only=True)
                    out.append({"rod": rb.index, "plane": plane,
                                "frequencies": np.sqrt(np.maximum(lam[:k], 0.0)).tolist()})
            else:
                W = self.system.spin_rate
                sl = rb.slices[0]
                ix = np.ix_(np.r_[sl], np.r_[sl])
                lam = scipy.linalg.eigh(self.modal_elastic[ix], self.modal_mass[ix], eigvals_only=True)
                wn = np.sqrt(lam[:k])
                out.append({"rod": rb.index, "plane": "axial",
                            "frequencies": sorted(np.r_[np.abs(wn - W), wn + W].tolist())})
        return out


class _CriticalPencil:
    """(A~_c(s), A~_c(s) - A~(s)) of an undamped N-mode model, A~_c = A~ + delta dA~/dI3 (``unit_shift``).

    dA~/dI3: W at (Omega1, Omega2), -W at (Omega2, Omega1) (the gyroscopic terms), 1 at
    (Omega3, Omega3) (s I3 with the Omega3 column divided by s), as the exact model's
    (:class:`spinstab.impedance.homotopy.CriticalPencil`). For :mod:`spinstab.branch`.
    """

    positive_branch = True

    def __init__(self, model, delta):
        self.model, self.delta, self.evaluations, self._ev = model, float(delta), 0, {}

    def unit_shift(self, s):
        W = self.model.system.spin_rate
        D = np.zeros((self.model.h, self.model.h), dtype=complex)
        D[0, 1], D[1, 0], D[2, 2] = W, -W, 1.0
        return D

    def eigenvalues(self, s):
        s = complex(s)
        if s not in self._ev:
            from scipy.linalg import lapack

            self.evaluations += 1
            At = self.model._reduced(s)[0]
            N = self.delta * self.unit_shift(s)
            alpha, beta, _, _, _, info = lapack.zggev(At + N, N, compute_vl=0, compute_vr=0)
            ok = (np.abs(beta) > 1e-14 * np.abs(alpha)) if info == 0 else np.zeros(0, bool)
            self._ev[s] = alpha[ok] / beta[ok] if info == 0 else np.zeros(0, complex)
        return self._ev[s]
