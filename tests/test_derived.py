"""Derived physics of the core (spinstab.derived): closed forms and limit cases."""

import copy
import math
import tomllib

import numpy as np
import pytest

from spinstab.config import system_from_dict
from spinstab.derived import (axial_critical_spin_rates, axial_subcriticality, cantilever_eigenvalues,
                              equal_rod_classes, rigid_margin_matrix, rigid_nutation_frequency, rigid_nutation_root,
                              rod_frequency_scale)

CRAFT = tomllib.loads("""
name = "derived-test"
spin_rate = 1.0
[body]
mass = 450.0
inertia = [380.0, 380.0, 420.0]
[[rods]]
kind = "radial"
length = 20.0
mass_per_length = 0.05
bending_stiffness = 2.0
root = 1.0
tip_mass = 0.3
azimuth_deg = 0.0
[[rods]]
kind = "radial"
length = 20.0
mass_per_length = 0.05
bending_stiffness = 2.0
root = 1.0
tip_mass = 0.3
azimuth_deg = 180.0
[[rods]]
kind = "axial"
length = 4.0
mass_per_length = 0.8
bending_stiffness = 300.0
root = 0.9
direction = "+3"
tip_mass = 1.5
""")


def rigid(inertia, spin=2.0):
    return system_from_dict({"name": "rigid", "spin_rate": spin, "body": {"mass": 100.0, "inertia": inertia}})


def test_rigid_nutation_of_an_axisymmetric_body_is_the_euler_frequency():
    """Torque-free axisymmetric body: body-frame nutation W (I3 - I1) / I1, prograde when oblate."""
    s = rigid([380.0, 380.0, 420.0], spin=2.0)
    assert rigid_nutation_root(s) == pytest.approx(1j * 2.0 * 40.0 / 380.0, rel=1e-14)
    assert rigid_nutation_frequency(s) == pytest.approx(2.0 * 40.0 / 380.0, rel=1e-14)
    prolate = rigid([500.0, 500.0, 420.0], spin=2.0)
    assert rigid_nutation_frequency(prolate) == pytest.approx(-2.0 * 80.0 / 500.0, rel=1e-14)


def test_rigid_nutation_between_the_principal_inertias_diverges():
    """Spin about the intermediate axis: det K < 0, a real root W sqrt((I3-I1)(I2-I3)/(I1 I2))."""
    s = rigid([300.0, 500.0, 400.0], spin=1.5)
    expected = 1.5 * math.sqrt((400.0 - 300.0) * (500.0 - 400.0) / (300.0 * 500.0))
    assert rigid_nutation_root(s) == pytest.approx(expected, rel=1e-14)
    assert math.isnan(rigid_nutation_frequency(s))
    K = rigid_margin_matrix(s)
    np.testing.assert_allclose(K, [[100.0, 0.0], [0.0, -100.0]], atol=1e-12)


def test_cantilever_eigenvalues_without_tip_mass_are_the_classical_roots():
    np.testing.assert_allclose(cantilever_eigenvalues(0.0, 3), [1.8751040687, 4.6940911330, 7.8547574382],
                               atol=5e-11)


def test_cantilever_eigenvalues_match_the_published_clamped_free_roots():
    """beta_1 = 1.8751040687, beta_2 = 4.6940911330 (10 decimals as published)."""
    b = cantilever_eigenvalues(0.0, 2)
    assert abs(b[0] - 1.8751040687) < 5e-11 and abs(b[1] - 4.6940911330) < 5e-11


@pytest.mark.parametrize("beta", [0.0, 0.1, 1.0, 2.5, 100.0])
def test_cantilever_eigenvalues_solve_the_characteristic_equation_with_tip_mass(beta):
    """1 + cos L cosh L + beta L (cos L sinh L - sin L cosh L) = 0, one root per bracket.

    The residual divided by cosh L is at round-off (its derivative there is
    O(1 + beta L), the root exact to a few ulp), and none is skipped: the
    n-th root lies in ((n - 1) pi, n pi) for every beta >= 0 (n >= 2), between
    the clamped-free and the clamped-pinned (beta -> infinity) roots.
    """
    L = cantilever_eigenvalues(beta, 8)
    resid = (1.0 / np.cosh(L) + np.cos(L) + beta * L * (np.cos(L) * np.tanh(L) - np.sin(L)))
    assert np.all(np.abs(resid) < 1e-13 * (1.0 + beta * L))
    n = np.arange(2, 9)
    assert np.all(L[1:] > (n - 1) * np.pi) and np.all(L[1:] < n * np.pi)
    assert np.all(np.diff(L) > 0)


def test_axial_rod_is_critical_when_spinning_at_its_first_bending_frequency():
    """eps lambda_1^4 - 1 = (omega_1 / W)^2 - 1 vanishes at W = omega_1."""
    base = system_from_dict(copy.deepcopy(CRAFT))
    (fr,) = [f for f in base.rod_frames if f.rod.kind == "axial"]
    omega1 = cantilever_eigenvalues(fr.tip_mass_ratio, 1)[0] ** 2 * rod_frequency_scale(fr.rod)
    data = copy.deepcopy(CRAFT)
    data["spin_rate"] = omega1
    assert axial_subcriticality(system_from_dict(data))[2] == pytest.approx(0.0, abs=1e-12)
    assert axial_subcriticality(base)[2] == pytest.approx((omega1 / 1.0) ** 2 - 1.0, rel=1e-12)


def test_axial_critical_spin_is_the_first_bending_frequency_and_where_the_rod_turns_supercritical():
    # no tip mass: omega_1 = 1.8751040687^2 sqrt(EI / (mu l^4)) (clamped-free beam, the
    # textbook root of cos x cosh x = -1); at that spin rate the subcriticality vanishes
    data = copy.deepcopy(CRAFT)
    data["rods"][2]["tip_mass"] = 0.0
    system = system_from_dict(data)
    rod = system.rods[2]
    omega1 = 1.8751040687 ** 2 * math.sqrt(rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))
    assert list(axial_critical_spin_rates(system)) == [2]
    assert axial_critical_spin_rates(system)[2] == pytest.approx(omega1, rel=1e-10)
    data["spin_rate"] = axial_critical_spin_rates(system)[2]
    assert axial_subcriticality(system_from_dict(data))[2] == pytest.approx(0.0, abs=1e-12)


def test_equal_rods_are_grouped_and_a_different_stiffness_splits_them():
    assert equal_rod_classes(system_from_dict(copy.deepcopy(CRAFT))) == [[0, 1], [2]]
    data = copy.deepcopy(CRAFT)
    data["rods"][1]["bending_stiffness"] = 2.5
    assert equal_rod_classes(system_from_dict(data)) == [[0], [1], [2]]


def test_nutation_conversions_share_one_sign_convention():
    """The three native nutation types (exact, modal, fitted record) convert to the same signed
    frequency: > 0 prograde, < 0 retrograde, 0 divergent; the root is g + j |f|."""
    from types import SimpleNamespace

    from spinstab.results import Nutation

    exact_like = SimpleNamespace(frequency=0.3, growth_rate=-1e-3, direction="retrograde")
    n = Nutation.of(exact_like)
    assert n.signed_frequency == -0.3 and n.direction == "retrograde" and n.s == complex(-1e-3, 0.3)
    fit_like = SimpleNamespace(frequency=0.3, growth_rate=2e-3, direction="prograde", frequency_uncertainty=1e-5,
                               growth_rate_uncertainty=2e-6, message="nutation grows")
    n = Nutation.of(fit_like)
    assert n.signed_frequency == 0.3 and n.frequency_uncertainty == 1e-5 and n.note == "nutation grows"
    assert Nutation.of(SimpleNamespace(frequency=0.0, growth_rate=0.1, direction="divergent")).signed_frequency == 0.0
