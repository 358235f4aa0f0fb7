"""Composite mass properties of the undeformed system.

The rods are uniform lines of mass (no cross-section inertia), the tip masses
points, the rotors' mass is part of the body's. Results are in kg, m and
kg m^2, body axes.
"""

from __future__ import annotations

import numpy as np

from .system import MassProperties, System, rod_direction, rod_root_in_hub_frame


def point_inertia(mass: float, position) -> np.ndarray:
    """Inertia tensor of a point mass about the origin, kg m^2, shape (3, 3).

    ``J = m (|p|^2 1 - p p^T)``.
    """
    p = np.asarray(position, dtype=float)
    return mass * (p @ p * np.eye(3) - np.outer(p, p))


def line_inertia(mass: float, start, direction, length: float) -> np.ndarray:
    """Inertia tensor of a uniform line of mass about the origin, kg m^2.

    The line runs from ``start`` (m, shape (3,)) along the unit vector
    ``direction`` for ``length`` m: its centre-of-mass term plus
    ``m l^2 / 12 (1 - e e^T)`` about its own centre.
    """
    e = np.asarray(direction, dtype=float)
    centre = np.asarray(start, dtype=float) + 0.5 * length * e
    return point_inertia(mass, centre) + mass * length ** 2 / 12.0 * (np.eye(3) - np.outer(e, e))


def composite_mass_properties(system: System) -> MassProperties:
    """Total mass, centre of mass and inertia tensor about it.

    Parameters
    ----------
    system : System

    Returns
    -------
    MassProperties
        ``center_of_mass`` relative to the central body's centre of mass,
        ``inertia`` about the composite centre of mass.
    """
    body = system.body
    masses = [body.mass]
    moments = [np.zeros(3)]
    for rod in system.rods:
        p0, e = rod_root_in_hub_frame(rod), rod_direction(rod)
        masses += [rod.mass, rod.tip_mass]
        moments += [rod.mass * (p0 + 0.5 * rod.length * e), rod.tip_mass * (p0 + rod.length * e)]
    total = float(sum(masses))
    c = np.sum(moments, axis=0) / total

    J = np.diag(np.asarray(body.inertia, dtype=float)) + point_inertia(body.mass, -c)
    for rod in system.rods:
        p0, e = rod_root_in_hub_frame(rod) - c, rod_direction(rod)
        J += line_inertia(rod.mass, p0, e, rod.length)
        J += point_inertia(rod.tip_mass, p0 + rod.length * e)
    J = 0.5 * (J + J.T)
    # Round-off from trigonometry (azimuths of 120 deg, say) is set to exact
    # zeros, so that symmetric craft print and compare as symmetric.
    J[np.abs(J) < 1e-14 * np.max(np.abs(J))] = 0.0
    c[np.abs(c) < 1e-14 * max(1.0, np.max(np.abs(c)))] = 0.0
    return MassProperties(mass=total, center_of_mass=c, inertia=J)
