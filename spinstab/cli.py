"""The ``spinstab`` command line.

``spinstab check CONFIG...`` is part of the core; the analysis commands
(stability, frequencies, limit, figures, convergence, simulate, compare,
report) are registered by the model packages, each through a ``register``
function in its ``cli`` module, so that every model owns its own commands.
A model package that cannot be imported is an installation error, said so.

Exit status: 0 success, 2 invalid input (one line on stderr naming the file,
key and reason), 3 numerical trouble (the computation could not give a
trustworthy number; the message says why and with which settings).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys

import numpy as np

from .config import load_system
from .errors import ConfigError, NumericalError

#: Modules that add subcommands; each defines ``register(subparsers)``.
COMMAND_MODULES = (
    "spinstab.impedance.cli",
    "spinstab.modal.cli",
    "spinstab.multibody.cli",
    "spinstab.comparisons.cli",
)


def to_jsonable(obj):
    """Convert numpy scalars/arrays (recursively) to plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        return float(obj)
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    return obj


def print_json(obj, stream=None):
    """Print one JSON object on one line."""
    print(json.dumps(to_jsonable(obj)), file=stream or sys.stdout)


def table(rows, headers) -> str:
    """Plain-text table with right-aligned columns."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def check_summary(system) -> dict:
    """The ``check --json`` object: mass properties and rod groups (SI)."""
    mp = system.mass_properties
    return {
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass,
        "inertia": mp.inertia,
        "rods": [{"epsilon": f.epsilon, "rho": f.rho, "tip_mass_ratio": f.tip_mass_ratio}
                 for f in system.rod_frames],
    }


def _cmd_check(args) -> int:
    for path in args.config:
        system = load_system(path)
        summary = check_summary(system)
        if args.json:
            if len(args.config) > 1:
                summary = {"config": path, **summary}
            print_json(summary)
            continue
        mp = system.mass_properties
        print(f"{path}: {system.name or '(unnamed)'}: valid")
        print(f"  spin rate {system.spin_rate:g} rad/s, translation {system.translation}, "
              f"rotor momentum {system.rotor_momentum:g} N m s")
        print(f"  composite mass {mp.mass:.6g} kg, centre of mass "
              f"[{', '.join(f'{v:.6g}' for v in mp.center_of_mass)}] m from the body's")
        print("  composite inertia about its centre of mass, kg m^2:")
        for row in mp.inertia:
            print("    [" + ", ".join(f"{v:12.6g}" for v in row) + "]")
        if system.rods:
            rows = [(f.index, f.rod.kind, f"{f.r:.6g}", f"{f.h:.6g}", f"{f.rod.azimuth_deg:g}"
                     if f.rod.kind == "radial" else f.rod.direction, f"{f.epsilon:.6g}",
                     f"{f.rho:.6g}", f"{f.tip_mass_ratio:.6g}") for f in system.rod_frames]
            print(table(rows, ["rod", "kind", "r [m]", "h [m]", "azimuth/dir", "epsilon", "rho",
                               "tip ratio"]))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="spinstab",
        description="Attitude stability of spinning spacecraft with elastic booms (Kulla's exact "
                    "impedance model, a truncated modal model and an exudyn multibody witness).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    p = sub.add_parser("check", help="validate configurations; print mass properties and rod groups")
    p.add_argument("config", nargs="+", help="TOML system description(s)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object per configuration (one line each)")
    p.set_defaults(func=_cmd_check)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name and name.startswith(exc.name):
                sys.exit(f"spinstab: cannot import {exc.name}: spinstab is not installed, or is run from "
                         "the source tree (the model folders impedance/, modal/, multibody/, comparisons/ "
                         "become spinstab.* only on installation): pip install . (or -e .)")
            raise
        module.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as err:
        print(f"spinstab: error: {err}", file=sys.stderr)
        return 2
    except NumericalError as err:
        print(f"spinstab: numerical trouble: {err}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("spinstab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
