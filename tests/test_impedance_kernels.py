"""The root finder's pure numerical kernels (impedance/kernels.py) against closed forms."""

import numpy as np
import pytest

from spinstab.impedance.kernels import (_band_grid, _clusters, _derivative_sign_cells, _illinois, _lagrange,
                                        _origin_pair, _plain, _secant)


def test_secant_finds_every_complex_root_of_a_cubic_from_nearby_starts():
    # p(s) = (s - 1j)(s - (-0.2 + 2j))(s - 3): roots known in closed form
    roots = np.array([1j, -0.2 + 2j, 3.0 + 0j])
    p = lambda s: (s - roots[0]) * (s - roots[1]) * (s - roots[2])  # noqa: E731
    starts = roots * (1 + 0.05) + 0.02j
    s, ok = _secant(_plain(p), starts, starts * (1 + 1e-6) + 1e-9j)
    assert ok.all()
    np.testing.assert_allclose(s, roots, rtol=1e-13, atol=1e-14)


def test_secant_from_the_exact_slope_converges_quadratically_on_a_quadratic():
    # s^2 + 4 = 0 from s = 2.1j with the exact derivative 2 s as the first slope (Newton's step)
    f = lambda s, idx: s * s + 4.0  # noqa: E731
    slopes = np.full(1, np.nan + 0j)
    s, ok = _secant(f, np.array([2.1j]), np.array([2.1j]), slope=np.array([4.2j]), slopes=slopes)
    assert ok.all() and s[0] == pytest.approx(2j, abs=1e-14)
    # the measured slope is the secant slope near the root: f'(2j) = 4j
    assert slopes[0] == pytest.approx(4j, rel=1e-5)


def test_illinois_refines_brackets_of_a_polynomial_to_round_off():
    # (x - 0.3)(x - 1.7)(x + 2): roots 0.3 and 1.7 bracketed separately, solved together
    g = lambda x, idx: (x - 0.3) * (x - 1.7) * (x + 2.0)  # noqa: E731
    a, b = np.array([0.0, 1.0]), np.array([1.0, 2.5])
    x = _illinois(g, a, b, g(a, None), g(b, None))
    np.testing.assert_allclose(x, [0.3, 1.7], rtol=1e-14)


def test_derivative_sign_cells_flag_a_double_root_and_a_close_pair_between_grid_points():
    # (x - 1)^2 (double root) and (x - 2.0)(x - 2.01) (a pair inside one cell of a 0.1 grid)
    x = 0.013 + 0.1 * np.arange(30)
    for f, fp, where in [((x - 1) ** 2 + 1e-6, 2 * (x - 1), 1.0),
                         ((x - 2.0) * (x - 2.01), 2 * x - 4.01, 2.005)]:
        cells = _derivative_sign_cells(f, fp)
        assert [(x[i] < where < x[i + 1]) for i in cells] == [True]


def test_clusters_count_a_touching_root_twice_and_merge_a_split_double_root():
    out = _clusters([1.0, 1.0 + 1e-9, 2.0], [3.0, 1.0])
    assert [m for _, m in out] == [2, 1, 2]
    assert out[0][0] == pytest.approx(1.0) and out[2][0] == 3.0


def test_band_grid_refines_on_both_sides_of_each_pole_and_never_hits_it():
    g = _band_grid([1.0, 2.0], 3.0)
    assert g.min() > 0 and g.max() <= 3.0 and np.all(np.diff(g) > 0)
    for p in (1.0, 2.0):
        assert not np.any(g == p)
        assert np.abs(g[g < p] - p).min() <= 1e-11 and np.abs(g[g > p] - p).min() <= 1e-11


def test_origin_pair_finds_the_two_zeros_in_a_disk_of_an_analytic_function():
    # D(s) = (s^2 + 0.01) exp(s) / (s - 5): zeros +/- 0.1j in |s| < 0.5, pole at 5 (outside)
    D = lambda s: (s * s + 0.01) * np.exp(s) / (s - 5.0)  # noqa: E731
    # (an estimate for a secant to refine: round-off of the polynomial roots ~1e-11)
    assert _origin_pair(D, 0.5) == pytest.approx(0.1j, abs=1e-10)
    # a real pair +/- 0.1 (beyond a stability limit): the one with the larger real part
    D = lambda s: (s * s - 0.01) * np.cos(s)  # noqa: E731
    assert _origin_pair(D, 0.5) == pytest.approx(0.1, abs=1e-10)
    # one zero or three in the disk: no pair
    assert _origin_pair(lambda s: s - 0.1, 0.5) is None
    assert _origin_pair(lambda s: s * (s * s + 0.01), 0.5) is None


def test_lagrange_weights_reproduce_a_quadratic_exactly():
    q = lambda x: 3.0 - 2.0 * x + 0.5 * x * x  # noqa: E731
    xs = [0.2, 0.7, 1.5]
    for x in (0.0, 1.0, 2.3):
        w = _lagrange(xs, x)
        assert sum(w) == pytest.approx(1.0, abs=1e-14)
        assert sum(wi * q(xi) for wi, xi in zip(w, xs)) == pytest.approx(q(x), rel=1e-13)


@pytest.mark.parametrize("law", ["string", "beam", "rotating", "cantilever"])
def test_covering_frequencies_pass_the_reach_by_at_most_two_modes(law):
    # mode k's frequency: k (a string), k^2 (a beam), sqrt(k^4 + 50 k^2) (a rotating cantilever:
    # string-like, then beam-like), (k - 1/2)^2 (a clamped-free beam's asymptotics); the list
    # must pass the reach with at most two modes above it (a doubled count had 3-5x the reach)
    from spinstab.impedance.poles import covering_frequencies

    f = {"string": lambda k: k, "beam": lambda k: k ** 2, "rotating": lambda k: np.sqrt(k ** 4 + 50 * k ** 2),
         "cantilever": lambda k: (k - 0.5) ** 2}[law]
    for reach in (3.5, 40.0, 200.0):
        w = covering_frequencies(lambda c: f(np.arange(1, c + 1, dtype=float)), reach)
        assert w[-1] > reach
        assert w.size <= 4 or np.sum(w > reach) <= 2
