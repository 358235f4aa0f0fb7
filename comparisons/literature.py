"""Literature values and closed forms used as references by the comparisons.

Each reference is a function ``(system, params) -> Reference`` registered in
:data:`REFERENCES` under the name a case file uses (``source = "..."``). A
reference carries its values, the tolerance the exact model is held to
against it and the reason for that tolerance (printed digits, or the
measured size of the neglected effect), and its provenance.

Sources
-------
``hodges_rutkowski_1981``
    Rotating uniform cantilever, zero hub radius, no tip mass: flapwise
    (meridian) frequencies 1-3 and the first in-plane (equatorial) one, in
    units of ``sqrt(EI / (mu l^4))``, at the speed ``lambda = W sqrt(mu l^4 /
    EI)``. D. H. Hodges and M. J. Rutkowski, "Free-vibration analysis of
    rotating beams by a variable-order finite-element method", AIAA J. 19
    (1981) 1459-1466; the same values in Wright, Smith, Thresher and Wang,
    "Vibration modes of centrifugally stiffened beams", J. Appl. Mech. 49
    (1982) 197-202. Copied (six decimals, as printed) from
    the papers (impedance/DERIVATION.md, "Reference results and checks")
    and tests/test_impedance_rod_solvers.py.
    Tolerance: half a unit of the sixth decimal.
``kulla_eq29a``
    Kulla's cable-boom criterion (eq. 27, 29a, 29b; origin inertially fixed,
    eps -> 0): the margin about axis 2 (``K[0, 0]``) and, because eq. 29a is
    linear in the hub's I3 with unit coefficient, the critical
    ``body.inertia[2]``. It is the eps -> 0 limit: the exact model differs by
    the root boundary layer of width ~ sqrt(eps) l; the tolerance is the
    case's ``rtol`` (a measured bound at the case's eps, stated in the file).
``kulla_eq30``
    Model 1 (point masses on massless springs on the spin axis): the critical
    spring, ``omega_n^2 / W^2 = 1 + 2 m a^2 / (I3 - I1)``, expressed as the
    critical ``rods[*].bending_stiffness`` of light axial rods with tip masses
    (spring ``k = 3 EI / l^3``, ``a = r + l``). The rods' own mass (ratio
    ``mu l / m``) is what eq. 30 neglects: tolerance ``mu l / m`` (the
    measured deviation is 0.41 mu l / m, tests/test_impedance_closed_forms.py).
``kulla_eq34``
    Model 2 (two equal continuous axial rods, eq. 32-34 with the exact
    constant 1/beta1^4 = 0.0808907 instead of the scan's 0.0807): the
    critical ``body.inertia[2]`` (Ref. 1's C) and the margin ``K[0, 0]``
    (eq. 32). Exact (no neglected effect): tolerance 1e-10.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from .quantities import decoupled_component
from ..system import AXIAL, RADIAL

from ..literature import (ROTATING_CANTILEVER_HALF_DIGIT, ROTATING_CANTILEVER_PROVENANCE,  # noqa: F401
                          ROTATING_CANTILEVER_TABLE)


@dataclass
class Reference:
    """A literature value or closed form for some components of a quantity.

    Attributes
    ----------
    quantity : str
        "margin", "critical" or "decoupled" (see :mod:`.harness`).
    values : dict
        Component label -> value (SI units of the quantity).
    rtol : dict
        Component label -> relative tolerance the exact model is held to.
    basis : str
        Why that tolerance.
    source : str
        Provenance (short citation).
    """

    quantity: str
    values: dict
    rtol: dict
    basis: str
    source: str
    name: str = ""
    extra: dict = field(default_factory=dict)


def _param(params: dict, key: str, kind=float, default=None):
    if key not in params:
        if default is not None:
            return default
        raise ConfigError(f"compare.reference.{key}", "missing required key")
    value = params[key]
    try:
        return kind(value)
    except (TypeError, ValueError):
        raise ConfigError(f"compare.reference.{key}", f"must be {kind.__name__}, got {value!r}") from None


def hodges_rutkowski(system, params: dict) -> Reference:
    """Decoupled frequencies of a radial rod from the rotating-cantilever table.

    ``params``: ``rod`` (index, default 0). The rod must be radial with
    rho = 0 and no tip mass, and its speed ``W sqrt(mu l^4/EI)`` must be one
    of the table's (to 1e-9).
    """
    index = int(params.get("rod", 0))
    if not 0 <= index < len(system.rods):
        raise ConfigError("compare.reference.rod", f"no rod {index} (the system has {len(system.rods)})")
    fr = system.rod_frames[index]
    rod = fr.rod
    if rod.kind != RADIAL or abs(fr.rho) > 1e-12 or rod.tip_mass != 0.0:
        raise ConfigError("compare.reference.source", "hodges_rutkowski_1981 needs a radial rod at rho = 0 "
                          f"without tip mass (rod {index}: {rod.kind}, rho = {fr.rho:g}, "
                          f"tip mass {rod.tip_mass:g} kg)")
    unit = np.sqrt(rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))
    speed = system.spin_rate / unit
    key = min(ROTATING_CANTILEVER_TABLE, key=lambda k: abs(k - speed))
    if abs(key - speed) > 1e-9 * max(1.0, speed):
        raise ConfigError("spin_rate", f"speed W sqrt(mu l^4/EI) = {speed:.12g} is not in the rotating-cantilever "
                          f"table (speeds {sorted(ROTATING_CANTILEVER_TABLE)})")
    f1, f2, f3, lag1 = ROTATING_CANTILEVER_TABLE[key]
    values, rtol = {}, {}
    for label, v in ((decoupled_component(index, "meridian", 1), f1), (decoupled_component(index, "meridian", 2), f2),
                     (decoupled_component(index, "meridian", 3), f3), (decoupled_component(index, "equatorial", 1), lag1)):
        values[label] = v * unit
        rtol[label] = ROTATING_CANTILEVER_HALF_DIGIT / v
    return Reference("decoupled", values, rtol, "half a unit of the sixth printed decimal",
                     ROTATING_CANTILEVER_PROVENANCE + f"; speed {key}", "hodges_rutkowski_1981",
                     {"speed": key})


def kulla_eq29a(system, params: dict) -> Reference:
    """Cable-boom criterion eq. 29a (axis 2): margin K[0, 0] and critical body.inertia[2].

    ``params``: ``rtol`` (required: the measured boundary-layer deviation at
    the case's eps, see the case file), ``quantity`` ("margin" or
    "critical").
    """
    from ..impedance.closed_forms import cable_boom_criterion

    if system.translation != "fixed":
        raise ConfigError("translation", "eq. 29a holds with the origin inertially fixed: use translation = \"fixed\"")
    rtol = _param(params, "rtol")
    # axis 2 (Kulla's case) is K[0, 0], axis 1 is K[1, 1] (closed_forms.stab_margin)
    k11, k22 = cable_boom_criterion(system, axis=2), cable_boom_criterion(system, axis=1)
    quantity = params.get("quantity", "margin")
    basis = params.get("basis", f"eps -> 0 limit; root boundary layer ~ sqrt(eps): measured bound {rtol:g}")
    if quantity == "margin":
        return Reference("margin", {"K11": k11, "K22": k22}, {"K11": rtol, "K22": rtol}, basis,
                         "Kulla eq. 27, 29a, 29b", "kulla_eq29a")
    if quantity == "critical":
        # stable iff both margins >= 0; each is I~3 plus a constant: the larger root governs
        label = "body.inertia[2]"
        crit = system.body.inertia[2] - min(k11, k22)
        return Reference("critical", {label: crit}, {label: rtol}, basis, "Kulla eq. 29a (linear in I~3)",
                         "kulla_eq29a")
    raise ConfigError("compare.reference.quantity", f"kulla_eq29a gives 'margin' or 'critical', got {quantity!r}")


def kulla_eq30(system, params: dict) -> Reference:
    """Model 1, eq. 30: critical rods[*].bending_stiffness of two light axial rods with tip masses."""
    from ..impedance.closed_forms import model1_critical_frequency_ratio

    rods = system.rod_frames
    if len(rods) != 2 or any(f.rod.kind != AXIAL for f in rods):
        raise ConfigError("rods", "kulla_eq30 (Model 1) needs exactly two axial rods")
    a, b = rods[0].rod, rods[1].rod
    if (a.length, a.mass_per_length, a.tip_mass) != (b.length, b.mass_per_length, b.tip_mass) \
            or abs(rods[0].r - rods[1].r) > 1e-12 * a.length or a.tip_mass <= 0:
        raise ConfigError("rods", "kulla_eq30 needs two equal opposite axial rods with tip masses")
    J = system.mass_properties.inertia
    m, l, W = a.tip_mass, a.length, system.spin_rate
    ratio = float(model1_critical_frequency_ratio(J[0, 0], J[2, 2], m, rods[0].r + l))
    ei = ratio * W ** 2 * m * l ** 3 / 3.0  # omega_n^2 = k / m, k = 3 EI / l^3
    rtol = a.mass_per_length * l / m
    label = "rods[*].bending_stiffness"
    return Reference("critical", {label: ei}, {label: rtol},
                     f"eq. 30 neglects the rods' own mass: mu l / m = {rtol:.3g}",
                     "Kulla eq. 30 (Model 1 of Ref. 1)", "kulla_eq30")


def kulla_eq34(system, params: dict) -> Reference:
    """Model 2, eq. 32-34: critical body.inertia[2] (C) or the margin K[0, 0] (eq. 32)."""
    from ..derived import rod_frequency_scale
    from ..impedance.closed_forms import BETA1, model2_critical_c_over_a, model2_margin

    rods = system.rod_frames
    if len(rods) != 2 or any(f.rod.kind != AXIAL for f in rods):
        raise ConfigError("rods", "kulla_eq34 (Model 2) needs exactly two axial rods")
    a = rods[0].rod
    if rods[0].rod.tip_mass or rods[1].rod.tip_mass:
        raise ConfigError("rods", "kulla_eq34 (Model 2) has no tip masses")
    J = system.mass_properties.inertia
    mu, l, r = a.mass_per_length, a.length, rods[0].r
    rho = r / l
    quantity = params.get("quantity", "critical")
    rtol = float(params.get("rtol", 1e-10))
    basis = "exact closed form (eq. 32 = eq. 28 for the pair), rounding only"
    if quantity == "margin":
        value = model2_margin(J[0, 0], J[2, 2], mu, l, r, rods[0].epsilon)
        return Reference("margin", {"K11": value}, {"K11": rtol}, basis, "Kulla eq. 32", "kulla_eq34")
    # Ref. 1's notation: A = I1 without the rods' own transverse inertia, R2 = 2 mu l^3 (1/3 + rho + rho^2) / A
    A = J[0, 0] - 2 * mu * l ** 3 * (1 / 3 + rho + rho ** 2)
    R2 = 2 * mu * l ** 3 * (1 / 3 + rho + rho ** 2) / A
    omega1 = BETA1 ** 2 * rod_frequency_scale(a)
    x = (system.spin_rate / omega1) ** 2
    c_over_a = float(model2_critical_c_over_a(R2, rho, x))
    # C is the composite I3; the axial rods add nothing to it, so the hub's I3 is C
    label = "body.inertia[2]"
    return Reference("critical", {label: A * c_over_a}, {label: rtol}, basis,
                     "Kulla eq. 33, 34 (Model 2 of Ref. 1, exact constant 0.0808907)", "kulla_eq34",
                     {"W2_over_omega1_2": x, "R2": R2, "rho": rho})


#: name -> function(system, params) -> Reference
REFERENCES = {
    "hodges_rutkowski_1981": hodges_rutkowski,
    "kulla_eq29a": kulla_eq29a,
    "kulla_eq30": kulla_eq30,
    "kulla_eq34": kulla_eq34,
}


def reference(system, params: dict) -> Reference:
    """Evaluate the reference named by ``params["source"]`` for ``system``."""
    source = params.get("source")
    if source not in REFERENCES:
        raise ConfigError("compare.reference.source", f"unknown source {source!r}; known: {', '.join(REFERENCES)}")
    return REFERENCES[source](system, params)
