"""The verification report: ``spinstab report CONFIG... --out DIR [--quick] [--jobs N] [--scheduler ADDR]``.

Writes into DIR:

* ``index.html``: the answer first. One case: its page (summary, then the
  verification matrix and figures). Several cases: a front page with one row
  per case (verdict, margins, limits, false stability, exudyn, conclusion),
  each case on its own page ``<case>.html``;
* ``report.md``: the same in Markdown (one file, the front table first);
* ``results.json``: per case its ``"summary"`` (:func:`.summary.case_summary`),
  the comparison (:meth:`ComparisonResult.to_dict`) and the data of every
  figure;
* ``<case>/*.png``: per case the modal error versus N, the Campbell diagram,
  the stability map, the exudyn time history and the error-against-
  requirement chart; ``kulla/fig4.png .. fig7.png``: Kulla's Figs. 4-7, the
  cases' (eps, rho) marked on Figs. 5-7.

The cases, and the exudyn runs within a case, are independent tasks run by
:mod:`.parallel` (``jobs`` worker processes, or a Dask cluster); the result
is the same as the serial run (``jobs=1``), the same tasks in the same order.

``quick`` uses fewer modes (1, 2, 4, 8), coarser map grids and short exudyn
records (:data:`QUICK`); the full report (:data:`FULL`) uses N up to 16 (and
32 for the tolerance), finer grids and longer records.

A case whose exact model could not give the verdict is shown as failed (its
summary says why) and :func:`build_report` reports it in ``doc["failed"]``:
the command then exits 3.
"""

from __future__ import annotations

import copy
import datetime
import html
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

from ..paths import get_parameter
from .cases import Case, load_case
from .harness import ComparisonResult, beyond_limit, compare
from .summary import (at_text, case_summary, conclusion, multibody_summary, pair_text, parameter_name,
                      summary_rows)

QUICK = {"modes": (1, 2, 4, 8), "campbell_points": 40, "map": (14, 10), "kulla_points": 30}
FULL = {"modes": (1, 2, 4, 8, 16), "campbell_points": 80, "map": (30, 20), "kulla_points": None}


class ProgressBar:
    """A text progress bar on stderr (``\\r``-updated on a terminal, a line per 10% otherwise)."""

    def __init__(self, total_weight: float, stream=None, width: int = 30):
        self.total = max(total_weight, 1e-9)
        self.done = 0.0
        self.stream = stream or sys.stderr
        self.width = width
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.last = -1.0
        self.t0 = time.perf_counter()
        self.last_decile = -1

    def update(self, done: float, message: str = ""):
        self.done = min(done, self.total)
        frac = self.done / self.total
        now = time.perf_counter()
        if self.tty:
            if now - self.last < 0.2 and frac < 1:
                return
            self.last = now
            n = int(round(frac * self.width))
            self.stream.write(f"\r[{'#' * n}{'.' * (self.width - n)}] {100 * frac:5.1f}% "
                              f"{now - self.t0:6.0f}s {message[:50]:<50}")
            self.stream.flush()
        else:
            decile = int(frac * 10)
            if decile != self.last_decile:
                self.last_decile = decile
                n = int(round(frac * self.width))
                self.stream.write(f"[{'#' * n}{'.' * (self.width - n)}] {100 * frac:5.1f}% "
                                  f"{now - self.t0:6.0f}s {message}\n")
                self.stream.flush()

    def close(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _save(fig, path: Path) -> str:
    fig.savefig(path, dpi=100)
    return path.name


def _system_lines(summary: dict) -> list:
    s = summary
    J = s["inertia"]
    lines = [f"spin rate {s['spin_rate']:g} rad/s, translation {s['translation']}, rotor momentum "
             f"{s['rotor_momentum']:g} N m s, composite mass {s['mass']:.6g} kg",
             "composite inertia diag [" + ", ".join(f"{J[i][i]:.6g}" for i in range(3)) + f"] kg m^2, I12 = {J[0][1]:.3g}"]
    for i, r in enumerate(s["rods"]):
        where = f"azimuth {r['azimuth_deg']:g} deg, h {r['h']:.4g} m" if r["kind"] == "radial" else f"direction {r['direction']}"
        lines.append(f"rod {i}: {r['kind']}, l {r['length']:g} m, mu {r['mass_per_length']:g} kg/m, EI "
                     f"{r['bending_stiffness']:g} N m^2, tip {r['tip_mass']:g} kg, damping {r['damping']:g} s, "
                     f"r {r['r']:.4g} m, {where}; eps {r['epsilon']:.4g}, rho {r['rho']:.4g}")
    return lines


def _main_entries(result: ComparisonResult, modes) -> list:
    """The entries shown in the main matrix: impedance, multibody, modal at N = 1, 2 and the largest N."""
    import re

    top = max(modes)
    keep = {1, 2, top}
    out = []
    for e in result.entries:
        m = re.match(r"^modal N=(\d+) (\w+)$", str(e.label))
        if e.method != "modal" or m is None:
            out.append(e)
            continue
        n, basis = int(m.group(1)), m.group(2)
        if n in keep and (basis == "cantilever" or n in (1, top)):
            out.append(e)
    return out


# ------------------------------------------------------------------------------------ tasks
def _figure(figures, errors, key, draw, path):
    try:
        figures[key] = _save(draw(), path)
    except Exception as err:  # a figure that cannot be drawn is reported, the report goes on
        errors[key] = f"{type(err).__name__}: {err}"


def analyse_case(case: Case, out: str, quick: bool, methods, resolution: dict | None = None, against=(),
                 rtol=None) -> dict:
    """Task: compare one case without exudyn, draw its figures, compute its summary.

    Parameters
    ----------
    case : Case
    out : str
        The report directory (figures go to ``out/<case.name>/``).
    quick : bool
    methods : sequence of str
        The methods of the case (multibody is left to :func:`multibody_task`).
    resolution : dict, optional
        :data:`QUICK` / :data:`FULL` form (default: by ``quick``).
    against : sequence of Method, optional
        User models compared in the case (:mod:`.methods`).
    rtol : float, optional
        Accuracy requirement of every method (default: the case's).

    Returns
    -------
    dict
        ``result`` (ComparisonResult), ``summary``, ``figures``, ``data``,
        ``figure_errors``, ``wall_time``, ``compare_time``.
    """
    import matplotlib

    matplotlib.use("Agg")
    from .figures import campbell_data, map_data, plot_campbell, plot_convergence, plot_map

    cfg = resolution or (QUICK if quick else FULL)
    d = Path(out) / case.name
    d.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result = compare(case, methods=[m for m in methods if m != "multibody"], modes=cfg["modes"], quick=quick,
                     against=against, rtol=rtol)
    t_compare = time.perf_counter() - t0
    system = case.system
    timings = {"compare": t_compare}
    t1 = time.perf_counter()
    summary = case_summary(system, case.settings, result)
    timings["summary"] = time.perf_counter() - t1
    figures, data, errors = {}, {}, {}
    if summary["stable"] is None:
        # no exact answer at the nominal point: the figures still show where it fails, on a coarse grid
        # (each failing solve costs seconds)
        cfg = dict(cfg, campbell_points=min(cfg["campbell_points"], 6), map=(min(cfg["map"][0], 5),
                                                                             min(cfg["map"][1], 4)))
    if result.convergence:
        _figure(figures, errors, "convergence", lambda: plot_convergence(result), d / "convergence.png")
    cs = case.settings["campbell"]
    crit = None
    if summary["stable"] is not None:
        crit = [c["value"] for c in summary["critical"] if c["parameter"] == cs["path"]
                and cs["lo"] <= c["value"] <= cs["hi"]]
        if not any(r["path"] == cs["path"] for r in summary["scanned"]):
            crit = None
    t1 = time.perf_counter()
    try:
        data["campbell"] = campbell_data(system, cs["path"], cs["lo"], cs["hi"], cfg["campbell_points"],
                                         critical=crit)
        figures["campbell"] = _save(plot_campbell(data["campbell"], result.title), d / "campbell.png")
    except Exception as err:
        errors["campbell"] = f"{type(err).__name__}: {err}"
    timings["campbell"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    mp = case.settings["map"]
    try:
        nx, ny = cfg["map"]
        data["map"] = map_data(system, mp["x"], mp["y"], nx, ny)
        nominal = (get_parameter(system, mp["x"]["path"]), get_parameter(system, mp["y"]["path"]))
        figures["map"] = _save(plot_map(data["map"], result.title, nominal), d / "map.png")
    except Exception as err:
        errors["map"] = f"{type(err).__name__}: {err}"
    timings["map"] = time.perf_counter() - t1
    summary["failed_points"] = int(data.get("campbell", {}).get("n_failed", 0) + data.get("map", {}).get("n_failed", 0))
    return {"name": case.name, "result": result, "summary": summary, "figures": figures, "data": data,
            "figure_errors": errors, "wall_time": time.perf_counter() - t0, "compare_time": t_compare,
            "timings": timings}


def multibody_sides(case: Case, summary: dict) -> list:
    """Values of the critical parameter where exudyn runs: the case's ``sides``, else the nominal
    value and the point beyond the nearest exact limit ``c`` that
    :func:`~.harness.beyond_limit` chooses (the largest exact growth rate among
    points up to the mirror ``c^2 / x0``, within range)."""
    mb = case.settings["multibody"]
    crit = case.settings["critical"]
    if mb.get("sides"):
        return [float(x) for x in mb["sides"]]
    x0 = get_parameter(case.system, crit["path"])
    sides = [float(x0)]
    cs = [c["value"] for c in summary["critical"] if c["parameter"] == crit["path"]]
    if cs and x0 > 0:
        c = min(cs, key=lambda c: abs(c - x0))
        x = beyond_limit(case.system, crit["path"], c, crit["lo"], crit["hi"])
        if x is not None:
            sides.append(x)
    return sides


def multibody_task(case: Case, quick: bool, side: float, rtol=None) -> dict:
    """Task: one exudyn run of a case (and its companion run), at ``side`` on the critical path.

    Returns
    -------
    dict
        ``entries`` (the multibody entries), ``runs``, ``wall_time``.
    """
    t0 = time.perf_counter()
    quantities = [q for q in case.settings["quantities"] if q in ("nutation", "stable")]
    res = compare(case, methods=("multibody",), quantities=quantities, multibody={"sides": [float(side)]},
                  quick=quick, rtol=rtol)
    return {"entries": [e for e in res.entries if e.method == "multibody"], "runs": res.runs,
            "wall_time": time.perf_counter() - t0}


def kulla_task(out: str, points, marks) -> list:
    """Task: Kulla's Figs. 4-7 with the cases' rods marked; the relative paths."""
    from ..impedance.figures import save_kulla_figures

    return [f"kulla/{p.name}" for p in save_kulla_figures(Path(out) / "kulla", points=points, marks=marks)]


def _marks(cases) -> list:
    out, seen = [], set()
    for c in cases:
        for f in c.system.rod_frames:
            key = (c.name, f.rod.kind, round(f.epsilon, 12), round(f.rho, 12))
            if key in seen:
                continue
            seen.add(key)
            out.append({"label": f"{c.name} rod {f.index}", "kind": f.rod.kind, "eps": f.epsilon, "rho": f.rho})
    return out[:12]


def _finish_case(section: dict, case: Case, out: Path, mb_results: list) -> None:
    """Merge the exudyn runs into the comparison, draw the figures that need them, complete the summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .figures import plot_errors, plot_time_history

    result = section["result"]
    for mb in mb_results:
        result.entries.extend(mb["entries"])
        result.runs.extend(mb["runs"])
    if mb_results:
        result.timings["multibody"] = sum(mb["wall_time"] for mb in mb_results)
        if "multibody" not in result.methods_run:
            result.methods_run = list(result.methods_run) + ["multibody"]
    d = out / case.name
    figures, errors = section["figures"], section["figure_errors"]
    if result.runs:
        _figure(figures, errors, "time_history", lambda: plot_time_history(result.runs, result.title),
                d / "time_history.png")
    _figure(figures, errors, "errors", lambda: plot_errors(result.entries, result.title), d / "errors.png")
    plt.close("all")
    s = section["summary"]
    s["multibody"] = multibody_summary(result)
    s["conclusion"] = conclusion(s)
    section["figures"] = {k: f"{case.name}/{v}" for k, v in figures.items()}
    section["wall_time"] += sum(mb["wall_time"] for mb in mb_results)
    section["timings"]["multibody"] = sum(mb["wall_time"] for mb in mb_results)


def _weights(case: Case, methods, quick: bool) -> dict:
    w = {"compare": 10.0, "campbell": 8.0 if quick else 25.0, "map": 4.0 if quick else 30.0}
    if "multibody" in methods and "multibody" in case.settings["methods"]:
        w["multibody"] = 80.0 if quick else 400.0
    return w


def _clean(obj):
    """JSON-able, NaN and inf as None."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def build_report(configs, out, quick: bool = False, methods=None, stream=None, jobs: int | None = 1,
                 scheduler: str | None = None, resolution: dict | None = None, against=(), rtol=None) -> dict:
    """Write the verification report for ``configs`` into ``out``.

    Parameters
    ----------
    configs : sequence of str or Path or Case
        Case files or plain system descriptions.
    out : str or Path
        Output directory (created).
    quick : bool
    methods : sequence of str, optional
        Restrict the methods (default: each case's own list).
    stream : file, optional
        Where the progress bar goes (default stderr).
    jobs : int or None
        Worker processes for the cases and the exudyn runs (None: the
        machine's cores; 1: this process).
    scheduler : str, optional
        Address of a Dask scheduler to run the tasks on instead.
    resolution : dict, optional
        Overrides of :data:`QUICK` / :data:`FULL` (``modes``, ``campbell_points``,
        ``map`` = (nx, ny), ``kulla_points``), e.g. a coarse draft.
    against : sequence of Method, optional
        User models compared in every case (:mod:`.methods`).
    rtol : float, optional
        Accuracy requirement of every method (default: each case's).

    Returns
    -------
    dict
        The results.json content, with ComparisonResult objects under
        "_results" and the names of cases without an answer under "failed".
    """
    from ..cli import to_jsonable
    from .parallel import executor

    res = dict(QUICK if quick else FULL, **(resolution or {}))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [copy.copy(c) if isinstance(c, Case) else load_case(c) for c in configs]
    names = set()
    for c in cases:  # unique sub-folders
        base, k = c.name, 2
        while c.name in names:
            c.name = f"{base}_{k}"
            k += 1
        names.add(c.name)
    plans = []
    for c in cases:
        ms = tuple(m for m in (methods or c.settings["methods"]) if m in c.settings["methods"] or methods)
        plans.append((c, ms, _weights(c, ms, quick)))
    total = sum(sum(w.values()) for _, _, w in plans) + 3.0
    bar = ProgressBar(total, stream)
    t0 = time.perf_counter()
    pool = executor(jobs, scheduler)
    done = [0.0]

    def tick(w, msg):
        done[0] += w
        bar.update(done[0], msg)

    try:
        bar.update(0.0, f"{len(cases)} case(s) on {pool.where}")
        kulla_f = pool.submit(kulla_task, str(out), res["kulla_points"], _marks(cases))
        case_f = [pool.submit(analyse_case, c, str(out), quick, ms, res, tuple(against), rtol) for c, ms, _ in plans]
        # tasks finish in any order; the results are collected in the cases' order
        sections, mb_f = [None] * len(plans), [None] * len(plans)
        pending = set(range(len(plans)))
        while pending:
            for k in sorted(pending):
                c, ms, w = plans[k]
                if not case_f[k].done() and len(pending) > 1:
                    continue
                sec = sections[k] = case_f[k].result()
                pending.discard(k)
                tick(w["compare"] + w["campbell"] + w["map"], f"{c.name}: comparison and figures")
                ok = "multibody" in ms and sec["summary"]["stable"] is not None
                mb_f[k] = [pool.submit(multibody_task, c, quick, x, rtol) for x in (multibody_sides(c, sec["summary"])
                                                                               if ok else [])]
            if pending:
                time.sleep(0.2)
        for (c, ms, w), sec, fs in zip(plans, sections, mb_f):
            mbs = []
            for k, f in enumerate(fs):
                mbs.append(f.result())
                tick(w.get("multibody", 0.0) / max(len(fs), 1), f"{c.name}: exudyn run {k + 1}/{len(fs)}")
            if not fs:
                tick(w.get("multibody", 0.0), f"{c.name}: no exudyn run")
            _finish_case(sec, c, out, mbs)
        kulla = kulla_f.result()
    finally:
        pool.close()
    bar.update(total, "writing")
    bar.close()
    meta = {"created": datetime.datetime.now().isoformat(timespec="seconds"), "quick": quick,
            "machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, {platform.system()} "
                       f"{platform.release()}, Python {platform.python_version()}",
            "wall_time": time.perf_counter() - t0, "command": " ".join(sys.argv) if sys.argv else "",
            "jobs": pool.jobs, "where": pool.where}
    failed = [s["name"] for s in sections if s["summary"]["stable"] is None]
    doc = {"meta": meta, "kulla_figures": kulla, "failed": failed,
           "cases": [{"name": s["result"].name, "title": s["result"].title, "summary": s["summary"],
                      "figures": s["figures"], "figure_errors": s["figure_errors"], "wall_time": s["wall_time"],
                      "timings": s["timings"],
                      "comparison": s["result"].to_dict(), "figure_data": s["data"]} for s in sections]}
    (out / "results.json").write_text(json.dumps(_clean(to_jsonable(doc)), indent=1, allow_nan=False))
    modes = res["modes"]
    (out / "report.md").write_text(_markdown(doc, sections, modes))
    if len(sections) == 1:
        (out / "index.html").write_text(_page(doc, sections[0], modes, kulla=doc["kulla_figures"]))
    else:
        (out / "index.html").write_text(_front_page(doc, sections))
        for s in sections:
            (out / f"{s['name']}.html").write_text(_page(doc, s, modes, kulla=doc["kulla_figures"], up=True))
    doc["_results"] = [s["result"] for s in sections]
    return doc


# ------------------------------------------------------------------------------------ writers
FIGURE_TITLES = {
    "convergence": "Modal error versus N (log-log), both bases, against the exact value",
    "campbell": "Campbell diagram: exact natural frequencies coloured by growth rate (neutral below "
                "1e-9 |s|), nutation prograde (up) and retrograde (down), refined stability limits dashed, "
                "N = 1, 2 modal roots overlaid; right: zoom on the nutation band",
    "map": "Stability map: exact boundary (refined critical values on every row) against the N-mode boundaries, "
           "false-stability regions hatched, failed points grey",
    "time_history": "exudyn body rates with the exact model's predicted nutation and growth envelope",
    "errors": "Error against requirement: every checked entry's relative error versus its tolerance, per method "
              "(above the diagonal fails)",
}

METHOD_NOTE = (
    "Tolerances: the exact (impedance) model is held to literature values at their printed digits and to "
    "closed forms at the measured size of what they neglect; the modal model to its own convergence, "
    "3 |q_N - q_2N| (N vs 2N), and its stability verdict must equal the exact one; exudyn to 3 standard "
    "uncertainties of its fit (record length) plus the time-step and element error estimate. "
    "Errors are relative (growth rates relative to |s| of the exact nutation root). "
    "'reference' marks the exact model where no literature value exists; 'n/a' a value a method does not "
    "give; 'error' a method that raised (the note says why).")

#: Marks images that did not load (a banner at the top, and data-broken-images on <body>).
IMAGE_CHECK = """<script>window.addEventListener('load',function(){var bad=[];
document.querySelectorAll('img').forEach(function(i){if(!i.complete||i.naturalWidth===0){bad.push(i.getAttribute('src'));}});
document.body.setAttribute('data-broken-images',bad.join(' '));document.body.setAttribute('data-images-checked',
String(document.querySelectorAll('img').length));if(bad.length){var d=document.createElement('p');d.className='failed';
d.textContent=bad.length+' figure(s) failed to load: '+bad.join(', ');document.body.insertBefore(d,document.body.firstChild);}});
</script>"""

CSS = """body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#eee}td.cell-ok{background:#d9ecd9}td.cell-bad{background:#f4c6c6;font-weight:bold}
td.cell-na{color:#888}td.cell-ref{color:#447}td:first-child,td:nth-child(2){text-align:left}
img{max-width:100%;border:1px solid #ddd;margin:0.3em 0}figure{margin:1em 0}figcaption{font-size:12px;color:#555}
.note{font-size:12px;color:#444}details{margin:0.5em 0}code{background:#f4f4f4}
.answer{border:2px solid #888;padding:0.4em 0.8em;margin:0.6em 0;background:#fafafa}
.answer.stable{border-color:#3a8a3a}.answer.unstable{border-color:#b22}.answer.failed{border-color:#666;background:#eee}
.conclusion{font-size:15px;font-weight:bold;margin:0.3em 0}.summary td{text-align:left;vertical-align:top}
.summary td:first-child{white-space:nowrap;font-weight:bold}.failed{color:#900;font-weight:bold}
.front td{text-align:left;vertical-align:top}.v-stable{color:#262;font-weight:bold}.v-unstable{color:#b22;font-weight:bold}
.v-failed{color:#fff;background:#777;font-weight:bold}"""


def _esc(x) -> str:
    return html.escape(str(x))


def _verdict_word(stable) -> str:
    return "FAILED" if stable is None else ("stable" if stable else "UNSTABLE")


def _verdict_class(stable) -> str:
    return "failed" if stable is None else ("stable" if stable else "unstable")


def _g(x, digits=4, unit=""):
    return "-" if x is None else f"{x:.{digits}g}" + (f" {unit}" if unit else "")


def _nearest(s):
    cs = [c for c in s["critical"] if c["headroom"] is not None]
    if not cs:
        return "none in range"
    c = min(cs, key=lambda c: abs(c["headroom"]))
    return f"{parameter_name(c['parameter'], unit=False)} = {c['value']:.6g} {c['unit']} ({c['headroom']:+.1f} %)"


def _worst_false(s):
    fs = [f for f in s["false_stability"] if f["intervals"]]
    if not fs:
        return "none" if s["false_stability"] else "-"
    first = s["scanned"][0]["path"] if s["scanned"] else None
    pref = [f for f in fs if f["parameter"] == first] or fs

    def width(f):
        return max((b - a) for a, b in f["intervals"]) / max(abs(f["nominal"]), 1e-300)

    f = max(pref, key=width)
    a, b = max(f["intervals"], key=lambda i: i[1] - i[0])
    (pa, pb) = f["percent"][f["intervals"].index([a, b])]
    return (f"{f['label']}: {parameter_name(f['parameter'], unit=False)} {pair_text(a, b)} {f['unit']} "
            f"({pa:+.1f} .. {pb:+.1f} %)")


def _exudyn(s):
    if not s["multibody"]:
        return "-"
    words = {True: "decays", False: "grows", None: "undecided/failed"}
    return "; ".join(f"{at_text(m['at'])}: {words[m['stable']]} ({m['verdict']})" for m in s["multibody"])


FRONT_HEADERS = ["case", "exact verdict", "margin [kg m^2]", "rigid-body margin [kg m^2]", "given back",
                 "nearest limit (headroom)", "widest false stability", "exudyn", "failed points",
                 "matrix: pass / FAIL / error", "time"]


def _front_row(sec):
    s, r = sec["summary"], sec["result"]
    c = r.counts()
    return [r.name, _verdict_word(s["stable"]), _g(s["margin"]), _g(s["rigid_margin"]),
            "-" if s.get("give_back") is None else f"{100 * s['give_back']:.0f} %", _nearest(s), _worst_false(s),
            _exudyn(s), str(s.get("failed_points", 0)),
            f"{c.get('pass', 0)} / {c.get('FAIL', 0)} / {c.get('error', 0)}", f"{sec['wall_time']:.0f} s"]


def _markdown(doc, sections, modes) -> str:
    m = doc["meta"]
    lines = ["# spinstab verification report", "",
             f"Generated {m['created']} ({'quick' if m['quick'] else 'full'} report) on {m['machine']}, "
             f"{m['where']}, in {m['wall_time']:.0f} s.", ""]
    if doc["failed"]:
        lines += [f"**FAILED: no exact answer for {', '.join(doc['failed'])}** (see the case's summary).", ""]
    lines += ["| " + " | ".join(FRONT_HEADERS) + " |", "|" + "---|" * len(FRONT_HEADERS)]
    lines += ["| " + " | ".join(str(c).replace("|", "/") for c in _front_row(s)) + " |" for s in sections]
    lines += ["", METHOD_NOTE]
    for s in sections:
        r = s["result"]
        st = r.settings
        sm = s["summary"]
        lines += ["", f"## {r.title} (`{r.name}`)", "", f"**{sm['conclusion']}**", "", "| | |", "|---|---|"]
        lines += [f"| {a} | {str(b).replace('|', '/')} |" for a, b in summary_rows(sm)]
        lines.append("")
        if st.get("description"):
            lines += [st["description"], ""]
        if st.get("provenance"):
            lines += [f"Provenance: {st['provenance']}", ""]
        lines += [f"- {ln}" for ln in _system_lines(r.system)]
        lines += ["", "### Verification matrix", "", r.markdown(_main_entries(r, modes)), ""]
        notes = _notes(r)
        if notes:
            lines += ["Notes:", ""] + [f"- {n}" for n in notes] + [""]
        for key, path in s["figures"].items():
            lines += [f"![{FIGURE_TITLES.get(key, key)}]({path})", "", f"*{FIGURE_TITLES.get(key, key)}*", ""]
        for key, err in s["figure_errors"].items():
            lines += [f"- figure {key} could not be drawn: {err}"]
    lines += ["", "## Kulla's Figs. 4-7 reproduced (the cases' rods marked on Figs. 5-7)", ""]
    lines += [f"![Kulla {p}]({p})" for p in doc["kulla_figures"]]
    return "\n".join(lines) + "\n"


def _notes(r) -> list:
    out, seen = [], set()
    for e in r.entries:
        if e.note and e.verdict in ("FAIL", "error") and (e.quantity, e.component, e.note) not in seen:
            seen.add((e.quantity, e.component, e.note))
            at = getattr(e, "at", "")
            out.append(f"{e.quantity} {e.component} {e.label}{' @ ' + at if at else ''}: {e.note}")
    return out


#: verdict words -> the class of their table cell (the verdict and the accuracy column are coloured)
_CELL = {"pass": "ok", "converged": "ok", "accurate": "ok", "FAIL": "bad", "error": "bad", "INACCURATE": "bad",
         "n/a": "na", "undecided": "na", "reference": "ref"}


def _html_table(headers, rows, verdict_col=None, cls="") -> str:
    out = [f"<table class='{cls}'><thead><tr>" + "".join(f"<th>{_esc(h)}</th>" for h in headers)
           + "</tr></thead><tbody>"]
    coloured = {verdict_col} | ({list(headers).index("accuracy")} if verdict_col is not None and "accuracy" in headers
                                else set())
    for r in rows:
        tr = _CELL.get(r[verdict_col], "") if verdict_col is not None else ""
        cells = "".join(f"<td class='cell-{_CELL.get(x, '')}'>{_esc(x)}</td>" if k in coloured and _CELL.get(x)
                        else f"<td>{_esc(x)}</td>" for k, x in enumerate(r))
        out.append(f"<tr class='{tr}'>" + cells + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _doc(title, body) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{_esc(title)}</title>"
            f"<style>{CSS}</style></head><body>" + "\n".join(body) + IMAGE_CHECK + "</body></html>\n")


def _meta_line(doc) -> str:
    m = doc["meta"]
    return (f"<p class='note'>Generated {_esc(m['created'])} ({'quick' if m['quick'] else 'full'} report) on "
            f"{_esc(m['machine'])}, {_esc(m['where'])}, in {m['wall_time']:.0f} s. Data: "
            f"<a href='results.json'>results.json</a>, <a href='report.md'>report.md</a>.</p>")


def _answer_html(s) -> str:
    rows = "".join(f"<tr><td>{_esc(a)}</td><td>{_esc(b)}</td></tr>" for a, b in summary_rows(s))
    return (f"<div class='answer {_verdict_class(s['stable'])}'><p class='conclusion'>{_esc(s['conclusion'])}</p>"
            f"<table class='summary'>{rows}</table></div>")


def _page(doc, s, modes, kulla=(), up=False) -> str:
    r = s["result"]
    st = r.settings
    body = []
    if up:
        body.append("<p><a href='index.html'>&larr; all cases</a></p>")
    body.append(f"<h1>{_esc(r.title)} (<code>{_esc(r.name)}</code>)</h1>")
    body.append(_answer_html(s["summary"]))
    if not up:
        body.append(_meta_line(doc))
    if st.get("description"):
        body.append(f"<p>{_esc(st['description'])}</p>")
    if st.get("provenance"):
        body.append(f"<p class='note'>Provenance: {_esc(st['provenance'])}</p>")
    body.append("<ul class='note'>" + "".join(f"<li>{_esc(x)}</li>" for x in _system_lines(r.system)) + "</ul>")
    order = ["map", "campbell", "convergence", "time_history", "errors"]
    figs = sorted(s["figures"].items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else 99)
    for key, path in figs[:2]:
        body.append(f"<figure><img src='{_esc(path)}' alt='{_esc(key)}'>"
                    f"<figcaption>{_esc(FIGURE_TITLES.get(key, key))}</figcaption></figure>")
    body.append("<h2>Verification matrix</h2>")
    body.append(f"<p class='note'>{_esc(METHOD_NOTE)}</p>")
    body.append(_html_table(r.HEADERS, r.table_rows(_main_entries(r, modes)), verdict_col=7))
    notes = _notes(r)
    if notes:
        body.append("<p class='note'>Notes:</p><ul class='note'>" + "".join(f"<li>{_esc(n)}</li>" for n in notes)
                    + "</ul>")
    body.append("<details><summary>all entries (every N, both bases)</summary>"
                + _html_table(r.HEADERS, r.table_rows(), verdict_col=7) + "</details>")
    for key, path in figs[2:]:
        body.append(f"<figure><img src='{_esc(path)}' alt='{_esc(key)}'>"
                    f"<figcaption>{_esc(FIGURE_TITLES.get(key, key))}</figcaption></figure>")
    for key, err in s["figure_errors"].items():
        body.append(f"<p class='failed'>figure {_esc(key)} could not be drawn: {_esc(err)}</p>")
    if kulla and not up:
        body.append("<h2>Kulla's Figs. 4-7 reproduced (this case's rods marked on Figs. 5-7)</h2>")
        body += [f"<figure><img src='{_esc(p)}' alt='{_esc(p)}'></figure>" for p in kulla]
    return _doc(f"spinstab: {r.title}", body)


def _front_page(doc, sections) -> str:
    body = ["<h1>spinstab verification report</h1>", _meta_line(doc)]
    if doc["failed"]:
        body.append(f"<p class='failed'>FAILED: no exact answer for {_esc(', '.join(doc['failed']))}.</p>")
    rows = []
    for s in sections:
        cells = _front_row(s)
        v = s["summary"]["stable"]
        rows.append("<tr>" + f"<td><a href='{_esc(s['name'])}.html'>{_esc(s['result'].title)}</a><br>"
                    f"<code>{_esc(s['name'])}</code></td>"
                    + f"<td class='v-{_verdict_class(v)}'>{_esc(cells[1])}</td>"
                    + "".join(f"<td>{_esc(c)}</td>" for c in cells[2:]) + "</tr>"
                    + f"<tr><td colspan='{len(cells)}' class='note'>{_esc(s['summary']['conclusion'])}</td></tr>")
    body.append("<table class='front'><thead><tr>" + "".join(f"<th>{_esc(h)}</th>" for h in FRONT_HEADERS)
                + "</tr></thead><tbody>" + "".join(rows) + "</tbody></table>")
    body.append(f"<p class='note'>{_esc(METHOD_NOTE)}</p>")
    body.append("<h2>Kulla's Figs. 4-7 reproduced (the cases' rods marked on Figs. 5-7)</h2>")
    body += [f"<figure><img src='{_esc(p)}' alt='{_esc(p)}'></figure>" for p in doc["kulla_figures"]]
    return _doc("spinstab verification report", body)
