"""The multibody witness against Kulla's exact model (spinstab.impedance).

The exudyn model knows nothing of the impedance matrices: agreement here is
agreement between a nonlinear time simulation and the linear frequency-domain
solution of the same system. Tolerances are the measured discretisation
errors with a margin (DESIGN.md, convergence tables); the slow tests run the
convergence tables and the falsely stable craft of the modal model.
"""

import math

import numpy as np
import pytest

from spinstab import Body, Rod, System, load_system, set_parameter
from spinstab.impedance import critical_values, natural_frequencies, stability
from spinstab.multibody import simulate

from conftest import EXAMPLES


def four_boom(damping=0.0):
    """Four flexible radial booms, no tip mass (eps = 0.0625, lambda = 4) on an oblate hub."""
    rods = tuple(Rod("radial", 5.0, 0.2, 31.25, root=2.5, azimuth_deg=a, damping=damping)
                 for a in (0, 90, 180, 270))
    return System(spin_rate=2.0, body=Body(300.0, (200.0, 200.0, 260.0)), rods=rods)


def limit_craft(C=40.0):
    """Hub (60, 60, C) with four heavy flexible booms (eps = 0.039) and strong damping (0.3 s):
    the rigid composite is oblate for C > 21, the exact limit lies at C = 37.43."""
    rods = tuple(Rod("radial", 4.0, 0.5, 20.0, root=1.0, azimuth_deg=a, damping=0.3) for a in (0, 90, 180, 270))
    return System(spin_rate=2.0, body=Body(100.0, (60.0, 60.0, C)), rods=rods)


def test_flexible_radial_booms_nutation_and_damping_vs_exact():
    system = four_boom(damping=0.02)
    exact = natural_frequencies(system).nutation
    res = simulate(system, duration=40.0, elements=4, step=0.02)
    nf = res.nutation
    assert nf.direction == exact.direction == "prograde"
    # measured +2.9e-5 (4 elements, h = 0.02 s; 8 elements: -9e-6, the 1 % amplitude's own shift)
    assert nf.frequency == pytest.approx(exact.frequency, rel=3e-4)
    # measured -0.28 % (8 elements, h = 0.01 s: +0.01 %)
    assert nf.growth_rate == pytest.approx(exact.growth_rate, rel=1e-2)
    assert res.stable is True


def test_stability_verdicts_on_both_sides_of_the_exact_limit():
    base = limit_craft()
    (C_crit,) = critical_values(base, "body.inertia[2]", 20.0, 119.0).critical
    assert C_crit == pytest.approx(37.43, abs=0.01)
    for factor, stable in ((0.8, False), (1.2, True)):
        system = set_parameter(base, "body.inertia[2]", factor * C_crit)
        exact = natural_frequencies(system).nutation
        assert stability(system).stable is stable
        period = 2 * math.pi / exact.frequency
        # chosen so that the growth or decay time is at most 20 nutation periods (here about 4)
        assert 1 / abs(exact.growth_rate) < 20 * period
        res = simulate(system, duration=2 * period, elements=4, step=0.022)
        nf = res.nutation
        assert res.stable is stable, nf.message
        assert nf.direction == exact.direction  # retrograde beyond the limit, prograde inside
        # measured (4 elements): frequency -0.14 % / +0.20 %, growth rate -0.9 % / -0.2 %
        assert nf.frequency == pytest.approx(exact.frequency, rel=5e-3)
        assert nf.growth_rate == pytest.approx(exact.growth_rate, rel=3e-2)
    # the rigid composite calls both sides stable (oblate, I3 > I1)
    J = set_parameter(base, "body.inertia[2]", 0.8 * C_crit).mass_properties.inertia
    assert J[2, 2] > J[0, 0]


def test_damped_axial_booms_growth_rate_vs_exact_material_damping():
    # exudyn's cable damps the inertial curvature rate; the model adds the
    # linearised rotation term so that the damping is the material one
    # (without it the decay came out 4.7 times too fast)
    system = set_parameter(load_system(EXAMPLES / "axial_booms.toml"), "rods[*].damping", 0.05)
    exact = natural_frequencies(system).nutation
    res = simulate(system, duration=30.0, elements=4, step=0.01)
    nf = res.nutation
    assert nf.frequency == pytest.approx(exact.frequency, rel=2e-4)  # measured -4.5e-5
    assert nf.growth_rate == pytest.approx(exact.growth_rate, rel=1e-2)  # measured +0.1 %


@pytest.mark.slow
def test_flexible_radial_booms_mesh_and_step_convergence_table():
    system = four_boom()
    exact = natural_frequencies(system).nutation.frequency
    errors = {}
    for n, h in ((2, 0.02), (4, 0.02), (4, 0.01), (8, 0.01), (8, 0.005), (16, 0.01)):
        f = simulate(system, duration=40.0, elements=n, step=h).nutation.frequency
        errors[n, h] = f / exact - 1
    assert abs(errors[2, 0.02]) < 3e-3  # measured +8.0e-4
    assert all(abs(e) < 3e-4 for k, e in errors.items() if k[0] >= 4)
    # fourth order in the element length, the step hardly matters here
    assert abs(errors[8, 0.01]) < abs(errors[4, 0.01]) / 4
    assert abs(errors[8, 0.005] - errors[8, 0.01]) < 1e-5
    # converged: the remaining -8e-6 is the 1 % amplitude's nonlinear shift
    assert abs(errors[16, 0.01]) < 3e-5


@pytest.mark.slow
def test_falsely_stable_wire_booms_grow_in_the_simulation():
    from spinstab.modal import ModalModel

    # the modal issue's example: one and two assumed modes call it stable, the
    # exact model does not; damping 0.5 s (the limit does not depend on it)
    # makes the growth fast enough to see in 1.5 nutation periods
    system = set_parameter(load_system(EXAMPLES / "false_stability_radial_booms.toml"), "rods[*].damping", 0.5)
    assert ModalModel(system, modes=1).stability().stable
    assert ModalModel(system, modes=2).stability().stable
    assert not stability(system).stable
    exact = natural_frequencies(system).nutation
    period = 2 * math.pi / exact.frequency
    # 16 uniform elements: the growth rate of these heavily damped booms needs the
    # outer elements as fine as the root ones (root-graded meshes: -6 to -9 %)
    res = simulate(system, duration=1.5 * period, elements=16, grading=1.0)
    nf = res.nutation
    assert res.stable is False, nf.message
    assert nf.direction == exact.direction == "retrograde"
    assert nf.frequency == pytest.approx(exact.frequency, rel=1e-2)  # measured -0.19 %
    assert nf.growth_rate == pytest.approx(exact.growth_rate, rel=0.1)  # measured -1.6 % +/- 2.4 %


@pytest.mark.slow
def test_dual_spin_rotor_tip_masses_damping_vs_exact():
    system = load_system(EXAMPLES / "dual_spin.toml")
    exact = natural_frequencies(system).nutation
    res = simulate(system, duration=150.0, elements=4)
    nf = res.nutation
    assert nf.direction == exact.direction
    assert nf.frequency == pytest.approx(exact.frequency, rel=3e-4)
    assert nf.growth_rate == pytest.approx(exact.growth_rate, rel=0.1)
    assert np.isfinite(res.momentum_drift) and res.momentum_drift < 1e-5
