"""The nutation below the limit as a branch of the elastic-scale pencil (impedance/homotopy.py;
impedance/DERIVATION.md, "The nutation below the limit: the homotopy as a pencil branch").

Self-consistency checks against other code paths of this repository: the pencil's eigenvalues
against the determinant of the scaled model (CharacteristicFunction with elastic_scale), the
branch's end against the continuation in the elastic scale (RootFinder.nutation_root, refined
on det A), the damped branch against the full solve's damping continuation.
"""

import numpy as np
import pytest

from spinstab import load_system
from spinstab.comparisons.cases import load_case
from spinstab.derived import rigid_nutation_root
from spinstab.impedance import ImpedanceModel, natural_frequencies, nutation
from spinstab.impedance.characteristic import CharacteristicFunction, decoupled_blocks
from spinstab.impedance.homotopy import ElasticPencil, nutation_branch
from spinstab.impedance.kernels import _plain, _secant
from spinstab.impedance.solve import RootFinder

from conftest import EXAMPLES, ROOT, scispin
from test_impedance_nutation_identity import battery_craft


def _pencil(system):
    model = ImpedanceModel(system, damping_scale=0.0)
    block = next(b for b in decoupled_blocks(model) if 0 in b)
    return model, block, ElasticPencil(model, block)


BELOW_LIMIT = [
    ("cable_booms", lambda: load_system(EXAMPLES / "cable_booms.toml")),
    ("axial_booms", lambda: load_system(EXAMPLES / "axial_booms.toml")),
    ("dual_spin", lambda: load_system(EXAMPLES / "dual_spin.toml")),
    ("case_model1_eq30", lambda: load_case(ROOT / "comparisons/cases/model1_eq30.toml").system),
    ("case_rotating_cantilever", lambda: load_case(ROOT / "comparisons/cases/rotating_cantilever.toml").system),
    ("oblate_1e-1_tip_axial_rotor", lambda: battery_craft(1e-1, True, True, False, False, True)),
    ("oblate_1e-3_rotor", lambda: battery_craft(1e-3, False, False, True, False, True)),
    ("oblate_1e-5_tip", lambda: battery_craft(1e-5, True, False, False, False, True)),
]


@pytest.mark.parametrize("name, make", BELOW_LIMIT)
def test_pencil_eigenvalues_are_the_elastic_scales_at_which_s_is_a_root(name, make):
    # det(A_r(s) + g E(s)) = 0 at each eigenvalue g, evaluated independently by the
    # characteristic function of the model with the rods' elastic parts scaled by g
    system = make()
    model, block, pencil = _pencil(system)
    W = system.spin_rate
    for w in (0.3 * W, 0.77 * W):
        for g in pencil.eigenvalues(1j * w):
            if abs(g.imag) > 1e-9 * abs(g) or not 0.0 < g.real < 3.0:
                continue
            D = CharacteristicFunction(model, elastic_scale=g.real, block=block)
            here = abs(D(1j * w))
            around = max(abs(D(1j * w * (1 + 1e-3))), abs(D(1j * w * (1 - 1e-3))))
            assert here <= 1e-7 * around, (w, g)


@pytest.mark.parametrize("name, make", BELOW_LIMIT)
def test_branch_ends_on_the_root_continued_in_the_elastic_scale(name, make):
    # the pencil branch from the rigid nutation (g = 0) to g = 1 against the continuation of
    # RootFinder.nutation_root (steps in g, a secant solve of det A_g at each), refined on det A
    system = make()
    model, block, pencil = _pencil(system)
    found = nutation_branch(pencil, rigid_nutation_root(system).imag)
    assert found is not None
    w_star, samples = found
    finder = RootFinder(system)
    cont = finder.nutation_root()
    ref, ok = _secant(_plain(CharacteristicFunction(finder.undamped)), cont, cont * (1 + 1e-6), tol=1e-14)
    assert ok and abs(ref.imag - w_star) <= 1e-12 * w_star and abs(ref.real) <= 1e-12 * w_star
    # the samples are points of the path: phi monotone from 0 at the rigid root to 1 at omega*
    srt = sorted(samples, key=lambda x: abs(x["w"] - samples[0]["w"]))
    g = np.array([x["g"].real for x in srt])
    assert g[0] == 0.0 and np.all(np.diff(g) > -1e-12)


def test_branch_refuses_where_a_boom_mode_crosses_the_path():
    # SciSpin-1 at 1 rad/s: the rigid composite's nutation (0.536 rad/s) falls to 0.0145 rad/s
    # as the 20 m booms are switched on, meeting the booms' modes on the way; the branch is not
    # followed through that (None: nutation() then continues in g), and nutation() still
    # gives the full solve's root
    system = scispin(1.0)
    _, _, pencil = _pencil(system)
    assert nutation_branch(pencil, rigid_nutation_root(system).imag) is None
    alone, full = nutation(system), natural_frequencies(system).nutation
    assert abs(alone.frequency - full.frequency) <= 1e-12 * full.frequency


@pytest.mark.parametrize("name, system", [
    ("axial_booms", load_system(EXAMPLES / "axial_booms.toml")),
    ("dual_spin", load_system(EXAMPLES / "dual_spin.toml")),
    ("nonsymmetric_axial_free", load_case(ROOT / "comparisons/cases/nonsymmetric_axial_free.toml").system),
    ("oblate_damped_1e-2_tip_rotor", battery_craft(1e-2, True, False, True, True, True)),
    ("oblate_damped_1e-4_tip", battery_craft(1e-4, True, False, False, True, True)),
    ("scispin_damped_1", scispin(1.0, damping=0.05)),
])
def test_damped_nutation_below_the_limit_is_the_full_solves(name, system):
    # the damped pencil's branch continued from the undamped one against the full solve's
    # continuation in damping (RootFinder.continue_in_damping): same root to 1e-12 relative
    alone = nutation(system)
    full = natural_frequencies(system).nutation
    a, b = complex(alone.growth_rate, alone.frequency), complex(full.growth_rate, full.frequency)
    assert alone.direction == full.direction == "prograde"
    assert b.real < 0 and abs(a - b) <= 1e-12 * abs(b)


def test_closed_form_2x2_pencil_equals_lapack_zggev():
    # the quadratic of det(Ar - g N) against LAPACK's generalised eigensolver, with singular N
    # (one infinite eigenvalue, dropped by both) among the random pencils
    from scipy.linalg import lapack

    from spinstab.impedance.homotopy import _pencil_2x2

    rng = np.random.default_rng(7)
    for k in range(500):
        Ar = rng.standard_normal((2, 2)) + 1j * rng.standard_normal((2, 2))
        N = rng.standard_normal((2, 2)) + 1j * rng.standard_normal((2, 2))
        if k % 3 == 0:
            N[1] = 0.5 * N[0]
        g, v = _pencil_2x2(Ar, N)
        alpha, beta, _, _, _, info = lapack.zggev(Ar, N, compute_vl=0, compute_vr=0)
        finite = np.abs(beta) > 1e-14 * np.abs(alpha)
        ref = alpha[finite] / beta[finite]
        assert info == 0 and g.size == ref.size
        for x in ref:
            assert np.min(np.abs(g - x)) <= 1e-12 * abs(x)
        for j, x in enumerate(g):
            M = Ar - x * N
            assert np.linalg.norm(M @ v[:, j]) <= 1e-12 * np.linalg.norm(M)
