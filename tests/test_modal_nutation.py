"""The nutation root near the stability limit: relative accuracy, damping, signs."""

import functools

import numpy as np
import pytest

from spinstab import Body, Rod, System, load_system, set_parameter
from spinstab.modal import ModalModel, critical_values

from conftest import EXAMPLES

PATH = "rods[*].bending_stiffness"
N = 16  # rod frequencies up to ~1e3 rad/s: the plain eigenvalues' noise is ~1e-12 rad/s


@functools.lru_cache(maxsize=None)
def prolate_limit():
    """Symmetric-hub case and the 16-mode model's own critical EI."""
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    res = critical_values(system, PATH, 100.0, 300.0, N, "cantilever", samples=5)
    assert len(res.critical) == 1
    return system, res.critical[0]


def nutation_at(rel, tau):
    system, EIc = prolate_limit()
    s = set_parameter(set_parameter(system, PATH, EIc * (1 + rel)), "rods[*].damping", tau)
    m = ModalModel(s, N)
    return m.nutation(), m.stability()


@pytest.mark.parametrize("rel", [-1e-6, -1e-8, 1e-8, 1e-6])
def test_growth_rate_proportional_to_damping_on_both_sides_of_the_limit(rel):
    nu1, st = nutation_at(rel, 0.01)
    nu2, _ = nutation_at(rel, 0.02)
    assert nu1.resolved and nu2.resolved
    assert st.stable is (rel > 0)
    if rel > 0:
        # stable side: nutation in the sense of the spin, damped (Kulla)
        assert nu1.signed_frequency > 0 and nu1.direction == "prograde" and nu1.growth_rate < 0
    else:
        # beyond the limit the nutation has reversed; damping now destabilises
        assert nu1.signed_frequency < 0 and nu1.direction == "retrograde" and nu1.growth_rate > 0
    assert nu2.growth_rate / nu1.growth_rate == pytest.approx(2.0, rel=1e-5)
    # the frequency is the undamped one to first order
    assert nu2.frequency == pytest.approx(nu1.frequency, rel=1e-5)


def test_growth_rate_scales_with_distance_to_the_limit():
    # symmetric hub: s ~ j W margin / I, growth ~ tau * margin^2: the refined values carry
    # physics down to a margin of 1e-7 kg m^2 (growth ~ 1e-13 1/s)
    g = {rel: nutation_at(rel, 0.01)[0] for rel in (1e-6, 1e-8)}
    assert g[1e-6].frequency / g[1e-8].frequency == pytest.approx(100.0, rel=1e-3)
    assert g[1e-6].growth_rate / g[1e-8].growth_rate == pytest.approx(100.0, rel=1e-3)


def test_refined_root_agrees_with_plain_eigenvalues_far_from_the_limit():
    nu, _ = nutation_at(1e-2, 0.01)
    assert abs(nu.s - nu.plain_s) < 1e-3 * abs(nu.s.real)


@pytest.mark.parametrize("rel", [-1e-12, 1e-12])
def test_unresolvable_growth_rate_is_not_reported(rel):
    nu, _ = nutation_at(rel, 0.01)
    # |Re s| ~ 1e-17 1/s is below the rounding bound: no sign is claimed
    assert nu.growth_rate is None and not nu.resolved
    assert abs(nu.s.real) <= nu.growth_rate_bound
    assert nu.growth_rate_bound < 1e-13
    # the frequency (3.6e-14 rad/s) is still above its bound, with the right sense
    assert np.sign(nu.signed_frequency) == np.sign(rel)
    assert nu.to_dict()["growth_rate"] is None


def unsymmetric(EI, tau):
    rods = tuple(Rod("radial", 6.0, 0.3, EI, root=0.8, azimuth_deg=a, damping=tau) for a in (0, 180))
    return System(1.2, Body(300.0, (320.0, 210.0, 270.0)), rods)


def test_unsymmetric_hub_diverges_between_the_limits_regardless_of_damping():
    # rods along axis 1 reduce only one diagonal element of K: one eigenvalue negative
    K = ModalModel(unsymmetric(40.0, 0.01), 8).margin_matrix()
    lam = np.linalg.eigvalsh(K)
    assert lam[0] < 0 < lam[1]
    rates = []
    for tau in (0.0, 0.01, 0.02):
        nu = ModalModel(unsymmetric(40.0, tau), 8).nutation()
        assert nu.frequency == 0.0 and nu.direction == "divergent" and nu.s.imag == 0.0 and nu.resolved
        rates.append(nu.growth_rate)
    assert rates[0] > 1e-3
    assert np.allclose(rates, rates[0], rtol=0.05)
    # undamped: +-sigma, the divergence rate agrees with the plain eigenvalues here
    m = ModalModel(unsymmetric(40.0, 0.0), 8)
    assert np.min(np.abs(m.poles() - rates[0])) < 1e-8 * rates[0]


def test_unsymmetric_hub_stable_side_growth_proportional_to_damping():
    K = ModalModel(unsymmetric(400.0, 0.01), 8).margin_matrix()
    assert np.linalg.eigvalsh(K)[0] > 0
    g = [ModalModel(unsymmetric(400.0, tau), 8).nutation() for tau in (0.005, 0.01)]
    assert g[0].direction == "prograde" and g[0].growth_rate < 0
    assert g[1].growth_rate / g[0].growth_rate == pytest.approx(2.0, rel=1e-2)
