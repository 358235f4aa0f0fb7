"""Shape functions of the modal model: cantilever closed form, rotating Ritz solve."""

import numpy as np
import pytest

from spinstab.errors import ConfigError
from spinstab.modal.shapes import (cantilever_betas, cantilever_characteristic, cantilever_shapes,
                                   modal_integrals, rotating_eigen)

# Hodges & Rutkowski (AIAA J. 1981) / Wright et al. (J. Appl. Mech. 1982), as tabulated in
# Hodges & Rutkowski 1981: uniform cantilever, zero hub radius, frequency / sqrt(EI/(mu l^4)), speed
# lambda = W sqrt(mu l^4 / EI); flap 1-3 and in-plane 1.
from spinstab.literature import ROTATING_CANTILEVER_TABLE as HODGES_RUTKOWSKI  # noqa: E402
#: The table has six decimals: rounding error 5e-7 in its units.
TABLE_TOL = 6e-7


def test_cantilever_roots_literature_values():
    # classical clamped-free roots (e.g. Blevins, Formulas for natural frequency, table 8-1)
    ref = [1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349, 14.1371683910]
    assert np.allclose(cantilever_betas(5, 0.0), ref, rtol=0, atol=2e-10)
    # asymptotics (2n - 1) pi / 2 for high modes, error ~ 2 e^-beta
    b = cantilever_betas(30, 0.0)
    assert np.allclose(b[10:], (2 * np.arange(11, 31) - 1) * np.pi / 2, rtol=0, atol=1e-12)


def test_cantilever_tip_mass_roots_agree_with_independent_ritz_solve():
    # closed-form characteristic equation vs the Legendre Ritz solve at zero speed
    for alpha in (0.1, 1.0, 5.0):
        lam, _, _ = rotating_eigen(0.0, 0.0, alpha, 4, nk=60)
        assert np.allclose(cantilever_betas(4, alpha), lam ** 0.25, rtol=1e-12)
        assert np.all(np.abs(cantilever_characteristic(cantilever_betas(4, alpha), alpha)) < 1e-12)
    # a large tip mass: first mode ~ mass on a massless cantilever, beta^4 ~ 3 / (alpha + 33/140)
    b1 = cantilever_betas(1, 100.0)[0]
    assert b1 ** 4 == pytest.approx(3.0 / (100.0 + 33.0 / 140.0), rel=2e-5)


@pytest.mark.parametrize("alpha", [0.0, 0.5])
def test_cantilever_modes_orthogonal_and_satisfy_boundary_conditions(alpha):
    n = 24
    mi = modal_integrals(n, "cantilever", alpha, 0.0, 0.0, False)
    assert np.abs(mi.mass - np.eye(n)).max() < 1e-13
    lam = cantilever_betas(n, alpha) ** 4
    assert np.abs(mi.elastic - np.diag(lam)).max() < 1e-13 * lam.max()
    b = cantilever_betas(n, alpha)
    ph = cantilever_shapes(b, np.array([0.0, 1.0]), alpha)
    scale = b ** np.arange(4)[:, None]  # size of the k-th derivative
    assert np.all(np.abs(ph[0, :, 0]) < 1e-13) and np.all(np.abs(ph[1, :, 0]) < 1e-13 * scale[1])
    assert np.all(np.abs(ph[2, :, 1]) < 1e-12 * scale[2])
    # tip shear balances the tip mass: phi'''(1) = -alpha beta^4 phi(1)
    assert np.allclose(ph[3, :, 1], -alpha * b ** 4 * ph[0, :, 1], rtol=1e-10, atol=1e-10 * scale[3])


def test_cantilever_high_modes_free_of_cancellation():
    # the textbook form cosh - cos - sigma (sinh - sin) loses all digits near beta ~ 40;
    # ours must satisfy the ODE phi'''' = beta^4 phi for modes 36..40 (beta ~ 112..124):
    # fourth-order central difference of the analytic third derivative, interior points
    b = cantilever_betas(40, 0.0)[-5:]
    x = np.linspace(0.05, 0.95, 19)
    h = 2e-4
    d3 = [cantilever_shapes(b, x + k * h, 0.0)[3] for k in (-2, -1, 1, 2)]
    fd = (d3[0] - 8 * d3[1] + 8 * d3[2] - d3[3]) / (12 * h)
    ph = cantilever_shapes(b, x, 0.0)
    d4 = b[:, None] ** 4 * ph[0]
    assert np.abs(fd - d4).max() < 1e-5 * np.abs(d4).max()
    assert np.all(np.isfinite(ph)) and np.abs(ph[0]).max() < 3


@pytest.mark.parametrize("lam", sorted(HODGES_RUTKOWSKI))
def test_hodges_rutkowski_flap_table(lam):
    vals = HODGES_RUTKOWSKI[lam]
    Lam, _, _ = rotating_eigen(float(lam) ** 2, 0.0, 0.0, 3)
    assert np.allclose(np.sqrt(Lam), vals[:3], rtol=0, atol=TABLE_TOL)
    # in-plane: omega_in^2 = omega_flap^2 - W^2, in these units omega^2 - lambda^2
    assert np.sqrt(Lam[0] - lam ** 2) == pytest.approx(vals[3], abs=TABLE_TOL)


def test_rotating_modes_converge_spectrally_in_ritz_size():
    a, _, _ = rotating_eigen(144.0, 0.3, 0.5, 6, nk=40)
    b, _, _ = rotating_eigen(144.0, 0.3, 0.5, 6, nk=80)
    assert np.allclose(a, b, rtol=1e-12)


def test_cantilever_basis_converges_to_rotating_frequencies_from_above():
    # Rayleigh-Ritz: N non-rotating modes bound the rotating flap frequencies from above
    lam2, rho, alpha = 64.0, 0.2, 0.3
    exact, _, _ = rotating_eigen(lam2, rho, alpha, 2)
    prev = np.inf
    for n in (2, 4, 8, 16):
        mi = modal_integrals(n, "cantilever", alpha, rho, lam2, True)
        ev = np.linalg.eigvalsh(mi.elastic + lam2 * mi.geometric)[0]
        assert exact[0] * (1 - 1e-13) <= ev <= prev
        prev = ev
    # slow (algebraic): the cantilever functions miss the tension's natural tip condition
    assert prev == pytest.approx(exact[0], rel=1e-5)


def test_rotating_basis_diagonalises_its_own_problem():
    lam2, rho, alpha = 100.0, 0.4, 0.2
    mi = modal_integrals(6, "rotating", alpha, rho, lam2, True)
    K = mi.elastic + lam2 * mi.geometric
    assert np.abs(mi.mass - np.eye(6)).max() < 1e-12
    assert np.allclose(K, np.diag(mi.eigenvalues), atol=1e-10 * mi.eigenvalues.max())


def test_bad_basis_and_modes():
    with pytest.raises(ConfigError, match="basis"):
        modal_integrals(2, "fourier", 0.0, 0.0, 0.0, False)
    with pytest.raises(ConfigError, match="modes"):
        cantilever_betas(0)
