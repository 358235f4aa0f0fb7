"""spinstab.multibody.fit_nutation on synthetic records with known exponents.

The records are exact sums of complex exponentials (the linear response the
simulation produces), optionally with white noise of known level, so every
expected number follows from the construction, not from the fit.
"""

import numpy as np
import pytest

from spinstab.errors import NumericalError
from spinstab.multibody import fit_nutation

T = np.arange(0.0, 60.0, 0.005)


def rates(z):
    return np.column_stack([z.real, z.imag, np.full(z.shape, 2.0)])


def test_circular_prograde_nutation_is_recovered_to_round_off():
    lam, sigma = 0.7, -2e-3
    fit = fit_nutation(T, rates(0.02 * np.exp((sigma + 1j * lam) * T)))
    assert fit.frequency == pytest.approx(lam, rel=1e-10)
    assert fit.growth_rate == pytest.approx(sigma, rel=1e-8)
    assert fit.direction == "prograde" and fit.ellipticity < 1e-8
    assert fit.amplitude == pytest.approx(0.02, rel=1e-8)
    assert fit.verdict == "decaying" and fit.stable is True


@pytest.mark.parametrize("a, b, direction", [(0.02, 0.008, "prograde"), (0.008, 0.02, "retrograde")])
def test_elliptic_nutation_of_unsymmetric_craft_fits_both_components(a, b, direction):
    # Omega1 + i Omega2 = a e^{+i lam t} + b e^{-i lam t} (common growth): the
    # dominant rotating component gives the sense, |b/a| the ellipticity
    lam, sigma = 0.45, 1.5e-3
    z = a * np.exp((sigma + 1j * lam) * T) + b * np.exp((sigma - 1j * lam) * T)
    fit = fit_nutation(T, rates(z))
    assert fit.frequency == pytest.approx(lam, rel=1e-10)
    assert fit.growth_rate == pytest.approx(sigma, rel=1e-8)
    assert fit.direction == direction
    assert fit.ellipticity == pytest.approx(min(a, b) / max(a, b), rel=1e-8)
    assert fit.verdict == "growing" and fit.stable is False


def test_rod_modes_and_noise_do_not_bias_the_nutation_beyond_its_uncertainty():
    rng = np.random.default_rng(7)
    lam, sigma = 0.7, -2e-3
    z = (0.02 * np.exp((sigma + 1j * lam) * T) + 0.008 * np.exp((sigma - 1j * lam) * T)
         + 1e-3 * np.exp((-0.05 + 5.3j) * T) + 5e-4 * np.exp((-0.05 - 5.3j) * T)
         + 2e-4 * np.exp((-0.2 + 33j) * T))
    noise = 1e-5 * (rng.standard_normal(T.size) + 1j * rng.standard_normal(T.size))
    fit = fit_nutation(T, rates(z + noise))
    assert abs(fit.frequency - lam) < 4 * fit.frequency_uncertainty
    assert abs(fit.growth_rate - sigma) < 4 * fit.growth_rate_uncertainty
    # and the uncertainty is not vacuous: 1e-5 noise on a 0.02 signal over 40 periods
    assert fit.frequency_uncertainty < 1e-5 * lam
    assert any(abs(m.s.imag - 5.3) < 1e-3 for m in fit.modes)  # the rod mode is separated


def test_close_rod_mode_beating_with_the_nutation_is_separated_not_read_as_growth():
    # a rod component 11 % above the nutation makes |z| beat; a single damped
    # sinusoid would read the beat as growth, the multi-mode fit does not
    lam, sigma = 0.7, -1e-3
    z = 0.02 * np.exp((sigma + 1j * lam) * T) + 0.004 * np.exp((-0.01 + 0.78j) * T)
    fit = fit_nutation(T, rates(z))
    assert fit.frequency == pytest.approx(lam, rel=1e-9)
    assert fit.growth_rate == pytest.approx(sigma, rel=1e-6)


def test_undamped_nutation_is_undecided_and_says_how_long_a_record_would_be_needed():
    rng = np.random.default_rng(3)
    z = 0.02 * np.exp(1j * 0.7 * T) + 1e-6 * (rng.standard_normal(T.size) + 1j * rng.standard_normal(T.size))
    fit = fit_nutation(T, rates(z))
    assert fit.stable is None and fit.verdict == "undecided"
    assert "not significant" in fit.message and "would need" in fit.message
    assert abs(fit.growth_rate) < 3 * fit.growth_rate_uncertainty


def test_halves_of_a_drifting_record_widen_the_uncertainty():
    # frequency drifting by 1e-3 over the record: the two halves disagree and
    # the combined uncertainty reflects it (the fit alone would be far smaller)
    lam = 0.7 * (1 + 1e-3 * T / T[-1])
    z = 0.02 * np.exp(1j * np.cumsum(lam) * (T[1] - T[0]))
    fit = fit_nutation(T, rates(z))
    f1, f2 = fit.frequency_halves
    assert abs(f2 - f1) > 3e-4
    assert fit.frequency_uncertainty >= 0.5 * abs(f2 - f1)


def test_skip_leaves_out_the_start():
    lam = 0.7
    z = 0.02 * np.exp(1j * lam * T)
    z[:400] += 0.05 * np.exp((-1.0 + 40j) * T[:400])  # a start-up burst
    fit = fit_nutation(T, rates(z), skip=2.0)
    assert fit.frequency == pytest.approx(lam, rel=1e-10)


def test_bad_records_are_refused_with_a_reason():
    z = 0.02 * np.exp(0.7j * T)
    with pytest.raises(ValueError, match="uniformly spaced"):
        t2 = T.copy()
        t2[100:] += 0.001
        fit_nutation(t2, rates(z))
    with pytest.raises(ValueError, match="shape"):
        fit_nutation(T, z)
    with pytest.raises(NumericalError, match="NaN"):
        r = rates(z)
        r[50, 0] = np.nan
        fit_nutation(T, r)
    with pytest.raises(NumericalError, match="zero"):
        fit_nutation(T, np.zeros((T.size, 3)))


def test_a_growing_rod_mode_makes_the_verdict_unstable_although_the_nutation_decays():
    # e.g. a supercritical axial rod: its own mode grows while the nutation decays
    z = 0.02 * np.exp((-2e-3 + 0.7j) * T) + 2e-3 * np.exp((0.02 + 3.0j) * T)
    fit = fit_nutation(T, rates(z))
    assert fit.growth_rate == pytest.approx(-2e-3, rel=1e-6)
    assert fit.stable is False and fit.verdict == "growing"
    assert "3 rad/s grows" in fit.message


def test_a_slowly_growing_elliptic_nutation_over_few_periods_is_not_split_into_a_decaying_copy():
    # the dual_spin craft at R = 66.7 N m s (exact: s = 5.4e-7 - 0.0225j 1/s): 900 s is only
    # 3.2 nutation periods, and a 1e-4 frequency drift made the pencil split the nutation
    # into two near-copies whose cancelling amplitudes read as decay (-4.9e-5 1/s "decaying")
    t = np.arange(0.0, 900.0, 0.2218)
    lam, sigma = -0.022534, 5.4e-7
    ph = lam * t * (1 + 1e-4 * t / t[-1])
    z = 0.0025 * np.exp(sigma * t + 1j * ph) + 0.00125 * np.exp(sigma * t - 1j * ph)
    fit = fit_nutation(t, rates(z))
    assert fit.verdict == "growing" and fit.stable is False
    # the instantaneous frequency lam (1 + 2e-4 t / T) averages lam (1 + 1e-4) over the record
    assert fit.signed_frequency == pytest.approx(lam * (1 + 1e-4), rel=2e-5)
    assert fit.growth_rate == pytest.approx(sigma, rel=1e-2)
    # a ten times larger drift: the whole record and its halves disagree, so undecided, not "decaying"
    ph = lam * t * (1 + 1e-3 * t / t[-1])
    z = 0.0025 * np.exp(sigma * t + 1j * ph) + 0.00125 * np.exp(sigma * t - 1j * ph)
    assert fit_nutation(t, rates(z)).verdict in ("growing", "undecided")


def test_expected_exponent_picks_the_weaker_growing_nutation_not_the_strongest_decaying_rod_mode():
    # nonsymmetric_axial_fixed at W = 3.08 rad/s: a decaying rod mode at 1.63 rad/s carries more
    # RMS over a short record than the growing retrograde elliptic nutation at 0.1716 rad/s
    s_nut, s_rod = 0.0015 - 0.1716j, -0.017 + 1.63j
    t = np.arange(0.0, 30.8, 0.0068)
    z = 0.012 * np.exp(s_nut * t) + 0.0012 * np.exp(np.conj(s_nut) * t) + 0.02 * np.exp(s_rod * t)
    plain = fit_nutation(t, rates(z))
    assert plain.frequency == pytest.approx(1.63, rel=1e-6)  # the strongest mode, as documented
    fit = fit_nutation(t, rates(z), expected=0.0015 - 0.17j)
    assert fit.signed_frequency == pytest.approx(-0.1716, rel=1e-8)
    assert fit.growth_rate == pytest.approx(0.0015, rel=1e-6)
    assert fit.verdict == "growing" and fit.stable is False


def test_a_divergent_real_root_is_fitted_as_a_real_exponential():
    # past a nonsymmetric craft's limit the nutation pair is real: s = +/- 0.067 1/s, frequency 0;
    # the transverse rate grows along a fixed body direction, next to a damped rod mode
    t = np.arange(0.0, 40.0, 0.0068)
    z = (0.01 + 0.004j) * np.exp(0.067 * t) + (0.01 - 0.004j) * np.exp(-0.067 * t) \
        + 0.001 * np.exp((-0.024 + 1.75j) * t)
    fit = fit_nutation(t, rates(z), expected=0.067)
    assert fit.growth_rate == pytest.approx(0.067, rel=1e-6)
    assert abs(fit.signed_frequency) < 1e-6
    assert fit.verdict == "growing" and fit.stable is False
