"""`spinstab simulate`: default record from the exact nutation, bounded steps, mesh warning,
an uncertainty that covers the error against the exact model, plot paths."""

import json
import math
import tomllib

import pytest

from spinstab import system_from_dict
from spinstab.cli import main
from spinstab.impedance import natural_frequencies
from spinstab.multibody.simulation import (DEFAULT_PERIODS, DEFAULT_WORK, default_elements, default_record,
                                           default_step, mesh_warning, rigid_nutation_frequency)

from conftest import scispin
from test_multibody_cli import ARGS, CRAFT


def test_default_record_is_periods_of_the_exact_nutation_not_the_rigid_one():
    """SciSpin-1's flexible nutation period (432 s) is three times the rigid body's (140 s)."""
    s = scispin()
    exact = natural_frequencies(s).nutation.frequency
    period = 2 * math.pi / exact
    assert period == pytest.approx(431.9, rel=1e-3)
    assert 2 * math.pi / abs(rigid_nutation_frequency(s)) < period / 3
    # four elements: 2e6 element-steps allow 3.5 of the 12 periods; the note says so
    duration, note = default_record(s, elements=4)
    assert duration == pytest.approx(DEFAULT_WORK / (4 * 5) * default_step(s), rel=1e-12)
    assert "capped" in note and "431.9 s exact-model" in note and "--duration" in note


def test_default_record_of_a_damped_craft_uses_its_exact_period_and_decay():
    s = system_from_dict(tomllib.loads(CRAFT))
    nut = natural_frequencies(s).nutation
    period = 2 * math.pi / nut.frequency
    duration, note = default_record(s)
    periods = min(DEFAULT_PERIODS, max(4, 2 / abs(nut.growth_rate) / period))
    assert duration == pytest.approx(periods * period, rel=1e-12)
    assert "exact-model" in note and "capped" not in note


def test_default_record_of_a_divergent_craft_is_a_few_e_foldings_of_its_real_root():
    """nonsymmetric_axial_fixed at W = 2.6 rad/s: the nutation pair is real (s = +0.0669 1/s)."""
    from spinstab.comparisons.cases import load_case
    from spinstab.multibody.simulation import DIVERGENT_EFOLDS
    from spinstab.paths import set_parameter

    s = set_parameter(load_case("comparisons/cases/nonsymmetric_axial_fixed.toml").system, "spin_rate", 2.6)
    nut = natural_frequencies(s).nutation
    assert nut.frequency == 0.0 and nut.growth_rate > 0
    duration, note = default_record(s)
    assert duration == pytest.approx(DIVERGENT_EFOLDS / nut.growth_rate, rel=1e-12)
    assert "divergent" in note


def test_mesh_warning_when_coarser_than_the_wire_booms_need():
    s = scispin()
    assert default_elements(s) == 32
    text = mesh_warning(s, 4)
    assert "rod 0" in text and "32" in text
    assert mesh_warning(s, 32) == ""
    assert mesh_warning(system_from_dict(tomllib.loads(CRAFT)), 2) == ""  # stiff booms: 2 suffice


def test_duration_beyond_the_step_bound_exits_2_before_simulating(write_toml, capsys):
    assert main(["simulate", str(write_toml(CRAFT)), "--duration", "1e9", "--step", "0.02"]) == 2
    err = capsys.readouterr().err
    assert "duration" in err and "steps" in err and "Traceback" not in err


@pytest.mark.parametrize("value", ["inf", "nan"])
def test_duration_not_finite_exits_2(write_toml, capsys, value):
    assert main(["simulate", str(write_toml(CRAFT)), "--duration", value]) == 2
    assert "--duration" in capsys.readouterr().err


def test_quoted_uncertainty_covers_the_error_against_the_exact_model(write_toml, capsys):
    """Stiff two-boom craft, 2 elements, h = 0.02 s, 12 s: the fit alone quotes 9e-8 rad/s where
    the result is 1.3e-5 off the exact model (time step and nutation amplitude); the companion
    runs' estimates cover it."""
    s = system_from_dict(tomllib.loads(CRAFT))
    exact = natural_frequencies(s).nutation
    assert main(["simulate", str(write_toml(CRAFT)), *ARGS, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    nut = out["nutation"]
    err_f = abs(nut["frequency"] - exact.frequency)
    assert nut["fit_frequency_uncertainty"] < err_f  # the fit alone does not cover it
    assert err_f <= nut["frequency_uncertainty"]
    assert abs(nut["growth_rate"] - exact.growth_rate) <= nut["growth_rate_uncertainty"]
    assert nut["frequency_uncertainty"] == pytest.approx(
        nut["fit_frequency_uncertainty"] + nut["discretisation_error"][0] + nut["amplitude_error"][0], rel=1e-12)
    assert out["companion"]["elements"] == 1


def test_no_companion_quotes_the_fit_only(write_toml, capsys):
    assert main(["simulate", str(write_toml(CRAFT)), *ARGS, "--no-companion"]) == 0
    out = capsys.readouterr().out
    assert "the fit's only" in out


def test_simulate_plot_into_a_missing_folder_is_created(write_toml, tmp_path, capsys):
    png = tmp_path / "new" / "rates.png"
    assert main(["simulate", str(write_toml(CRAFT)), *ARGS, "--no-companion", "--plot", str(png)]) == 0
    assert png.stat().st_size > 0


def test_simulate_plot_with_unsupported_format_exits_2_before_simulating(write_toml, tmp_path, capsys,
                                                                       monkeypatch):
    import spinstab.multibody as mb

    def boom(*a, **k):
        raise AssertionError("simulated before the plot path was checked")

    monkeypatch.setattr(mb, "simulate", boom)
    assert main(["simulate", str(write_toml(CRAFT)), "--plot", str(tmp_path / "r.xyz")]) == 2
    assert "r.xyz" in capsys.readouterr().err


@pytest.mark.slow
def test_scispin_with_wheel_four_elements_quoted_uncertainty_covers_the_exact_nutation(write_toml, capsys):
    """Issue 14: SciSpin-1 + 40 N m s wheel, 4 elements, 210 s printed 0.091802838 +/- 3.1e-06 rad/s
    against the exact 0.089228 (2.9 % off). The quoted uncertainty must cover the error (and the
    mesh warning must say 4 elements are too few). About 3 min."""
    from spinstab.config import system_to_toml
    from spinstab import Rotor
    import dataclasses

    s = dataclasses.replace(scispin(), rotors=(Rotor(40.0),))
    exact = natural_frequencies(s).nutation.frequency
    assert exact == pytest.approx(0.089228, rel=1e-4)
    assert main(["simulate", str(write_toml(system_to_toml(s))), "--elements", "4", "--duration", "210",
                 "--json"]) == 0
    captured = capsys.readouterr()
    nut = json.loads(captured.out)["nutation"]
    assert nut["frequency"] == pytest.approx(0.091802838, rel=1e-6)  # the run of the issue
    assert abs(nut["frequency"] - exact) <= nut["frequency_uncertainty"]
    assert "fewer than rod 0 needs" in captured.err
