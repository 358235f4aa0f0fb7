"""The answer first: the case summary against the exact and modal limits computed directly."""

import numpy as np
import pytest

from spinstab import load_system, set_parameter
from spinstab import impedance
from spinstab.comparisons import get_case
from spinstab.comparisons.summary import case_summary, parameter_name
from spinstab.modal import ModalModel
from spinstab.modal import critical_values as modal_critical_values


@pytest.fixture(scope="module")
def wire_boom():
    case = get_case("false_stability_radial_booms")
    summary = case_summary(case.system, case.settings, modal=[(1, "cantilever"), (2, "cantilever")])
    return case, summary


def _false(summary, label, path):
    (f,) = [f for f in summary["false_stability"] if f["label"] == label and f["parameter"] == path]
    return f


def test_catalogue_wire_boom_case_is_the_example_craft(wire_boom):
    case, _ = wire_boom
    example = load_system("examples/false_stability_radial_booms.toml")
    assert case.system.rods == example.rods and case.system.body == example.body
    assert case.system.spin_rate == example.spin_rate


def test_wire_boom_one_cantilever_mode_falsely_stable_from_the_exact_limit_to_the_range_end(wire_boom):
    case, s = wire_boom
    assert s["stable"] is False
    exact_limit = impedance.critical_values(case.system, "spin_rate", 0.1, 3.0).critical
    assert len(exact_limit) == 1 and abs(exact_limit[0] - 0.792) < 5e-4  # README: unstable above 0.792 rad/s
    f1 = _false(s, "modal N=1 cantilever", "spin_rate")
    assert f1["stable"] is True  # one mode calls the nominal craft stable
    assert len(f1["intervals"]) == 1
    lo, hi = f1["intervals"][0]
    assert abs(lo - exact_limit[0]) <= 1e-10 * exact_limit[0]
    assert hi == 3.0  # open to the end of the scanned range: ends at the range's end
    # as % of the nominal 1.2 rad/s
    assert f1["percent"][0] == pytest.approx([100 * (lo - 1.2) / 1.2, 150.0], rel=1e-12)
    # two modes: stable up to 1.469 rad/s (README)
    (lo2, hi2), = _false(s, "modal N=2 cantilever", "spin_rate")["intervals"]
    assert abs(lo2 - exact_limit[0]) <= 1e-10 and abs(hi2 - 1.469) < 5e-4


def test_summary_critical_values_and_headroom_equal_the_exact_limits_computed_directly(wire_boom):
    case, s = wire_boom
    for rng in s["scanned"]:
        direct = impedance.critical_values(case.system, rng["path"], rng["lo"], rng["hi"], points=49).critical
        got = [c for c in s["critical"] if c["parameter"] == rng["path"]]
        assert [c["value"] for c in got] == pytest.approx(direct, rel=1e-10)
        x0 = {"spin_rate": 1.2, "rods[*].bending_stiffness": 2.0}[rng["path"]]
        for c in got:
            assert c["headroom"] == pytest.approx(100 * (c["value"] - x0) / x0, rel=1e-12)
            # the verdict changes across it
            below = impedance.stability(set_parameter(case.system, rng["path"], c["value"] * (1 - 1e-6))).stable
            above = impedance.stability(set_parameter(case.system, rng["path"], c["value"] * (1 + 1e-6))).stable
            assert below != above


def test_false_stability_intervals_are_where_the_modal_model_says_stable_and_the_exact_one_does_not(wire_boom):
    case, s = wire_boom
    for f in s["false_stability"]:
        n = int(f["label"].split("N=")[1].split()[0])
        modal_limits = modal_critical_values(case.system, f["parameter"], *next(
            (r["lo"], r["hi"]) for r in s["scanned"] if r["path"] == f["parameter"]), n, "cantilever").critical
        exact_limits = [c["value"] for c in s["critical"] if c["parameter"] == f["parameter"]]
        rng = next(r for r in s["scanned"] if r["path"] == f["parameter"])
        for a, b in f["intervals"]:
            # every end is a limit of one of the two models or an end of the range
            for end in (a, b):
                assert min(abs(end - v) for v in exact_limits + modal_limits + [rng["lo"], rng["hi"]]) \
                    <= 1e-9 * abs(end)
            for x in np.linspace(a, b, 5)[1:-1]:
                sp = set_parameter(case.system, f["parameter"], float(x))
                assert not impedance.stability(sp).stable and ModalModel(sp, n).stability().stable


def test_rigid_margin_is_the_rigid_body_criterion_and_the_booms_give_back_most_of_it(wire_boom):
    case, s = wire_boom
    J = case.system.mass_properties.inertia  # free translation, no rotor, axisymmetric: I3 - I1
    assert s["rigid_margin"] == pytest.approx(J[2, 2] - J[0, 0], rel=1e-9)
    assert s["margin"] == pytest.approx(impedance.stability(case.system).margin, rel=1e-14)
    hub = case.system.body.inertia[2] - case.system.body.inertia[0]
    assert s["give_back"] == pytest.approx((s["rigid_margin"] - s["margin"]) / (s["rigid_margin"] - hub), rel=1e-9)
    assert "UNSTABLE" in s["conclusion"] and "modal N=1 cantilever falsely stable" in s["conclusion"]


def test_parameter_paths_are_named_with_units():
    assert parameter_name("spin_rate") == "spin rate W [rad/s]"
    assert parameter_name("body.inertia[2]") == "hub I3 [kg m^2]"
    assert parameter_name("rods[*].bending_stiffness") == "boom EI [N m^2]"
    assert parameter_name("rods[1].tip_mass") == "rod 1 tip mass [kg]"
    assert parameter_name("rotors[0].momentum") == "rotor 0 momentum h [N m s]"


def _multibody_entries(at, exact_growth, exact_stable, frequency_verdict="pass"):
    from types import SimpleNamespace as E

    common = dict(method="multibody", at=at, label="multibody 8 el", note="")
    return [E(quantity="nutation", component="frequency", value=0.3779, reference=0.3776,
              verdict=frequency_verdict, **common),
            E(quantity="nutation", component="growth rate", value=7.7e-9, reference=exact_growth, verdict="pass",
              **common),
            E(quantity="stable", component="", value=None, reference=exact_stable, verdict="undecided", **common)]


def test_exudyn_undecided_on_an_undamped_craft_is_reported_as_a_neutral_nutation_not_a_failure():
    # an undamped craft (a user's soft-mast spinner): the exact nutation is neutral on both sides of
    # the limit, so exudyn's fit is undecided by construction; the summary says so and that the
    # frequency was checked, instead of "0 of 2 runs (2 undecided or failed)". A damped run that
    # is undecided stays "undecided or failed"
    from types import SimpleNamespace

    from spinstab.comparisons.summary import conclusion, multibody_summary, summary_rows

    entries = (_multibody_entries("", 0.0, True) + _multibody_entries("spin_rate=2.53814", 0.0, False)
               + _multibody_entries("spin_rate=3.1", -2e-4, True))
    mb = multibody_summary(SimpleNamespace(entries=entries))
    assert [m["neutral"] for m in mb] == [True, True, False]
    s = dict(stable=True, margin=66.5, rigid_margin=None, give_back=None, critical=[], false_stability=[],
             scanned=[], multibody=mb, failed_points=0, errors=[])
    text = conclusion(s)
    assert ("exudyn agrees in 0 of 3 runs (2 undecided where the exact nutation is neutral (no damping: no record "
            "length decides decay or growth), frequency passes in 2 of them; 1 undecided or failed)") in text
    rows = dict(summary_rows(dict(s, conclusion=text, scanned=[], false_stability=[])))
    assert "the exact nutation is neutral here" in rows["exudyn @ nominal"]
    assert "neutral" not in rows["exudyn @ spin rate W = 3.1 rad/s"]
