"""Validation of system descriptions: every bad input gives one clear error."""

import math

import pytest

from spinstab import Body, ConfigError, Rod, System, load_system, system_from_dict, system_to_toml
from spinstab.cli import main

GOOD = """
name = "test"
spin_rate = 1.2
[body]
mass = 300.0
inertia = [250.0, 250.0, 200.0]
[[rotors]]
momentum = 60.0
[[rods]]
kind = "radial"
length = 6.0
mass_per_length = 0.3
bending_stiffness = 40.0
root = 0.8
[[rods]]
kind = "radial"
length = 6.0
mass_per_length = 0.3
bending_stiffness = 40.0
root = 0.8
azimuth_deg = 180.0
[[rods]]
kind = "axial"
length = 2.0
mass_per_length = 0.5
bending_stiffness = 100.0
root = 0.5
direction = "+3"
[[rods]]
kind = "axial"
length = 2.0
mass_per_length = 0.5
bending_stiffness = 100.0
root = -0.5
direction = "-3"
"""


def test_good_file_loads(write_toml):
    system = load_system(write_toml(GOOD))
    assert system.name == "test"
    assert len(system.rods) == 4 and system.rotor_momentum == 60.0
    assert system.translation == "free"
    assert system.rods[1].azimuth_deg == 180.0 and system.rods[3].direction == "-3"


def test_round_trip_through_toml(write_toml):
    system = load_system(write_toml(GOOD))
    again = load_system(write_toml(system_to_toml(system), "again.toml"))
    assert again == system


def _error(write_toml, text):
    path = write_toml(text)
    with pytest.raises(ConfigError) as info:
        load_system(path)
    assert str(path) in str(info.value)
    return info.value


@pytest.mark.parametrize("old,new,key,words", [
    # missing keys
    ('spin_rate = 1.2\n', '', "spin_rate", "missing"),
    ('length = 6.0\n', '', "rods[0].length", "missing"),
    # unknown keys, with the nearest valid one suggested
    ('spin_rate = 1.2\n', 'spin_rate = 1.2\nspin_rat = 1.0\n', "spin_rat", "did you mean 'spin_rate'"),
    ('bending_stiffness = 40.0\nroot = 0.8\n[[rods]]',
     'bending_stifness = 40.0\nroot = 0.8\n[[rods]]', "rods[0].bending_stifness", "did you mean 'bending_stiffness'"),
    ('mass = 300.0', 'mas = 300.0', "body.mas", "did you mean 'mass'"),
    # wrong types
    ('spin_rate = 1.2', 'spin_rate = "fast"', "spin_rate", "must be a number"),
    ('spin_rate = 1.2', 'spin_rate = true', "spin_rate", "must be a number"),
    ('inertia = [250.0, 250.0, 200.0]', 'inertia = [250.0, 250.0]', "body.inertia", "3 numbers"),
    ('momentum = 60.0', 'momentum = "x"', "rotors[0].momentum", "must be a number"),
    # non-positive / non-finite values
    ('spin_rate = 1.2', 'spin_rate = 0.0', "spin_rate", "> 0"),
    ('spin_rate = 1.2', 'spin_rate = nan', "spin_rate", "finite"),
    ('spin_rate = 1.2', 'spin_rate = inf', "spin_rate", "finite"),
    ('mass = 300.0', 'mass = -3.0', "body.mass", "> 0"),
    ('length = 6.0\nmass_per_length = 0.3\nbending_stiffness = 40.0\nroot = 0.8\nazimuth_deg = 180.0',
     'length = 6.0\nmass_per_length = 0.3\nbending_stiffness = -40.0\nroot = 0.8\nazimuth_deg = 180.0',
     "rods[1].bending_stiffness", "> 0"),
    ('length = 2.0\nmass_per_length = 0.5\nbending_stiffness = 100.0\nroot = 0.5',
     'length = 2.0\nmass_per_length = 0.0\nbending_stiffness = 100.0\nroot = 0.5',
     "rods[2].mass_per_length", "> 0"),
    ('root = 0.8\n[[rods]]', 'root = 0.8\ntip_mass = -1.0\n[[rods]]', "rods[0].tip_mass", ">= 0"),
    ('root = 0.8\n[[rods]]', 'root = 0.8\ndamping = nan\n[[rods]]', "rods[0].damping", "finite"),
    ('root = 0.8\n[[rods]]', 'root = -0.8\n[[rods]]', "rods[0].root", ">= 0"),
    # unknown choices
    ('kind = "radial"', 'kind = "diagonal"', "rods[0].kind", "one of"),
    ('direction = "+3"', 'direction = "up"', "rods[2].direction", "one of"),
    ('spin_rate = 1.2', 'spin_rate = 1.2\ntranslation = "clamped"', "translation", "one of"),
    # keys that belong to the other kind of rod
    ('direction = "+3"', 'direction = "+3"\nazimuth_deg = 10.0', "rods[2].azimuth_deg", "only to radial"),
    ('root = 0.8\n[[rods]]', 'root = 0.8\ndirection = "+3"\n[[rods]]', "rods[0].direction", "only to axial"),
    # a body no rigid body can be
    ('inertia = [250.0, 250.0, 200.0]', 'inertia = [100.0, 100.0, 250.0]', "body.inertia", "triangle"),
])
def test_bad_input_names_file_key_and_reason(write_toml, old, new, key, words):
    assert old in GOOD
    err = _error(write_toml, GOOD.replace(old, new, 1))
    assert err.key == key, str(err)
    assert words in err.reason, str(err)


def test_spin_axis_not_principal_is_an_input_error(write_toml):
    # one radial rod raised above the equatorial plane: I13 != 0
    text = GOOD.replace('root = 0.8\n[[rods]]', 'root = 0.8\nheight = 0.5\n[[rods]]', 1)
    err = _error(write_toml, text)
    assert "principal axis" in err.reason and "I13" in err.reason


def test_radial_rod_off_the_spin_axis_is_an_input_error(write_toml):
    # two rods at 0 and 90 degrees: the composite centre of mass moves off both rod lines
    text = GOOD.replace('azimuth_deg = 180.0', 'azimuth_deg = 90.0')
    err = _error(write_toml, text)
    assert err.key.startswith("rods[") and "composite spin axis" in err.reason


def test_not_toml(write_toml):
    err = _error(write_toml, "spin_rate = = 3\n[body")
    assert "not valid TOML" in err.reason


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_system(tmp_path / "nope.toml")


def test_cli_exit_status_2_and_one_line_without_traceback(write_toml, capsys):
    path = write_toml(GOOD.replace("spin_rate = 1.2", "spin_rate = -1.0"))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err and "spin_rate" in err and "> 0" in err


def test_python_construction_validates():
    with pytest.raises(ConfigError, match="length"):
        Rod(kind="radial", length=0.0, mass_per_length=1.0, bending_stiffness=1.0)
    with pytest.raises(ConfigError, match="spin_rate"):
        System(spin_rate=math.inf, body=Body(1.0, (1.0, 1.0, 1.0)))
    with pytest.raises(ConfigError, match="rods\\[0\\]"):
        System(spin_rate=1.0, body=Body(1.0, (1.0, 1.0, 1.0)), rods=("not a rod",))


def test_dict_construction_without_file():
    data = {"spin_rate": 1.0, "body": {"mass": 10.0, "inertia": [1.0, 1.0, 1.5]}}
    assert system_from_dict(data).body.mass == 10.0
    with pytest.raises(ConfigError) as info:
        system_from_dict({"spin_rate": 1.0})
    assert info.value.key == "body"
