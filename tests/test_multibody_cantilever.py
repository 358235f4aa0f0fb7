"""Rotating cantilever on a hub driven at constant spin vs the literature table.

the table of Hodges and Rutkowski, AIAA J. 1981; Wright, Smith,
Thresher and Wang, J. Appl. Mech. 1982): uniform clamped-free beam, zero hub
radius, frequencies in units of sqrt(EI / (mu l^4)) at the speed
lambda = W sqrt(mu l^4 / EI), flapwise (out of the rotation plane) modes 1-3
and the first in-plane (lead-lag) mode. This checks the centrifugal
stiffening of the exudyn cable model and the clamp, independently of the
hub dynamics (the hub's inertia is scaled by 1e9 and its centre held fixed).

Tolerances are the measured discretisation errors of 8 cable elements and
40 steps per period of the third flap mode (2e-6 to 3e-5 for the first flap
and lead-lag modes; the time step's period elongation dominates modes 2 and
3), with a factor 2 margin; the slow test checks the high-speed end of the
table with 16 elements.
"""

import pytest

from spinstab import Body, Rod, System
from spinstab.multibody.simulation import rod_frequencies

#: lambda: (flap 1, flap 2, flap 3, in-plane 1), Hodges & Rutkowski 1981
TABLE = {0: (3.516015, 22.034492, 61.697214, 3.516015), 1: (3.681647, 22.181011, 61.841763, 3.543236),
         2: (4.137320, 22.614922, 62.273184, 3.621797), 4: (5.585001, 24.273349, 63.966760, 3.897723),
         6: (7.360373, 26.809082, 66.683914, 4.263225), 8: (9.256838, 29.995382, 70.292962, 4.657150),
         10: (11.202328, 33.640366, 74.649295, 5.048975), 12: (13.170150, 37.603112, 79.614478, 5.427049)}


def cantilever(lam):
    # EI = mu = l = 1: frequencies come out directly in units of sqrt(EI / (mu l^4));
    # a heavy hub keeps the composite centre (the fixed point) at the root (r = -5e-10 m)
    W = max(lam, 1e-3)  # lambda = 0 as 1e-3 (shifts flap 1 by 1e-8)
    return System(spin_rate=float(W), body=Body(1e9, (1.0, 1.0, 1.0)),
                  rods=(Rod("radial", 1.0, 1.0, 1.0, root=0.0),), translation="fixed")


def check(lam, elements, tol):
    system = cantilever(lam)
    res = rod_frequencies(system, elements=elements)
    f1, f2, f3, e1 = TABLE[lam]
    flap, lag = res.out_of_plane, res.in_plane
    assert flap[0] == pytest.approx(f1, rel=tol[0])
    assert flap[1] == pytest.approx(f2, rel=tol[1])
    assert flap[2] == pytest.approx(f3, rel=tol[2])
    assert lag[0] == pytest.approx(e1, rel=tol[0])
    # inextensible beam with equal stiffness in both planes: w_in^2 = w_flap^2 - W^2
    W = system.spin_rate
    assert lag[0] ** 2 == pytest.approx(flap[0] ** 2 - W ** 2, rel=5 * tol[0])


@pytest.mark.parametrize("lam", [0, 2, 6])
def test_hodges_rutkowski_flap_and_lead_lag_table(lam):
    check(lam, 8, (6e-5, 4e-4, 3e-3))


@pytest.mark.slow
@pytest.mark.parametrize("lam", [4, 8, 10, 12])
def test_hodges_rutkowski_table_high_speed_16_elements(lam):
    check(lam, 16, (1e-4, 4e-4, 3e-3))


def test_axial_rod_decoupled_frequencies_are_the_cantilever_ones_shifted_by_the_spin():
    # a rod on the spin axis feels no centrifugal load: in inertial space it
    # vibrates at the non-rotating cantilever frequencies w_n in every plane,
    # seen from the spinning hub at w_n +/- W (eq. 20)
    W = 1.0
    system = System(spin_rate=W, body=Body(1e9, (1.0, 1.0, 1.0)),
                    rods=(Rod("axial", 1.0, 1.0, 1.0, root=0.0),), translation="fixed")
    res = rod_frequencies(system, elements=8, count=2)
    w1 = TABLE[0][0]
    for freqs in (res.out_of_plane, res.in_plane):
        assert freqs[0] == pytest.approx(w1 - W, rel=6e-5)
        assert freqs[1] == pytest.approx(w1 + W, rel=6e-5)
