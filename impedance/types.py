"""Result types of the exact model's root finder.

:class:`NutationMode`, :class:`FrequencyResult`, :class:`CampbellResult`;
:class:`Root` (shared with the modal model) lives in :mod:`spinstab.results`
and is re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..results import Root

__all__ = ["Root", "NutationMode", "FrequencyResult", "CampbellResult"]


@dataclass
class NutationMode:
    """The nutation mode: frequency (rad/s, body frame, >= 0), growth rate (1/s), direction."""

    frequency: float
    growth_rate: float
    #: "prograde" (with the spin), "retrograde", "divergent" (real root), or "neutral"
    #: (zero frequency: a rigid craft with K = 0, e.g. a bare hub with I1 = I2 = I3)
    direction: str
    #: another root could carry the name as well (a veering with a rod mode, or several growing
    #: hub modes beyond the limit with a supercritical rod)
    ambiguous: bool = False
    #: the roots it is ambiguous with, as [Re s, Im s] (the chosen one first); empty if unambiguous
    candidates: list = field(default_factory=list)
    #: False where the nutation lies above the band asked for (it is then not among the roots)
    in_band: bool = True

    def to_dict(self) -> dict:
        d = {"frequency": self.frequency, "growth_rate": self.growth_rate, "direction": self.direction,
             "ambiguous": bool(self.ambiguous)}
        if not self.in_band:
            d["in_band"] = False
        if self.ambiguous:
            d["candidates"] = [[float(c[0]), float(c[1])] for c in self.candidates]
        return d


@dataclass
class FrequencyResult:
    """Natural frequencies in a band, the nutation mode and the decoupled rod frequencies."""

    roots: list
    nutation: NutationMode
    decoupled: list
    max_frequency: float
    method: str = "impedance"
    #: growing roots that are not the nutation (rod modes of supercritical axial rods):
    #: dicts {"s": [Re, Im], "rods": [rod indices]}
    growing_rod_modes: list = field(default_factory=list)
    certificate: dict | None = None  # completeness certificate (certify.py), set by a full solve

    def to_dict(self) -> dict:
        d = {"method": self.method, "roots": [r.to_dict() for r in self.roots],
             "nutation": self.nutation.to_dict(), "decoupled": self.decoupled,
             "max_frequency": self.max_frequency}
        if self.growing_rod_modes:
            d["growing_rod_modes"] = self.growing_rod_modes
        if self.certificate is not None:
            d["certificate"] = self.certificate
        return d


@dataclass
class CampbellResult:
    """Natural frequencies versus spin rate.

    Attributes
    ----------
    spin_rates : ndarray, shape (n,)
        rad/s.
    roots : list of list of Root
        The roots at each spin rate (Im >= 0, ascending).
    nutation : list of NutationMode
    full_solves : int
        Spin rates solved from scratch (the others were continued).
    window_solves : list of dict
        Spin rates where the roots that refused a continuation step were re-solved
        on frequency windows around them, each window certified by the argument
        principle, instead of solving that spin rate from scratch (the other roots
        continued): ``{"spin_rate", "windows": [{"frequency": [lo, hi] rad/s,
        "zeros_counted", "roots_found", "certified", "evaluations"}]}``.
    gaps : list of dict
        Spin rates that could not be solved (neither continued nor from
        scratch), ``{"value": rad/s, "reason": str}``; they are not in
        ``spin_rates``.
    """

    spin_rates: np.ndarray
    roots: list
    nutation: list
    full_solves: int = 0
    method: str = "impedance"
    gaps: list = field(default_factory=list)
    certificates: list | None = None  # per full solve: {"spin_rate", **certificate} (certify.py)
    #: per spin rate where refused roots were re-solved on frequency windows (the other roots
    #: continued) instead of a full solve: {"spin_rate", "windows": [{"frequency": [lo, hi],
    #: "zeros_counted", "roots_found", "certified", "evaluations"}]} (tracking.py)
    window_solves: list = field(default_factory=list)

    def to_dict(self) -> dict:
        out = {"method": self.method, "spin_rates": [float(w) for w in self.spin_rates],
               "roots": [[r.to_dict() for r in rs] for rs in self.roots],
               "nutation": [n.to_dict() for n in self.nutation], "full_solves": self.full_solves,
               "gaps": list(self.gaps)}
        if self.certificates is not None:
            out["certificates"] = self.certificates
        out["window_solve_count"] = self.window_solve_count
        out["window_solves"] = list(self.window_solves)
        return out

    @property
    def window_solve_count(self) -> int:
        """Spin rates where refused roots were re-solved on certified frequency windows."""
        return len(self.window_solves)

    def plot(self, ax=None, critical=(), rod_critical=None):
        """Campbell diagram: frequencies vs spin rate coloured by growth rate; returns the Figure.

        Roots with |Re s| < NEUTRAL_FLOOR |s| (:func:`spinstab.results.growth_classes`: the
        round-off of an undamped root) are drawn hollow grey as neutral, the rule of the
        report's Campbell figure; the others are coloured by Re s (1/s) on its symmetric
        logarithmic scale (:func:`spinstab.results.growth_norm`).

        ``critical``: spin rates of stability limits (rad/s) to mark. ``rod_critical``:
        ``{rod index: spin rate}`` at which axial rods turn supercritical
        (:func:`spinstab.derived.axial_critical_spin_rates`): marked, and the nutation
        line is broken there (K passes through a pole; the mode it governs changes).
        """
        import matplotlib.pyplot as plt

        from ..results import NEUTRAL_FLOOR, growth_classes, growth_norm, label_growth_colorbar

        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 5.4), layout="constrained")
        else:
            fig = ax.figure
        w = np.concatenate([[sr] * len(rs) for sr, rs in zip(self.spin_rates, self.roots)])
        f = np.concatenate([[r.frequency for r in rs] for rs in self.roots])
        g = np.concatenate([[r.growth_rate for r in rs] for rs in self.roots])
        neutral = growth_classes(g, f) == 0
        if neutral.any():
            ax.scatter(w[neutral], f[neutral], s=8, facecolors="none", edgecolors="0.45", lw=0.6,
                       label=f"neutral (|Re s| < {NEUTRAL_FLOOR:g} |s|)")
        if (~neutral).any():
            sc = ax.scatter(w[~neutral], f[~neutral], c=g[~neutral], cmap="coolwarm", norm=growth_norm(g[~neutral]),
                            s=8)
            label_growth_colorbar(fig.colorbar(sc, ax=ax, label="growth rate Re s [1/s] (symmetric log scale)"))
        speeds = np.asarray(self.spin_rates, dtype=float)
        nut = np.array([n.frequency for n in self.nutation])
        inside = sorted((wc, i) for i, wc in (rod_critical or {}).items() if speeds.min() < wc < speeds.max())
        if inside:  # a gap in the line between the two speeds on either side of each rod's critical spin
            cut = np.searchsorted(speeds, [wc for wc, _ in inside])
            speeds = np.insert(speeds, cut, np.nan)
            nut = np.insert(nut, cut, np.nan)
        ax.plot(speeds, nut, "k-", lw=0.8, label="nutation")
        for i, wc in enumerate(critical):
            ax.axvline(wc, color="k", ls="--", lw=0.8, label="stability limit" if i == 0 else None)
        for wc, i in inside:
            ax.axvline(wc, color="C2", ls=":", lw=1.0, label=f"axial rod {i} critical spin ({wc:.4g} rad/s)")
        ax.set_xlabel("spin rate W [rad/s]")
        ax.set_ylabel("body-frame frequency [rad/s]")
        ax.set_title("Campbell diagram (exact impedance model)")
        # below the axes, outside the data
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8, frameon=False)
        return fig

