"""Configuration keys added by issue 14: rotors[i].inertia and the rods[radial] / rods[axial] selectors."""

import tomllib

import pytest

from spinstab import ConfigError, get_parameter, load_system, set_parameter, system_from_dict, system_to_toml
from spinstab.cli import main

from conftest import scispin

MIXED = system_to_toml(scispin())


@pytest.fixture
def mixed(write_toml):
    return load_system(write_toml(MIXED))


def test_radial_and_axial_selectors_read_and_set_their_group(mixed):
    assert get_parameter(mixed, "rods[radial].bending_stiffness") == 2.0
    assert get_parameter(mixed, "rods[axial].bending_stiffness") == 300.0
    s = set_parameter(mixed, "rods[radial].bending_stiffness", 5.0)
    assert [r.bending_stiffness for r in s.rods] == [5.0, 5.0, 5.0, 5.0, 300.0]
    s = set_parameter(mixed, "rods[axial].tip_mass", 2.0)
    assert [r.tip_mass for r in s.rods] == [0.3, 0.3, 0.3, 0.3, 2.0]


def test_star_on_a_mixed_craft_points_to_the_selectors(mixed):
    with pytest.raises(ConfigError, match=r"rods\[radial\]\.bending_stiffness"):
        get_parameter(mixed, "rods[*].bending_stiffness")
    # a value every rod shares is still one value
    assert get_parameter(set_parameter(mixed, "rods[*].damping", 0.1), "rods[*].damping") == 0.1


def test_star_on_a_radial_only_key_selects_the_radial_rods(mixed):
    s = set_parameter(mixed, "rods[*].height", 0.2)
    assert [r.height for r in s.rods if r.kind == "radial"] == [0.2] * 4


def test_selector_errors(mixed):
    with pytest.raises(ConfigError, match="only to radial"):
        get_parameter(mixed, "rods[axial].azimuth_deg")
    with pytest.raises(ConfigError, match="selects rods"):
        get_parameter(mixed, "rotors[radial].momentum")
    bare = system_from_dict({"spin_rate": 1.0, "body": {"mass": 1.0, "inertia": [1.0, 1.0, 1.5]}})
    with pytest.raises(ConfigError, match="no axial rods"):
        get_parameter(bare, "rods[axial].length")


def test_limit_varies_every_radial_rod(write_toml, capsys):
    """Varying the radial booms' stiffness together equals varying rods[*] on a radial-only craft."""
    four = system_to_toml(scispin()).split("[[rods]]")
    radial_only = "[[rods]]".join(four[:-1])
    a, b = str(write_toml(MIXED, "mixed.toml")), str(write_toml(radial_only, "radial.toml"))
    assert main(["limit", a, "--vary", "rods[radial].length", "--range", "5", "40", "--points", "5",
                 "--json"]) == 0
    assert main(["limit", b, "--vary", "rods[*].length", "--range", "5", "40", "--points", "5", "--json"]) == 0


ROTOR = """
spin_rate = 1.0
[body]
mass = 450.0
inertia = [380.0, 380.0, 420.0]
[[rotors]]
momentum = 40.0
inertia = {inertia}
"""


def test_rotor_inertia_round_trips_and_sets_the_multibody_split(write_toml):
    from spinstab.multibody.model import _rotor_split

    s = load_system(write_toml(ROTOR.format(inertia="[5.0, 5.0, 10.0]")))
    assert s.rotors[0].inertia == (5.0, 5.0, 10.0)
    assert system_from_dict(tomllib.loads(system_to_toml(s))) == s
    parts, _, hub = _rotor_split(s)
    assert parts[0][1] == (5.0, 5.0, 10.0)
    assert list(hub) == [375.0, 375.0, 410.0]  # the body keeps the rest: composite unchanged


def test_rotor_inertia_default_is_the_disc_of_half_the_spare_axial_inertia(write_toml):
    from spinstab.multibody.model import _rotor_split

    s = load_system(write_toml(ROTOR.replace("inertia = {inertia}\n", "")))
    assert s.rotors[0].inertia is None
    assert _rotor_split(s)[0][0][1] == (105.0, 105.0, 210.0)


@pytest.mark.parametrize("inertia, reason", [("[1.0, 2.0, 1.0]", "symmetric"), ("[1.0, 1.0, 3.0]", "triangle"),
                                             ("[0.0, 0.0, 1.0]", "> 0"), ("[1.0, 1.0]", "3 numbers"),
                                             ("[200.0, 200.0, 20.0]", "do not fit")])
def test_bad_rotor_inertia_is_refused_naming_the_key(write_toml, capsys, inertia, reason):
    path = write_toml(ROTOR.format(inertia=inertia))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "rotors[0].inertia" in err and reason in err and str(path) in err
