"""The case catalogue: system descriptions with the comparisons to make.

A case file is an ordinary spinstab system description (TOML, the schema of
:mod:`spinstab.config`) plus one extra top-level table, ``[compare]``, that
:func:`load_case` removes before handing the rest to
:func:`spinstab.system_from_dict` (whose loader rejects unknown keys). So a
case file is not a valid input of ``spinstab check``, but every plain system
description is a valid case: missing ``[compare]`` settings get defaults
(:func:`default_settings`). Bundled cases live in ``comparisons/cases/``
(installed as package data, :func:`catalogue`).

The ``[compare]`` table (every key optional)::

    [compare]
    provenance = "where the numbers come from"   # free text, shown in the report
    description = "what the case demonstrates"
    quantities = ["margin", "stable", "critical", "nutation", "decoupled"]
    methods = ["impedance", "modal", "multibody"]
    required_accuracy = 1e-3      # relative error every method must reach ("accurate" / "INACCURATE")

    [compare.critical]            # the critical parameter (Kulla's limit along a path)
    path = "spin_rate"            # spinstab parameter path
    lo = 0.1                      # range searched, SI units of the parameter
    hi = 3.0
    points = 41                   # scan points (optional)

    [[compare.reference]]         # literature or closed form (repeatable)
    source = "kulla_eq34"         # see spinstab.comparisons.literature.REFERENCES
    quantity = "critical"         # source-specific options follow
    rtol = 1e-10

    [compare.campbell]            # Campbell diagram: natural frequencies versus a parameter
    path = "spin_rate"
    lo = 0.1
    hi = 3.0

    [compare.map]                 # stability map over two parameters
    x = { path = "spin_rate", lo = 0.2, hi = 3.0 }
    y = { path = "rods[*].bending_stiffness", lo = 0.5, hi = 20.0 }

    [compare.multibody]           # exudyn runs
    sides = [0.5, 1.5]            # values of compare.critical.path on both sides of the limit
    periods = 6                   # record length in nutation periods (full report)
    quick_periods = 3             # ... in the quick report
    max_duration = 600.0          # s simulated, cap per run
    elements = 8                  # cable elements per rod of the reported run
    companion_elements = 4        # a second run with fewer elements measures the element error (0: off)
    perturbation = 0.01

Every unknown key is refused with its name (ConfigError).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..config import read_toml, system_from_dict
from ..errors import ConfigError
from ..paths import get_parameter
from ..system import System

QUANTITIES = ("margin", "stable", "critical", "nutation", "decoupled")
METHODS = ("impedance", "modal", "multibody")

COMPARE_KEYS = ("provenance", "description", "quantities", "methods", "critical", "reference", "campbell",
                "map", "multibody", "required_accuracy")
#: Default accuracy requirement (relative) of every method against the exact model.
REQUIRED_ACCURACY = 1e-3
RANGE_KEYS = ("path", "lo", "hi", "points")
MULTIBODY_KEYS = ("sides", "periods", "quick_periods", "max_duration", "quick_max_duration", "elements",
                  "companion_elements", "perturbation", "step")


@dataclass
class Case:
    """A system and the comparisons to make on it.

    Attributes
    ----------
    name : str
        Short identifier (the file's stem).
    system : System
    settings : dict
        The ``[compare]`` table with defaults filled in (see module docstring).
    path : str or None
        The file it came from.
    """

    name: str
    system: System
    settings: dict = field(default_factory=dict)
    path: str | None = None

    @property
    def title(self) -> str:
        return self.system.name or self.name


def _check_keys(table, allowed, prefix):
    if not isinstance(table, dict):
        raise ConfigError(prefix, f"must be a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise ConfigError(f"{prefix}.{key}", f"unknown key; valid keys: {', '.join(allowed)}")


def _range(table, prefix, system):
    _check_keys(table, RANGE_KEYS, prefix)
    for key in ("path", "lo", "hi"):
        if key not in table:
            raise ConfigError(f"{prefix}.{key}", "missing required key")
    get_parameter(system, table["path"])
    lo, hi = table["lo"], table["hi"]
    for key, v in (("lo", lo), ("hi", hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"{prefix}.{key}", f"must be a finite number, got {v!r}")
    if not lo < hi:
        raise ConfigError(prefix, f"needs lo < hi, got {lo!r}, {hi!r}")
    out = {"path": table["path"], "lo": float(lo), "hi": float(hi)}
    if "points" in table:
        out["points"] = int(table["points"])
    return out


def _uniform(system, field_name):
    vals = {getattr(r, field_name) for r in system.rods}
    return vals.pop() if len(vals) == 1 else None


def default_settings(system: System) -> dict:
    """Defaults for a plain system description.

    Critical parameter: the spin rate over [W/20, 4 W]. Campbell diagram over
    the same range. Stability map: spin rate x the common bending stiffness
    of the rods over [EI/10, 10 EI] (hub I3 over +-30% when the rods differ
    or there are none). Multibody: the nominal system and one point beyond
    the nearest limit (chosen when the limit is known).
    """
    W = system.spin_rate
    crit = {"path": "spin_rate", "lo": W / 20, "hi": 4 * W}
    ei = _uniform(system, "bending_stiffness") if system.rods else None
    if ei is not None:
        y = {"path": "rods[*].bending_stiffness", "lo": ei / 10, "hi": ei * 10}
    else:
        i3 = system.body.inertia[2]
        y = {"path": "body.inertia[2]", "lo": 0.7 * i3, "hi": 1.3 * i3}
    return {
        "provenance": "", "description": "", "required_accuracy": REQUIRED_ACCURACY,
        "quantities": list(QUANTITIES), "methods": list(METHODS),
        "critical": dict(crit), "reference": [],
        "campbell": dict(crit),
        "map": {"x": dict(crit), "y": y},
        "multibody": {"sides": None, "periods": 8, "quick_periods": 3, "max_duration": 900.0,
                      "quick_max_duration": 150.0, "elements": 8, "companion_elements": 4, "perturbation": 0.01,
                      "step": None},
    }


def settings_from_dict(data: dict, system: System) -> dict:
    """Validate a ``[compare]`` table and fill in the defaults."""
    _check_keys(data, COMPARE_KEYS, "compare")
    out = default_settings(system)
    for key in ("provenance", "description"):
        if key in data:
            if not isinstance(data[key], str):
                raise ConfigError(f"compare.{key}", "must be a string")
            out[key] = data[key]
    for key, allowed in (("quantities", QUANTITIES), ("methods", METHODS)):
        if key in data:
            vals = data[key]
            if not isinstance(vals, list) or not all(v in allowed for v in vals):
                raise ConfigError(f"compare.{key}", f"must be a list of {', '.join(allowed)}; got {vals!r}")
            out[key] = list(vals)
    if "required_accuracy" in data:
        ra = data["required_accuracy"]
        if isinstance(ra, bool) or not isinstance(ra, (int, float)) or not math.isfinite(ra) or ra <= 0:
            raise ConfigError("compare.required_accuracy", f"must be a positive relative error, got {ra!r}")
        out["required_accuracy"] = float(ra)
    if "critical" in data:
        out["critical"] = _range(data["critical"], "compare.critical", system)
        out["campbell"] = dict(out["critical"]) if out["critical"]["path"] == "spin_rate" else out["campbell"]
    if "campbell" in data:
        out["campbell"] = _range(data["campbell"], "compare.campbell", system)
    if "map" in data:
        _check_keys(data["map"], ("x", "y"), "compare.map")
        for axis in ("x", "y"):
            if axis in data["map"]:
                out["map"][axis] = _range(data["map"][axis], f"compare.map.{axis}", system)
    if "reference" in data:
        refs = data["reference"]
        if isinstance(refs, dict):
            refs = [refs]
        if not isinstance(refs, list) or not all(isinstance(r, dict) and "source" in r for r in refs):
            raise ConfigError("compare.reference", "must be [[compare.reference]] tables, each with a 'source'")
        out["reference"] = [dict(r) for r in refs]
    if "multibody" in data:
        mb = data["multibody"]
        _check_keys(mb, MULTIBODY_KEYS, "compare.multibody")
        out["multibody"].update(mb)
    return out


def case_from_dict(data: dict, name: str = "case", source: str | None = None) -> Case:
    """Build a :class:`Case` from a parsed case file (the ``compare`` table is optional)."""
    data = copy.deepcopy(data)
    compare = data.pop("compare", {})
    system = system_from_dict(data, source)
    try:
        settings = settings_from_dict(compare, system)
    except ConfigError as err:
        raise (err.with_source(source) if source else err) from None
    return Case(name=name, system=system, settings=settings, path=source)


def load_case(path) -> Case:
    """Read a case file (or a plain system description) from ``path``.

    Raises
    ------
    ConfigError
        Unreadable file, invalid TOML, invalid system or ``[compare]`` table.
    """
    path = Path(path)
    data = read_toml(path)
    return case_from_dict(data, path.stem, str(path))


def catalogue_paths() -> list[Path]:
    """The bundled case files (``spinstab/comparisons/cases/*.toml``), sorted."""
    root = resources.files(__package__) / "cases"
    return sorted(Path(str(p)) for p in root.iterdir() if str(p).endswith(".toml"))


def catalogue() -> list[Case]:
    """Every bundled case, loaded."""
    return [load_case(p) for p in catalogue_paths()]


def get_case(name: str) -> Case:
    """A bundled case by name (file stem)."""
    for p in catalogue_paths():
        if p.stem == name:
            return load_case(p)
    raise ConfigError("case", f"no bundled case {name!r}; known: {', '.join(p.stem for p in catalogue_paths())}")
