"""exudyn against the exact model on both sides of the limit (slow: tens of seconds per run)."""

import pytest

from spinstab.comparisons import assert_methods_agree, check_methods, get_case

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def hub_inertia():
    return check_methods(get_case("radial_booms_hub_inertia"), "nutation", ("impedance", "multibody"),
                         quick=True)


def test_exudyn_nutation_frequency_and_growth_within_their_tolerances_both_sides(hub_inertia):
    """Measured (quick records, 8 vs 4 elements, h = 0.024 s): frequency 4.0e-4 and 4.2e-5 relative,
    growth 1.0e-4 and 8.8e-7 relative to |s|, all inside 3 sigma + step + element estimates."""
    result, checked, failing = hub_inertia
    assert len([e for e in checked if e.method == "multibody"]) == 4
    assert not failing, result.table(failing)


def test_exudyn_decays_below_and_grows_above_the_limit(hub_inertia):
    result, _, _ = hub_inertia
    verdicts = {e.at: e for e in result.select("stable", methods=("multibody",))}
    assert verdicts["body.inertia[2]=162.88"].value is False
    assert verdicts["body.inertia[2]=282.88"].value is True
    assert all(e.verdict == "pass" for e in verdicts.values())


def test_exudyn_gate_at_3e3_on_the_prolate_example():
    """The user-facing gate of the issue, on the four-boom craft at its nominal spin."""
    assert_methods_agree(get_case("radial_booms_hub_inertia"), quantity="nutation",
                         methods=("impedance", "multibody"), rtol=3e-3, component="frequency", quick=True)


@pytest.mark.parametrize("name", ["nonsymmetric_axial_fixed", "dual_spin"])
def test_exudyn_diverges_where_the_exact_model_has_a_real_root_beyond_the_limit(name):
    """The report's point beyond the limit (multibody_sides: the largest exact growth). Measured
    (8 vs 4 elements): nonsymmetric_axial_fixed W = 2.765 rad/s, growth 0.07159 +/- 0.0014 1/s
    against the exact 0.07171 (44.7 s to the amplitude limit, 19 s wall); dual_spin R = 81.65
    N m s, 0.02657 +/- 1.2e-5 against 0.02656 (105 s, 35 s wall). Before, at the mirror points
    (W = 3.08, R = 66.7) exudyn's verdict was 'stable' against the exact 'unstable'."""
    from spinstab.comparisons.harness import beyond_limit
    from spinstab.comparisons.report import multibody_task
    from spinstab.impedance import critical_values
    from spinstab.paths import get_parameter

    case = get_case(name)
    cr = case.settings["critical"]
    x0 = get_parameter(case.system, cr["path"])
    c = min(critical_values(case.system, cr["path"], cr["lo"], cr["hi"]).critical, key=lambda c: abs(c - x0))
    res = multibody_task(case, False, beyond_limit(case.system, cr["path"], c, cr["lo"], cr["hi"]))
    st = [e for e in res["entries"] if e.quantity == "stable"]
    assert [e.value for e in st] == [False] and st[0].reference is False
    assert all(e.verdict == "pass" for e in res["entries"]), [(e.quantity, e.component, e.verdict)
                                                              for e in res["entries"]]
