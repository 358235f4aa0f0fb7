"""`spinstab check` and the packaging contract."""

import importlib.metadata
import json
import subprocess
import sys

import pytest

import spinstab
from spinstab.cli import main

from conftest import EXAMPLES


def test_check_json_documented_object(capsys):
    path = EXAMPLES / "prolate_radial_booms.toml"
    assert main(["check", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"mass", "center_of_mass", "inertia", "rods"}
    assert out["mass"] == pytest.approx(300.0 + 4 * 1.8)
    assert len(out["inertia"]) == 3 and len(out["center_of_mass"]) == 3
    assert set(out["rods"][0]) == {"epsilon", "rho", "tip_mass_ratio"}
    assert out["rods"][0]["epsilon"] == pytest.approx(40.0 / (1.2 ** 2 * 0.3 * 6.0 ** 4))


def test_check_every_example_json_lines(capsys):
    files = sorted(str(p) for p in EXAMPLES.glob("*.toml"))
    assert len(files) >= 4
    assert main(["check", *files, "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [json.loads(line)["config"] for line in lines] == files


def test_check_human_table(capsys):
    assert main(["check", str(EXAMPLES / "dual_spin.toml")]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "epsilon" in out and "rotor momentum 150" in out


def test_console_script_runs(tmp_path):
    # run outside the checkout, so that the installed package is the one imported
    res = subprocess.run([sys.executable, "-m", "spinstab", "check", str(EXAMPLES / "axial_booms.toml")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 0, res.stderr


def test_model_packages_install_under_spinstab_only():
    dist = importlib.metadata.distribution("spinstab")
    top = (dist.read_text("top_level.txt") or "spinstab").split()
    assert top == ["spinstab"]
    import spinstab.comparisons
    import spinstab.impedance
    import spinstab.modal
    import spinstab.multibody
    for mod, folder in ((spinstab.impedance, "impedance"), (spinstab.modal, "modal"),
                        (spinstab.multibody, "multibody"), (spinstab.comparisons, "comparisons")):
        assert mod.__file__.replace("\\", "/").endswith(f"/{folder}/__init__.py")
