"""Kulla's figures 4-7, recomputed (matplotlib, no display needed).

* Fig. 4: stability boundaries of the two axial-rod models of Kulla's Ref. 1
  (eq. 31, Model 1, continuous; eq. 34, Model 2, dotted).
* Fig. 5-7: the parameter plots of Z1, Z8 (radial rod, eq. 17 at
  omega = 0) and Z9 (axial rod, eq. 26b) for m = 0 versus eps for several
  rho.

Reading of Fig. 4's axes (the scan has no figure, only its caption): the
abscissa is the spin-to-frequency ratio ``W^2 / omega^2`` in [0, 1)
(omega = omega_n of Model 1's springs, omega_1 of Model 2's rods), the
ordinate the critical ``C/A - 1`` (stable above each curve), one curve per
inertia ratio R (R1 = R2 = R), rho = 0 for Model 2. Both models are then
exactly proportional to R, and they meet at W^2/omega^2 -> 0 (C/A - 1 = R,
the rigid criterion I3 > I1) and diverge together at W^2/omega^2 -> 1 (the
spring or rod becomes supercritical, unstable for every C/A).

Figures are built with :class:`matplotlib.figure.Figure` (Agg canvas), so no
pyplot state or display is involved.
"""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.figure import Figure

from .closed_forms import (INV_BETA1_4, cable_z1, cable_z8, kulla_axial_z, model1_critical_c_over_a,
                           model2_critical_c_over_a)

#: Default inertia ratios R of Fig. 4.
FIG4_R = (0.05, 0.1, 0.2, 0.3)
#: rho values of Fig. 5 and 6 (radial rods; rho > 0 for Z1).
RADIAL_RHOS = (0.1, 0.2, 0.5, 1.0, 2.0)
#: rho values of Fig. 7 (axial rods).
AXIAL_RHOS = (0.0, 0.5, 1.0, 2.0)
#: eps range of Fig. 5 and 6.
RADIAL_EPS = (1e-4, 1e2)
#: Upper eps of Fig. 7 (the lower end is just above the pole at 1/beta1^4).
AXIAL_EPS_MAX = 1e2

_CITE = "Kulla, Dynamics of Spinning Bodies Containing Elastic Rods"


def fig4_data(r_values=FIG4_R, rho: float = 0.0, points: int = 200):
    """Boundaries of Fig. 4: critical C/A - 1 versus W^2/omega^2.

    Parameters
    ----------
    r_values : sequence of float
        Inertia ratios R (R1 of eq. 31 = R2 of eq. 33).
    rho : float
        r / l of Model 2's rods.
    points : int
        Samples of W^2/omega^2 in [0, 0.98].

    Returns
    -------
    x : ndarray, shape (points,)
        W^2 / omega^2 (omega_n for Model 1, omega_1 for Model 2).
    model1, model2 : ndarray, shape (len(r_values), points)
        Critical C/A - 1 of eq. 31 and eq. 34 (stable above).
    """
    x = np.linspace(0.0, 0.98, int(points))
    r = np.asarray(r_values, dtype=float)[:, None]
    m1 = model1_critical_c_over_a(r, x[None, :]) - 1.0
    m2 = model2_critical_c_over_a(r, rho, x[None, :]) - 1.0
    return x, m1, m2


def radial_z_data(eps, rhos=RADIAL_RHOS):
    """Z1 and Z8 of a radial rod without tip mass at omega = 0 (Fig. 5, 6).

    Parameters
    ----------
    eps : array_like, shape (n,)
        EI / (W^2 mu l^4).
    rhos : sequence of float
        r / l (> 0).

    Returns
    -------
    z1, z8 : ndarray, shape (len(rhos), n)
    """
    from .radial import RadialRodSolver

    eps = np.asarray(eps, dtype=float)
    z1 = np.empty((len(rhos), eps.size))
    z8 = np.empty_like(z1)
    for i, rho in enumerate(rhos):
        for k, e in enumerate(eps):
            Z = RadialRodSolver(e, rho, 0.0).z_integrals(0.0)
            z1[i, k], z8[i, k] = Z[0].real, Z[7].real
    return z1, z8


def axial_z9_data(eps, rhos=AXIAL_RHOS):
    """Z9 of an axial rod without tip mass at omega = 0 (eq. 26b, Fig. 7).

    Returns
    -------
    ndarray, shape (len(rhos), len(eps))
    """
    eps = np.asarray(eps, dtype=float)
    return np.array([kulla_axial_z(eps, rho)[0] for rho in rhos])


def figure4(r_values=FIG4_R, rho: float = 0.0, points: int = 200) -> Figure:
    """Fig. 4: eq. 31 (Model 1, continuous) and eq. 34 (Model 2, dotted).

    Returns
    -------
    matplotlib.figure.Figure
    """
    x, m1, m2 = fig4_data(r_values, rho, points)
    fig = Figure(figsize=(8.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    for k, r in enumerate(r_values):
        line, = ax.plot(x, m1[k], "-", label=f"R = {r:g}, Model 1 (eq. 31)")
        ax.plot(x, m2[k], ":", color=line.get_color(), lw=2, label=f"R = {r:g}, Model 2 (eq. 34)")
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(0.0, min(1.5, 1.05 * float(np.nanmax(np.r_[m1[:, -1], m2[:, -1]]))))
    ax.axvline(1.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"$\bar\Omega_3^2/\omega^2$  ($\omega = \omega_n$ Model 1, $\omega_1$ Model 2)")
    ax.set_ylabel(r"critical $C/A - 1$ (stable above)")
    ax.set_title(f"Fig. 4: axial-rod stability limits, eq. 31 (—) and eq. 34 (···), "
                 f"rho = {rho:g}\n{_CITE}", fontsize=9)
    ax.text(0.02, 0.97, f"eq. 33/34 with 1/beta1^4 = {INV_BETA1_4:.6f} (scan: 0.0807)",
            transform=ax.transAxes, va="top", fontsize=7)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    ax.grid(alpha=0.3)
    return fig


def _z_figure(number, name, eps, values, rhos, limits=None, pole=None, marks=()) -> Figure:
    fig = Figure(figsize=(9.0, 4.8), layout="constrained")
    ax = fig.add_subplot()
    for k, rho in enumerate(rhos):
        line, = ax.loglog(eps, values[k], label=f"rho = {rho:g}")
        if limits is not None:
            ax.plot([eps[0]], [limits[k]], "<", color=line.get_color(), ms=7)
    if limits is not None:
        ax.plot([], [], "<", color="k", label="eq. 27 (cable, eps = 0)")
    if pole is not None:
        ax.axvline(pole, color="0.5", ls="--", lw=0.8, label=f"pole eps = 1/beta1^4 = {pole:.6f}")
    for k, (label, e, v) in enumerate(marks):
        if np.isfinite(v) and v > 0:
            ax.plot([e], [v], marker="*", ls="", ms=12, mec="k", mew=0.6, color=f"C{(k + 5) % 10}", label=label)
    ax.set_xlabel(r"$\varepsilon = EI/(\bar\Omega_3^2 \mu l^4)$")
    ax.set_ylabel(f"${name}$ (m = 0, $\\omega$ = 0)")
    ax.set_title(f"Fig. {number}: parameter plot of the coefficients {name.replace('_', '')}\n{_CITE}",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return fig


def case_marks(marks):
    """Z values at the (eps, rho) of given rods, for the stars of Figs. 5-7.

    Parameters
    ----------
    marks : sequence of dict
        ``{"label", "kind" ("radial"/"axial"), "eps", "rho"}``, Kulla's
        eps = EI/(W^2 mu l^4) and rho = r/l of one rod of a craft.

    Returns
    -------
    radial, axial : list of (label, eps, Z1, Z8), list of (label, eps, Z9)
        Z at omega = 0 and m = 0 (the figures' curves; a tip mass is not
        included), NaN where the rod's eps is outside what the solvers accept.
    """
    from .radial import RadialRodSolver

    radial, axial = [], []
    for m in marks or ():
        label, e, rho = m["label"] + f" (eps {m['eps']:.3g}, rho {m['rho']:.3g})", float(m["eps"]), float(m["rho"])
        try:
            if m["kind"] == "radial":
                Z = RadialRodSolver(e, rho, 0.0).z_integrals(0.0)
                radial.append((label, e, float(Z[0].real), float(Z[7].real)))
            else:
                axial.append((label, e, float(kulla_axial_z(np.array([e]), rho)[0][0])))
        except Exception:  # a mark that cannot be computed is left out of the figure, not guessed
            continue
    return radial, axial


def figures_5_to_7(points: int = 41, marks=None):
    """Fig. 5 (Z1), 6 (Z8) and 7 (Z9) as three Figures.

    Parameters
    ----------
    points : int
        Samples of eps per curve (log-spaced).
    marks : sequence of dict, optional
        Rods of crafts to mark with a star at their (eps, rho) (see :func:`case_marks`).

    Returns
    -------
    tuple of 3 matplotlib.figure.Figure
    """
    eps_r = np.logspace(np.log10(RADIAL_EPS[0]), np.log10(RADIAL_EPS[1]), int(points))
    z1, z8 = radial_z_data(eps_r)
    rhos = np.asarray(RADIAL_RHOS)
    rad, axi = case_marks(marks)
    f5 = _z_figure(5, "Z_1", eps_r, z1, RADIAL_RHOS, limits=cable_z1(rhos), marks=[(m[0], m[1], m[2]) for m in rad])
    f6 = _z_figure(6, "Z_8", eps_r, z8, RADIAL_RHOS, limits=cable_z8(rhos), marks=[(m[0], m[1], m[3]) for m in rad])
    # dense near the pole: eps = pole (1 + d), d log-spaced
    eps_a = INV_BETA1_4 * (1.0 + np.logspace(-2.0, np.log10(AXIAL_EPS_MAX / INV_BETA1_4 - 1.0), int(points)))
    f7 = _z_figure(7, "Z_9", eps_a, axial_z9_data(eps_a), AXIAL_RHOS, pole=INV_BETA1_4, marks=axi)
    return f5, f6, f7


def save_kulla_figures(out_dir, points: int | None = None, marks=None) -> list[pathlib.Path]:
    """Write fig4.png .. fig7.png (Kulla's Fig. 4-7) into ``out_dir``.

    Parameters
    ----------
    out_dir : str or path-like
        Created if missing.
    points : int, optional
        Samples per curve (default: 200 for Fig. 4, 41 for Fig. 5-7); a
        small value gives a quick draft.
    marks : sequence of dict, optional
        Rods to mark on Figs. 5-7 (:func:`case_marks`).

    Returns
    -------
    list of pathlib.Path
        The four files, in order.
    """
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = [figure4(points=points or 200), *figures_5_to_7(points or 41, marks)]
    paths = []
    for number, fig in zip(range(4, 8), figs):
        path = out / f"fig{number}.png"
        fig.savefig(path, dpi=120, bbox_inches="tight")
        paths.append(path)
    return paths
