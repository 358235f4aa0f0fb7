"""The core boundary search (spinstab.limits): closed-form margins, the exact model's limit, bad input."""

import math

import numpy as np
import pytest

from spinstab import ConfigError, NumericalError, set_parameter
from spinstab.config import load_system
from spinstab.impedance import ImpedanceModel, critical_values
from spinstab.limits import boundary_search, scan_grid
from spinstab.modal.truncation import stability_boundaries

from conftest import ROOT


def test_boundary_search_finds_the_roots_of_a_cubic_margin_to_1e_10():
    """(p - 1)(p - 2.5)(p - 4) > 0 on (1, 2.5) and (4, 5]: roots 1, 2.5, 4 (closed form)."""
    b = boundary_search(lambda p: -(p - 1.0) * (p - 2.5) * (p - 4.0), 0.5, 5.0, points=10, rtol=1e-10)
    np.testing.assert_allclose(b.critical, [1.0, 2.5, 4.0], rtol=1e-10)
    assert len(b.stable_intervals) == 2
    np.testing.assert_allclose(b.stable_intervals, [[0.5, 1.0], [2.5, 4.0]], rtol=1e-10)
    assert b.range == (0.5, 5.0)


def test_boundary_search_of_sqrt_margin_is_the_square_root_to_1e_12():
    """p^2 - 2 > 0 above sqrt 2, on a geometric scan (range over two decades)."""
    b = boundary_search(lambda p: p * p - 2.0, 0.05, 20.0, points=7)
    assert b.critical == [pytest.approx(math.sqrt(2.0), rel=1e-12)]
    assert b.stable_intervals[0][1] == 20.0 and b.stable_intervals[0][0] == pytest.approx(math.sqrt(2.0), rel=1e-12)
    grid = scan_grid(0.05, 20.0, 7)
    assert grid[0] == 0.05 and grid[-1] == 20.0 and grid[1] / grid[0] == pytest.approx(grid[2] / grid[1])


def test_boundary_search_of_the_exact_margin_reproduces_the_exact_critical_spin_rate():
    """The core search on the exact model's margin gives impedance.critical_values' limit.

    The wire-boom craft (radial rods only, no poles of K): Kulla's limit
    0.79199 rad/s, both to 1e-12 relative.
    """
    s = load_system(ROOT / "examples" / "false_stability_radial_booms.toml")
    exact = critical_values(s, "spin_rate", 0.3, 3.0, points=41)

    def margin(W):
        return float(np.linalg.eigvalsh(ImpedanceModel(set_parameter(s, "spin_rate", W)).margin_matrix())[0])

    b = boundary_search(margin, 0.3, 3.0, points=41)
    assert b.critical[0] == pytest.approx(0.79199, abs=5e-6)
    np.testing.assert_allclose(b.critical, exact.critical, rtol=1e-12)
    np.testing.assert_allclose(b.stable_intervals, exact.stable_intervals, rtol=1e-12)


def test_modal_boundaries_of_a_closed_form_margin_with_a_rod_limit():
    """stability_boundaries (modal) through the core: margin root 2, rod limit 3 (both closed form)."""
    crit, kinds, ints = stability_boundaries(lambda p: p - 2.0, lambda p: 3.0 - p, 1.0, 5.0, samples=9)
    np.testing.assert_allclose(crit, [2.0, 3.0], rtol=1e-12)
    assert kinds == ["margin", "supercritical"]
    np.testing.assert_allclose(ints, [[2.0, 3.0]], rtol=1e-12)


@pytest.mark.parametrize("kwargs, key", [
    (dict(lo=2.0, hi=1.0), "range"), (dict(lo=float("nan"), hi=1.0), "range lo"),
    (dict(lo=0.0, hi=float("inf")), "range hi"), (dict(points=1), "points"), (dict(points=2.5), "points"),
    (dict(rtol=0.0), "rtol"), (dict(rtol=0.5), "rtol"),
])
def test_boundary_search_names_the_bad_input(kwargs, key):
    args = dict(lo=0.0, hi=1.0, points=5)
    args.update(kwargs)
    with pytest.raises(ConfigError) as err:
        boundary_search(lambda p: p - 0.5, **args)
    assert err.value.key == key


def test_boundary_search_reports_a_non_finite_margin():
    with pytest.raises(NumericalError, match="not finite"):
        boundary_search(lambda p: math.nan if p > 0.5 else 1.0, 0.0, 1.0, points=5)


def test_interval_complement_and_intersection_by_hand():
    from spinstab.limits import complement_intervals, intersect_intervals
    # stable [0.2, 0.5] and [0.7, 0.9] of [0.2, 1.2]: unstable (0.5, 0.7) and (0.9, 1.2]
    assert complement_intervals([[0.7, 0.9], [0.2, 0.5]], 0.2, 1.2) == [[0.5, 0.7], [0.9, 1.2]]
    assert complement_intervals([], 1.0, 2.0) == [[1.0, 2.0]]
    assert complement_intervals([[1.0, 2.0]], 1.0, 2.0) == []
    # a truncated model stable on [0.2, 1.0]: falsely stable where the exact one is unstable
    assert intersect_intervals([[0.2, 1.0]], [[0.5, 0.7], [0.9, 1.2]]) == [[0.5, 0.7], [0.9, 1.0]]
    assert intersect_intervals([[0.2, 0.5]], [[0.5, 0.7]]) == []  # touching only
