"""Figures of the verification report (matplotlib Figure objects, Agg, no display).

Each figure has a ``*_data`` function (JSON-able, SI units) and a ``plot_*``
function drawing it, so that the report stores what it drew.

* :func:`plot_convergence`: modal error versus N (log-log), both bases, the
  exact value as the target.
* :func:`campbell_data` / :func:`plot_campbell`: natural frequencies of the
  exact model versus a parameter (normally the spin rate), coloured by growth
  rate above a noise floor (``|Re s| < NEUTRAL_FLOOR |s|`` is drawn
  neutral: :func:`spinstab.results.growth_classes`, the rule of
  ``CampbellResult.plot``), the nutation's prograde and retrograde branches marked apart, the
  refined stability limits, the N = 1, 2 modal roots overlaid, and a zoom on
  the nutation band.
* :func:`map_data` / :func:`plot_map`: stability over two parameters, the
  exact boundary (refined critical values along x on every grid row) against
  the N-mode boundaries, the false-stability region (N-mode stable, exact
  unstable) hatched, failed points grey and cross-hatched.
* :func:`plot_errors`: every checked entry's error against its requirement
  (tolerance), per method, on log axes.
* :func:`plot_time_history`: exudyn body rates with the exact model's
  predicted frequency and growth envelope overlaid.

Axes are labelled with names and units (:func:`~.summary.parameter_name`);
log axes carry only 1-2-5 labels so that they never overlap; legends sit
outside the data.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib import colors, ticker
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..paths import set_parameter
from ..results import NEUTRAL_FLOOR, growth_classes, growth_norm, label_growth_colorbar
from .summary import parameter_name

_BASIS_STYLE = {"cantilever": ("C1", "o-"), "rotating": ("C4", "s--")}
#: Failed points: colour and hatch.
FAILED_COLOUR, FAILED_HATCH = "0.6", "xxx"
_NUT_MARKERS = {"prograde": "^", "retrograde": "v", "divergent": "D"}


def _grid(lo, hi, n):
    if lo > 0 and hi / lo >= 10:
        return np.geomspace(lo, hi, n)
    return np.linspace(lo, hi, n)


def _is_log(values) -> bool:
    v = np.asarray(values, dtype=float)
    return bool(v.size and v.min() > 0 and v.max() / v.min() >= 10)


def _log_axis(ax, which: str) -> None:
    """Log scale with labels only at 1, 2, 5 x 10^k (plain numbers), never overlapping."""
    axis = ax.xaxis if which == "x" else ax.yaxis
    (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    lo, hi = (ax.get_xlim() if which == "x" else ax.get_ylim())
    decades = math.log10(max(hi, 1e-300) / max(lo, 1e-300)) if lo > 0 else 10
    subs = (1.0, 2.0, 5.0) if decades <= 3 else (1.0,)
    axis.set_major_locator(ticker.LogLocator(base=10, subs=subs))
    axis.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(1, 10)))
    axis.set_minor_formatter(ticker.NullFormatter())
    if 1e-3 <= lo and hi <= 1e5:
        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    else:
        axis.set_major_formatter(ticker.LogFormatterSciNotation(labelOnlyBase=False))
        axis.set_major_locator(ticker.LogLocator(base=10, numticks=8))


def _legend_outside(ax, handles=None, **kw):
    kw.setdefault("fontsize", 7)
    return ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     **kw)


# ------------------------------------------------------------------------- convergence
def plot_convergence(result) -> Figure:
    """Relative error of the N-mode model versus N for the margin, critical value and nutation.

    Parameters
    ----------
    result : ComparisonResult
        With ``convergence`` filled (modal method run).

    Returns
    -------
    Figure
    """
    wanted = [k for k in result.convergence if k.startswith(("margin min eig", "critical", "nutation frequency",
                                                            "nutation growth rate"))]
    n = max(1, len(wanted))
    cols = 2 if n == 4 else min(n, 3)
    fig = Figure(figsize=(3.6 * cols + 1.6, 3.1 * math.ceil(n / cols)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(math.ceil(n / cols), cols, squeeze=False)).ravel()
    handles = {}
    for ax, key in zip(axes, wanted):
        c = result.convergence[key]
        exact, scale = c["exact"], c["scale"]
        for basis in ("cantilever", "rotating"):
            if basis not in c:
                continue
            ns = np.array(c[basis]["modes"], dtype=float)
            vals = c[basis]["values"]
            err = np.array([np.nan if v is None else max(abs(v - exact) / scale, 1e-17) for v in vals])
            colour, style = _BASIS_STYLE[basis]
            ok = np.isfinite(err)
            line, = ax.loglog(ns[ok], err[ok], style, color=colour, ms=4)
            handles.setdefault(f"{basis} modes", line)
            missing = ns[~ok]
            if len(missing):
                h, = ax.plot(missing, np.full(len(missing), np.nanmax(err) if ok.any() else 1.0), "x",
                             color=colour, ms=8)
                handles.setdefault(f"{basis}: no value", h)
        name = key
        if key.startswith("critical "):
            path = next((e.path for e in result.entries if e.quantity == "critical" and e.path
                         and f"critical {e.component}" == key), None)
            name = "critical " + parameter_name(path, unit=False) if path else key
        ax.set_title(f"{name}\nexact {exact:.10g}", fontsize=8)
        ax.set_xlabel("modes per rod and plane N")
        ax.set_ylabel("relative error")
        ax.xaxis.set_major_locator(ticker.LogLocator(base=2))
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(ticker.NullFormatter())
        ax.yaxis.set_major_locator(ticker.LogLocator(base=10, numticks=6))
        ax.yaxis.set_minor_formatter(ticker.NullFormatter())
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes[len(wanted):]:
        ax.set_visible(False)
    if handles:
        fig.legend(list(handles.values()), list(handles.keys()), loc="outside right upper", fontsize=7)
    fig.suptitle(f"{result.title}: truncated modal model vs exact", fontsize=9)
    return fig


# ---------------------------------------------------------------------------- Campbell
def campbell_data(system, path: str, lo: float, hi: float, points: int = 40, modes=(1, 2),
                  critical=None, progress=None) -> dict:
    """Natural frequencies (exact and N-mode) versus the parameter ``path``.

    Every value is solved from scratch (:func:`spinstab.impedance.natural_frequencies`,
    its default band ``max(3 W, 2 |rigid nutation|)`` at that value); a value
    that fails is recorded as failed (and drawn as such).

    Parameters
    ----------
    system : System
    path : str
        Parameter path.
    lo, hi : float
        Range (SI units of the parameter).
    points : int
    modes : sequence of int
        Modal overlays (cantilever basis).
    critical : list of float, optional
        Refined exact limits in [lo, hi] (computed when None).

    Returns
    -------
    dict
        ``x`` (parameter values), ``exact`` (per x: list of [Re s, Im s, kind]),
        ``nutation`` (per x: [Re s, Im s, direction, ambiguous] or None), ``failed``
        (per x: bool), ``modal`` (N -> per x: list of [Re s, Im s, kind]),
        ``critical`` (exact limits in [lo, hi]), ``errors`` (messages),
        ``bands`` (per x: the band's upper end, rad/s), ``max_frequency`` (their maximum),
        ``rod_critical`` ({rod index: spin rate} of axial rods turning supercritical inside
        a spin-rate range, :func:`spinstab.derived.axial_critical_spin_rates`).
    """
    from .. import impedance
    from ..modal import ModalModel

    xs = _grid(lo, hi, points)
    errors = []
    if critical is None:
        try:
            critical = impedance.critical_values(system, path, lo, hi).critical
        except Exception as err:  # drawn without the limit, and said so
            critical = []
            errors.append(f"critical values: {type(err).__name__}: {err}")
    exact, nut, failed, bands = [None] * len(xs), [None] * len(xs), [False] * len(xs), [None] * len(xs)
    for i, xv in enumerate(xs):
        if progress:
            progress(0.7 * i / len(xs))
        try:
            fr = impedance.natural_frequencies(set_parameter(system, path, float(xv)))
            exact[i] = [[float(r.s.real), float(r.s.imag), r.kind] for r in fr.roots]
            nut[i] = [float(fr.nutation.growth_rate), float(fr.nutation.frequency), fr.nutation.direction,
                      bool(fr.nutation.ambiguous)]
            bands[i] = float(fr.max_frequency)
        except Exception as err:  # drawn as failed, counted, and said why
            exact[i], failed[i] = [], True
            errors.append(f"{path}={xv:.4g}: {type(err).__name__}: {err}")
    modal = {str(n): [] for n in modes}
    for i, x in enumerate(xs):
        if progress:
            progress(0.7 + 0.3 * i / len(xs))
        sp = set_parameter(system, path, float(x))
        for n in modes:
            try:
                roots = ModalModel(sp, n).roots(max_frequency=bands[i])
                modal[str(n)].append([[float(r.s.real), float(r.s.imag), r.kind] for r in roots])
            except Exception as err:
                modal[str(n)].append([])
                errors.append(f"modal N={n} {path}={x:.4g}: {type(err).__name__}: {err}")
    # axial rods turning supercritical inside a spin-rate range (K passes through a pole there)
    from ..derived import axial_critical_spin_rates

    rod_critical = ({str(i): w for i, w in axial_critical_spin_rates(system).items() if lo < w < hi}
                    if path == "spin_rate" else {})
    return {"path": path, "x": xs.tolist(), "exact": exact, "nutation": nut, "failed": failed,
            "modal": modal, "critical": [float(c) for c in critical], "errors": errors,
            "rod_critical": rod_critical,
            "max_frequency": max([b for b in bands if b is not None], default=None), "bands": bands,
            "n_failed": int(sum(failed))}


def _campbell_panel(ax, data, norm, zoom=False):
    x = np.asarray(data["x"])
    pts = [(xv, s_im, s_re, kind) for xv, roots in zip(x, data["exact"]) for s_re, s_im, kind in (roots or [])
           if kind != "nutation"]
    sc = None
    if pts:
        xr, f, g, _ = map(np.array, zip(*pts))
        cls = growth_classes(g, f)
        neutral = cls == 0
        ax.scatter(xr[neutral], f[neutral], s=10, facecolors="none", edgecolors="0.45", lw=0.6)
        if (~neutral).any():
            sc = ax.scatter(xr[~neutral], f[~neutral], c=g[~neutral], cmap="coolwarm", norm=norm, s=12,
                            edgecolors="none")
    for direction, marker in _NUT_MARKERS.items():
        sel = [(xv, n[1], n[0]) for xv, n in zip(x, data.get("nutation", [])) if n and n[2] == direction]
        if not sel:
            continue
        xn, fn, gn = map(np.array, zip(*sel))
        cls = growth_classes(gn, fn)
        face = np.where(cls[:, None] > 0, colors.to_rgba("C3"), np.where(cls[:, None] < 0, colors.to_rgba("C0"),
                                                                          colors.to_rgba("w")))
        ax.scatter(xn, fn, s=42 if zoom else 30, marker=marker, c=face, edgecolors="k", linewidths=0.7, zorder=4)
    amb = [(xv, n[1]) for xv, n in zip(x, data.get("nutation", [])) if n and len(n) > 3 and n[3]]
    if amb:  # another hub mode could carry the name there (its candidates: the JSON)
        ax.scatter(*zip(*amb), s=120 if zoom else 90, facecolors="none", edgecolors="C1", linewidths=1.3, zorder=5)
    styles = {"1": ("C2", "+"), "2": ("k", "x")}
    for n, per_x in data["modal"].items():
        mp = [(xv, s_im) for xv, roots in zip(x, per_x) for _, s_im, _ in roots]
        if mp:
            xm, fm = zip(*mp)
            colour, marker = styles.get(n, ("grey", "."))
            ax.scatter(xm, fm, s=16, marker=marker, color=colour, lw=0.7, zorder=3)
    for c in data["critical"]:
        ax.axvline(c, color="k", ls="--", lw=1.1)
    for c in data.get("rod_critical", {}).values():
        ax.axvline(c, color="C2", ls=":", lw=1.1)
    for xv, bad in zip(x, data.get("failed", [])):
        if bad:
            ax.axvspan(xv - 0.5 * _step(x, xv), xv + 0.5 * _step(x, xv), facecolor=FAILED_COLOUR, alpha=0.5,
                       hatch=FAILED_HATCH, edgecolor="0.35", lw=0)
    if data["path"] == "spin_rate" and not zoom:
        ax.plot(x, x, color="grey", lw=0.6, ls=":")
    if data.get("bands") and not zoom:
        ok = [(xv, b) for xv, b in zip(x, data["bands"]) if b is not None]
        if ok:
            ax.plot(*zip(*ok), color="0.3", lw=0.8, ls="-.")
    ax.grid(True, alpha=0.3)
    return sc


def _step(x, xv):
    i = int(np.argmin(np.abs(x - xv)))
    return float(x[min(i + 1, len(x) - 1)] - x[max(i - 1, 0)]) / (2 if 0 < i < len(x) - 1 else 1)


def plot_campbell(data: dict, title: str = "") -> Figure:
    """Campbell diagram from :func:`campbell_data`: the whole band and a zoom on the nutation."""
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    ax, axz = fig.subplots(1, 2, width_ratios=[1.25, 1])
    g = np.array([r[0] for roots in data["exact"] for r in (roots or [])]
                 + [n[0] for n in data.get("nutation", []) if n], dtype=float)
    f = np.array([r[1] for roots in data["exact"] for r in (roots or [])]
                 + [n[1] for n in data.get("nutation", []) if n], dtype=float)
    live = growth_classes(g, f) != 0 if g.size else np.zeros(0, bool)
    norm = growth_norm(g[live]) if live.any() else None
    sc = _campbell_panel(ax, data, norm)
    _campbell_panel(axz, data, norm, zoom=True)
    x = np.asarray(data["x"])
    for a in (ax, axz):
        a.set_xlabel(parameter_name(data["path"]))
        if _is_log(x):
            a.set_xlim(x.min() / 1.05, x.max() * 1.05)
            _log_axis(a, "x")
    ax.set_ylabel("body-frame frequency Im s [rad/s]")
    ax.set_ylim(0, data.get("max_frequency") or None)
    nut_f = [abs(n[1]) for n in data.get("nutation", []) if n]
    top = 1.3 * max(nut_f) if nut_f else 0.2 * (data.get("max_frequency") or 1.0)
    axz.set_ylim(0, max(top, 1e-6))
    axz.set_title("zoom on the nutation band", fontsize=8)
    ax.set_title(f"{title}: Campbell diagram ({len(x)} values"
                 + (f", {data.get('n_failed', 0)} FAILED" if data.get("n_failed") else "") + ")", fontsize=9)
    if sc is not None:
        cb = fig.colorbar(sc, ax=[ax, axz], location="right", shrink=0.8, pad=0.01)
        label_growth_colorbar(cb)
        cb.set_label(f"growth rate Re s [1/s] (|Re s| < {NEUTRAL_FLOOR:g} |s|: neutral)", fontsize=7)
    handles = [Line2D([], [], marker="o", ls="", mfc="none", mec="0.45", label="exact root, neutral"),
               Line2D([], [], marker="o", ls="", color="C3", label="exact root, growing"),
               Line2D([], [], marker="o", ls="", color="C0", label="exact root, decaying"),
               Line2D([], [], marker="^", ls="", mfc="w", mec="k", label="nutation, prograde"),
               Line2D([], [], marker="v", ls="", mfc="w", mec="k", label="nutation, retrograde"),
               Line2D([], [], marker="+", ls="", color="C2", label="modal N=1 cantilever"),
               Line2D([], [], marker="x", ls="", color="k", label="modal N=2 cantilever"),
               Line2D([], [], color="k", ls="--", label="exact stability limit (refined)")]
    if any(n and len(n) > 3 and n[3] for n in data.get("nutation", [])):
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="C1", mew=1.3, ms=9,
                              label="nutation ambiguous (another hub mode could carry the name)"))
    if data["path"] == "spin_rate":
        handles.append(Line2D([], [], color="grey", ls=":", label="Im s = W"))
    for i, c in data.get("rod_critical", {}).items():
        handles.append(Line2D([], [], color="C2", ls=":", label=f"axial rod {i} critical spin {c:.4g} rad/s"))
    handles.append(Line2D([], [], color="0.3", ls="-.", label="upper end of the band solved"))
    if data.get("n_failed"):
        handles.append(Patch(facecolor=FAILED_COLOUR, hatch=FAILED_HATCH, edgecolor="0.35", label="failed points"))
    fig.legend(handles=handles, loc="outside lower center", ncol=5, fontsize=7,
               title="nutation markers filled red: growing, blue: decaying, white: neutral", title_fontsize=7)
    return fig


# ---------------------------------------------------------------------------- stability map
def map_data(system, x: dict, y: dict, nx: int = 24, ny: int = 18, modes=(1, 2), basis="cantilever",
             progress=None) -> dict:
    """Stability verdicts on a grid of two parameters, exact and N-mode, with refined boundaries.

    Parameters
    ----------
    system : System
    x, y : dict
        ``{"path", "lo", "hi"}`` of the two axes (SI units).
    nx, ny : int
        Grid points.
    modes : sequence of int
    basis : str

    Returns
    -------
    dict
        ``x``, ``y`` (axes), ``exact`` (ny x nx: 1 stable, 0 unstable, None
        failed), ``modal`` (N -> ny x nx), ``margin`` (exact margin, kg m^2),
        ``boundary`` (exact critical x values on every grid row, refined:
        ny lists, None where the search failed), ``modal_boundary`` (N -> the
        same), ``boundary_columns`` and ``modal_boundary_columns`` (critical y
        values on every grid column, nx lists), ``n_failed`` (grid points where the exact model failed),
        ``errors`` (first messages), ``n_errors``.
    """
    from .. import impedance
    from .. import modal as modal_pkg
    from ..modal import ModalModel

    xs, ys = _grid(x["lo"], x["hi"], nx), _grid(y["lo"], y["hi"], ny)
    ex = np.full((ny, nx), np.nan)
    margin = np.full((ny, nx), np.nan)
    mod = {str(n): np.full((ny, nx), np.nan) for n in modes}
    errors = []
    n_failed = 0

    def refined(line, path, rng, where):
        """Exact and modal critical values of ``path`` on one grid line (None where the search failed)."""
        try:
            exact = [float(c) for c in impedance.critical_values(line, path, rng["lo"], rng["hi"]).critical]
        except Exception as err:
            exact = None
            errors.append(f"exact boundary at {where}: {type(err).__name__}: {err}")
        mb = {}
        for n in modes:
            try:
                mb[str(n)] = [float(c) for c in modal_pkg.critical_values(line, path, rng["lo"], rng["hi"], n,
                                                                           basis).critical]
            except Exception as err:
                mb[str(n)] = None
                errors.append(f"modal N={n} boundary at {where}: {type(err).__name__}: {err}")
        return exact, mb

    rows = {"exact": [], **{str(n): [] for n in modes}}
    cols = {"exact": [], **{str(n): [] for n in modes}}
    for lines, (fixed, values, path, rng, vals) in ((rows, (y, ys, x["path"], x, xs)), (cols, (x, xs, y["path"], y, ys))):
        for k, v in enumerate(values):
            if progress:
                progress(0.5 * k / len(values) + (0.0 if lines is rows else 0.25))
            try:
                line = set_parameter(system, fixed["path"], float(v))
                e, mb = refined(line, path, rng, f"{fixed['path']}={v:.4g}")
            except Exception as err:  # the line itself is invalid (e.g. inertia triangle inequality)
                errors.append(f"{err}")
                e, mb = None, {str(n): None for n in modes}
            lines["exact"].append(e)
            for n in modes:
                lines[str(n)].append(mb[str(n)])
    for j, yv in enumerate(ys):
        if progress:
            progress(0.5 + 0.5 * j / ny)
        for i, xv in enumerate(xs):
            try:
                sp = set_parameter(set_parameter(system, y["path"], float(yv)), x["path"], float(xv))
            except Exception as err:  # e.g. an inertia violating the triangle inequality
                errors.append(f"{err}")
                n_failed += 1
                continue
            try:
                st = impedance.stability(sp)
                ex[j, i], margin[j, i] = float(st.stable), st.margin
            except Exception as err:
                n_failed += 1
                errors.append(f"exact at ({xv:.4g}, {yv:.4g}): {type(err).__name__}: {err}")
            for n in modes:
                try:
                    mod[str(n)][j, i] = float(ModalModel(sp, n, basis).stability().stable)
                except Exception as err:
                    errors.append(f"modal N={n} at ({xv:.4g}, {yv:.4g}): {type(err).__name__}: {err}")
    boundary, mboundary = rows["exact"], {str(n): rows[str(n)] for n in modes}

    def clean(a):
        return [[None if not np.isfinite(v) else float(v) for v in row] for row in a]

    return {"x_path": x["path"], "y_path": y["path"], "x": xs.tolist(), "y": ys.tolist(), "exact": clean(ex),
            "margin": clean(margin), "modal": {n: clean(a) for n, a in mod.items()}, "basis": basis,
            "boundary": boundary, "modal_boundary": mboundary, "boundary_columns": cols["exact"],
            "modal_boundary_columns": {str(n): cols[str(n)] for n in modes}, "n_failed": n_failed,
            "errors": errors[:20], "n_errors": len(errors)}


def _scale(values):
    """(forward, inverse) of the axis scale of ``values``: log and exp on a log axis
    (:func:`_is_log`), else the identity (both as float arrays)."""
    if _is_log(values):
        return np.log, np.exp
    ident = (lambda v: np.asarray(v, dtype=float))  # noqa: E731
    return ident, ident


def _arr(a):
    return np.array([[np.nan if v is None else v for v in row] for row in a], dtype=float)


def _boundary_lines(ax, ys, rows, verdicts, along, columns=False, **kw):
    """Draw refined boundary points (one list of x per row, or of y per column) as lines through
    matching neighbours.

    ``verdicts`` (the grid's, rows x columns) and ``along`` (the coordinates along the lines):
    neighbouring lines are joined only where their intervals between critical values have the
    same verdicts (:func:`_segment_verdicts`), not merely as many critical values: in a band
    of stability one column can cross the lower boundary and the next the upper one.
    """
    grid = _arr(verdicts).T if columns else _arr(verdicts)
    along = np.asarray(along, dtype=float)

    def pattern(k, line):
        ok = np.isfinite(grid[k])
        if not ok.any():
            return None
        return _segment_verdicts(along[ok], np.where(grid[k][ok] > 0.5, 1.0, -1.0),
                                 np.sort(np.asarray(line, dtype=float)))

    pts_x, pts_y = [], []
    prev = None
    for k, (yv, row) in enumerate(zip(ys, rows)):
        if row is None:
            prev = None
            continue
        pts_x += row
        pts_y += [yv] * len(row)
        pat = pattern(k, row)
        # (a line without verdicts, the model failed on it all: joined by count alone)
        if prev is not None and len(prev[1]) == len(row) and (
                pat is None or prev[2] is None or np.array_equal(pat, prev[2])):
            for a, b in zip(sorted(prev[1]), sorted(row)):
                if columns:
                    ax.plot([prev[0], yv], [a, b], **kw)
                else:
                    ax.plot([a, b], [prev[0], yv], **kw)
        prev = (yv, row, pat)
    if pts_x:
        px, py = (pts_y, pts_x) if columns else (pts_x, pts_y)
        ax.plot(px, py, ls="", marker=".", ms=3, color=kw.get("color", "k"))


def _segment_verdicts(nodes, sign, crossings):
    """+1/-1 per interval between sorted ``crossings`` (m + 1 of them) from the grid verdicts
    ``sign`` at ``nodes``: the nodes inside an interval, else the neighbour's flipped."""
    seg = np.searchsorted(crossings, nodes)
    # a grid point on a critical value (e.g. a limit at the range's end) tells neither side
    span = max(float(np.ptp(nodes)), 1e-300)
    on = np.array([np.any(np.abs(crossings - x) <= 1e-9 * span) for x in nodes], dtype=bool)
    out = [None] * (len(crossings) + 1)
    for q in range(len(out)):
        inside = sign[(seg == q) & ~on]
        if inside.size:
            out[q] = float(inside[0])
    known = [q for q, v in enumerate(out) if v is not None]
    if not known:  # every grid point on a critical value
        return np.array([float(sign[0]) * (-1.0) ** q for q in range(len(out))])
    for q in range(len(out)):
        if out[q] is None:
            k = min(known, key=lambda r: abs(r - q))
            out[q] = out[k] * (-1.0) ** abs(k - q)
    return np.array(out)


def _paired(a, b, xs, ya, yb, cols, lx, ly):
    """The critical values of two neighbouring rows paired for interpolation, in the x axis' scale.

    ``a``, ``b``: (sorted critical values, interval verdicts) of rows ya and yb (see
    :func:`map_shading`). Equal counts with equal verdicts pair one to one. One fewer in one
    row, whose verdicts are the other's without the last (first) interval, is the boundary
    leaving through the right (left) edge between them: the missing value is extrapolated so
    that the interpolated boundary meets that edge where its column's refined critical value
    (``cols``, per grid column, y values) lies, else at the edge in the far row. Returns
    (ca, cb, verdicts) or None (no pairing: the nearer row is used).
    """
    if a is None or b is None or a[0] is None or b[0] is None:
        return None
    (ca, va), (cb, vb) = a, b
    if len(ca) == len(cb):
        return (lx(ca), lx(cb), va) if np.array_equal(va, vb) else None
    flip = len(ca) < len(cb)
    (cs, vs), (cl, vl), (y_s, y_l) = ((ca, va), (cb, vb), (ya, yb)) if not flip else ((cb, vb), (ca, va), (yb, ya))
    # cs: the row with more critical values; cl: the one that lost one
    if len(cs) != len(cl) + 1:
        return None
    sides = [("right", slice(None, -1), xs.max(), -1), ("left", slice(1, None), xs.min(), 0)]
    # both can fit the verdicts (a lost value at an edge leaves an empty interval): the edge nearer it first
    sides.sort(key=lambda sd: abs(float(lx(cs[-1] if sd[0] == "right" else cs[0])) - float(lx(sd[2]))))
    for side, kept, edge, col in sides:
        if not np.array_equal(vs[kept], vl):
            continue
        lost = cs[-1] if side == "right" else cs[0]
        exit_y = None
        if cols and cols[col]:
            inside = [v for v in cols[col] if min(ya, yb) < v < max(ya, yb)]
            exit_y = inside[0] if len(inside) == 1 else None
        x0, xe = float(lx(lost)), float(lx(edge))
        if exit_y is None:  # just outside the picture (its interval stays outside)
            far = xe + (1e-9 if side == "right" else -1e-9) * max(float(lx(xs.max()) - lx(xs.min())), 1e-300)
        else:  # the lost value reaches the edge at exit_y: extrapolate it linearly to the far row
            frac = (float(ly(y_l)) - float(ly(y_s))) / (float(ly(exit_y)) - float(ly(y_s)))
            far = x0 + (xe - x0) * frac
        padded = np.append(lx(cl), far) if side == "right" else np.insert(lx(cl), 0, far)
        c_s, c_l = lx(cs), padded
        return (c_s, c_l, vs) if not flip else (c_l, c_s, vs)
    return None


def _line_shading(xs, ys, verdict_grid, rows, cols, fine, sub):
    """:func:`map_shading` along the grid rows (critical values ``rows`` per row, ``cols`` per
    column for where a boundary leaves through a side): (x (fine,), y, field (len(y), fine),
    good (len(y),): the line is a grid row with its critical values or interpolated between two
    paired rows, not the nearer row's copy)."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    ex = _arr(verdict_grid)
    (lx, ex_x), (ly, ex_y) = _scale(xs), _scale(ys)
    fx = _grid(xs.min(), xs.max(), fine)
    rows = rows or [None] * len(ys)
    per_row = []  # (crossings or None, segment verdicts or nearest-point field)
    for verdicts, crossings in zip(ex, rows):
        ok = np.isfinite(verdicts)
        if not ok.any():
            per_row.append(None)
            continue
        nodes, sign = xs[ok], np.where(verdicts[ok] > 0.5, 1.0, -1.0)
        if crossings is None:
            near = np.argmin(np.abs(lx(nodes)[None, :] - lx(fx)[:, None]), axis=1)
            per_row.append((None, sign[near]))
        else:
            c = np.sort(np.asarray(crossings, dtype=float))
            per_row.append((c, _segment_verdicts(nodes, sign, c)))

    def shade(c, verdicts):
        return verdicts[np.searchsorted(c, fx)]

    fy, field, good = [], [], []
    for j in range(len(ys)):
        steps = [0.0] if j == len(ys) - 1 else [k / sub for k in range(sub)]
        for t in steps:
            a = per_row[j]
            b = per_row[j + 1] if t > 0 else None
            fy.append(float(ex_y((1 - t) * ly(ys[j]) + t * ly(ys[j + 1]))) if t > 0 else float(ys[j]))
            near = a if (t <= 0.5 or b is None) else b
            pair = _paired(a, b, xs, ys[j], ys[j + 1] if t > 0 else None, cols, lx, ly) if b is not None else None
            good.append(pair is not None or (t == 0 and a is not None and a[0] is not None))
            if pair is not None:
                ca, cb, verdicts = pair
                field.append(shade(ex_x((1 - t) * ca + t * cb), verdicts))  # (interpolated in the axis scale)
            elif near is None:
                field.append(np.full(fine, np.nan))
            elif near[0] is None:
                field.append(near[1])
            else:
                field.append(shade(*near))
    return fx, np.array(fy), np.array(field), np.array(good, dtype=bool)


def map_shading(data: dict, fine: int = 400, sub: int = 8, modes: str | None = None):
    """The stable/unstable shading of :func:`plot_map`: (x (fine,), y (fine,), field (fine, fine)).

    ``modes``: None for the exact model, else an N of ``data["modal"]`` (its verdicts and
    refined boundaries; the false-stability hatching is where it is +1 and the exact -1).

    field = +1 stable, -1 unstable, NaN where a row has no verdict. Along each grid row the
    verdict changes exactly at that row's refined exact critical values (``data["boundary"]``),
    each interval between them taking the verdict of the grid points inside it (an interval
    without one: its neighbour's, flipped); between two rows with as many critical values and
    the same verdicts, ``sub`` rows in between with the critical values interpolated (in the
    axes' scale: the straight lines :func:`plot_map` draws through them), else the nearer row's.
    So the shading agrees with the boundary drawn. (Contouring the exact margin on the grid had
    put the edge far from the boundary where the verdict comes from a supercritical rod: K > 0
    there, drawn as -1 next to margins of tens of kg m^2, so the zero level sat next to the
    unstable points; a soft-mast craft's map showed a stable wedge up to 1.5x the critical spin.)
    A row whose search failed takes its grid verdicts at the nearest grid point. The same is
    done along the columns with their refined critical values (``boundary_columns``), and
    each point of the picture takes the rows' shading or the columns' after the kind of
    critical value nearest to it (in the axes' scale, each axis as [0, 1]): a boundary that is
    nearly level in y crosses few rows and every column (a hub-inertia map), a steep one the
    other way round.
    """
    if modes is None:
        verdict_grid, rows = data["exact"], data.get("boundary")
        cols = data.get("boundary_columns")
    else:
        verdict_grid, rows = data["modal"][modes], data.get("modal_boundary", {}).get(modes)
        cols = data.get("modal_boundary_columns", {}).get(modes)
    from scipy.spatial import cKDTree

    xs, ys = np.asarray(data["x"], dtype=float), np.asarray(data["y"], dtype=float)
    grid = _arr(verdict_grid)
    fx, fy_r, by_rows, good_r = _line_shading(xs, ys, grid, rows, cols, fine, sub)
    fy, fx_c, by_cols, good_c = _line_shading(ys, xs, grid.T, cols, rows, fine, sub)
    # both on the grid fine x by fine y (nearest of the other direction's sub-lines)
    ir = np.argmin(np.abs(fy_r[None, :] - fy[:, None]), axis=1)
    ic = np.argmin(np.abs(fx_c[None, :] - fx[:, None]), axis=1)
    on_rows, on_cols = by_rows[ir], by_cols[ic].T
    rows_good = np.broadcast_to(good_r[ir][:, None], on_rows.shape)
    cols_good = np.broadcast_to(good_c[ic][None, :], on_rows.shape)
    (sx, _), (sy, _) = _scale(xs), _scale(ys)
    span_x = max(float(sx(xs.max()) - sx(xs.min())), 1e-300)
    span_y = max(float(sy(ys.max()) - sy(ys.min())), 1e-300)
    pts, kind = [], []
    for yv, row in zip(ys, rows or []):
        for xc in row or []:
            pts.append((xc, yv))
            kind.append(0)
    for xv, col in zip(xs, cols or []):
        for yc in col or []:
            pts.append((xv, yc))
            kind.append(1)
    if not pts or not any(kind):
        return fx, fy, on_rows
    if all(kind):
        return fx, fy, on_cols
    p = np.array(pts, dtype=float)
    tree = cKDTree(np.column_stack([(sx(p[:, 0]) - sx(xs.min())) / span_x, (sy(p[:, 1]) - sy(ys.min())) / span_y]))
    FX, FY = np.meshgrid((sx(fx) - sx(xs.min())) / span_x, (sy(fy) - sy(ys.min())) / span_y)
    _, nearest = tree.query(np.column_stack([FX.ravel(), FY.ravel()]))
    use_cols = np.array(kind)[nearest].reshape(FX.shape) == 1
    # a direction that copied the nearer line there (its lines could not be paired) gives way
    # to one that interpolated
    use_cols = np.where(cols_good & ~rows_good, True, np.where(rows_good & ~cols_good, False, use_cols))
    return fx, fy, np.where(use_cols, on_cols, on_rows)


def plot_map(data: dict, title: str = "", nominal=None) -> Figure:
    """Stability map from :func:`map_data`; ``nominal`` = (x, y) of the case."""
    fig = Figure(figsize=(9.4, 5.2), layout="constrained")
    ax = fig.subplots()
    xs, ys = np.asarray(data["x"]), np.asarray(data["y"])
    X, Y = np.meshgrid(xs, ys)
    ex = _arr(data["exact"])
    failed = ~np.isfinite(ex)
    handles = [Patch(color="#d9ecd9", label="exact: stable"), Patch(color="#f4d6d6", label="exact: unstable")]
    fx, fy, exact_field = map_shading(data) if (~failed).any() else (None, None, None)
    if exact_field is not None:
        FX, FY = np.meshgrid(fx, fy)
        ax.contourf(FX, FY, np.ma.masked_invalid(exact_field), levels=[-np.inf, 0.0, np.inf],
                    colors=["#f4d6d6", "#d9ecd9"])
    if failed.any():
        ax.contourf(X, Y, failed.astype(float), levels=[0.5, 1.5], colors=[FAILED_COLOUR], hatches=[FAILED_HATCH],
                    alpha=0.8)
        ax.plot(X[failed], Y[failed], "x", color="0.3", ms=4)
        handles.append(Patch(facecolor=FAILED_COLOUR, hatch=FAILED_HATCH, edgecolor="0.3",
                             label=f"exact model FAILED ({int(failed.sum())} of {failed.size} points)"))
    if any(r for r in data.get("boundary", []) + data.get("boundary_columns", []) if r):
        _boundary_lines(ax, ys, data["boundary"], data["exact"], xs, color="k", lw=2)
        _boundary_lines(ax, xs, data.get("boundary_columns", []), data["exact"], ys, columns=True, color="k", lw=2)
        handles.append(Line2D([], [], color="k", lw=2, marker=".", label="exact boundary (refined on grid lines)"))
    hatches = {"1": "////", "2": "\\\\\\\\"}
    cols = {"1": "C2", "2": "C1"}
    for n, a in data["modal"].items():
        m = _arr(a)
        col = cols.get(n, "grey")
        rows = data.get("modal_boundary", {}).get(n, [])
        cols_n = data.get("modal_boundary_columns", {}).get(n, [])
        if any(r for r in rows + cols_n if r):
            _boundary_lines(ax, ys, rows, a, xs, color=col, lw=1.5, ls="--")
            _boundary_lines(ax, xs, cols_n, a, ys, columns=True, color=col, lw=1.5, ls="--")
            handles.append(Line2D([], [], color=col, ls="--", label=f"N={n} {data['basis']} boundary (refined)"))
        elif np.isfinite(m).any():
            handles.append(Line2D([], [], color=col, ls="--",
                                  label=f"N={n} {data['basis']}: {'stable' if np.nanmin(m) > 0.5 else 'unstable'} "
                                        "everywhere"))
        false = np.where((m > 0.5) & (ex < 0.5), 1.0, 0.0)
        if false.any():
            # where the refined boundaries put it (the grid points counted in the legend); the
            # modal shading on the same fine grid as the exact one (same axes, same sampling)
            _, _, mf = map_shading(data, modes=n)
            ax.contourf(FX, FY, np.where((mf > 0) & (exact_field < 0), 1.0, 0.0), levels=[0.5, 1.5], colors="none",
                        hatches=[hatches.get(n, "..")])
            handles.append(Patch(facecolor="none", edgecolor=col, hatch=hatches.get(n, ".."),
                                 label=f"false stability, N={n} ({int(false.sum())} grid points)"))
    if nominal is not None:
        ax.plot(*nominal, "k*", ms=13, mfc="gold", zorder=5)
        handles.append(Line2D([], [], color="k", mfc="gold", marker="*", ls="", ms=11, label="this case (nominal)"))
    ax.set_xlim(xs.min(), xs.max())
    ax.set_ylim(ys.min(), ys.max())
    if _is_log(xs):
        _log_axis(ax, "x")
    if _is_log(ys):
        _log_axis(ax, "y")
    ax.set_xlabel(parameter_name(data["x_path"]))
    ax.set_ylabel(parameter_name(data["y_path"]))
    _legend_outside(ax, handles)
    ax.set_title(f"{title}: stability map" + (f" ({data['n_failed']} grid points FAILED)" if data.get("n_failed")
                                              else ""), fontsize=9)
    return fig


# ---------------------------------------------------------------------------- errors
def plot_errors(entries, title: str = "") -> Figure:
    """Every checked entry's relative error against its requirement (tolerance), per method, log-log.

    Points above the diagonal fail. Errors below 1e-17 are drawn at 1e-17.

    Parameters
    ----------
    entries : sequence of Entry
        Entries with ``error`` and ``tolerance`` (others are skipped).

    Returns
    -------
    Figure
    """
    fig = Figure(figsize=(8.6, 4.6), layout="constrained")
    ax = fig.subplots()
    checked = [e for e in entries if e.error is not None and e.tolerance is not None]
    if not checked:
        ax.text(0.5, 0.5, "no entry with an error and a tolerance", ha="center", transform=ax.transAxes)
        ax.set_axis_off()
        return fig
    floor = 1e-17
    methods = list(dict.fromkeys(e.method for e in checked))
    markers = "osD^vP*X"
    err_all = np.array([max(e.error, floor) for e in checked])
    tol_all = np.array([max(e.tolerance, floor) for e in checked])
    lo = 10 ** math.floor(math.log10(min(err_all.min(), tol_all.min())))
    hi = 10 ** math.ceil(math.log10(max(err_all.max(), tol_all.max()))) * 10
    ax.fill_between([lo, hi], [lo, hi], [hi, hi], color="#f4d6d6", alpha=0.6, lw=0)
    ax.plot([lo, hi], [lo, hi], color="C3", lw=1)
    handles = [Patch(color="#f4d6d6", label="error > requirement: FAIL")]
    known = {"impedance": 0, "modal": 1, "multibody": 2}  # the same colour for a method in every report
    others = [x for x in methods if x not in known]
    for m in methods:
        k = known[m] if m in known else 3 + others.index(m)
        sel = [e for e in checked if e.method == m]
        err = np.array([max(e.error, floor) for e in sel])
        tol = np.array([max(e.tolerance, floor) for e in sel])
        bad = err > tol
        h = ax.scatter(tol, err, marker=markers[k % len(markers)], s=28, color=f"C{k}", edgecolors="k",
                       linewidths=0.3, alpha=0.85, label=f"{m} ({len(sel)} entries, {int(bad.sum())} fail)")
        handles.append(h)
        for e, t, v in zip(sel, tol, err):
            if v > t:
                ax.annotate(f"{e.quantity} {e.component} {e.label}"[:48], (t, v), fontsize=6, xytext=(4, 2),
                            textcoords="offset points", color="C3")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    for a in (ax.xaxis, ax.yaxis):
        a.set_major_locator(ticker.LogLocator(base=10, numticks=7))
        a.set_minor_locator(ticker.NullLocator())
    ax.set_xlabel("requirement: tolerance (relative)")
    ax.set_ylabel("relative error against the reference")
    ax.grid(True, alpha=0.3)
    _legend_outside(ax, handles)
    ax.set_title(f"{title}: error against requirement, every checked entry", fontsize=9)
    return fig


# ---------------------------------------------------------------------------- time history
def predicted_signal(time, rates, frequency: float, growth_rate: float):
    """The exact model's nutation ``z = C exp((sigma + i omega) t)`` fitted to a record by one complex C.

    ``z = Omega1 + i Omega2`` (body frame); ``omega`` signed (prograde > 0).
    Only the amplitude and phase are fitted; frequency and growth are the
    exact model's.

    Returns
    -------
    z_pred : ndarray, complex
    C : complex
    """
    t = np.asarray(time, dtype=float)
    z = np.asarray(rates)[:, 0] + 1j * np.asarray(rates)[:, 1]
    basis = np.exp((growth_rate + 1j * frequency) * (t - t[0]))
    C = np.vdot(basis, z) / np.vdot(basis, basis)
    return C * basis, C


def plot_time_history(runs: list, title: str = "") -> Figure:
    """exudyn body rates with the exact prediction, one panel per run.

    Parameters
    ----------
    runs : list of dict
        ``ComparisonResult.runs`` entries.
    """
    good = [r for r in runs if "time" in r]
    fig = Figure(figsize=(10.5, 3.0 * max(1, len(runs))), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(1, len(runs)), 1, squeeze=False)).ravel()
    for ax, run in zip(axes, runs):
        label = run["at"] or "nominal"
        if "=" in label:
            path, _, v = label.partition("=")
            label = f"{parameter_name(path, unit=False)} = {v} {parameter_name(path)[len(parameter_name(path, unit=False)) + 2:-1]}"
        if "time" not in run:
            ax.text(0.5, 0.5, f"{label}: exudyn run failed\n{run.get('error', '')[:300]}", ha="center",
                    va="center", transform=ax.transAxes, fontsize=7, wrap=True)
            ax.set_axis_off()
            continue
        t = np.asarray(run["time"], dtype=float)
        w = np.asarray(run["rates"], dtype=float)
        ex = run["exact"]
        ax.plot(t, w[:, 0], lw=0.7, color="C0", label=r"$\Omega_1$ exudyn")
        ax.plot(t, w[:, 1], lw=0.7, color="C1", label=r"$\Omega_2$ exudyn")
        if ex.get("growth_rate") is not None and ex.get("frequency") is not None:
            zp, C = predicted_signal(t, w, ex["frequency"], ex["growth_rate"])
            ax.plot(t, zp.real, "k:", lw=0.9, label=r"exact prediction $\Omega_1$")
            env = abs(C) * np.exp(ex["growth_rate"] * (t - t[0]))
            ax.plot(t, env, "r--", lw=0.9, label=f"exact envelope, growth {ex['growth_rate']:.3g} 1/s")
            ax.plot(t, -env, "r--", lw=0.9)
        fit = run.get("fit", {})
        ax.set_title(f"{label}: exact {'stable' if ex.get('stable') else 'unstable'}, nutation "
                     f"{ex.get('frequency', float('nan')):.5g} rad/s, growth {ex.get('growth_rate') or 0:.3g} 1/s\nexudyn "
                     f"{fit.get('frequency', float('nan')):.5g} rad/s ({fit.get('direction', '')}), growth "
                     f"{fit.get('growth_rate', float('nan')):.3g} +/- {fit.get('growth_rate_uncertainty', float('nan')):.2g}"
                     f" 1/s, {fit.get('verdict', '')}", fontsize=8)
        ax.set_ylabel("body rate [rad/s]")
        ax.grid(True, alpha=0.3)
        _legend_outside(ax)
    axes[-1].set_xlabel("time [s]")
    if not good:
        fig.suptitle(title, fontsize=9)
    else:
        fig.suptitle(f"{title}: exudyn time history vs exact model", fontsize=9)
    return fig
