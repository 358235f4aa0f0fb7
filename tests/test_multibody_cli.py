"""`spinstab simulate`: JSON contract, human output, plot, progress bar, errors."""

import io
import json

import pytest

from spinstab.cli import main
from spinstab.multibody.cli import ProgressBar

CRAFT = """
name = "stiff two-boom test craft"
spin_rate = 2.0

[body]
mass = 300.0
inertia = [200.0, 200.0, 260.0]

[[rods]]
kind = "radial"
length = 3.0
mass_per_length = 1.0
bending_stiffness = 2000.0
root = 0.8
azimuth_deg = 0.0
damping = 0.05

[[rods]]
kind = "radial"
length = 3.0
mass_per_length = 1.0
bending_stiffness = 2000.0
root = 0.8
azimuth_deg = 180.0
damping = 0.05
"""

ARGS = ["--duration", "12", "--elements", "2", "--step", "0.02"]


def test_simulate_json_contract(write_toml, capsys, tmp_path):
    path = write_toml(CRAFT)
    plot = tmp_path / "rates.png"
    assert main(["simulate", str(path), *ARGS, "--json", "--plot", str(plot)]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)  # one JSON object and nothing else on stdout
    assert captured.err == ""  # no progress bar with --json
    assert out["method"] == "multibody"
    assert set(out["nutation"]) >= {"frequency", "growth_rate", "frequency_uncertainty",
                                    "growth_rate_uncertainty", "direction"}
    assert out["stable"] in (True, False, None)
    assert out["elements"] == 2 and out["step"] == pytest.approx(0.02)
    assert out["duration"] == pytest.approx(12.0, abs=0.05)
    assert out["wall_time"] > 0
    # the two booms along axis 1 make the transverse inertias unequal: elliptic, prograde
    assert out["nutation"]["direction"] == "prograde"
    assert 0.3 < out["nutation"]["frequency"] < 1.0
    assert plot.stat().st_size > 5000


def test_simulate_human_output(write_toml, capsys):
    path = write_toml(CRAFT)
    assert main(["simulate", str(path), *ARGS]) == 0
    out = capsys.readouterr().out
    assert "nutation frequency" in out and "growth rate" in out and "verdict" in out


def test_progress_bar_draws_one_line():
    stream = io.StringIO()
    bar = ProgressBar("run", width=10, stream=stream)
    for f in (0.0, 0.5, 0.5, 1.0):
        bar(f)
    bar.close()
    text = stream.getvalue()
    assert text.count("\r") == 3  # repeated fractions are not redrawn
    assert "[#####.....]  50%" in text and "100%" in text and text.endswith("\n")


@pytest.mark.parametrize("flag, value, key", [("--step", "0", "--step"), ("--duration", "-3", "--duration"),
                                              ("--perturbation", "x", "--perturbation"),
                                              ("--elements", "0", "--elements")])
def test_simulate_bad_options_exit_2_naming_the_option(write_toml, capsys, flag, value, key):
    path = write_toml(CRAFT)
    assert main(["simulate", str(path), flag, value]) == 2
    assert key in capsys.readouterr().err


def test_simulate_numerical_trouble_exits_3(write_toml, capsys, monkeypatch):
    import spinstab.multibody.simulation as sim

    monkeypatch.setattr(sim, "NEWTON_TOLERANCE", 1e-30)
    monkeypatch.setattr(sim.simulate, "__kwdefaults__", {**sim.simulate.__kwdefaults__, "newton_tolerance": 1e-30})
    path = write_toml(CRAFT)
    assert main(["simulate", str(path), *ARGS]) == 3
    assert "Newton did not converge" in capsys.readouterr().err
