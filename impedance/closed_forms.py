"""Kulla's closed forms: axial-rod functions (eq. 20a-c, 26b), the zero-frequency
stability matrix for rods along the principal axes (eq. 26a, 28), cable booms
(eq. 27, 29a, 29b) and the two axial-rod models of his Ref. 1 (eq. 30-34).

Every function here is an independent statement of a printed formula (or of
its reconstruction where the scan is garbled, see DERIVATION.md); the tests
(tests/test_impedance_closed_forms.py) check each against the general
machinery of :mod:`.model`, :mod:`.radial` and :mod:`.axial`.

Conventions (as in :mod:`.model`): SI units; body frame = principal frame of
the undeformed composite, origin at its centre of mass, spin W (Kulla's
Omega_3 bar) about +3; ``A(s) v = f`` with v = (Omega1, Omega2, Omega3~, c1,
c2, c3) and f = (M1, M2, M3, K1, K2, K3). Kulla's "(mu l + m)" is the rod
mass including its tip mass, and his Z's are then mass-weighted averages
``<f> = (int_0^1 f dx + beta f(1)) / (1 + beta)``, beta = m / (mu l).

Summary of the reconstructed/clarified points (details in DERIVATION.md):

* Eq. 20a as printed matches :func:`.axial.axial_impedance` with no change
  of convention: Kulla's ``j`` is the imaginary unit of ``s = j omega``, his
  superscript ``p`` is ``nu = omega + W`` (the circular component
  ``x1 + i x2``), ``m`` is ``nu = omega - W``. One ``j`` is lost in the scan:
  entry (row M1, column c2) is ``(-G2m - G2p) j``.
* Eq. 26b: ``Z9 = <(rho+x) y**>``, ``Z10 = <(rho+x) y*>``, ``Z11 = <y*>`` of
  the static axial-rod problem ``eps y'''' - y = F``, F = rho + x (y**) or
  1 (y*), i.e. :func:`.axial.cantilever_response` at kappa = 1/eps (the
  circular components at s = 0 have sigma = +/- i W, so both see the same
  kappa = -(sigma/W)^2/eps = 1/eps = lambda^4).
* Eq. 26a is rebuilt from A(0) (:func:`stab_matrix`).
* Eq. 33/34: the scan's 0.0807 stands for 1/beta1^4 = 0.0808907... (0.080891), used exactly
  here (:data:`INV_BETA1_4`).
"""

from __future__ import annotations

from math import factorial

import numpy as np

from ..derived import cantilever_eigenvalues
from ..errors import ConfigError, NumericalError
from ..system import AXIAL, RADIAL, System

#: First root of the clamped-free cantilever, 1 + cos(b) cosh(b) = 0 (from the core:
#: spinstab.derived.cantilever_eigenvalues; 1.8751040687119611).
BETA1 = float(cantilever_eigenvalues(0.0, 1)[0])
#: 1 / beta1^4 = 0.0808907...: the exact constant of eq. 33/34.
INV_BETA1_4 = 1.0 / BETA1 ** 4
#: The constant as the scan prints it in eq. 33/34 (a misprint: 0.24% below 1/beta1^4).
KULLA_PRINTED_0807 = 0.0807

#: |lambda^4| up to which the F-functions use their (exact) power series.
F_SERIES_LIMIT = 2.0
#: Largest |lambda| accepted by the closed forms (exp overflow beyond ~700).
LAMBDA_LIMIT = 600.0

_PRINCIPAL_TOL = 1e-12


# ---------------------------------------------------------------------------
# Eq. 27: cable booms
# ---------------------------------------------------------------------------

def cable_z1(rho, beta=0.0):
    """Z1 of a cable boom (eps = 0, omega = 0), Kulla eq. 27.

    ``Z1 = 0.5 [1 + m/(mu l + m)] l / r``. It is ``<v*>`` for the solution
    ``v* = x / rho`` of ``-(T v')' - v = 1``, v(0) = 0 (DERIVATION.md).

    Parameters
    ----------
    rho : float or array_like
        r / l (> 0; Z1 diverges as rho -> 0).
    beta : float or array_like
        Tip-mass ratio m / (mu l), >= 0.

    Returns
    -------
    float or ndarray (dimensionless)
    """
    rho = np.asarray(rho, dtype=float)
    if np.any(rho <= 0):
        raise ConfigError("rho", f"eq. 27 needs the root off the spin axis (rho > 0), got {rho}")
    return 0.5 * (1.0 + _tip_fraction(beta)) / rho


def cable_z8(rho, beta=0.0):
    """Z8 of a cable boom (eps = 0, omega = 0), Kulla eq. 27.

    ``Z8 = 1/3 + 0.5 r/l + (2/3 + 0.5 r/l) m/(mu l + m)``, i.e.
    ``<(rho + x) x>``: the cable lines up with the tilted spin vector,
    ``w** = x`` (DERIVATION.md).

    Parameters
    ----------
    rho : float or array_like
        r / l (>= 0).
    beta : float or array_like
        Tip-mass ratio m / (mu l), >= 0.

    Returns
    -------
    float or ndarray (dimensionless)
    """
    rho = np.asarray(rho, dtype=float)
    return 1.0 / 3.0 + 0.5 * rho + (2.0 / 3.0 + 0.5 * rho) * _tip_fraction(beta)


def _tip_fraction(beta):
    """m / (mu l + m) from the tip-mass ratio beta = m / (mu l) (validated >= 0)."""
    beta = np.asarray(beta, dtype=float)
    if np.any(beta < 0):
        raise ConfigError("beta", f"tip-mass ratio must be >= 0, got {beta}")
    return beta / (1.0 + beta)


# ---------------------------------------------------------------------------
# Eq. 20c, 26b: the F-functions and Z9..Z11
# ---------------------------------------------------------------------------

def _series_coefficients(terms=14):
    m = np.arange(terms)
    fact = np.array([float(factorial(k)) for k in range(4 * terms + 4)])
    p = (-4.0) ** m
    d = p / fact[4 * m]
    d[0] = 2.0  # D = 1 + cosh cos = 2 + sum_{m>=1} (-4)^m t^m / (4m)!
    n15 = p * (1.0 / (3.0 * fact[4 * m]) - 4.0 / fact[4 * m + 3])
    n16 = p * (2.0 / fact[4 * m + 2] - 0.5 / fact[4 * m])
    n17 = p * (1.0 / fact[4 * m] - 2.0 / fact[4 * m + 1])
    n15[0] = n16[0] = n17[0] = 0.0  # exact cancellation of the rigid terms lambda^4/3 etc.
    return d, n15, n16, n17


_SERIES = _series_coefficients()


def kulla_f_reduced(lam4):
    """F15/lambda^4, F16/lambda^4, F17/lambda^4 of Kulla eq. 20c.

    The printed functions (with ch = cosh, sh = sinh)::

        F15 = -lam (ch lam sin lam - sh lam cos lam) / (ch lam cos lam + 1) + lam^4 / 3
        F16 =  lam^2 sh lam sin lam / (ch lam cos lam + 1) - lam^4 / 2
        F17 = -lam^3 (ch lam sin lam + sh lam cos lam) / (ch lam cos lam + 1) + lam^4

    are entire in lambda^4 over the denominator (every term is invariant
    under lam -> i lam), so any fourth root may be taken. They are divided by
    lambda^4 here, which is how they enter eq. 20b and 26b. For
    |lambda^4| <= :data:`F_SERIES_LIMIT` the exact power series in
    t = lambda^4 is used, in which the rigid terms (lam^4/3, lam^4/2, lam^4)
    cancel term by term (the printed form loses ~ -log10|t| digits there)::

        D   = 1 + cosh cos = 2 + sum_{m>=1} (-4)^m t^m / (4m)!
        F15 = t N15 / D,  N15 = sum_{m>=1} (-4)^m [1/(3 (4m)!) - 4/(4m+3)!] t^m
        F16 = t N16 / D,  N16 = sum_{m>=1} (-4)^m [2/(4m+2)! - 1/(2 (4m)!)] t^m
        F17 = t N17 / D,  N17 = sum_{m>=1} (-4)^m [1/(4m)! - 2/(4m+1)!] t^m

    Above it the printed form is evaluated with numerator and denominator
    divided by cosh(lam) (no overflow).

    Parameters
    ----------
    lam4 : complex or array_like
        lambda^4 = nu^2 mu l^4 / EI (dimensionless).

    Returns
    -------
    tuple of 3 ndarrays (complex), shape np.shape(lam4)

    Raises
    ------
    NumericalError
        At a root of the denominator (a non-rotating cantilever frequency,
        nu = omega_n) or for |lambda| > :data:`LAMBDA_LIMIT`.
    """
    t = np.asarray(lam4, dtype=complex)
    if not np.all(np.isfinite(t)):
        raise NumericalError(f"Kulla F-functions: lambda^4 must be finite, got {t}")
    flat = t.reshape(-1)
    out = np.empty((3, flat.size), dtype=complex)
    small = np.abs(flat) <= F_SERIES_LIMIT
    if np.any(small):
        ts = flat[small]
        powers = ts[None, :] ** np.arange(len(_SERIES[0]))[:, None]
        d, n15, n16, n17 = (c @ powers for c in _SERIES)
        out[:, small] = np.array([n15, n16, n17]) / d
    if np.any(~small):
        tl = flat[~small]
        lam = tl ** 0.25  # principal root: Re(lam) > 0, so 1/cosh(lam) is bounded
        if np.any(np.abs(lam) > LAMBDA_LIMIT):
            raise NumericalError(f"Kulla F-functions: |lambda| = {np.abs(lam).max():.4g} exceeds "
                                 f"{LAMBDA_LIMIT:g} (frequency too high for the closed form)")
        th, sech = np.tanh(lam), 1.0 / np.cosh(lam)
        c, s = np.cos(lam), np.sin(lam)
        den = c + sech  # (cosh cos + 1) / cosh
        sh_over_ch_sin = th * s
        out[0, ~small] = -lam * (s - th * c) / den / tl + 1.0 / 3.0
        out[1, ~small] = lam ** 2 * sh_over_ch_sin / den / tl - 0.5
        out[2, ~small] = -lam ** 3 * (s + th * c) / den / tl + 1.0
    if not np.all(np.isfinite(out)):
        raise NumericalError("Kulla F-functions: non-finite value (lambda at a root of "
                             "cosh(lambda) cos(lambda) + 1, a non-rotating cantilever frequency)")
    return tuple(o.reshape(t.shape) for o in out)


def kulla_f_functions(lam4):
    """F15, F16, F17 of Kulla eq. 20c (see :func:`kulla_f_reduced`).

    Parameters
    ----------
    lam4 : complex or array_like
        lambda^4.

    Returns
    -------
    tuple of 3 ndarrays (complex), shape np.shape(lam4)
    """
    t = np.asarray(lam4, dtype=complex)
    return tuple(t * f for f in kulla_f_reduced(t))


def kulla_axial_z(epsilon, rho):
    """Z9, Z10, Z11 of Kulla eq. 26b (axial rod, omega = 0, no tip mass).

    ``Z9 = (-F15 + 2 rho F16 - rho^2 F17)/lambda^4``,
    ``Z10 = (F16 - rho F17)/lambda^4``, ``Z11 = -F17/lambda^4`` with
    lambda^4 = W^2 mu l^4 / EI = 1/eps (eq. 20c at nu = W, omega = 0).

    They are ``Z9 = <(rho+x) y**>``, ``Z10 = <(rho+x) y*>``, ``Z11 = <y*>``
    for the body-frame static deflections ``eps y'''' - y = F`` (eq. 14a/b at
    s = 0) with F = rho + x and F = 1, i.e. the (Y2, Y1, Y0) of
    :func:`.axial.cantilever_response` at kappa = 1/eps (DERIVATION.md).

    Parameters
    ----------
    epsilon : float or array_like
        EI / (W^2 mu l^4), > 0.
    rho : float or array_like
        r / l (distance of the root from the centre of mass along the rod).

    Returns
    -------
    tuple (Z9, Z10, Z11) of floats or ndarrays (dimensionless); each has a
    pole where eps = 1/beta_n^4 (the rod's n-th non-rotating frequency
    equals W), the first at eps = :data:`INV_BETA1_4`.
    """
    eps = np.asarray(epsilon, dtype=float)
    rho = np.asarray(rho, dtype=float)
    if np.any(eps <= 0):
        raise ConfigError("epsilon", f"must be > 0, got {eps}")
    f15, f16, f17 = (f.real for f in kulla_f_reduced(1.0 / eps))
    return (-f15 + 2 * rho * f16 - rho ** 2 * f17, f16 - rho * f17, -f17)


def _z9_from_lam4(lam4, rho):
    """Z9 of eq. 26b as a function of lambda^4 = 1/eps (regular at lambda = 0)."""
    lam4 = np.asarray(lam4, dtype=float)
    if np.any(lam4 < 0):
        raise ConfigError("lambda^4", f"must be >= 0, got {lam4}")
    f15, f16, f17 = (f.real for f in kulla_f_reduced(lam4))
    return -f15 + 2 * rho * f16 - rho ** 2 * f17


def _neumann_static(t, beta, F0, F1, max_terms=400):
    """Functionals (int u, int x u, u(1)) of u'''' - t u = F0 + F1 x, clamped-free with tip mass.

    Tip: u'''(1) + beta t u(1) = -beta F(1). Series u = sum t^n u_n in the
    distributed term only (each u_n a polynomial; the tip term beta t is kept
    exact in every order), for small t where the exponential basis cancels.
    """
    from numpy.polynomial import Polynomial as P

    one = P([1.0])

    def solve(q, tip_rhs):
        # u'''' = q, u(0) = u'(0) = 0, u''(1) = 0, u'''(1) + beta t u(1) = tip_rhs
        p = q.integ(4)  # p(0) = p'(0) = p''(0) = p'''(0) = 0
        # u = p + a x^2 + b x^3
        A = np.array([[2.0, 6.0], [beta * t, 6.0 + beta * t]])
        r = np.array([-p.deriv(2)(1.0), tip_rhs - p.deriv(3)(1.0) - beta * t * p(1.0)])
        a, b = np.linalg.solve(A, r)
        return p + P([0.0, 0.0, a, b])

    F = P([F0, F1])
    u_n = solve(F, -beta * (F0 + F1))
    total = u_n
    tn = 1.0
    for _ in range(max_terms):
        u_n = solve(u_n, 0.0)
        tn *= t
        term = tn * u_n
        total = total + term
        size = max(abs(total(1.0)), abs(total.integ()(1.0)))
        if max(abs(term(1.0)), abs(term.integ()(1.0))) <= 1e-17 * size:
            break
    else:
        raise NumericalError(f"axial-rod static series did not converge (t = {t:g}, beta = {beta:g})")
    iu = total.integ()(1.0)
    ixu = (P([0.0, 1.0]) * total).integ()(1.0)
    return iu, ixu, total(1.0)


def _exponential_static(t, beta, F0, F1):
    """Same as :func:`_neumann_static` in the bounded basis exp(-lam x), exp(lam (x-1)), cos, sin."""
    lam = t ** 0.25
    em = np.exp(-lam)

    def basis(x, k):  # k-th derivative / lam^k
        return np.array([(-1.0) ** k * np.exp(-lam * x), np.exp(lam * (x - 1.0)),
                         np.cos(lam * x + k * np.pi / 2), np.sin(lam * x + k * np.pi / 2)])

    # u = -F/t + h; h'''' = t h, h(0) = F0/t, h'(0) = F1/t, h''(1) = 0, h'''(1) + beta t h(1) = 0
    M = np.array([basis(0.0, 0), basis(0.0, 1), basis(1.0, 2), basis(1.0, 3) + beta * lam * basis(1.0, 0)])
    c = np.linalg.solve(M, np.array([F0 / t, F1 / (t * lam), 0.0, 0.0]))
    s, co = np.sin(lam), np.cos(lam)
    I0 = np.array([(1 - em) / lam, (1 - em) / lam, s / lam, (1 - co) / lam])
    I1 = np.array([(1 - em * (1 + lam)) / lam ** 2, 1 / lam - (1 - em) / lam ** 2,
                   s / lam + (co - 1) / lam ** 2, -co / lam + s / lam ** 2])
    iu = c @ I0 - (F0 + F1 / 2) / t
    ixu = c @ I1 - (F0 / 2 + F1 / 3) / t
    u1 = c @ basis(1.0, 0) - (F0 + F1) / t
    return iu, ixu, u1


def axial_z_integrals(epsilon: float, rho: float, beta: float = 0.0):
    """Z9, Z10, Z11 of an axial rod at omega = 0, extended to a tip mass.

    The static body-frame problem (eq. 14a/b at s = 0, in units of l)::

        eps y'''' - y = F,  y(0) = y'(0) = y''(1) = 0,
        eps y'''(1) + beta y(1) = -beta F(1)          (tip mass m = beta mu l)

    with F = rho + x (y**) and F = 1 (y*); ``Z9 = <(rho+x) y**>``,
    ``Z10 = <(rho+x) y*>``, ``Z11 = <y*>`` (mass-weighted, as Kulla's
    "(mu l + m) Z"). For beta = 0 these are eq. 26b (:func:`kulla_axial_z`).
    Solved in closed form: for t = 1/eps <= 1 by a series in t with
    polynomial terms (no cancellation), above it in the basis exp(-lam x),
    exp(lam (x - 1)), cos(lam x), sin(lam x) (lam = t^(1/4)), which is
    bounded for every lam.

    Parameters
    ----------
    epsilon : float
        EI / (W^2 mu l^4), > 0.
    rho : float
        r / l.
    beta : float
        Tip-mass ratio m / (mu l), >= 0.

    Returns
    -------
    tuple of 3 floats (Z9, Z10, Z11), dimensionless.
    """
    if not epsilon > 0:
        raise ConfigError("epsilon", f"must be > 0, got {epsilon}")
    if not beta >= 0:
        raise ConfigError("beta", f"tip-mass ratio must be >= 0, got {beta}")
    t = 1.0 / float(epsilon)
    if t ** 0.25 > LAMBDA_LIMIT:
        raise NumericalError(f"axial rod: lambda = {t ** 0.25:.4g} > {LAMBDA_LIMIT:g} (eps = {epsilon:g})")
    solver = _neumann_static if (t <= 1.0 and beta * t <= 1.0) else _exponential_static
    out = []
    for F0, F1 in ((1.0, 0.0), (rho, 1.0)):
        iu, ixu, u1 = solver(t, beta, F0, F1)
        # y = t u; <f> = (int f + beta f(1)) / (1 + beta)
        out.append((t * iu, t * ixu, t * u1))
    (a0, a1, a2), (b0, b1, b2) = out
    z11 = (a0 + beta * a2) / (1 + beta)
    z10 = (rho * a0 + a1 + beta * (1 + rho) * a2) / (1 + beta)
    z9 = (rho * b0 + b1 + beta * (1 + rho) * b2) / (1 + beta)
    res = (float(z9), float(z10), float(z11))
    if not all(np.isfinite(res)):
        raise NumericalError(f"axial rod at a non-rotating frequency = W (eps = {epsilon:g}, beta = {beta:g})")
    return res


# ---------------------------------------------------------------------------
# Eq. 20a, 20b: the printed axial-rod impedance matrix
# ---------------------------------------------------------------------------

def kulla_g_functions(nu, spin_rate, bending_stiffness, mass_per_length, length, root):
    """G1, G2, G3 of Kulla eq. 20b at inertial frequency nu.

    ``G1 = EI (F15 - 2 rho F16 + rho^2 F17) / (2 nu l)``,
    ``G2 = EI (F16 - rho F17) / (2 nu l^2)``, ``G3 = EI F17 / (2 nu l^3)``,
    lambda^4 = nu^2 mu l^4 / EI. Written as ``G1 = mu l^3 nu (F15 - ...)/(2
    lambda^4)`` etc. (identical, since EI lambda^4 / nu = nu mu l^4), which
    is regular at nu = 0.

    Parameters
    ----------
    nu : complex or array_like
        omega +/- W in rad/s.
    spin_rate : float
        W, rad/s (unused; kept for a uniform signature).
    bending_stiffness, mass_per_length, length, root : float
        EI (N m^2), mu (kg/m), l (m), r (m, root distance from the centre of
        mass along the rod).

    Returns
    -------
    tuple of 3 ndarrays (complex): G1 in kg m^2/s, G2 in kg m/s, G3 in kg/s.
    """
    nu = np.asarray(nu, dtype=complex)
    EI, mu, l = bending_stiffness, mass_per_length, length
    rho = root / l
    f15, f16, f17 = kulla_f_reduced(nu ** 2 * mu * l ** 4 / EI)
    g1 = mu * l ** 3 * nu * (f15 - 2 * rho * f16 + rho ** 2 * f17) / 2
    g2 = mu * l ** 2 * nu * (f16 - rho * f17) / 2
    g3 = mu * l * nu * f17 / 2
    return g1, g2, g3


def kulla_axial_matrix(omega, spin_rate: float, bending_stiffness: float, mass_per_length: float,
                       length: float, root: float, sign: int = 1) -> np.ndarray:
    """The printed axial-rod impedance A_axi of Kulla eq. 20a (no tip mass, no damping).

    With superscript m for nu = omega - W and p for nu = omega + W and
    ``j`` the imaginary unit of s = j omega (eq. 16)::

        [(-G1m-G1p) j,  -G1m+G1p,    0,  G2m-G2p,      (-G2m-G2p) j,  0]
        [ G1m-G1p,     (-G1m-G1p) j, 0, (G2m+G2p) j,    G2m-G2p,      0]
        [ 0,            0,           0,  0,             0,            0]
        [-G2m+G2p,     (G2m+G2p) j,  0, (-G3m-G3p) j,  -G3m+G3p,      0]
        [(-G2m-G2p) j, -G2m+G2p,     0,  G3m-G3p,      (-G3m-G3p) j,  0]
        [ 0,            0,           0,  0,             0,            0]

    The scan drops the ``j`` of entry (1, 5) (row M1, column c2); it is
    restored here (the block must commute with rotations about axis 3, and
    with it the matrix equals :func:`.axial.axial_impedance` to round-off,
    DERIVATION.md). The printed matrix is for a rod along +3; for a rod
    along -3 (``sign=-1``) the rotation-translation blocks change sign
    (mirror z -> -z: Omega1,2 and M1,2 flip, c1,2 and K1,2 do not, W stays).

    Parameters
    ----------
    omega : complex or array_like
        Body-frame frequency, rad/s (s = j omega; complex omega = -j s
        continues the matrix off the frequency axis).
    spin_rate : float
        W, rad/s.
    bending_stiffness, mass_per_length, length : float
        EI (N m^2), mu (kg/m), l (m).
    root : float
        r: distance of the root from the centre of mass along the rod, m.
    sign : {+1, -1}
        Rod along +3 or -3.

    Returns
    -------
    ndarray, complex, shape np.shape(omega) + (6, 6)
        Rows (M1, M2, M3, K1, K2, K3), columns (Omega1, Omega2, Omega3~, c1,
        c2, c3); elastic part only (the rigid rod belongs to A_rig).
    """
    if sign not in (1, -1):
        raise ConfigError("sign", f"must be +1 or -1, got {sign!r}")
    om = np.asarray(omega, dtype=complex)
    j = 1j
    args = (spin_rate, bending_stiffness, mass_per_length, length, root)
    g1m, g2m, g3m = kulla_g_functions(om - spin_rate, *args)
    g1p, g2p, g3p = kulla_g_functions(om + spin_rate, *args)
    A = np.zeros(om.shape + (6, 6), dtype=complex)
    A[..., 0, 0] = (-g1m - g1p) * j
    A[..., 0, 1] = -g1m + g1p
    A[..., 0, 3] = g2m - g2p
    A[..., 0, 4] = (-g2m - g2p) * j  # the scan prints -G2m - G2p (j lost)
    A[..., 1, 0] = g1m - g1p
    A[..., 1, 1] = (-g1m - g1p) * j
    A[..., 1, 3] = (g2m + g2p) * j
    A[..., 1, 4] = g2m - g2p
    A[..., 3, 0] = -g2m + g2p
    A[..., 3, 1] = (g2m + g2p) * j
    A[..., 3, 3] = (-g3m - g3p) * j
    A[..., 3, 4] = -g3m + g3p
    A[..., 4, 0] = (-g2m - g2p) * j
    A[..., 4, 1] = -g2m + g2p
    A[..., 4, 3] = g3m - g3p
    A[..., 4, 4] = (-g3m - g3p) * j
    if sign == -1:
        A[..., 0:2, 3:5] *= -1
        A[..., 3:5, 0:2] *= -1
    return A


# ---------------------------------------------------------------------------
# Eq. 26a, 28: rods along the principal axes
# ---------------------------------------------------------------------------

def _axis_index(axis) -> int:
    if axis not in (1, 2):
        raise ConfigError("axis", f"must be 1 or 2, got {axis!r}")
    return axis


def principal_axis_rods(system: System):
    """Classify the rods for eq. 26a: along +/-1 ("1"), +/-2 ("2") or +/-3 ("3").

    Returns
    -------
    list of (axis, RodFrame), axis in {"1", "2", "3"}

    Raises
    ------
    ConfigError
        For a radial rod not along a principal axis (azimuth not a multiple
        of 90 degrees) or a composite with I12 != 0.
    """
    J = system.mass_properties.inertia
    if abs(J[0, 1]) > 1e-9 * np.abs(np.diag(J)).max():
        raise ConfigError("rods", f"eq. 26a needs axes 1, 2 principal (I12 = {J[0, 1]:.6g} kg m^2)")
    out = []
    for fr in system.rod_frames:
        if fr.rod.kind == AXIAL:
            out.append(("3", fr))
            continue
        e = fr.direction
        if abs(abs(e[0]) - 1.0) <= _PRINCIPAL_TOL:
            out.append(("1", fr))
        elif abs(abs(e[1]) - 1.0) <= _PRINCIPAL_TOL:
            out.append(("2", fr))
        else:
            raise ConfigError(f"rods[{fr.index}].azimuth_deg",
                              f"eq. 26a-29 cover rods along the principal axes only (azimuth 0, 90, 180 "
                              f"or 270 degrees), got {fr.rod.azimuth_deg:g}")
    return out


def rod_z_values(frame, z: str = "exact"):
    """Kulla's Z's of one rod at omega = 0 (mass-weighted, with tip mass).

    Parameters
    ----------
    frame : RodFrame
    z : {"exact", "cable"}
        Radial rods: "exact" solves eq. 9 (:class:`.radial.RadialRodSolver`
        at s = 0); "cable" uses eq. 27 (eps = 0). Axial rods always use the
        closed form :func:`axial_z_integrals`.

    Returns
    -------
    dict
        Radial: {"Z1", "Z8"}; axial: {"Z9", "Z10", "Z11"} (dimensionless).
    """
    if z not in ("exact", "cable"):
        raise ConfigError("z", f"must be 'exact' or 'cable', got {z!r}")
    if frame.rod.kind == RADIAL:
        if z == "cable":
            return {"Z1": float(cable_z1(frame.rho, frame.tip_mass_ratio)),
                    "Z8": float(cable_z8(frame.rho, frame.tip_mass_ratio))}
        from .radial import RadialRodSolver

        Z = RadialRodSolver(frame.epsilon, frame.rho, frame.tip_mass_ratio).z_integrals(0.0)
        return {"Z1": float(Z[0].real), "Z8": float(Z[7].real)}
    z9, z10, z11 = axial_z_integrals(frame.epsilon, frame.rho, frame.tip_mass_ratio)
    return {"Z9": z9, "Z10": z10, "Z11": z11}


def stab_matrix(system: System, axis: int = 2, z: str = "exact") -> np.ndarray:
    """Kulla's A_stab (eq. 26a), rebuilt from A(0), for rods along the principal axes.

    For ``axis=2`` (Kulla's case: "stability with respect to rotation of
    axis beta2") the rows are (M2, K1) and the columns (Omega1, c2) of A(0);
    with "mass" = mu l + m, i = rods along +/-1, j = along +/-2, k = axial,
    d = +1 (rod along +3, Kulla's k+) or -1 (k-)::

        A_stab = W [[-(I3 - I1) - R/W + S_i mass l^2 Z8 + S_j mass h^2 Z1 + S_k mass l^2 Z9,
                     -S_j mass h Z1 - S_k d mass l Z10],
                    [ S_j mass h Z1 + S_k d mass l Z10,
                     -M - S_j mass Z1 - S_k mass Z11]]

    (I1, I3, M composite; h the root height above the composite equatorial
    plane). The scan loses M and the S_j Z1 term of the lower right entry and
    interleaves the rows; see DERIVATION.md. ``axis=1`` is the pair (Omega2,
    c1), written in the frame turned by +90 degrees about 3 (1' = 2,
    2' = -1): rows (-M1, K2), columns (Omega2, -c1), I1 -> I2 and the roles of
    the rods along 1 and 2 exchanged, so that it has the same form.

    Parameters
    ----------
    system : System
        Radial rods along +/-1, +/-2 only (any axial rods).
    axis : {1, 2}
    z : {"exact", "cable"}
        Source of Z1, Z8 (:func:`rod_z_values`).

    Returns
    -------
    ndarray, shape (2, 2)
        Units: [0, 0] kg m^2/s, [0, 1] and [1, 0] kg m/s, [1, 1] kg/s.
    """
    axis = _axis_index(axis)
    W = system.spin_rate
    J = system.mass_properties.inertia
    M = system.mass_properties.mass
    Iperp = J[0, 0] if axis == 2 else J[1, 1]
    along_i, along_j = ("1", "2") if axis == 2 else ("2", "1")
    a11 = -(J[2, 2] - Iperp) - system.rotor_momentum / W
    a12 = 0.0
    a22 = -M
    for where, fr in principal_axis_rods(system):
        rod = fr.rod
        mass = rod.mass + rod.tip_mass
        l, h = rod.length, fr.h
        Z = rod_z_values(fr, z)
        if where == along_i:
            a11 += mass * l * l * Z["Z8"]
        elif where == along_j:
            a11 += mass * h * h * Z["Z1"]
            a12 -= mass * h * Z["Z1"]
            a22 -= mass * Z["Z1"]
        else:
            a11 += mass * l * l * Z["Z9"]
            a12 -= fr.sign * mass * l * Z["Z10"]
            a22 -= mass * Z["Z11"]
    return W * np.array([[a11, a12], [-a12, a22]])


def stab_margin(system: System, axis: int = 2, z: str = "exact") -> float:
    """Zero-frequency margin from eq. 26a, kg m^2 (the diagonal entry of K).

    Free translation: ``-(A11 - A12 A21 / A22) / W`` = det(A_stab) / (W^2
    |A22 / W|) (Kulla: "stable if the determinant ... is positive", since
    A22 < 0); fixed: ``-A11 / W``, eq. 28. ``axis=2`` gives K[0, 0],
    ``axis=1`` K[1, 1] of :meth:`.model.ImpedanceModel.margin_matrix`.

    Returns
    -------
    float, kg m^2
    """
    A = stab_matrix(system, axis, z) / system.spin_rate
    if system.translation == "fixed":
        return float(-A[0, 0])
    if not A[1, 1] < 0:
        raise NumericalError(f"eq. 26a: translational entry A22/W = {A[1, 1]:.6g} kg is not negative "
                             "(an axial rod beyond its first non-rotating frequency?)")
    return float(-(A[0, 0] - A[0, 1] * A[1, 0] / A[1, 1]))


def reduced_criterion(system: System, axis: int = 2, z: str = "exact") -> float:
    """Left side of Kulla eq. 28 (origin inertially fixed), kg m^2; stable if >= 0.

    ``I3 - I1 - S_i (mu l + m) l^2 Z8 - S_j (mu l + m) h^2 Z1
    - S_k (mu l + m) l^2 Z9 + R/W`` (composite I's; rods along the principal
    axes; ``axis=1``: I1 -> I2 and rods along 1 and 2 exchanged). Note that
    it does not see a supercritical axial rod (impedance/DERIVATION.md, "Reference results and checks").

    Returns
    -------
    float, kg m^2
    """
    return float(-stab_matrix(system, axis, z)[0, 0] / system.spin_rate)


def cable_boom_criterion(system: System, axis: int = 2) -> float:
    """Left side of Kulla eq. 29a with eq. 29b (cable booms, origin fixed), kg m^2.

    In terms of the central body alone (I~1, I~3, M~, its centre of mass at
    height h~ above the composite equatorial plane)::

        I~3 - I~1 - dI1 + S_i (mu l + m) [0.5 + r/l + 0.5 m/(mu l + m)] r l
                        - S_j (mu l + m) h^2 [0.5 + 0.5 m/(mu l + m)] l / r + R/W
        dI1 = M~ h~^2 + S_i (mu l + m) h^2 + S_j (mu l + m) h^2          (29b)

    It equals eq. 28 with the cable values of eq. 27 (DERIVATION.md).
    ``axis=1``: I~1 -> I~2, rods along 1 and 2 exchanged.

    Parameters
    ----------
    system : System
        Radial rods along +/-1, +/-2 only; composite centre of mass on the
        body's spin axis (Kulla: shift along 3 only). Translation is taken as
        fixed whatever ``system.translation`` says.

    Returns
    -------
    float, kg m^2
    """
    axis = _axis_index(axis)
    c = system.mass_properties.center_of_mass
    scale = max([abs(fr.r) + fr.rod.length for fr in system.rod_frames] + [1.0])
    if np.hypot(c[0], c[1]) > 1e-12 * scale:
        raise ConfigError("rods", "eq. 29a assumes the rods shift the centre of mass along the spin axis only; "
                          f"here it moves by ({c[0]:.6g}, {c[1]:.6g}) m in the equatorial plane")
    body = system.body
    I_perp = body.inertia[0] if axis == 2 else body.inertia[1]
    h_body = -c[2]
    along_i, along_j = ("1", "2") if axis == 2 else ("2", "1")
    total = body.inertia[2] - I_perp - body.mass * h_body ** 2 + system.rotor_momentum / system.spin_rate
    for where, fr in principal_axis_rods(system):
        if where == "3":
            raise ConfigError(f"rods[{fr.index}]", "eq. 29a covers radial cable booms only; "
                              "use reduced_criterion for axial rods")
        rod = fr.rod
        mass = rod.mass + rod.tip_mass
        b = rod.tip_mass / mass
        l, r, h = rod.length, fr.r, fr.h
        total -= mass * h * h  # dI1, eq. 29b
        if where == along_i:
            total += mass * (0.5 + r / l + 0.5 * b) * r * l
        else:
            if not r > 0:
                raise ConfigError(f"rods[{fr.index}].root", "eq. 29a needs r > 0 for rods along the "
                                  "other transverse axis (Z1 = 0.5 (1 + m/(mu l + m)) l/r)")
            total -= mass * h * h * (0.5 + 0.5 * b) * l / r
    return float(total)


# ---------------------------------------------------------------------------
# Ref. 1, Model 1 (eq. 30, 31) and Model 2 (eq. 32-34)
# ---------------------------------------------------------------------------

def model1_critical_frequency_ratio(I1, I3, tip_mass, a):
    """Model 1 stability limit, Kulla eq. 30: stable iff omega_n^2 / W^2 >= the result.

    ``1 + 2 m a^2 / (I3 - I1)``: two point masses m on massless springs on
    the spin axis at +/- a from the equatorial plane, omega_n their
    non-rotating natural frequency. I1, I3 are the composite moments
    (masses included). For I3 <= I1 no spring stiffness stabilises (the
    K-margin is negative for omega_n > W and the spring is supercritical
    for omega_n < W), and ``inf`` is returned.

    Parameters
    ----------
    I1, I3 : float or array_like
        kg m^2.
    tip_mass : float
        m, kg (each of the two).
    a : float
        m.

    Returns
    -------
    float or ndarray (dimensionless)
    """
    d = np.asarray(I3, dtype=float) - np.asarray(I1, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(d > 0, 1.0 + 2.0 * tip_mass * a * a / np.where(d > 0, d, 1.0), np.inf)


def model1_critical_frequency_ratio_ref1(c_over_a, r1):
    """Model 1 in the notation of Ref. 1, Kulla eq. 31: stable iff omega_n^2/W^2 >= result.

    ``(C/A - 1) / (C/A - 1 - R1)`` with I1 = A (1 + R1), 2 m a^2 = R1 A,
    I3 = C; ``inf`` where C/A - 1 <= R1 (I3 <= I1, see
    :func:`model1_critical_frequency_ratio`).

    Parameters
    ----------
    c_over_a, r1 : float or array_like (dimensionless)

    Returns
    -------
    float or ndarray
    """
    x = np.asarray(c_over_a, dtype=float) - 1.0
    r1 = np.asarray(r1, dtype=float)
    den = x - r1
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, x / np.where(den > 0, den, 1.0), np.inf)


def model1_critical_c_over_a(r1, spin_over_omega_sq):
    """Eq. 31 solved for the boundary: C/A = 1 + R1 / (1 - W^2/omega_n^2) (stable above).

    Parameters
    ----------
    r1 : float or array_like
    spin_over_omega_sq : float or array_like
        W^2 / omega_n^2, in [0, 1) (>= 1: the spring is supercritical,
        unstable for every C/A: ``inf``).

    Returns
    -------
    float or ndarray
    """
    x = np.asarray(spin_over_omega_sq, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(x < 1, 1.0 + np.asarray(r1) / np.where(x < 1, 1.0 - x, 1.0), np.inf)


def model2_lambda4(spin_over_omega1_sq, constant: float = INV_BETA1_4):
    """lambda^4 = (W/omega1)^2 / 0.0808907 = 1/eps of eq. 34.

    The scan prints 0.0807; the exact constant is 1/beta1^4 = 0.0808907
    (beta1 = 1.8751040687, first cantilever root, omega1 = beta1^2
    sqrt(EI / (mu l^4))). ``constant`` exists only to show the difference.
    """
    return np.asarray(spin_over_omega1_sq, dtype=float) / constant


def model2_margin(I1, I3, mass_per_length, length, root, epsilon):
    """Model 2 stability limit, Kulla eq. 32: ``I3 - I1 - 2 mu l^3 Z9`` (kg m^2), stable if >= 0.

    Two equal continuous rods along +3 and -3 with roots at distance r from
    the centre of mass; Z9 from eq. 26b. Eq. 32 is eq. 28 for this pair
    (symmetric, so the translation decouples and eq. 26a reduces to it).
    It does not test whether the rods are supercritical (eps < 1/beta1^4),
    which is unstable (impedance/DERIVATION.md, "Reference results and checks").

    Parameters
    ----------
    I1, I3 : float
        Composite moments, kg m^2.
    mass_per_length, length, root : float
        mu (kg/m), l (m), r (m).
    epsilon : float
        EI / (W^2 mu l^4).

    Returns
    -------
    float, kg m^2
    """
    z9 = kulla_axial_z(epsilon, root / length)[0]
    return float(I3 - I1 - 2.0 * mass_per_length * length ** 3 * z9)


def model2_criterion(c_over_a, r2, rho, spin_over_omega1_sq, constant: float = INV_BETA1_4):
    """Left side of Kulla eq. 34 (Ref. 1's notation), stable if >= 0.

    ``C/A - 1 - R2 [1 + Z9 / (1/3 + rho + rho^2)]`` with I1 = A (1 + R2),
    R2 = 2 mu l^3 (1/3 + rho + rho^2) / A, I3 = C and Z9 at
    lambda^4 = (W/omega1)^2 / 0.0808907 (:func:`model2_lambda4`; the scan's
    0.0807 is a misprint of the exact 1/beta1^4 = 0.0808907: with it Z9's pole would fall at
    W^2/omega1^2 = 0.9976 instead of 1).

    Parameters
    ----------
    c_over_a, r2, rho, spin_over_omega1_sq : float or array_like
    constant : float
        1/beta1^4 (default, exact); pass :data:`KULLA_PRINTED_0807` to
        reproduce the printed value.

    Returns
    -------
    float or ndarray
    """
    rho = np.asarray(rho, dtype=float)
    z9 = _z9_from_lam4(model2_lambda4(spin_over_omega1_sq, constant), rho)
    return np.asarray(c_over_a) - 1.0 - np.asarray(r2) * (1.0 + z9 / (1.0 / 3.0 + rho + rho ** 2))


def model2_critical_c_over_a(r2, rho, spin_over_omega1_sq, constant: float = INV_BETA1_4):
    """Eq. 34 solved for the boundary: C/A = 1 + R2 [1 + Z9 / (1/3 + rho + rho^2)] (stable above).

    Valid for W^2/omega1^2 < 1; at and beyond 1 the rods are supercritical
    (unstable for every C/A): ``inf``.

    Returns
    -------
    float or ndarray
    """
    x = np.asarray(spin_over_omega1_sq, dtype=float)
    rho = np.asarray(rho, dtype=float)
    xs = np.where(x < 1, x, 0.5)
    z9 = _z9_from_lam4(model2_lambda4(xs, constant), rho)
    val = 1.0 + np.asarray(r2) * (1.0 + z9 / (1.0 / 3.0 + rho + rho ** 2))
    return np.where(x < 1, val, np.inf)
