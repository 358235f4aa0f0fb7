"""Derived physics shared by every model (one definition each).

The quantities here follow from a :class:`~spinstab.System` alone, without a
model of the rods' dynamics: the rigid-body nutation root, the rods'
frequency scale and clamped-free eigenvalues, the axial rods'
subcriticality, and the classes of equal rods. The exact, modal and
multibody models and the comparison harness call these instead of keeping
their own copies. SI units throughout.
"""

from __future__ import annotations

import functools
import math
import operator

import numpy as np
import scipy.optimize


def rigid_margin_matrix(system) -> np.ndarray:
    """Margin matrix of the rigid composite with rotors, kg m^2, shape (2, 2).

    ``K_rig = [[I3 - I1, -I12], [-I12, I3 - I2]] + (R / W) 1`` with ``I`` the
    composite inertia about the centre of mass (body axes) and ``R`` the
    rotors' axial angular momentum, N m s.
    """
    J = np.array(system.mass_properties.inertia, dtype=float)
    W, R = system.spin_rate, system.rotor_momentum
    return np.array([[J[2, 2] - J[0, 0], -J[0, 1]], [-J[0, 1], J[2, 2] - J[1, 1]]]) + R / W * np.eye(2)


def rigid_nutation_root(system) -> complex:
    """Nutation root of the rigid composite with rotors, rad/s (body frame).

    ``s = j W sqrt(det K_rig / det J_12)`` (:func:`rigid_margin_matrix`,
    ``J_12`` the transverse block of the composite inertia); for an
    indefinite ``K_rig`` the positive real root ``W sqrt(-det K_rig / det
    J_12)`` (divergence).

    Returns
    -------
    complex
        Im s >= 0; Re s >= 0.
    """
    J = np.array(system.mass_properties.inertia, dtype=float)
    W = system.spin_rate
    K = rigid_margin_matrix(system)
    q = np.linalg.det(K) / np.linalg.det(J[:2, :2])
    return complex(W * np.sqrt(-q), 0.0) if q < 0 else complex(0.0, W * np.sqrt(q))


def rigid_nutation_frequency(system) -> float:
    """Signed body-frame nutation frequency of the rigid composite, rad/s.

    ``W sqrt(det K_rig / det J_12)`` with the sign of ``trace K_rig``:
    positive prograde (the sense of the spin), negative retrograde; NaN when
    the rigid craft diverges (``det K_rig < 0``).
    """
    J = system.mass_properties.inertia
    W, R = system.spin_rate, system.rotor_momentum
    k1, k2, k12 = J[2, 2] - J[0, 0] + R / W, J[2, 2] - J[1, 1] + R / W, -J[0, 1]
    det_k = k1 * k2 - k12 ** 2
    det_j = J[0, 0] * J[1, 1] - J[0, 1] ** 2
    if det_k < 0:
        return float("nan")
    return float(math.copysign(W * math.sqrt(det_k / det_j), k1 + k2))


def rod_frequency_scale(rod) -> float:
    """``sqrt(EI / (mu l^4))`` of a rod, rad/s (the unit of its bending frequencies)."""
    return math.sqrt(rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))


@functools.lru_cache(maxsize=512)
def _cantilever_eigenvalues(beta: float, count: int) -> np.ndarray:
    """Read-only roots for :func:`cantilever_eigenvalues` (cached)."""
    def f(L):
        # divided by cosh L to stay finite
        c, ch = np.cos(L), np.cosh(L)
        return 1.0 / ch + np.cos(L) + beta * L * (c * np.tanh(L) - np.sin(L))

    grid = np.linspace(1e-6, (count + 2) * np.pi, 400 * (count + 2))
    vals = f(grid)
    # the brackets in order: a zero on the grid or a sign change (the first count of them)
    hits = np.flatnonzero((vals[:-1] == 0) | (vals[:-1] * vals[1:] < 0))
    if count > 0:
        hits = hits[:count]
    roots = np.array([scipy.optimize.brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in hits])
    roots.flags.writeable = False
    return roots


def cantilever_eigenvalues(beta: float, count: int = 3) -> np.ndarray:
    """Roots lambda_n of the clamped-free cantilever with tip mass ratio beta.

    Characteristic equation ``1 + cos L cosh L + beta L (cos L sinh L - sin L cosh L) = 0``;
    the non-rotating bending frequencies are ``omega_n = lambda_n^2 sqrt(EI / (mu l^4))``.
    Cached on (beta, count); each call returns its own copy.

    Returns
    -------
    ndarray, shape (count,)
    """
    return _cantilever_eigenvalues(float(beta), operator.index(count)).copy()


def axial_subcriticality(system) -> dict:
    """``eps lambda_1^4 - 1`` of every axial rod, by rod index (<= 0: supercritical).

    (omega_1 / W)^2 - 1 with omega_1 the first non-rotating bending frequency,
    tip mass included: the rod is statically unstable in the body frame when
    it spins at or above omega_1.
    """
    from .system import RADIAL

    return {fr.index: fr.epsilon * cantilever_eigenvalues(fr.tip_mass_ratio, 1)[0] ** 4 - 1.0
            for fr in system.rod_frames if fr.rod.kind != RADIAL}


def axial_critical_spin_rates(system) -> dict:
    """The spin rate (rad/s) at which each axial rod turns supercritical, by rod index.

    omega_1, the rod's first non-rotating bending frequency with its tip mass:
    :func:`axial_subcriticality` is (omega_1 / W)^2 - 1, so omega_1 = W sqrt(1 + that).
    Above it the rod is statically unstable in the body frame, K passes through a
    pole (the rod's static deflection is unbounded there) and the craft is unstable
    whatever K says (impedance/DERIVATION.md, "The nutation mode on both sides of
    the limit").
    """
    W = system.spin_rate
    return {i: float(W * np.sqrt(1.0 + d)) for i, d in axial_subcriticality(system).items()}


def equal_rod_classes(system) -> list:
    """Classes of equal rods: same kind and properties at the same root radius and height.

    Two rods are equal when kind, length, mass per length, bending
    stiffness, tip mass and damping are equal and their roots lie at the
    same distance r from the spin axis and height h (to 1e-12 m); azimuth and
    direction may differ.

    Returns
    -------
    list of list of int
        Rod indices per class, in the order of each class's first rod.
    """
    classes = {}
    for f in system.rod_frames:
        r = f.rod
        key = (r.kind, r.length, r.mass_per_length, r.bending_stiffness, r.tip_mass, r.damping,
               round(f.r, 12), round(f.h, 12))
        classes.setdefault(key, []).append(f.index)
    return list(classes.values())
