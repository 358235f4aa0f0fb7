"""Pure numerical kernels of the root finder (no physics, no model).

Each works on plain callables and arrays, and is tested on its own against
closed forms (tests/test_impedance_kernels.py):

- :func:`_secant`: vectorised complex secant iterations (DERIVATION.md,
  "Root finding (solve.py, tracking.py)": damping, along a parameter);
- :func:`_illinois`: vectorised Illinois (modified regula falsi) refinement of
  real brackets, and :func:`_derivative_sign_cells`, :func:`_clusters`,
  :func:`_band_grid` of the undamped scan (same section: undamped scan);
- :func:`_origin_pair`: the pair of zeros of an analytic function in a disk
  (same section, and "The nutation mode on both sides of the limit");
- :func:`_lagrange`: Lagrange interpolation weights (extrapolation along a
  parameter).
"""

from __future__ import annotations

import numpy as np


def _band_grid(poles, wmax, n=600):
    """Grid on (0, wmax], refined geometrically on both sides of every pole."""
    g = [np.linspace(wmax * 1e-4, wmax, n)]
    for p in np.unique(np.round(poles, 12)):
        if 0 < p < wmax * 1.5:
            d = p * np.concatenate([np.logspace(-12, -0.5, 16), np.logspace(-5, -1, 25)])
            g += [p - d, p + d]
    g = np.concatenate(g)
    g = g[(g > 0) & (g <= wmax)]
    return np.unique(g)


def _secant(f, s0, s1, tol=1e-14, maxit=60, slope=None, slopes=None, bound=None):
    """Complex secant iterations from (s0, s1), vectorised: arrays of starts solve together.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": damping, along a parameter.

    ``f(s, idx)`` evaluates the function of the starts ``idx`` (indices into
    the arrays) at the points s. Returns (s, converged) (arrays, or scalars
    for scalar input). A secant step approximates Newton's step on log f,
    which moves away from poles of f. Steps are limited to half the distance
    of the start from the origin (plus |s1 - s0|), so that a bad start
    cannot send an iterate to frequencies far outside the band.

    ``slope`` (array, finite where known): an estimate of f' at the roots
    (e.g. from the previous parameter value); where given, f is evaluated at
    s1 only (s0 is not used) and the first step is Newton's with that slope. ``slopes`` (an
    array to fill): the last secant slopes taken over a step above 1e-11
    relative (round-off in f then costs ~1e-5 of the slope; for the next
    call's ``slope``). ``bound`` (rad/s, optional): an iterate with |s| above it
    is not evaluated and counts as not converged (a trial point far outside the
    band asked for would demand a rod resolution nobody needs; the caller then
    refuses the step).
    """
    scalar = np.ndim(s0) == 0
    s0 = np.atleast_1d(np.asarray(s0, dtype=complex)).copy()
    s1 = np.atleast_1d(np.asarray(s1, dtype=complex)).copy()
    everything = np.arange(s0.size)
    known = np.zeros(s0.shape, bool) if slope is None else np.isfinite(slope) & (slope != 0)
    f1 = f(s1, everything)
    f0 = np.empty_like(f1)
    if known.any():  # a virtual previous point on the line of the given slope
        s0[known] = s1[known] * (1 - 1e-6) - 1e-9
        f0[known] = f1[known] + (s0[known] - s1[known]) * slope[known]
    if not known.all():
        f0[~known] = f(s0[~known], everything[~known])
    start = s1.copy()
    done = np.zeros(s0.shape, bool)
    lost = np.zeros(s0.shape, bool)  # left the bound: given up
    virtual = known.copy()  # s0 is the virtual point (no measured slope yet)
    for _ in range(maxit):
        act = ~done & (f1 != f0) & np.isfinite(f1)
        if not act.any():
            break
        if slopes is not None:
            far = act & ~virtual & (np.abs(s1 - s0) > 1e-11 * np.abs(s1))
            slopes[far] = (f1[far] - f0[far]) / (s1[far] - s0[far])
        virtual &= ~act
        step = -f1[act] * (s1[act] - s0[act]) / (f1[act] - f0[act])
        limit = 0.5 * np.abs(start[act]) + np.abs(s1[act] - s0[act])
        big = np.abs(step) > limit
        step[big] *= limit[big] / np.abs(step[big])
        s2 = s1[act] + step
        # a step below tol is the last one: its end point is not evaluated
        conv = np.abs(step) <= tol * np.maximum(np.abs(s2), 1e-300)
        idx = everything[act]
        if bound is not None:
            out = ~conv & (np.abs(s2) > bound)
            lost[idx[out]] = True
            done[idx[out]] = True
            conv_or_out = conv | out
        else:
            conv_or_out = conv
        s0[act], f0[act] = s1[act], f1[act]
        s1[act] = s2
        if not conv_or_out.all():
            f1[idx[~conv_or_out]] = f(s2[~conv_or_out], idx[~conv_or_out])
        done[idx[conv]] = True
    # not reaching tol can be round-off in f: accepted when the last step was below 1e-9
    ok = (done | (np.abs(f1) < 1e-10) | (np.abs(s1 - s0) <= 1e-9 * np.abs(s1))) & ~lost
    if scalar:
        return s1[0], bool(ok[0])
    return s1, ok


def _plain(fun):
    """A function of s alone as an indexed function for :func:`_secant` / :func:`_illinois`."""
    return lambda s, idx: fun(s)


def _clusters(crossing, touching, rtol=1e-7):
    """Merge nearby roots: [(x, multiplicity)], crossings counted, a touching cluster at least 2."""
    items = sorted([(x, 0) for x in crossing] + [(x, 1) for x in touching])
    out = []
    for x, t in items:
        if out and abs(x - out[-1][0]) <= rtol * abs(x):
            out[-1][1].append(t)
        else:
            out.append((x, [t]))
    return [(x, max(sum(1 for t in ts if t == 0), 2 if 1 in ts else 0)) for x, ts in out]


def _illinois(g, a, b, fa, fb, xtol=1e-15, maxit=200):
    """Vectorised Illinois (modified regula falsi) refinement of brackets [a, b] of real g.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": undamped scan.

    ``g(x, idx)`` evaluates the functions of the brackets ``idx`` at x.
    """
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    done = np.zeros(a.shape, bool)
    for _ in range(maxit):
        act = ~done
        if not act.any():
            break
        c = b[act] - fb[act] * (b[act] - a[act]) / (fb[act] - fa[act])
        lo, hi = np.minimum(a[act], b[act]), np.maximum(a[act], b[act])
        # off-centre bisection: the scan grid is symmetric about the poles, whose exact
        # position must never be evaluated (A is infinite there)
        c = np.where((c > lo) & (c < hi), c, lo + 0.4472 * (hi - lo))
        fc = g(c, np.nonzero(act)[0])
        aa, bb, ffa, ffb = a[act], b[act], fa[act], fb[act]
        flip = fc * ffb < 0
        aa = np.where(flip, bb, aa)
        ffa = np.where(flip, ffb, 0.5 * ffa)
        # converged: the bracket closed, or the step was below xtol (the Illinois halving
        # of a retained end prevents the stagnation that makes small steps misleading)
        small = np.abs(c - bb) <= xtol * np.abs(c)
        bb, ffb = c, fc
        a[act], b[act], fa[act], fb[act] = aa, bb, ffa, ffb
        done[act] = (np.abs(bb - aa) <= xtol * np.abs(bb)) | (fc == 0) | small
    return b


def _derivative_sign_cells(f, fp):
    """Cells [i, i+1] of a scan where real f may have two zeros (or a double one) unseen.

    f keeps its sign over the cell but moves towards zero at the left end and
    away from it at the right end (fp = df/dx): f has an extremum inside, on
    the side of zero. Two close simple roots (which the scan cannot separate)
    and a double root both give such a cell.
    """
    same = f[:-1] * f[1:] > 0
    towards = f[:-1] * fp[:-1] < 0
    away = f[1:] * fp[1:] > 0
    return np.nonzero(same & towards & away)[0]


def _origin_pair(D, rho, m=16):
    """The nutation of the pair of zeros of D in the disk |s| < rho (None if not exactly two).

    DERIVATION.md, "Root finding (solve.py, tracking.py)": nutation, along a parameter.

    D (vectorised in s) must be analytic in a disk a little larger than rho
    (no pole): its Taylor coefficients are an FFT of ``m`` values on the
    circle (aliasing ~ (rho / R)^m for the nearest singularity R), and the
    polynomial's zeros within 0.9 rho are taken. Of a complex pair the one
    with Im > 0, of a real pair the one with the larger real part (the
    convention of the full solves). An estimate, for a secant to refine.
    """
    z = rho * np.exp(2j * np.pi * np.arange(m) / m)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = D(z)
    if not np.all(np.isfinite(v)):
        return None
    c = np.fft.fft(v) / m  # c[n] = a_n rho^n: D(rho u) = sum c[n] u^n
    u = np.roots(c[::-1])
    u = u[np.abs(u) < 0.9]
    if u.size != 2:
        return None
    upper = u[u.imag > 1e-9]
    return rho * (upper[0] if upper.size == 1 else u[np.argmax(u.real)].real + 0j)


def _lagrange(xs, x):
    """Lagrange weights of the values at xs for the interpolating polynomial at x.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": along a parameter (extrapolation).
    """
    out = []
    for i, xi in enumerate(xs):
        w = 1.0
        for j, xj in enumerate(xs):
            if j != i:
                w *= (x - xj) / (xi - xj)
        out.append(w)
    return out

