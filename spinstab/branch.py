"""Following a real eigenvalue branch of a pencil along the frequency axis (both models).

The nutation's definition below the stability limit (impedance/DERIVATION.md, "The nutation
below the limit") is a root at the end of a real eigenvalue branch g(omega) of a pencil
A_c(j omega) x = g (A_c - A)(j omega) x in which the model's impedance enters only through
its evaluations: the exact model's A on the nutation's block, the N-mode model's hub-reduced
A~. One march serves both, so that they follow the same definition (as :func:`.nutation.identify`
is their one identification rule). A pencil object provides ``eigenvalues(s)`` (the finite g
at s, 1-d complex), ``evaluations`` (a count of evaluations of its model, which the march
bounds); an attribute ``positive_branch`` marks a branch that stays in (0, 1).
"""

from __future__ import annotations

import numpy as np

#: largest number of evaluations of A in one branch search
MAX_EVALUATIONS = 40


def _pick(ev, predicted):
    """Index of the eigenvalue nearest the predicted one."""
    return int(np.argmin(np.abs(ev - predicted)))


def _others(ev, k):
    return np.delete(ev, k)


def _sample(w, ev, k, positive=False):
    """A branch sample: omega, the chosen eigenvalue, the others' distance to it and how many lie below.

    ``positive``: a branch that stays in (0, 1); other eigenvalues on the real axis at or below 0
    (the mirror branch of a symmetric craft's critical pencil) cannot be taken for it and do not
    limit its steps.
    """
    g = complex(ev[k])
    sep, below = np.inf, 0
    for j, x in enumerate(np.asarray(ev).tolist()):  # (a few eigenvalues: plain Python is cheaper)
        if j == k:
            continue
        real = abs(x.imag) <= 1e-9 * (1 + abs(x))
        below += real and x.real < g.real
        if not (positive and real and x.real <= 0):
            sep = min(sep, abs(x - g))
    return dict(w=w, g=g, ev=ev, k=k, sep=float(sep), below=int(below))


def _links(a, b):
    """Whether the branch is followed unambiguously from sample a to sample b (see :func:`_sample`).

    It moves by at most a quarter of its distance to every other eigenvalue at
    both samples, and as many real eigenvalues lie below it at both.
    """
    return abs(b["g"] - a["g"]) <= 0.25 * min(a["sep"], b["sep"]) and a["below"] == b["below"]


def _inverse_interpolation(samples, w0, dphi, level=1.0):
    """omega at phi = level from omega(phi) interpolated through the (up to 4) samples nearest it.

    With the rigid sample (phi = 0) alone: Newton's step with d phi / d omega
    = dphi there; with it and one other: the quadratic with that slope at
    phi = 0 (Hermite).
    """
    pts = sorted(samples, key=lambda x: abs(x["g"].real - level))
    phis, ws = [], []
    for x in pts:  # distinct nodes (the last iterates can agree to round-off)
        if all(abs(x["g"].real - p) > 1e-12 for p in phis):
            phis.append(x["g"].real)
            ws.append(x["w"])
        if len(phis) == 4:
            break
    phis, ws = np.array(phis), np.array(ws)
    if phis.size == 2 and np.any(phis == 0.0):
        k = int(np.argmax(phis != 0.0))
        c = (ws[k] - w0 - phis[k] / dphi) / phis[k] ** 2
        return float(w0 + level / dphi + c * level ** 2)
    if phis.size == 1:
        return float(ws[0] + (level - phis[0]) / dphi)
    # Neville's scheme at phi = level
    p = ws.astype(float).copy()
    n = p.size
    for m in range(1, n):
        for i in range(n - m):
            p[i] = ((level - phis[i + m]) * p[i] - (level - phis[i]) * p[i + 1]) / (phis[i] - phis[i + m])
    return float(p[0])


def _march(pencil, samples, w0, dphi, tol, reach=0.0):
    """The march of ``impedance.homotopy.nutation_branch`` from its first sample to phi = 1: (omega*, samples) or None.

    ``reach``: a step in omega may always be this long (rad/s), besides 90% of the front's omega.
    """

    def sample(w, predicted):
        if not (w > 0) or not np.isfinite(w) or pencil.evaluations >= MAX_EVALUATIONS:
            return None
        ev = pencil.eigenvalues(1j * w)
        if not ev.size:
            return None
        x = _sample(w, ev, _pick(ev, predicted), positive=getattr(pencil, "positive_branch", False))
        if abs(x["g"].imag) > 1e-9 * (1 + abs(x["g"])):
            return None  # the branch is not real here: the path left the axis
        return x

    def phi(x):
        return x["g"].real

    front, hi, step = samples[0], None, 1.0
    while True:
        best = min(samples, key=lambda x: abs(phi(x) - 1.0))
        w1 = _inverse_interpolation(samples, w0, dphi, 1.0)
        if best is not samples[0] and (abs(w1 - best["w"]) <= tol * best["w"] or abs(phi(best) - 1.0) <= 1e-15):
            w = best["w"]  # the next correction is below the tolerance
            break
        second = min((abs(x["w"] - best["w"]) for x in samples if x is not best), default=np.inf)
        if abs(w1 - best["w"]) <= 1e-9 * best["w"] and second <= 1e-4 * best["w"]:
            # interpolation through nodes this close to the root: its error (the product of
            # the nodes' distances, ~ 1e-13 relative and less) is below the tolerance
            w = w1
            break
        if pencil.evaluations >= MAX_EVALUATIONS or step < 1e-3:
            return None
        if hi is None:  # march towards phi = 1 from the front
            level = min(1.0, phi(front) + step)
            w = w1 if level == 1.0 else _inverse_interpolation(samples, w0, dphi, level)
            cap = max(0.9 * front["w"], reach)  # at most 90% of the front's frequency in one step
            w = float(np.clip(w, front["w"] - cap, front["w"] + cap))
        else:  # refine the bracket (front, hi)
            level = 1.0
            a, b = sorted((front["w"], hi["w"]))
            w = w1 if a < w1 < b else 0.5 * (a + b)
        x = sample(w, level)
        if x is None:
            if not (w > 0) or pencil.evaluations >= MAX_EVALUATIONS or hi is not None:
                return None
            step /= 2
            continue
        direction = np.sign(front["w"] - w0) if front is not samples[0] else np.sign(dphi)
        if hi is None:
            ok = phi(x) > phi(front) and np.sign(x["w"] - front["w"]) == direction and _links(front, x)
            if not ok:
                step /= 2
                continue
            step = min(1.0, 2 * step)
        elif not (_links(front, x) and _links(x, hi) and phi(front) <= phi(x) <= phi(hi)):
            return None
        samples.append(x)
        if phi(x) >= 1.0:
            hi = x
        else:
            front = x
    return w, samples


def critical_delta(K) -> float:
    """The shift of the composite's axial inertia I3 (kg m^2) that puts the craft at its limit.

    K (kg m^2, 2 x 2, symmetric): the margin matrix. I3 enters A(0)'s (Omega1, Omega2) block as
    W times the identity's pattern and the rods not at all, so K(I3 + delta) = K + delta I and
    the shift nearest 0 that makes K singular is -lambda_min(K) (negative below the limit).
    """
    K = np.asarray(K, dtype=float)
    return float(-np.linalg.eigvalsh(0.5 * (K + K.T)).min())


def critical_branch(pencil, w_est: float, tol: float = 1e-13):
    """omega* (rad/s) with g(omega*) = 1 on the branch of ``pencil`` that leaves g = 0 at omega = 0.

    ``w_est`` > 0: an estimate of the nutation frequency (the quasi-static one). The first
    sample at omega_a = w_est / 8 (smaller while its branch is already past 1), the branch
    there the real eigenvalue in (0, 1) nearest omega_a / w_est (a linear rise from 0); then
    the march of ``impedance.homotopy.nutation_branch``. Returns (omega*, samples) or None.
    """
    if not (w_est > 0 and np.isfinite(w_est)):
        return None
    wa = w_est / 8
    for _ in range(8):
        ev = pencil.eigenvalues(1j * wa)
        real = np.abs(ev.imag) <= 1e-9 * (1 + np.abs(ev))
        inside = np.nonzero(real & (ev.real > 0) & (ev.real < 1))[0]
        above = np.nonzero(real & (ev.real >= 1))[0]
        if inside.size:
            k = int(inside[np.argmin(np.abs(ev[inside].real - wa / w_est))])
            # no other real eigenvalue between 0 and it (the branch is the one that rose from 0)
            if not np.any(real & (ev.real > 0) & (ev.real < ev[k].real) & (np.arange(ev.size) != k)):
                break
            return None
        if not above.size:
            return None
        wa /= 8  # past 1 already: closer to the origin
    else:
        return None
    first = _sample(wa, ev, k, positive=True)
    dphi = first["g"].real / wa  # linear from (0, 0)
    return _march(pencil, [first], wa, dphi, tol, reach=w_est)


def branch_from_critical_inertia(st, inertia, spin_rate: float, make_pencil, tol: float):
    """(pencil, (omega*, samples)) of the nutation's branch from the critical hub inertia, or (None, None).

    Both models' definition below the limit (impedance/DERIVATION.md, "The nutation below the
    limit: from the critical hub inertia"): only where K > 0 and every rod is subcritical
    (``st``: a stability result with ``margin``, ``margin_matrix`` (kg m^2, 2 x 2) and
    ``supercritical_rods``). ``make_pencil(delta)``: the model's critical pencil for the shift
    delta (kg m^2) of I3 (:func:`critical_delta`); ``inertia`` (kg m^2, 3 x 3) and
    ``spin_rate`` (rad/s) give the quasi-static estimate the march starts from
    (:func:`critical_branch`, which returns None where the branch is not followed).
    """
    from .nutation import quasi_static_nutation

    if st.margin <= 0.0 or st.supercritical_rods:
        return None, None
    delta = critical_delta(st.margin_matrix)
    if not delta < 0:
        return None, None
    pencil = make_pencil(delta)
    est = quasi_static_nutation(st.margin_matrix, inertia, spin_rate)
    return pencil, critical_branch(pencil, abs(est), tol=tol)
