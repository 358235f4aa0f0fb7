"""The critical-value search: evaluation count, verdicts from the scan, poles of K, System caching."""

import math

import numpy as np
import pytest

from spinstab import Body, ConfigError, Rod, System, set_parameter
from spinstab.impedance import ImpedanceModel, critical_values, stability
from spinstab.impedance import model as model_module
from spinstab.impedance.axial import cantilever_eigenvalues
from spinstab.massprops import composite_mass_properties, line_inertia, point_inertia
from spinstab.system import rod_direction, rod_root_in_hub_frame

from conftest import six_rod_craft


def model1_system(EI, mu=2e-5):
    # light axial rods with tip masses (Kulla's Model 1): supercritical below EI = m l^3 W^2 / 3
    rods = (Rod("axial", 1.0, mu, EI, root=0.5, direction="+3", tip_mass=2.0),
            Rod("axial", 1.0, mu, EI, root=-0.5, direction="-3", tip_mass=2.0))
    return System(spin_rate=1.0, body=Body(100.0, (40.0, 40.0, 60.0)), rods=rods)


def supercritical_craft():
    r = dict(length=2.0, mass_per_length=0.2, bending_stiffness=8.0, tip_mass=1.0, damping=0.02)
    rods = (Rod("axial", root=0.4, direction="+3", **r), Rod("axial", root=-0.4, direction="-3", **r))
    wn = cantilever_eigenvalues(1.0 / 0.4, 1)[0] ** 2 * np.sqrt(8.0 / (0.2 * 16.0))
    return System(wn, Body(200.0, (100.0, 100.0, 180.0)), rods=rods), wn


@pytest.fixture
def margin_count(monkeypatch):
    count = [0]
    original = model_module.ImpedanceModel.margin_matrix

    def counted(self, *args, **kwargs):
        count[0] += 1
        return original(self, *args, **kwargs)

    monkeypatch.setattr(model_module.ImpedanceModel, "margin_matrix", counted)
    return count


def _exact_margin(system):
    # the default margin, but passed as margin_function: verdicts by stability() at the middles
    return float(np.linalg.eigvalsh(ImpedanceModel(system).margin_matrix())[0])


def _flips(system, path, x, d=1e-10):
    lo = stability(set_parameter(system, path, x * (1 - d)))
    hi = stability(set_parameter(system, path, x * (1 + d)))
    return lo.stable != hi.stable


def test_six_rod_limit_takes_the_scan_and_a_few_brent_steps(margin_count):
    res = critical_values(six_rod_craft(), "spin_rate", 0.2, 6.0)
    (w,) = res.critical
    assert w == pytest.approx(0.6390119901832615, rel=1e-10)
    assert res.stable_intervals == [[0.2, w]]
    # 41 scan points, 4 Brent steps (2 converging, 1 on the root, 1 closing the bracket),
    # no verdict evaluation (was 50: Brent re-evaluated the bracket ends and its root, and
    # every sub-interval's verdict was a fresh stability())
    assert margin_count[0] <= 41 + 6
    margin_count[0] = 0
    assert _flips(six_rod_craft(), "spin_rate", w)


@pytest.mark.parametrize("case", ["six_rod_spin", "model1_EI", "supercritical_spin", "supercritical_EI"])
def test_verdicts_from_the_scan_equal_stability_at_the_middles(case):
    if case == "six_rod_spin":
        args = (six_rod_craft(), "spin_rate", 0.2, 30.0)
    elif case == "model1_EI":
        args = (model1_system(1.0), "rods[*].bending_stiffness", 0.1, 100.0)
    else:
        system, wn = supercritical_craft()
        args = (system, "spin_rate", 0.3 * wn, 3 * wn) if case == "supercritical_spin" else (
            system, "rods[*].bending_stiffness", 1.0, 100.0)
    default = critical_values(*args)
    by_stability = critical_values(*args, margin_function=_exact_margin)
    assert default.to_dict() == by_stability.to_dict()
    assert default.critical
    for c in default.critical:
        assert _flips(args[0], args[1], c)


def test_a_supercritical_pole_of_K_is_not_refined_by_brent(margin_count):
    # EI = 2/3: the rods become subcritical, K passes through infinity and the margin changes
    # sign; Brent closing in on that pole cost ~50 margin evaluations. Below it (11 of the 41
    # scan points) the rods are supercritical and the margin is not needed at all.
    res = critical_values(model1_system(1.0), "rods[*].bending_stiffness", 0.1, 100.0)
    (EI,) = res.critical
    assert EI == pytest.approx(1.2121282959737132, rel=1e-10)
    assert res.stable_intervals == [[EI, 100.0]]
    assert margin_count[0] <= 41  # 30 scan points, 1 next to the pole, ~6 Brent steps (was 103)


@pytest.mark.parametrize("points", [5, 6, 9, 41])
def test_pole_and_root_in_one_scan_interval(points):
    # coarse scans put the pole (EI = 0.6667) and the limit (EI = 1.2121) in one scan
    # interval: the margin's sign is the same at both ends, the pole is found from the
    # supercritical function and the root on its subcritical side from one more margin
    res = critical_values(model1_system(1.0), "rods[*].bending_stiffness", 0.1, 100.0, points=points)
    (EI,) = res.critical
    assert EI == pytest.approx(1.2121282959737132, rel=1e-10)
    assert res.stable_intervals == [[EI, 100.0]]
    assert _flips(model1_system(1.0), "rods[*].bending_stiffness", EI)


@pytest.mark.parametrize("points", [4, 5, 41])
def test_root_just_below_the_supercritical_spin_rate(points):
    # the margin vanishes at W = 1.5132, below the rods' bending frequency wn = 1.6556 (pole)
    system, wn = supercritical_craft()
    res = critical_values(system, "spin_rate", 0.3 * wn, 3 * wn, points=points)
    (w,) = res.critical
    assert w == pytest.approx(1.5132098338543551, rel=1e-10) and w < wn
    assert res.stable_intervals == [[0.3 * wn, w]]
    assert _flips(system, "spin_rate", w)


def test_a_scan_point_on_the_rods_critical_spin_itself():
    # a scan grid symmetric about wn puts a point exactly on it, where K is unbounded: the
    # point is not evaluated (it had raised "static stability limit", exit 3) and the limit
    # is the one an asymmetric grid finds
    system, wn = supercritical_craft()
    on = critical_values(system, "spin_rate", 0.5 * wn, 1.5 * wn, points=41)
    off = critical_values(system, "spin_rate", 0.5 * wn, 1.5 * wn, points=40)
    (w,) = on.critical
    assert w == pytest.approx(off.critical[0], rel=1e-10) and w == pytest.approx(1.5132098338543551, rel=1e-10)
    assert on.stable_intervals == [[0.5 * wn, w]]


# -- System construction: cached geometry ---------------------------------------------------


def _reference_mass_properties(system):
    """The rod-by-rod sum of point_inertia and line_inertia."""
    body = system.body
    masses, moments = [body.mass], [np.zeros(3)]
    for rod in system.rods:
        p0, e = rod_root_in_hub_frame(rod), rod_direction(rod)
        masses += [rod.mass, rod.tip_mass]
        moments += [rod.mass * (p0 + 0.5 * rod.length * e), rod.tip_mass * (p0 + rod.length * e)]
    total = float(sum(masses))
    c = np.sum(moments, axis=0) / total
    J = np.diag(np.asarray(body.inertia, dtype=float)) + point_inertia(body.mass, -c)
    for rod in system.rods:
        p0, e = rod_root_in_hub_frame(rod) - c, rod_direction(rod)
        J += line_inertia(rod.mass, p0, e, rod.length)
        J += point_inertia(rod.tip_mass, p0 + rod.length * e)
    return total, c, 0.5 * (J + J.T)


def test_vectorised_mass_properties_match_the_rod_by_rod_sum():
    rods = (
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=30.0, tip_mass=1.0, height=0.3),
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=210.0, tip_mass=1.0, height=0.3),
        Rod("radial", 3.0, 0.4, 20.0, root=0.5, azimuth_deg=100.0, tip_mass=0.5, height=-0.6),
        Rod("radial", 3.0, 0.4, 20.0, root=0.5, azimuth_deg=280.0, tip_mass=0.5, height=-0.6),
        Rod("axial", 2.0, 0.8, 50.0, root=0.5, direction="+3", tip_mass=0.4),
        Rod("axial", 2.5, 0.8, 50.0, root=-0.5, direction="-3", tip_mass=0.2),
    )
    system = System(spin_rate=1.3, body=Body(200.0, (150.0, 180.0, 210.0)), rods=rods)
    M, c, J = _reference_mass_properties(system)
    for mp in (system.mass_properties, composite_mass_properties(system)):
        assert mp.mass == M
        np.testing.assert_allclose(mp.center_of_mass, c, rtol=1e-15, atol=1e-14 * np.abs(c).max())
        np.testing.assert_allclose(mp.inertia, J, rtol=1e-15, atol=1e-14 * np.abs(J).max())
    for fr, rod in zip(system.rod_frames, rods):
        np.testing.assert_array_equal(fr.direction, rod_direction(rod))
        c = system.mass_properties.center_of_mass
        np.testing.assert_array_equal(fr.root_position, rod_root_in_hub_frame(rod) - c)
        assert fr.epsilon == rod.bending_stiffness / (1.3 ** 2 * rod.mass_per_length * rod.length ** 4)


def test_systems_sharing_a_geometry_share_no_arrays():
    a = six_rod_craft()
    b = set_parameter(a, "spin_rate", 2.0)
    c = set_parameter(a, "rods[*].damping", 0.5)
    for s in (b, c):
        assert s.mass_properties.inertia is not a.mass_properties.inertia
        assert not np.shares_memory(s.mass_properties.inertia, a.mass_properties.inertia)
        assert not np.shares_memory(s.rod_frames[0].root_position, a.rod_frames[0].root_position)
    ref = a.mass_properties.inertia.copy()
    b.mass_properties.inertia[0, 0] = -1.0
    b.rod_frames[0].root_position[0] = 99.0
    np.testing.assert_array_equal(a.mass_properties.inertia, ref)
    np.testing.assert_array_equal(set_parameter(a, "spin_rate", 3.0).mass_properties.inertia, ref)
    assert set_parameter(a, "spin_rate", 3.0).rod_frames[0].root_position[0] != 99.0
    assert b.rod_frames[0].epsilon == a.rod_frames[0].epsilon * (1.5 / 2.0) ** 2


def test_signed_zeros_are_not_mixed_up_by_the_cache():
    body = Body(100.0, (50.0, 50.0, 80.0))
    for root in (0.0, -0.0, 0.0):
        s = System(1.0, body, rods=(Rod("axial", 2.0, 1.0, 10.0, root=root),))
        assert math.copysign(1.0, s.rods[0].root) == math.copysign(1.0, root)
        assert np.array_equal(np.signbit(s.rod_frames[0].root_position),
                              np.signbit(np.array([0.0, 0.0, root]) - s.mass_properties.center_of_mass))


def test_invalid_geometry_raises_the_same_error_every_time():
    body = Body(100.0, (100.0, 110.0, 150.0))
    rods = (Rod("radial", 3.0, 1.0, 10.0, root=0.2, azimuth_deg=90.0), Rod("radial", 2.0, 1.0, 10.0, root=0.2))
    messages = []
    for _ in range(2):
        with pytest.raises(ConfigError) as err:
            System(1.0, body, rods=rods)
        messages.append((err.value.key, err.value.reason))
    assert messages[0] == messages[1]
    assert messages[0][0] == "rods[0]" and "composite spin axis" in messages[0][1]
