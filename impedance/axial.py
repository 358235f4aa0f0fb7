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

import functools
from math import factorial

import numpy as np

from ..errors import NumericalError

#: |kappa|^(1/4) below which the power series is used.
SERIES_LIMIT = 1.5
#: Largest |kappa|^(1/4) before exp() overflows in the exponential basis.
LAMBDA_LIMIT = 600.0


_SERIES_TERMS = 20
# _PHI_COEF[n, k] = 1 / (4 n + k)!
_PHI_COEF = np.array([[1.0 / factorial(4 * n + k) for k in range(8)] for n in range(_SERIES_TERMS)])
_PHI_COEF_C = _PHI_COEF.astype(complex)  # the table as the complex matmul sees it, cast once
_POWERS = np.arange(_SERIES_TERMS)
_ROOTS4 = np.array([1, 1j, -1, -1j])     # kappa^(1/4) times these: the four fourth roots

# Speed without changing a bit of the results. Next to a pole the 2x2 (series) and 4x4
# (exponential) solves cancel: a last-bit change in Phi_k moved A(s) by up to 1e-6 relative
# 1e-9 from a pole (5e-12 on a plain grid of the imaginary axis), so the arithmetic is
# kept operation for operation:
# * array ufuncs round the same whatever the shape, stride or position of an element
#   (so both circular components k = +1, -1 and both forcings go in one array pass),
#   but numpy *scalar* arithmetic rounds differently (no fused multiply-add): for a 0-d
#   s the parts that were scalar stay scalar (:func:`_axial_scalar`);
# * a row of the BLAS product ``powers @ _PHI_COEF`` depends on how many rows the
#   product has, so Phi_k is evaluated on blocks of exactly the points one component had
#   (axis 0 of a (K, N) kappa: one block per component; the batch axis keeps them apart);
# * the rod solution is assembled without the zero terms g * F of the forcing not in use
#   (adding 0 changes at most the sign of an exact zero).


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
    powers = kappa[..., None] ** _POWERS
    return np.moveaxis(powers @ _PHI_COEF[:, :kmax], -1, 0)


# kappa^n, n = 0 .. 19, on long arrays as P[p + m] = P[m] P[p] (p = 1, 2, 4, 8, 16) in plain
# (unfused) real arithmetic on contiguous real and imaginary parts: the very operations of
# numpy's integer power of a complex array (binary powering, n = 2, 3 as a a and a (a a);
# tests/test_axial_speed_equivalence.py checks they agree to the bit), 2x faster there
_POWER_LAYERS = ((2, 3, 1), (3, 5, 2), (5, 9, 4), (9, 17, 8), (17, 20, 16))  # P[lo:hi] = P[1:hi-p] P[p]
_POWER_MIN_SIZE = 400  # below, numpy's power is faster


def _powers(kappa, min_size=_POWER_MIN_SIZE):
    """kappa[..., None] ** arange(20), shape kappa.shape + (20,)."""
    if kappa.size < min_size:
        return kappa[..., None] ** _POWERS
    re = np.empty((_SERIES_TERMS,) + kappa.shape)
    im = np.empty((_SERIES_TERMS,) + kappa.shape)
    re[0], im[0] = 1.0, 0.0
    re[1], im[1] = kappa.real, kappa.imag
    for lo, hi, p in _POWER_LAYERS:
        ar, ai, br, bi = re[1:hi - p], im[1:hi - p], re[p], im[p]
        np.subtract(ar * br, ai * bi, out=re[lo:hi])
        np.add(ar * bi, ai * br, out=im[lo:hi])
    P = np.empty(kappa.shape + (_SERIES_TERMS,), dtype=complex)
    P.real = np.moveaxis(re, 0, -1)
    P.imag = np.moveaxis(im, 0, -1)
    return P


def _series_response(kappa, beta):
    """Functionals of y*, y** (F = 1, F = rho + x is built by the caller) by series.

    kappa : complex ndarray, shape (K, N), |kappa|^(1/4) < SERIES_LIMIT; each row is one
    block of Phi_k evaluations (module notes).

    Returns the solution data for forcing F = 1 and F = x: (int y, int x y, y(1)),
    each of shape (2, K, N), axis 0 the forcing (1 | x); forcing already divided by eps~.
    """
    # Phi_0 .. Phi_7, (8, K, N), copied contiguous (ufuncs on the strided view cost 3x)
    F = (_powers(kappa) @ _PHI_COEF_C).transpose(2, 0, 1).copy()
    # y = a f2 + b f3 + g0 f4 + g1 f5 with (g0, g1) = (1, 0) | (0, 1): the same 2x2
    # system [[F0, F1], [m21, m22]] (a, b) = (r1, r2) for both forcings
    F0, F1 = F[0], F[1]
    bk = beta * kappa
    bF = bk * F[2:6]                            # beta kappa F2 .. F5
    m21 = kappa * F[3] + bF[0]
    m22 = F0 + bF[1]
    det = F0 * m22 - F1 * m21
    r1 = -F[2:4]                                # -(g0 F2 + g1 F3)
    r2 = -beta * 1.0 - (F[1:3] + bF[2:4])       # -beta (g0 + g1) - g0 (F1 + bk F4) - g1 (F2 + bk F5)
    a = (r1 * m22 - F1 * r2) / det
    b = (F0 * r2 - m21 * r1) / det
    # integral of f_k = F_{k+1};  integral of x f_k = F_{k+1} - F_{k+2};  f_k(1) = F_k:
    # (y(1), int y, int x y)[q] = a G[q, 0] + b G[q, 1] + G[q, 2 + forcing] with
    # G[:, j] = (F_{2+j}, F_{3+j}, F_{3+j} - F_{4+j})
    G = np.empty((3, 4) + kappa.shape, dtype=complex)
    G[0] = F[2:6]
    G[1] = F[3:7]
    np.subtract(F[3:7], F[4:8], out=G[2])
    y1, iy, ixy = a * G[:, :1] + b * G[:, 1:2] + G[:, 2:]
    return iy, ixy, y1


def _exponential_response(kappa, beta):
    """Same as :func:`_series_response`, by the bounded exponential basis (|kappa| large).

    Vectorised: kappa of any shape; (int y, int x y, y(1)) each of shape (2,) + kappa.shape.
    """
    Ls = kappa[..., None] ** 0.25 * _ROOTS4  # (..., 4) fourth roots
    xs = np.where(Ls.real > 0, 1.0, 0.0)
    # basis e_j(x) = exp(L_j (x - x_j)), x_j = 1 if Re L_j > 0 else 0: |e_j| <= 1 on [0, 1]
    e0 = np.exp(-Ls * xs)
    B = np.empty((3,) + Ls.shape, dtype=complex)  # e_j(1), int e_j, int x e_j
    e1 = np.exp(Ls * (1.0 - xs), out=B[0])
    # particular solution y_p = -(g0 + g1 x) / kappa; the homogeneous part satisfies
    # y_h(0) = g0/kappa, y_h'(0) = g1/kappa, y_h''(1) = 0, y_h'''(1) + beta kappa y_h(1) = 0
    M = np.empty(kappa.shape + (4, 4), dtype=complex)
    M[..., 0, :] = e0
    np.multiply(Ls, e0, out=M[..., 1, :])
    np.multiply(Ls ** 2, e1, out=M[..., 2, :])
    np.add(Ls ** 3 * e1, beta * kappa[..., None] * e1, out=M[..., 3, :])
    I0 = np.divide(e1 - e0, Ls, out=B[1])    # integral of exp(L (x - x0)) over [0, 1]
    np.subtract(e1 / Ls, I0 / Ls, out=B[2])  # integral of x exp(L (x - x0))
    inv = 1.0 / kappa
    rhs = np.zeros((2,) + kappa.shape + (4, 1), dtype=complex)  # forcing (1 | x): one solve each
    rhs[0, ..., 0, 0] = inv
    rhs[1, ..., 1, 0] = inv
    c = np.linalg.solve(M, rhs)[..., 0]
    # (y(1), int y, int x y) = sum_j c_j (e_j(1), int e_j, int x e_j) minus the particular
    # solution's (g0 + g1, g0 + g1/2, g0/2 + g1/3) / kappa
    y1, iy, ixy = (np.add.reduce(c * B[:, None], axis=-1)
                   - _EXP_PARTICULAR.reshape((3, 2) + (1,) * kappa.ndim) / kappa)
    return iy, ixy, y1


_EXP_PARTICULAR = np.array([[1.0, 1.0], [1.0, 0.5], [0.5, 1.0 / 3]])  # (y(1), int y, int x y), forcing


def _responses(kappa, rho: float, beta: float) -> np.ndarray:
    """eps~ (Y0, Y1, Y2) of :func:`cantilever_response`, shape (3, K, N), for kappa (K, N).

    One row of kappa per circular component (a block of Phi_k evaluations); the
    LAMBDA_LIMIT error reports the first row over the limit.
    """
    lam = np.abs(kappa) ** 0.25
    if lam.max(initial=0.0) < SERIES_LIMIT:  # all series (NaN goes on to the exponential basis)
        iy, ixy, y1 = _series_response(kappa, beta)
    else:
        series = lam < SERIES_LIMIT
        if (lam > LAMBDA_LIMIT).any():
            for row in lam:
                if np.any(row > LAMBDA_LIMIT):
                    raise NumericalError(f"axial rod: |lambda| = {row.max():.3g} exceeds {LAMBDA_LIMIT:g}; the "
                                         "frequency is too high for the closed form (reduce the frequency band)")
        if not series.any():
            iy, ixy, y1 = _exponential_response(kappa, beta)
        else:
            # (int y, int x y, y(1)), forcing (1 | x), point
            parts = np.empty((3, 2) + kappa.shape, dtype=complex)
            expo = ~series
            parts[:, :, expo] = _exponential_response(kappa[expo], beta)
            counts = series.sum(axis=1)
            if (counts == counts[0]).all():
                parts[:, :, series] = np.reshape(
                    _series_response(kappa[series].reshape(len(counts), -1), beta), (3, 2, -1))
            else:
                for r, m in enumerate(series):
                    if m.any():
                        parts[:, :, r, m] = np.reshape(_series_response(kappa[r, m][None], beta), (3, 2, -1))
            iy, ixy, y1 = parts
    # <f> = (int f + beta f(1)) / (1 + beta); y* = (1-forcing solution) / eps~,
    # y** = (rho * y_1 + y_x) / eps~:  Y1 = <(rho + x) y_1>, Y2 = rho Y1 + <(rho + x) y_x>
    Y = np.empty((3,) + kappa.shape, dtype=complex)
    np.divide(iy[0] + beta * y1[0], 1 + beta, out=Y[0])
    np.divide(rho * iy + ixy + beta * (1 + rho) * y1, 1 + beta, out=Y[1:])
    Y[2] += rho * Y[1]
    return Y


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
    Y = _responses(kappa.reshape(1, -1), rho, beta).reshape((3,) + kappa.shape)
    return (Y / np.reshape(eps_t, np.shape(eps_t) if np.ndim(eps_t) == 0
                           else kappa.shape)).reshape((3,) + shape)


def _assemble(E, shape):
    """The 6x6 matrices, shape shape + (6, 6), from the circular blocks E, shape (4, 2, N).

    E[e, j, n]: block entry e = (r, c) in (0, 0), (0, 1), (1, 0), (1, 1) of B_k (rows
    (M_k, K_k), columns (Omega_k, C_k)), component k = +1, -1 for j = 0, 1, point n.
    Back to components 1, 2: with x_k = x1 + i k x2 and y_k = B_k x_k,
    y1 = (y+ + y-)/2, y2 = (y+ - y-)/(2i), i.e. [[S, D], [-D, S]] with
    S = (b+ + b-)/2, D = i (b+ - b-)/2.
    """
    n = E.shape[-1]
    V = np.empty((2, 2, 4, n), dtype=complex)  # [[S, D], [-D, S]], entry, point
    np.add(E[:, 0], E[:, 1], out=V[0, 0])
    V[0, 0] *= 0.5
    V[1, 1] = V[0, 0]
    np.subtract(E[:, 0], E[:, 1], out=V[0, 1])
    V[0, 1] *= 0.5j
    np.negative(V[0, 1], out=V[1, 0])
    # rows (M1, M2, M3, K1, K2, K3) = 3 R + i, columns (Omega1, Omega2, Omega3~, c1, c2, c3) = 3 C + j
    out = np.zeros((n, 2, 3, 2, 3), dtype=complex)
    out[:, :, :2, :, :2] = V.reshape(2, 2, 2, 2, n).transpose(4, 2, 0, 3, 1)  # (point, R, i, C, j)
    return out.reshape(shape + (6, 6))


@functools.lru_cache(maxsize=64)
def _component_constants(W, d):
    """i k W (sigma_k = s + i k W) and -i k d, as columns (k = +1, -1), read-only."""
    ikw = np.array([[1j * 1 * W], [1j * -1 * W]])
    ikd = np.array([[-1j * 1 * d], [-1j * -1 * d]])
    ikw.flags.writeable = ikd.flags.writeable = False
    return ikw, ikd


_Y_OF_ENTRY = np.array([2, 1, 1, 0])  # block entries (0, 0), (0, 1), (1, 0), (1, 1) carry Y2, Y1, Y1, Y0


def _axial_scalar(s, eps_t, W, rho, beta, mass, l, d):
    """:func:`axial_impedance` for a 0-d s: scalar arithmetic outside the rod solution."""
    kappa, fs = [], []
    for k in (1, -1):
        sig = s + 1j * k * W
        kappa.append(-(sig / W) ** 2 / eps_t)
        fs.append(mass * sig ** 3 / W ** 2)
    Y = _responses(np.array(kappa).reshape(2, 1), rho, beta) / eps_t
    E = []
    for j, k in enumerate((1, -1)):
        f = fs[j]
        Y0, Y1, Y2 = Y[:, j, 0]
        b01 = -1j * k * d * f * l * Y1
        E.append((-f * l * l * Y2, b01, -b01, -f * Y0))
    return _assemble(np.array(E).T.reshape(4, 2, 1), ())


def axial_impedance(s, spin_rate: float, epsilon: float, rho: float, beta: float, tau: float,
                    mass: float, length: float, sign: float) -> np.ndarray:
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
    sign : {+1, -1} or float
        Rod along +3 or -3. A is affine in it, so the sum over n equal rods
        is n times A at their mean sign (used by ImpedanceModel).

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
    # with f = mass sigma_k^3 / W^2; both components at once (axis 0: k = +1, -1)
    if s.ndim == 0:
        return _axial_scalar(s, eps_t, W, rho, beta, mass, l, d)
    ikw, ikd = _component_constants(float(W), float(d))
    eps_t = eps_t.reshape(-1)
    sig = s.reshape(-1) + ikw
    Y = _responses(-(sig / W) ** 2 / eps_t, rho, beta) / eps_t
    f = mass * sig ** 3 / W ** 2
    fl = f * l
    # the products as written (-f l l Y2, -i k d f l Y1, i k d f l Y1, -f Y0) round the same
    # as these (the factors i k d, -1 are exact)
    P = np.empty((4,) + sig.shape, dtype=complex)
    np.multiply(fl, -l, out=P[0])
    np.multiply(ikd, fl, out=P[1])
    np.negative(P[1], out=P[2])
    np.negative(f, out=P[3])
    return _assemble(P * Y[_Y_OF_ENTRY], s.shape)


# the clamped-free roots are derived physics of the core (one definition for every model)
from ..derived import _cantilever_eigenvalues, cantilever_eigenvalues  # noqa: E402,F401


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
