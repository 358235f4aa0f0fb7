"""Nutation frequency and growth rate from a body-frame angular-velocity record.

The transverse hub rates are combined into the complex signal
``z = Omega1 + i Omega2``. In the linear regime z is a sum of complex
exponentials ``a_k exp(s_k t)``: a circular nutation (axisymmetric craft) is
one exponential, an elliptic one (unequal transverse inertias) a pair
``s = sigma +/- i lambda`` with a common growth rate sigma, and the rods'
modes add weaker terms. :func:`fit_nutation` finds the exponents with a
matrix pencil (Hua and Sarkar 1990) on an anti-aliased, decimated copy of z,
picks the strongest mode as the nutation, refines all significant modes by a
variable-projection least-squares fit, and estimates the uncertainty from the
fit's covariance and from fitting the two halves of the record separately.

Conventions (the same as ``spinstab.impedance``): the nutation frequency is
the body-frame frequency, >= 0 (rad/s), with a ``direction``: "prograde" when
the transverse angular velocity rotates in the body frame in the sense of the
spin (+3), as an oblate rigid spinner's does, "retrograde" for the opposite
sense (a prolate one). ``signed_frequency`` combines both (negative:
retrograde).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import NumericalError

#: Growth rates are called significant at this many standard uncertainties.
SIGNIFICANCE = 3.0

#: Target number of samples handed to the matrix pencil.
PENCIL_SAMPLES = 800

#: Modes weaker than this fraction of the nutation (RMS over the record) are
#: left out of the least-squares refinement.
MODE_FLOOR = 1e-4

#: Largest model order of the matrix pencil.
MAX_ORDER = 24

#: With an expected nutation exponent, candidate modes have at least this
#: fraction of the strongest mode's RMS over the record.
HINT_FLOOR = 1e-2


@dataclass
class Mode:
    """One fitted exponential of z = Omega1 + i Omega2.

    Attributes
    ----------
    s : complex
        Exponent, 1/s (real part growth rate, imaginary part signed body-frame
        frequency, rad/s).
    amplitude : complex
        Complex amplitude at the record's midpoint, rad/s.
    rms : float
        RMS of the term over the fitted record, rad/s.
    """

    s: complex
    amplitude: complex
    rms: float

    def to_dict(self) -> dict:
        return {"growth_rate": self.s.real, "frequency": self.s.imag, "rms": self.rms}


@dataclass
class NutationFit:
    """Result of :func:`fit_nutation`.

    Attributes
    ----------
    frequency : float
        Body-frame nutation frequency, rad/s, >= 0 (module docstring).
    direction : str
        "prograde" (in the sense of the spin) or "retrograde".
    growth_rate : float
        Growth rate of the nutation amplitude, 1/s (> 0 growing).
    frequency_uncertainty, growth_rate_uncertainty : float
        Combined standard uncertainties (rad/s, 1/s):
        ``sqrt(fit**2 + (half-record difference / 2)**2 + (whole - mean of halves)**2)``.
    frequency_fit_sigma, growth_rate_fit_sigma : float
        Standard errors from the least-squares covariance of the whole record.
    frequency_halves, growth_rate_halves : tuple of 2 floats
        The same fit on the first and the second half of the record.
    ellipticity : float
        |b| / |a| of the nutation pair (0 circular, 1 planar), a being the
        dominant rotating component.
    amplitude : float
        Transverse-rate amplitude of the nutation at the record's start, rad/s.
    duration : float
        Length of the fitted record, s.
    stable : bool or None
        False if the nutation (or another fitted mode) grows significantly,
        True if the nutation decays significantly and nothing grows, None if
        the growth rate's sign is not significant.
    verdict : str
        "growing", "decaying" or "undecided".
    message : str
        Explanation; for "undecided", the record length needed.
    modes : list of Mode
        All modes of the refined fit, nutation first.
    residual : float
        RMS residual of the fit relative to the RMS of z.
    """

    frequency: float
    direction: str
    growth_rate: float
    frequency_uncertainty: float
    growth_rate_uncertainty: float
    frequency_fit_sigma: float
    growth_rate_fit_sigma: float
    frequency_halves: tuple
    growth_rate_halves: tuple
    ellipticity: float
    amplitude: float
    duration: float
    stable: bool | None
    verdict: str
    message: str
    modes: list = field(default_factory=list)
    residual: float = 0.0

    @property
    def signed_frequency(self) -> float:
        """Frequency with the direction as its sign (negative: retrograde), rad/s."""
        return self.frequency if self.direction == "prograde" else -self.frequency

    def to_dict(self) -> dict:
        """JSON-able summary (SI: rad/s, 1/s, s)."""
        return {
            "frequency": self.frequency,
            "direction": self.direction,
            "growth_rate": self.growth_rate,
            "frequency_uncertainty": self.frequency_uncertainty,
            "growth_rate_uncertainty": self.growth_rate_uncertainty,
            "frequency_fit_sigma": self.frequency_fit_sigma,
            "growth_rate_fit_sigma": self.growth_rate_fit_sigma,
            "frequency_halves": list(self.frequency_halves),
            "growth_rate_halves": list(self.growth_rate_halves),
            "ellipticity": self.ellipticity,
            "amplitude": self.amplitude,
            "duration": self.duration,
            "stable": self.stable,
            "verdict": self.verdict,
            "message": self.message,
            "residual": self.residual,
            "modes": [m.to_dict() for m in self.modes],
        }


# ---------------------------------------------------------------------------
# signal preparation


def _decimate(t: np.ndarray, z: np.ndarray, q: int):
    """Low-pass (linear-phase FIR, 'valid' part only) and keep every q-th sample.

    A linear time-invariant filter maps each exponential exp(s t) onto itself
    times a constant, so the exponents are untouched; using only the 'valid'
    part of the convolution avoids edge transients, and the symmetric FIR's
    delay of half its length is accounted for in the returned times.
    """
    if q <= 1:
        return t, z, None
    from scipy.signal import fftconvolve, firwin

    ntaps = 16 * q + 1
    if ntaps >= len(z) // 2:
        return t[::q], z[::q], None
    taps = firwin(ntaps, 0.8 / q)
    zf = fftconvolve(z, taps, mode="valid")
    tf = t[(ntaps - 1) // 2: (ntaps - 1) // 2 + len(zf)]
    dt = t[1] - t[0]
    lags = (np.arange(ntaps) - (ntaps - 1) // 2) * dt

    def gain(s):
        """Filter gain on exp(s t): sum_j b_j exp(-s lag_j) (convolution flips the taps)."""
        return np.exp(-np.outer(np.atleast_1d(s), lags)) @ taps[::-1]

    return tf[::q], zf[::q], gain


def _matrix_pencil(z: np.ndarray, dt: float, max_order: int = MAX_ORDER, rtol: float = 1e-8):
    """Exponents of z[k] = sum a_j exp(s_j k dt) by the matrix-pencil method.

    Hankel matrix H = U S V^H of the samples; the rows of the leading right
    singular vectors span the Vandermonde rows [1, p_j, p_j^2, ...], so the
    shifted rows satisfy V2^H = A V1^H with eig(A) = p_j = exp(s_j dt). The
    model order is the number of singular values above ``rtol`` times the
    largest (at most ``max_order``). Exponents whose amplitude would change
    by more than e^40 over the record are discarded as spurious.
    """
    n = len(z)
    L = max(2, min(n // 3, 160))
    H = np.lib.stride_tricks.sliding_window_view(z, L + 1)
    _, sv, Vh = np.linalg.svd(H, full_matrices=False)
    order = int(np.clip(np.sum(sv > rtol * sv[0]), 1, max_order))
    V1h, V2h = Vh[:order, :-1], Vh[:order, 1:]
    poles = np.linalg.eigvals(V2h @ np.linalg.pinv(V1h))
    poles = poles[np.abs(poles) > 1e-300]
    s = np.log(poles.astype(complex)) / dt
    return s[np.abs(s.real) * (n * dt) < 40.0]


def _basis(t, exponents):
    return np.exp(np.outer(t, exponents))


def _amplitudes(t, z, exponents):
    B = _basis(t, exponents)
    a, *_ = np.linalg.lstsq(B, z, rcond=None)
    return a, z - B @ a


def _rms_of_terms(t, exponents, amps):
    B = _basis(t, exponents)
    return np.abs(amps) * np.sqrt(np.mean(np.abs(B) ** 2, axis=0))


# ---------------------------------------------------------------------------
# the fit of one record


def _fit_record(t: np.ndarray, z: np.ndarray, dt: float, gain=None, t_start=None, expected=None):
    """Fit one (decimated) record; returns a dict with the nutation estimate.

    Time is measured from the record's midpoint; ``gain`` (the decimation
    filter's gain on each exponential) and ``t_start`` (the undecimated
    record's first time) refer the amplitude to the original record. The matrix pencil gives all
    exponents; the nutation's (sigma, lambda) are then refined by variable
    projection (amplitudes of every term linear, the other exponents held at
    their pencil values) and their covariance taken from that fit.

    ``expected`` (complex exponent, 1/s, or None): the nutation is the
    pencil mode nearest to it among those with at least ``HINT_FLOOR`` of the
    strongest RMS, instead of the strongest mode. Exponents within the
    tenth of the record's frequency resolution 2 pi / T of the nutation (or
    of its mirror), in frequency and growth, are the pencil splitting the nutation into
    near-copies (their amplitudes cancel and their growth rates are
    meaningless): they are dropped, the nutation term takes their place.
    """
    from scipy.optimize import least_squares

    tc = t - 0.5 * (t[0] + t[-1])
    s_all = _matrix_pencil(z, dt)
    if len(s_all) == 0:
        raise NumericalError("fit_nutation: the matrix pencil found no exponential in the record")
    amps, _ = _amplitudes(tc, z, s_all)
    rms = _rms_of_terms(tc, s_all, amps)
    k = int(np.argmax(rms))
    if expected is not None:
        cand = np.flatnonzero(rms >= HINT_FLOOR * rms[k])
        k = int(cand[np.argmin(np.abs(s_all[cand] - complex(expected)))])
    s_nut = s_all[k]
    lam = abs(s_nut.imag)
    T_rec = float(t[-1] - t[0])
    # a tenth of the record's frequency resolution 2 pi / T (and of the nutation frequency), rad/s:
    # two exponents closer than that cannot be told apart by this record
    res = 0.1 * min(lam, 2 * math.pi / T_rec) if lam > 0 else 0.1 * 2 * math.pi / T_rec

    def near_copy(j):
        return j != k and any(abs(s_all[j].imag - c.imag) < res and abs(s_all[j].real - c.real) < res
                              for c in (s_nut, np.conj(s_nut)))
    # partner of an elliptic nutation: the exponent with the mirrored frequency
    partner = None
    if lam > 0:
        dist = np.abs(s_all - np.conj(s_nut))
        dist[k] = np.inf
        j = int(np.argmin(dist))
        if dist[j] < 0.05 * lam and rms[j] > MODE_FLOOR * rms[k]:
            partner = j
    others = [j for j in range(len(s_all)) if j not in (k, partner) and rms[j] > MODE_FLOOR * rms[k]
              and not near_copy(j)]
    s_other = s_all[others]
    elliptic = partner is not None
    sign = 1.0 if s_nut.imag >= 0 else -1.0

    def exponents(theta):
        ex = [theta[0] + 1j * sign * theta[1]]
        if elliptic:
            ex.append(theta[0] - 1j * sign * theta[1])
        return np.concatenate([ex, s_other])

    def residual(theta):
        _, r = _amplitudes(tc, z, exponents(theta))
        return np.concatenate([r.real, r.imag])

    theta0 = np.array([s_nut.real, lam])
    if elliptic:  # start from the mean of the pair
        sp = s_all[partner]
        theta0 = np.array([0.5 * (s_nut.real + sp.real), 0.5 * (lam + abs(sp.imag))])
    T = t[-1] - t[0]
    scale = np.array([1.0 / T, max(lam, 1.0 / T)])
    sol = least_squares(residual, theta0, x_scale=scale, method="lm", xtol=1e-12, ftol=1e-12,
                        gtol=1e-12, max_nfev=200)
    theta, r, J = sol.x, sol.fun, sol.jac
    if not np.all(np.isfinite(theta)) or abs(theta[1] - theta0[1]) > 0.05 * lam + 1.0 / T:
        theta = theta0  # the refinement wandered off: keep the pencil estimate
        r = residual(theta)
        J = np.empty((len(r), 2))
        for i in range(2):
            tp = theta.copy()
            tp[i] += 1e-7 * scale[i]
            J[:, i] = (residual(tp) - r) / (1e-7 * scale[i])
    ex = exponents(theta)
    amps, _ = _amplitudes(tc, z, ex)
    rms_all = _rms_of_terms(tc, ex, amps)
    dof = max(1, 2 * len(z) - 2 - 2 * len(ex))
    s2 = float(r @ r) / dof
    cov = s2 * np.linalg.pinv(J.T @ J)
    sig_sigma, sig_lam = math.sqrt(max(cov[0, 0], 0.0)), math.sqrt(max(cov[1, 1], 0.0))
    a_main = abs(amps[0])
    b_main = abs(amps[1]) if elliptic else 0.0
    freq = sign * theta[1]
    if b_main > a_main:  # the mirrored component dominates: the rotation sense flips
        freq = -freq
        a_main, b_main = b_main, a_main
    n_nut = 2 if elliptic else 1
    amps_true = amps / gain(ex) if gain is not None else amps
    t0 = (t_start if t_start is not None else t[0]) - 0.5 * (t[0] + t[-1])
    amp0 = float(np.abs(amps_true[:n_nut]).sum() * math.exp(theta[0] * t0))
    modes = [Mode(s=complex(e), amplitude=complex(a), rms=float(m))
             for e, a, m in zip(ex, amps_true, rms_all)]
    fitted = _basis(tc, ex) @ amps
    return {
        "frequency": float(freq), "growth_rate": float(theta[0]),
        "sigma_frequency": sig_lam, "sigma_growth": sig_sigma,
        "ellipticity": float(b_main / a_main) if a_main > 0 else 0.0,
        "amplitude": amp0, "modes": modes, "n_nutation": n_nut,
        "residual": float(math.sqrt(np.mean(np.abs(z - fitted) ** 2))
                          / max(math.sqrt(np.mean(np.abs(z) ** 2)), 1e-300)),
    }


def fit_nutation(time, rates, *, skip: float = 0.0, significance: float = SIGNIFICANCE,
                 expected: complex | None = None) -> NutationFit:
    """Fit the nutation frequency and growth rate of a body-frame rate record.

    Parameters
    ----------
    time : array_like, shape (n,)
        Uniformly spaced sample times, s.
    rates : array_like, shape (n, 2) or (n, 3)
        Body-frame angular velocity of the hub (Omega1, Omega2[, Omega3]),
        rad/s. Only the transverse components are used.
    skip : float
        Seconds at the start of the record to leave out (start-up transient).
    significance : float
        A growth rate is significant when its magnitude exceeds this many
        combined standard uncertainties.
    expected : complex, optional
        Predicted nutation exponent ``growth + i signed_frequency`` (1/s,
        rad/s), e.g. the exact model's: the fitted mode nearest to it (with at
        least 1 % of the strongest RMS) is taken as the nutation, not the
        strongest one. A divergent nutation is a real exponent (frequency 0).

    Returns
    -------
    NutationFit
        Frequency (signed, rad/s, see the module docstring), growth rate
        (1/s), their uncertainties, the stability verdict and all modes.

    Raises
    ------
    ValueError
        Malformed input (shapes, non-uniform sampling, too few samples).
    NumericalError
        Non-finite rates, or no oscillation found in the record.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(rates)
    if np.iscomplexobj(y):
        raise ValueError("rates must be real: shape (n, 2) or (n, 3) body-frame components")
    y = y.astype(float)
    if t.ndim != 1 or y.ndim != 2 or y.shape[0] != t.shape[0] or y.shape[1] not in (2, 3):
        raise ValueError(f"time must have shape (n,) and rates (n, 2) or (n, 3); got {t.shape} and {y.shape}")
    if skip > 0:
        keep = t >= t[0] + skip
        t, y = t[keep], y[keep]
    if len(t) < 32:
        raise ValueError(f"need at least 32 samples to fit a nutation, got {len(t)}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise NumericalError("fit_nutation: the rate record contains NaN or infinite values")
    dts = np.diff(t)
    dt = float(np.median(dts))
    if not dt > 0 or np.max(np.abs(dts - dt)) > 1e-6 * dt + 1e-12:
        raise ValueError("time must be uniformly spaced (sensor write period an exact divisor of the step?)")
    z = y[:, 0] + 1j * y[:, 1]
    if not np.any(np.abs(z) > 0):
        raise NumericalError("fit_nutation: the transverse rates are identically zero: no nutation to fit")

    def fit(tt, zz):
        # decimate towards PENCIL_SAMPLES, but keep >= 10 samples per nutation period
        q = max(1, len(zz) // PENCIL_SAMPLES)
        while True:
            td, zd, gain = _decimate(tt, zz, q)
            res = _fit_record(td, zd, dt * q, gain=gain, t_start=tt[0], expected=expected)
            if q == 1 or abs(res["frequency"]) * dt * q < 2 * math.pi / 10:
                return res
            q = max(1, q // 2)

    full = fit(t, z)
    half = len(t) // 2
    first = fit(t[:half], z[:half])
    second = fit(t[half:], z[half:])
    T = float(t[-1] - t[0])
    df_half = abs(first["frequency"] - second["frequency"])
    dg_half = abs(first["growth_rate"] - second["growth_rate"])
    sf, sg = full["sigma_frequency"], full["sigma_growth"]
    sf = 0.0 if not math.isfinite(sf) else sf
    sg = 0.0 if not math.isfinite(sg) else sg
    g = full["growth_rate"]
    # the whole record's estimate must agree with its halves': their mean's distance counts too
    g_halves = 0.5 * (first["growth_rate"] + second["growth_rate"])
    f_halves = 0.5 * (first["frequency"] + second["frequency"])
    u_f = math.hypot(math.hypot(sf, 0.5 * df_half), full["frequency"] - f_halves)
    u_g = math.hypot(math.hypot(sg, 0.5 * dg_half), g - g_halves)

    # another mode that grows (e.g. a supercritical axial rod) makes the craft
    # unstable too; only modes away from the nutation frequency (within 10 %
    # the pencil fits the nutation's own slight non-stationarity with spurious
    # pairs), with at least 1 % of its RMS and growing by e^(1/2) or more over
    # the record, count
    lam_n = abs(full["frequency"])
    growing_other = [m for m in full["modes"][full["n_nutation"]:]
                     if abs(abs(m.s.imag) - lam_n) > 0.1 * lam_n and m.rms > 1e-2 * full["modes"][0].rms
                     and m.s.real > max(significance * u_g, 0.5 / T)]
    if g > significance * u_g:
        stable, verdict = False, "growing"
        message = f"nutation grows: growth rate {g:.4g} +/- {u_g:.2g} 1/s"
    elif g < -significance * u_g:
        stable, verdict = True, "decaying"
        message = f"nutation decays: growth rate {g:.4g} +/- {u_g:.2g} 1/s"
        if growing_other:
            m = growing_other[0]
            stable, verdict = False, "growing"
            message = (f"nutation decays ({g:.4g} 1/s) but the mode at {m.s.imag:.4g} rad/s grows "
                       f"({m.s.real:.4g} 1/s)")
    else:
        stable, verdict = None, "undecided"
        if g == 0 or u_g == 0:
            need = "a record of unknown length"
        else:
            # the uncertainty falls at least as 1/T (systematic part) with the record length
            need = f"a record of about {T * significance * u_g / abs(g):.3g} s"
        message = (f"growth rate {g:.3g} +/- {u_g:.2g} 1/s is not significant over {T:.4g} s "
                   f"({significance:g} sigma); deciding its sign would need {need}, "
                   "if the growth rate is as estimated")
    return NutationFit(
        frequency=abs(full["frequency"]), direction="prograde" if full["frequency"] >= 0 else "retrograde",
        growth_rate=g,
        frequency_uncertainty=u_f, growth_rate_uncertainty=u_g,
        frequency_fit_sigma=sf, growth_rate_fit_sigma=sg,
        frequency_halves=(abs(first["frequency"]), abs(second["frequency"])),
        growth_rate_halves=(first["growth_rate"], second["growth_rate"]),
        ellipticity=full["ellipticity"], amplitude=full["amplitude"], duration=T,
        stable=stable, verdict=verdict, message=message, modes=full["modes"],
        residual=full["residual"])
