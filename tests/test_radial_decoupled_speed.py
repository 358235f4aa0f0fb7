"""Decoupled radial-rod frequencies: the work per call and the accuracy of the Newton refinement.

The speed target (rotating cantilever >= 10x faster than pybmodes, benchmarks/bench_impedance.py)
rests on one eigenvalue solve and about one LU per frequency; counted here rather than timed,
so that the checks hold on a loaded machine. The accuracy is checked against the zero of the
same discrete pencil found in extended precision (long double).
"""

import numpy as np
import pytest
import scipy.linalg

from spinstab.impedance.radial import RadialRodSolver


def _long_double_zero(A, R, u, b, x):
    """The zero of 1 / (u^T (A - x R)^-1 b) near x: secant steps on a long-double LU solve."""
    ld = np.longdouble

    def solve(M, r):
        M, r, n = M.copy(), r.copy(), len(r)
        for k in range(n):  # Gaussian elimination with partial pivoting
            p = k + int(np.argmax(np.abs(M[k:, k])))
            M[[k, p]], r[[k, p]] = M[[p, k]], r[[p, k]]
            m = M[k + 1:, k] / M[k, k]
            M[k + 1:, k:] -= m[:, None] * M[k, k:]
            r[k + 1:] -= m * r[k]
        y = np.zeros(n, ld)
        for k in range(n - 1, -1, -1):
            y[k] = (r[k] - M[k, k + 1:] @ y[k + 1:]) / M[k, k]
        return y

    A, R, u, b = (np.asarray(a, ld) for a in (A, R, u, b))

    def q(t):
        return 1 / (u @ solve(A - t * R, b))

    x0, x1 = ld(x) * (1 - ld(1e-8)), ld(x)
    f0, f1 = q(x0), q(x1)
    for _ in range(20):
        if f1 == f0:
            break
        x0, x1, f0 = x1, x1 - f1 * (x1 - x0) / (f1 - f0), f1
        f1 = q(x1)
        if abs(x1 - x0) <= 1e-19 * abs(x1):
            break
    return x1


def _refinement_inputs(solver, count):
    """(A, R, u, b) of the refinement in RadialRodSolver._meridian_frequencies."""
    nu = solver.decoupled("meridian", count) ** 2 / solver.epsilon
    pmax = 2.0 ** np.ceil(np.log2(np.sqrt(nu[-1] * solver.epsilon) * 1.1))
    n = solver.coefficients_needed(pmax, 0.0)
    A, R = solver._meridian_pencil(n)
    u, b = solver._generic_vectors(n)
    return nu, A, R, u, b


@pytest.mark.parametrize("eps,rho,beta", [(1 / 144, 0.0, 0.0), (1e-4, 0.3, 0.7)])
def test_meridian_frequencies_are_the_pencil_zeros_to_round_off(eps, rho, beta):
    # lambda = 12 (the benchmark) and lambda = 100 with a tip mass, the worst-conditioned case
    # (the secant iteration used before was off there by 2.4e-13 relative in the frequency)
    solver = RadialRodSolver(eps, rho, beta)
    nu, A, R, u, b = _refinement_inputs(solver, 4)
    ref = np.array([_long_double_zero(A, R, u, b, x) for x in nu])
    assert float(np.max(np.abs(nu / ref - 1))) <= 2e-15


def test_refinement_converges_from_poor_estimates_to_the_same_zero():
    solver = RadialRodSolver(1 / 16, 0.4, 0.0)
    nu, A, R, u, b = _refinement_inputs(solver, 4)
    for rel in (1e-12, -3e-10, 1e-7, -1e-4):
        z = [RadialRodSolver._meridian_zero(A, R, u, b, x * (1 + rel)) for x in nu]
        np.testing.assert_allclose(z, nu, rtol=2e-15, atol=0)


@pytest.mark.parametrize("speed", [0, 1, 4, 12])
def test_one_eigensolve_and_one_lu_per_frequency_shared_by_both_planes(speed, monkeypatch):
    eps = 1.0 / speed ** 2 if speed else 1e10
    RadialRodSolver(eps, 0.0, 0.0).decoupled("meridian", 3)  # verify the coefficient counts
    calls = {"eig": 0, "lu": 0}
    geev, getrf = scipy.linalg.lapack.dgeev, scipy.linalg.lapack.dgetrf

    def counted_geev(*a, **k):
        calls["eig"] += 1
        return geev(*a, **k)

    def counted_getrf(*a, **k):
        calls["lu"] += 1
        return getrf(*a, **k)

    monkeypatch.setattr(scipy.linalg.lapack, "dgeev", counted_geev)
    monkeypatch.setattr(scipy.linalg.lapack, "dgetrf", counted_getrf)
    solver = RadialRodSolver(eps, 0.0, 0.0)
    flap = solver.decoupled("meridian", 3)
    # four frequencies are always solved (shared by both planes); one LU each, a second one
    # only for an estimate off by more than ~1e-7 or cancelling the evaluation offset (3e-8)
    assert calls["eig"] == 1 and 4 <= calls["lu"] <= 6
    work = dict(calls)
    lag = solver.decoupled("equatorial", 1)
    assert calls == work  # the equatorial call reuses the meridian frequencies
    np.testing.assert_allclose(lag ** 2, flap[:1] ** 2 - 1.0, rtol=1e-11)
