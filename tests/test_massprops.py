"""Composite mass properties against an independent point-mass discretisation."""

import numpy as np
import pytest

from spinstab import Body, Rod, System, get_parameter, set_parameter, ConfigError
from spinstab.system import rod_direction, rod_root_in_hub_frame


def _lumped(system, n=20000):
    """Mass, centre and inertia by midpoint quadrature of every rod (n points each)."""
    pts, ms = [np.zeros(3)], [system.body.mass]
    for rod in system.rods:
        e, p0 = rod_direction(rod), rod_root_in_hub_frame(rod)
        s = (np.arange(n) + 0.5) / n * rod.length
        pts += list(p0 + np.outer(s, e))
        ms += [rod.mass / n] * n
        pts.append(p0 + rod.length * e)
        ms.append(rod.tip_mass)
    pts, ms = np.array(pts), np.array(ms)
    M = ms.sum()
    c = ms @ pts / M
    d = pts - c
    J = np.einsum("i,ij,ik->jk", ms, d, d)
    J = np.trace(J) * np.eye(3) - J + np.diag(system.body.inertia)
    return M, c, J


def _unsymmetric():
    rods = (
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=30.0, tip_mass=1.0, height=0.3),
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=210.0, tip_mass=1.0, height=0.3),
        Rod("axial", 2.0, 0.8, 50.0, root=0.5, direction="+3", tip_mass=0.4),
        Rod("axial", 2.0, 0.8, 50.0, root=-0.5, direction="-3", tip_mass=0.4),
    )
    return System(spin_rate=1.0, body=Body(200.0, (150.0, 180.0, 210.0)), rods=rods)


def test_mass_properties_match_point_mass_quadrature():
    system = _unsymmetric()
    mp = system.mass_properties
    M, c, J = _lumped(system)
    assert mp.mass == pytest.approx(M, rel=1e-14)
    np.testing.assert_allclose(mp.center_of_mass, c, atol=1e-12)
    # midpoint rule error ~ l^2/(24 n^2) relative: 1e-9 is far above it
    np.testing.assert_allclose(mp.inertia, J, rtol=1e-8, atol=1e-8 * np.abs(J).max())
    assert mp.inertia[0, 1] != 0.0  # rods at 30 deg on an unsymmetric hub: I12 survives


def test_single_radial_rod_shifts_centre_and_gives_negative_r_allowed():
    rod = Rod("radial", 5.0, 1.0, 10.0, root=0.2)
    system = System(spin_rate=1.0, body=Body(3.0, (2.0, 2.0, 2.0)), rods=(rod,))
    mp = system.mass_properties
    assert mp.center_of_mass[0] == pytest.approx(5.0 * 2.7 / 8.0)
    fr = system.rod_frames[0]
    assert fr.r == pytest.approx(0.2 - 5.0 * 2.7 / 8.0) and fr.r < 0


def test_kulla_frame_quantities():
    system = _unsymmetric()
    fr = system.rod_frames
    assert fr[0].epsilon == pytest.approx(30.0 / (1.0 * 0.5 * 4.0 ** 4))
    assert fr[0].tip_mass_ratio == pytest.approx(1.0 / 2.0)
    c3 = system.mass_properties.center_of_mass[2]
    assert c3 > 0 and fr[0].h == pytest.approx(0.3 - c3) and fr[1].h == pytest.approx(0.3 - c3)
    assert fr[3].r == pytest.approx(0.5 + c3) and fr[2].r == pytest.approx(0.5 - c3) and fr[3].sign == -1


def test_parameter_paths_get_and_set():
    system = _unsymmetric()
    assert get_parameter(system, "spin_rate") == 1.0
    assert get_parameter(system, "body.inertia[2]") == 210.0
    assert get_parameter(system, "rods[2].length") == 2.0
    s2 = set_parameter(system, "rods[*].bending_stiffness", 7.0)
    assert all(r.bending_stiffness == 7.0 for r in s2.rods)
    assert get_parameter(s2, "rods[*].bending_stiffness") == 7.0
    s3 = set_parameter(system, "body.inertia[0]", 160.0)
    assert s3.body.inertia == (160.0, 180.0, 210.0) and system.body.inertia[0] == 150.0
    assert set_parameter(system, "body.mass", 10.0).body.mass == 10.0


@pytest.mark.parametrize("path,words", [
    ("spin_rat", "did you mean 'spin_rate'"),
    ("rods[9].length", "out of range"),
    ("rods.length", "needs an index"),
    ("rods[0].lenght", "did you mean 'length'"),
    ("body.inertia", "give one component"),
    ("rods[*].length", "different values"),
    ("rotors[0].momentum", "out of range"),
])
def test_parameter_path_errors(path, words):
    system = _unsymmetric()
    with pytest.raises(ConfigError, match=words.replace("(", r"\(").replace("[", r"\[")):
        get_parameter(system, path)


def test_setting_an_invalid_value_names_the_path():
    with pytest.raises(ConfigError, match=r"parameter path 'spin_rate'.*> 0"):
        set_parameter(_unsymmetric(), "spin_rate", -1.0)
