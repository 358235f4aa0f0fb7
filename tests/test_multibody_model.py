"""The exudyn model built from a System: initial state, invariants, bookkeeping, errors.

Independent references: the composite mass properties of spinstab.massprops
(the model's angular momentum at t = 0, computed by quadrature over exudyn's
own node states, must equal J omega0 + R e3), the centrifugal tension in
closed form, exact equilibrium of steady spin, and the integrator's order.
"""

import numpy as np
import pytest

from spinstab import Body, Rod, Rotor, System
from spinstab.errors import ConfigError, NumericalError
from spinstab.multibody import angular_momentum, build_model, integrate, simulate
from spinstab.multibody.model import (DEFAULT_AXIAL_STRAIN, MIN_AXIAL_STIFFNESS_RATIO,
                                      axial_damping_correction, axial_stiffness, hermite_bending_gram,
                                      rod_tension)


def mixed_craft(translation="free"):
    """Unsymmetric: rods at 30/210 deg (I12 != 0), an offset-height pair, axial rods,
    tip masses, a rotor; axis 3 stays principal."""
    rods = (Rod("radial", 3.0, 0.8, 400.0, root=0.8, azimuth_deg=30.0, tip_mass=0.5),
            Rod("radial", 3.0, 0.8, 400.0, root=0.8, azimuth_deg=210.0, tip_mass=0.5),
            Rod("radial", 2.0, 0.5, 300.0, root=0.6, azimuth_deg=100.0, height=0.3),
            Rod("radial", 2.0, 0.5, 300.0, root=0.6, azimuth_deg=280.0, height=0.3),
            Rod("axial", 1.5, 0.6, 500.0, root=0.5, direction="+3", tip_mass=0.2),
            Rod("axial", 1.5, 0.6, 500.0, root=-0.5, direction="-3", tip_mass=0.2))
    return System(spin_rate=1.5, body=Body(250.0, (180.0, 210.0, 260.0)), rods=rods,
                  rotors=(Rotor(40.0),), translation=translation)


@pytest.mark.parametrize("translation", ["free", "fixed"])
def test_initial_angular_momentum_equals_composite_inertia_times_omega(translation):
    system = mixed_craft(translation)
    model = build_model(system, 3, perturbation=0.02)
    L = angular_momentum(model)
    J = system.mass_properties.inertia
    expected = J @ model.omega0 + np.array([0.0, 0.0, system.rotor_momentum])
    # the pre-stretch (strain 1e-5) changes the inertia at that level
    assert np.allclose(L, expected, rtol=0, atol=3 * DEFAULT_AXIAL_STRAIN * np.abs(expected).max())
    assert model.rotors[0].inertia[2] * model.rotors[0].relative_rate == pytest.approx(40.0, rel=1e-14)
    # the hub and rotor split keeps the body's mass and inertia
    assert model.hub_mass + model.rotors[0].mass == pytest.approx(system.body.mass, rel=1e-14)
    assert model.hub_inertia[2] + model.rotors[0].inertia[2] == pytest.approx(system.body.inertia[2], rel=1e-14)


def test_nodes_start_on_the_rigid_velocity_field_with_the_centrifugal_stretch():
    system = mixed_craft()
    model = build_model(system, 4, perturbation=0.01)
    w = model.omega0
    for rm in model.rods:
        fr = system.rod_frames[rm.index]
        N = rod_tension(system, rm.index, rm.arc)
        for node, x, n in zip(rm.nodes, rm.arc, N):
            q, v = model.node_state(node)
            strain = np.linalg.norm(q[3:]) - 1.0
            assert strain == pytest.approx(n / rm.axial_stiffness, abs=1e-15)
            assert np.allclose(v[:3], np.cross(w, q[:3]), atol=1e-14)
            assert np.allclose(v[3:], np.cross(w, q[3:]), atol=1e-14)
            # straight, along the rod
            assert np.allclose(np.cross(q[3:], fr.direction), 0.0, atol=1e-15)


def test_centrifugal_tension_closed_form_balances_the_outboard_load():
    system = mixed_craft()
    fr = system.rod_frames[0]
    rod = fr.rod
    W2 = system.spin_rate ** 2
    x = 1.1
    # N(x) = int_x^l mu W^2 (r + s) ds + m W^2 (r + l), by quadrature
    s = np.linspace(x, rod.length, 20001)
    load = np.trapezoid(rod.mass_per_length * W2 * (fr.r + s), s) + rod.tip_mass * W2 * (fr.r + rod.length)
    assert rod_tension(system, 0, x) == pytest.approx(load, rel=1e-9)
    assert rod_tension(system, 4, x) == 0.0  # axial rods carry none
    # EA from the target strain, floored at MIN_AXIAL_STIFFNESS_RATIO EI / l^2
    for i, r in enumerate(system.rods):
        floor = MIN_AXIAL_STIFFNESS_RATIO * r.bending_stiffness / r.length ** 2
        ea = max(rod_tension(system, i, 0.0) / DEFAULT_AXIAL_STRAIN, floor)
        assert axial_stiffness(system, i) == pytest.approx(ea, rel=1e-14)
    soft = System(spin_rate=2.0, body=Body(100.0, (50.0, 50.0, 80.0)),
                  rods=(Rod("radial", 5.0, 0.2, 0.5, root=1.0), Rod("radial", 5.0, 0.2, 0.5, root=1.0,
                                                                    azimuth_deg=180.0)))
    assert rod_tension(soft, 0, 0.0) / axial_stiffness(soft, 0) == pytest.approx(DEFAULT_AXIAL_STRAIN, rel=1e-14)


def test_steady_spin_is_an_equilibrium_of_the_unsymmetric_craft():
    system = mixed_craft()
    model = build_model(system, 2, perturbation=0.0)
    run = integrate(model, 3.0, 0.01)
    W = system.spin_rate
    assert np.abs(run.rates[:, :2]).max() < 1e-9 * W
    # the spin itself only wobbles by the integrator's O((W h)^2) start-up mismatch
    assert np.abs(run.rates[:, 2] / W - 1).max() < 1e-5


def test_angular_momentum_drift_is_second_order_in_the_step():
    system = mixed_craft()
    drifts = []
    for h in (0.02, 0.01):
        model = build_model(system, 2, perturbation=0.01)
        drifts.append(integrate(model, 4.0, h).momentum_drift)
    assert drifts[1] < drifts[0] / 3  # ~ 4x per halving
    assert drifts[0] < 1e-4


def test_axial_damping_correction_is_the_linearised_rotation_term():
    G = hermite_bending_gram(0.7)
    # G is the Euler-Bernoulli element stiffness / EI: rigid motions have no curvature
    rigid = np.array([1.0, 0.0, 1.0, 0.0])  # translation
    tilt = np.array([0.0, 1.0, 0.7, 1.0])  # rotation: w = x, slope 1
    assert np.allclose(G @ rigid, 0) and np.allclose(G @ tilt, 0)
    K = axial_damping_correction(0.7, 3.0, 2.0)
    assert np.allclose(K, -K.T)  # circulatory, does no work on a static shape
    # q x e3 on the node vectors: the (x, y) blocks of K rotate a bending shape by -90 deg
    q = np.zeros(12)
    q[[0, 3, 6, 9]] = [0.0, 0.1, 0.05, 0.2]  # x components only
    f = K @ q
    assert np.allclose(f[[0, 3, 6, 9]], 0.0)
    assert np.allclose(f[[1, 4, 7, 10]], -6.0 * G @ q[[0, 3, 6, 9]])


def test_bad_settings_are_refused_with_the_key():
    system = mixed_craft()
    with pytest.raises(ConfigError, match="elements"):
        build_model(system, 0)
    with pytest.raises(ConfigError, match="perturbation"):
        simulate(system, duration=10.0, step=0.01, perturbation=0.5)
    with pytest.raises(ConfigError, match="step"):
        simulate(system, duration=1.0, step=0.1)
    with pytest.raises(ConfigError, match="duration"):
        simulate(system, duration=-1.0, step=0.1)


def test_newton_failure_raises_numerical_error_with_the_settings():
    system = mixed_craft()
    with pytest.raises(NumericalError, match=r"Newton did not converge.*elements=2, step=0.01 s"):
        simulate(system, duration=2.0, elements=2, step=0.01, newton_tolerance=1e-30)
