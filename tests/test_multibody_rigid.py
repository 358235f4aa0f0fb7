"""Rigid limit of the multibody witness: very stiff rods (eps ~ 1e6).

Reference (impedance/DERIVATION.md, "Reference results and checks", linearised Euler equations of the rigid gyrostat with
the composite inertia tensor J and rotor momentum R): the body-frame nutation
frequency is ``W sqrt(det K / det J_t)`` with
``K = [[I3 - I1 + R/W, -I12], [-I12, I3 - I2 + R/W]]`` and ``J_t`` the
transverse block of J (for I12 = 0 this is the gyrostat formula
``sqrt((W(I3 - I1) + R)(W(I3 - I2) + R) / (I1 I2))``); prograde when K is
positive definite, retrograde when negative definite. Tolerance 1e-4
(impedance/DERIVATION.md, "Reference results and checks"); measured errors are 2e-6 to 7e-5, from the 1 % amplitude
(-1e-5, a nonlinear effect) and the time step.
"""

import math

import numpy as np
import pytest

from spinstab import Body, Rod, Rotor, System
from spinstab.multibody import simulate

STIFF = 1e9  # N m^2: eps ~ 1e6, rod frequencies ~ 3e3 W


def rigid_nutation(system):
    J = system.mass_properties.inertia
    W, R = system.spin_rate, system.rotor_momentum
    K = np.array([[J[2, 2] - J[0, 0] + R / W, -J[0, 1]], [-J[0, 1], J[2, 2] - J[1, 1] + R / W]])
    Jt = J[:2, :2]
    w = W * math.sqrt(np.linalg.det(K) / np.linalg.det(Jt))
    return w, ("prograde" if np.trace(K) > 0 else "retrograde")


def check(system, step=0.01, duration=25.0, rtol=1e-4, perturbation=0.01):
    w, direction = rigid_nutation(system)
    res = simulate(system, duration=duration, elements=2, step=step, perturbation=perturbation)
    nf = res.nutation
    assert nf.direction == direction
    assert nf.frequency == pytest.approx(w, rel=rtol)
    # undamped rigid body: no growth beyond the integrator's tiny dissipation
    assert abs(nf.growth_rate) < 1e-5 * w
    return nf, w


def test_rigid_limit_nutation_axisymmetric_four_booms():
    rods = tuple(Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=a) for a in (0, 90, 180, 270))
    system = System(spin_rate=2.0, body=Body(300.0, (200.0, 200.0, 260.0)), rods=rods)
    nf, _ = check(system)
    assert nf.ellipticity < 1e-3  # circular


def test_rigid_limit_nutation_unsymmetric_hub_with_product_of_inertia():
    # rods at 30/210 deg give I12 != 0; stiff axial rods add transverse inertia
    rods = (Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=30.0),
            Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=210.0),
            Rod("axial", 1.5, 1.0, STIFF, root=0.6, direction="+3"),
            Rod("axial", 1.5, 1.0, STIFF, root=-0.6, direction="-3"))
    system = System(spin_rate=2.0, body=Body(300.0, (200.0, 240.0, 300.0)), rods=rods)
    assert system.mass_properties.inertia[0, 1] != 0
    nf, _ = check(system)
    assert nf.ellipticity > 0.05  # unequal transverse inertias: elliptic


def test_rigid_limit_nutation_with_rotor_stabilising_a_prolate_hub():
    # minor-axis spinner made stable by the rotor's relative momentum R (Kulla eq. 25)
    rods = (Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=30.0),
            Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=210.0))
    system = System(spin_rate=2.0, body=Body(300.0, (220.0, 250.0, 200.0)), rods=rods,
                    rotors=(Rotor(150.0),))
    J = system.mass_properties.inertia
    assert J[2, 2] < J[1, 1]  # prolate about axis 2 without the rotor
    # K is nearly singular here (I3 - I2 + R/W = 34 of 277 kg m^2), which makes
    # the nonlinear amplitude shift of the frequency large (+2.3e-4 at 1 %
    # perturbation, measured): the linear limit is checked at 0.2 %
    check(system, step=0.005, perturbation=0.002)


def test_rigid_limit_retrograde_nutation_of_a_prolate_spinner():
    rods = (Rod("radial", 2.0, 1.0, STIFF, root=0.5, azimuth_deg=0.0),
            Rod("radial", 2.0, 1.0, STIFF, root=0.5, azimuth_deg=180.0))
    system = System(spin_rate=1.5, body=Body(300.0, (300.0, 320.0, 200.0)), rods=rods,
                    translation="fixed")
    nf, _ = check(system)
    assert nf.direction == "retrograde"


@pytest.mark.parametrize("inertia", [(2.0, 2.0, 4.0), (20.0, 20.0, 30.0)])
def test_rigid_limit_with_a_rotor_of_given_inertia_keeps_the_gyrostat_frequency(inertia):
    """rotors[i].inertia moves inertia between hub and rotor; the composite, and so the rigid
    gyrostat's nutation, is unchanged (the rotor's spin rate R / Ja, and the step, change)."""
    from spinstab.multibody.model import _rotor_split

    rods = (Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=0.0),
            Rod("radial", 3.0, 1.0, STIFF, root=0.8, azimuth_deg=180.0))
    system = System(spin_rate=2.0, body=Body(300.0, (200.0, 210.0, 260.0)), rods=rods,
                    rotors=(Rotor(40.0, inertia),))
    assert _rotor_split(system)[0][0][1] == inertia
    check(system, step=0.005, duration=15.0)
