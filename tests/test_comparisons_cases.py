"""The case catalogue: every case loads, the [compare] table is stripped and validated."""

import pytest

from spinstab import load_system
from spinstab.comparisons import catalogue, catalogue_paths, default_settings, get_case, load_case
from spinstab.errors import ConfigError

REQUIRED = {
    "rotating_cantilever",          # literature table
    "cable_boom_eq29a",             # Kulla's cable-boom criterion
    "model1_eq30", "model2_eq34",   # eq. 30-34, Fig. 4
    "prolate_radial_booms",         # prolate hub stabilised by flexible radial booms
    "axial_booms",                  # axial booms on the spin axis
    "dual_spin",                    # dual-spin craft
    "nonsymmetric_axial_free", "nonsymmetric_axial_fixed",   # free and fixed translation differ
    "false_stability_radial_booms",  # the modal model's false-stability example
}


def test_catalogue_covers_the_required_cases():
    names = {p.stem for p in catalogue_paths()}
    assert REQUIRED <= names


@pytest.mark.parametrize("path", catalogue_paths(), ids=lambda p: p.stem)
def test_every_case_loads_with_provenance(path):
    case = load_case(path)
    assert case.name == path.stem and case.system.name
    assert case.settings["provenance"], "every case states its provenance"
    text = path.read_text()
    assert text.lstrip().startswith("#"), "the file opens with a comment saying what it is"
    # the system part is an ordinary description: without [compare] the core loader accepts it
    import tomllib

    from spinstab.config import system_from_dict

    data = tomllib.loads(text)
    data.pop("compare")
    assert system_from_dict(data) == case.system


def test_core_loader_rejects_a_case_file_so_the_compare_table_must_be_stripped():
    with pytest.raises(ConfigError, match="compare"):
        load_system(catalogue_paths()[0])


def test_plain_system_description_is_a_case_with_defaults():
    case = load_case("examples/prolate_radial_booms.toml")
    assert case.settings == default_settings(case.system)
    assert case.settings["critical"]["path"] == "spin_rate"
    assert case.settings["map"]["y"]["path"] == "rods[*].bending_stiffness"


def test_unknown_compare_key_is_refused_with_its_name(write_toml):
    text = catalogue_paths()[0].read_text().replace("[compare]", "[compare]\nqantities = []", 1)
    with pytest.raises(ConfigError, match="compare.qantities"):
        load_case(write_toml(text))


def test_bad_range_and_path_are_refused(write_toml):
    base = get_case("prolate_radial_booms").path
    text = open(base).read().replace('path = "spin_rate"\nlo = 0.1\nhi = 3.0', 'path = "spin_rate"\nlo = 3.0\nhi = 0.1', 1)
    with pytest.raises(ConfigError, match="lo < hi"):
        load_case(write_toml(text))
    text = open(base).read().replace('[compare.critical]\npath = "spin_rate"', '[compare.critical]\npath = "spin_rat"', 1)
    with pytest.raises(ConfigError, match="spin_rat"):
        load_case(write_toml(text))


def test_catalogue_loads_all():
    assert len(catalogue()) == len(catalogue_paths())
