"""Gate your own model: the Method protocol, the four ways in, gated both ways, and the CLI."""

import json

import numpy as np
import pytest

from spinstab.cli import main
from spinstab.comparisons import Method, assert_matches_exact, assert_methods_agree, compare, get_case
from spinstab.comparisons.harness import mobility_error
from spinstab.comparisons.methods import ImpedanceMethod, ModalMethod
from spinstab.errors import ConfigError
from spinstab.modal import ModalModel
from spinstab.results import Nutation


@pytest.fixture(scope="module")
def case():
    # dual spin: fast-converging modal model (4 cantilever modes: nutation error 1e-9), exact nutation 0.11904 rad/s
    return get_case("dual_spin")


@pytest.fixture(scope="module")
def exact(case):
    m = ImpedanceMethod()
    return {"nutation": m.nutation(case.system), "stability": m.stability(case.system)}


def test_builtin_methods_through_the_protocol_give_the_native_numbers(case):
    """Bit for bit: the harness's entries (through ImpedanceMethod / ModalMethod) equal what the
    models' own APIs return (impedance.stability / natural_frequencies, ModalModel)."""
    from spinstab import impedance

    r = compare(case, methods=("impedance", "modal"), modes=(4,), bases=("cantilever",),
                quantities=["margin", "nutation", "decoupled"])
    model = ModalModel(case.system, 4, "cantilever")
    nut = model.nutation(compare_plain=False)
    (f,) = [e for e in r.select("nutation", methods=("modal",), component="frequency") if e.modes == 4]
    (g,) = [e for e in r.select("margin", methods=("modal",), component="min eig") if e.modes == 4]
    assert f.value == nut.signed_frequency and g.value == model.stability().margin
    ex = impedance.natural_frequencies(case.system).nutation
    sign = {"prograde": 1.0, "retrograde": -1.0}.get(ex.direction, 0.0)
    (fe,) = r.select("nutation", methods=("impedance",), component="frequency")
    (me,) = r.select("margin", methods=("impedance",), component="min eig")
    assert fe.value == sign * ex.frequency and me.value == impedance.stability(case.system).margin
    dec = {f"rod{d['rod']} {d['plane']} {k + 1}": f for d in impedance.decoupled_frequencies(case.system)
           for k, f in enumerate(sorted(d["frequencies"])[:3])}
    for e in r.select("decoupled", methods=("impedance",)):
        assert e.value == dec[e.component]


def test_modal_self_consistency_is_converged_and_accuracy_is_its_own_verdict():
    """The issue's example: 1 cantilever mode on the false-stability craft passes its own
    convergence check at most, but is 10 x off the exact margin: INACCURATE at 1e-3."""
    r = compare(get_case("false_stability_radial_booms"), methods=("impedance", "modal"), modes=(1, 8),
                bases=("cantilever",), quantities=["margin"])
    verdicts = {e.verdict for e in r.select("margin", methods=("modal",))}
    assert "pass" not in verdicts and verdicts <= {"converged", "FAIL", "n/a"}
    (n1,) = [e for e in r.select("margin", methods=("modal",), component="min eig") if e.modes == 1]
    assert n1.error > 1e-3 and n1.accuracy == "INACCURATE" and n1.requirement == 1e-3
    assert all(e.unit == "kg m^2" for e in r.select("margin"))
    d = r.to_dict()["entries"][0]
    assert {"quantity", "component", "method", "label", "value", "reference", "error", "tolerance", "verdict",
            "unit", "accuracy"} <= set(d)


# ------------------------------------------------------------------------------- from_function
def test_function_returning_a_dict_right_passes_wrong_fails_with_the_table(case, exact):
    f0 = exact["nutation"].signed_frequency
    right = Method.from_function("mine", lambda s: {"nutation": {"frequency": f0 * (1 + 1e-5)}})
    r = assert_matches_exact(case.system, right, quantity="nutation", rtol=1e-4)
    (e,) = r.select("nutation", methods=("mine",))
    assert e.accuracy == "accurate" and e.error == pytest.approx(1e-5, rel=1e-6)
    wrong = Method.from_function("mine", lambda s: {"nutation": {"frequency": f0 * 1.01}})
    with pytest.raises(AssertionError) as info:
        assert_matches_exact(case.system, wrong, quantity="nutation", rtol=1e-3)
    msg = str(info.value)
    assert "held to rtol=0.001" in msg and "INACCURATE" in msg and "accuracy" in msg and "mine" in msg


def test_function_returning_typed_results(case, exact):
    n = exact["nutation"]
    f = Method.from_function("typed", lambda s: [Nutation(n.signed_frequency, n.growth_rate)])
    assert_matches_exact(case.system, f, quantity="nutation", rtol=1e-12)


def test_function_with_an_unknown_component_is_a_config_error(case):
    f = Method.from_function("typo", lambda s: {"margin": {"min_eig": 1.0}})
    with pytest.raises(ConfigError, match="min_eig.*unknown component"):
        compare(case.system, methods=("impedance",), against=[f], quantities=["margin"])


# ------------------------------------------------------------------------------- from_state_space
def test_state_space_of_the_modal_model_matches_the_modal_answers(case):
    """Derived from the LTI alone: margin (frequency response at s -> 0) and nutation (poles)
    equal the modal model's own static condensation and refined root."""
    model = ModalModel(case.system, 4, "cantilever")
    m = Method.from_state_space("ss", model.state_space())
    st, nut = m.stability(case.system), m.nutation(case.system)
    assert st.margin == pytest.approx(model.stability().margin, rel=1e-8)
    ref = model.nutation()
    assert nut.signed_frequency == pytest.approx(ref.signed_frequency, rel=1e-9)


def test_state_space_gate_right_passes_wrong_fails(case):
    right = Method.from_state_space("FE 8", lambda s: ModalModel(s, 8, "rotating").state_space())
    assert_matches_exact(case.system, right, quantity=("nutation", "margin", "mobility"), rtol=1e-4)
    wrong = Method.from_state_space("FE 1", lambda s: ModalModel(s, 1, "cantilever").state_space())
    with pytest.raises(AssertionError, match="FE 1.*INACCURATE"):
        assert_matches_exact(get_case("false_stability_radial_booms").system, wrong, quantity="margin")


def test_state_space_nutation_past_the_limit_is_the_growing_root_of_the_exact_rule():
    # SciSpin-1 damped at 2 rad/s (issue 11): the largest transverse residue alone had picked the
    # decaying 1.17 rad/s rod mode; the exact model's rule picks the growing retrograde nutation
    from conftest import scispin
    from spinstab.impedance import natural_frequencies

    system = scispin(2.0, damping=0.05)
    exact = natural_frequencies(system).nutation
    nut = Method.from_state_space("FE 8", ModalModel(system, 8, "rotating").state_space()).nutation(system)
    assert exact.direction == "retrograde" and exact.growth_rate > 0
    assert nut.signed_frequency < 0 and nut.growth_rate > 0
    assert abs(nut.signed_frequency) == pytest.approx(exact.frequency, rel=1e-3)
    assert nut.growth_rate == pytest.approx(exact.growth_rate, rel=1e-2)


def test_mobility_error_of_the_n_mode_state_space_falls_with_n():
    system = get_case("prolate_radial_booms").system
    errs = [mobility_error(Method.from_state_space(f"N{N}", ModalModel(system, N, "cantilever").state_space()),
                           system) for N in (1, 2, 4, 8)]
    assert all(b < a for a, b in zip(errs, errs[1:])), errs
    assert errs[-1] < 1e-2 * errs[0]


def test_state_space_with_the_wrong_channels_is_refused(case):
    import control

    lti = control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)), inputs=["u1", "u2"], outputs=["y1", "y2"])
    with pytest.raises(ConfigError, match="inputs must be M1, M2, M3, K1, K2, K3"):
        compare(case.system, methods=("impedance",), against=[Method.from_state_space("bad", lti)],
                quantities=["nutation"])


# ------------------------------------------------------------------------------- from_time_history
def _record(system, s, T=400.0, dt=0.05, noise=0.0, seed=0):
    """z = Omega1 + i Omega2 = a e^{s t} (prograde for Im s > 0), with optional white noise."""
    t = np.arange(0.0, T, dt)
    z = 0.01 * np.exp(s * t)
    rng = np.random.default_rng(seed)
    z = z + noise * (rng.standard_normal(t.shape) + 1j * rng.standard_normal(t.shape))
    return t, np.column_stack([z.real, z.imag, np.zeros_like(t)])


def test_time_history_csv_right_passes_wrong_fails(case, exact, tmp_path):
    n = exact["nutation"]
    s = complex(-2e-4, n.signed_frequency)
    t, y = _record(case.system, s, noise=1e-6)
    good = tmp_path / "mysim.csv"
    np.savetxt(good, np.column_stack([t, y]), delimiter=",", header="t,Omega1,Omega2,Omega3", comments="")
    r = assert_matches_exact(case.system, Method.from_time_history(good), quantity="nutation", rtol=1e-3,
                             component="frequency")
    (e,) = r.select("nutation", methods=("mysim",), component="frequency")
    assert e.verdict == "pass" and "uncertainty" in e.tolerance_basis
    bad = tmp_path / "bad.npz"
    t, y = _record(case.system, complex(-2e-4, 1.02 * n.signed_frequency), noise=1e-6)
    np.savez(bad, t=t, Omega1=y[:, 0], Omega2=y[:, 1])
    with pytest.raises(AssertionError, match="bad.*FAIL"):
        assert_matches_exact(case.system, Method.from_time_history(bad), quantity="nutation", rtol=1e-1)


def test_time_history_with_missing_columns_names_file_and_column(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("time,w1,w2\n0,0,0\n")
    with pytest.raises(ConfigError, match=r"x.csv.*t,Omega1,Omega2"):
        Method.from_time_history(p)


# ------------------------------------------------------------------------------- from_values
def test_values_file_toml_and_json(case, exact, tmp_path):
    f0, m0 = exact["nutation"].signed_frequency, exact["stability"].margin
    toml = tmp_path / "fe.toml"
    toml.write_text(f'name = "my FE model"\n[[values]]\nquantity = "nutation"\ncomponent = "frequency"\n'
                    f'value = {f0 * (1 + 2e-6)!r}\nuncertainty = {abs(f0) * 1e-6!r}\n'
                    f'[[values]]\nquantity = "margin"\ncomponent = "min eig"\nvalue = {m0 * 1.1!r}\n')
    r = compare(case.system, methods=("impedance",), against=[Method.from_values(toml)],
                quantities=["nutation", "margin"])
    by = {e.quantity: e for e in r.select(methods=("my FE model",))}
    assert by["nutation"].verdict == "pass" and by["nutation"].accuracy == "accurate"
    assert by["margin"].verdict == "INACCURATE" and by["margin"].label == "my FE model"
    js = tmp_path / "other.json"
    js.write_text(json.dumps({"values": [{"quantity": "stable", "component": "", "value": True}]}))
    r = assert_matches_exact(case.system, js, quantity="stable")
    assert r.select("stable", methods=("other",))[0].verdict == "pass"


@pytest.mark.parametrize("text, match", [
    ('[[values]]\nquantity = "nutaton"\nvalue = 1.0\n', "unknown quantity 'nutaton'"),
    ('[[values]]\nquantity = "nutation"\ncomponent = "frequency"\n', "value: .*missing"),
    ('[[values]]\nquantity = "margin"\ncomponent = "min eig"\nvalue = "big"\n', "must be a number"),
    ('[[values]]\nquantity = "margin"\nvalue = 1.0\nunit = "kg"\n', "unit: .*unknown key"),
    ('name = "x"\n', "non-empty list of values"),
])
def test_bad_values_file_names_file_key_and_reason(tmp_path, text, match):
    p = tmp_path / "v.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match) as info:
        Method.from_values(p)
    assert "v.toml" in str(info.value)


def test_user_method_in_assert_methods_agree(case, exact):
    f0 = exact["nutation"].signed_frequency
    mine = Method.from_function("mine", lambda s: {"nutation": {"frequency": f0 * 1.01}})
    with pytest.raises(AssertionError, match="held to rtol=0.001"):
        assert_methods_agree(case, quantity="nutation", methods=("impedance", mine), rtol=1e-3)


# ------------------------------------------------------------------------------- CLI
def test_compare_against_cli_exit_status_and_json(case, exact, tmp_path, capsys):
    cfg = tmp_path / "craft.toml"
    # the case file is itself a valid case (its [compare] table included)
    import shutil

    from spinstab.comparisons.cases import catalogue_paths

    (src,) = [p for p in catalogue_paths() if p.stem == "dual_spin"]
    shutil.copy(src, cfg)
    f0 = exact["nutation"].signed_frequency
    good = tmp_path / "good.json"
    good.write_text(json.dumps({"name": "FE", "values": [
        {"quantity": "nutation", "component": "frequency", "value": f0 * (1 + 1e-6)}]}))
    args = ["compare", str(cfg), "--methods", "impedance", "--quantities", "nutation"]
    assert main(args + ["--against", str(good), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    (e,) = [e for e in d["entries"] if e["method"] == "FE"]
    assert e["accuracy"] == "accurate" and e["label"] == "FE" and e["unit"] == "rad/s"
    assert main(args + ["--against", str(good), "--rtol", "1e-7"]) == 1
    assert "INACCURATE" in capsys.readouterr().out
    assert main(args + ["--against", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    # --name names a file without a name of its own
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps({"values": [{"quantity": "nutation", "component": "frequency", "value": f0}]}))
    assert main(args + ["--against", str(plain), "--name", "their model"]) == 0
    assert "their model" in capsys.readouterr().out


# ------------------------------------------------------------------------------- a Method subclass
class _MyModel(Method):
    """A user's model answering the protocol's questions itself (here: 8 rotating modes underneath)."""

    name = "my solver"

    def __init__(self, modes):
        super().__init__()
        self.inner = ModalMethod(modes, "rotating")

    @property
    def label(self):
        return f"{self.name} ({self.inner.label})"

    def critical(self, system, path, lo, hi, points=41):
        return self.inner.critical(system, path, lo, hi, points=points)

    def stability(self, system):
        return self.inner.stability(system)


def test_method_subclass_answers_critical_and_stability():
    """False-stability craft (exact limit 0.79199 rad/s): 8 rotating modes find it within 1e-4, the
    cantilever N = 1 model's 'no limit in range' is a FAIL."""
    case = get_case("false_stability_radial_booms")
    r = assert_matches_exact(case, _MyModel(8), quantity=("critical", "stable"), rtol=1e-4)
    (e,) = r.select("critical", methods=("my solver",))
    assert e.label == "my solver (modal N=8 rotating)" and e.unit == "rad/s" and e.accuracy == "accurate"

    class _Bad(_MyModel):
        name = "bad solver"

        def __init__(self):
            Method.__init__(self)
            self.inner = ModalMethod(1, "cantilever")

    with pytest.raises(AssertionError, match="bad solver.*FAIL"):
        assert_matches_exact(case, _Bad(), quantity="critical", rtol=1e-3)


def test_a_failing_user_function_is_an_error_entry_not_a_traceback(case):
    def broken(system):
        raise RuntimeError("solver diverged")

    r = compare(case.system, methods=("impedance", broken), quantities=["nutation"])
    (e,) = r.select(methods=("broken",))
    assert e.verdict == "error" and "solver diverged" in e.note and e.accuracy == "INACCURATE"
    assert not r.accurate(["broken"])
