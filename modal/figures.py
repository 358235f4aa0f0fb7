"""Figures of the modal model's truncation error (PNG, matplotlib Agg).

``python -m spinstab.modal.figures OUTDIR`` writes

* ``false_stability_radial_booms.png``: margin versus spin rate of
  ``examples/false_stability_radial_booms.toml``, exact and 1, 2 and 4
  non-rotating modes, the false-stability intervals shaded;
* ``convergence_margin_false_stability.png``: the margin's relative error
  versus N for both bases (log-log) at the example's nominal spin rate.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..config import load_system
from .truncation import convergence, false_stability

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "false_stability_radial_booms.toml"


def save_modal_figures(out: Path, example: Path = EXAMPLE) -> list:
    """Write the figures into ``out`` (created); returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    system = load_system(example)
    res = false_stability(system, "spin_rate", 0.3, 3.0, modes=(1, 2, 4), samples=49)
    fig = res.plot(system, samples=60)
    ax = fig.axes[0]
    ax.axvline(system.spin_rate, color="grey", ls=":", lw=1)
    ax.text(system.spin_rate, ax.get_ylim()[1], " nominal", va="top", fontsize=8, color="grey")
    p1 = out / "false_stability_radial_booms.png"
    fig.savefig(p1, dpi=130)
    conv = convergence(system, "margin", modes="1..16")
    p2 = out / "convergence_margin_false_stability.png"
    conv.plot().savefig(p2, dpi=130)
    return [p1, p2]


if __name__ == "__main__":  # pragma: no cover
    for path in save_modal_figures(Path(sys.argv[1] if len(sys.argv) > 1 else "modal/figures")):
        print(path)
