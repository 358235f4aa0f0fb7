"""``spinstab report`` and ``spinstab compare``: the verification report and matrix."""

from __future__ import annotations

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

    t0 = time.perf_counter()
    methods = _methods(args.methods) if args.methods else None
    jobs = _jobs(args.jobs)
    configs = [load_case(c) for c in args.config]  # every input checked before any work starts
    doc = build_report(configs, args.out, quick=args.quick, methods=methods, jobs=jobs, scheduler=args.scheduler)
    n_fail = sum(len(r.failures) for r in doc["_results"])
    print(f"report written to {args.out}/index.html (report.md, results.json) in {time.perf_counter() - t0:.0f} s; "
          f"{sum(r.counts().get('pass', 0) for r in doc['_results'])} pass, {n_fail} FAIL/error", file=sys.stdout)
    for case in doc["cases"]:
        print(f"  {case['name']}: {case['summary']['conclusion']}", file=sys.stdout)
    if doc["failed"]:
        for case in doc["cases"]:
            if case["name"] in doc["failed"]:
                why = "; ".join(case["summary"]["errors"])[:500]
                print(f"spinstab: error: {case['name']}: no exact answer (the report shows it as failed): {why}",
                      file=sys.stderr)
        return 3
    return 1 if (args.strict and n_fail) else 0


def _cmd_compare(args) -> int:
    from .harness import compare

    case = load_case(args.config)
    methods = _methods(args.methods) if args.methods else case.settings["methods"]
    quantities = [q.strip() for q in args.quantities.split(",")] if args.quantities else None
    if quantities:
        for q in quantities:
            if q not in QUANTITIES:
                raise ConfigError("--quantities", f"unknown quantity {q!r}; known: {', '.join(QUANTITIES)}")
    result = compare(case, methods=methods, modes=_modes(args.modes), quantities=quantities, quick=args.quick)
    if args.json:
        d = result.to_dict()
        for run in d.get("runs", []):
            run.pop("time", None)
            run.pop("rates", None)
        print_json(d)
    else:
        print(result.table())
    return 1 if (args.strict and result.failures) else 0


def register(sub):
    p = sub.add_parser("report", help="verification report: every method against the exact model and the "
                                      "literature, with figures (index.html, report.md, results.json, PNGs)")
    p.add_argument("config", nargs="+", help="case files (comparisons/cases/*.toml) or system descriptions")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quick", action="store_true", help="fewer modes, coarser grids, short exudyn records")
    p.add_argument("--methods", help="comma list restricting the methods (impedance,modal,multibody)")
    p.add_argument("--strict", action="store_true", help="exit 1 if any entry fails")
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
    p.set_defaults(func=_cmd_compare)
