"""The verification report: ``spinstab report CONFIG... --out DIR [--quick]``.

Writes into DIR:

* ``index.html``: one page, images referenced relatively (all in DIR);
* ``report.md``: the same in Markdown;
* ``results.json``: every comparison (:meth:`ComparisonResult.to_dict`)
  and the data of every figure;
* ``<case>/*.png``: per case the modal error versus N, the Campbell diagram,
  the stability map, the exudyn time history and the verification-matrix
  chart; ``kulla/fig4.png .. fig7.png``: Kulla's Figs. 4-7 reproduced.

``quick`` uses fewer modes (1, 2, 4, 8), coarser Campbell and map grids and
short exudyn records (:data:`QUICK`), so that one case takes a few minutes;
the full report (:data:`FULL`) uses N up to 16 (and 32 for the tolerance),
finer grids and longer records.
"""

from __future__ import annotations

import datetime
import html
import json
import os
import platform
import sys
import time
from pathlib import Path

from ..paths import get_parameter
from .cases import Case, load_case
from .harness import ComparisonResult, compare

QUICK = {"modes": (1, 2, 4, 8), "campbell_points": 12, "map": (14, 10), "kulla_points": 30}
FULL = {"modes": (1, 2, 4, 8, 16), "campbell_points": 40, "map": (40, 30), "kulla_points": None}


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
    fig.savefig(path, dpi=110)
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
    top = max(modes)
    keep = {1, 2, top}
    return [e for e in result.entries if e.method != "modal" or (e.modes in keep and (e.basis == "cantilever" or e.modes in (1, top)))]


def run_case(case: Case, out: Path, quick: bool, methods, bar: ProgressBar, offset: float, weight: dict,
             against=(), rtol=None) -> dict:
    """Compare one case and draw its figures into ``out / case.name``."""
    from .figures import campbell_data, map_data, plot_campbell, plot_convergence, plot_map, plot_time_history

    cfg = QUICK if quick else FULL
    d = out / case.name
    d.mkdir(parents=True, exist_ok=True)
    pos = [offset]

    def stage(name, w):
        start = pos[0]
        pos[0] += w

        def cb(frac, msg=""):
            bar.update(start + w * min(max(frac, 0.0), 1.0), f"{case.name}: {msg or name}")
        return cb

    t0 = time.perf_counter()
    result = compare(case, methods=methods, modes=cfg["modes"], quick=quick,
                     progress=stage("comparison", weight["compare"]), against=against, rtol=rtol)
    t_compare = time.perf_counter() - t0
    figures, data, errors = {}, {}, {}
    system = case.system
    try:
        if result.convergence:
            figures["convergence"] = _save(plot_convergence(result), d / "convergence.png")
    except Exception as err:  # a figure that cannot be drawn is reported, the report goes on
        errors["convergence"] = f"{type(err).__name__}: {err}"
    cs = case.settings["campbell"]
    crit = None
    if case.settings["critical"]["path"] == cs["path"]:
        crit = [e.value for e in result.entries if e.method == "impedance" and e.quantity == "critical"
                and e.value is not None]
        if not crit and any(e.method == "impedance" and e.quantity == "critical" and e.verdict == "error"
                            for e in result.entries):
            crit = None
    try:
        data["campbell"] = campbell_data(system, cs["path"], cs["lo"], cs["hi"], cfg["campbell_points"],
                                         critical=crit, progress=stage("Campbell diagram", weight["campbell"]))
        figures["campbell"] = _save(plot_campbell(data["campbell"], result.title), d / "campbell.png")
    except Exception as err:
        errors["campbell"] = f"{type(err).__name__}: {err}"
    mp = case.settings["map"]
    try:
        nx, ny = cfg["map"]
        data["map"] = map_data(system, mp["x"], mp["y"], nx, ny, progress=stage("stability map", weight["map"]))
        nominal = (get_parameter(system, mp["x"]["path"]), get_parameter(system, mp["y"]["path"]))
        figures["map"] = _save(plot_map(data["map"], result.title, nominal), d / "map.png")
    except Exception as err:
        errors["map"] = f"{type(err).__name__}: {err}"
    if result.runs:
        try:
            figures["time_history"] = _save(plot_time_history(result.runs, result.title), d / "time_history.png")
        except Exception as err:
            errors["time_history"] = f"{type(err).__name__}: {err}"
    try:
        figures["matrix"] = _save(result.plot(), d / "matrix.png")
    except Exception as err:
        errors["matrix"] = f"{type(err).__name__}: {err}"
    import matplotlib.pyplot as plt

    plt.close("all")
    return {"result": result, "figures": {k: f"{case.name}/{v}" for k, v in figures.items()}, "data": data,
            "figure_errors": errors, "wall_time": time.perf_counter() - t0, "compare_time": t_compare}


def _weights(case: Case, methods, quick: bool) -> dict:
    w = {"compare": 10.0, "campbell": 8.0 if quick else 25.0, "map": 4.0 if quick else 30.0}
    if "multibody" in methods and "multibody" in case.settings["methods"]:
        w["compare"] += 80.0 if quick else 400.0
    return w


def build_report(configs, out, quick: bool = False, methods=None, stream=None, against=(), rtol=None) -> dict:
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
    against : sequence of Method, optional
        User models compared in every case (:mod:`.methods`).
    rtol : float, optional
        Accuracy requirement of every method (default: each case's).

    Returns
    -------
    dict
        The results.json content (with ComparisonResult objects under "_results").
    """
    from ..impedance.figures import save_kulla_figures

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [c if isinstance(c, Case) else load_case(c) for c in configs]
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
    done = 0.0
    sections = []
    for c, ms, w in plans:
        sections.append(run_case(c, out, quick, ms, bar, done, w, against=against, rtol=rtol))
        done += sum(w.values())
    bar.update(done, "Kulla's Figs. 4-7")
    kulla = [f"kulla/{p.name}" for p in save_kulla_figures(out / "kulla", points=(QUICK if quick else FULL)["kulla_points"])]
    bar.update(total, "writing")
    bar.close()
    meta = {"created": datetime.datetime.now().isoformat(timespec="seconds"), "quick": quick,
            "machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, {platform.system()} "
                       f"{platform.release()}, Python {platform.python_version()}",
            "wall_time": time.perf_counter() - t0, "command": " ".join(sys.argv) if sys.argv else ""}
    doc = {"meta": meta, "kulla_figures": kulla,
           "cases": [{"name": s["result"].name, "title": s["result"].title, "figures": s["figures"],
                      "figure_errors": s["figure_errors"], "wall_time": s["wall_time"],
                      "comparison": s["result"].to_dict(), "figure_data": s["data"]} for s in sections]}
    from ..cli import to_jsonable

    (out / "results.json").write_text(json.dumps(to_jsonable(doc), indent=1))
    modes = (QUICK if quick else FULL)["modes"]
    (out / "report.md").write_text(_markdown(doc, sections, modes))
    (out / "index.html").write_text(_html(doc, sections, modes))
    doc["_results"] = [s["result"] for s in sections]
    return doc


# ------------------------------------------------------------------------------------ writers
FIGURE_TITLES = {
    "convergence": "Modal error versus N (log-log), both bases, against the exact value",
    "campbell": "Campbell diagram: exact natural frequencies coloured by growth rate, stability limit "
                "dashed, N = 1, 2 modal roots overlaid",
    "map": "Stability map: exact boundary against the N-mode boundaries, false-stability regions hatched",
    "time_history": "exudyn body rates with the exact model's predicted nutation and growth envelope",
    "matrix": "Verification matrix at a glance: error / tolerance per entry",
}

METHOD_NOTE = (
    "Tolerances: the exact (impedance) model is held to literature values at their printed digits and to "
    "closed forms at the measured size of what they neglect; the modal model to its own convergence, "
    "3 |q_N - q_2N| (N vs 2N), and its stability verdict must equal the exact one; exudyn to 3 standard "
    "uncertainties of its fit (record length) plus the time-step and element error estimate. "
    "Errors are relative (growth rates relative to |s| of the exact nutation root). "
    "'reference' marks the exact model where no literature value exists; 'n/a' a value a method does not "
    "give; 'error' a method that raised (the note says why).")


def _summary_rows(sections):
    rows = []
    for s in sections:
        r = s["result"]
        c = r.counts()
        rows.append([r.name, r.title, c.get("pass", 0), c.get("FAIL", 0), c.get("error", 0), c.get("n/a", 0),
                     f"{s['wall_time']:.0f} s"])
    return rows


def _markdown(doc, sections, modes) -> str:
    m = doc["meta"]
    lines = ["# spinstab verification report", "",
             f"Generated {m['created']} ({'quick' if m['quick'] else 'full'} report) on {m['machine']}, "
             f"in {m['wall_time']:.0f} s.", "", METHOD_NOTE, "",
             "| case | system | pass | FAIL | error | n/a | time |", "|---|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in _summary_rows(sections)]
    for s in sections:
        r = s["result"]
        case_settings = r.settings
        lines += ["", f"## {r.title} (`{r.name}`)", ""]
        if case_settings.get("description"):
            lines += [case_settings["description"], ""]
        if case_settings.get("provenance"):
            lines += [f"Provenance: {case_settings['provenance']}", ""]
        lines += [f"- {ln}" for ln in _system_lines(r.system)]
        lines += ["", "### Verification matrix", "", r.markdown(_main_entries(r, modes)), ""]
        notes = [e for e in r.entries if e.note and e.verdict in ("FAIL", "error", "n/a") and e.method != "modal"
                 or (e.note and e.verdict in ("FAIL", "error") and e.method == "modal")]
        if notes:
            lines += ["Notes:", ""]
            seen = set()
            for e in notes:
                key = (e.quantity, e.component, e.note)
                if key in seen:
                    continue
                seen.add(key)
                lines.append(f"- {e.quantity} {e.component} {e.label}{' @ ' + e.at if e.at else ''}: {e.note}")
            lines.append("")
        for key, path in s["figures"].items():
            lines += [f"![{FIGURE_TITLES.get(key, key)}]({path})", "", f"*{FIGURE_TITLES.get(key, key)}*", ""]
        for key, err in s["figure_errors"].items():
            lines += [f"- figure {key} could not be drawn: {err}"]
    lines += ["", "## Kulla's Figs. 4-7 reproduced", ""]
    lines += [f"![Kulla {p}]({p})" for p in doc["kulla_figures"]]
    return "\n".join(lines) + "\n"


def _html_table(headers, rows, verdict_col=None) -> str:
    out = ["<table><thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in headers) + "</tr></thead><tbody>"]
    for r in rows:
        cls = ""
        if verdict_col is not None:
            cls = {"pass": "pass", "FAIL": "fail", "error": "fail", "n/a": "na", "reference": "ref"}.get(r[verdict_col], "")
        out.append(f"<tr class='{cls}'>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


CSS = """body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#eee}tr.pass td:last-child{background:#d9ecd9}tr.fail td:last-child{background:#f4c6c6;font-weight:bold}
tr.na td:last-child{color:#888}tr.ref td:last-child{color:#447}td:first-child,td:nth-child(2){text-align:left}
img{max-width:100%;border:1px solid #ddd;margin:0.3em 0}figure{margin:1em 0}figcaption{font-size:12px;color:#555}
.note{font-size:12px;color:#444}details{margin:0.5em 0}code{background:#f4f4f4}"""


def _html(doc, sections, modes) -> str:
    m = doc["meta"]
    body = [f"<h1>spinstab verification report</h1><p>Generated {html.escape(m['created'])} "
            f"({'quick' if m['quick'] else 'full'} report) on {html.escape(m['machine'])}, in "
            f"{m['wall_time']:.0f} s. Data: <a href='results.json'>results.json</a>, "
            f"<a href='report.md'>report.md</a>.</p><p class='note'>{html.escape(METHOD_NOTE)}</p>",
            _html_table(["case", "system", "pass", "FAIL", "error", "n/a", "time"], _summary_rows(sections))]
    for s in sections:
        r = s["result"]
        st = r.settings
        body.append(f"<h2 id='{html.escape(r.name)}'>{html.escape(r.title)} (<code>{html.escape(r.name)}</code>)</h2>")
        if st.get("description"):
            body.append(f"<p>{html.escape(st['description'])}</p>")
        if st.get("provenance"):
            body.append(f"<p class='note'>Provenance: {html.escape(st['provenance'])}</p>")
        body.append("<ul>" + "".join(f"<li>{html.escape(x)}</li>" for x in _system_lines(r.system)) + "</ul>")
        body.append("<h3>Verification matrix</h3>")
        body.append(_html_table(r.HEADERS, r.table_rows(_main_entries(r, modes)), verdict_col=7))
        notes = []
        seen = set()
        for e in r.entries:
            if e.note and e.verdict in ("FAIL", "error") and (e.quantity, e.component, e.note) not in seen:
                seen.add((e.quantity, e.component, e.note))
                notes.append(f"<li>{html.escape(e.quantity)} {html.escape(e.component)} {html.escape(e.label)}"
                             f"{' @ ' + html.escape(e.at) if e.at else ''}: {html.escape(e.note)}</li>")
        if notes:
            body.append("<p class='note'>Notes:</p><ul class='note'>" + "".join(notes) + "</ul>")
        body.append("<details><summary>all entries (every N, both bases)</summary>"
                    + _html_table(r.HEADERS, r.table_rows(), verdict_col=7) + "</details>")
        for key, path in s["figures"].items():
            body.append(f"<figure><img src='{html.escape(path)}' alt='{html.escape(key)}'>"
                        f"<figcaption>{html.escape(FIGURE_TITLES.get(key, key))}</figcaption></figure>")
        for key, err in s["figure_errors"].items():
            body.append(f"<p class='note'>figure {html.escape(key)} could not be drawn: {html.escape(err)}</p>")
    body.append("<h2>Kulla's Figs. 4-7 reproduced</h2>")
    body += [f"<figure><img src='{html.escape(p)}' alt='{html.escape(p)}'></figure>" for p in doc["kulla_figures"]]
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>spinstab verification report</title>"
            f"<style>{CSS}</style></head><body>" + "\n".join(body) + "</body></html>\n")
