"""Ultraspherical (Olver-Townsend) spectral discretisation on [0, 1].

A function on x in [0, 1] is represented by Chebyshev coefficients in
t = 2 x - 1; differentiation maps Chebyshev (T) coefficients to
ultraspherical C^(k) coefficients, conversion operators S_k map C^(k) to
C^(k+1), and multiplication by a polynomial is banded. The resulting
operator for a fourth-order ODE with polynomial coefficients is banded apart
from the boundary rows, and, unlike the fourth power of a collocation
differentiation matrix (whose norm grows like n^8), it stays well
conditioned for hundreds of coefficients: this is what resolves the root
boundary layer of width ~ sqrt(eps) of nearly cable-like rods.

Reference: S. Olver and A. Townsend, "A fast and well-conditioned spectral
method", SIAM Review 55 (2013) 462-489.

All operators here are scipy.sparse matrices of shape (n, n) acting on the
first n Chebyshev coefficients (banded: building them costs O(n)); the derivative factors 2^k of the map x -> t are
included, so ``derivative(k, n)`` is d^k/dx^k.
"""

from __future__ import annotations

from functools import lru_cache
from math import factorial

import numpy as np
import scipy.sparse as sp


@lru_cache(maxsize=64)
def derivative(k: int, n: int) -> np.ndarray:
    """d^k/dx^k from T coefficients to C^(k) coefficients, shape (n, n).

    ``D_k T_j = 2^(k-1) (k-1)! j C^(k)_(j-k)`` (d/dt), times 2^k for x.
    """
    if k == 0:
        return sp.identity(n, format="csr")
    j = np.arange(k, n)
    return sp.csr_matrix((2.0 ** (k - 1) * factorial(k - 1) * j * 2.0 ** k, (j - k, j)), shape=(n, n))


@lru_cache(maxsize=64)
def conversion(k: int, n: int) -> np.ndarray:
    """Change of basis C^(k) -> C^(k+1) (k = 0 meaning T -> C^(1)), shape (n, n)."""
    j = np.arange(n)
    if k == 0:
        d0 = np.full(n, 0.5)
        d0[0] = 1.0
        d2 = np.full(n - 2, -0.5)
    else:
        d0 = k / (j + k)
        d2 = -k / (j[:-2] + k + 2.0)
    return sp.diags([d0, d2], [0, 2], shape=(n, n), format="csr")


def conversion_chain(k_from: int, k_to: int, n: int) -> np.ndarray:
    """Product S_(k_to - 1) ... S_(k_from): C^(k_from) -> C^(k_to)."""
    S = sp.identity(n, format="csr")
    for k in range(k_from, k_to):
        S = conversion(k, n) @ S
    return S


@lru_cache(maxsize=64)
def _multiply_t(k: int, n: int) -> np.ndarray:
    """Multiplication by t in the C^(k) basis (k = 0: T basis), shape (n, n)."""
    j = np.arange(n)
    if k == 0:
        lower = np.full(n - 1, 0.5)
        lower[0] = 1.0
        upper = np.full(n - 1, 0.5)
    else:
        # t C_j = [(j + 1) C_(j+1) + (j + 2k - 1) C_(j-1)] / (2 (j + k))
        lower = (j[:-1] + 1) / (2.0 * (j[:-1] + k))
        upper = (j[1:] + 2 * k - 1) / (2.0 * (j[1:] + k))
    return sp.diags([lower, upper], [-1, 1], shape=(n, n), format="csr")


def multiplication(k: int, n: int, coeffs_x) -> np.ndarray:
    """Multiplication by the polynomial sum_i coeffs_x[i] x^i in the C^(k) basis.

    Built on n + degree coefficients and truncated, so that the first n
    rows are exact.
    """
    coeffs_x = np.asarray(coeffs_x, dtype=float)
    deg = len(coeffs_x) - 1
    m = n + deg + 1
    Xx = 0.5 * (sp.identity(m, format="csr") + _multiply_t(k, m))  # x = (1 + t) / 2
    M = sp.csr_matrix((m, m))
    P = sp.identity(m, format="csr")
    for c in coeffs_x:
        M = M + c * P
        P = Xx @ P
    return M[:n, :n].tocsr()


@lru_cache(maxsize=64)
def boundary_rows(n: int):
    """Evaluation functionals on T coefficients, in x-derivatives.

    Returns
    -------
    left, right : ndarray, shape (4, n)
        Row d gives d^d v/dx^d at x = 0 (left) and x = 1 (right).
    """
    j = np.arange(n, dtype=float)
    j2 = j * j
    # d^d T_j / dt^d at t = 1: prod_{i<d} (j^2 - i^2) / (2 i + 1)
    right = np.empty((4, n))
    right[0] = 1.0
    right[1] = j2
    right[2] = j2 * (j2 - 1) / 3.0
    right[3] = j2 * (j2 - 1) * (j2 - 4) / 15.0
    sign = (-1.0) ** j
    left = np.empty((4, n))
    for d in range(4):
        left[d] = right[d] * sign * (-1.0) ** d
        left[d] *= 2.0 ** d
        right[d] *= 2.0 ** d
    left.flags.writeable = False
    right.flags.writeable = False
    return left, right


@lru_cache(maxsize=64)
def integration_weights(n: int) -> np.ndarray:
    """Weights w with int_0^1 v dx = w @ a for T coefficients a, shape (n,)."""
    j = np.arange(n)
    w = np.zeros(n)
    even = j % 2 == 0
    w[even] = 1.0 / (1.0 - j[even] ** 2)  # (1/2) * 2 / (1 - j^2)
    w.flags.writeable = False
    return w


def chebyshev_coefficients_of_polynomial(coeffs_x, n: int) -> np.ndarray:
    """T coefficients (length n) of sum_i coeffs_x[i] x^i on [0, 1]."""
    return multiplication(0, n, coeffs_x)[:, [0]].toarray().ravel()


def evaluate(a, x) -> np.ndarray:
    """Evaluate the Chebyshev series with coefficients a (last axis) at x in [0, 1]."""
    return np.polynomial.chebyshev.chebval(2.0 * np.asarray(x) - 1.0, np.moveaxis(np.asarray(a), -1, 0))
