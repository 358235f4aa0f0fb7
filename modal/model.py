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
from ..system import RADIAL, System
from .shapes import BASES, modal_integrals

HUB_VELOCITIES = ("Omega1", "Omega2", "Omega3", "c1", "c2", "c3")
HUB_LOADS = ("M1", "M2", "M3", "K1", "K2", "K3")
#: Machine epsilon used in the error bounds.
_U = np.finfo(float).eps
#: Safety factor of the first-order error bound of the refined nutation root.
ROOT_BOUND_FACTOR = 64.0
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
#: Maps (A(0)[0:2, 0:2]) to the margin matrix: K = P A0 / W (physics.md).
_P = np.array([[0.0, -1.0], [1.0, 0.0]])


def _check_modes(modes) -> int:
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)):
        raise ConfigError("modes", f"must be an integer >= 1, got {modes!r}")
    modes = int(modes)
    if not 1 <= modes <= MAX_MODES:
        raise ConfigError("modes", f"must be between 1 and {MAX_MODES}, got {modes}")
    return modes


def _check_basis(basis) -> str:
    if basis not in BASES:
        raise ConfigError("basis", f"must be one of {', '.join(map(repr, BASES))}, got {basis!r}")
    return basis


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
        K_N, kg m^2 (physics.md's K from the N-mode static condensation).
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
        Body-frame nutation frequency, rad/s, signed: > 0 when the hub's
        transverse angular velocity rotates in the body frame in the sense
        of the spin (+3), < 0 against it, 0 for a real root.
    growth_rate : float or None
        Re(s), 1/s; None when the numerics cannot support its sign
        (``|Re s| <= growth_rate_bound``), except for an undamped system,
        whose complex roots are exactly on the imaginary axis (0.0).
    growth_rate_bound : float
        First-order bound of the rounding error of Re(s), 1/s.
    resolved : bool
        Whether the sign of the growth rate is supported by the numerics.
    participation : float
        Fraction of the mode's kinetic-energy norm in the hub's transverse
        rotation (0..1), the criterion that picked this root.
    plain_s : complex
        The same root from a plain eigenvalue call on the full state
        matrix (python-control ``poles``), for comparison.
    iterations : int
        Newton iterations of the refinement.
    """

    s: complex
    frequency: float
    growth_rate: float | None
    growth_rate_bound: float
    resolved: bool
    participation: float
    plain_s: complex
    iterations: int

    def to_dict(self) -> dict:
        return {"s": [self.s.real, self.s.imag], "frequency": float(self.frequency),
                "growth_rate": None if self.growth_rate is None else float(self.growth_rate),
                "growth_rate_bound": float(self.growth_rate_bound), "resolved": bool(self.resolved),
                "participation": float(self.participation),
                "plain_s": [self.plain_s.real, self.plain_s.imag], "iterations": self.iterations}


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
                                 f"definite: {exc}") from exc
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
        """Margin matrix K_N (physics.md's K), kg m^2, shape (2, 2).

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
                raise NumericalError(f"modal stiffness singular ({self.modes} modes): {exc}") from exc
            if np.any(np.abs(np.diag(lu[0])) < 1e3 * _U * np.abs(np.diag(Kq)).max()):
                raise NumericalError(f"modal stiffness of the {self.modes}-mode model is singular "
                                     "(a rod at its static stability limit): margin undefined")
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
    def _reduced(self, s, derivative=False):
        """A~(s): A_N(s) with the Omega3 and c3 columns divided by s.

        Those columns are exactly proportional to s (the spin-rate and axial
        translation perturbations are neutral), so A~ has the same roots as
        det A_N(s) without the two trivial roots at the origin. Returns
        ``(A~, dA~/ds, E)`` with E a componentwise bound on the magnitudes
        entering A~ (for the rounding-error estimate).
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
        At = Dhh - H @ ZG
        if not derivative:
            return At, None, None
        dH = 2 * s * Mb[:h, h:] + Cb[:h, h:]
        dZ = 2 * s * Mb[h:, h:] + Cb[h:, h:]
        dA = dD - dH @ ZG + H @ scipy.linalg.lu_solve(lu, dZ @ ZG) - H @ scipy.linalg.lu_solve(lu, dG)
        Zi = scipy.linalg.lu_solve(lu, np.eye(self.n))
        E = np.abs(Dhh) + np.abs(H) @ np.abs(Zi) @ (np.abs(Z) @ np.abs(ZG) + np.abs(G))
        return At, dA, E

    def refine_root(self, s0: complex, maxiter: int = 60):
        """Newton refinement of a root of det A~(s) (see :meth:`_reduced`).

        Parameters
        ----------
        s0 : complex
            Starting estimate, rad/s.

        Returns
        -------
        s : complex
            The root, rad/s.
        bound : float
            First-order bound of its rounding error, rad/s: ``64 u |y|^T E
            |x| / |y^H A~' x|`` with x, y the right and left null vectors.
        x : ndarray
            Right null vector (Omega1, Omega2, theta3[, c1, c2, z3]).
        iterations : int
        """
        s = complex(s0)
        real = abs(s.imag) == 0.0
        W = self.system.spin_rate
        hist = []
        it = 0
        for it in range(1, maxiter + 1):
            At, dA, _ = self._reduced(s, derivative=True)
            try:
                t = np.trace(np.linalg.solve(At, dA))
            except np.linalg.LinAlgError:
                break  # exactly singular: s is a root
            if t == 0:
                break
            delta = -1.0 / t
            if real:
                delta = complex(delta.real, 0.0)
            s = s + delta
            hist.append(abs(delta))
            if abs(delta) <= 4 * _U * max(abs(s), 1e-300) or abs(delta) < 1e-300:
                break
            if len(hist) > 4 and hist[-1] >= hist[-2] >= hist[-3] and hist[-1] <= 1e-10 * W:
                break  # stagnated at rounding level
        else:
            raise NumericalError(f"Newton refinement of the nutation root did not converge in "
                                 f"{maxiter} iterations from s0 = {s0} ({self.modes} modes, "
                                 f"basis {self.basis}); last step {hist[-1] if hist else 0:g}")
        At, dA, E = self._reduced(s, derivative=True)
        U, sv, Vh = np.linalg.svd(At)
        x, y = Vh[-1].conj(), U[:, -1]
        den = abs(y.conj() @ dA @ x)
        bound = ROOT_BOUND_FACTOR * _U * float(np.abs(y) @ E @ np.abs(x)) / max(den, 1e-300)
        return s, bound, x, it

    def _participation(self, vecs):
        """Transverse hub rotational share of the kinetic-energy norm of modes."""
        m = self.h + self.n
        Y = vecs[:m]
        Mb = self.mass_matrix
        tot = np.real(np.einsum("ij,ik,kj->j", Y.conj(), Mb, Y))
        hub = np.real(np.einsum("ij,ik,kj->j", Y[:2].conj(), Mb[:2, :2], Y[:2]))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(tot > 0, hub / tot, 0.0)

    def nutation(self) -> NutationResult:
        """The nutation root, refined to relative accuracy.

        The plain eigenvalues of the full state matrix (python-control
        ``poles``) give the candidates; the nutation mode is the one with the
        largest share of transverse hub rotation in its kinetic-energy norm.
        Its root is then refined by Newton's method on ``det A~(s)``, the
        N-mode impedance reduced to the hub (the modal coordinates condensed
        exactly at that s, the trivial roots at the origin divided out), whose
        entries are of the size of the hub's inertia terms, so that the root is
        determined to about machine epsilon times W instead of machine
        epsilon times the largest modal frequency. The growth rate is
        reported only when its magnitude exceeds the first-order rounding
        bound of the refinement.

        Returns
        -------
        NutationResult
        """
        A = self.state_matrices()[0]
        ev, V = np.linalg.eig(A)
        p = self._participation(V)
        upper = ev.imag >= -1e-12 * max(1.0, np.abs(ev).max())
        if not np.any(upper & (p > 0)):
            raise NumericalError("no mode with transverse hub rotation found (no nutation root)")
        cand = np.nonzero(upper)[0]
        order = cand[np.argsort(-p[cand])]
        best = order[0]
        choices = [best]
        # a real pair (unsymmetric hub beyond the limit): both roots, take the larger
        for j in order[1:3]:
            if p[j] >= 0.8 * p[best] and abs(ev[j].imag) <= 1e-6 * abs(ev[best]) + 1e-12:
                choices.append(j)
        results = []
        for j in choices:
            s0 = ev[j]
            starts = []
            if abs(s0.imag) <= 1e-9 * max(abs(s0), 1e-300):
                # a real estimate: a genuine real root (unsymmetric hub beyond the
                # limit), or a complex root the plain eigenvalues misplaced
                starts.append((complex(s0.real, 0.0), 20))
                starts.append((complex(s0.real, abs(s0)), 60))
            else:
                starts.append((s0, 60))
            last_err = None
            for start, maxit in starts:
                try:
                    s, bound, x, it = self.refine_root(start, maxiter=maxit)
                except NumericalError as err:
                    last_err = err
                    continue
                results.append((s, bound, x, it, j))
                break
            else:
                raise last_err
        s, bound, x, it, j = max(results, key=lambda r: r[0].real)
        if s.imag < 0:
            s, x = s.conjugate(), x.conjugate()
        # sense of rotation of (Omega1, Omega2) in the body frame
        if abs(s.imag) <= bound:
            freq = 0.0
        else:
            circ = np.imag(np.conj(x[0]) * x[1])
            freq = float(abs(s.imag) * (-np.sign(circ)) if circ != 0 else abs(s.imag))
        resolved = abs(s.real) > bound
        undamped = all(r.damping == 0.0 for r in self.system.rods)
        if resolved:
            growth = float(s.real)
        elif undamped and abs(s.imag) > bound:
            growth = 0.0  # Hamiltonian (gyroscopic, conservative) system: exactly imaginary
        else:
            growth = None
        return NutationResult(s=complex(s), frequency=freq, growth_rate=growth,
                              growth_rate_bound=float(bound), resolved=bool(resolved),
                              participation=float(p[j]), plain_s=complex(ev[j]), iterations=it)
