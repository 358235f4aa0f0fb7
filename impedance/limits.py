"""Critical parameters: where the zero-frequency stability verdict changes.

The verdict (stable with internal damping) is ``K > 0 and no supercritical
axial rod``. Along a parameter path it can change where

* the smallest eigenvalue of K (the margin) passes through zero: det A(0)
  vanishes, the nutation frequency is zero (Kulla's limit), or
* an axial rod's spin reaches its first non-rotating bending frequency
  (``eps lambda_1^4 = 1``), where K itself passes through infinity (a pole,
  not a root of the margin).

Both functions are scanned on a grid, sign changes are bracketed and refined
with Brent's method to ``rtol`` (the core's :mod:`spinstab.limits`) (relative in the parameter), reusing the
scan's values; a margin sign change that refines onto a pole (|margin| growing
instead of vanishing) is not a root. The poles at ``eps lambda_1^4 = 1`` are
the refined zeros of the second function: across a scan interval holding one
the margin's sign change is the pole's, and only the pole's subcritical side
is searched for a root (one margin evaluation next to the pole, compared with
that side's scan point). Where an axial rod is supercritical the verdict is
unstable whatever the margin, which is neither computed nor refined there. The
verdict is then taken inside every sub-interval (from the scan points inside
it, when they agree, else evaluated at its middle) and only the points where
it changes are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, NumericalError
from ..limits import changes_and_intervals, refine_root, scan_grid
from ..paths import get_parameter, set_parameter
from .model import ImpedanceModel, axial_subcriticality, stability


#: Geometric scan when hi / lo > 10 (spinstab.limits.scan_grid's rule is ">=").
_GEOMETRIC_ABOVE = float(np.nextafter(10.0, np.inf))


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


#: an axial rod's subcriticality (omega_1 / W)^2 - 1 below which a scan point counts as at its
#: critical spin (W within ~5e-10 relative of omega_1), where K is unbounded and not computed
AT_ROD_LIMIT = 1e-9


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

    Notes
    -----
    Every function value is computed once. A sign change must be seen by the
    scan; a pole of K and a root of the margin in one scan interval are told
    apart (see the module docstring). With the default margin the verdict of
    a sub-interval is read off the scan points inside it (stability() at its
    middle when there are none, or they disagree); with ``margin_function``
    it is stability() at the middle.
    """
    if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise ConfigError("--range", f"needs LO < HI, both finite; got {lo!r}, {hi!r}")
    get_parameter(system, path)  # validates the path
    margin = margin_function or _margin

    systems = {}

    def at(x):
        s = systems.get(x)
        if s is None:
            s = systems[x] = set_parameter(system, path, x)
        return s

    def cached(fun):
        values = {}

        def f(x):
            v = values.get(x)
            if v is None:
                v = values[x] = fun(at(x))
            return v
        return f

    margin_at, supercritical_at = cached(margin), cached(_supercritical_function)

    grid = scan_grid(lo, hi, points, _GEOMETRIC_ABOVE)
    for x in grid:  # a range that makes the system invalid fails before any margin is computed
        at(x)
    c_vals = np.array([supercritical_at(x) for x in grid])
    # where an axial rod is supercritical the verdict is unstable whatever the margin: not computed;
    # nor at a scan point on a rod's critical spin itself (to 1e-9: K is unbounded there)
    skip = c_vals < AT_ROD_LIMIT
    m_vals = np.array([np.nan if k else margin_at(x) for x, k in zip(grid, skip)])
    if not np.all(np.isfinite(m_vals[~skip])):
        raise NumericalError(f"margin not finite on the scan of {path} (values {m_vals})")

    def refine(fun, a, b):
        return refine_root(fun, a, b, rtol)

    def margin_root(a, b, fa, fb):
        """The root of the margin in [a, b] (fa fb < 0), None for a pole of K."""
        try:
            x = refine(margin_at, a, b)
        except NumericalError:
            # brent closed in on a pole of K (a supercritical axial rod), where
            # A(0) is ill-conditioned: a pole, not a root of the margin
            return None
        # a pole of K (supercritical axial rod) also changes the sign: there the
        # margin is large, at a root it is ~ 0
        if abs(margin_at(x)) > 1e-6 * max(abs(fa), abs(fb)):
            return None
        return x

    candidates = []
    poles = []  # (scan interval, x) where an axial rod reaches eps lambda_1^4 = 1
    if np.all(np.isfinite(c_vals)):
        for k, (a, b, fa, fb) in enumerate(zip(grid[:-1], grid[1:], c_vals[:-1], c_vals[1:])):
            if fa == 0.0:
                candidates.append(a)
            elif fa * fb < 0:
                x = refine(supercritical_at, a, b)
                candidates.append(x)
                poles.append((k, x))
    for a, b, fa, fb in zip(grid[:-1], grid[1:], m_vals[:-1], m_vals[1:]):
        if fa == 0.0:
            candidates.append(a)
        elif fa * fb < 0:  # (not across a pole: the margin is nan on its supercritical side)
            x = margin_root(a, b, fa, fb)
            if x is not None:
                candidates.append(x)
    for k, x_pole in poles:
        # K passes through infinity at x_pole, which flips the margin's sign: a sign change of the
        # margin across this scan interval is the pole's (the old Brent refinement closed in on
        # it), and only a root on the subcritical side can change the verdict. It is there if the
        # margin next to the pole and at that side's scan point differ in sign.
        end = k + 1 if c_vals[k + 1] > 0 else k
        x_end, m_end = grid[end], m_vals[end]
        for t in (1e-6, 1e-3, 1e-1):
            x_near = x_pole + t * (x_end - x_pole)
            if not min(x_pole, x_end) < x_near < max(x_pole, x_end):
                break
            try:
                if not supercritical_at(x_near) > 0:
                    continue  # not clear of the pole yet (x_pole is known to rtol)
                m_near = margin_at(x_near)
            except NumericalError:  # A(0) still too ill-conditioned next to the pole
                continue
            if m_near == 0.0:
                candidates.append(x_near)
            elif m_near * m_end < 0:
                a, b, fa, fb = (x_near, x_end, m_near, m_end) if x_near < x_end else (x_end, x_near, m_end, m_near)
                x = margin_root(a, b, fa, fb)
                if x is not None:
                    candidates.append(x)
            break
    candidates = sorted(set(candidates))

    def verdict(x):
        return stability(at(x)).stable

    # stability(): margin > 0 and no axial rod at or beyond eps lambda_1^4 = 1, i.e. c > 0
    scan_verdicts = (m_vals > 0) & (c_vals > 0) if margin_function is None and not np.isnan(c_vals).any() else None

    def state(a, b):
        if scan_verdicts is not None:
            inside = {bool(v) for x, v in zip(grid, scan_verdicts) if a < x < b}
            if len(inside) == 1:
                return inside.pop()
        return verdict(0.5 * (a + b))

    edges = [lo] + candidates + [hi]
    states = [state(a, b) if b > a else None for a, b in zip(edges[:-1], edges[1:])]
    changed, intervals = changes_and_intervals(edges, states)
    critical = [candidates[j] for j in changed]
    return LimitResult(parameter=path, critical=critical, stable_intervals=intervals, range=(lo, hi))
