"""Assumed-mode shape functions of a clamped-free rod and their modal integrals.

Two bases, both nested (the first N functions of the N+1 basis are the N
basis), both normalised to unit dimensionless generalised mass
``int_0^1 phi_i phi_j dx + alpha phi_i(1) phi_j(1) = delta_ij`` with the
tip-mass ratio ``alpha = m / (mu l)``:

``cantilever``
    Eigenfunctions of the non-rotating uniform clamped-free Euler-Bernoulli
    cantilever with a tip point mass, in closed form (the classical choice,
    Kulla's Ref. 1). The eigenvalues ``beta_n`` are the roots of
    ``1 + cos b cosh b + alpha b (cos b sinh b - sin b cosh b) = 0``; the
    shapes are evaluated in an overflow- and cancellation-free exponential
    form, so that high modes (beta ~ 100) are accurate to round-off.

``rotating``
    Eigenfunctions of the centrifugally stiffened (rotating) flapwise
    problem of a radial rod, tension from the rod and the tip mass::

        phi'''' - lambda^2 (n(x) phi')' = Lambda phi,
        n(x) = rho (1 - x) + (1 - x^2)/2 + alpha (1 + rho),
        lambda^2 = mu W^2 l^4 / EI = 1 / eps,  Lambda = mu omega^2 l^4 / EI,
        phi(0) = phi'(0) = phi''(1) = 0,
        phi'''(1) - lambda^2 n(1) phi'(1) = -alpha Lambda phi(1)      (tip mass).

    Computed by a Rayleigh-Ritz solve in a complete polynomial basis whose
    second derivatives are shifted Legendre polynomials (``psi_k'' =
    P_k(2x - 1)``, ``psi_k(0) = psi_k'(0) = 0``): the tip conditions are
    natural boundary conditions of the energy functional, the elastic
    stiffness matrix is diagonal, and the eigenvalues converge spectrally
    (verified against the Hodges-Rutkowski table in the tests). For
    ``lambda = 0`` these are the cantilever functions again.

All integrals are evaluated by Gauss-Legendre quadrature on [0, 1].
Dimensionless: ``x = s / l``; deflection ``w(s, t) = q(t) phi(s / l)`` with
the modal coordinate q in metres.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
from numpy.polynomial import legendre as npleg

from ..derived import cantilever_eigenvalues
from ..errors import ConfigError, NumericalError
from ..system import _choice

BASES = ("cantilever", "rotating")


def _gauss(nq: int):
    x, w = npleg.leggauss(nq)
    return 0.5 * (x + 1.0), 0.5 * w


def cantilever_characteristic(beta, alpha: float = 0.0):
    """Frequency function of the clamped-free cantilever with tip mass.

    ``(1 + cos b cosh b + alpha b (cos b sinh b - sin b cosh b)) / cosh b``,
    divided by ``cosh b`` so that it stays bounded; its positive roots are
    the eigenvalues ``beta_n`` (``Lambda = beta^4``).

    Parameters
    ----------
    beta : float or ndarray
        Dimensionless wavenumber, ``beta^4 = mu omega^2 l^4 / EI``.
    alpha : float
        Tip-mass ratio m / (mu l), >= 0.
    """
    b = np.asarray(beta, dtype=float)
    return 1.0 / np.cosh(b) + np.cos(b) + alpha * b * (np.cos(b) * np.tanh(b) - np.sin(b))


def cantilever_betas(n: int, alpha: float = 0.0) -> np.ndarray:
    """First n roots ``beta_n`` of :func:`cantilever_characteristic`.

    The modal model's spelling (count first) of the core's
    :func:`spinstab.derived.cantilever_eigenvalues` (tip-mass ratio first),
    which computes them: one definition for every model.

    Parameters
    ----------
    n : int
        Number of roots, >= 1.
    alpha : float
        Tip-mass ratio m / (mu l), >= 0.

    Returns
    -------
    ndarray, shape (n,)
    """
    if n < 1:
        raise ConfigError("modes", f"must be >= 1, got {n}")
    return cantilever_eigenvalues(alpha, n)


def cantilever_shapes(betas, x, alpha: float = 0.0):
    """Cantilever eigenfunctions and derivatives at points x in [0, 1].

    ``phi = cosh bx - cos bx - sigma (sinh bx - sin bx)``, ``sigma = (cosh b +
    cos b)/(sinh b + sin b)`` (from ``phi''(1) = 0``; the tip-mass condition
    holds through the eigenvalue), rewritten with ``exp(b (x - 1))`` and
    ``exp(-b x)`` only, normalised to unit generalised mass.

    Returns
    -------
    phi : ndarray, shape (4, len(betas), len(x))
        ``phi[d]`` is the d-th derivative with respect to x.
    """
    b = np.asarray(betas, dtype=float)[:, None]
    x = np.asarray(x, dtype=float)[None, :]
    em = np.exp(-b)
    den = 1.0 - em ** 2 + 2.0 * em * np.sin(b)          # 2 e^-b (sinh b + sin b)
    sigma = (1.0 + em ** 2 + 2.0 * em * np.cos(b)) / den
    a1 = (np.sin(b) - np.cos(b) - em) / den             # (1 - sigma)/2 e^b
    a2 = 0.5 * (1.0 + sigma)
    e1 = np.exp(b * (x - 1.0))
    e2 = np.exp(-b * x)
    c, s = np.cos(b * x), np.sin(b * x)
    phi = np.empty((4,) + np.broadcast(b, x).shape)
    # d^k/dx^k of a1 e1 + a2 e2 - cos + sigma sin
    trig = [(-c, sigma * s), (s, sigma * c), (c, -sigma * s), (-s, -sigma * c)]
    for k in range(4):
        bk = b ** k
        phi[k] = bk * (a1 * e1 + (-1) ** k * a2 * e2 + trig[k][0] + trig[k][1])
    # normalise: int phi^2 + alpha phi(1)^2 = 1 (quadrature exact to round-off)
    xq, wq = _gauss(max(64, int(4 * b.max()) + 32))
    pq = _cantilever_values(b, xq)
    norm = np.sqrt(pq ** 2 @ wq + alpha * _cantilever_values(b, np.array([1.0]))[:, 0] ** 2)
    return phi / norm[None, :, None]


def _cantilever_values(b, x):
    em = np.exp(-b)
    den = 1.0 - em ** 2 + 2.0 * em * np.sin(b)
    sigma = (1.0 + em ** 2 + 2.0 * em * np.cos(b)) / den
    a1 = (np.sin(b) - np.cos(b) - em) / den
    a2 = 0.5 * (1.0 + sigma)
    x = x[None, :]
    return a1 * np.exp(b * (x - 1.0)) + a2 * np.exp(-b * x) - np.cos(b * x) + sigma * np.sin(b * x)


@lru_cache(maxsize=64)
def _legendre_tables(nk: int, nq: int):
    """Values of psi_k, psi_k', psi_k'' (k < nk) at nq Gauss points and x = 1.

    ``psi_k'' = P_k(2x - 1)``, ``psi_k(0) = psi_k'(0) = 0``.
    Returns (x, w, tab (3, nk, nq), tip (3, nk)).
    """
    x, w = _gauss(nq)
    tab = np.empty((3, nk, nq))
    tip = np.empty((3, nk))
    for k in range(nk):
        p2 = npleg.Legendre.basis(k, domain=[0.0, 1.0])
        p1 = p2.integ(lbnd=0.0)
        p0 = p1.integ(lbnd=0.0)
        for d, p in enumerate((p0, p1, p2)):
            tab[d, k] = p(x)
            tip[d, k] = p(1.0)
    return x, w, tab, tip


def rotating_eigen(lam2: float, rho: float, alpha: float, n: int, nk: int | None = None):
    """Rotating-cantilever eigenvalues and Ritz coefficients (Legendre basis).

    Parameters
    ----------
    lam2 : float
        ``mu W^2 l^4 / EI`` (= 1/eps), >= 0.
    rho : float
        r / l.
    alpha : float
        Tip-mass ratio m / (mu l).
    n : int
        Number of eigenpairs wanted.
    nk : int, optional
        Number of Ritz functions; default ``max(48, 2 n + 32)``.

    Returns
    -------
    Lam : ndarray, shape (n,)
        ``mu omega^2 l^4 / EI`` of the flapwise modes, ascending.
    coef : ndarray, shape (nk, n)
        Coefficients of the eigenfunctions in the psi basis, unit
        generalised mass.
    nk : int
    """
    nk = nk or max(48, 2 * n + 32)
    x, w, tab, tip = _legendre_tables(nk, nk + 8)
    nx = rho * (1 - x) + 0.5 * (1 - x ** 2) + alpha * (1 + rho)
    K = (tab[2] * w) @ tab[2].T + lam2 * (tab[1] * (w * nx)) @ tab[1].T
    M = (tab[0] * w) @ tab[0].T + alpha * np.outer(tip[0], tip[0])
    try:
        # M is ill-conditioned in this basis (int psi_k^2 ~ k^-5) while K is
        # nearly diagonal: solve M c = (1/Lambda) K c for the largest 1/Lambda.
        mu_, V = scipy.linalg.eigh(M, K, subset_by_index=[nk - n, nk - 1])
        Lam = 1.0 / mu_[::-1]
        V = V[:, ::-1]
        V = V / np.sqrt(np.einsum("ij,ik,kj->j", V, M, V))[None, :]
    except np.linalg.LinAlgError as exc:  # pragma: no cover - K is SPD
        raise NumericalError(f"rotating-mode Ritz solve failed ({nk} Legendre functions, "
                             f"lambda^2 = {lam2:g}, rho = {rho:g}, alpha = {alpha:g}): {exc}") from exc
    if Lam[0] <= 0:
        raise NumericalError(f"rotating modes: non-positive flap eigenvalue {Lam[0]:g} "
                             f"(lambda^2 = {lam2:g}, rho = {rho:g}); tension negative at the root?")
    # sign convention: positive tip deflection
    V = V * np.sign(tip[0] @ V)[None, :]
    return Lam, V, nk


@dataclass(frozen=True)
class ModalIntegrals:
    """Dimensionless modal integrals of one rod's N shape functions.

    With ``<f, g> = int_0^1 f g dx + alpha f(1) g(1)`` and
    ``n(x) = rho (1 - x) + (1 - x^2)/2 + alpha (1 + rho)`` (radial rods;
    ``n = 0`` for axial rods, they carry no tension):

    Attributes
    ----------
    mass : (N, N)  ``<phi_i, phi_j>`` (identity by normalisation)
    elastic : (N, N)  ``int phi_i'' phi_j'' dx``
    geometric : (N, N)  ``int n(x) phi_i' phi_j' dx``
    first : (N,)  ``<phi_i, 1>``
    second : (N,)  ``<phi_i, x>``
    tip : (N,)  ``phi_i(1)``
    eigenvalues : (N,)  ``Lambda_i`` of the basis' own eigenproblem
    basis : str
    """

    mass: np.ndarray
    elastic: np.ndarray
    geometric: np.ndarray
    first: np.ndarray
    second: np.ndarray
    tip: np.ndarray
    eigenvalues: np.ndarray
    basis: str


def tension_profile(x, rho: float, alpha: float):
    """Dimensionless centrifugal tension ``N(s) / (mu W^2 l^2)`` of a radial rod.

    ``n(x) = rho (1 - x) + (1 - x^2)/2 + alpha (1 + rho)``, from
    ``N(s) = mu W^2 (r (l - s) + (l^2 - s^2)/2) + m W^2 (r + l)``.
    """
    x = np.asarray(x, dtype=float)
    return rho * (1 - x) + 0.5 * (1 - x ** 2) + alpha * (1 + rho)


@lru_cache(maxsize=512)
def modal_integrals(n: int, basis: str, alpha: float, rho: float, lam2: float,
                    tension: bool) -> ModalIntegrals:
    """Modal integrals for n shape functions of one rod.

    Parameters
    ----------
    n : int
        Number of shape functions, >= 1.
    basis : {"cantilever", "rotating"}
    alpha : float
        Tip-mass ratio m / (mu l).
    rho : float
        r / l (used for the tension profile and the rotating modes).
    lam2 : float
        ``mu W^2 l^4 / EI`` (rotating modes only).
    tension : bool
        Whether the rod carries centrifugal tension (radial rods). Without
        tension the rotating basis is the cantilever basis.

    Returns
    -------
    ModalIntegrals
    """
    _choice("basis", basis, BASES)
    if n < 1:
        raise ConfigError("modes", f"must be >= 1, got {n}")
    if basis == "cantilever" or not tension or lam2 == 0.0:
        betas = cantilever_eigenvalues(alpha, n)
        nq = max(96, int(2.5 * betas[-1]) + 48)
        x, w = _gauss(nq)
        ph = cantilever_shapes(betas, x, alpha)
        tipv = cantilever_shapes(betas, np.array([1.0]), alpha)[0, :, 0]
        eig = betas ** 4
        p0, p1, p2 = ph[0], ph[1], ph[2]
        used = "cantilever"
    else:
        eig, V, nk = rotating_eigen(lam2, rho, alpha, n)
        x, w, tab, tip = _legendre_tables(nk, nk + 8)
        p0, p1, p2 = (V.T @ tab[d] for d in range(3))
        tipv = V.T @ tip[0]
        used = "rotating"
    nx = tension_profile(x, rho, alpha) if tension else np.zeros_like(x)
    mass = (p0 * w) @ p0.T + alpha * np.outer(tipv, tipv)
    elastic = (p2 * w) @ p2.T
    geometric = (p1 * (w * nx)) @ p1.T
    first = p0 @ w + alpha * tipv
    second = p0 @ (w * x) + alpha * tipv
    sym = lambda a: 0.5 * (a + a.T)  # noqa: E731
    out = ModalIntegrals(mass=sym(mass), elastic=sym(elastic), geometric=sym(geometric),
                         first=first, second=second, tip=tipv, eigenvalues=eig, basis=used)
    for a in (out.mass, out.elastic, out.geometric, out.first, out.second):
        a.setflags(write=False)
    if not np.all(np.isfinite(out.elastic)):
        raise NumericalError(f"modal integrals not finite ({n} {basis} modes, alpha = {alpha:g})")
    return out
