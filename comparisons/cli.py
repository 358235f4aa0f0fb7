"""``spinstab report`` and ``spinstab compare``: the verification report and matrix."""

from __future__ import annotations

import argparse
import sys
import time

from ..cli import print_json
from ..errors import ConfigError
from .cases import METHODS, QUANTITIES, load_case


def _methods(text):
    vals = [v.strip() for v in text.split(",") if v.strip()] if isinstance(text, str) else list(text)
    for v in vals:
        if v not in METHODS:
            raise ConfigError("--methods", f"unknown method {v!r}; known: {', '.join(METHODS)}")
    return vals


def _modes(text):
    from ..modal.truncation import parse_modes

    return parse_modes(text)


class _Against(argparse.Action):
    """--against FILE [--name NAME]: each --name names the --against before it."""

    def __call__(self, parser, namespace, value, option_string=None):
        pairs = list(getattr(namespace, "against", None) or [])
        if option_string == "--name":
            if not pairs or pairs[-1][1] is not None:
                parser.error("--name must follow the --against FILE it names")
            pairs[-1] = (pairs[-1][0], value)
        else:
            pairs.append((value, None))
        namespace.against = pairs


def _against(args) -> list:
    """The --against models (a --name names the --against before it; else the file's name or stem)."""
    from .methods import load_method

    return [load_method(spec, name=name) for spec, name in (args.against or [])]


def _rtol(args):
    if args.rtol is None:
        return None
    if not args.rtol > 0 or args.rtol != args.rtol or args.rtol == float("inf"):
        raise ConfigError("--rtol", f"must be a positive relative error, got {args.rtol!r}")
    return args.rtol


def _status(results, users, strict) -> int:
    """0 when every checked entry of the --against models is accurate (1 when not, or when nothing of a
    model could be checked); --strict: also every built-in entry's own check."""
    names = [u.name for u in users]
    bad = sum(len(r.inaccurate(names)) for r in results) if names else 0
    for n in names:
        if not any(e.accuracy is not None for r in results for e in r.entries if e.method == n):
            print(f"spinstab: {n}: nothing checked (it answers none of the quantities compared)", file=sys.stderr)
            bad += 1
    if strict:
        bad += sum(len(r.failures) for r in results)
    return 1 if bad else 0


def _jobs(text):
    if text is None:
        return None
    try:
        n = int(text)
    except ValueError:
        raise ConfigError("--jobs", f"must be a positive integer, got {text!r}") from None
    if n < 1:
        raise ConfigError("--jobs", f"must be a positive integer, got {text!r}")
    return n


def _cmd_report(args) -> int:
    from .report import build_report

    from ..outputs import check_output_dir

    t0 = time.perf_counter()
    # every input checked before the output folder is created (nothing half-written)
    check_output_dir(args.out, "--out")
    methods = _methods(args.methods) if args.methods else None
    jobs = _jobs(args.jobs)
    cases = [load_case(c) for c in args.config]  # every input checked before any work starts
    users = _against(args)
    doc = build_report(cases, args.out, quick=args.quick, methods=methods, against=users, rtol=_rtol(args),
                       jobs=jobs, scheduler=args.scheduler)
    n_fail = sum(len(r.failures) for r in doc["_results"])
    n_ok = sum(r.counts().get(v, 0) for r in doc["_results"] for v in ("pass", "converged", "accurate"))
    line = (f"report written to {args.out}/index.html (report.md, results.json) in {time.perf_counter() - t0:.0f} s; "
            f"{n_ok} pass/converged/accurate, {n_fail} FAIL/error/INACCURATE")
    if users:
        n_inacc = sum(len(r.inaccurate([u.name for u in users])) for r in doc["_results"])
        line += f"; {', '.join(u.name for u in users)}: {n_inacc} entries INACCURATE or failing"
    print(line, file=sys.stdout)
    for case in doc["cases"]:
        print(f"  {case['name']}: {case['summary']['conclusion']}", file=sys.stdout)
    if doc["failed"]:
        for case in doc["cases"]:
            if case["name"] in doc["failed"]:
                why = "; ".join(case["summary"]["errors"])[:500]
                print(f"spinstab: error: {case['name']}: no exact answer (the report shows it as failed): {why}",
                      file=sys.stderr)
        return 3
    return _status(doc["_results"], users, args.strict)


def _cmd_compare(args) -> int:
    from .harness import ALL_QUANTITIES, compare

    case = load_case(args.config)
    methods = _methods(args.methods) if args.methods else case.settings["methods"]
    quantities = [q.strip() for q in args.quantities.split(",")] if args.quantities else None
    if quantities:
        for q in quantities:
            if q not in ALL_QUANTITIES:
                raise ConfigError("--quantities", f"unknown quantity {q!r}; known: {', '.join(ALL_QUANTITIES)}")
    users = _against(args)
    result = compare(case, methods=methods, modes=_modes(args.modes), quantities=quantities, quick=args.quick,
                     against=users, rtol=_rtol(args))
    if args.json:
        d = result.to_dict()
        for run in d.get("runs", []):
            run.pop("time", None)
            run.pop("rates", None)
        print_json(d)
    else:
        print(result.table())
    return _status([result], users, args.strict)


def _add_against(p):
    p.add_argument("--against", action=_Against, metavar="FILE", default=[],
                   help="your model, compared with the exact one (repeatable): a .csv/.npz time history "
                        "(t,Omega1,Omega2[,Omega3]), a .toml/.json values file, or package.module:function")
    p.add_argument("--name", action=_Against, dest="against", metavar="NAME",
                   help="name of the --against model before it (default: the file's 'name', else its stem)")
    p.add_argument("--rtol", type=float, help="accuracy requirement (relative error) of every method "
                                              "(default: the case's required_accuracy, 1e-3)")


def register(sub):
    p = sub.add_parser("report", help="verification report: every method against the exact model and the "
                                      "literature, with figures (index.html, report.md, results.json, PNGs)")
    p.add_argument("config", nargs="+", help="case files (comparisons/cases/*.toml) or system descriptions")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quick", action="store_true", help="fewer modes, coarser grids, short exudyn records")
    p.add_argument("--methods", help="comma list restricting the methods (impedance,modal,multibody)")
    p.add_argument("--strict", action="store_true", help="exit 1 if any entry fails")
    _add_against(p)
    p.add_argument("--jobs", help="worker processes for the cases and the exudyn runs (default: the machine's "
                                  "cores; 1: in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the tasks on a Dask cluster (dask.distributed "
                                                          "scheduler address, e.g. tcp://host:8786; needs the "
                                                          "'dist' extra)")
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser("compare", help="print the verification matrix of one configuration")
    p.add_argument("config", help="case file or system description")
    p.add_argument("--methods", help="comma list (default: the case's; impedance always runs)")
    p.add_argument("--modes", default="1,2,4,8,16", help="modal mode counts, e.g. '1,2,4,8' or '1..8'")
    p.add_argument("--quantities", help=f"comma list of {', '.join(QUANTITIES)}")
    p.add_argument("--quick", action="store_true", help="short exudyn records")
    p.add_argument("--json", action="store_true", help="one JSON object (ComparisonResult.to_dict, no time series)")
    p.add_argument("--strict", action="store_true", help="exit 1 if any entry fails")
    _add_against(p)
    p.set_defaults(func=_cmd_compare)
