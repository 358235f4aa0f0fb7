"""Figures of the verification report (matplotlib Figure objects, Agg, no display).

Each figure has a ``*_data`` function (JSON-able, SI units) and a ``plot_*``
function drawing it, so that the report stores what it drew.

* :func:`plot_convergence`: modal error versus N (log-log), both bases, the
  exact value as the target.
* :func:`campbell_data` / :func:`plot_campbell`: natural frequencies of the
  exact model versus a parameter (normally the spin rate), coloured by growth
  rate, the stability limit marked, the N = 1, 2 modal roots overlaid.
* :func:`map_data` / :func:`plot_map`: stability over two parameters, the
  exact boundary against the N-mode boundaries, the false-stability region
  (N-mode stable, exact unstable) shaded.
* :func:`plot_time_history`: exudyn body rates with the exact model's
  predicted frequency and growth envelope overlaid.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib import colors
from matplotlib.figure import Figure

from ..paths import set_parameter

_BASIS_STYLE = {"cantilever": ("C1", "o-"), "rotating": ("C4", "s--")}


def _grid(lo, hi, n):
    if lo > 0 and hi / lo >= 10:
        return np.geomspace(lo, hi, n)
    return np.linspace(lo, hi, n)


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
    fig = Figure(figsize=(4.2 * min(n, 3), 3.4 * math.ceil(n / 3)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(math.ceil(n / 3), min(n, 3), squeeze=False)).ravel()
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
            ax.loglog(ns[ok], err[ok], style, color=colour, ms=4, label=f"{basis} modes")
            missing = ns[~ok]
            if len(missing):
                ax.plot(missing, np.full(len(missing), ax.get_ylim()[1] if ok.any() else 1.0), "x",
                        color=colour, label=f"{basis}: no value")
        ax.set_title(f"{key}\nexact {exact:.10g}", fontsize=8)
        ax.set_xlabel("modes per rod and plane N")
        ax.set_ylabel("relative error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[len(wanted):]:
        ax.set_visible(False)
    fig.suptitle(f"{result.title}: truncated modal model vs exact", fontsize=9)
    return fig


# ---------------------------------------------------------------------------- Campbell
def campbell_data(system, path: str, lo: float, hi: float, points: int = 25, modes=(1, 2),
                  critical=None, progress=None) -> dict:
    """Natural frequencies (exact and N-mode) versus the parameter ``path``.

    Returns
    -------
    dict
        ``x`` (parameter values), ``exact`` (per x: list of [Re s, Im s, kind]),
        ``modal`` (N -> per x: list of [Re s, Im s, kind]), ``critical``
        (exact limits in [lo, hi]), ``errors`` (messages of failed points).
    """
    from .. import impedance
    from ..modal import ModalModel

    xs = _grid(lo, hi, points)
    if critical is None:
        try:
            critical = impedance.critical_values(system, path, lo, hi).critical
        except Exception as err:  # drawn without the limit, and said so
            critical = []
            crit_error = f"{type(err).__name__}: {err}"
        else:
            crit_error = ""
    else:
        crit_error = ""
    data = {"path": path, "x": xs.tolist(), "exact": [], "modal": {str(n): [] for n in modes},
            "critical": list(critical), "errors": ([crit_error] if crit_error else [])}
    for i, x in enumerate(xs):
        if progress:
            progress(i / len(xs))
        sp = set_parameter(system, path, float(x))
        try:
            fr = impedance.natural_frequencies(sp)
            fmax = fr.max_frequency
            data["exact"].append([[r.s.real, r.s.imag, r.kind] for r in fr.roots])
        except Exception as err:
            data["exact"].append([])
            data["errors"].append(f"{path}={x:.4g}: {type(err).__name__}: {err}")
            fmax = None
        for n in modes:
            try:
                roots = ModalModel(sp, n).roots(max_frequency=fmax)
                data["modal"][str(n)].append([[r.s.real, r.s.imag, r.kind] for r in roots])
            except Exception as err:
                data["modal"][str(n)].append([])
                data["errors"].append(f"modal N={n} {path}={x:.4g}: {type(err).__name__}: {err}")
    return data


def plot_campbell(data: dict, title: str = "") -> Figure:
    """Campbell diagram from :func:`campbell_data`."""
    fig = Figure(figsize=(7.5, 5), layout="constrained")
    ax = fig.subplots()
    pts = [(x, s_im, s_re, kind) for x, roots in zip(data["x"], data["exact"]) for s_re, s_im, kind in roots]
    if pts:
        x, f, g, kind = map(np.array, zip(*pts))
        gmax = max(float(np.max(np.abs(g))), 1e-12)
        norm = colors.SymLogNorm(linthresh=gmax * 1e-3, vmin=-gmax, vmax=gmax)
        nut = kind == "nutation"
        sc = ax.scatter(x[~nut], f[~nut], c=g[~nut], cmap="coolwarm", norm=norm, s=14, marker="o",
                        edgecolors="none", label="exact roots (rods)")
        ax.scatter(x[nut], f[nut], c=g[nut], cmap="coolwarm", norm=norm, s=45, marker="D",
                   edgecolors="k", linewidths=0.5, label="exact nutation")
        fig.colorbar(sc, ax=ax, label="growth rate Re s [1/s] (red: growing)")
    styles = {"1": ("C2", "+"), "2": ("C1", "x")}
    for n, per_x in data["modal"].items():
        mp = [(x, s_im) for x, roots in zip(data["x"], per_x) for _, s_im, _ in roots]
        if mp:
            xm, fm = zip(*mp)
            colour, marker = styles.get(n, ("grey", "."))
            ax.scatter(xm, fm, s=18, marker=marker, color=colour, lw=0.8,
                       label=f"modal N={n} (cantilever)")
    for k, c in enumerate(data["critical"]):
        ax.axvline(c, color="k", ls="--", lw=1, label="exact stability limit" if k == 0 else None)
    x = np.asarray(data["x"])
    if data["path"] == "spin_rate":
        ax.plot(x, x, color="grey", lw=0.6, ls=":", label="spin rate W")
    if x.min() > 0 and x.max() / x.min() >= 10:
        ax.set_xscale("log")
    ax.set_xlabel(data["path"])
    ax.set_ylabel("body-frame frequency Im s [rad/s]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"{title}: Campbell diagram" + (f" ({len(data['errors'])} points failed)" if data["errors"] else ""),
                 fontsize=9)
    return fig


# ---------------------------------------------------------------------------- stability map
def map_data(system, x: dict, y: dict, nx: int = 24, ny: int = 18, modes=(1, 2), basis="cantilever",
             progress=None) -> dict:
    """Stability verdicts on a grid of two parameters, exact and N-mode.

    Returns
    -------
    dict
        ``x``, ``y`` (axes), ``exact`` (ny x nx: 1 stable, 0 unstable, None
        failed), ``modal`` (N -> ny x nx), ``margin`` (exact margin, kg m^2).
    """
    from .. import impedance
    from ..modal import ModalModel

    xs, ys = _grid(x["lo"], x["hi"], nx), _grid(y["lo"], y["hi"], ny)
    ex = np.full((ny, nx), np.nan)
    margin = np.full((ny, nx), np.nan)
    mod = {str(n): np.full((ny, nx), np.nan) for n in modes}
    mod_margin = {str(n): np.full((ny, nx), np.nan) for n in modes}
    errors = []
    for j, yv in enumerate(ys):
        if progress:
            progress(j / ny)
        for i, xv in enumerate(xs):
            try:
                sp = set_parameter(set_parameter(system, y["path"], float(yv)), x["path"], float(xv))
            except Exception as err:  # e.g. an inertia violating the triangle inequality
                errors.append(f"{err}")
                continue
            try:
                st = impedance.stability(sp)
                ex[j, i], margin[j, i] = float(st.stable), st.margin
            except Exception as err:
                errors.append(f"exact at ({xv:.4g}, {yv:.4g}): {type(err).__name__}: {err}")
            for n in modes:
                try:
                    st_n = ModalModel(sp, n, basis).stability()
                    mod[str(n)][j, i], mod_margin[str(n)][j, i] = float(st_n.stable), st_n.margin
                except Exception as err:
                    errors.append(f"modal N={n} at ({xv:.4g}, {yv:.4g}): {type(err).__name__}: {err}")

    def clean(a):
        return [[None if not np.isfinite(v) else float(v) for v in row] for row in a]

    return {"x_path": x["path"], "y_path": y["path"], "x": xs.tolist(), "y": ys.tolist(), "exact": clean(ex),
            "margin": clean(margin), "modal": {n: clean(a) for n, a in mod.items()},
            "modal_margin": {n: clean(a) for n, a in mod_margin.items()}, "basis": basis,
            "errors": errors[:20], "n_errors": len(errors)}


def plot_map(data: dict, title: str = "", nominal=None) -> Figure:
    """Stability map from :func:`map_data`; ``nominal`` = (x, y) of the case."""
    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    ax = fig.subplots()
    X, Y = np.meshgrid(data["x"], data["y"])
    arr = lambda a: np.array([[np.nan if v is None else v for v in row] for row in a], dtype=float)  # noqa: E731
    ex = arr(data["exact"])
    em = arr(data["margin"])
    if np.all(np.isfinite(em)) and np.array_equal(ex > 0.5, em > 0):
        # the margin decides the verdict everywhere: fill by its sign (smooth boundary)
        ax.contourf(X, Y, em, levels=[-np.inf, 0.0, np.inf], colors=["#f4d6d6", "#d9ecd9"])
    else:
        ax.contourf(X, Y, np.nan_to_num(ex, nan=0.5), levels=[-0.5, 0.5, 1.5], colors=["#f4d6d6", "#d9ecd9"])
    handles = []
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles += [Patch(color="#d9ecd9", label="exact: stable"), Patch(color="#f4d6d6", label="exact: unstable")]
    def boundary(verdict, margin, **kw):
        """Contour of the margin at 0 where it decides the verdict (smooth), else of the verdict."""
        if not (np.nanmax(verdict) > 0.5 > np.nanmin(verdict)):
            return
        if margin is not None and np.all(np.isfinite(margin)) and np.array_equal(verdict > 0.5, margin > 0):
            ax.contour(X, Y, margin, levels=[0.0], **kw)
        else:
            ax.contour(X, Y, verdict, levels=[0.5], **kw)

    if np.nanmax(ex) > 0.5 > np.nanmin(ex):
        boundary(ex, arr(data["margin"]), colors="k", linewidths=2)
        handles.append(Line2D([], [], color="k", lw=2, label="exact boundary"))
    hatches = {"1": "////", "2": "\\\\\\\\"}
    cols = {"1": "C2", "2": "C1"}
    for n, a in data["modal"].items():
        m = arr(a)
        mm = arr(data.get("modal_margin", {}).get(n, a)) if "modal_margin" in data else None
        if np.nanmax(m) > 0.5 > np.nanmin(m):
            boundary(m, mm, colors=cols.get(n, "grey"), linewidths=1.5, linestyles="--")
            handles.append(Line2D([], [], color=cols.get(n, "grey"), ls="--",
                                  label=f"N={n} {data['basis']} boundary"))
        else:
            handles.append(Line2D([], [], color=cols.get(n, "grey"), ls="--",
                                  label=f"N={n} {data['basis']}: {'stable' if np.nanmin(m) > 0.5 else 'unstable'} everywhere"))
        false = np.where((m > 0.5) & (ex < 0.5), 1.0, 0.0)
        if false.any():
            ax.contourf(X, Y, false, levels=[0.5, 1.5], colors="none", hatches=[hatches.get(n, "..")])
            handles.append(Patch(facecolor="none", edgecolor=cols.get(n, "grey"), hatch=hatches.get(n, ".."),
                                 label=f"false stability, N={n} ({int(false.sum())} grid points)"))
    if nominal is not None:
        ax.plot(*nominal, "k*", ms=12)
        handles.append(Line2D([], [], color="k", marker="*", ls="", ms=10, label="this case"))
    for axis, key in (("x", "x"), ("y", "y")):
        v = np.asarray(data[key])
        if v.min() > 0 and v.max() / v.min() >= 10:
            (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    ax.set_xlabel(data["x_path"])
    ax.set_ylabel(data["y_path"])
    ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.85)
    ax.set_title(f"{title}: stability map" + (f" ({data['n_errors']} grid points failed)" if data["n_errors"]
                                              else ""), fontsize=9)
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
    fig = Figure(figsize=(8.5, 3.0 * max(1, len(runs))), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(1, len(runs)), 1, squeeze=False)).ravel()
    for ax, run in zip(axes, runs):
        label = run["at"] or "nominal"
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
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    axes[-1].set_xlabel("time [s]")
    if not good:
        fig.suptitle(title, fontsize=9)
    else:
        fig.suptitle(f"{title}: exudyn time history vs exact model", fontsize=9)
    return fig
