"""Reading and writing system descriptions (TOML).

The schema (SI units, angles in degrees)::

    name = "four-boom prolate spinner"   # optional
    spin_rate = 1.2                      # rad/s, > 0
    translation = "free"                 # "free" (default) or "fixed"

    [body]
    mass = 300.0                         # kg
    inertia = [250.0, 250.0, 200.0]      # kg m^2, principal, about the body's own centre of mass

    [[rotors]]                           # optional, repeatable
    momentum = 60.0                      # N m s, relative spin momentum along +3
    inertia = [10.0, 10.0, 20.0]         # kg m^2, optional: [Jt, Jt, Ja] of the rotor (multibody only;
                                         # part of body.inertia; default: a disc of half the spare I3)

    [[rods]]                             # optional, repeatable
    kind = "radial"                      # "radial" or "axial"
    length = 6.0                         # m
    mass_per_length = 0.3                # kg/m
    bending_stiffness = 40.0             # N m^2
    root = 0.8                           # m
    direction = "+3"                     # axial only
    azimuth_deg = 0.0                    # radial only
    height = 0.0                         # radial only
    tip_mass = 0.0                       # kg
    damping = 0.0                        # s, Kelvin-Voigt retardation time

Every error is a :class:`~spinstab.errors.ConfigError` naming the file, the
key (with the rod's index) and the reason.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from pathlib import Path

from .errors import ConfigError
from .system import AXIAL, RADIAL, Body, Rod, Rotor, System

TOP_KEYS = ("name", "spin_rate", "translation", "body", "rotors", "rods")
REQUIRED_TOP = ("spin_rate", "body")
BODY_KEYS = ("mass", "inertia")
ROTOR_KEYS = ("momentum", "inertia")
ROTOR_REQUIRED = ("momentum",)
ROD_KEYS = ("kind", "length", "mass_per_length", "bending_stiffness", "root", "direction",
            "azimuth_deg", "height", "tip_mass", "damping")
ROD_REQUIRED = ("kind", "length", "mass_per_length", "bending_stiffness", "root")
RADIAL_ONLY = ("azimuth_deg", "height")
AXIAL_ONLY = ("direction",)


def _check_keys(table: dict, allowed, required, prefix: str):
    if not isinstance(table, dict):
        raise ConfigError(prefix.rstrip("."), f"must be a table, got {type(table).__name__} {table!r}")
    for key in table:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean '{near[0]}'?" if near else f"; valid keys: {', '.join(allowed)}"
            raise ConfigError(prefix + key, "unknown key" + hint)
    for key in required:
        if key not in table:
            raise ConfigError(prefix + key, "missing required key")


def _reindex(err: ConfigError, prefix: str) -> ConfigError:
    """Turn the index-free key of a dataclass error into the file's key."""
    key = err.key
    for generic in ("rods[].", "rotors[]."):
        if key.startswith(generic):
            key = prefix + key[len(generic):]
    return ConfigError(key, err.reason, err.source)


def _array_of_tables(data: dict, name: str) -> list:
    items = data.get(name, [])
    if not isinstance(items, list):
        raise ConfigError(name, f"must be an array of tables ([[{name}]]), got {type(items).__name__}")
    return items


def system_from_dict(data: dict, source: str | None = None) -> System:
    """Build a :class:`System` from a parsed TOML document.

    Parameters
    ----------
    data : dict
        As returned by :func:`tomllib.load`.
    source : str, optional
        File name used in error messages.

    Raises
    ------
    ConfigError
    """
    try:
        _check_keys(data, TOP_KEYS, REQUIRED_TOP, "")
        _check_keys(data["body"], BODY_KEYS, BODY_KEYS, "body.")
        body = Body(**data["body"])
        rotors = []
        for i, item in enumerate(_array_of_tables(data, "rotors")):
            prefix = f"rotors[{i}]."
            _check_keys(item, ROTOR_KEYS, ROTOR_REQUIRED, prefix)
            try:
                rotors.append(Rotor(**item))
            except ConfigError as err:
                raise _reindex(err, prefix) from None
        rods = []
        for i, item in enumerate(_array_of_tables(data, "rods")):
            prefix = f"rods[{i}]."
            _check_keys(item, ROD_KEYS, ROD_REQUIRED, prefix)
            kind = item["kind"]
            wrong = RADIAL_ONLY if kind == AXIAL else AXIAL_ONLY if kind == RADIAL else ()
            for key in wrong:
                if key in item:
                    raise ConfigError(prefix + key, f"applies only to {'radial' if kind == AXIAL else 'axial'} "
                                      f"rods, this rod is {kind}")
            try:
                rods.append(Rod(**item))
            except ConfigError as err:
                raise _reindex(err, prefix) from None
        return System(spin_rate=data["spin_rate"], body=body, rods=tuple(rods), rotors=tuple(rotors),
                      translation=data.get("translation", "free"), name=data.get("name", ""))
    except ConfigError as err:
        raise err.with_source(source) if source else err from None


def read_toml(path) -> dict:
    """Parse a TOML file; every failure is a :class:`ConfigError` naming the file."""
    path = Path(path)
    try:
        # utf-8-sig: a byte-order mark written by some Windows editors is not TOML
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise ConfigError("", "no such file", str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("", f"cannot be read: {exc}", str(path)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("", f"is not valid TOML: {exc}", str(path)) from None


def load_system(path) -> System:
    """Read a system description from a TOML file.

    Parameters
    ----------
    path : str or Path

    Raises
    ------
    ConfigError
        If the file cannot be read, is not TOML, or describes an invalid
        system.
    """
    return system_from_dict(read_toml(path), str(path))


def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    return str(value)


def system_to_toml(system: System) -> str:
    """Write ``system`` in the file schema (round-trips through :func:`load_system`)."""
    lines = []
    if system.name:
        lines.append(f"name = {_toml_value(system.name)}")
    lines += [f"spin_rate = {_toml_value(system.spin_rate)}",
              f"translation = {_toml_value(system.translation)}", "", "[body]",
              f"mass = {_toml_value(system.body.mass)}",
              f"inertia = {_toml_value(system.body.inertia)}"]
    for rotor in system.rotors:
        lines += ["", "[[rotors]]", f"momentum = {_toml_value(rotor.momentum)}"]
        if rotor.inertia is not None:
            lines.append(f"inertia = {_toml_value(rotor.inertia)}")
    for rod in system.rods:
        lines += ["", "[[rods]]"]
        keys = [k for k in ROD_KEYS if not (k in (RADIAL_ONLY if rod.kind == AXIAL else AXIAL_ONLY))]
        lines += [f"{k} = {_toml_value(getattr(rod, k))}" for k in keys]
    return "\n".join(lines) + "\n"
