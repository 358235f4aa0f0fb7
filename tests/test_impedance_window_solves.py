"""Window solves along a sweep (issue 11, speed): roots that refuse a continuation step are re-solved
on a certified frequency window around them instead of solving the whole band from scratch; the
result equals the single-speed solves, the count is independent of the search, and the JSON says
which spin rates were windowed."""

import json

import numpy as np
import pytest

from spinstab.cli import main
from spinstab.config import system_to_toml
from spinstab.impedance import campbell, natural_frequencies
from spinstab.impedance.certify import certify_window
from spinstab.impedance.solve import RootFinder

from conftest import scispin

SPEEDS = np.linspace(0.3, 2.0, 100)  # the benchmark sweep


def _close(a, b, rtol):
    return abs(a - b) <= rtol * max(abs(a), abs(b))


def _equal_to_single_speed(res, k):
    """Roots and nutation of sweep entry k equal the certified single-speed solve (1e-9)."""
    ref = natural_frequencies(scispin(res.spin_rates[k]), max_frequency=3.0)
    got = [r.s for r in res.roots[k]]
    exp = [r.s for r in ref.roots]
    assert ref.certificate["certified"] and len(got) == len(exp)
    assert all(min(abs(x - y) for y in exp) <= 1e-9 * abs(x) for x in got)
    assert _close(complex(res.nutation[k].growth_rate, res.nutation[k].frequency),
                  complex(ref.nutation.growth_rate, ref.nutation.frequency), 1e-9)
    assert res.nutation[k].direction == ref.nutation.direction


def test_scispin_roots_crossing_pole_clusters_are_windowed_and_equal_the_single_speed_solves():
    # below 0.5 rad/s slow roots cross the clusters of the four equal booms' poles (two roots 1e-4
    # apart per cluster) and refuse every halving: each used to force a full solve (6 of 12
    # speeds); now only the roots that refused are re-solved, on windows, each certified
    speeds = SPEEDS[:12]
    res = campbell(scispin(), speeds, max_frequency=3.0)
    assert res.gaps == []
    assert res.full_solves == 2  # the first and the last: no speed solved from scratch in between
    windowed = [w["spin_rate"] for w in res.window_solves]
    assert len(windowed) >= 3
    for entry in res.window_solves:
        for w in entry["windows"]:
            assert w["certified"] and w["zeros_counted"] == w["roots_found"]
            assert 0 < w["frequency"][0] < w["frequency"][1]
    for v in windowed:
        _equal_to_single_speed(res, int(np.argmin(np.abs(res.spin_rates - v))))


@pytest.mark.parametrize("part", [slice(50, 56), slice(95, 99)])
def test_scispin_nutation_that_refuses_a_step_is_continued_through_its_window(part):
    # SciSpin-1 near 1.21 rad/s (the nutation next to an equatorial pole) and 1.97 rad/s (beyond
    # the limit, the retrograde nutation near 0.18 rad/s): the nutation itself refused the step;
    # its window holds it as the one root not continued, so it keeps its identity (no restart)
    speeds = SPEEDS[part]
    res = campbell(scispin(), speeds, max_frequency=3.0)
    assert res.full_solves == 2 and res.window_solve_count >= 1
    for entry in res.window_solves:
        _equal_to_single_speed(res, int(np.argmin(np.abs(res.spin_rates - entry["spin_rate"]))))


def _window_case():
    """SciSpin-1 at 0.4202 rad/s, the four booms' block: a window over a cluster and its roots there."""
    finder = RootFinder(scispin(SPEEDS[7]), 3.0)
    finder.solve()
    b = 0
    lo, hi = 2.2, 2.5
    roots = [complex(s) for s, blk in zip(finder.found["s"], finder.found["blocks"])
             if blk == finder.blocks[b] and lo < abs(s.imag) < hi]
    return finder, b, lo, hi, roots


def test_window_scan_finds_the_full_solves_roots_of_its_block():
    finder, b, lo, hi, roots = _window_case()
    found, grid = finder.window_roots(b, lo, hi)
    assert len(roots) >= 3 and len(found) == len(roots)
    for x in roots:
        assert min(abs(x - y) for y in found) <= 1e-12 * abs(x)
    # given some of them as converged, the others are found and those reused as they are
    again, _ = finder.window_roots(b, lo, hi, known=roots[:2])
    assert again[:2] == roots[:2] and len(again) == len(roots)


def test_window_certificate_counts_the_zeros_independently_of_the_list():
    finder, b, lo, hi, roots = _window_case()
    cert = certify_window(finder, b, lo, hi, roots)
    assert cert.certified and cert.zeros_counted == cert.roots_found
    short = certify_window(finder, b, lo, hi, roots[1:])
    assert not short.certified and short.zeros_counted == cert.zeros_counted
    assert short.roots_found == cert.roots_found - 1
    # a window over no root and no pole counts zero
    empty = certify_window(finder, b, 0.5 * lo, 0.5 * lo * 1.001, [])
    assert empty.certified and empty.zeros_counted == 0


def test_campbell_json_reports_the_window_solves(tmp_path, capsys):
    cfg = tmp_path / "scispin.toml"
    cfg.write_text(system_to_toml(scispin()))
    code = main(["campbell", str(cfg), "--range", "0.3", "0.4202020202020202", "--points", "8",
                 "--max-frequency", "3", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["gaps"] == []
    assert out["window_solve_count"] == len(out["window_solves"]) >= 1
    assert all(w["certified"] for e in out["window_solves"] for w in e["windows"])
    assert {e["spin_rate"] for e in out["window_solves"]} <= set(out["spin_rates"])
