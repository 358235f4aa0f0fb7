"""Parameter paths: name one number of a system description.

Syntax (shared by every command that varies a parameter)::

    spin_rate
    body.mass
    body.inertia[2]
    rods[0].bending_stiffness
    rods[*].bending_stiffness      # the same value on every rod
    rods[radial].bending_stiffness # ... on every radial rod
    rods[axial].tip_mass           # ... on every axial rod
    rotors[0].momentum

``rods[*].azimuth_deg`` and ``rods[*].height`` (radial-only keys) select the
radial rods. On a craft whose rods differ in the value (radial and axial
booms of different stiffness), ``rods[*]`` is refused with a pointer to
``rods[radial]`` / ``rods[axial]``.

:func:`get_parameter` reads the value (for ``[*]``: the common value, an error
if the rods differ), :func:`set_parameter` returns a new, validated
:class:`~spinstab.system.System` with the value set.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import re

from .errors import ConfigError
from .system import Body, System

_SEGMENT = re.compile(r"^(?P<name>[a-z_0-9]+)(\[(?P<index>\*|\d+|radial|axial)\])?$")
#: Selectors of a group of rods.
_SELECTORS = ("*", "radial", "axial")
_RADIAL_ONLY = ("azimuth_deg", "height")
_NUMERIC = {
    "system": ("spin_rate",),
    "body": ("mass", "inertia"),
    "rods": ("length", "mass_per_length", "bending_stiffness", "root", "azimuth_deg", "height",
             "tip_mass", "damping"),
    "rotors": ("momentum",),
}


def _fail(path: str, reason: str):
    raise ConfigError(f"parameter path '{path}'", reason)


def _suggest(name, valid):
    near = difflib.get_close_matches(name, valid, n=1)
    return f"; did you mean '{near[0]}'?" if near else f"; valid: {', '.join(valid)}"


def parse_path(path: str):
    """Split a parameter path into ``(group, index, field, component)``.

    ``group`` is "system", "body", "rods" or "rotors"; ``index`` an int, "*",
    "radial", "axial" (rods only) or None; ``component`` the index into a vector field (body.inertia) or
    None.
    """
    if type(path) is str:  # (a str subclass might hash differently: parsed every time)
        return _parse_str(path)
    return _parse(path)


@functools.lru_cache(maxsize=256)
def _parse_str(path: str):
    # pure: scans set the same path again and again (errors are raised, never cached)
    return _parse(path)


def _parse(path):
    if not isinstance(path, str) or not path:
        _fail(str(path), "must be a non-empty string such as 'rods[0].bending_stiffness'")
    parts = path.split(".")
    segs = []
    for p in parts:
        m = _SEGMENT.match(p)
        if not m:
            _fail(path, f"cannot parse '{p}'")
        segs.append((m["name"], m["index"]))
    if len(segs) == 1:
        name, idx = segs[0]
        if name not in _NUMERIC["system"] or idx is not None:
            _fail(path, "unknown parameter" + _suggest(name, ["spin_rate", "body.mass", "body.inertia[0]",
                                                               "rods[0].length", "rotors[0].momentum"]))
        return "system", None, name, None
    if len(segs) != 2:
        _fail(path, "too many parts")
    (group, gidx), (fld, fidx) = segs
    if group == "body":
        if gidx is not None:
            _fail(path, "'body' takes no index")
        if fld not in _NUMERIC["body"]:
            _fail(path, "unknown body field" + _suggest(fld, _NUMERIC["body"]))
        if fld == "inertia":
            if fidx is None or fidx == "*" or int(fidx) > 2:
                _fail(path, "give one component, body.inertia[0], [1] or [2]")
            return "body", None, fld, int(fidx)
        if fidx is not None:
            _fail(path, f"'body.{fld}' takes no index")
        return "body", None, fld, None
    if group in ("rods", "rotors"):
        if gidx is None:
            _fail(path, f"needs an index, e.g. '{group}[0].{fld}' or '{group}[*].{fld}'"
                  + (f" or '{group}[radial].{fld}'" if group == "rods" else ""))
        if fld not in _NUMERIC[group]:
            _fail(path, f"unknown {group[:-1]} field" + _suggest(fld, _NUMERIC[group]))
        if fidx is not None:
            _fail(path, f"'{fld}' takes no index")
        if gidx in ("radial", "axial") and group != "rods":
            _fail(path, f"'[{gidx}]' selects rods; rotors take an index or [*]")
        if gidx == "axial" and fld in _RADIAL_ONLY:
            _fail(path, f"'{fld}' applies only to radial rods")
        return group, gidx if gidx in _SELECTORS else int(gidx), fld, None
    _fail(path, "unknown group" + _suggest(group, ["spin_rate", "body", "rods", "rotors"]))


def _indices(system: System, path: str, group: str, index, fld: str = ""):
    items = getattr(system, group)
    if index in _SELECTORS:
        kind = index if index != "*" else ("radial" if fld in _RADIAL_ONLY else None)
        chosen = [i for i, item in enumerate(items) if kind is None or item.kind == kind]
        if not chosen:
            _fail(path, f"the system has no {group}" if kind is None else f"the system has no {kind} rods")
        return chosen
    if index >= len(items):
        _fail(path, f"index {index} out of range: the system has {len(items)} {group}")
    return [index]


def get_parameter(system: System, path: str) -> float:
    """Value of the parameter at ``path`` (SI units, degrees for azimuth_deg)."""
    group, index, fld, comp = parse_path(path)
    if group == "system":
        return float(getattr(system, fld))
    if group == "body":
        value = getattr(system.body, fld)
        return float(value[comp] if comp is not None else value)
    chosen = _indices(system, path, group, index, fld)
    values = {float(getattr(getattr(system, group)[i], fld)) for i in chosen}
    if len(values) > 1:
        hint = ""
        if group == "rods" and index == "*" and len({system.rods[i].kind for i in chosen}) > 1:
            hint = f"; select one kind: 'rods[radial].{fld}' or 'rods[axial].{fld}'"
        _fail(path, f"the {group} have different values {sorted(values)}" + (hint or
              f"; give one index, e.g. '{group}[{chosen[0]}].{fld}'"))
    return values.pop()


def set_parameter(system: System, path: str, value: float) -> System:
    """A copy of ``system`` with the parameter at ``path`` set to ``value``.

    The copy is validated again: a value that makes the system invalid raises
    :class:`~spinstab.errors.ConfigError` naming the path.
    """
    group, index, fld, comp = parse_path(path)
    value = float(value)
    try:
        if group == "system":
            return dataclasses.replace(system, **{fld: value})
        if group == "body":
            if comp is not None:
                inertia = list(system.body.inertia)
                inertia[comp] = value
                body = Body(system.body.mass, tuple(inertia))
            else:
                body = dataclasses.replace(system.body, **{fld: value})
            return dataclasses.replace(system, body=body)
        items = list(getattr(system, group))
        for i in _indices(system, path, group, index, fld):
            items[i] = dataclasses.replace(items[i], **{fld: value})
        return dataclasses.replace(system, **{group: tuple(items)})
    except ConfigError as err:
        raise ConfigError(f"parameter path '{path}' = {value:g}", err.reason) from None


__all__ = ["parse_path", "get_parameter", "set_parameter"]
