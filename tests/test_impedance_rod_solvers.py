"""The rod kernels of the exact model: radial (ultraspherical, eq. 9/17) and axial (closed form, eq. 20).

Literature checks keep the source's printed digits; self-consistency checks are tight.
"""

import numpy as np
import pytest

from spinstab.impedance import ultraspherical as us
from spinstab.impedance.axial import cantilever_eigenvalues, cantilever_response
from spinstab.impedance.radial import ROUNDOFF_FLOOR, TAIL_TOLERANCE, RadialRodSolver, _operators

from spinstab.literature import ROTATING_CANTILEVER_TABLE  # Hodges & Rutkowski 1981


@pytest.mark.parametrize("speed", sorted(ROTATING_CANTILEVER_TABLE))
def test_hodges_rutkowski_rotating_cantilever_table(speed):
    flap1, flap2, flap3, lag1 = ROTATING_CANTILEVER_TABLE[speed]
    eps = 1.0 / speed ** 2 if speed else 1e10  # speed 0: a non-rotating rod (eps -> infinity)
    solver = RadialRodSolver(eps, 0.0, 0.0)
    unit = np.sqrt(eps)  # omega/W * sqrt(eps) = omega / sqrt(EI/(mu l^4))
    flap = solver.decoupled("meridian", 3) / unit
    lag = solver.decoupled("equatorial", 1) / unit
    # every printed digit: half a unit of the sixth decimal
    np.testing.assert_allclose(flap, [flap1, flap2, flap3], rtol=0, atol=5e-7)
    np.testing.assert_allclose(lag, [lag1], rtol=0, atol=5e-7)


@pytest.mark.parametrize("rho,beta", [(0.0, 0.0), (0.4, 0.0), (0.3, 0.7)])
def test_inplane_frequency_squared_is_flap_minus_spin_squared(rho, beta):
    # exact for an inextensible beam with equal stiffness in both planes
    solver = RadialRodSolver(0.05, rho, beta)
    flap = solver.decoupled("meridian", 3)
    lag = solver.decoupled("equatorial", 3)
    np.testing.assert_allclose(lag ** 2, flap ** 2 - 1.0, rtol=1e-11)


def test_cantilever_tip_mass_eigenvalues_non_rotating_limit():
    # beta = 0: the classical 1.8751040687, 4.6940911330, 7.8547574382; a heavy tip mass
    # (beta = 1) has lambda_1 = 1.2479 (Blevins, Formulas for natural frequency, table 8-8)
    np.testing.assert_allclose(cantilever_eigenvalues(0.0, 3), [1.8751040687, 4.6940911330, 7.8547574382],
                               rtol=1e-10)
    assert cantilever_eigenvalues(1.0, 1)[0] == pytest.approx(1.24792, abs=1e-5)
    # the radial solver with eps -> infinity has the same (non-rotating) frequencies with tip mass
    solver = RadialRodSolver(1e8, 0.2, 1.0)
    np.testing.assert_allclose(solver.decoupled("meridian", 2) / np.sqrt(1e8),
                               cantilever_eigenvalues(1.0, 2) ** 2, rtol=1e-7)


@pytest.mark.parametrize("p", [0.0, 0.7j, 2.5j, 0.3 + 1.1j])
def test_maxwell_betti_reciprocity_of_the_deflection_integrals(p):
    # <v**> = <(rho+x) v*>, i.e. Z2 = Z3 and Z6 = Z7: the operator of eq. 9 is self-adjoint
    # in the mass-weighted inner product, with the tip mass (Betti's reciprocal theorem)
    Z = RadialRodSolver(0.02, 0.3, 0.4, tau_w=0.05).z_integrals(p)
    assert Z[1] == pytest.approx(Z[2], rel=1e-12)
    assert Z[5] == pytest.approx(Z[6], rel=1e-12)


@pytest.mark.parametrize("eps", [1.0, 1e-2, 1e-4, 1e-6])
def test_radial_spectral_solution_n_vs_2n_converges_to_1e10(eps):
    solver = RadialRodSolver(eps, 0.25, 0.1, tau_w=0.02)
    p = np.array([0.0, 0.9j, 0.2 + 1.7j])
    for shift in (1.0, 0.0):
        n = solver.coefficients_needed(2.0, shift)
        a1, g1 = solver._solve_n(n, p, shift)
        a2, g2 = solver._solve_n(2 * n, p, shift)
        z1, z2 = g1 @ a1, g2 @ a2
        np.testing.assert_allclose(z1, z2, rtol=1e-10, atol=1e-12)


def test_ultraspherical_stays_accurate_where_collocation_loses_digits():
    """The root boundary layer of a nearly cable-like rod needs hundreds of coefficients.

    The plain fourth power of the Chebyshev collocation matrix (norm ~ n^8) loses digits
    as n grows; the ultraspherical formulation of the same problem does not.
    """
    eps, rho = 1e-6, 0.5
    # reference: ultraspherical with 512 and 1024 coefficients agree to ~1e-14
    solver = RadialRodSolver(eps, rho, 0.0)
    ref = [(g @ a)[0, 0, 0].real for a, g in (solver._solve_n(n, np.zeros(1), 1.0) for n in (512, 1024))]
    assert abs(ref[0] - ref[1]) < 1e-13

    def collocation(n):
        x, D = _cheb(n)
        Dx = 2 * D  # on [0, 1]
        D2, D4 = Dx @ Dx, np.linalg.matrix_power(Dx, 4)
        T = rho * (1 - x) + 0.5 * (1 - x ** 2)
        L = eps * D4 - np.diag(T) @ D2 + np.diag(rho + x) @ Dx - np.eye(n + 1)
        b = np.ones(n + 1)
        # boundary rows: v(0) = v'(0) = 0 at x = 0 (last node), v''(1) = v'''(1) = 0 (first node)
        L[-1], b[-1] = np.eye(n + 1)[-1], 0
        L[-2], b[-2] = Dx[-1], 0
        L[0], b[0] = D2[0], 0
        L[1], b[1] = (D2 @ Dx)[0], 0
        v = np.linalg.solve(L, b)
        w = _clenshaw_curtis(n)
        return w @ v

    err_colloc = abs(collocation(256) - ref[1])
    us_256 = (solver._solve_n(256, np.zeros(1), 1.0))
    err_us = abs((us_256[1] @ us_256[0])[0, 0, 0].real - ref[1])
    assert err_us < 1e-12
    assert err_colloc > 1e3 * err_us


def _cheb(n):
    """Trefethen's cheb on [0, 1] (x decreasing from 1 to 0)."""
    t = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.hstack([2, np.ones(n - 1), 2]) * (-1) ** np.arange(n + 1)
    X = np.tile(t, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1 / c) / (dX + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    return (t + 1) / 2, D


def _clenshaw_curtis(n):
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    for k in range(1, n // 2):
        v -= 2 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
    v -= np.cos(n * theta[1:-1]) / (n * n - 1) if n % 2 == 0 else 0
    w[0] = w[-1] = 1 / (n * n - 1) if n % 2 == 0 else 1 / (n * n)
    w[1:-1] = 2 * v / n
    return w / 2  # [0, 1]


def _axial_spectral(kappa, eps_t, rho, beta, n=64):
    """Axial-rod ODE eps~ y'''' + q y = F (q = -kappa eps~) by the ultraspherical method."""
    q = -kappa * eps_t
    left, right = us.boundary_rows(n)
    L = eps_t * us.derivative(4, n).toarray() + q * us.conversion_chain(0, 4, n).toarray()
    A = np.vstack([left[0], left[1], right[2], eps_t * right[3] - beta * q * right[0], L[: n - 4]])
    S = us.conversion_chain(0, 4, n)
    w = us.integration_weights(n)
    out = []
    for F in ([1.0], [rho, 1.0]):
        f = us.chebyshev_coefficients_of_polynomial(F, n)
        rhs = np.concatenate([[0, 0, 0, -beta * sum(F)], (S @ f)[: n - 4]])
        out.append(np.linalg.solve(A.astype(complex), rhs.astype(complex)))
    g0 = (w + beta * right[0]) / (1 + beta)
    g1 = (us.multiplication(0, n, [rho, 1.0]).T @ w + beta * (1 + rho) * right[0]) / (1 + beta)
    return np.array([g0 @ out[0], g1 @ out[0], g1 @ out[1]])


@pytest.mark.parametrize("kappa", [1e-6, 0.3, 4.0, 30.0, -12.0, 200.0 + 50.0j, 3000.0])
@pytest.mark.parametrize("beta", [0.0, 0.6])
def test_axial_closed_form_matches_independent_spectral_solution(kappa, beta):
    # both branches of the closed form (power series below |kappa|^(1/4) = 1.5, bounded
    # exponentials above), with tip mass and a complex (damped) eps~
    eps_t, rho = 0.7 * (1 + 0.05j), 0.35
    closed = cantilever_response(kappa, eps_t, rho, beta)
    spectral = _axial_spectral(kappa, eps_t, rho, beta)
    np.testing.assert_allclose(closed, spectral, rtol=1e-11)


def test_operators_do_not_depend_on_eps_and_are_cached():
    a = _operators(0.25, 0.1, 32)
    assert _operators(0.25, 0.1, 32) is a and not a[0].flags.writeable


@pytest.mark.parametrize("rho,beta", [(0.0, 0.0), (0.05, 0.3), (-0.2, 1.0)])
@pytest.mark.parametrize("n", [8, 28, 84, 152, 2048])
def test_operators_sliced_from_one_build_equal_the_n_coefficient_build_bit_for_bit(rho, beta, n):
    # the ODE rows of eq. 9 built directly with n coefficients (Olver-Townsend: D4 y^(4),
    # -S_24 T D2 y'', S_14 (rho + x) D1 y', S_04 c y = S_04 F) against the operators
    # sliced from one build with MAX_COEFFICIENTS coefficients
    tension = [rho + 0.5 + beta * (1 + rho), -rho, -0.5]
    S = us.conversion_chain(0, 4, n)
    Q = (-us.conversion_chain(2, 4, n) @ us.multiplication(2, n, tension) @ us.derivative(2, n)
         + us.conversion_chain(1, 4, n) @ us.multiplication(1, n, [rho, 1.0]) @ us.derivative(1, n)).toarray()
    f = np.stack([us.chebyshev_coefficients_of_polynomial([1.0], n),
                  us.chebyshev_coefficients_of_polynomial([rho, 1.0], n)], axis=1)
    P_, Q_, R_, rhs, g = _operators(rho, beta, n)
    assert np.array_equal(P_[4:], us.derivative(4, n).toarray()[:n - 4])
    assert np.array_equal(Q_[4:], Q[:n - 4])
    assert np.array_equal(R_[4:], S.toarray()[:n - 4])
    assert np.array_equal(rhs[4:], (S @ f)[:n - 4])
    w = us.integration_weights(n)
    _, right = us.boundary_rows(n)
    g1 = (us.multiplication(0, n, [rho, 1.0]).T @ w + beta * (1 + rho) * right[0]) / (1 + beta)
    assert np.array_equal(g[1], g1)


def test_unresolvable_cable_limit_is_refused_not_answered():
    # below the documented eps the root boundary layer cannot be resolved with 2048
    # coefficients: a NumericalError that says so, never a silently wrong Z
    from spinstab.errors import NumericalError
    from spinstab.impedance.radial import MIN_EPSILON

    with pytest.raises(NumericalError, match="boundary layer"):
        RadialRodSolver(MIN_EPSILON * 1e-4, 0.05, 0.0).z_integrals(0.0)


@pytest.mark.parametrize("eps,rho,beta", [(0.0853, 0.16, 0.16), (1e-3, 0.1, 0.0), (2.0, 0.0, 1.5)])
def test_schur_batch_solution_equals_one_lu_per_point(eps, rho, beta, monkeypatch):
    # self-consistency: the batched undamped path (one Schur factorisation of M^-1 R) gives
    # the deflection integrals of the direct solves, on and off the imaginary axis and in
    # both planes; only next to a pole (a decoupled frequency) do both lose digits
    import spinstab.impedance.radial as radial

    p = np.concatenate([1j * np.linspace(0.01, 6.0, 200), np.linspace(0.01, 6.0, 50), [0.3 + 0.4j]])
    solver = RadialRodSolver(eps, rho, beta)
    # (the Schur path is the fallback of the undamped modal expansion: tested without it)
    monkeypatch.setattr(radial.RadialRodSolver, "_modal", lambda self, n: None)
    # complex batch (complex Schur form), and the imaginary and real axes alone (c real:
    # the real Schur form, real arithmetic)
    batched = np.concatenate([solver.z_integrals(p), solver.z_integrals(p[:200]), solver.z_integrals(p[200:250])])
    assert any(isinstance(k, tuple) and k[1] == "real" for k in solver._schur)  # the real form was used
    p = np.concatenate([p, p[:250]])
    monkeypatch.setattr(radial, "SCHUR_MIN_POINTS", 10 ** 9)
    direct = RadialRodSolver(eps, rho, beta).z_integrals(p)
    poles = np.concatenate([RadialRodSolver(eps, rho, beta).decoupled(plane, 6)
                            for plane in ("meridian", "equatorial")])
    off = np.min(np.abs(np.abs(p)[:, None] - poles[None, :]), axis=1) > 1e-2 * np.abs(p) + 1e-3
    rel = np.abs(batched - direct).max(axis=1) / np.abs(direct).max(axis=1)
    assert off.sum() > 400
    # measured: max 1.4e-12, median <= 2.6e-14; the direct solves themselves differ by up to
    # 1e-12 between n and 2n coefficients at these points (round-off, not resolution)
    assert rel[off].max() < 5e-12
    assert np.median(rel) < 1e-13


def test_damped_decoupled_frequency_is_continued_from_its_own_undamped_mode():
    # the six-rod benchmark rod at W = 0.2 rad/s: second flap mode 40.8 W with tau W = 0.002
    # (real part -tau omega^2 / 2 = 0.33 rad/s); a secant solve at full damping from j omega
    # alone lands on another mode (it found 118 W), the continuation in damping does not.
    # First order in tau: p = j w - tau_w w^2 / 2, w = omega / W (the rod's centrifugal
    # stiffness is undamped, so only to ~10% in the real part)
    eps, rho, beta, tau_w = 30.0 / (0.2 ** 2 * 0.25 * 5.0 ** 4), 0.8 / 5.0, 0.2 / 1.25, 0.01 * 0.2
    solver = RadialRodSolver(eps, rho, beta, tau_w)
    for w in RadialRodSolver(eps, rho, beta).decoupled("meridian", 3):
        p = solver.damped_pole(w, "meridian")
        assert abs(p.imag - w) < 1e-2 * w
        assert p.real == pytest.approx(-tau_w * w ** 2 / 2, rel=0.1)


@pytest.mark.parametrize("eps,rho,beta", [(19.2, 0.16, 0.0), (0.0257, 0.14, 0.1), (4e-5, 0.05, 0.0)])
def test_coefficient_count_is_within_1p5x_of_the_smallest_that_verifies(eps, rho, beta):
    # the verified count n agrees with 2n to TAIL_TOLERANCE (checked here independently of
    # the loop that chose it), and is at most 1.5x (plus rounding) the smallest multiple of
    # 4 that does: a power-of-2 ladder had used 64 where 28 verify (8x the solve cost)
    import spinstab.impedance.radial as radial

    solver = RadialRodSolver(eps, rho, beta)
    test = np.array([0.0, 4.0 * np.exp(1j * (0.5 * np.pi - 0.1))])

    def diff(n):
        (a, g), (a2, g2) = solver._solve_n(n, test, 0.0), solver._solve_n(2 * n, test, 0.0)
        z1, z2 = g @ a, g2 @ a2
        scale = np.maximum(np.abs(z2).max(axis=(1, 2)), 1.0 / (1.0 + np.abs(test) ** 2))[:, None, None]
        return float(np.max(np.abs(z1 - z2) / scale))

    n = solver.coefficients_needed(4.0, 0.0)
    assert diff(n) <= radial.TAIL_TOLERANCE
    smallest = next(m for m in range(8, n + 1, 4) if diff(m) <= radial.TAIL_TOLERANCE)
    assert n <= 1.5 * smallest + 4


def test_decoupled_near_refines_estimates_to_the_eigensolver_frequencies():
    # self-consistency: the sweep path (Halley from estimates 3% off) gives the frequencies of
    # the eigensolver path to round-off; estimates too far off fall back to that path
    solver = RadialRodSolver(0.0853, 0.16, 0.16)
    for plane in ("meridian", "equatorial"):
        ref = RadialRodSolver(0.0853, 0.16, 0.16).decoupled(plane, 3)
        near = solver.decoupled_near(ref * np.array([1.03, 0.97, 1.02]), plane)
        np.testing.assert_allclose(near, ref, rtol=1e-13)
        far = RadialRodSolver(0.0853, 0.16, 0.16).decoupled_near(ref * np.array([1.0, 2.5, 1.0]), plane)
        np.testing.assert_allclose(far, ref, rtol=1e-13)


def test_refine_poles_from_close_estimates_reproduces_the_damping_continuation():
    # self-consistency: the sweep's vectorised refinement (both planes in one solve, from
    # estimates 1e-6 off) lands on the damped decoupled roots that damped_pole continues
    # from the undamped frequencies in damping steps
    solver = RadialRodSolver(0.0853, 0.16, 0.16, 0.015)
    planes = [pl for pl in ("meridian", "equatorial") for _ in range(3)]
    ref = np.array([solver.damped_pole(w, pl) for pl in ("meridian", "equatorial") for w in solver.decoupled(pl, 3)])
    p, ok = RadialRodSolver(0.0853, 0.16, 0.16, 0.015).refine_poles(ref * (1 + 1e-6), planes)
    assert ok.all()
    np.testing.assert_allclose(p, ref, rtol=1e-14)


def test_both_planes_in_one_batched_solve_equal_the_per_plane_solves(monkeypatch):
    # self-consistency: one LAPACK call for both planes instead of two, the matrices formed as
    # one product (summed in another order: equal to round-off)
    p = np.array([0.3 + 2.0j, 0.01 + 0.7j, -0.2 + 3.1j])
    solver = RadialRodSolver(0.0853, 0.16, 0.16, 0.015)
    assert solver._solve_both(p) is not None
    both = solver.z_integrals(p)
    monkeypatch.setattr(RadialRodSolver, "_solve_both", lambda self, p: None)
    np.testing.assert_allclose(both, RadialRodSolver(0.0853, 0.16, 0.16, 0.015).z_integrals(p), rtol=1e-13)


@pytest.mark.parametrize("eps,rho,beta,tau_w", [(0.0853, 0.16, 0.16, 0.015), (1e-3, 0.1, 0.0, 0.05),
                                                (2.0, 0.0, 1.5, 0.04), (0.0853, 0.16, 0.16, 0.3)])
def test_damped_pole_from_the_first_order_estimate_equals_the_damping_continuation(eps, rho, beta, tau_w, monkeypatch):
    # self-consistency: one secant solve at full damping from j nu + tau_w dp/dtau (dp/dtau
    # from the undamped rod's null vectors) lands on the damped root that the continuation in
    # damping steps reaches (where the second-order term is not small, it falls back to that)
    import spinstab.impedance.radial as radial

    solver = RadialRodSolver(eps, rho, beta, tau_w)
    planes = [(pl, w) for pl in ("meridian", "equatorial") for w in solver.decoupled(pl, 3)]
    fast = [solver.damped_pole(w, pl) for pl, w in planes]

    def no_lu(*args, **kwargs):
        raise ValueError("forced: the stepped continuation")

    monkeypatch.setattr(radial.scipy.linalg, "lu_factor", no_lu)
    stepped = RadialRodSolver(eps, rho, beta, tau_w)
    ref = [stepped.damped_pole(w, pl) for pl, w in planes]
    np.testing.assert_allclose(fast, ref, rtol=1e-13)


def _lu_only(monkeypatch):
    """The per-point LU path of z_integrals (no modal expansion, no Schur batches)."""
    import spinstab.impedance.radial as radial

    monkeypatch.setattr(radial.RadialRodSolver, "_modal", lambda self, n: None)
    monkeypatch.setattr(radial, "SCHUR_MIN_POINTS", 10 ** 9)


@pytest.mark.parametrize("eps,rho,beta", [(0.0853, 0.16, 0.16), (1e-3, 0.1, 0.0), (2.0, 0.0, 1.5),
                                          (2.5e-4 / 0.09, 0.05, 0.3)])
def test_modal_expansion_of_the_undamped_rod_equals_one_lu_per_point(eps, rho, beta, monkeypatch):
    # self-consistency: Z from sum_k r_k / (1 + c lambda_k) (one eigendecomposition of M^-1 R,
    # the eigenvalues Rayleigh-refined) against one LU of M + c R per point, on and off the
    # imaginary axis and at 1e-4 and 1e-7 (relative) from every pole in |s/W| <= 32 (the last
    # rod: SciSpin-1's 20 m boom at 0.3 rad/s)
    from spinstab.impedance.radial import MODAL_MAX_P

    solver = RadialRodSolver(eps, rho, beta)
    poles = np.concatenate([solver.decoupled(plane, 6) for plane in ("meridian", "equatorial")])
    poles = poles[poles < 0.9 * MODAL_MAX_P]
    generic = np.concatenate([1j * np.linspace(0.01, 6.0, 40), np.linspace(0.01, 6.0, 5), [0.3 + 0.4j, 2.0 + 9.0j]])
    near4, near7 = 1j * poles * (1 + 1e-4), 1j * poles * (1 - 1e-7)
    p = np.concatenate([generic, near4, near7])
    modal = np.concatenate([solver.z_integrals(p[k:k + 1]) for k in range(p.size)])
    assert solver._modal(solver.coefficients_needed(2.0, 0.0)) is not None  # the expansion is used
    _lu_only(monkeypatch)
    lu = np.concatenate([RadialRodSolver(eps, rho, beta).z_integrals(p[k:k + 1]) for k in range(p.size)])
    rel = np.abs(modal - lu).max(axis=1) / np.abs(lu).max(axis=1)
    g, n4 = generic.size, near4.size
    # measured: generic max 1.8e-13 - 5e-12 (medians 4e-15 - 8e-14); 1e-4 from a pole up to
    # 2.1e-10 (the highest poles below |s/W| = 32), 1e-7 up to 1.4e-7 (there one LU per point
    # loses ~1e-16 / 1e-7 relative itself; the Schur path's agreement was 1.4e-12 off the poles)
    assert rel[:g].max() < 2e-11
    assert np.median(rel[:g]) < 3e-13
    assert rel[g:g + n4].max() < 1e-9
    assert rel[g + n4:].max() < 1e-6


@pytest.mark.parametrize("eps,rho,beta", [(0.0853, 0.16, 0.16), (2.0, 0.0, 1.5), (2.5e-4 / 0.09, 0.05, 0.3)])
def test_modal_poles_equal_the_halley_refined_decoupled_frequencies(eps, rho, beta):
    # the expansion's poles (eigenvalues of M^-1 R refined by the pencil's two-sided Rayleigh
    # quotient) against the decoupled frequencies of the eigensolver + Halley path (measured:
    # <= 6e-16; the raw eigenvalues alone were 5e-11 off on the wire boom)
    solver = RadialRodSolver(eps, rho, beta)
    ref = solver.decoupled("meridian", 8)
    n = solver.coefficients_needed(2.0 ** np.ceil(np.log2(ref.max() * 1.1)), 0.0)
    np.testing.assert_allclose(solver._modal_poles(n)[:8], ref, rtol=1e-14)


def test_undamped_pole_following_equals_the_secant_refinement(monkeypatch):
    # the sweep's pole following of an undamped rod (decoupled_near, refine_poles) from the
    # expansion's poles equals the iterative paths (Halley, secant on the reciprocal response)
    solver = RadialRodSolver(0.0853, 0.16, 0.16)
    planes = [pl for pl in ("meridian", "equatorial") for _ in range(3)]
    est = np.concatenate([solver.decoupled(pl, 3) for pl in ("meridian", "equatorial")]) * (1 + 1e-6)
    near = [solver.decoupled_near(est[:3], "meridian"), solver.decoupled_near(est[3:], "equatorial")]
    p, ok = solver.refine_poles(1j * est, planes)
    monkeypatch.setattr(RadialRodSolver, "_modal_poles", lambda self, n: None)
    other = RadialRodSolver(0.0853, 0.16, 0.16)
    np.testing.assert_allclose(near[0], other.decoupled_near(est[:3], "meridian"), rtol=1e-14)
    np.testing.assert_allclose(near[1], other.decoupled_near(est[3:], "equatorial"), rtol=1e-14)
    p2, ok2 = other.refine_poles(1j * est, planes)
    assert ok.all() and ok2.all()
    np.testing.assert_allclose(p, p2, rtol=1e-14)


def _n_against_2n(solver, n, pmax, shift):
    """The rod's own check of a count n: the largest difference of the deflection integrals with
    n and 2n coefficients at its verification points s/W = 0, pmax exp(j (pi/2 - 0.1)), relative
    to max(|Z|, 1 / (1 + |s/W|^2)) (RadialRodSolver.coefficients_needed)."""
    p = np.array([0.0, pmax * np.exp(1j * (0.5 * np.pi - 0.1))])
    a1, g1 = solver._solve_n(n, p, shift)
    a2, g2 = solver._solve_n(2 * n, p, shift)
    z1, z2 = g1 @ a1, g2 @ a2
    scale = np.maximum(np.abs(z2).max(axis=(1, 2)), 1.0 / (1.0 + np.abs(p) ** 2))[:, None, None]
    return float(np.max(np.abs(z1 - z2) / scale))


@pytest.mark.parametrize("rho,beta,tau_w,pmaxes,tol", [
    (0.0437, 0.31, 0.0, (2.0, 8.0, 32.0), 2 * TAIL_TOLERANCE),   # a wire boom with a probe
    (0.113, 0.0, 0.0, (2.0, 8.0, 32.0), 2 * TAIL_TOLERANCE),     # bare
    (0.0437, 0.31, 0.013, (2.0, 8.0, 32.0), 2 * TAIL_TOLERANCE), # damped
    (0.0611, 2.7, 0.0, (2.0, 8.0), ROUNDOFF_FLOOR),              # heavy tip: at the round-off floor
])
def test_counts_reused_along_a_sweep_to_smaller_eps_resolve_every_rod(rho, beta, tau_w, pmaxes, tol):
    # A spin sweep upwards makes every rod more cable-like than the ones before it; the counts
    # verified at the anchors eps_a <= eps (DERIVATION.md, "Coefficient counts along a sweep")
    # must pass each rod's own check: n against 2n at the rod's eps and its verification points
    # (s/W = 0 and pmax exp(j (pi/2 - 0.1))), to the tolerance of its own verification (its
    # 2n solve's round-off at the rod's eps: 1.2e-13 measured for the wire boom; a count verified
    # at 4 eps instead fails by 5e-9 to 4e-7)
    worst = 0.0
    for eps in np.geomspace(3e-3, 6e-5, 24):
        solver = RadialRodSolver(eps, rho, beta, tau_w=tau_w)
        for pmax in pmaxes:
            for shift in (1.0, 0.0):
                n = solver.coefficients_needed(pmax, shift)
                worst = max(worst, _n_against_2n(solver, n, pmax, shift))
    assert worst <= tol


def test_heavy_probe_on_a_wire_resolves_in_any_order_of_planes_and_bands():
    # a 40 m wire boom (0.02 kg/m) with a 3 kg probe at 0.5 rad/s: eps = 6.25e-5, tip 3.75 rod
    # masses. Its n-vs-2n differences sit at the round-off floor (~1e-13 - 1e-11, which grows
    # with n); a ladder started from another request's count (164 -> 248 -> 372 -> 840 here)
    # had climbed to 1260 and refused the rod. Every request in the order a solve makes them
    # resolves, each count passing the rod's own check at its verification points
    solver = RadialRodSolver(6.25e-5, 0.025, 3.75)
    for shift, pmax in [(1.0, 1.0), (0.0, 1.0), (0.0, 2.0), (0.0, 8.0), (1.0, 8.0), (1.0, 16.0), (0.0, 16.0)]:
        n = solver.coefficients_needed(pmax, shift)
        assert _n_against_2n(solver, n, pmax, shift) <= ROUNDOFF_FLOOR


def test_rod_at_the_smallest_supported_eps_is_accepted_at_the_top_of_the_ladder():
    # eps = MIN_EPSILON (documented as resolved) with a light probe: n = 552 against 1104
    # differs by 2.8e-11, n = 828 against 1656 by 1.4e-13, just above TAIL_TOLERANCE; the
    # next rung (1244) has no 2n within MAX_COEFFICIENTS, so 828, verified to the round-off
    # floor, is accepted instead of the rod being refused
    from spinstab.impedance.radial import MIN_EPSILON

    solver = RadialRodSolver(MIN_EPSILON, 0.025, 0.3)
    n = solver.coefficients_needed(4.0, 1.0)
    assert _n_against_2n(solver, n, 4.0, 1.0) <= ROUNDOFF_FLOOR
