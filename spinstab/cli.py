"""The ``spinstab`` command line.

``spinstab check CONFIG...`` is part of the core; the analysis commands
(stability, frequencies, limit, figures, convergence, simulate, compare,
report) are registered by the model packages, each through a ``register``
function in its ``cli`` module, so that every model owns its own commands.
A model package that cannot be imported is an installation error, said so.

Exit status: 0 success, 2 invalid input (one line on stderr naming the file,
key and reason; also every malformed option, at argument parsing), 3
numerical trouble (the computation could not give a trustworthy number; the
message says why and with which settings), 141 when the reader of the output
went away (``spinstab ... | head``: no traceback).

The argument types :func:`finite_float`, :func:`positive_float` and
:func:`int_in` refuse non-finite numbers and out-of-range counts while the
command line is parsed, before any file is read.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import sys

import numpy as np

from . import __version__
from .config import load_system
from .errors import ConfigError, NumericalError

#: Modules that add subcommands; each defines ``register(subparsers)``.
COMMAND_MODULES = (
    "spinstab.impedance.cli",
    "spinstab.modal.cli",
    "spinstab.multibody.cli",
    "spinstab.comparisons.cli",
)


def finite_float(text) -> float:
    """argparse type: a finite number (no inf, no nan)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive_float(text) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def int_in(lo: int, hi: int, why: str = ""):
    """argparse type: an integer in ``[lo, hi]``; ``why`` explains the upper bound."""
    def parse(text) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"must be >= {lo}, got {value}")
        if value > hi:
            raise argparse.ArgumentTypeError(f"must be <= {hi}, got {value}" + (f" ({why})" if why else ""))
        return value
    parse.__name__ = "integer"
    return parse


def fmt_signed(value: float, spec: str) -> str:
    """``format(value, spec)`` without a minus sign on a value that rounds to zero."""
    text = format(value, spec)
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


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


def _load_system_or_case(path):
    """A system description, or a comparison case file (its [compare] table set aside)."""
    from .config import read_toml

    data = read_toml(path)
    if isinstance(data, dict) and "compare" in data:
        from .comparisons.cases import load_case

        return load_case(path).system
    return load_system(path)


def _cmd_check(args) -> int:
    for path in args.config:
        system = _load_system_or_case(path)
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
              f"[{', '.join(fmt_signed(v, '.6g') for v in mp.center_of_mass)}] m from the body's "
              "own centre of mass (body axes)")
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
    parser.add_argument("--version", action="version", version=f"spinstab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    p = sub.add_parser("check", help="validate configurations; print mass properties and rod groups")
    p.add_argument("config", nargs="+", help="TOML system description(s) or comparison case files")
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


def _silence_stdout() -> None:
    """Point stdout at /dev/null (its reader is gone), so the final flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


#: the variables a user sets to choose the BLAS threads; if none is set, the command pins them to 1
BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def blas_threads_pinned():
    """One BLAS thread for this command and the worker processes it starts, unless the user chose.

    spinstab's matrices are small (6 x 6 impedances, batched rod operators of at most a few
    hundred coefficients): a multithreaded BLAS only synchronises, and on a shared 2-core
    machine it made `spinstab limit` on a 40 m wire-boom craft 3x slower (6.3 s against 1.9 s
    pinned; 37 s with another job running). threadpoolctl limits the BLAS already loaded here;
    the environment variables carry the choice to the report's worker processes.
    """
    import contextlib

    if any(v in os.environ for v in BLAS_THREAD_VARIABLES):
        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    for v in BLAS_THREAD_VARIABLES:
        os.environ[v] = "1"
    return threadpool_limits(limits=1)


def main(argv=None) -> int:
    """Run the command line; return the exit status (see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 2 on a malformed option, 0 after --help / --version
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    try:
        with blas_threads_pinned():
            status = int(args.func(args) or 0)
        sys.stdout.flush()
        return status
    except ConfigError as err:
        print(f"spinstab: error: {err}", file=sys.stderr)
        return 2
    except NumericalError as err:
        print(f"spinstab: numerical trouble: {err}", file=sys.stderr)
        return 3
    except MemoryError:
        print("spinstab: numerical trouble: out of memory; use fewer points, modes or elements",
              file=sys.stderr)
        return 3
    except BrokenPipeError:
        _silence_stdout()
        return 141
    except KeyboardInterrupt:
        print("spinstab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
