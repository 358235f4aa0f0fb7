"""The quantities the harness compares, as types: components, unit, error scale.

=============  ===========================================  ======================  ================================
quantity       components                                   unit                    relative error scaled by
=============  ===========================================  ======================  ================================
margin         "min eig", "K11", "K22"                      kg m^2                  |reference| (>= 1e-9 max I)
stable         "" (the verdict)                             -                       (equality)
critical       "<path> #1", "<path> #2", ... (ascending)    the parameter's unit    |reference|
nutation       "frequency" (signed), "growth rate"          rad/s, 1/s              |reference|; growth: |s| exact
decoupled      "rod<i> <plane> <k>" (distinct rods)         rad/s                   |reference|
mobility       "max rel. error" (state spaces)              -                       (the value is the error)
=============  ===========================================  ======================  ================================
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import ConfigError

#: SI units of the parameters a critical path can name (spinstab.paths).
PATH_UNITS = {"spin_rate": "rad/s", "mass": "kg", "inertia": "kg m^2", "length": "m", "mass_per_length": "kg/m",
              "bending_stiffness": "N m^2", "root": "m", "azimuth_deg": "deg", "height": "m", "tip_mass": "kg",
              "damping": "s", "momentum": "N m s"}


def path_unit(path: str) -> str:
    """SI unit of the parameter a path names (its last attribute), "" if unknown.

    E.g. "spin_rate" -> "rad/s", "rods[0].length" -> "m".
    """
    leaf = path.split(".")[-1].split("[")[0]
    return PATH_UNITS.get(leaf, "")


def critical_component(path: str, index: int) -> str:
    """Display string of the ``index``-th (1-based, ascending) critical value of ``path``: "spin_rate #1"."""
    return f"{path} #{int(index)}"


def decoupled_component(rod: int, plane: str, order: int) -> str:
    """Display string of the ``order``-th (1-based) decoupled frequency of a rod in a plane: "rod0 meridian 1"."""
    return f"rod{int(rod)} {plane} {int(order)}"


@dataclass(frozen=True)
class Quantity:
    """One quantity of the verification matrix.

    Attributes
    ----------
    name : str
    description : str
    components : tuple of str or None
        The fixed components; None where the case names them (critical,
        decoupled: ``pattern``).
    units : dict
        Component -> SI unit ("" dimensionless; ``"*"`` the default).
    pattern : str
        Regular expression of the components when not fixed
        (``{path}`` the case's critical path).
    """

    name: str
    description: str
    components: tuple | None
    units: dict
    pattern: str = ""

    def unit(self, component: str = "", path: str | None = None) -> str:
        """SI unit of a component.

        Parameters
        ----------
        component : str
            The component's display string (ignored for "critical").
        path : str, optional
            "critical": the parameter path of the critical value (e.g.
            "spin_rate", "rods[0].length"); its unit is the quantity's unit
            ("" when no path is given).
        """
        if self.name == "critical":
            return path_unit(path) if path else ""
        return self.units.get(component, self.units.get("*", ""))

    def check(self, component: str, where: str, path: str = "spin_rate") -> None:
        """Raise ConfigError (naming ``where``) if ``component`` is not one of this quantity's."""
        if self.components is not None:
            if component not in self.components:
                raise ConfigError("component", f"{where}: unknown component of {self.name}; known: "
                                  + ", ".join(repr(c) for c in self.components))
            return
        pat = self.pattern.replace("{path}", re.escape(path))
        if not re.fullmatch(pat, component):
            raise ConfigError("component", f"{where}: {self.name} components are {self.description}")


QUANTITY = {q.name: q for q in (
    Quantity("margin", "smallest eigenvalue and diagonal of the margin matrix K", ("min eig", "K11", "K22"),
             {"*": "kg m^2"}),
    Quantity("stable", "the stability verdict with internal damping", ("",), {"*": ""}),
    Quantity("critical", "'<path> #1', '<path> #2', ... (the case's critical values, ascending)", None, {},
             r"{path} #\d+"),
    Quantity("nutation", "signed body-frame frequency (> 0 prograde) and growth rate", ("frequency", "growth rate"),
             {"frequency": "rad/s", "growth rate": "1/s"}),
    Quantity("decoupled", "'rod<i> <plane> <k>' (plane meridian, equatorial or axial), e.g. 'rod0 meridian 1'",
             None, {"*": "rad/s"}, r"rod\d+ (meridian|equatorial|axial) \d+"),
    Quantity("mobility", "largest relative error of the hub mobility against inv(A(s)) over the band",
             ("max rel. error",), {"*": ""}),
)}
