"""The assembled exact model: stability, frequencies, limits, structure statements of Kulla."""

import json

import numpy as np
import pytest

from spinstab import Body, Rod, Rotor, System, load_system, set_parameter
from spinstab.cli import main
from spinstab.impedance import (ImpedanceModel, critical_values, decoupled_frequencies, impedance_matrix,
                                margin_matrix, natural_frequencies, stability)
from spinstab.impedance.axial import cantilever_eigenvalues
from spinstab.impedance.roots import CharacteristicFunction

from conftest import EXAMPLES
from quasistatic import quasistatic_margin_matrix


def unsymmetric_craft(translation="free", damping=0.0):
    rods = (
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=30.0, tip_mass=1.0, height=0.3, damping=damping),
        Rod("radial", 4.0, 0.5, 30.0, root=0.7, azimuth_deg=210.0, tip_mass=1.0, height=0.3, damping=damping),
        Rod("radial", 3.0, 0.4, 20.0, root=0.5, azimuth_deg=100.0, tip_mass=0.5, height=-0.6, damping=damping),
        Rod("radial", 3.0, 0.4, 20.0, root=0.5, azimuth_deg=280.0, tip_mass=0.5, height=-0.6, damping=damping),
        Rod("axial", 2.0, 0.8, 50.0, root=0.5, direction="+3", tip_mass=0.4, damping=damping),
        Rod("axial", 2.5, 0.8, 50.0, root=-0.5, direction="-3", tip_mass=0.2, damping=damping),
    )
    return System(spin_rate=1.3, body=Body(200.0, (150.0, 180.0, 210.0)), rods=rods,
                  rotors=(Rotor(20.0),), translation=translation)


EXAMPLE_FILES = sorted(EXAMPLES.glob("*.toml"))


def continued_and_from_scratch(system, speeds, max_frequency=None):
    """The Campbell sweep continued (full solves every 20th speed) and solved at every speed from scratch."""
    from spinstab.impedance import campbell
    return (campbell(system, speeds, max_frequency=max_frequency),
            campbell(system, speeds, max_frequency=max_frequency, check_every=1))


@pytest.mark.parametrize("system", [unsymmetric_craft(), unsymmetric_craft("fixed")]
                         + [load_system(p) for p in EXAMPLE_FILES], ids=lambda s: s.name or s.translation)
def test_margin_matrix_matches_independent_quasistatic_solution(system):
    # impedance/DERIVATION.md, "Reference results and checks": K from the static deflections in the centrifugal field of a tilted spin
    # (scipy solve_bvp, plain vectors; no Chebyshev, eq. 18 or eq. 21). solve_bvp at 1e-10.
    np.testing.assert_allclose(margin_matrix(system), quasistatic_margin_matrix(system),
                               rtol=0, atol=1e-8 * np.abs(margin_matrix(system)).max())


def rigid_nutation(system):
    """Rigid gyrostat: omega = sqrt((W(I3-I1) + R)(W(I3-I2) + R) / (I1 I2)) (principal composite)."""
    J = system.mass_properties.inertia
    W, R = system.spin_rate, system.rotor_momentum
    I1, I2, I3 = J[0, 0], J[1, 1], J[2, 2]
    return np.sqrt((W * (I3 - I1) + R) * (W * (I3 - I2) + R) / (I1 * I2))


def test_rigid_limit_nutation_unsymmetric_hub_with_rotor():
    # very stiff booms along the principal axes of an unsymmetric hub, plus a rotor
    rods = (Rod("radial", 3.0, 0.5, 1e12, root=0.6, azimuth_deg=0.0, tip_mass=0.5),
            Rod("radial", 3.0, 0.5, 1e12, root=0.6, azimuth_deg=180.0, tip_mass=0.5),
            Rod("axial", 1.5, 0.4, 1e12, root=0.4, direction="+3"),
            Rod("axial", 1.5, 0.4, 1e12, root=-0.4, direction="-3"))
    system = System(spin_rate=0.8, body=Body(300.0, (220.0, 260.0, 310.0)), rods=rods, rotors=(Rotor(35.0),))
    nut = natural_frequencies(system).nutation
    # the elastic correction is ~ 1/EI ~ 1e-12: the formula is reached to round-off
    assert nut.frequency == pytest.approx(rigid_nutation(system), rel=1e-9)
    assert nut.direction == "prograde" and nut.growth_rate == pytest.approx(0.0, abs=1e-12)


def test_opposite_equal_radial_rods_decouple_omega3_and_c3_and_double_the_rest():
    # Kulla: two equal radial rods opposite to one another decouple c3 and Omega3~ from the
    # remaining motion; the remaining terms are multiplied by 2 (eq. 21 applied to eq. 18)
    rod = Rod("radial", 5.0, 0.3, 20.0, root=0.8, azimuth_deg=25.0, height=0.4, tip_mass=0.3, damping=0.01)
    body = Body(100.0, (80.0, 80.0, 120.0))
    pair = System(1.1, body, rods=(rod, Rod(**{**rod.__dict__, "azimuth_deg": 205.0})))
    m = ImpedanceModel(pair)
    s = np.array([0.4j, 0.2 + 1.3j])
    Ap = m.rod_impedance(0, s) + m.rod_impedance(1, s)
    keep, drop = [0, 1, 3, 4], [2, 5]
    np.testing.assert_allclose(Ap[:, keep][:, :, drop], 0, atol=1e-12 * np.abs(Ap).max())
    np.testing.assert_allclose(Ap[:, drop][:, :, keep], 0, atol=1e-12 * np.abs(Ap).max())
    np.testing.assert_allclose(Ap[:, keep][:, :, keep], 2 * m.rod_impedance(0, s)[:, keep][:, :, keep],
                               rtol=1e-12)


def test_radial_pairs_in_the_equatorial_plane_decouple_rotation_from_translation():
    rod = Rod("radial", 5.0, 0.3, 20.0, root=0.8, azimuth_deg=40.0, tip_mass=0.3)
    pair = System(1.1, Body(100.0, (80.0, 80.0, 120.0)), rods=(rod, Rod(**{**rod.__dict__, "azimuth_deg": 220.0})))
    m = ImpedanceModel(pair)
    A = m.rod_impedance(0, 0.9j) + m.rod_impedance(1, 0.9j)
    assert np.abs(A[:3, 3:]).max() < 1e-12 * np.abs(A).max()
    assert np.abs(A[3:, :3]).max() < 1e-12 * np.abs(A).max()


def test_opposite_equal_axial_rods_decouple_rotation_from_translation():
    r = dict(length=2.0, mass_per_length=0.5, bending_stiffness=40.0, tip_mass=0.2, damping=0.01)
    pair = System(1.5, Body(100.0, (80.0, 80.0, 120.0)),
                  rods=(Rod("axial", root=0.4, direction="+3", **r), Rod("axial", root=-0.4, direction="-3", **r)))
    m = ImpedanceModel(pair)
    A = m.rod_impedance(0, 0.7j) + m.rod_impedance(1, 0.7j)
    single = m.rod_impedance(0, 0.7j)
    assert np.abs(single[:3, 3:]).max() > 1e-3 * np.abs(single).max()  # one rod does couple
    assert np.abs(A[:3, 3:]).max() < 1e-12 * np.abs(A).max()
    np.testing.assert_allclose(A[:3, :3], 2 * single[:3, :3], rtol=1e-12)


def test_axial_decoupled_frequencies_come_in_pairs_around_omega_n():
    rod = Rod("axial", 2.0, 0.5, 40.0, root=0.4, direction="+3", tip_mass=0.3)
    system = System(1.5, Body(100.0, (80.0, 80.0, 120.0)), rods=(rod,))
    wn = cantilever_eigenvalues(0.3, 2) ** 2 * np.sqrt(40.0 / (0.5 * 2.0 ** 4))
    freqs = decoupled_frequencies(system, count=2)[0]["frequencies"]
    np.testing.assert_allclose(freqs, sorted([wn[0] - 1.5, wn[0] + 1.5, wn[1] - 1.5, wn[1] + 1.5]), rtol=1e-13)
    # and they are poles of the axial impedance: |A| grows like 1/distance
    m = ImpedanceModel(system)
    for w in (wn[0] - 1.5, wn[0] + 1.5):
        a1 = np.abs(m.rod_impedance(0, 1j * w * (1 + 1e-6))).max()
        a2 = np.abs(m.rod_impedance(0, 1j * w * (1 + 1e-8))).max()
        assert a2 / a1 == pytest.approx(100.0, rel=1e-3)


def test_azimuth_invariance_on_an_axisymmetric_hub():
    base = load_system(EXAMPLES / "prolate_radial_booms.toml")
    turned = base.replace(rods=tuple(Rod(**{**r.__dict__, "azimuth_deg": r.azimuth_deg + 17.0}) for r in base.rods))
    K0, K1 = margin_matrix(base), margin_matrix(turned)
    np.testing.assert_allclose(np.linalg.eigvalsh(K0), np.linalg.eigvalsh(K1), rtol=1e-12)
    f0, f1 = natural_frequencies(base), natural_frequencies(turned)
    np.testing.assert_allclose([r.s for r in f0.roots], [r.s for r in f1.roots], rtol=1e-10)


@pytest.mark.parametrize("system", [unsymmetric_craft()] + [load_system(p) for p in EXAMPLE_FILES],
                         ids=lambda s: s.name)
def test_free_translation_never_less_stable_than_fixed(system):
    # Kulla's abstract: suppressing the translation makes the system less stable, never more
    free = stability(system.replace(translation="free")).margin
    fixed = stability(system.replace(translation="fixed")).margin
    assert free >= fixed - 1e-12 * abs(fixed)


def _det_A0(system, path, x):
    """det A at s -> 0 with the structural zeros (Omega3~, c3) removed."""
    model = ImpedanceModel(set_parameter(system, path, x))
    return CharacteristicFunction(model)(1e-9 * system.spin_rate).real


def test_det_A0_vanishes_at_the_K_based_limit_unsymmetric():
    # dual-spin craft, I1 != I2: one eigenvalue of K crosses zero, det A(0) changes sign
    system = load_system(EXAMPLES / "dual_spin.toml")
    path = "rotors[0].momentum"
    (R,) = critical_values(system, path, 0.0, 150.0).critical
    assert np.sign(_det_A0(system, path, R * (1 - 1e-7))) != np.sign(_det_A0(system, path, R * (1 + 1e-7)))
    assert abs(_det_A0(system, path, R)) < 1e-8 * abs(_det_A0(system, path, R * 1.01))


def test_det_A0_vanishes_at_the_K_based_limit_axisymmetric_double_zero():
    # four equal booms: K = k 1, det A(0) ~ k^2 touches zero without a sign change
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    path = "rods[*].bending_stiffness"
    (EI,) = critical_values(system, path, 10.0, 1000.0).critical
    ref = abs(_det_A0(system, path, EI * 1.01))
    # quadratic: an offset of 1e-4 gives (1e-4 / 1e-2)^2 of the value at 1e-2
    assert _det_A0(system, path, EI * (1 - 1e-4)) / ref == pytest.approx(1e-4, rel=0.05)
    assert _det_A0(system, path, EI * (1 + 1e-4)) / ref == pytest.approx(1e-4, rel=0.05)
    # at the limit only the floor of evaluating at s = 1e-9 W instead of 0 is left
    assert abs(_det_A0(system, path, EI)) < 1e-9 * ref


def test_critical_spin_rate_refined_to_1e10():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    lim = critical_values(system, "spin_rate", 0.1, 5.0)
    assert lim.critical, "the prolate craft must have a critical spin rate in range"
    for w in lim.critical:
        lo = stability(set_parameter(system, "spin_rate", w * (1 - 1e-10)))
        hi = stability(set_parameter(system, "spin_rate", w * (1 + 1e-10)))
        assert lo.stable != hi.stable
    # the bare hub is prolate: booms help only while they stay stiff, i.e. at low spin
    assert lim.stable_intervals[0][0] == 0.1


def test_supercritical_axial_rod_is_unstable_although_K_is_positive():
    # impedance/DERIVATION.md, "Reference results and checks": an axial rod spinning above its first bending frequency (tip mass included)
    # is unstable even where K > 0; Kulla's eq. 28 misses it. The damped roots show it.
    r = dict(length=2.0, mass_per_length=0.2, bending_stiffness=8.0, tip_mass=1.0, damping=0.02)
    rods = (Rod("axial", root=0.4, direction="+3", **r), Rod("axial", root=-0.4, direction="-3", **r))
    wn = cantilever_eigenvalues(1.0 / 0.4, 1)[0] ** 2 * np.sqrt(8.0 / (0.2 * 16.0))
    system = System(1.2 * wn, Body(200.0, (100.0, 100.0, 180.0)), rods=rods)
    res = stability(system)
    assert res.supercritical_rods == [0, 1] and not res.stable
    assert np.all(np.linalg.eigvalsh(res.margin_matrix) > 0)
    roots = natural_frequencies(system).roots
    assert max(r.growth_rate for r in roots) > 0  # a rod mode grows: the physics, not the rule
    sub = stability(system.replace(spin_rate=0.8 * wn))
    assert sub.stable and not sub.supercritical_rods


def test_damping_decays_prograde_and_grows_retrograde_nutation_proportionally():
    # Kulla: nutation in the direction of spin is damped, against it amplified; at small
    # damping the growth rate is proportional to the damping
    prolate = load_system(EXAMPLES / "prolate_radial_booms.toml")   # K < 0: retrograde
    stiff = set_parameter(prolate, "rods[*].bending_stiffness", 400.0)  # K > 0: prograde
    for system, sign, direction in ((prolate, 1, "retrograde"), (stiff, -1, "prograde")):
        g = []
        for tau in (0.002, 0.004):
            nut = natural_frequencies(set_parameter(system, "rods[*].damping", tau)).nutation
            assert nut.direction == direction
            g.append(nut.growth_rate)
        assert np.sign(g[0]) == sign
        assert g[1] / g[0] == pytest.approx(2.0, rel=2e-2)


def test_roots_are_zeros_of_det_A_not_poles():
    system = unsymmetric_craft(damping=0.01)
    res = natural_frequencies(system)
    m = ImpedanceModel(system)
    poles = [f for d in res.decoupled for f in d["frequencies"]]
    assert len(res.roots) >= 3
    for r in res.roots:
        sv = np.linalg.svd(m.active(r.s), compute_uv=False)
        assert sv[-1] < 1e-10 * sv[0]
        assert min(abs(r.frequency - p) for p in poles) > 1e-9 * r.frequency
    assert [r.frequency for r in res.roots] == sorted(r.frequency for r in res.roots)
    assert sum(r.kind == "nutation" for r in res.roots) == 1


def test_impedance_matrix_shapes_and_fixed_block():
    system = unsymmetric_craft()
    A = impedance_matrix(system, np.array([[0.1j, 0.2j], [0.3j, 0.4j]]))
    assert A.shape == (2, 2, 6, 6) and A.dtype == complex
    Af = ImpedanceModel(system.replace(translation="fixed")).active(0.1j)
    np.testing.assert_allclose(Af, A[0, 0, :3, :3])


def test_cli_json_contracts(capsys):
    cfg = str(EXAMPLES / "prolate_radial_booms.toml")
    assert main(["stability", cfg, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"method", "stable", "margin", "margin_matrix", "supercritical_rods"}
    assert out["method"] == "impedance" and out["stable"] is False
    assert main(["frequencies", cfg, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"method", "roots", "nutation", "decoupled"} <= set(out)
    assert {"s", "frequency", "damping_ratio", "kind"} == set(out["roots"][0])
    assert {"frequency", "growth_rate"} <= set(out["nutation"])
    assert {"rod", "plane", "frequencies"} == set(out["decoupled"][0])
    assert main(["limit", cfg, "--vary", "rods[*].bending_stiffness", "--range", "10", "1000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parameter"] == "rods[*].bending_stiffness" and len(out["critical"]) == 1
    assert out["stable_intervals"][0][1] == 1000.0


def test_cli_bad_range_and_path_exit_2(capsys):
    cfg = str(EXAMPLES / "prolate_radial_booms.toml")
    assert main(["limit", cfg, "--vary", "rods[*].stiffness", "--range", "1", "2"]) == 2
    assert "did you mean 'bending_stiffness'" in capsys.readouterr().err
    assert main(["limit", cfg, "--vary", "spin_rate", "--range", "2", "1"]) == 2


def test_campbell_nutation_frequency_vanishes_at_the_critical_spin_rate():
    # Kulla: the stability limit is the zero of the body-frame nutation frequency
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    (wc,) = critical_values(system, "spin_rate", 0.3, 2.0).critical
    from spinstab.impedance import campbell
    c = campbell(system, [wc * 0.9, wc * (1 - 1e-4), wc * (1 + 1e-4), wc * 1.1], max_frequency=2.5)
    nut = [n.frequency for n in c.nutation]
    # linear in the distance to the limit: 1e-4 / 0.1 of the value 10% away
    assert nut[1] / nut[0] == pytest.approx(1e-3, rel=0.3)
    assert nut[2] / nut[3] == pytest.approx(1e-3, rel=0.3)
    # prograde (stable, decaying) below, retrograde (growing) above
    assert [n.direction for n in c.nutation] == ["prograde", "prograde", "retrograde", "retrograde"]
    assert c.nutation[0].growth_rate < 0 < c.nutation[3].growth_rate
    assert c.plot(critical=[wc]).axes


def test_nutation_is_the_root_continued_from_the_rigid_body_and_retrograde_beyond_the_limit():
    # Kulla's Model 2 craft below its critical I3 (K < 0): the rigid composite nutates
    # prograde (I3 > I1), the flexible craft retrograde at a lower frequency; a prograde
    # rod-axial mode with more hub motion must not be taken for the nutation
    r = dict(length=2.0, mass_per_length=0.5, bending_stiffness=1.0)
    system = System(1.0, Body(100.0, (40.0, 40.0, 50.0)),
                    rods=(Rod("axial", root=0.8, direction="+3", **r), Rod("axial", root=-0.8, direction="-3", **r)))
    assert stability(system).margin < 0
    nut = natural_frequencies(system).nutation
    assert nut.direction == "retrograde"
    assert nut.frequency == pytest.approx(0.0836186797, rel=1e-8)  # modal model (16 modes) agrees


def test_crossing_roots_of_decoupled_subsystems_are_both_found():
    # two opposite cable-like booms: the (Omega3~, c3) subsystem decouples; at W = 3.8 rad/s
    # its root lies 0.3% from the nutation root, inside one scan cell
    system = set_parameter(load_system(EXAMPLES / "cable_booms.toml"), "spin_rate", 3.8)
    res = natural_frequencies(system)
    freqs = np.array([r.frequency for r in res.roots]) / 3.8
    assert np.sum(np.abs(freqs - 0.35928) < 5e-4) == 1 and np.sum(np.abs(freqs - 0.36052) < 5e-4) == 1
    assert res.nutation.frequency / 3.8 == pytest.approx(0.35928, rel=1e-4)
    assert res.nutation.direction == "prograde"  # K > 0


def test_two_close_roots_in_one_scan_cell_are_both_found():
    # the six-rod benchmark craft at W = 0.201 rad/s: the in-plane rod pair coupled to the
    # hub translation sits 2.1e-3 and 4.1e-3 above its (order-2) pole, inside one cell of
    # the scan; the extremum of det A between them is found from the derivative signs
    from conftest import six_rod_craft

    res = natural_frequencies(set_parameter(six_rod_craft(), "spin_rate", 0.201), max_frequency=9.0)
    f = np.array([r.frequency for r in res.roots])
    assert np.sum(np.abs(f - 1.20980) < 5e-5) == 1 and np.sum(np.abs(f - 1.21221) < 5e-5) == 1


def test_campbell_continuation_reproduces_solving_every_spin_rate_from_scratch():
    # cross-check of the continuation (check_every=10) against full solves at every spin
    # rate (check_every=1): same roots, kinds and nutation to 1e-9, every continued root a
    # zero of det A (smallest singular value of A below 1e-8 of the largest)
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    speeds = system.spin_rate * np.linspace(0.6, 1.6, 21)
    tracked, scratch = continued_and_from_scratch(system, speeds)
    assert tracked.full_solves < len(speeds) // 2 and scratch.full_solves == len(speeds)
    for w, a, b in zip(speeds, tracked.roots, scratch.roots):
        assert [r.kind for r in a] == [r.kind for r in b]
        np.testing.assert_allclose([r.s for r in a], [r.s for r in b], rtol=1e-9)
        A = ImpedanceModel(set_parameter(system, "spin_rate", w)).active(np.array([r.s for r in a]))
        sv = np.linalg.svd(A, compute_uv=False)
        assert np.all(sv[:, -1] <= 1e-8 * sv[:, 0])
    np.testing.assert_allclose([n.frequency for n in tracked.nutation], [n.frequency for n in scratch.nutation],
                               rtol=1e-9)
    assert tracked.to_dict()["full_solves"] == tracked.full_solves


def test_track_roots_along_bending_stiffness_equals_full_solves():
    # continuation along a rod parameter (not the spin rate): the same roots and nutation as
    # solving each value from scratch in the same band, to 1e-9
    from spinstab.impedance import track_roots
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    values = np.linspace(100.0, 200.0, 11)
    rows, full = track_roots(system, "rods[*].bending_stiffness", values, max_frequency=2.0, check_every=10)
    assert full < len(values)
    for (roots, nut, sy), v in zip(rows, values):
        ref = natural_frequencies(sy, max_frequency=2.0)
        assert sy.rods[0].bending_stiffness == v
        np.testing.assert_allclose([r.s for r in roots], [r.s for r in ref.roots], rtol=1e-9)
        assert nut.frequency == pytest.approx(ref.nutation.frequency, rel=1e-9)


def test_cli_campbell_json_plot_and_bad_range(capsys, tmp_path):
    cfg = str(EXAMPLES / "prolate_radial_booms.toml")
    png = tmp_path / "campbell.png"
    assert main(["campbell", cfg, "--range", "0.5", "0.8", "--points", "4", "--plot", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "impedance" and len(out["spin_rates"]) == 4 and len(out["nutation"]) == 4
    assert 1 <= out["full_solves"] <= 4 and png.stat().st_size > 1000
    # nutation frequency through zero at the limit (0.6287 rad/s): prograde below, retrograde above
    assert [n["direction"] for n in out["nutation"]] == ["prograde", "prograde", "retrograde", "retrograde"]
    assert main(["campbell", cfg, "--range", "0.8", "0.5"]) == 2
    assert "--range" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["axial_booms", "dual_spin", "prolate_radial_booms", "six"])
def test_assembled_matrix_equals_the_rod_by_rod_sum(name):
    # self-consistency of the grouped assembly (equal radial rods share one coefficient tensor,
    # equal axial rods one closed-form evaluation at their mean direction sign) against
    # A_rig + A_rot + sum of each rod's impedance, on and off the imaginary axis
    from conftest import six_rod_craft
    system = six_rod_craft() if name == "six" else load_system(EXAMPLES / f"{name}.toml")
    model = ImpedanceModel(system)
    s = np.concatenate([1j * np.linspace(0.01, 5.0, 40), [0.3 + 0.2j, -0.1 + 2.0j]])
    ref = model._A0 + s[:, None, None] * model._A1 + sum(model.rod_impedance(i, s) for i in range(len(system.rods)))
    np.testing.assert_allclose(model.matrix(s), ref, rtol=0, atol=1e-13 * np.abs(ref).max())


def test_secant_does_not_evaluate_the_converged_end_point():
    # the last secant step (below tol) ends the iteration: its end point is returned without
    # a further evaluation of f (one evaluation of A saved per solve)
    from spinstab.impedance.roots import _secant
    seen = []

    def f(s, idx):
        seen.extend(s.tolist())
        return s * s - 2.0

    x, ok = _secant(f, 1.0 + 0j, 1.5 + 0j, tol=1e-14)
    assert ok and abs(x - np.sqrt(2.0)) <= 4e-16
    assert x not in seen


def test_equal_rods_poles_near_a_root_are_listed_lowest_rod_first():
    # four equal radial rods share their decoupled frequencies: ties are broken by rod index
    # (a set's hash order had made the Campbell sweep depend on PYTHONHASHSEED)
    from conftest import six_rod_craft
    from spinstab.impedance.roots import RootFinder
    finder = RootFinder(six_rod_craft())
    wp = min(f for d in finder.decoupled if d["plane"] == "meridian" for f in d["frequencies"])
    near = finder.poles_near(1j * wp * 1.001)
    same = [q[1] for q in near if q[0] == wp and q[2] == "meridian"]
    assert same == sorted(same) and len(same) == 4


def test_campbell_tracker_follows_the_decoupled_frequencies():
    # the continuation tests separation from the rods' decoupled frequencies (the poles) at
    # the new spin rate: they are those of that spin rate, not of the last full solve
    from conftest import six_rod_craft
    from spinstab.impedance.roots import RootFinder, _Tracker
    system = six_rod_craft()
    finder = RootFinder(system, 9.0)
    finder.solve()
    tracker = _Tracker(finder, 1.5)
    for w in (1.503, 1.506, 1.509):
        assert tracker.step(set_parameter(system, "spin_rate", w), w) is not None
        poles = _Tracker._decoupled_array(decoupled_frequencies(set_parameter(system, "spin_rate", w)))
        np.testing.assert_allclose(tracker.history[-1][3], poles, rtol=1e-12)


def test_campbell_six_rod_craft_across_the_stability_limit_holds_every_from_scratch_root():
    # the benchmark craft from below its critical spin rate (0.639 rad/s, where the nutation
    # pair meets on the real axis) past a root passing a pole of four equal rods: every root
    # of a from-scratch solve at every spin rate is in the continued sweep (1e-9), and every
    # continued root is a zero of det A (the scan alone can miss one of a tight pair)
    from conftest import six_rod_craft
    system = six_rod_craft()
    speeds = np.linspace(0.55, 0.85, 12)
    tracked, scratch = continued_and_from_scratch(system, speeds, max_frequency=9.0)
    assert tracked.full_solves < len(speeds) // 2
    for w, a, b in zip(speeds, tracked.roots, scratch.roots):
        sa = np.array([r.s for r in a])
        for r in b:
            assert np.min(np.abs(sa - r.s)) <= 1e-9 * abs(r.s), (w, r.s)
        A = ImpedanceModel(set_parameter(system, "spin_rate", w)).active(sa)
        sv = np.linalg.svd(A, compute_uv=False)
        assert np.all(sv[:, -1] <= 1e-8 * sv[:, 0])
    np.testing.assert_allclose([n.frequency for n in tracked.nutation], [n.frequency for n in scratch.nutation],
                               rtol=1e-9, atol=1e-12)


def test_nutation_pair_is_continued_through_the_origin_at_the_stability_limit():
    # the six-rod craft's nutation pair closes on the origin, meets on the real axis and leaves
    # as a real pair at 0.639 rad/s: the continuation follows it from the zeros of D in a disk
    # around the origin (no full solve in between) to the from-scratch roots
    from conftest import six_rod_craft
    system = six_rod_craft()
    speeds = np.linspace(0.60, 0.68, 6)
    tracked, scratch = continued_and_from_scratch(system, speeds, max_frequency=2.0)
    assert tracked.full_solves == 2
    s_t = np.array([[r.s for r in rs if r.kind == "nutation"][0] for rs in tracked.roots])
    s_s = np.array([[r.s for r in rs if r.kind == "nutation"][0] for rs in scratch.roots])
    assert np.any(s_s.imag == 0) and np.any(s_s.imag > 0)  # both sides of the meeting point
    np.testing.assert_allclose(s_t, s_s, rtol=1e-9, atol=1e-13)


def test_secant_from_a_known_slope_starts_with_newtons_step_and_returns_measured_slopes():
    # with an estimate of f' the first step is Newton's (f evaluated at the start only); the
    # slopes handed back are secant slopes measured over real iterates, close to f'
    from spinstab.impedance.roots import _secant
    seen = []

    def f(s, idx):
        seen.append(s.copy())
        return (s - 1.3) * (s + 2.0)

    slopes = np.full(2, np.nan + 0j)
    x, ok = _secant(f, np.array([1.0, 1.0]), np.array([1.31, 1.29 + 0j]), tol=1e-14,
                    slope=np.array([3.2 + 0j, np.nan]), slopes=slopes)
    assert ok.all() and np.allclose(x, 1.3, rtol=1e-15, atol=0)
    assert seen[0].tolist() == [1.31, 1.29] and seen[1].tolist() == [1.0 + 0j]  # only the second pair's s0
    np.testing.assert_allclose(slopes, 3.3, rtol=1e-3)


def test_campbell_root_meeting_a_pole_of_four_equal_rods_is_factored_without_a_full_solve():
    # at 1.02 rad/s a root of the (Omega1, Omega2) block comes within 2% of a meridian pole
    # (order 2 in that block): the tracker probes the order and factors the pole out from
    # then on, as a full solve does; the roots equal the from-scratch ones
    from conftest import six_rod_craft
    system = six_rod_craft()
    speeds = np.linspace(0.99, 1.06, 5)
    tracked, scratch = continued_and_from_scratch(system, speeds, max_frequency=3.0)
    assert tracked.full_solves == 2
    for a, b in zip(tracked.roots, scratch.roots):
        np.testing.assert_allclose([r.s for r in a], [r.s for r in b], rtol=1e-9)


def test_damping_continuation_of_neighbours_moved_alike_matches_a_fine_homotopy(monkeypatch):
    # at 0.2 rad/s two roots of the six-rod craft's (Omega1, Omega2) block lie 0.03 rad/s
    # apart and damping moves both by 0.008: accepted from one solve at full damping (their
    # difference changes by 2e-4), with no damping steps, and equal to a fine continuation
    # (32 steps of the damping scale per root, each solved on its block's determinant)
    from conftest import six_rod_craft
    import spinstab.impedance.solve as roots
    from spinstab.impedance.roots import CharacteristicFunction, RootFinder, _plain, _secant
    system = set_parameter(six_rod_craft(), "spin_rate", 0.2)
    finder = RootFinder(system, 9.0)
    u = np.array(finder.undamped_roots())
    scales = []
    real_model = roots.ImpedanceModel

    def counting(sy, damping_scale=1.0):
        scales.append(damping_scale)
        return real_model(sy, damping_scale)

    monkeypatch.setattr(roots, "ImpedanceModel", counting)
    s, ok = finder.continue_in_damping(u, finder.root_blocks)
    assert ok.all() and all(a in (0.0, 1.0) for a in scales)
    pair = [i for i, x in enumerate(u) if 1.29 < x.imag < 1.34]
    assert len(pair) == 2 and finder.root_blocks[pair[0]] == finder.root_blocks[pair[1]] == (0, 1)
    for i in pair:
        x = u[i]
        for alpha in np.linspace(0, 1, 33)[1:]:
            D = CharacteristicFunction(real_model(system, damping_scale=alpha), block=finder.root_blocks[i])
            x, conv = _secant(_plain(D), x, x * (1 + 1e-6) + 1e-9)
            assert conv
        assert s[i] == pytest.approx(x, rel=1e-12)


@pytest.mark.parametrize("spin_rate", [0.612, 0.636, 0.66])
def test_tight_pair_next_to_a_pole_of_four_equal_rods_is_found(spin_rate):
    # the wire-boom craft's (Omega1, Omega2) block has two roots 1e-3 and 1.4e-3 above a pole of
    # its four equal booms (0.04% apart): both in one cell of the former pole grid (points a
    # factor 5.8 apart), whose derivative test the pole's growth hid; the grid is now denser
    # (factor 1.5) from 1e-5 to 1e-1 off every pole. The pair moves with the spin rate: the
    # reference is a from-scratch secant on the block determinant from the scan's values
    from spinstab.impedance.roots import CharacteristicFunction, RootFinder, _plain, _secant
    system = set_parameter(load_system(EXAMPLES / "false_stability_radial_booms.toml"), "spin_rate", spin_rate)
    finder = RootFinder(system, 5.4)
    u = np.array(finder.undamped_roots())
    poles = [p for p in finder.poles if 4.2 < p < 4.6]
    pair = [(x, b) for x, b in zip(u, finder.root_blocks)
            if b == (0, 1) and any(0 < x.imag / p - 1 < 3e-3 for p in poles)]
    assert len(pair) == 2
    D = CharacteristicFunction(finder.undamped, block=(0, 1))
    for x, _ in pair:
        ref, ok = _secant(_plain(D), x * (1 + 1e-9), x * (1 + 2e-9), tol=1e-15)
        # (a damped craft's undamped roots are the starts of the damping continuation: 1e-9)
        assert ok and abs(ref - x) <= 1e-9 * abs(x)


def test_campbell_nutation_follows_the_full_solves_where_their_identification_changes_branch(monkeypatch):
    # the nutation is the root the full solves identify (continued from the rigid body); where
    # that identification moves to another branch between two full solves (past a stability
    # limit, or at a veering with a rod mode), the continued root is not it: the stretch before
    # such a full solve is identified by full solves. Orchestration test: above 1.2 W0 the full
    # solves are made to name the lowest rod root instead; the sweep must agree at every value
    from spinstab.impedance.roots import RootFinder
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    w0 = system.spin_rate
    real_solve = RootFinder.solve

    def switched(self, *args):
        res = real_solve(self, *args)
        if self.system.spin_rate > 1.2 * w0:
            s = self.found["s"]
            self.found["nutation"] = int(np.argmin(np.where(np.arange(s.size) == self.found["nutation"], np.inf,
                                                            np.abs(s))))
        return res

    monkeypatch.setattr(RootFinder, "solve", switched)
    speeds = w0 * np.linspace(0.8, 1.6, 21)
    tracked, scratch = continued_and_from_scratch(system, speeds)
    assert len({round(n.frequency, 6) for n in scratch.nutation[-5:]} & {round(n.frequency, 6) for n in scratch.nutation[:5]}) == 0
    np.testing.assert_allclose([n.frequency for n in tracked.nutation], [n.frequency for n in scratch.nutation],
                               rtol=1e-9, atol=1e-12)


def test_nutation_continuation_through_the_origin_from_the_disk_zeros_matches_the_secant_path(monkeypatch):
    # the six-rod craft's nutation passes through the origin as the elastic parts are switched
    # on (the pair meets on the real axis and comes back): started from the pair's zeros of D
    # in a disk around the origin, each elastic step converges in 3 evaluations of D (the
    # linear predictor alone took 8-16), and lands on the root the predictor path finds
    from conftest import six_rod_craft
    import spinstab.impedance.solve as roots
    from spinstab.impedance.roots import RootFinder
    calls = []
    real_call = roots.CharacteristicFunction.__call__

    def counting(self, s):
        calls.append(np.size(s))
        return real_call(self, s)

    monkeypatch.setattr(roots.CharacteristicFunction, "__call__", counting)
    fast = RootFinder(six_rod_craft()).nutation_root()
    n_fast = len(calls)
    monkeypatch.setattr(roots, "_origin_pair", lambda D, rho, m=16: None)
    calls.clear()
    slow = RootFinder(six_rod_craft()).nutation_root()
    assert n_fast <= 20 < len(calls)
    assert abs(fast - slow) <= 1e-6 * abs(slow) and fast.imag > 0


def test_campbell_plot_breaks_the_nutation_line_at_an_axial_rods_critical_spin():
    # past its critical spin an axial rod is statically unstable, K passes through a pole and the
    # mode it governs changes: the diagram marks the spin rate and does not join the nutation across
    from spinstab import Body, Rod, System
    from spinstab.derived import axial_critical_spin_rates
    from spinstab.impedance import campbell

    system = System(1.0, Body(200.0, (100.0, 100.0, 180.0)),
                    (Rod("axial", 2.0, 1.0, 8.0, root=0.5, direction="+3", damping=0.01),))
    wc = axial_critical_spin_rates(system)[0]
    speeds = np.linspace(0.6 * wc, 1.4 * wc, 8)
    fig = campbell(system, speeds).plot(rod_critical=axial_critical_spin_rates(system))
    ax = fig.axes[0]
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "nutation"]
    x = np.asarray(line.get_xdata(), dtype=float)
    gap = int(np.flatnonzero(np.isnan(x))[0])
    assert x[gap - 1] < wc < x[gap + 1]
    assert any(ln.get_label().startswith("axial rod 0 critical spin") and ln.get_xdata()[0] == wc
               for ln in ax.get_lines())


def test_campbell_plot_shows_an_undamped_crafts_round_off_as_neutral_and_damped_growth_in_colour():
    # undamped roots carry Re s ~ 1e-13 |s| of round-off: below NEUTRAL_FLOOR |s| they are drawn
    # hollow grey (neutral, the report's rule), not on the colour scale; damped growth rates,
    # and only they, set the symmetric scale
    from spinstab.impedance import CampbellResult, NutationMode, Root

    speeds = np.array([1.0, 2.0])

    def result(g, undamped_rod=False):
        extra = [Root(complex(1e-13, 2.5))] if undamped_rod else []
        return CampbellResult(speeds, [[Root(complex(g, 0.5)), Root(complex(-g, 1.5))] + extra for _ in speeds],
                              [NutationMode(0.5, g, "prograde")] * 2)

    (hollow,) = result(2e-13).plot().axes[0].collections
    assert len(hollow.get_offsets()) == 4 and hollow.get_facecolors().size == 0
    fig = result(3e-3, undamped_rod=True).plot()
    hollow, sc = fig.axes[0].collections
    assert len(hollow.get_offsets()) == 2 and np.allclose(np.asarray(hollow.get_offsets())[:, 1], 2.5)
    assert len(sc.get_offsets()) == 4
    assert sc.norm.vmax == pytest.approx(3e-3) and sc.norm.vmin == pytest.approx(-3e-3)


def test_growth_colour_scale_spans_at_most_four_decades_with_ticks_apart():
    # one scale for the CLI's and the report's Campbell figures: symmetric up to the largest
    # |Re s|, logarithmic down to the smallest or 1e-4 of the largest; ticks 0, +-max and
    # +-max/100 where that lies a decade above the linear part (else only 0 and +-max)
    from spinstab.results import growth_norm, growth_ticks

    wide = growth_norm([-3e-2, 1e-9, 2e-3])
    assert (wide.vmin, wide.vmax, wide.linthresh) == pytest.approx((-3e-2, 3e-2, 3e-6))
    assert growth_ticks(wide) == pytest.approx([-3e-2, -3e-4, 0.0, 3e-4, 3e-2])
    narrow = growth_norm([-1e-3, 5e-4])
    assert narrow.linthresh == pytest.approx(5e-4)
    assert growth_ticks(narrow) == pytest.approx([-1e-3, 0.0, 1e-3])
    positions = wide(np.array(growth_ticks(wide)))
    assert np.min(np.diff(positions)) > 0.1
