"""Critical parameters: where the zero-frequency stability verdict changes.

The verdict (stable with internal damping) is ``K > 0 and no supercritical
axial rod``. Along a parameter path it can change where

* the smallest eigenvalue of K (the margin) passes through zero: det A(0)
  vanishes, the nutation frequency is zero (Kulla's limit), or
* an axial rod's spin reaches its first non-rotating bending frequency
  (``eps lambda_1^4 = 1``), where K itself passes through infinity (a pole,
  not a root of the margin).

Both functions are scanned on a grid, sign changes are bracketed and refined
with Brent's method to ``rtol`` (relative in the parameter); a margin sign
change that refines onto a pole (|margin| growing instead of vanishing) is not
a root. The verdict is then evaluated inside every sub-interval and only the
points where it changes are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..errors import ConfigError, NumericalError
from ..paths import get_parameter, set_parameter
from .model import ImpedanceModel, axial_subcriticality, stability


@dataclass
class LimitResult:
    """Critical values of one parameter and the stable intervals of a range.

    Attributes
    ----------
    parameter : str
        Parameter path.
    critical : list of float
        Values (in the parameter's SI unit) where the verdict changes, ascending.
    stable_intervals : list of [lo, hi]
    range : (lo, hi)
    """

    parameter: str
    critical: list
    stable_intervals: list
    range: tuple
    method: str = "impedance"

    def to_dict(self) -> dict:
        return {"method": self.method, "parameter": self.parameter,
                "critical": [float(c) for c in self.critical],
                "stable_intervals": [[float(a), float(b)] for a, b in self.stable_intervals],
                "range": [float(v) for v in self.range]}


def _margin(system) -> float:
    return float(np.linalg.eigvalsh(ImpedanceModel(system).margin_matrix())[0])


def _supercritical_function(system) -> float:
    """min over axial rods of eps lambda_1^4 - 1 (negative: supercritical); +inf without axial rods."""
    return min(axial_subcriticality(system).values(), default=np.inf)


def critical_values(system, path: str, lo: float, hi: float, points: int = 41,
                    rtol: float = 1e-12, margin_function=None) -> LimitResult:
    """Every value of the parameter ``path`` in [lo, hi] where the stability verdict changes.

    Parameters
    ----------
    system : System
    path : str
        Parameter path (``spin_rate``, ``rods[*].bending_stiffness``, ...).
    lo, hi : float
        The range, in the parameter's SI unit (degrees for azimuth_deg).
    points : int
        Scan points (geometric spacing when 0 < lo < hi/10, else linear);
        the scan must see every sign change, so raise it for rapidly
        varying cases.
    rtol : float
        Relative tolerance of the refined values (the margin itself is
        accurate to ~1e-13 relative, see tests).
    margin_function : callable, optional
        system -> margin (kg m^2); defaults to the exact model's.

    Returns
    -------
    LimitResult

    Raises
    ------
    ConfigError
        For a bad path or a range that makes the system invalid.
    """
    if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise ConfigError("--range", f"needs LO < HI, both finite; got {lo!r}, {hi!r}")
    get_parameter(system, path)  # validates the path
    margin = margin_function or _margin

    def at(x):
        return set_parameter(system, path, x)

    if lo > 0 and hi / lo > 10:
        grid = np.geomspace(lo, hi, points)
    else:
        grid = np.linspace(lo, hi, points)
    systems = [at(x) for x in grid]
    m_vals = np.array([margin(s) for s in systems])
    c_vals = np.array([_supercritical_function(s) for s in systems])
    if not np.all(np.isfinite(m_vals)):
        raise NumericalError(f"margin not finite on the scan of {path} (values {m_vals})")

    candidates = []
    for fun, vals, is_margin in ((lambda x: margin(at(x)), m_vals, True),
                                 (lambda x: _supercritical_function(at(x)), c_vals, False)):
        if not np.all(np.isfinite(vals)):
            continue
        for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
            if fa == 0.0:
                candidates.append(a)
                continue
            if fa * fb < 0:
                try:
                    x = scipy.optimize.brentq(fun, a, b, xtol=rtol * abs(b) + 1e-300, rtol=max(rtol, 4e-16),
                                              maxiter=200)
                except NumericalError:
                    if is_margin:
                        # brent closed in on a pole of K (a supercritical axial rod), where
                        # A(0) is ill-conditioned: a pole, not a root of the margin
                        continue
                    raise
                if is_margin:
                    # a pole of K (supercritical axial rod) also changes the sign: there the
                    # margin is large, at a root it is ~ 0
                    scale = max(abs(fa), abs(fb))
                    if abs(fun(x)) > 1e-6 * scale:
                        continue
                candidates.append(x)
    candidates = sorted(set(candidates))

    def verdict(x):
        return stability(at(x)).stable

    edges = [lo] + candidates + [hi]
    states = [verdict(0.5 * (a + b)) if b > a else None for a, b in zip(edges[:-1], edges[1:])]
    critical = [c for c, s0, s1 in zip(candidates, states[:-1], states[1:]) if s0 != s1]
    intervals = []
    for (a, b), st in zip(zip(edges[:-1], edges[1:]), states):
        if st:
            if intervals and intervals[-1][1] == a:
                intervals[-1][1] = b
            else:
                intervals.append([a, b])
    return LimitResult(parameter=path, critical=critical, stable_intervals=intervals, range=(lo, hi))
