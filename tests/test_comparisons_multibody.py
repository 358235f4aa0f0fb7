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
