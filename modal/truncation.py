"""Truncation error measured: stability limits, convergence with N, false stability.

Functions
---------
critical_values(system, path, lo, hi, modes, basis)
    Stability boundaries of the N-mode model along a parameter path.
convergence(system, quantity, modes, bases, ...)
    Margin, critical parameter value or nutation frequency versus N, against
    Kulla's exact (impedance) model.
false_stability(system, path, lo, hi, modes, basis)
    The parameter intervals where the N-mode model says stable and the exact
    model says unstable.

The exact model is reached through :mod:`spinstab.impedance` (its
``stability``, ``natural_frequencies``); the stability boundaries of both
models are located by the same scan-and-bracket procedure
(:func:`stability_boundaries`) on the same grid, so that their difference is
the model's, not the root finder's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, NumericalError
from ..limits import changes_and_intervals, complement_intervals, intersect_intervals, refine_root, scan_grid
from ..paths import get_parameter, set_parameter
from ..system import System
from .model import MAX_MODES, ModalModel, _check_basis, _check_modes
from .shapes import BASES

QUANTITIES = ("margin", "critical", "nutation")
#: Default number of scan points of a parameter range.
DEFAULT_SAMPLES = 49
#: Relative tolerance of the located boundaries.
BOUNDARY_RTOL = 1e-12


# ----------------------------------------------------------------------------- exact model
def _impedance():
    try:
        from .. import impedance as imp
    except ImportError as exc:  # pragma: no cover - part of the package
        raise NumericalError(f"the exact model (spinstab.impedance) is not available: {exc}") from exc
    return imp


def _exact_function(name: str):
    imp = _impedance()
    fn = getattr(imp, name, None)
    if fn is None:
        try:
            from ..impedance import model as impmodel
            fn = getattr(impmodel, name, None)
        except ImportError:  # pragma: no cover
            fn = None
    if fn is None:
        raise NumericalError(f"spinstab.impedance provides no {name}() yet: the exact reference "
                             "for this comparison is missing")
    return fn


def exact_indicators(system: System):
    """(margin, rod indicator) of the exact model; both > 0 iff stable.

    margin: smallest eigenvalue of the exact K (kg m^2). Rod indicator: 1
    when no axial rod is supercritical, else -1 (the exact model's rule; its
    boundary is located through the modal indicator, which is exact for axial
    rods because the first cantilever function is their exact static mode).
    """
    res = _exact_function("stability")(system)
    return float(res.margin), (-1.0 if res.supercritical_rods else 1.0)


def exact_nutation_frequency(system: System) -> float:
    """Signed body-frame nutation frequency of the exact model, rad/s.

    > 0 prograde (in the sense of the spin), < 0 retrograde, 0 divergent.
    """
    nut = _exact_function("natural_frequencies")(system).nutation
    sign = {"prograde": 1.0, "retrograde": -1.0}.get(getattr(nut, "direction", "prograde"), 0.0)
    return sign * abs(float(nut.frequency))


# ----------------------------------------------------------------------------- boundaries
@dataclass
class LimitResult:
    """Stability boundaries along a parameter path.

    Attributes
    ----------
    parameter : str
        The parameter path (e.g. "spin_rate", "rods[*].bending_stiffness").
    lo, hi : float
        The range searched (SI units of the parameter).
    critical : list of float
        Parameter values in (lo, hi) where the stability verdict changes.
    kinds : list of str
        For each: "margin" (det K_N = 0) or "supercritical" (a rod's static
        stiffness vanishes).
    stable_intervals : list of [float, float]
        Sub-intervals of [lo, hi] where the model says stable.
    method : str
        "modal" or "impedance".
    modes : int or None
    basis : str or None
    """

    parameter: str
    lo: float
    hi: float
    critical: list
    kinds: list
    stable_intervals: list
    method: str = "modal"
    modes: int | None = None
    basis: str | None = None

    def to_dict(self) -> dict:
        """The exact model's limit contract (method, parameter, critical, stable_intervals,
        range) plus "kinds" and, for the modal model, "modes" and "basis"."""
        d = {"method": self.method, "parameter": self.parameter,
             "critical": [float(c) for c in self.critical],
             "stable_intervals": [[float(a), float(b)] for a, b in self.stable_intervals],
             "range": [float(self.lo), float(self.hi)], "kinds": list(self.kinds)}
        if self.method == "modal":
            d.update(modes=self.modes, basis=self.basis)
        return d


def _grid(lo: float, hi: float, samples: int) -> np.ndarray:
    return np.array(scan_grid(lo, hi, samples, geometric_ratio=4.0))


def _check_range(path, lo, hi, samples):
    for key, v in (("lo", lo), ("hi", hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                or not math.isfinite(v):
            raise ConfigError(f"range {key}", f"must be a finite number, got {v!r}")
    if not lo < hi:
        raise ConfigError("range", f"needs lo < hi, got lo = {lo:g}, hi = {hi:g} for '{path}'")
    if not isinstance(samples, (int, np.integer)) or samples < 3:
        raise ConfigError("samples", f"must be an integer >= 3, got {samples!r}")


def stability_boundaries(margin, rods, lo: float, hi: float, samples: int = DEFAULT_SAMPLES,
                         rtol: float = BOUNDARY_RTOL):
    """Locate where ``margin(p) > 0 and rods(p) > 0`` changes along [lo, hi].

    Parameters
    ----------
    margin : callable
        ``p -> g1``, the smallest eigenvalue of the margin matrix (continuous
        except at the rods' static limits, where it has a pole).
    rods : callable
        ``p -> g2``, the rods' static indicator (continuous; < 0:
        supercritical rod).
    lo, hi : float
    samples : int
        Scan points (geometric when lo > 0 and hi / lo >= 4).
    rtol : float
        Relative tolerance of each boundary (Brent's method).

    Returns
    -------
    critical : list of float
    kinds : list of str
    stable_intervals : list of [float, float]
    """
    grid = _grid(lo, hi, samples)
    g1 = np.array([margin(p) for p in grid])
    g2 = np.array([rods(p) for p in grid])
    roots = []

    def brent(fun, a, b):
        return refine_root(fun, a, b, rtol)

    def margin_beside(r, side):
        """The margin just beside a pole at r (side = +1 or -1)."""
        delta = 1e-7
        while True:
            try:
                return r + side * delta * abs(r), margin(r + side * delta * abs(r))
            except NumericalError:
                delta *= 10
                if delta > 1e-3:
                    raise

    for i in range(len(grid) - 1):
        a, b = grid[i], grid[i + 1]
        if np.sign(g2[i]) != np.sign(g2[i + 1]):
            r = brent(rods, a, b)
            roots.append((r, "supercritical"))
            # the margin may also change sign on either side of the rod boundary
            (u1, v1), (u2, v2) = margin_beside(r, -1), margin_beside(r, +1)
            for (x0, f0), (x1, f1) in (((a, g1[i]), (u1, v1)), ((u2, v2), (b, g1[i + 1]))):
                if x0 < x1 and np.sign(f0) != np.sign(f1):
                    roots.append((brent(margin, x0, x1), "margin"))
        elif np.sign(g1[i]) != np.sign(g1[i + 1]):
            roots.append((brent(margin, a, b), "margin"))
    roots.sort()

    def verdict(p):
        return margin(p) > 0 and rods(p) > 0

    pts = [lo] + [r for r, _ in roots] + [hi]
    states = [verdict(0.5 * (pts[j] + pts[j + 1])) if pts[j + 1] > pts[j] else False
              for j in range(len(pts) - 1)]
    changed, intervals = changes_and_intervals(pts, states)
    return [roots[j][0] for j in changed], [roots[j][1] for j in changed], intervals


def _modal_indicators(system, path, modes, basis):
    def model(p):
        return ModalModel(set_parameter(system, path, p), modes, basis)
    return (lambda p: model(p).stability().margin), (lambda p: model(p).rod_static_indicator())


def _axial_indicator(system: System) -> float:
    """min over axial rods of ``eps beta1^4 - 1`` (> 0: subcritical), +1 without axial rods.

    The exact rule ``omega_1 > W`` in closed form: :func:`spinstab.derived.axial_subcriticality`.
    """
    from ..derived import axial_subcriticality

    return float(min(axial_subcriticality(system).values(), default=1.0))


def _exact_indicators_fn(system, path):
    """(margin, rods) indicator functions of the exact model along ``path``."""
    def margin(p):
        sp = set_parameter(system, path, p)
        value, rods = exact_indicators(sp)
        if (_axial_indicator(sp) > 0) != (rods > 0):
            raise NumericalError(f"supercritical-rod rules disagree at {path} = {p:g}: exact model "
                                 f"{'none' if rods > 0 else 'some'}, eps beta1^4 - 1 = "
                                 f"{_axial_indicator(sp):g}")
        return value
    return margin, (lambda p: _axial_indicator(set_parameter(system, path, p)))


def critical_values(system: System, path: str, lo: float, hi: float, modes: int = 4,
                    basis: str = "cantilever", samples: int = DEFAULT_SAMPLES) -> LimitResult:
    """Stability boundaries of the N-mode model along a parameter path.

    Parameters
    ----------
    system : System
    path : str
        Parameter path (:mod:`spinstab.paths`), e.g. "spin_rate".
    lo, hi : float
        Range, SI units of the parameter.
    modes : int
    basis : {"cantilever", "rotating"}
    samples : int
        Scan points before bracketing (boundaries closer than one grid step
        apart may be missed).

    Returns
    -------
    LimitResult
    """
    modes, basis = _check_modes(modes), _check_basis(basis)
    get_parameter(system, path)  # validates the path
    _check_range(path, lo, hi, samples)
    crit, kinds, ints = stability_boundaries(*_modal_indicators(system, path, modes, basis),
                                             float(lo), float(hi), samples)
    return LimitResult(path, float(lo), float(hi), crit, kinds, ints, "modal", modes, basis)


def exact_critical_values(system: System, path: str, lo: float, hi: float,
                          samples: int = DEFAULT_SAMPLES) -> LimitResult:
    """Stability boundaries of the exact (impedance) model, same procedure and grid."""
    get_parameter(system, path)
    _check_range(path, lo, hi, samples)
    crit, kinds, ints = stability_boundaries(*_exact_indicators_fn(system, path), float(lo),
                                             float(hi), samples)
    return LimitResult(path, float(lo), float(hi), crit, kinds, ints, "impedance")


# ----------------------------------------------------------------------------- convergence
@dataclass
class ConvergenceResult:
    """A quantity of the N-mode model versus N, against the exact model.

    Attributes
    ----------
    quantity : str
        "margin" (kg m^2), "critical" (units of the parameter) or "nutation"
        (signed body-frame frequency, rad/s).
    modes : list of int
    exact : float
    values : dict basis -> list of float (None where undefined)
    errors : dict basis -> list of float
        ``|value - exact| / |exact|``.
    rates : dict basis -> float or None
        Observed algebraic rate p of ``error ~ N^-p`` (least squares of log
        error on log N over the upper half of the N range, errors above
        1e-13 only).
    monotone : dict basis -> bool
        Whether the values approach the exact one monotonically.
    stable_side : dict basis -> bool
        Whether every value lies on the stable side of the exact one
        (margin: above; critical: inside the exact unstable region; see
        :func:`convergence`).
    parameter, lo, hi : for quantity "critical".
    """

    quantity: str
    modes: list
    exact: float
    values: dict
    errors: dict
    rates: dict
    monotone: dict
    stable_side: dict
    parameter: str | None = None
    lo: float | None = None
    hi: float | None = None

    def to_dict(self) -> dict:
        return {"quantity": self.quantity, "modes": list(self.modes), "exact": self.exact,
                "values": self.values, "errors": self.errors, "rates": self.rates,
                "monotone": self.monotone, "stable_side": self.stable_side,
                "parameter": self.parameter, "lo": self.lo, "hi": self.hi}

    def table_rows(self):
        bases = list(self.values)
        rows = []
        for i, n in enumerate(self.modes):
            row = [n]
            for b in bases:
                v, e = self.values[b][i], self.errors[b][i]
                row += ["-" if v is None else f"{v:.12g}", "-" if e is None else f"{e:.3e}"]
            rows.append(row)
        headers = ["N"] + [h for b in bases for h in (f"{b}", f"rel.err")]
        return rows, headers

    def plot(self):
        """Log-log plot of the relative error versus N; returns a matplotlib Figure."""
        from matplotlib.figure import Figure  # no pyplot: no global figure left open

        fig = Figure(figsize=(6, 4.2))
        ax = fig.subplots()
        drawn = 0
        for b, errs in self.errors.items():
            n = np.array([m for m, e in zip(self.modes, errs) if e is not None and e > 0])
            e = np.array([e for e in errs if e is not None and e > 0])
            if len(n):
                rate = self.rates.get(b)
                lab = f"{b} modes" + (f" (rate N^-{rate:.2f})" if rate else "")
                ax.loglog(n, e, "o-", label=lab)
                drawn += 1
        if not drawn:
            ax.text(0.5, 0.5, "no nonzero error to plot (the N-mode values equal the exact one)",
                    ha="center", va="center", transform=ax.transAxes)
        ax.set_xlabel("modes per rod and plane N")
        ax.set_ylabel(f"relative error of the {self.quantity}")
        ax.set_title(f"{self.quantity}: N-mode model vs exact ({self.exact:.6g})")
        ax.grid(True, which="both", alpha=0.3)
        if drawn:
            ax.legend()
        fig.tight_layout()
        return fig


def observed_rate(modes, errors) -> float | None:
    """Algebraic convergence rate p (error ~ N^-p) from the upper half of the N range."""
    pts = [(n, e) for n, e in zip(modes, errors) if e is not None and e > 1e-13]
    if len(pts) < 2:
        return None
    if len(pts) >= 4:
        pts = pts[len(pts) // 2:]
    x = np.log([p[0] for p in pts])
    y = np.log([p[1] for p in pts])
    if np.ptp(x) == 0:
        return None
    return float(-np.polyfit(x, y, 1)[0])


def parse_modes(text) -> list:
    """Parse "1..16", "1,2,4,8" or "8" into a list of mode counts."""
    if isinstance(text, (list, tuple, range)):
        out = [_check_modes(int(m)) for m in text]
    else:
        t = str(text).strip()
        try:
            if ".." in t:
                a, b = t.split("..")
                a, b = int(a), int(b)
                ends = [a, b]
            else:
                ends = out = [int(v) for v in t.split(",") if v.strip()]
        except ValueError:
            raise ConfigError("--modes", f"expected 'A..B', a comma list or one integer, got {text!r}") \
                from None
        bad = [m for m in ends if not 1 <= m <= MAX_MODES]
        if bad:
            raise ConfigError("--modes", f"mode counts must be between 1 and {MAX_MODES}, got {bad[0]} "
                              f"in {text!r}")
        if ".." in t:
            out = list(range(a, b + 1))
        out = [_check_modes(m) for m in out]
    if not out:
        raise ConfigError("--modes", f"no mode counts in {text!r}")
    return sorted(set(out))


def convergence(system: System, quantity: str, modes=range(1, 17), bases=BASES,
                path: str = "spin_rate", lo: float | None = None, hi: float | None = None,
                samples: int = DEFAULT_SAMPLES, exact: float | None = None) -> ConvergenceResult:
    """Convergence of the N-mode model to the exact model.

    Parameters
    ----------
    system : System
    quantity : {"margin", "critical", "nutation"}
        "margin": smallest eigenvalue of K_N, kg m^2. "critical": the
        N-mode stability boundary nearest to the exact one in (lo, hi) along
        ``path`` (the exact one must exist there). "nutation": signed
        body-frame nutation frequency, rad/s.
    modes : iterable of int or str
        Mode counts N ("1..16" accepted).
    bases : iterable of {"cantilever", "rotating"}
    path, lo, hi : parameter path and range (quantity "critical" only).
    samples : int
        Scan points of the range.
    exact : float, optional
        The exact value, if already known (skips the exact model).

    Returns
    -------
    ConvergenceResult
    """
    if quantity not in QUANTITIES:
        raise ConfigError("quantity", f"must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
    modes = parse_modes(modes)
    bases = [_check_basis(b) for b in bases]
    if quantity == "critical":
        if lo is None or hi is None:
            raise ConfigError("range", "quantity 'critical' needs a parameter range lo, hi")
        get_parameter(system, path)
        _check_range(path, lo, hi, samples)
        if exact is None:
            ex = exact_critical_values(system, path, lo, hi, samples)
            if not ex.critical:
                raise ConfigError("range", f"the exact model has no stability boundary for '{path}' "
                                  f"in [{lo:g}, {hi:g}]")
            exact = ex.critical[0]
    elif exact is None:
        exact = exact_indicators(system)[0] if quantity == "margin" else exact_nutation_frequency(system)
    exact = float(exact)

    values, errors, rates, mono, side = {}, {}, {}, {}, {}
    for b in bases:
        vals = []
        for n in modes:
            if quantity == "margin":
                vals.append(ModalModel(system, n, b).stability().margin)
            elif quantity == "nutation":
                vals.append(ModalModel(system, n, b).nutation().signed_frequency)
            else:
                res = critical_values(system, path, lo, hi, n, b, samples)
                vals.append(min(res.critical, key=lambda c: abs(c - exact)) if res.critical else None)
        scale = abs(exact) if exact != 0 else 1.0
        errs = [None if v is None else abs(v - exact) / scale for v in vals]
        values[b], errors[b] = vals, errs
        rates[b] = observed_rate(modes, errs)
        defined = [v for v in vals if v is not None]
        d = np.diff([abs(v - exact) for v in defined])
        mono[b] = bool(len(defined) == len(vals) and np.all(d <= 1e-12 * max(abs(exact), 1e-300)))
        if quantity == "margin":
            side[b] = bool(all(v >= exact - 1e-12 * abs(exact) for v in defined))
        elif quantity == "critical":
            # stable side: the N-mode boundary lies where the exact model is unstable
            g1, g2 = _exact_indicators_fn(system, path)
            side[b] = bool(all(not (g1(v) > 0 and g2(v) > 0) or abs(v - exact) <= 1e-9 * abs(exact)
                               for v in defined))
        else:
            side[b] = None
    return ConvergenceResult(quantity, modes, exact, values, errors, rates, mono, side,
                             path if quantity == "critical" else None,
                             lo if quantity == "critical" else None,
                             hi if quantity == "critical" else None)


# ----------------------------------------------------------------------------- false stability
@dataclass
class FalseStabilityResult:
    """Where truncation calls a craft stable that is not.

    Attributes
    ----------
    parameter : str
    lo, hi : float
    basis : str
    modes : list of int
    exact : LimitResult
        The exact model's boundaries and stable intervals.
    modal : dict N -> LimitResult
    intervals : dict N -> list of [float, float]
        N-mode stable and exact unstable.
    widths : dict N -> float
        Largest relative width of a false interval, ``(b - a) / a`` (or
        ``/ |b|`` when a = 0).
    """

    parameter: str
    lo: float
    hi: float
    basis: str
    modes: list
    exact: LimitResult
    modal: dict
    intervals: dict
    widths: dict

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "lo": self.lo, "hi": self.hi, "basis": self.basis,
                "modes": list(self.modes), "exact": self.exact.to_dict(),
                "modal": {str(n): r.to_dict() for n, r in self.modal.items()},
                "intervals": {str(n): v for n, v in self.intervals.items()},
                "widths": {str(n): v for n, v in self.widths.items()}}

    def plot(self, system: System | None = None, samples: int = 80):
        """Margin versus the parameter, exact and N-mode, false intervals shaded.

        Parameters
        ----------
        system : System, optional
            Needed to draw the margin curves (else only the intervals).
        samples : int
            Points of the curves.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        if system is not None:
            grid = _grid(self.lo, self.hi, samples)
            ex = [exact_indicators(set_parameter(system, self.parameter, p))[0] for p in grid]
            ax.plot(grid, ex, "k-", lw=2, label="exact (impedance)")
            for i, n in enumerate(self.modes):
                mv = [ModalModel(set_parameter(system, self.parameter, p), n, self.basis)
                      .stability().margin for p in grid]
                ax.plot(grid, mv, "--", color=colours[i % len(colours)],
                        label=f"{n} {self.basis} mode{'s' if n > 1 else ''}")
        ax.axhline(0, color="grey", lw=0.8)
        lo_y, hi_y = ax.get_ylim()
        span = hi_y - lo_y
        ax.set_ylim(lo_y - 0.06 * span * len(self.modes), hi_y)
        for i, n in enumerate(self.modes):
            y = lo_y - 0.06 * span * (i + 0.5)
            for a, b in self.intervals[n]:
                ax.plot([a, b], [y, y], color=colours[i % len(colours)], lw=5, solid_capstyle="butt")
                ax.axvspan(a, b, color=colours[i % len(colours)], alpha=0.06)
            ax.text(self.lo, y, f" N={n} ", va="center", ha="right", fontsize=7)
        if self.lo > 0 and self.hi / self.lo >= 4:
            ax.set_xscale("log")
        ax.set_xlabel(self.parameter)
        ax.set_ylabel("margin, smallest eigenvalue of K [kg m$^2$]")
        ax.set_title("false stability of the truncated model (bars: N-mode stable, exact unstable)",
                     fontsize=9)
        ax.legend(fontsize=8)
        fig.tight_layout()
        return fig


def false_stability(system: System, path: str, lo: float, hi: float, modes=(1, 2),
                    basis: str = "cantilever", samples: int = DEFAULT_SAMPLES) -> FalseStabilityResult:
    """Intervals where the N-mode model says stable and the exact model unstable.

    Parameters
    ----------
    system : System
    path : str
        Parameter path, e.g. "spin_rate".
    lo, hi : float
        Range (SI units of the parameter).
    modes : iterable of int
    basis : {"cantilever", "rotating"}
    samples : int
        Scan points of the range (both models on the same grid).

    Returns
    -------
    FalseStabilityResult
    """
    basis = _check_basis(basis)
    modes = parse_modes(modes)
    exact = exact_critical_values(system, path, lo, hi, samples)
    unstable = complement_intervals(exact.stable_intervals, float(lo), float(hi))
    modal, intervals, widths = {}, {}, {}
    for n in modes:
        res = critical_values(system, path, lo, hi, n, basis, samples)
        modal[n] = res
        ints = intersect_intervals(res.stable_intervals, unstable)
        intervals[n] = ints
        widths[n] = max([(b - a) / (abs(a) if a != 0 else abs(b)) for a, b in ints], default=0.0)
    return FalseStabilityResult(path, float(lo), float(hi), basis, modes, exact, modal, intervals,
                                widths)
