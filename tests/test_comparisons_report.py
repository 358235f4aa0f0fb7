"""spinstab report / compare: files written, images that exist, JSON contracts, progress on stderr."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from spinstab.cli import main
from spinstab.comparisons import catalogue_paths

CASE = next(p for p in catalogue_paths() if p.stem == "model2_eq34")


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    # run outside the checkout: from the repository root `python -m spinstab` would import the
    # source folder spinstab/, which has no model subpackages (they are mapped on install)
    proc = subprocess.run([sys.executable, "-m", "spinstab", "report", str(CASE), "--out", str(out), "--quick",
                           "--methods", "impedance,modal"], capture_output=True, text=True, timeout=600,
                          cwd=out)
    return out, proc


def test_report_writes_html_markdown_json_and_figures(quick_report):
    out, proc = quick_report
    assert proc.returncode == 0, proc.stderr
    for name in ("index.html", "report.md", "results.json"):
        assert (out / name).stat().st_size > 1000
    html = (out / "index.html").read_text()
    images = re.findall(r"<img src='([^']+)'", html)
    assert {"model2_eq34/convergence.png", "model2_eq34/campbell.png", "model2_eq34/map.png",
            "kulla/fig4.png", "kulla/fig7.png"} <= set(images)
    for rel in images:
        data = (out / rel).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, rel
    md = (out / "report.md").read_text()
    assert "| quantity | method | value | reference |" in md and "Kulla eq. 33, 34" in md


def test_results_json_holds_the_matrix_and_the_figure_data(quick_report):
    out, _ = quick_report
    doc = json.loads((out / "results.json").read_text())
    (case,) = doc["cases"]
    entries = case["comparison"]["entries"]
    crit = [e for e in entries if e["quantity"] == "critical" and e["method"] == "impedance"]
    assert crit[0]["verdict"] == "pass" and crit[0]["error"] < 1e-10
    assert {"campbell", "map"} <= set(case["figure_data"])
    assert len(case["figure_data"]["map"]["x"]) == 14


def test_report_progress_bar_goes_to_stderr(quick_report):
    _, proc = quick_report
    assert "100.0%" in proc.stderr and "[####" in proc.stderr
    assert "report written to" in proc.stdout


def test_compare_command_prints_the_matrix_and_json(capsys):
    assert main(["compare", str(CASE), "--methods", "impedance", "--quantities", "critical,margin"]) == 0
    text = capsys.readouterr().out
    assert "critical body.inertia[2] #1" in text and "pass" in text
    assert main(["compare", str(CASE), "--methods", "impedance,modal", "--modes", "1,2", "--json",
                 "--quantities", "critical"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["name"] == "model2_eq34" and d["settings"]["modes"] == [1, 2]
    assert all(e["verdict"] in ("pass", "converged", "FAIL", "reference", "n/a", "error") for e in d["entries"])


def test_compare_strict_exits_1_on_a_failure(capsys):
    case = next(p for p in catalogue_paths() if p.stem == "false_stability_radial_booms")
    assert main(["compare", str(case), "--methods", "modal", "--modes", "1", "--quantities", "stable",
                 "--strict"]) == 1
    assert "false stability" not in capsys.readouterr().err


def test_compare_bad_input_exit_2(tmp_path, capsys):
    assert main(["compare", str(CASE), "--methods", "fem"]) == 2
    assert "--methods" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "missing.toml")]) == 2


def _map_data(xs, ys, stable, row_crossings, col_crossings):
    """Map data as map_data returns it for a known boundary (verdicts on the grid, refined crossings)."""
    return {"x": list(xs), "y": list(ys), "x_path": "spin_rate", "y_path": "rods[*].bending_stiffness",
            "exact": [[1.0 if stable(x, y) else 0.0 for x in xs] for y in ys],
            "boundary": [row_crossings(y) for y in ys], "boundary_columns": [col_crossings(x) for x in xs],
            "modal": {}, "basis": "cantilever"}


@pytest.mark.parametrize("boundary", ["steep", "level"])
def test_map_shading_changes_verdict_at_the_refined_boundary_not_between_grid_points(boundary):
    # a coarse 6 x 5 grid and a straight boundary known exactly: the shading must switch at the
    # refined critical values (within the fine sampling), not halfway between grid points as the
    # contour of the grid's verdicts or margins did (a soft mast's map had a stable wedge up to 1.5x
    # the critical spin). Steep: crossings on every row; level (y = 2 + 0.1 x): on few rows, every column
    from spinstab.comparisons.figures import map_shading

    xs, ys = np.linspace(0.0, 5.0, 6), np.linspace(0.0, 4.0, 5)
    if boundary == "steep":
        line = lambda y: 0.7 + 0.9 * y  # noqa: E731  (x of the boundary at y)
        stable = lambda x, y: x < line(y)  # noqa: E731
        rows = lambda y: [line(y)] if 0 <= line(y) <= 5 else []  # noqa: E731
        cols = lambda x: [(x - 0.7) / 0.9] if 0 <= (x - 0.7) / 0.9 <= 4 else []  # noqa: E731
    else:
        stable = lambda x, y: y > 2 + 0.1 * x  # noqa: E731
        rows = lambda y: [(y - 2) / 0.1] if 0 <= (y - 2) / 0.1 <= 5 else []  # noqa: E731
        cols = lambda x: [2 + 0.1 * x]  # noqa: E731
    fx, fy, field = map_shading(_map_data(xs, ys, stable, rows, cols), fine=200)
    truth = np.array([[1.0 if stable(x, y) else -1.0 for x in fx] for y in fy])
    wrong = field != truth
    # only next to the boundary: within half a sub-row (map_shading puts 8 between grid rows,
    # 1 / 8 of their spacing 1) plus one fine step (5 / 199 in x, 4 / 199 in y) of it
    X, Y = np.meshgrid(fx, fy)
    if boundary == "steep":
        distance = np.abs(X - (0.7 + 0.9 * Y)) / np.hypot(1, 0.9)
    else:
        distance = np.abs(Y - (2 + 0.1 * X)) / np.hypot(1, 0.1)
    # (the nearest grid point's verdict: 5.6-6.3 % of the picture wrong, up to 0.47 from the line)
    assert wrong.mean() < 0.02
    assert np.all(distance[wrong] < 0.5 / 8 + 5 / 199)


def test_campbell_marks_an_ambiguous_nutation_and_stores_the_flag():
    # ProWheel beyond its limit with its axial boom supercritical: two growing hub modes, the
    # identification ambiguous at 4.0 and 4.3 rad/s (tests/test_impedance_nutation_identity.py);
    # the report's Campbell data carry the flag and the figure circles those points
    from spinstab.comparisons.figures import campbell_data, plot_campbell

    from test_impedance_nutation_identity import prowheel

    data = campbell_data(prowheel(1.2), "spin_rate", 4.0, 4.3, points=2, critical=[])
    assert [n[3] for n in data["nutation"]] == [True, True]
    fig = plot_campbell(data, "ProWheel")
    labels = [t.get_text() for t in fig.legends[0].get_texts()] if fig.legends else [
        t.get_text() for ax in fig.axes for lg in [ax.get_legend()] if lg for t in lg.get_texts()]
    assert any(lb.startswith("nutation ambiguous") for lb in labels)


def test_map_of_a_band_of_stability_on_log_axes_with_a_failed_row():
    # stable between x = 0.5 y^0.3 and x = 3 y^0.2 (two critical values per row), log axes, the
    # search of one row failed: the shading follows both boundaries, and no boundary line joins a
    # column crossing the lower boundary to a neighbour crossing the upper one (as many critical
    # values, other verdicts: such a line had been drawn across the band)
    from spinstab.comparisons.figures import map_shading, plot_map

    lo, hi = (lambda y: 0.5 * y ** 0.3), (lambda y: 3.0 * y ** 0.2)
    xs, ys = np.geomspace(0.1, 10.0, 9), np.geomspace(1.0, 100.0, 7)
    stable = lambda x, y: (x > lo(y)) & (x < hi(y))  # noqa: E731
    rows = lambda y: [v for v in (lo(y), hi(y)) if 0.1 <= v <= 10]  # noqa: E731
    cols = lambda x: sorted(v for v in ((x / 0.5) ** (1 / 0.3), (x / 3.0) ** (1 / 0.2)) if 1 <= v <= 100)  # noqa: E731
    data = _map_data(xs, ys, stable, rows, cols)
    data["boundary"][3] = None
    fx, fy, field = map_shading(data, fine=300)
    X, Y = np.meshgrid(fx, fy)
    wrong = field != np.where(stable(X, Y), 1.0, -1.0)
    distance = np.minimum(np.abs(np.log(X / lo(Y))), np.abs(np.log(X / hi(Y))))  # in log x
    assert wrong.mean() < 0.02 and np.all(distance[wrong] < 0.05)
    ax = plot_map(data).axes[0]
    for line in ax.get_lines():
        x, y = line.get_xdata(), line.get_ydata()
        if len(x) == 2 and line.get_linestyle() != "None":
            on = [min(abs(np.log(a / lo(b))), abs(np.log(a / hi(b)))) < 1e-9 for a, b in zip(x, y)]
            same = abs(np.log(x[0] / lo(y[0]))) < 1e-9 and abs(np.log(x[1] / lo(y[1]))) < 1e-9 or (
                abs(np.log(x[0] / hi(y[0]))) < 1e-9 and abs(np.log(x[1] / hi(y[1]))) < 1e-9)
            assert all(on) and same
