"""Boundary search shared by every model: scan, bracket, refine (Brent), verdict per interval.

Along a parameter path a model's stability verdict changes where a margin
function (a continuous function of the parameter value, positive where the
craft is stable) changes sign. The search scans the range on a grid,
brackets every sign change between neighbouring scan points and refines it
with Brent's method, then takes the verdict inside every sub-interval and
keeps only the points where it changes. The exact and the modal models call
these functions (their own margin and rod indicators, their own treatment of
the poles of K at a supercritical axial rod); :func:`boundary_search` is the
whole algorithm for a plain margin function, e.g. a user's model.

Values are in the parameter's SI unit throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .errors import ConfigError, NumericalError

#: Relative tolerance of the refined boundaries (Brent's method), default.
BOUNDARY_RTOL = 1e-12


def scan_grid(lo: float, hi: float, points: int, geometric_ratio: float = 10.0) -> list:
    """The scan points of [lo, hi], parameter units, list of ``points`` floats.

    Geometric spacing when ``0 < lo`` and ``hi / lo >= geometric_ratio`` (a
    range over decades), else linear; the ends are lo and hi.
    """
    if lo > 0 and hi / lo >= geometric_ratio:
        return np.geomspace(lo, hi, points).tolist()
    return np.linspace(lo, hi, points).tolist()


def refine_root(fun, a: float, b: float, rtol: float = BOUNDARY_RTOL) -> float:
    """The root of ``fun`` in [a, b] (``fun(a) fun(b) < 0``) to ``rtol`` relative, parameter units.

    Brent's method with ``xtol = rtol max(|a|, |b|)`` and the relative
    tolerance ``max(rtol, 4 u)`` (u the unit round-off), at most 200
    iterations. Errors raised by ``fun`` pass through.
    """
    return scipy.optimize.brentq(fun, a, b, xtol=rtol * max(abs(a), abs(b), 1e-300),
                                 rtol=max(rtol, 4 * np.finfo(float).eps), maxiter=200)


def changes_and_intervals(edges: list, states: list) -> tuple:
    """Where the verdict changes and the stable intervals, from the verdict of every sub-interval.

    Parameters
    ----------
    edges : list of float
        ``[lo, x_1, ..., x_k, hi]``, ascending (the candidate boundaries
        between the range's ends).
    states : list of bool or None
        The verdict inside ``[edges[j], edges[j + 1]]`` (None for an empty one).

    Returns
    -------
    changed : list of int
        Indices j (into the candidates ``edges[1:-1]``) where the verdict
        changes.
    intervals : list of [float, float]
        The stable intervals, adjacent ones merged.
    """
    changed = [j for j, (s0, s1) in enumerate(zip(states[:-1], states[1:])) if s0 != s1]
    intervals = []
    for (a, b), st in zip(zip(edges[:-1], edges[1:]), states):
        if st:
            if intervals and intervals[-1][1] == a:
                intervals[-1][1] = b
            else:
                intervals.append([a, b])
    return changed, intervals


@dataclass(frozen=True)
class Boundaries:
    """Result of :func:`boundary_search`.

    Attributes
    ----------
    critical : list of float
        Parameter values where the verdict changes, ascending.
    stable_intervals : list of [float, float]
        Where the margin is positive.
    range : (float, float)
    """

    critical: list
    stable_intervals: list
    range: tuple


def boundary_search(margin, lo: float, hi: float, points: int = 41, rtol: float = BOUNDARY_RTOL,
                    geometric_ratio: float = 10.0) -> Boundaries:
    """Every sign change of ``margin`` in [lo, hi] and the intervals where it is positive.

    Parameters
    ----------
    margin : callable
        ``p -> float``, continuous in the parameter value p (parameter
        units; positive: stable).
    lo, hi : float
        The range, finite, ``lo < hi``.
    points : int
        Scan points, >= 2 (:func:`scan_grid`); sign changes closer together
        than one scan step may be missed.
    rtol : float
        Relative tolerance of the refined values, in [4e-16, 1e-2).
    geometric_ratio : float
        :func:`scan_grid`.

    Returns
    -------
    Boundaries

    Raises
    ------
    ConfigError
        Bad range, point count or tolerance (key "range", "points", "rtol").
    NumericalError
        The margin is not a finite number at a scan point.
    """
    for key, v in (("range lo", lo), ("range hi", hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
            raise ConfigError(key, f"must be a finite number, got {v!r}")
    if not lo < hi:
        raise ConfigError("range", f"needs lo < hi, got lo = {lo!r}, hi = {hi!r}")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise ConfigError("points", f"must be an integer >= 2, got {points!r}")
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float, np.floating)) or not 4e-16 <= rtol < 1e-2:
        raise ConfigError("rtol", f"must be a number in [4e-16, 1e-2), got {rtol!r}")
    lo, hi = float(lo), float(hi)
    values = {}

    def f(x):
        v = values.get(x)
        if v is None:
            v = values[x] = float(margin(x))
        return v

    grid = scan_grid(lo, hi, int(points), geometric_ratio)
    g = [f(x) for x in grid]
    if not all(math.isfinite(v) for v in g):
        raise NumericalError(f"margin not finite on the scan of [{lo:g}, {hi:g}]: {g}")
    candidates = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], g[:-1], g[1:]):
        if fa == 0.0:
            candidates.append(a)
        elif fa * fb < 0:
            candidates.append(refine_root(f, a, b, rtol))
    candidates = sorted(set(candidates))
    edges = [lo] + candidates + [hi]

    def state(a, b):
        inside = {v > 0 for x, v in zip(grid, g) if a < x < b}
        return inside.pop() if len(inside) == 1 else f(0.5 * (a + b)) > 0

    states = [state(a, b) if b > a else None for a, b in zip(edges[:-1], edges[1:])]
    changed, intervals = changes_and_intervals(edges, states)
    return Boundaries([candidates[j] for j in changed], intervals, (lo, hi))


def intersect_intervals(a_list, b_list) -> list:
    """Intersections of two lists of closed intervals ``[[lo, hi], ...]`` (same units), empty ones dropped.

    E.g. a truncated model's stable intervals with the exact model's unstable
    ones: its falsely stable intervals.
    """
    out = []
    for a0, a1 in a_list:
        for b0, b1 in b_list:
            lo_, hi_ = max(a0, b0), min(a1, b1)
            if hi_ > lo_:
                out.append([lo_, hi_])
    return out


def complement_intervals(intervals, lo: float, hi: float) -> list:
    """The parts of ``[lo, hi]`` outside the intervals ``[[a, b], ...]`` (e.g. unstable from stable ones)."""
    out, start = [], lo
    for a, b in sorted(intervals):
        if a > start:
            out.append([start, a])
        start = max(start, b)
    if start < hi:
        out.append([start, hi])
    return out
