"""Composite mass properties of the undeformed system.

The rods are uniform lines of mass (no cross-section inertia), the tip masses
points, the rotors' mass is part of the body's. Results are in kg, m and
kg m^2, body axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # annotations only: spinstab.system imports this module, not the reverse
    from .system import System

#: spinstab.system.RADIAL (the rod kind), repeated here so that this module imports nothing of the system's
_RADIAL = "radial"


@dataclass(frozen=True)
class MassProperties:
    """Composite (undeformed) mass properties.

    Attributes
    ----------
    mass : float
        Total mass, kg.
    center_of_mass : ndarray, shape (3,)
        Composite centre of mass relative to the central body's centre of
        mass, body axes, m.
    inertia : ndarray, shape (3, 3)
        Inertia tensor J = sum m (|p|^2 1 - p p^T) about the composite centre
        of mass, kg m^2. ``inertia[0, 1]`` is the tensor component I12 (minus
        the engineering product of inertia).
    """

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray



def hub_rod_geometry(rods) -> tuple[np.ndarray, np.ndarray]:
    """Roots (relative to the central body's centre of mass) and unit directions of rods, m, shapes (n, 3).

    Row i equals ``rod_root_in_hub_frame(rods[i])`` and ``rod_direction(rods[i])``.
    """
    roots, directions = [], []
    for rod in rods:
        if rod.kind == _RADIAL:
            phi = math.radians(rod.azimuth_deg)
            c, s = math.cos(phi), math.sin(phi)
            e = (0.0 if abs(c) < 1e-15 else c, 0.0 if abs(s) < 1e-15 else s, 0.0)
            roots.append((rod.root * e[0] + 0.0, rod.root * e[1] + 0.0, rod.root * e[2] + rod.height))
        else:
            e = (0.0, 0.0, 1.0 if rod.direction == "+3" else -1.0)
            roots.append((0.0, 0.0, rod.root))
        directions.append(e)
    return (np.array(roots, dtype=float).reshape(-1, 3), np.array(directions, dtype=float).reshape(-1, 3))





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


def _point_inertias(mass, position) -> np.ndarray:
    """:func:`point_inertia` of n point masses, shapes (n,) and (n, 3) -> (n, 3, 3)."""
    p = position
    pp = p[:, None, :] @ p[:, :, None]  # p @ p, point by point, shape (n, 1, 1)
    return mass[:, None, None] * (pp * _EYE - p[:, :, None] * p[:, None, :])


_EYE = np.eye(3)
_EYE.flags.writeable = False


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
    return _composite(system.body, system.rods)[0]


def _composite(body, rods):
    """:class:`MassProperties` of a body with rods, and each rod's root about the composite centre.

    Returns ``(mass_properties, roots, directions)``, the last two of shape
    (n, 3) (roots relative to the composite centre of mass), all fresh arrays.
    Vectorised over the rods, with the operations (and their order) of
    :func:`line_inertia` and :func:`point_inertia` added rod by rod.
    """
    hub_roots, e = hub_rod_geometry(rods)
    n = len(rods)
    # the body, then each rod's line and tip mass, in the order they are added up
    masses = [body.mass]
    for rod in rods:
        masses += [rod.mass, rod.tip_mass]
    total = float(sum(masses))
    masses = np.array(masses)
    length = np.array([rod.length for rod in rods], dtype=float).reshape(n, 1)
    half = 0.5 * length * e
    full = length * e
    points = np.zeros((2 * n + 1, 3))
    points[1::2] = hub_roots + half
    points[2::2] = hub_roots + full
    c = np.add.reduce(masses[:, None] * points, axis=0) / total

    p0 = hub_roots - c
    points[0] = -c
    points[1::2] = p0 + half
    points[2::2] = p0 + full
    terms = _point_inertias(masses, points)
    terms[0] += np.diag(np.asarray(body.inertia, dtype=float))
    terms[1::2] += (np.array([rod.mass * rod.length ** 2 / 12.0 for rod in rods]).reshape(n, 1, 1)
                    * (_EYE - e[:, :, None] * e[:, None, :]))
    J = np.add.reduce(terms, axis=0)
    J = 0.5 * (J + J.T)
    # Round-off from trigonometry (azimuths of 120 deg, say) is set to exact
    # zeros, so that symmetric craft print and compare as symmetric.
    aJ = np.abs(J)
    J[aJ < 1e-14 * aJ.max()] = 0.0
    ac = np.abs(c)
    c[ac < 1e-14 * max(1.0, ac.max())] = 0.0
    # the rod frames are about the cleaned centre (the inertia above about the computed one)
    return MassProperties(mass=total, center_of_mass=c, inertia=J), hub_roots - c, e
