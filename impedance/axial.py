"""Axial rods: closed-form impedance (Kulla eq. 14, 19, 20a-c), with tip mass and damping.

An axial rod on the spin axis feels no centrifugal tension, so in the
circular coordinates zeta_k = u + i k v (k = +1, -1; u, v the body-frame
deflections along axes 1, 2 in units of l) its equations (eq. 14a, 14b)
decouple into two non-rotating cantilevers (eq. 19) with the inertial
Laplace variable sigma_k = s + i k W (Kulla's nu = omega +/- W)::

    eps (1 + tau s) y'''' + (sigma_k / W)^2 y = F(x)
    y(0) = y'(0) = y''(1) = 0,  eps (1 + tau s) y'''(1) - beta (sigma_k/W)^2 y(1) = -beta F(1)

The damping term carries the *body-frame* s: the material rotates with the
body, so its strain rate is the body-frame rate (DERIVATION.md).

The solution is closed form. With kappa = -(sigma/W)^2 / (eps (1 + tau s))
(Kulla's lambda^4) and the entire functions

    Phi_k(kappa) = sum_n kappa^n / (4 n + k)!      (Phi_0 = (cosh L + cos L)/2, ..., L = kappa^(1/4))

the solution is y = a f2 + b f3 + g0 f4 + g1 f5 with f_k(x) = x^k Phi_k(kappa x^4),
which has no cancellation for small |kappa|; for |kappa|^(1/4) >= 1.5 an
exponential basis e^(L_j (x - x_j)) bounded by 1 on [0, 1] is used instead,
with the particular solution -F/(eps~ kappa). See DERIVATION.md.
"""

from __future__ import annotations

from math import factorial

import numpy as np
import scipy.optimize

from ..errors import NumericalError

#: |kappa|^(1/4) below which the power series is used.
SERIES_LIMIT = 1.5
#: Largest |kappa|^(1/4) before exp() overflows in the exponential basis.
LAMBDA_LIMIT = 600.0


_SERIES_TERMS = 20
# _PHI_COEF[n, k] = 1 / (4 n + k)!
_PHI_COEF = np.array([[1.0 / factorial(4 * n + k) for k in range(8)] for n in range(_SERIES_TERMS)])


def phi(kappa, kmax: int = 8) -> np.ndarray:
    """Phi_k(kappa) = sum_n kappa^n / (4n + k)! for k = 0 .. kmax-1 by power series.

    Parameters
    ----------
    kappa : complex array_like
        |kappa| <= SERIES_LIMIT^4 (~5): 20 terms then reach round-off
        (the last term is below 1e-60 of the first).

    Returns
    -------
    ndarray, shape (kmax,) + np.shape(kappa)
    """
    kappa = np.asarray(kappa, dtype=complex)
    if np.any(np.abs(kappa) > 16 * SERIES_LIMIT ** 4):
        raise ValueError("phi: |kappa| too large for the power series")
    powers = kappa[..., None] ** np.arange(_SERIES_TERMS)
    return np.moveaxis(powers @ _PHI_COEF[:, :kmax], -1, 0)


def _series_response(kappa, beta):
    """Functionals of y*, y** (F = 1, F = rho + x is built by the caller) by series.

    Returns the 2x2 solution data for forcing F = 1 and F = x: for each, the
    values (int y, int x y, y(1)).
    """
    F = phi(kappa, 8)
    results = []
    for g0, g1 in ((1.0, 0.0), (0.0, 1.0)):
        # y = a f2 + b f3 + g0 f4 + g1 f5  (forcing already divided by eps~)
        m11, m12 = F[0], F[1]
        r1 = -(g0 * F[2] + g1 * F[3])
        m21 = kappa * F[3] + beta * kappa * F[2]
        m22 = F[0] + beta * kappa * F[3]
        r2 = -beta * (g0 + g1) - g0 * (F[1] + beta * kappa * F[4]) - g1 * (F[2] + beta * kappa * F[5])
        det = m11 * m22 - m12 * m21
        a = (r1 * m22 - m12 * r2) / det
        b = (m11 * r2 - m21 * r1) / det
        # integral of f_k = F_{k+1};  integral of x f_k = F_{k+1} - F_{k+2};  f_k(1) = F_k
        y1 = a * F[2] + b * F[3] + g0 * F[4] + g1 * F[5]
        iy = a * F[3] + b * F[4] + g0 * F[5] + g1 * F[6]
        ixy = (a * (F[3] - F[4]) + b * (F[4] - F[5]) + g0 * (F[5] - F[6]) + g1 * (F[6] - F[7]))
        results.append((iy, ixy, y1))
    return results


def _exponential_response(kappa, beta):
    """Same as :func:`_series_response`, by the bounded exponential basis (|kappa| large).

    Vectorised: kappa of any shape.
    """
    kappa = np.asarray(kappa, dtype=complex)
    Ls = kappa[..., None] ** 0.25 * np.array([1, 1j, -1, -1j])  # (..., 4) fourth roots
    xs = np.where(Ls.real > 0, 1.0, 0.0)
    # basis e_j(x) = exp(L_j (x - x_j)), x_j = 1 if Re L_j > 0 else 0: |e_j| <= 1 on [0, 1]
    e0 = np.exp(-Ls * xs)
    e1 = np.exp(Ls * (1.0 - xs))
    # particular solution y_p = -(g0 + g1 x) / kappa; the homogeneous part satisfies
    # y_h(0) = g0/kappa, y_h'(0) = g1/kappa, y_h''(1) = 0, y_h'''(1) + beta kappa y_h(1) = 0
    M = np.stack([e0, Ls * e0, Ls ** 2 * e1, Ls ** 3 * e1 + beta * kappa[..., None] * e1], axis=-2)
    I0 = (e1 - e0) / Ls                 # integral of exp(L (x - x0)) over [0, 1]
    I1 = e1 / Ls - I0 / Ls              # integral of x exp(L (x - x0))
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


def cantilever_response(kappa, eps_t, rho: float, beta: float) -> np.ndarray:
    """Mass-weighted integrals of the axial-rod solutions for one circular component.

    Parameters
    ----------
    kappa : complex or array_like
        -(sigma/W)^2 / eps~ (Kulla's lambda^4).
    eps_t : complex or array_like (broadcast with kappa)
        eps (1 + tau s).
    rho : float
        r / l.
    beta : float
        Tip-mass ratio m / (mu l).

    Returns
    -------
    ndarray, complex, shape (3,) + np.shape(kappa)
        (Y0, Y1, Y2) = (<y*>, <(rho+x) y*> = <y**>, <(rho+x) y**>) for the
        forcings F = 1 (y*) and F = rho + x (y**), with
        <f> = (int_0^1 f dx + beta f(1)) / (1 + beta).
    """
    shape = np.shape(kappa)
    kappa = np.atleast_1d(np.asarray(kappa, dtype=complex))
    lam = np.abs(kappa) ** 0.25
    if np.any(lam > LAMBDA_LIMIT):
        raise NumericalError(f"axial rod: |lambda| = {lam.max():.3g} exceeds {LAMBDA_LIMIT:g}; the frequency "
                             "is too high for the closed form (reduce the frequency band)")
    series = lam < SERIES_LIMIT
    parts = np.zeros((2, 3) + kappa.shape, dtype=complex)  # (forcing 1 | x, (int y, int x y, y(1)))
    for mask, fn in ((series, _series_response), (~series, _exponential_response)):
        if np.any(mask):
            res = fn(kappa[mask], beta)
            for f in range(2):
                for q in range(3):
                    parts[f, q][mask] = res[f][q]
    (iy1, ixy1, y11), (iyx, ixyx, y1x) = parts

    def avg_r(i, ix, y1):
        return (rho * i + ix + beta * (1 + rho) * y1) / (1 + beta)

    # y* = (1-forcing solution) / eps~, y** = (rho * y_1 + y_x) / eps~
    Y0 = (iy1 + beta * y11) / (1 + beta)
    Y1 = avg_r(iy1, ixy1, y11)
    Y2 = rho * Y1 + avg_r(iyx, ixyx, y1x)
    return (np.stack([Y0, Y1, Y2]) / np.reshape(eps_t, np.shape(eps_t) if np.ndim(eps_t) == 0
                                                else kappa.shape)).reshape((3,) + shape)


def axial_impedance(s, spin_rate: float, epsilon: float, rho: float, beta: float, tau: float,
                    mass: float, length: float, sign: int) -> np.ndarray:
    """Impedance of an axial rod (Kulla eq. 20a, extended to tip mass and damping).

    Parameters
    ----------
    s : complex or array_like
        Laplace variable, rad/s (body frame).
    spin_rate : float
        W, rad/s.
    epsilon, rho, beta : float
        EI/(W^2 mu l^4), r/l, m/(mu l).
    tau : float
        Kelvin-Voigt retardation time, s.
    mass : float
        mu l + m, kg.
    length : float
        l, m.
    sign : {+1, -1}
        Rod along +3 or -3.

    Returns
    -------
    ndarray, complex, shape np.shape(s) + (6, 6)
        Elastic part only (the rigid rod is in A_rig). Rows (M1, M2, M3, K1,
        K2, K3), columns (Omega1, Omega2, Omega3~, c1, c2, c3).
    """
    s = np.asarray(s, dtype=complex)
    W, l, d = spin_rate, length, sign
    eps_t = epsilon * (1.0 + tau * s)
    # per circular component k: rows (M_k, K_k), columns (Omega_k, C_k);
    # K_k = f [-C_k Y0 + i k d l Omega_k Y1],  M_k = f [-i k d l C_k Y1 - l^2 Omega_k Y2]
    B = {}
    for k in (1, -1):
        sig = s + 1j * k * W
        Y0, Y1, Y2 = cantilever_response(-(sig / W) ** 2 / eps_t, eps_t, rho, beta)
        f = mass * sig ** 3 / W ** 2
        B[k] = ((-f * l * l * Y2, -1j * k * d * f * l * Y1), (1j * k * d * f * l * Y1, -f * Y0))
    out = np.zeros(s.shape + (6, 6), dtype=complex)
    # back to components 1, 2: with x_k = x1 + i k x2 and y_k = B_k x_k,
    # y1 = (y+ + y-)/2, y2 = (y+ - y-)/(2i)
    idx = ((0, 1), (3, 4))  # (M1, M2) / (Omega1, Omega2) and (K1, K2) / (c1, c2)
    for r in range(2):
        for c in range(2):
            bp, bm = B[1][r][c], B[-1][r][c]
            (i1, i2), (j1, j2) = idx[r], idx[c]
            out[..., i1, j1] = 0.5 * (bp + bm)
            out[..., i1, j2] = 0.5j * (bp - bm)
            out[..., i2, j1] = -0.5j * (bp - bm)
            out[..., i2, j2] = 0.5 * (bp + bm)
    return out


def cantilever_eigenvalues(beta: float, count: int = 3) -> np.ndarray:
    """Roots lambda_n of the clamped-free cantilever with tip mass ratio beta.

    Characteristic equation ``1 + cos L cosh L + beta L (cos L sinh L - sin L cosh L) = 0``;
    the non-rotating bending frequencies are ``omega_n = lambda_n^2 sqrt(EI / (mu l^4))``.

    Returns
    -------
    ndarray, shape (count,)
    """
    def f(L):
        # divided by cosh L to stay finite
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


def damped_axial_poles(omega_n: float, spin_rate: float, tau: float) -> list:
    """Damped decoupled roots s (rad/s, body frame) of an axial rod mode of frequency omega_n.

    The circular component k has its poles where (s + i k W)^2 = -omega_n^2 (1 + tau s)
    (damping in the body frame): a quadratic in s, solved exactly. Returns the roots
    with Im s >= 0 near omega_n - W and omega_n + W (|.| for a supercritical rod).
    """
    out = []
    W = spin_rate
    for k in (1, -1):
        # s^2 + (2 i k W + omega_n^2 tau) s + (omega_n^2 - W^2) = 0
        r = np.roots([1.0, 2j * k * W + omega_n ** 2 * tau, omega_n ** 2 - W ** 2])
        out += [complex(x.real, x.imag) for x in r]
    return out
