"""The harness and its gates: tolerances that can fail, false stability, free vs fixed translation."""

import json

import numpy as np
import pytest

from spinstab import set_parameter
from spinstab.comparisons import (ComparisonResult, assert_methods_agree, check_methods, compare, get_case)
from spinstab.errors import ConfigError


@pytest.fixture(scope="module")
def false_stability():
    return compare(get_case("false_stability_radial_booms"), methods=("impedance", "modal"), modes=(1, 2, 4, 8))


def test_false_stability_of_one_and_two_cantilever_modes_is_flagged(false_stability):
    """examples/false_stability_radial_booms.toml: exact limit 0.792 rad/s; N = 1 finds no limit up
    to 3 rad/s, N = 2 puts it at 1.469 rad/s, so at W = 1.2 both call the craft stable."""
    r = false_stability
    bad = [(e.modes, e.basis) for e in r.select("stable", methods=("modal",)) if e.verdict == "FAIL"]
    assert bad == [(1, "cantilever"), (2, "cantilever")]
    assert all("false stability" in e.note for e in r.select("stable", methods=("modal",)) if e.verdict == "FAIL")
    (crit,) = [e.value for e in r.select("critical", methods=("impedance",))]
    assert crit == pytest.approx(0.79199, abs=1e-5)
    n2 = [e for e in r.select("critical", methods=("modal",)) if e.modes == 2 and e.basis == "cantilever"]
    assert n2[0].value == pytest.approx(1.4689, abs=1e-3)
    n1 = [e for e in r.select("critical", methods=("modal",)) if e.modes == 1 and e.basis == "cantilever"]
    assert n1[0].value is None and n1[0].verdict == "FAIL"


def test_modal_tolerance_from_its_own_convergence_bounds_the_true_error(false_stability):
    """3 |q_N - q_2N| (never using the exact value) must cover |q_N - exact| for N >= 2 here."""
    checked = [e for e in false_stability.entries if e.method == "modal" and e.tolerance is not None
               and e.modes >= 2 and e.quantity in ("margin", "critical", "nutation")]
    assert len(checked) >= 20
    assert all(e.verdict == "converged" for e in checked), [(e.label, e.component) for e in checked
                                                            if e.verdict != "converged"]
    # and the estimate is informative: within a factor 10 of the true error where the error is resolved
    ratios = [e.tolerance / e.error for e in checked if e.error > 1e-8]
    assert max(ratios) < 10 and min(ratios) > 1


def test_assert_methods_agree_fails_with_the_table_on_false_stability():
    case = get_case("false_stability_radial_booms")
    with pytest.raises(AssertionError) as info:
        assert_methods_agree(case, quantity="stable", methods=("impedance", "modal"), modes=(1,))
    msg = str(info.value)
    assert "modal N=1 cantilever" in msg and "FAIL" in msg and "verdict" in msg.splitlines()[2]


def test_assert_methods_agree_passes_for_converged_rotating_modes():
    """The rotating basis converges fast (measured: nutation error 5.9e-6 at N = 8)."""
    case = get_case("false_stability_radial_booms")
    assert_methods_agree(case, quantity="nutation", methods=("impedance", "modal"), modes=(8,),
                         bases=("rotating",), rtol=2e-5)
    with pytest.raises(AssertionError, match="held to rtol=1e-07"):
        assert_methods_agree(case, quantity="nutation", methods=("impedance", "modal"), modes=(8,),
                             bases=("rotating",), rtol=1e-7)


def test_fixed_translation_is_less_stable_than_free_kulla():
    """Kulla: suppressing the translation makes the system less stable (one axial boom couples them)."""
    crit = {}
    for tr in ("free", "fixed"):
        r = compare(get_case(f"nonsymmetric_axial_{tr}"), methods=("impedance", "modal"), modes=(4,),
                    bases=("cantilever",), quantities=["critical", "margin"])
        (e,) = r.select("critical", methods=("impedance",))
        crit[tr] = e.value
        (m,) = [x for x in r.select("critical", methods=("modal",))]
        assert m.verdict == "converged"
    assert crit["fixed"] < crit["free"]
    assert (crit["free"] - crit["fixed"]) / crit["free"] == pytest.approx(2.23e-3, rel=0.01)


def test_result_round_trips_through_json(tmp_path, false_stability):
    path = tmp_path / "r.json"
    false_stability.save(path)
    back = ComparisonResult.load(path)
    assert back.table() == false_stability.table()
    assert json.loads(false_stability.to_json())["counts"] == false_stability.counts()
    fig = back.plot()
    assert len(fig.axes) == 1


def test_errors_of_a_method_are_reported_not_hidden(monkeypatch):
    import spinstab.impedance as imp

    def broken(system, max_frequency=None):
        raise RuntimeError("root finder exploded")

    monkeypatch.setattr(imp, "natural_frequencies", broken)
    r = compare(get_case("model2_eq34"), methods=("impedance",), quantities=["nutation", "margin"])
    (e,) = [e for e in r.entries if e.quantity == "nutation"]
    assert e.verdict == "error" and "exploded" in e.note
    assert not r.passed


def test_bad_arguments_are_refused():
    case = get_case("model2_eq34")
    with pytest.raises(ConfigError, match="methods"):
        compare(case, methods=("impedance", "fem"))
    with pytest.raises(ConfigError, match="quantities"):
        compare(case, quantities=["nutaton"])
    with pytest.raises(ConfigError, match="modes"):
        compare(case, modes=(0,))


def test_modal_nutation_mismatch_names_the_matching_root():
    """Model 2 past its limit: both models have a root at 0.5956 and at 0.0836 rad/s, but the exact
    model calls 0.5956 the nutation (largest hub participation), the modal one 0.0836 (continued
    from the rigid body). The harness fails the entry and says so (reported to the impedance owner)."""
    r = compare(get_case("model2_eq34"), methods=("impedance", "modal"), modes=(4,), bases=("cantilever",),
                quantities=["nutation"])
    (e,) = [e for e in r.select("nutation", methods=("modal",), component="frequency")]
    if e.verdict == "converged":
        return  # the two models agree on the labelling again
    assert "call different roots the nutation" in e.note
    near = float(e.note.split("= ")[1].split(" ")[0])
    assert near == pytest.approx(abs(e.reference), rel=1e-5)  # the 4-mode rod root (measured 9e-7)


def test_multibody_tolerance_model():
    """3 sigma of the fit plus (omega_i h)^2/12 phase error and omega_i (omega_i h)^3 damping."""
    from spinstab.comparisons.harness import multibody_tolerances

    class Fit:
        frequency_uncertainty = 1e-5
        growth_rate_uncertainty = 2e-6

    tf, tg, ef, eg = multibody_tolerances(0.5, 0.0, 2.0, 0.01, Fit())
    wi = 2.5
    assert ef == pytest.approx(wi * (wi * 0.01) ** 2 / 12 + 1e-5 * 0.5)
    assert tf == pytest.approx(3e-5 + ef) and tg == pytest.approx(6e-6 + wi * (wi * 0.01) ** 3)


def test_critical_entries_name_their_path_and_number_as_fields(false_stability, tmp_path):
    """Each critical entry carries the case's path and the 1-based number of the exact limit it is
    matched to; the unit follows from the path (spin_rate: rad/s), and the fields survive JSON."""
    path = get_case("false_stability_radial_booms").settings["critical"]["path"]
    crit = false_stability.select("critical")
    assert crit and all(e.path == path and e.index == 1 and e.unit == "rad/s" for e in crit)
    assert {e.component for e in crit} == {f"{path} #1"}
    false_stability.save(tmp_path / "r.json")
    back = ComparisonResult.load(tmp_path / "r.json").select("critical")
    assert [(e.path, e.index) for e in back] == [(e.path, e.index) for e in crit]


def test_decoupled_entries_name_rod_plane_and_order_of_the_exact_frequency():
    """The (rod, plane, order) fields of each exact decoupled entry pick that frequency out of the
    exact model's own decoupled list (sorted ascending, 1-based order)."""
    from spinstab.comparisons.methods import ImpedanceMethod

    case = get_case("axial_booms")
    r = compare(case, methods=("impedance",), quantities=("decoupled",))
    entries = r.select("decoupled")
    assert entries
    exact = {(d.rod, d.plane): sorted(d.frequencies) for d in ImpedanceMethod().decoupled(case.system)}
    for e in entries:
        assert e.value == exact[(e.rod, e.plane)][e.order - 1]
        assert e.component == f"rod{e.rod} {e.plane} {e.order}"


def test_entries_are_built_by_keyword_and_old_files_still_load():
    """Entry takes keywords only (no 11 positional arguments to misorder); an entry saved before the
    structured fields existed (no path/index/rod/plane/order, requirement, accuracy) loads with None."""
    from spinstab.comparisons.harness import Entry

    with pytest.raises(TypeError):
        Entry("margin", "min eig", "impedance", "impedance", 1.0, 1.0, "exact model", None, None, "", "reference")
    old = {"quantity": "critical", "component": "spin_rate #1", "method": "impedance", "label": "impedance",
           "value": 0.79, "reference": 0.79, "reference_source": "exact model", "error": None, "tolerance": None,
           "tolerance_basis": "", "verdict": "reference", "note": "", "unit": "rad/s", "modes": None,
           "basis": None, "at": ""}
    r = ComparisonResult.from_dict({"name": "n", "title": "t", "system": {}, "settings": {}, "entries": [old]})
    (e,) = r.entries
    assert (e.component, e.value, e.path, e.index, e.accuracy) == ("spin_rate #1", 0.79, None, None, None)


def test_results_live_in_their_own_fields_not_in_the_settings(false_stability, tmp_path):
    """settings keep what was asked for; the methods run and the modal boundaries per N are result
    fields (the modal N=2 cantilever limit 1.469 rad/s is among its boundaries), and survive JSON; a
    file written when they sat in the settings loads into the fields."""
    r = false_stability
    assert "methods_run" not in r.settings and "modal_critical" not in r.settings
    assert r.settings["modes"] == [1, 2, 4, 8]
    assert r.methods_run == ["impedance", "modal"]
    (n2,) = [e.value for e in r.select("critical", methods=("modal",)) if e.modes == 2 and e.basis == "cantilever"]
    assert n2 in r.modal_critical["cantilever 2"] and r.modal_critical["cantilever 1"] == []
    assert set(r.modal_critical) == {f"{b} {n}" for b in ("cantilever", "rotating") for n in (1, 2, 4, 8, 16)}
    r.save(tmp_path / "r.json")
    back = ComparisonResult.load(tmp_path / "r.json")
    assert (back.methods_run, back.modal_critical, back.settings) == (r.methods_run, r.modal_critical, r.settings)
    old = json.loads(r.to_json())
    old["settings"].update(methods_run=old.pop("methods_run"), modal_critical=old.pop("modal_critical"))
    back = ComparisonResult.from_dict(old)
    assert (back.methods_run, back.modal_critical, back.settings) == (r.methods_run, r.modal_critical, r.settings)


def test_a_users_model_is_listed_among_the_methods_run():
    from spinstab.comparisons.methods import Method

    case = get_case("model1_eq30")
    ex = compare(case, methods=("impedance",), quantities=("nutation",))
    f = ex.select("nutation", component="frequency")[0].value
    mine = Method.from_function("my model", lambda system: {"nutation": {"frequency": f}})
    r = compare(case, methods=("impedance",), quantities=("nutation",), against=(mine,))
    assert r.methods_run == ["impedance", "my model"] and "methods_run" not in r.settings
