"""The system description: one spinning hub with rods and rotors.

Every model in spinstab (``spinstab.impedance``, ``spinstab.modal``,
``spinstab.multibody``) reads these objects; none keeps its own copy of the
parameters.

Units are SI throughout (kg, m, s, rad/s, N m^2, N m s); the only exception is
the rod azimuth, given in degrees (``azimuth_deg``) as in the files.

Geometry is given relative to the central body's centre of mass, in body
axes. Kulla's body frame (the frame every model works in) has the same axes
but its origin at the *composite* centre of mass; :class:`RodFrame` gives each
rod's root and direction in that frame together with Kulla's parameters
``r`` (signed), ``h``, ``phi``, ``eps``, ``rho`` and the tip-mass ratio.
"""

from __future__ import annotations

import dataclasses
import math
import struct
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from .errors import ConfigError
# mass properties: one-way dependency (massprops needs nothing of this module)
from .massprops import MassProperties, _composite, hub_rod_geometry  # noqa: F401  (re-exported)

RADIAL = "radial"
AXIAL = "axial"
ROD_KINDS = (RADIAL, AXIAL)
DIRECTIONS = ("+3", "-3")
TRANSLATIONS = ("free", "fixed")

#: Relative tolerance of the equilibrium checks (spin axis principal, radial
#: rods pointing away from the spin axis, axial rods on it).
GEOMETRY_RTOL = 1e-9


def _number(key: str, value, *, positive=False, nonnegative=False) -> float:
    if type(value) is not float:  # (a float is already one: the common case, checked fast)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ConfigError(key, f"must be a number, got {type(value).__name__} {value!r}")
        value = float(value)
    if not math.isfinite(value):
        raise ConfigError(key, f"must be finite, got {value}")
    if positive and not value > 0:
        raise ConfigError(key, f"must be > 0, got {value}")
    if nonnegative and not value >= 0:
        raise ConfigError(key, f"must be >= 0, got {value}")
    return value


def _choice(key: str, value, choices) -> str:
    if not isinstance(value, str):
        raise ConfigError(key, f"must be a string, one of {', '.join(map(repr, choices))}; got {value!r}")
    if value not in choices:
        raise ConfigError(key, f"must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


@dataclass(frozen=True)
class Body:
    """The rigid central body.

    Parameters
    ----------
    mass : float
        Mass in kg, > 0.
    inertia : tuple of 3 floats
        Principal moments of inertia about its own centre of mass along body
        axes 1, 2, 3, in kg m^2; each > 0 and satisfying the triangle
        inequality.
    """

    mass: float
    inertia: tuple[float, float, float]

    def __post_init__(self):
        object.__setattr__(self, "mass", _number("body.mass", self.mass, positive=True))
        inertia = self.inertia
        if isinstance(inertia, (str, bytes)) or not hasattr(inertia, "__len__") or len(inertia) != 3:
            raise ConfigError("body.inertia", f"must be a list of 3 numbers [I1, I2, I3], got {inertia!r}")
        inertia = tuple(_number(f"body.inertia[{i}]", v, positive=True) for i, v in enumerate(inertia))
        object.__setattr__(self, "inertia", inertia)
        i1, i2, i3 = inertia
        for a, b, c, name in ((i1, i2, i3, "I1 + I2 >= I3"), (i2, i3, i1, "I2 + I3 >= I1"),
                              (i3, i1, i2, "I3 + I1 >= I2")):
            if a + b < c * (1 - 1e-12):
                raise ConfigError("body.inertia", f"violates the triangle inequality {name} "
                                  f"({a:g} + {b:g} < {c:g}): no rigid body has these moments")


@dataclass(frozen=True)
class Rotor:
    """Rigid symmetric rotor with its axis parallel to body axis 3.

    Parameters
    ----------
    momentum : float
        Angular momentum of its spin relative to the body, along +3, in
        N m s (Kulla's R). Its mass and inertia belong in the body's.
    inertia : tuple of 3 floats or None
        Principal moments ``[Jt, Jt, Ja]`` of the rotor about its own centre
        (at the body's), kg m^2: only the multibody model, which carves the
        rotor out of the body, uses them (None: it assumes a thin disc taking
        half of the axial inertia the body can spare). Symmetric (the first
        two equal), positive, ``Ja <= 2 Jt``; they must fit inside
        ``body.inertia`` (checked by the multibody model).
    """

    momentum: float
    inertia: tuple[float, float, float] | None = None

    def __post_init__(self):
        object.__setattr__(self, "momentum", _number("rotors[].momentum", self.momentum))
        inertia = self.inertia
        if inertia is None:
            return
        if isinstance(inertia, (str, bytes)) or not hasattr(inertia, "__len__") or len(inertia) != 3:
            raise ConfigError("rotors[].inertia", f"must be a list of 3 numbers [Jt, Jt, Ja], got {inertia!r}")
        inertia = tuple(_number(f"rotors[].inertia[{i}]", v, positive=True) for i, v in enumerate(inertia))
        jt1, jt2, ja = inertia
        if abs(jt1 - jt2) > 1e-12 * max(jt1, jt2):
            raise ConfigError("rotors[].inertia", f"a rotor is symmetric about its axis: the first two moments "
                              f"must be equal, got {jt1:g} and {jt2:g}")
        if ja > 2 * jt1 * (1 + 1e-12):
            raise ConfigError("rotors[].inertia", f"violates the triangle inequality Ja <= 2 Jt ({ja:g} > "
                              f"2 x {jt1:g}): no rigid body has these moments")
        object.__setattr__(self, "inertia", inertia)


@dataclass(frozen=True)
class Rod:
    """A uniform clamped-free Euler-Bernoulli rod (boom).

    Parameters
    ----------
    kind : {"radial", "axial"}
        Radial rods lie perpendicular to the spin axis, axial rods along it.
    length : float
        Length l in m, > 0.
    mass_per_length : float
        mu in kg/m, > 0.
    bending_stiffness : float
        EI in N m^2, the same in both bending planes, > 0.
    root : float
        Radial: distance in m of the root from the hub's axis 3 (>= 0).
        Axial: coordinate in m of the root along axis 3 (signed).
    direction : {"+3", "-3"}
        Axial rods only: which way the rod points.
    azimuth_deg : float
        Radial rods only: angle in degrees of the rod from axis 1 about axis 3.
    height : float
        Radial rods only: height in m of the root above the body's equatorial
        plane.
    tip_mass : float
        Point mass in kg at the free end, >= 0.
    damping : float
        Kelvin-Voigt retardation time in s, >= 0: bending moment
        ``EI (curvature + damping * curvature rate)`` in the rod's material
        frame.
    """

    kind: str
    length: float
    mass_per_length: float
    bending_stiffness: float
    root: float = 0.0
    direction: str = "+3"
    azimuth_deg: float = 0.0
    height: float = 0.0
    tip_mass: float = 0.0
    damping: float = 0.0

    def __post_init__(self):
        _choice("rods[].kind", self.kind, ROD_KINDS)
        for name in ("length", "mass_per_length", "bending_stiffness"):
            object.__setattr__(self, name, _number(f"rods[].{name}", getattr(self, name), positive=True))
        for name in ("tip_mass", "damping"):
            object.__setattr__(self, name, _number(f"rods[].{name}", getattr(self, name), nonnegative=True))
        object.__setattr__(self, "root", _number("rods[].root", self.root, nonnegative=self.kind == RADIAL))
        for name in ("azimuth_deg", "height"):
            object.__setattr__(self, name, _number(f"rods[].{name}", getattr(self, name)))
        _choice("rods[].direction", self.direction, DIRECTIONS)

    @property
    def mass(self) -> float:
        """Rod mass without the tip mass, kg."""
        return self.mass_per_length * self.length


@dataclass(frozen=True)
class RodFrame:
    """A rod in Kulla's body frame (origin at the composite centre of mass).

    Attributes
    ----------
    index : int
        Position of the rod in ``System.rods``.
    root_position : ndarray, shape (3,)
        Root point in m.
    direction : ndarray, shape (3,)
        Unit vector from root to tip.
    r : float
        Radial rod: signed distance in m of the root from the spin axis along
        ``direction``. Axial rod: signed distance of the root from the
        equatorial plane along ``direction`` (Kulla's r, both cases).
    h : float
        Radial rod: height of the root above the composite equatorial plane,
        m (0 for axial rods).
    phi : float
        Radial rod: azimuth in rad (0 for axial rods).
    sign : int
        Axial rod: +1 for "+3", -1 for "-3" (+1 for radial rods).
    epsilon : float
        EI / (W^2 mu l^4), dimensionless.
    rho : float
        r / l.
    tip_mass_ratio : float
        m / (mu l).
    """

    index: int
    rod: Rod
    root_position: np.ndarray
    direction: np.ndarray
    r: float
    h: float
    phi: float
    sign: int
    epsilon: float
    rho: float
    tip_mass_ratio: float


@dataclass(frozen=True)
class System:
    """A spinning rigid body carrying rods and rotors.

    Parameters
    ----------
    spin_rate : float
        Mean spin rate W about body axis 3, rad/s, > 0.
    body : Body
        The rigid central body.
    rods : tuple of Rod
    rotors : tuple of Rotor
    translation : {"free", "fixed"}
        "fixed": the body frame's origin (composite centre of mass) is held
        inertially fixed.
    name : str
        Free text.

    Construction validates the equilibrium: axis 3 must be a principal axis
    of the composite (I13 = I23 = 0), radial rods must point away from the
    composite spin axis and axial rods must lie on it, since otherwise steady
    spin about axis 3 with straight rods is not an equilibrium.
    """

    spin_rate: float
    body: Body
    rods: tuple[Rod, ...] = ()
    rotors: tuple[Rotor, ...] = ()
    translation: str = "free"
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "spin_rate", _number("spin_rate", self.spin_rate, positive=True))
        _choice("translation", self.translation, TRANSLATIONS)
        if not isinstance(self.name, str):
            raise ConfigError("name", f"must be a string, got {self.name!r}")
        if not isinstance(self.body, Body):
            raise ConfigError("body", f"must be a Body, got {type(self.body).__name__}")
        for attr, cls in (("rods", Rod), ("rotors", Rotor)):
            items = tuple(getattr(self, attr))
            for i, item in enumerate(items):
                if not isinstance(item, cls):
                    raise ConfigError(f"{attr}[{i}]", f"must be a {cls.__name__}, got {type(item).__name__}")
            object.__setattr__(self, attr, items)
        given = [i for i, r in enumerate(self.rotors) if r.inertia is not None]
        if given:  # the rotors are part of the body: their moments must leave it a rigid body
            hub = np.array(self.body.inertia) - np.sum([self.rotors[i].inertia for i in given], axis=0)
            h1, h2, h3 = hub
            if not (min(hub) > 0 and h1 + h2 >= h3 and h2 + h3 >= h1 and h1 + h3 >= h2):
                raise ConfigError(f"rotors[{given[0]}].inertia",
                                  f"the rotors' inertias do not fit inside body.inertia = {list(self.body.inertia)} "
                                  f"(which includes them): the rest would be [{h1:g}, {h2:g}, {h3:g}] kg m^2, "
                                  "not a rigid body's moments (positive, triangle inequality)")
        self._check_equilibrium()

    # -- derived quantities -------------------------------------------------

    @property
    def rotor_momentum(self) -> float:
        """Total relative angular momentum R of the rotors along +3, N m s."""
        return float(sum(r.momentum for r in self.rotors))

    @property
    def fixed_translation(self) -> bool:
        return self.translation == "fixed"

    @cached_property
    def _geometry(self) -> "_Geometry":
        # computed (and validated) at construction; shared by systems with the same geometry
        return _geometry(self.body, self.rods)

    @cached_property
    def mass_properties(self) -> MassProperties:
        """Composite mass properties, see :class:`MassProperties`."""
        g = self._geometry
        return MassProperties(mass=g.mass, center_of_mass=g.center_of_mass.copy(), inertia=g.inertia.copy())

    @cached_property
    def rod_frames(self) -> tuple[RodFrame, ...]:
        """Each rod in Kulla's body frame, see :class:`RodFrame`."""
        g = self._geometry
        roots, directions = g.roots.copy(), g.directions.copy()
        W2 = self.spin_rate ** 2
        return tuple(
            RodFrame(i, rod, roots[i], directions[i], r, h, phi, sign,
                     rod.bending_stiffness / (W2 * rod.mass_per_length * rod.length ** 4), rho, beta)
            for i, (rod, r, h, phi, sign, rho, beta) in enumerate(zip(self.rods, *g.frame_scalars)))

    def replace(self, **changes) -> "System":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # -- validation -------------------------------------------------------------

    def _check_equilibrium(self):
        self._geometry  # noqa: B018 (computing it validates it)


class _Geometry(NamedTuple):
    """What a system's mass properties and rod frames take from its body and rods.

    Arrays are never handed out: :class:`System` copies them.
    """

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    roots: np.ndarray        # (n, 3): root points about the composite centre of mass
    directions: np.ndarray   # (n, 3)
    frame_scalars: tuple     # (r, h, phi, sign, rho, tip_mass_ratio), one tuple each over the rods


#: Validated geometry by the fields it depends on. It is a pure function of the body and of each
#: rod's kind, direction, length, mass per length, root, azimuth, height and tip mass (not of EI,
#: damping, rotors or the spin rate), so scans of those build it once. The numbers are keyed by
#: their bits (0.0 and -0.0 differ), so a hit returns exactly what a computation would.
_GEOMETRY_CACHE: dict = {}
_GEOMETRY_CACHE_SIZE = 64
_PACK_BODY = struct.Struct("4d").pack
_PACK_ROD = struct.Struct("6d").pack


def _geometry(body: Body, rods: tuple) -> _Geometry:
    key = (type(body), _PACK_BODY(body.mass, *body.inertia),
           tuple([(type(rod), rod.kind, rod.direction,
                   _PACK_ROD(rod.length, rod.mass_per_length, rod.root, rod.azimuth_deg, rod.height, rod.tip_mass))
                  for rod in rods]))
    g = _GEOMETRY_CACHE.get(key)
    if g is None:
        g = _validated_geometry(body, rods)  # raises for an invalid geometry, which is not stored
        while len(_GEOMETRY_CACHE) >= _GEOMETRY_CACHE_SIZE:
            try:
                del _GEOMETRY_CACHE[next(iter(_GEOMETRY_CACHE))]
            except (KeyError, RuntimeError, StopIteration):  # another thread got there first
                break
        _GEOMETRY_CACHE[key] = g
    return g


def _validated_geometry(body: Body, rods: tuple) -> _Geometry:
    """Composite mass properties and rod frames (but eps), with the equilibrium checks."""

    mp, roots, directions = _composite(body, rods)
    J = mp.inertia
    scale = max(np.abs(np.diag(J)))
    for key, value in (("I13", J[0, 2]), ("I23", J[1, 2])):
        if abs(value) > GEOMETRY_RTOL * scale:
            raise ConfigError(
                "rods", f"axis 3 is not a principal axis of the composite body ({key} = {value:.6g} kg m^2, "
                f"principal moments of order {scale:.6g}): steady spin about axis 3 is not an "
                "equilibrium; arrange rod heights and azimuths symmetrically")
    n = len(rods)
    radial = [rod.kind == RADIAL for rod in rods]
    along = (roots[:, None, :] @ directions[:, :, None])[:, 0, 0]  # p0 @ e, rod by rod
    lateral = roots[:, :2] - np.where(np.array(radial, dtype=bool).reshape(n, 1),
                                      along[:, None] * directions[:, :2], 0.0)
    offsets = np.hypot(lateral[:, 0], lateral[:, 1]).tolist()
    along, heights = along.tolist(), roots[:, 2].tolist()
    r, h, phi, sign = [0.0] * n, [0.0] * n, [0.0] * n, [1] * n
    for i, rod in enumerate(rods):
        if radial[i]:
            r[i] = along[i]
            h[i] = heights[i]
            phi[i] = math.radians(rod.azimuth_deg)
            what = "does not point away from the composite spin axis"
        else:
            sign[i] = 1 if rod.direction == "+3" else -1
            r[i] = sign[i] * heights[i]
            what = "is not on the composite spin axis"
        if offsets[i] > GEOMETRY_RTOL * max(rod.length, abs(r[i]), 1.0):
            raise ConfigError(
                f"rods[{i}]", f"{what}: the composite centre of mass lies {offsets[i]:.6g} m off its "
                "line, so the centrifugal field would bend it at steady spin and the straight "
                "rod is not an equilibrium")
    rho = tuple(ri / rod.length for ri, rod in zip(r, rods))
    beta = tuple(rod.tip_mass / (rod.mass_per_length * rod.length) for rod in rods)
    return _Geometry(mp.mass, mp.center_of_mass, mp.inertia, roots, directions,
                     (tuple(r), tuple(h), tuple(phi), tuple(sign), rho, beta))


def rod_direction(rod: Rod) -> np.ndarray:
    """Unit vector from root to tip in body axes, shape (3,)."""
    if rod.kind == RADIAL:
        phi = math.radians(rod.azimuth_deg)
        e = np.array([math.cos(phi), math.sin(phi), 0.0])
        e[np.abs(e) < 1e-15] = 0.0  # exact zeros at multiples of 90 degrees
        return e
    return np.array([0.0, 0.0, 1.0 if rod.direction == "+3" else -1.0])


def rod_root_in_hub_frame(rod: Rod) -> np.ndarray:
    """Root point relative to the central body's centre of mass, m, shape (3,)."""
    if rod.kind == RADIAL:
        return rod.root * rod_direction(rod) + np.array([0.0, 0.0, rod.height])
    return np.array([0.0, 0.0, rod.root])
