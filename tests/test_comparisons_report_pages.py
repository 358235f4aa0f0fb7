"""The report as a reviewer opens it: front page, a page per case, images that load in a real
browser (headless Chromium), links that resolve, failures shown as failures, parallel = serial."""

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from spinstab.cli import main
from spinstab.comparisons import build_report, get_case

#: A coarse draft: the pages and the parallel machinery are under test here, not the resolution.
DRAFT = {"modes": (1,), "campbell_points": 6, "map": (5, 4), "kulla_points": 8}
CASES = ("dual_spin", "model2_eq34")
VOLATILE = {"wall_time", "time", "created", "timings", "machine", "compare_time", "meta"}


def _strip(obj):
    """results.json without wall times, dates and machine names."""
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    base = tmp_path_factory.mktemp("pages")
    out = {}
    for name, jobs in (("serial", 1), ("parallel", 2)):
        build_report([get_case(c) for c in CASES], base / name, methods=("impedance", "modal"), jobs=jobs,
                     resolution=DRAFT, stream=open(os.devnull, "w"))
        out[name] = base / name
    return out


def test_front_page_has_one_row_per_case_and_each_case_its_own_page(reports):
    out = reports["parallel"]
    front = (out / "index.html").read_text()
    doc = json.loads((out / "results.json").read_text())
    for case in doc["cases"]:
        s = case["summary"]
        assert f"href='{case['name']}.html'" in front and s["conclusion"] in front
        page = (out / f"{case['name']}.html").read_text()
        # the answer comes before the verification matrix
        assert page.index(s["conclusion"]) < page.index("Verification matrix")
        assert set(s) >= {"stable", "margin", "rigid_margin", "critical", "false_stability", "multibody",
                          "conclusion"}
    md = (out / "report.md").read_text()
    assert md.index("| case | exact verdict |") < md.index("## ")


def test_parallel_report_equals_the_serial_one(reports):
    a = _strip(json.loads((reports["serial"] / "results.json").read_text()))
    b = _strip(json.loads((reports["parallel"] / "results.json").read_text()))
    assert a == b


def test_dask_local_cluster_report_equals_the_serial_one(reports, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) \
            as cluster:
        doc = build_report([get_case(CASES[0])], tmp_path, methods=("impedance", "modal"),
                           scheduler=cluster.scheduler_address, resolution=DRAFT, stream=open(os.devnull, "w"))
    assert doc["meta"]["where"].startswith("Dask cluster")
    a = _strip(json.loads((reports["serial"] / "results.json").read_text()))
    b = _strip(json.loads((tmp_path / "results.json").read_text()))
    assert b["cases"] == a["cases"][:1]


def _links(html):
    return re.findall(r"(?:href|src)='([^']+)'", html)


def test_every_link_and_image_of_every_page_resolves(reports):
    out = reports["parallel"]
    pages = sorted(out.glob("*.html"))
    assert len(pages) == 1 + len(CASES)
    for page in pages:
        for rel in _links(page.read_text()):
            assert not rel.startswith(("http:", "https:", "/")), rel
            assert (out / rel.split("#")[0]).is_file(), f"{page.name}: broken link {rel}"


def _chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("CI: chromium is not installed (.ci/run installs the Debian package 'chromium')")
        pytest.skip("chromium not installed (apt-get install chromium)")
    return exe


def _render(exe, page: Path, shot: Path, size="1280,1400"):
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
              "--allow-file-access-from-files", "--virtual-time-budget=15000", f"--window-size={size}"]
    dom = subprocess.run(common + ["--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120)
    subprocess.run(common + [f"--screenshot={shot}", page.as_uri()], capture_output=True, timeout=120)
    return dom.stdout


def test_report_pages_render_in_headless_chromium_without_broken_images(reports):
    exe = _chromium()
    out = reports["parallel"]
    for page in sorted(out.glob("*.html")):
        shot = out / f"screenshot-{page.stem}.png"
        dom = _render(exe, page, shot)
        n_img = len(re.findall(r"<img ", page.read_text()))
        checked = re.search(r'data-images-checked="(\d+)"', dom)
        assert checked is not None, f"{page.name}: the page's image check did not run:\n{dom[:500]}"
        assert int(checked.group(1)) == n_img > 0
        broken = re.search(r'data-broken-images="([^"]*)"', dom).group(1)
        assert broken == "", f"{page.name}: images that did not load: {broken}"
        assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 20000


def test_a_broken_image_is_caught_by_the_browser_check(reports, tmp_path):
    exe = _chromium()
    out = tmp_path / "copy"
    shutil.copytree(reports["parallel"], out)
    victim = next((out / CASES[0]).glob("*.png"))
    victim.write_bytes(b"not a png")
    dom = _render(exe, out / f"{CASES[0]}.html", tmp_path / "shot.png")
    assert victim.name in re.search(r'data-broken-images="([^"]*)"', dom).group(1)
    assert "figure(s) failed to load" in dom


HAIR = """name = "hair-thin booms (beyond the exact solver)"
spin_rate = 2.0
[body]
mass = 100.0
inertia = [50.0, 50.0, 60.0]
[[rods]]
kind = "radial"
length = 10.0
mass_per_length = 1.0
bending_stiffness = 1e-9
root = 0.5
[[rods]]
kind = "radial"
length = 10.0
mass_per_length = 1.0
bending_stiffness = 1e-9
root = 0.5
azimuth_deg = 180.0
[compare.critical]
path = "spin_rate"
lo = 1.0
hi = 3.0
points = 5
"""


def test_a_report_whose_exact_computations_all_fail_shows_them_failed_and_exits_3(tmp_path, capsys):
    """eps = 2.5e-14 is below what the exact solver resolves (1e-8): every exact computation fails."""
    cfg = tmp_path / "hair.toml"
    cfg.write_text(HAIR)
    import spinstab.comparisons.report as report

    saved = dict(report.QUICK)
    report.QUICK.update(campbell_points=2, map=(2, 2), kulla_points=8)
    try:
        code = main(["report", str(cfg), "--out", str(tmp_path / "out"), "--quick", "--methods", "impedance",
                     "--jobs", "1"])
    finally:
        report.QUICK.clear()
        report.QUICK.update(saved)
    err = capsys.readouterr().err
    assert code == 3 and "no exact answer" in err and "eps >= 1e-08" in err
    doc = json.loads((tmp_path / "out" / "results.json").read_text())
    (case,) = doc["cases"]
    assert doc["failed"] == ["hair"] and case["summary"]["stable"] is None
    m = case["figure_data"]["map"]
    assert all(v is None for row in m["exact"] for v in row)  # failed, never painted "unstable"
    assert m["n_failed"] == len(m["x"]) * len(m["y"]) and case["summary"]["failed_points"] >= m["n_failed"]
    html = (tmp_path / "out" / "index.html").read_text()
    assert "answer failed" in html and "NO ANSWER" in html


@pytest.mark.slow
def test_exudyn_runs_in_worker_processes_equal_the_serial_runs(tmp_path):
    """The two exudyn runs of the main case (each with its companion run) as parallel tasks."""
    case = get_case("radial_booms_hub_inertia")
    docs = []
    for jobs in (1, 2):
        build_report([case], tmp_path / str(jobs), quick=True, methods=("impedance", "multibody"), jobs=jobs,
                     resolution=DRAFT, stream=open(os.devnull, "w"))
        docs.append(_strip(json.loads((tmp_path / str(jobs) / "results.json").read_text())))
    a, b = (d["cases"][0] for d in docs)
    assert [m for m in a["summary"]["multibody"]] == [m for m in b["summary"]["multibody"]]
    assert len(a["summary"]["multibody"]) == 2 and a == b


def test_report_bad_jobs_is_refused_with_exit_2(tmp_path, capsys):
    assert main(["report", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    cfg = tmp_path / "hair.toml"
    cfg.write_text(HAIR)
    for bad in ("0", "two"):
        assert main(["report", str(cfg), "--out", str(tmp_path / "o"), "--jobs", bad]) == 2
        assert "--jobs" in capsys.readouterr().err
