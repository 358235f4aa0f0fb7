"""The vectorised axial rod (impedance/axial.py) against its straightforward form.

``_reference_*`` below is the implementation before the speed-up (one call per
circular component, one solve per forcing, masks per branch), kept as the
specification (only its constants inlined). The fast version performs the same floating-point operations
in the same order, so the results agree to the last bit; the tests allow 1e-14
relative to the largest entry of each 6x6 matrix. That is a round-off check on
purpose: the cancelling 2x2 and 4x4 solves next to the damped poles amplify a
change in the order of operations (a last-bit change in Phi_k, e.g. Horner's
scheme for the series, moves A(s) by up to 1e-6 relative 1e-9 from a pole).
"""

from __future__ import annotations

import itertools
from math import factorial

import numpy as np
import pytest
import scipy.optimize

from spinstab.errors import NumericalError
from spinstab.impedance import axial
from spinstab.impedance.axial import (axial_impedance, cantilever_eigenvalues, cantilever_response,
                                      damped_axial_poles)

# ---------------------------------------------------------------------------
# the reference (pre-speed-up) implementation
# ---------------------------------------------------------------------------

_COEF = np.array([[1.0 / factorial(4 * n + k) for k in range(8)] for n in range(20)])


def _reference_phi(kappa, kmax=8):
    kappa = np.asarray(kappa, dtype=complex)
    powers = kappa[..., None] ** np.arange(20)
    return np.moveaxis(powers @ _COEF[:, :kmax], -1, 0)


def _reference_series(kappa, beta):
    F = _reference_phi(kappa, 8)
    results = []
    for g0, g1 in ((1.0, 0.0), (0.0, 1.0)):
        m11, m12 = F[0], F[1]
        r1 = -(g0 * F[2] + g1 * F[3])
        m21 = kappa * F[3] + beta * kappa * F[2]
        m22 = F[0] + beta * kappa * F[3]
        r2 = -beta * (g0 + g1) - g0 * (F[1] + beta * kappa * F[4]) - g1 * (F[2] + beta * kappa * F[5])
        det = m11 * m22 - m12 * m21
        a = (r1 * m22 - m12 * r2) / det
        b = (m11 * r2 - m21 * r1) / det
        y1 = a * F[2] + b * F[3] + g0 * F[4] + g1 * F[5]
        iy = a * F[3] + b * F[4] + g0 * F[5] + g1 * F[6]
        ixy = (a * (F[3] - F[4]) + b * (F[4] - F[5]) + g0 * (F[5] - F[6]) + g1 * (F[6] - F[7]))
        results.append((iy, ixy, y1))
    return results


def _reference_exponential(kappa, beta):
    kappa = np.asarray(kappa, dtype=complex)
    Ls = kappa[..., None] ** 0.25 * np.array([1, 1j, -1, -1j])
    xs = np.where(Ls.real > 0, 1.0, 0.0)
    e0 = np.exp(-Ls * xs)
    e1 = np.exp(Ls * (1.0 - xs))
    M = np.stack([e0, Ls * e0, Ls ** 2 * e1, Ls ** 3 * e1 + beta * kappa[..., None] * e1], axis=-2)
    I0 = (e1 - e0) / Ls
    I1 = e1 / Ls - I0 / Ls
    results = []
    for g0, g1 in ((1.0, 0.0), (0.0, 1.0)):
        rhs = np.zeros(kappa.shape + (4,), dtype=complex)
        rhs[..., 0] = g0 / kappa
        rhs[..., 1] = g1 / kappa
        c = np.linalg.solve(M, rhs[..., None])[..., 0]
        y1 = np.sum(c * e1, axis=-1) - (g0 + g1) / kappa
        iy = np.sum(c * I0, axis=-1) - (g0 + g1 / 2) / kappa
        ixy = np.sum(c * I1, axis=-1) - (g0 / 2 + g1 / 3) / kappa
        results.append((iy, ixy, y1))
    return results


def _reference_cantilever_response(kappa, eps_t, rho, beta):
    shape = np.shape(kappa)
    kappa = np.atleast_1d(np.asarray(kappa, dtype=complex))
    lam = np.abs(kappa) ** 0.25
    if np.any(lam > 600.0):
        raise NumericalError(f"axial rod: |lambda| = {lam.max():.3g} exceeds {600.0:g}; the frequency "
                             "is too high for the closed form (reduce the frequency band)")
    series = lam < 1.5
    parts = np.zeros((2, 3) + kappa.shape, dtype=complex)
    for mask, fn in ((series, _reference_series), (~series, _reference_exponential)):
        if np.any(mask):
            res = fn(kappa[mask], beta)
            for f in range(2):
                for q in range(3):
                    parts[f, q][mask] = res[f][q]
    (iy1, ixy1, y11), (iyx, ixyx, y1x) = parts

    def avg_r(i, ix, y1):
        return (rho * i + ix + beta * (1 + rho) * y1) / (1 + beta)

    Y0 = (iy1 + beta * y11) / (1 + beta)
    Y1 = avg_r(iy1, ixy1, y11)
    Y2 = rho * Y1 + avg_r(iyx, ixyx, y1x)
    return (np.stack([Y0, Y1, Y2]) / np.reshape(eps_t, np.shape(eps_t) if np.ndim(eps_t) == 0
                                                else kappa.shape)).reshape((3,) + shape)


def _reference_axial_impedance(s, spin_rate, epsilon, rho, beta, tau, mass, length, sign):
    s = np.asarray(s, dtype=complex)
    W, l, d = spin_rate, length, sign
    eps_t = epsilon * (1.0 + tau * s)
    B = {}
    for k in (1, -1):
        sig = s + 1j * k * W
        Y0, Y1, Y2 = _reference_cantilever_response(-(sig / W) ** 2 / eps_t, eps_t, rho, beta)
        f = mass * sig ** 3 / W ** 2
        B[k] = ((-f * l * l * Y2, -1j * k * d * f * l * Y1), (1j * k * d * f * l * Y1, -f * Y0))
    out = np.zeros(s.shape + (6, 6), dtype=complex)
    idx = ((0, 1), (3, 4))
    for r in range(2):
        for c in range(2):
            bp, bm = B[1][r][c], B[-1][r][c]
            (i1, i2), (j1, j2) = idx[r], idx[c]
            out[..., i1, j1] = 0.5 * (bp + bm)
            out[..., i1, j2] = 0.5j * (bp - bm)
            out[..., i2, j1] = -0.5j * (bp - bm)
            out[..., i2, j2] = 0.5 * (bp + bm)
    return out


def _reference_eigenvalues(beta, count=3):
    def f(L):
        c, ch = np.cos(L), np.cosh(L)
        return 1.0 / ch + np.cos(L) + beta * L * (c * np.tanh(L) - np.sin(L))

    roots = []
    grid = np.linspace(1e-6, (count + 2) * np.pi, 400 * (count + 2))
    vals = f(grid)
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa == 0 or fa * fb < 0:
            roots.append(scipy.optimize.brentq(f, a, b, xtol=1e-15, rtol=1e-15))
            if len(roots) == count:
                break
    return np.array(roots)


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def _matrix_rel_diff(new, ref):
    """Max |new - ref| over each 6x6 matrix, relative to max |ref| of that matrix."""
    new, ref = np.asarray(new), np.asarray(ref)
    assert new.shape == ref.shape and new.dtype == ref.dtype
    a, b = new.reshape(-1, 6, 6), ref.reshape(-1, 6, 6)
    scale = np.abs(b).max(axis=(1, 2))
    scale[scale == 0] = 1.0
    return float((np.abs(a - b).max(axis=(1, 2)) / scale).max(initial=0.0))


W = 1.5
RNG = np.random.default_rng(20240611)
S_AXIS = np.linspace(0.01, 6.0, 61) * 1j                              # both branches for eps = 0.05
S_OFF = (RNG.uniform(-1, 1, (4, 5)) + 1j * RNG.uniform(-7, 7, (4, 5)))  # 2-D s, off the axis


def _near_poles(epsilon, beta, tau):
    wn = cantilever_eigenvalues(beta, 2) ** 2 * W * np.sqrt(epsilon)
    poles = np.array([p for w in wn for p in damped_axial_poles(w, W, tau)])
    return np.concatenate([poles * (1 + 1e-7), poles * (1 - 1e-9) + 1e-9j])


# ---------------------------------------------------------------------------
# tests
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("epsilon, tau", list(itertools.product((0.05, 1.3), (0.0, 0.01, 0.5))))
def test_axial_impedance_equals_reference(epsilon, tau):
    """Scalar, 1-element, (n,) and (a, b) s, on and off the axis and next to the poles."""
    worst = 0.0
    for beta, rho, sign in itertools.product((0.0, 0.2, 5.0), (0.0, 0.3, -0.6), (1, -1)):
        args = (W, epsilon, rho, beta, tau, 1.1, 2.0, sign)
        near = _near_poles(epsilon, beta, tau)
        for s in (S_AXIS, S_OFF, near, near[:1], np.array([0.3 + 1.2j]), 0.3 + 1.2j, 0.0, near[2], 8.0j):
            worst = max(worst, _matrix_rel_diff(axial_impedance(s, *args), _reference_axial_impedance(s, *args)))
    assert worst <= 1e-14


def test_axial_impedance_long_arrays_equal_reference():
    """1000 points (Phi_k's powers by the real-arithmetic route) and a 25 x 40 grid."""
    s_1000 = np.linspace(0.01, 4.5, 1000) * 1j
    s_grid = np.linspace(-0.5, 0.5, 25)[:, None] + 1j * np.linspace(-9, 9, 40)[None, :]
    for epsilon, beta, rho, tau, sign in ((22.2, 0.1, 0.3, 0.01, 1), (0.05, 5.0, -0.6, 0.5, -1),
                                          (1.3, 0.0, 0.0, 0.0, 1)):
        args = (W, epsilon, rho, beta, tau, 1.1, 2.0, sign)
        for s in (s_1000, s_grid):
            assert _matrix_rel_diff(axial_impedance(s, *args), _reference_axial_impedance(s, *args)) <= 1e-14


def test_powers_by_real_arithmetic_equal_numpy_integer_power():
    """The long-array route of _powers is numpy's complex integer power, to the bit."""
    k = 5.06 ** 0.5 * np.sqrt(RNG.uniform(size=(2, 3000))) * np.exp(1j * RNG.uniform(-np.pi, np.pi, (2, 3000)))
    assert np.array_equal(axial._powers(k, min_size=0), k[..., None] ** np.arange(20))


@pytest.mark.parametrize("beta", [0.0, 0.2, 5.0])
def test_cantilever_response_equals_reference(beta):
    kap = np.concatenate([RNG.uniform(-5, 5, 30) + 1j * RNG.uniform(-5, 5, 30),
                          RNG.uniform(0.5, 3.0, 30) ** 4 * np.exp(1j * RNG.uniform(-np.pi, np.pi, 30)),
                          [1.5 ** 4 * (1 - 1e-12), 1.5 ** 4, 1.5 ** 4 * (1 + 1e-12), 1e4, -1e5 + 1j]])
    eps_t = 1.3 * (1 + 0.01j * np.arange(kap.size))
    for rho in (0.0, 0.3, -0.6):
        for k, e in ((kap, 1.3), (kap, eps_t), (kap[:60].reshape(6, 10), eps_t[:60].reshape(6, 10)),
                     (0.77, 0.9 + 0.01j), (40.0 - 7j, 0.9), (2.0, np.array([0.9]))):
            new, ref = cantilever_response(k, e, rho, beta), _reference_cantilever_response(k, e, rho, beta)
            assert new.shape == ref.shape
            scale = np.maximum(np.abs(ref).max(axis=0), 1e-300)
            assert (np.abs(new - ref).max(axis=0) / scale).max() <= 1e-14


def test_lambda_limit_error_unchanged():
    for s in (2e6j, np.array([0.1j, 3e6j])):
        with pytest.raises(NumericalError) as new:
            axial_impedance(s, W, 1e-3, 0.3, 0.2, 0.0, 1.1, 2.0, 1)
        with pytest.raises(NumericalError) as ref:
            _reference_axial_impedance(s, W, 1e-3, 0.3, 0.2, 0.0, 1.1, 2.0, 1)
        assert str(new.value) == str(ref.value)


def test_empty_s():
    assert axial_impedance(np.zeros(0), W, 1.3, 0.3, 0.2, 0.01, 1.1, 2.0, 1).shape == (0, 6, 6)


@pytest.mark.parametrize("beta", [0.0, 0.01, 0.1, 1.0, 10.0, 100.0])
def test_cantilever_eigenvalues_equal_reference_and_cache_is_safe(beta):
    for count in range(1, 7):
        roots = cantilever_eigenvalues(beta, count)
        ref = _reference_eigenvalues(beta, count)
        assert roots.shape == (count,) and ref.shape == (count,)
        np.testing.assert_array_equal(roots, ref)
        roots[:] = -1.0  # a caller's copy: the cache keeps its own
        np.testing.assert_array_equal(cantilever_eigenvalues(beta, count), ref)
