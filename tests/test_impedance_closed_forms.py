"""Kulla's closed forms (impedance/closed_forms.py) against the general impedance machinery.

Each test names the equation it reproduces. Self-consistency checks (algebraic
identities, the same quantity by two exact routes) use round-off tolerances;
limits (cable eps -> 0, light rods mu -> 0) use tolerances derived from the
measured convergence rate, stated in each test.
"""

from __future__ import annotations

import numpy as np
import pytest

from spinstab.errors import ConfigError, NumericalError
from spinstab.impedance import closed_forms as cf
from spinstab.impedance.axial import axial_impedance, cantilever_eigenvalues, cantilever_response
from spinstab.impedance.figures import fig4_data, save_kulla_figures
from spinstab.impedance.model import ImpedanceModel, stability
from spinstab.impedance.radial import RadialRodSolver
from spinstab.system import Body, Rod, Rotor, System


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def stability_boundary(make, lo, hi, rtol=1e-5):
    """Parameter value where stability(make(p)).stable flips, between lo and hi.

    Bisection on the verdict of :func:`stability` down to a relative bracket
    width rtol, then one secant step on the margin through the two bracket
    ends (the margin is smooth across the boundary; for Model 2 it is linear
    in C, so the step is exact).
    """
    s_lo, s_hi = stability(make(lo)), stability(make(hi))
    assert s_lo.stable != s_hi.stable, "bracket does not contain the boundary"
    while hi - lo > rtol * abs(hi):
        mid = 0.5 * (lo + hi)
        s_mid = stability(make(mid))
        if s_mid.stable == s_hi.stable:
            hi, s_hi = mid, s_mid
        else:
            lo, s_lo = mid, s_mid
    return lo - s_lo.margin * (hi - lo) / (s_hi.margin - s_lo.margin)


def printed_f_functions(lam):
    """Eq. 20c exactly as printed (cosh/sinh form), for comparison."""
    ch, sh, c, s = np.cosh(lam), np.sinh(lam), np.cos(lam), np.sin(lam)
    d = ch * c + 1
    l4 = lam ** 4
    return (-lam * (ch * s - sh * c) / d + l4 / 3, lam ** 2 * sh * s / d - l4 / 2,
            -lam ** 3 * (ch * s + sh * c) / d + l4)


def principal_axis_system(tips: bool, translation: str, body_inertia=(50.0, 60.0, 90.0)):
    """Rods along +-1 (at height -0.6 m), +-2 (at height 0.5 m), +3 and -3 (unequal), a rotor.

    The pairs are balanced in the equatorial plane, so the composite centre
    of mass moves along 3 only (axial rods stay on the spin axis); every
    radial rod has h != 0 in Kulla's frame, and the h Z1 terms and the
    unequal axial rods couple rotation and translation.
    """
    t = (lambda m: m) if tips else (lambda m: 0.0)
    rods = (
        Rod("radial", 3.0, 0.5, 4.0, root=0.8, azimuth_deg=0.0, height=-0.6, tip_mass=t(0.3)),
        Rod("radial", 3.0, 0.5, 4.0, root=0.8, azimuth_deg=180.0, height=-0.6, tip_mass=t(0.3)),
        Rod("radial", 2.0, 0.4, 1.5, root=0.6, azimuth_deg=90.0, height=0.5, tip_mass=t(0.2)),
        Rod("radial", 2.0, 0.4, 1.5, root=0.6, azimuth_deg=270.0, height=0.5, tip_mass=t(0.2)),
        Rod("axial", 1.5, 0.3, 9.0, root=0.7, direction="+3", tip_mass=t(0.1)),
        Rod("axial", 1.0, 0.3, 5.0, root=-0.6, direction="-3"),
    )
    return System(spin_rate=1.5, body=Body(100.0, body_inertia), rods=rods, rotors=(Rotor(3.0),),
                  translation=translation)


# ---------------------------------------------------------------------------
# Eq. 27: cable booms
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("rho, beta, eps_min", [(0.2, 0.0, 1e-7), (0.5, 0.1, 1e-7), (1.0, 2.0, 1e-6)])
def test_eq27_cable_z1_z8_are_the_eps_to_zero_limit_of_eq9(rho, beta, eps_min):
    """RadialRodSolver's Z1, Z8 at s = 0 tend to eq. 27 like sqrt(eps) (root boundary layer).

    Measured relative errors at eps = 1e-7: 2.6e-3 (Z1) and 6.1e-4 (Z8) for
    rho = 0.2, beta = 0; 1.1e-3 and 4.6e-4 for rho = 0.5, beta = 0.1; at
    eps = 1e-6 for rho = 1, beta = 2 (heavy tip mass): 9.4e-4 and 4.9e-4.
    Fitted exponents over eps = 1e-2 .. eps_min: 0.463 .. 0.500.
    """
    eps = np.logspace(-2, np.log10(eps_min), int(round(-np.log10(eps_min))) - 1)
    Z = np.array([RadialRodSolver(e, rho, beta).z_integrals(0.0) for e in eps])
    assert np.abs(Z.imag).max() == 0.0
    err1 = np.abs(Z[:, 0].real / cf.cable_z1(rho, beta) - 1.0)
    err8 = np.abs(Z[:, 7].real / cf.cable_z8(rho, beta) - 1.0)
    assert np.all(np.diff(err1) < 0) and np.all(np.diff(err8) < 0)
    for err in (err1, err8):
        slope = np.polyfit(np.log(eps), np.log(err), 1)[0]
        assert 0.44 < slope < 0.52, slope
        # the last decades are in the asymptotic regime: err ~ c sqrt(eps), c stable to 2%
        c = err / np.sqrt(eps)
        assert abs(c[-1] / c[-2] - 1.0) < 0.02
    assert err1[-1] < 10 * np.sqrt(eps_min) and err8[-1] < 2 * np.sqrt(eps_min)


def test_eq27_cable_values_and_input_checks():
    # the printed forms at a hand-checked point: rho = 0.5, m/(mu l + m) = 1/3
    assert cf.cable_z1(0.5, 0.5) == pytest.approx(0.5 * (1 + 1 / 3) / 0.5, rel=1e-15)
    assert cf.cable_z8(0.5, 0.5) == pytest.approx(1 / 3 + 0.25 + (2 / 3 + 0.25) / 3, rel=1e-15)
    with pytest.raises(ConfigError):
        cf.cable_z1(0.0)
    with pytest.raises(ConfigError):
        cf.cable_z8(0.5, -1.0)


# ---------------------------------------------------------------------------
# Eq. 20c, 26b: F-functions, Z9..Z11
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("lam4", [0.3, 1.0, 1.9, 2.1, 5.0, 40.0, 1.5 + 0.8j, -2.5, 3j])
def test_eq20c_f_functions_equal_printed_form(lam4):
    """Series branch (|lambda^4| <= 2) and tanh form equal the printed cosh/sinh form.

    Tolerance: the printed form itself loses ~ -log10|lambda^4| digits for small
    lambda (the lam^4 terms cancel), so 1e-13 relative at |lambda^4| >= 0.3.
    """
    ours = np.array(cf.kulla_f_functions(lam4))
    ref = np.array(printed_f_functions(complex(lam4) ** 0.25))
    assert np.abs(ours - ref).max() <= 1e-13 * np.abs(ref).max() / min(1.0, abs(lam4))


def test_eq26b_z9_z10_z11_equal_static_cantilever_response():
    """Z9, Z10, Z11 (eq. 26b) = (Y2, Y1, Y0) of cantilever_response at kappa = 1/eps.

    At s = 0 the circular components have sigma = +/- i W, so both see
    kappa = -(sigma/W)^2 / eps = 1/eps = lambda^4 (eq. 20c with nu = W).
    Measured agreement <= 5e-15 relative.
    """
    for eps in (0.085, 0.1, 0.3, 0.99, 1.01, 10.0, 100.0, 1e4, 1e6, 1e-3):
        for rho in (0.0, 0.3, 1.5):
            z9, z10, z11 = cf.kulla_axial_z(eps, rho)
            Y = cantilever_response(1.0 / eps, eps, rho, 0.0)
            assert np.abs(Y.imag).max() <= 1e-13 * np.abs(Y).max()
            np.testing.assert_allclose([z11, z10, z9], Y.real, rtol=1e-12, atol=0)


def test_eq26b_pole_at_first_cantilever_root_1_over_beta1_4():
    """Z9 changes sign through a pole at eps = 1/beta1^4 = 0.0808907 (0.080891; scan: 0.0807)."""
    assert cf.BETA1 == pytest.approx(1.8751040687, abs=5e-11)  # the published root, 10 decimals
    assert 1 + np.cos(cf.BETA1) * np.cosh(cf.BETA1) == pytest.approx(0.0, abs=1e-14)
    assert cf.INV_BETA1_4 == pytest.approx(0.080891, abs=5e-7)  # the exact constant to 6 decimals
    # the printed 0.0807 is not the pole: Z9 is finite and negative there (supercritical side)
    assert abs(cf.KULLA_PRINTED_0807 / cf.INV_BETA1_4 - 1) > 2e-3
    above = cf.kulla_axial_z(cf.INV_BETA1_4 * (1 + 1e-7), 0.0)[0]
    below = cf.kulla_axial_z(cf.INV_BETA1_4 * (1 - 1e-7), 0.0)[0]
    assert above > 1e5 and below < -1e5
    assert cf.kulla_axial_z(cf.KULLA_PRINTED_0807, 0.0)[0] < 0


@pytest.mark.parametrize("beta", [1e-3, 0.7, 3.0])
def test_axial_z_integrals_with_tip_mass_equal_cantilever_response(beta):
    """Tip-mass extension of eq. 26b (own closed form: polynomial series / exp-trig basis).

    Measured agreement with cantilever_response <= 1.4e-14 relative (near the
    tip-mass rod's own pole, eps = 0.3, beta = 0.7, where |Z| ~ 30).
    """
    for eps in (0.085, 0.3, 1.0, 1.01, 10.0, 1e3, 1e6, 1e-3):
        for rho in (0.0, 0.4, 1.0):
            z = cf.axial_z_integrals(eps, rho, beta)
            Y = cantilever_response(1.0 / eps, eps, rho, beta).real
            np.testing.assert_allclose(z, Y[::-1], rtol=1e-12, atol=0)


def test_axial_z_integrals_without_tip_mass_equal_eq26b():
    for eps in (0.09, 0.5, 0.999, 1.001, 3.0, 1e2, 1e5):
        for rho in (0.0, 0.25, 2.0):
            np.testing.assert_allclose(cf.axial_z_integrals(eps, rho, 0.0), cf.kulla_axial_z(eps, rho),
                                       rtol=1e-13, atol=0)


# ---------------------------------------------------------------------------
# Eq. 20a: the printed axial-rod matrix
# ---------------------------------------------------------------------------

W_AX, EI_AX, MU_AX, L_AX, R_AX = 2.0, 3.0, 0.7, 1.3, 0.4
OMEGAS = [0.0, 0.3, 1.7, -2.5, 5.3, 1.7 + 0.4j, -0.2 - 1.1j]


def _axial_reference(omega, sign):
    eps = EI_AX / (W_AX ** 2 * MU_AX * L_AX ** 4)
    return axial_impedance(1j * omega, W_AX, eps, R_AX / L_AX, 0.0, 0.0, MU_AX * L_AX, L_AX, sign)


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("omega", OMEGAS)
def test_eq20a_printed_matrix_equals_axial_impedance(omega, sign):
    """Eq. 20a with j = the imaginary unit of s = j omega, p: nu = omega + W, m: nu = omega - W.

    No change of convention is needed (Kulla's xi = -i s does not enter eq. 20a);
    the one j lost in the scan (row M1, column c2) is restored. Off the axis
    (complex omega = -j s) too. Measured <= 4e-15 relative.
    """
    A = cf.kulla_axial_matrix(omega, W_AX, EI_AX, MU_AX, L_AX, R_AX, sign)
    B = _axial_reference(omega, sign)
    assert np.abs(A - B).max() <= 1e-13 * np.abs(B).max()


def test_eq20a_scan_lost_exactly_one_j():
    """As scanned, entry (M1, c2) = -G2m - G2p (no j): it then disagrees there and only there."""
    for omega in (0.3, 1.7, -2.5):
        A = cf.kulla_axial_matrix(omega, W_AX, EI_AX, MU_AX, L_AX, R_AX)
        scanned = A.copy()
        scanned[0, 4] = A[0, 4] / 1j
        B = _axial_reference(omega, 1)
        wrong = np.abs(scanned - B) > 1e-9 * np.abs(B).max()
        assert wrong[0, 4] and wrong.sum() == 1


def test_eq20a_superscripts_are_not_interchangeable():
    """Swapping m and p (equivalently W -> -W) gives a different matrix: the assignment is tested."""
    A = cf.kulla_axial_matrix(0.3, -W_AX, EI_AX, MU_AX, L_AX, R_AX)
    B = _axial_reference(0.3, 1)
    assert np.abs(A - B).max() > 0.1 * np.abs(B).max()


def test_eq20c_pole_at_cantilever_frequency_and_range_limits():
    """At nu = omega_1 (lambda = beta1) A_axi has a pole; out-of-range lambda raises."""
    f_near = cf.kulla_f_reduced(cf.BETA1 ** 4 * (1 + 1e-10))
    f_off = cf.kulla_f_reduced(cf.BETA1 ** 4 * 1.1)
    assert abs(f_near[2]) > 1e6 * abs(f_off[2])
    with pytest.raises(NumericalError):
        cf.kulla_f_reduced(700.0 ** 4)
    with pytest.raises(NumericalError):
        cf.kulla_f_reduced(np.inf)


# ---------------------------------------------------------------------------
# Eq. 26a, 28: rods along the principal axes
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("tips", [False, True])
def test_eq26a_rebuilt_matrix_equals_entries_of_A0(tips):
    """A_stab (eq. 26a) from the Z's equals the (M2, K1) x (Omega1, c2) block of A(0).

    axis = 1: the same form in the frame turned by 90 degrees, i.e. rows
    (-M1, K2), columns (Omega2, -c1). Measured <= 4.5e-16 relative.
    """
    system = principal_axis_system(tips, "free")
    A0 = ImpedanceModel(system).matrix(0.0)
    assert np.abs(A0.imag).max() < 1e-12 * np.abs(A0).max()
    A0 = A0.real
    ref2 = A0[np.ix_([1, 3], [0, 4])]
    ref1 = np.array([[-A0[0, 1], A0[0, 3]], [A0[4, 1], -A0[4, 3]]])
    for axis, ref in ((2, ref2), (1, ref1)):
        S = cf.stab_matrix(system, axis)
        np.testing.assert_allclose(S, ref, rtol=1e-12, atol=0)
        # the couplings are really there (h Z1 terms, unequal axial rods); units differ
        # (kg m/s vs kg m^2/s), so compare what they do: eliminating c2 shifts the margin
        # by S01^2 / |S11|, >= 1e-5 of it here, far above the 1e-12 tolerance
        assert S[0, 1] ** 2 / abs(S[1, 1]) > 1e-5 * abs(S[0, 0])


@pytest.mark.parametrize("translation", ["free", "fixed"])
@pytest.mark.parametrize("tips", [False, True])
def test_eq26a_schur_margin_equals_margin_matrix(tips, translation):
    """stab_margin (eq. 26a with c2 eliminated; eq. 28 when fixed) = diagonal of K; K diagonal."""
    system = principal_axis_system(tips, translation)
    K = ImpedanceModel(system).margin_matrix()
    assert abs(K[0, 1]) <= 1e-12 * np.abs(K).max()
    assert cf.stab_margin(system, 2) == pytest.approx(K[0, 0], rel=1e-12)
    assert cf.stab_margin(system, 1) == pytest.approx(K[1, 1], rel=1e-12)


def test_eq26a_determinant_sign_and_translation_stabilises():
    """det A_stab = W^2 |A22/W| K (Kulla: stable if the determinant is positive);
    freeing the translation adds a positive term to eq. 28."""
    for inertia in ((50.0, 60.0, 90.0), (80.0, 85.0, 60.0)):
        free = principal_axis_system(True, "free", inertia)
        fixed = principal_axis_system(True, "fixed", inertia)
        for axis in (1, 2):
            S = cf.stab_matrix(free, axis)
            W = free.spin_rate
            margin = cf.stab_margin(free, axis)
            assert np.linalg.det(S) == pytest.approx(W ** 2 * (-S[1, 1] / W) * margin, rel=1e-12)
            assert cf.stab_margin(free, axis) > cf.stab_margin(fixed, axis)
    # the prolate body is unstable, the oblate one stable, by both routes
    for inertia, verdict in (((50.0, 60.0, 90.0), True), ((80.0, 85.0, 60.0), False)):
        system = principal_axis_system(True, "free", inertia)
        assert (min(cf.stab_margin(system, 1), cf.stab_margin(system, 2)) > 0) == verdict
        assert stability(system).stable == verdict


@pytest.mark.parametrize("tips", [False, True])
def test_eq28_reduced_criterion_equals_fixed_translation_margin(tips):
    """Eq. 28 (origin fixed) = K of stability() with translation = "fixed", both axes."""
    for inertia in ((50.0, 60.0, 90.0), (80.0, 85.0, 60.0)):
        system = principal_axis_system(tips, "fixed", inertia)
        result = stability(system)
        assert cf.reduced_criterion(system, 2) == pytest.approx(result.margin_matrix[0, 0], rel=1e-12)
        assert cf.reduced_criterion(system, 1) == pytest.approx(result.margin_matrix[1, 1], rel=1e-12)
        assert (min(cf.reduced_criterion(system, 1), cf.reduced_criterion(system, 2)) >= 0) == result.stable


def test_eq26a_rejects_rods_off_the_principal_axes():
    # four rods at 45 + k 90 degrees: I12 = 0 and axis 3 principal, but not along the axes
    rods = tuple(Rod("radial", 2.0, 0.4, 1.5, root=0.6, azimuth_deg=a) for a in (45.0, 135.0, 225.0, 315.0))
    system = System(spin_rate=1.0, body=Body(10.0, (5.0, 5.0, 8.0)), rods=rods)
    with pytest.raises(ConfigError, match="principal axes"):
        cf.stab_matrix(system)
    with pytest.raises(ConfigError):
        cf.stab_matrix(principal_axis_system(False, "free"), axis=3)


# ---------------------------------------------------------------------------
# Eq. 29a, 29b: cable booms, origin fixed
# ---------------------------------------------------------------------------

def cable_system(eps, W=2.0, l=10.0, mu=0.05, root=5.0, tip=0.05, h=0.8):
    """Four radial cable-like booms (rho = 0.5, beta = 0.1), the +-2 pair at height h."""
    EI = eps * W ** 2 * mu * l ** 4
    rods = tuple(Rod("radial", l, mu, EI, root=root, azimuth_deg=az, tip_mass=tip,
                     height=h if az in (90.0, 270.0) else 0.0) for az in (0.0, 90.0, 180.0, 270.0))
    return System(spin_rate=W, body=Body(50.0, (30.0, 32.0, 45.0)), rods=rods, rotors=(Rotor(1.0),),
                  translation="fixed")


def test_eq29a_equals_eq28_with_the_cable_values_of_eq27():
    """Eq. 29a/29b (central-body parameters) = eq. 28 with eq. 27 (composite parameters)."""
    system = cable_system(1e-4)
    cz = system.mass_properties.center_of_mass[2]
    assert system.body.mass * cz ** 2 > 1e-2  # the hub's share of dI1 (eq. 29b) is tested
    for axis in (1, 2):
        assert cf.cable_boom_criterion(system, axis) == pytest.approx(
            cf.reduced_criterion(system, axis, z="cable"), rel=1e-13)


def test_eq29a_is_the_cable_limit_of_the_general_machinery():
    """K of stability() (fixed translation) tends to eq. 29a like sqrt(eps).

    The elastic reduction dK = (I3 - I1 + R/W) - K converges with the Z's;
    measured relative error of dK: 1.48e-2 at eps = 1e-4, 1.48e-3 at eps = 1e-6
    (1.48 sqrt(eps)); tolerance 2 sqrt(eps), and the error must fall by
    sqrt(100) = 10 +- 30% between the two eps.
    """
    errs = []
    for eps in (1e-4, 1e-6):
        system = cable_system(eps)
        K = stability(system).margin_matrix
        J = system.mass_properties.inertia
        R_W = system.rotor_momentum / system.spin_rate
        e = []
        for axis, k, I in ((2, K[0, 0], J[0, 0]), (1, K[1, 1], J[1, 1])):
            closed = cf.cable_boom_criterion(system, axis)
            rigid = J[2, 2] - I + R_W
            e.append(abs((k - closed) / (rigid - closed)))
        assert max(e) < 2 * np.sqrt(eps)
        errs.append(np.array(e))
    ratio = errs[0] / errs[1]
    assert np.all((ratio > 7) & (ratio < 13)), ratio


def test_eq29a_input_checks():
    with pytest.raises(ConfigError, match="radial cable booms only"):
        cf.cable_boom_criterion(principal_axis_system(False, "fixed"))


# ---------------------------------------------------------------------------
# Model 1: eq. 30, 31
# ---------------------------------------------------------------------------

def model1_system(EI, mu, W=1.0, m=2.0, l=1.0, r0=0.5, inertia=(40.0, 40.0, 60.0)):
    rods = (Rod("axial", l, mu, EI, root=r0, direction="+3", tip_mass=m),
            Rod("axial", l, mu, EI, root=-r0, direction="-3", tip_mass=m))
    return System(spin_rate=W, body=Body(100.0, inertia), rods=rods)


def test_model1_eq30_stability_limit_from_bisection_on_stability():
    """Light axial rods with tip masses = Model 1 (spring k = 3 EI / l^3, a = r0 + l).

    The critical omega_n^2/W^2 found on stability() tends to eq. 30 linearly in
    the rod-to-tip mass ratio mu l / m (the rod's own inertia and load);
    measured relative error 4.07e-4 at mu l/m = 1e-3 and 4.07e-6 at 1e-5.
    Tolerance: mu l / m, and the error must fall by 100 +- 5%.
    """
    m, l, r0, W = 2.0, 1.0, 0.5, 1.0
    errors = []
    for ratio in (1e-3, 1e-5):
        mu = ratio * m / l
        J = model1_system(1.0, mu).mass_properties.inertia
        expected = float(cf.model1_critical_frequency_ratio(J[0, 0], J[2, 2], m, r0 + l))
        EI_c = stability_boundary(lambda EI: model1_system(EI, mu), 0.1, 100.0)
        found = 3 * EI_c / (m * l ** 3) / W ** 2
        errors.append(abs(found / expected - 1))
        assert errors[-1] < ratio
    assert errors[0] / errors[1] == pytest.approx(100, rel=0.05)


def test_model1_eq30_with_leads_critical_values():
    """The same limit by spinstab.impedance.limits.critical_values on rods[*].bending_stiffness.

    mu l / m = 1e-5; measured relative error 4.07e-6 (as by bisection).
    """
    from spinstab.impedance.limits import critical_values

    m, l, r0, mu = 2.0, 1.0, 0.5, 2e-5
    system = model1_system(1.0, mu)
    J = system.mass_properties.inertia
    expected = float(cf.model1_critical_frequency_ratio(J[0, 0], J[2, 2], m, r0 + l))
    result = critical_values(system, "rods[*].bending_stiffness", 0.1, 100.0)
    assert len(result.critical) == 1 and result.stable_intervals == [[result.critical[0], 100.0]]
    found = 3 * result.critical[0] / (m * l ** 3)
    assert found == pytest.approx(expected, rel=mu * l / m)


def test_eq31_is_eq30_in_the_notation_of_ref1():
    I1, I3, m, a = 47.0, 62.0, 1.5, 1.2
    A = I1 - 2 * m * a * a
    R1, C = 2 * m * a * a / A, I3
    assert cf.model1_critical_frequency_ratio_ref1(C / A, R1) == pytest.approx(
        cf.model1_critical_frequency_ratio(I1, I3, m, a), rel=1e-14)
    x = 1 / cf.model1_critical_frequency_ratio(I1, I3, m, a)  # W^2/omega_n^2 at the limit
    assert cf.model1_critical_c_over_a(R1, x) == pytest.approx(C / A, rel=1e-13)


def test_model1_prolate_body_has_no_stabilising_spring():
    """I3 < I1: eq. 30 gives no limit (inf); stability() is unstable for sub- and supercritical springs."""
    inertia = (60.0, 60.0, 40.0)
    J = model1_system(1.0, 2e-5, inertia=inertia).mass_properties.inertia
    assert cf.model1_critical_frequency_ratio(J[0, 0], J[2, 2], 2.0, 1.5) == np.inf
    verdicts = [stability(model1_system(EI, 2e-5, inertia=inertia)) for EI in (0.3, 0.6, 0.8, 3.0, 30.0)]
    assert not any(v.stable for v in verdicts)
    assert verdicts[0].supercritical_rods and not verdicts[-1].supercritical_rods


# ---------------------------------------------------------------------------
# Model 2: eq. 32-34
# ---------------------------------------------------------------------------

def model2_system(C, spin_over_omega1_sq, rho, A=40.0, l=2.0, mu=0.5, W=1.0):
    EI = W ** 2 * mu * l ** 4 / (cf.BETA1 ** 4 * spin_over_omega1_sq)  # omega_1 = beta1^2 sqrt(EI/(mu l^4))
    r = rho * l
    rods = (Rod("axial", l, mu, EI, root=r, direction="+3"), Rod("axial", l, mu, EI, root=-r, direction="-3"))
    return System(spin_rate=W, body=Body(100.0, (A, A, C)), rods=rods)


@pytest.mark.parametrize("rho, x", [(0.0, 0.2), (0.0, 0.6), (0.0, 0.9), (0.4, 0.2), (0.4, 0.6)])
def test_model2_eq34_boundary_matches_stability(rho, x):
    """Critical C/A of eq. 34 (exact 1/beta1^4 = 0.0808907) = boundary of stability().

    Measured agreement <= 7e-16 relative; tolerance 1e-10. With the scan's
    0.0807 the boundary moves by 4.4e-5 (x = 0.2) to 8.5e-3 (x = 0.9), which
    this test resolves: the printed constant is a misprint/rounding.
    """
    A, l, mu = 40.0, 2.0, 0.5
    R2 = 2 * mu * l ** 3 * (1 / 3 + rho + rho ** 2) / A
    expected = float(cf.model2_critical_c_over_a(R2, rho, x))
    printed = float(cf.model2_critical_c_over_a(R2, rho, x, cf.KULLA_PRINTED_0807))
    C_c = stability_boundary(lambda C: model2_system(C, x, rho, A, l, mu), A * 1.0001, 2 * A)
    assert C_c / A == pytest.approx(expected, rel=1e-10)
    assert abs(printed / expected - 1) > 1e4 * 1e-10 * 0.4


def test_model2_eq32_equals_eq34():
    A, l, mu, rho, x = 40.0, 2.0, 0.5, 0.3, 0.7
    C = 55.0
    system = model2_system(C, x, rho, A, l, mu)
    J = system.mass_properties.inertia
    R2 = 2 * mu * l ** 3 * (1 / 3 + rho + rho ** 2) / A
    assert J[0, 0] == pytest.approx(A * (1 + R2), rel=1e-14)  # eq. 33: I1 = A (1 + R2)
    eps = system.rod_frames[0].epsilon
    margin = cf.model2_margin(J[0, 0], J[2, 2], mu, l, rho * l, eps)
    assert margin / A == pytest.approx(cf.model2_criterion(C / A, R2, rho, x), rel=1e-13)
    # eq. 32 is eq. 28 for the pair, and the symmetric pair decouples translation
    assert margin == pytest.approx(stability(system).margin_matrix[0, 0], rel=1e-12)


def test_model2_supercritical_rods_unstable_although_eq34_is_positive():
    """Beyond W = omega_1 Z9 < 0 and eq. 34 says stable; the rods are supercritical (impedance/DERIVATION.md, "Reference results and checks")."""
    x, rho, A = 1.02, 0.0, 40.0
    system = model2_system(1.5 * A, x, rho, A)
    R2 = 2 * 0.5 * 2.0 ** 3 / 3 / A
    assert cf.model2_criterion(1.5, R2, rho, x) > 0
    result = stability(system)
    assert result.margin > 0 and not result.stable and result.supercritical_rods == [0, 1]
    assert cf.model2_critical_c_over_a(R2, rho, x) == np.inf


def test_fig4_models_agree_and_meet_the_rigid_limit():
    """Fig. 4: both boundaries start at C/A - 1 = R (rigid) and stay within 3% (Kulla: 'good agreement')."""
    x, m1, m2 = fig4_data(r_values=(0.1, 0.2), rho=0.0, points=50)
    np.testing.assert_allclose(m1[:, 0], [0.1, 0.2], rtol=1e-15)
    np.testing.assert_allclose(m2[:, 0], [0.1, 0.2], rtol=1e-15)
    ratio = m2 / m1
    assert np.all((ratio > 0.97) & (ratio <= 1.0))
    assert np.all(np.diff(m1, axis=1) > 0) and np.all(np.diff(m2, axis=1) > 0)


# ---------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------

def test_save_kulla_figures_writes_fig4_to_fig7(tmp_path):
    paths = save_kulla_figures(tmp_path / "figs", points=5)
    assert [p.name for p in paths] == ["fig4.png", "fig5.png", "fig6.png", "fig7.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


# ---------------------------------------------------------------------------
# The general machinery near a stability boundary
# ---------------------------------------------------------------------------

def test_margin_matrix_is_exact_arbitrarily_close_to_the_eq34_boundary():
    """K00 = C - C_crit exactly for Model 2 (eq. 32 is linear in C), down to 1e-10 of C.

    (margin_matrix once refused |K| < ~1e-6 kg m^2 here, 'A(0) is not real'; fixed in fa81704.)
    """
    A, rho, x = 40.0, 0.0, 0.6
    R2 = 2 * 0.5 * 2.0 ** 3 / 3 / A
    C = A * float(cf.model2_critical_c_over_a(R2, rho, x))
    for d in (1e-6, 1e-8, 1e-10):
        margin = stability(model2_system(C * (1 + d), x, rho, A)).margin
        assert margin == pytest.approx(C * d, rel=1e-4)


def test_model2_eq34_with_leads_critical_values():
    """Eq. 34's boundary by spinstab.impedance.limits.critical_values on body.inertia[2]."""
    from spinstab.impedance.limits import critical_values

    A, rho, x = 40.0, 0.4, 0.6
    R2 = 2 * 0.5 * 2.0 ** 3 * (1 / 3 + rho + rho ** 2) / A
    expected = A * float(cf.model2_critical_c_over_a(R2, rho, x))
    result = critical_values(model2_system(50.0, x, rho, A), "body.inertia[2]", 1.0001 * A, 1.99 * A)
    assert len(result.critical) == 1
    assert result.critical[0] == pytest.approx(expected, rel=1e-11)
    assert result.stable_intervals == [[result.critical[0], 1.99 * A]]
