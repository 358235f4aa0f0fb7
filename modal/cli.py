"""Command line of the modal model: ``spinstab convergence``, and the JSON of
``stability`` / ``frequencies`` / ``limit --method modal`` (wired in by
``spinstab.impedance.cli``).

``spinstab convergence CONFIG --quantity margin|critical|nutation --modes 1..16
[--basis cantilever|rotating|both] [--vary PATH --range LO HI] [--json] [--plot FILE]``
prints the N-mode model's value and relative error against the exact
(impedance) model for every N, the observed convergence rate, whether the
approach is monotone and from the stable side, and writes the log-log plot.
"""

from __future__ import annotations

import math

from ..cli import finite_float, int_in, print_json, table
from ..config import load_system
from ..errors import ConfigError
from ..outputs import check_output_file, make_output_parent
from .model import ModalModel
from .truncation import DEFAULT_SAMPLES, QUANTITIES, convergence, critical_values, parse_modes


def modal_stability_json(system, modes: int, basis: str = "cantilever") -> dict:
    """``stability`` JSON of the N-mode model.

    The exact model's contract (method, stable, margin [kg m^2], margin_matrix
    [kg m^2], supercritical_rods) with ``"method": "modal"``, ``"modes"``,
    ``"basis"``.
    """
    out = ModalModel(system, modes, basis).stability().to_dict()
    return {"method": "modal", **out}


def modal_frequencies_json(system, modes: int, basis: str = "cantilever",
                           max_frequency: float | None = None) -> dict:
    """``frequencies`` JSON of the N-mode model.

    The exact model's contract: ``roots`` (each ``s`` [re, im] rad/s,
    ``frequency`` rad/s, ``damping_ratio``, ``kind`` "nutation" | "rod"),
    ``nutation`` (``frequency`` >= 0 rad/s, ``growth_rate`` 1/s or null when
    its sign is not resolved, ``direction`` prograde | retrograde |
    divergent, plus ``growth_rate_bound``, ``resolved``), ``decoupled`` (per
    rod and plane, rad/s) and ``max_frequency``; with ``"method": "modal"``,
    ``"modes"``, ``"basis"``.
    """
    m = ModalModel(system, modes, basis)
    nut = m.nutation(compare_plain=False)
    roots = m.roots(max_frequency, nutation=nut)
    W = system.spin_rate
    if max_frequency is None:
        wr = abs(m.rigid_nutation_root())
        max_frequency = max(3 * W, 2 * wr)
    n = nut.to_dict()
    nutation = {k: n[k] for k in ("frequency", "growth_rate", "direction", "growth_rate_bound",
                                  "resolved")}
    return {"method": "modal", "modes": m.modes, "basis": m.basis,
            "roots": [r.to_dict() for r in roots], "nutation": nutation,
            "decoupled": m.decoupled(), "max_frequency": float(max_frequency)}


def modal_limit_json(system, path: str, lo: float, hi: float, modes: int,
                     basis: str = "cantilever", samples: int = DEFAULT_SAMPLES) -> dict:
    """``limit`` JSON of the N-mode model.

    The exact model's contract (method, parameter, critical, stable_intervals,
    range; SI units of the parameter) plus ``kinds``, ``"modes"``, ``"basis"``.
    """
    return critical_values(system, path, lo, hi, modes, basis, samples).to_dict()


def _cmd_convergence(args) -> int:
    if args.plot:
        check_output_file(args.plot, "--plot")
    modes = parse_modes(args.modes)
    system = load_system(args.config)
    bases = ("cantilever", "rotating") if args.basis == "both" else (args.basis,)
    if args.quantity != "critical" and (args.range is not None or args.vary is not None):
        raise ConfigError("--vary/--range", f"only used with --quantity critical, not "
                          f"{args.quantity}")
    lo = hi = None
    path = args.vary or "spin_rate"
    if args.quantity == "critical":
        if args.range is None:
            raise ConfigError("--range", "--quantity critical needs --range LO HI")
        lo, hi = args.range
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ConfigError("--range", f"needs finite LO < HI, got {lo:g} {hi:g}")
    res = convergence(system, args.quantity, modes, bases, path=path, lo=lo, hi=hi,
                      samples=args.samples)
    if args.plot:
        fig = res.plot()
        fig.savefig(make_output_parent(args.plot), dpi=130)
    if args.json:
        print_json({"config": str(args.config), **res.to_dict()})
        return 0
    unit = {"margin": "kg m^2", "nutation": "rad/s (signed: + prograde)"}.get(
        args.quantity, f"({path})")
    what = {"margin": "margin (smallest eigenvalue of K)", "nutation": "nutation frequency",
            "critical": f"critical {path} in [{lo}, {hi}]"}[args.quantity]
    print(f"{args.config}: {what}, N-mode model vs exact")
    print(f"  exact: {res.exact:.12g} {unit}")
    rows, headers = res.table_rows()
    print(table(rows, headers))
    for b in bases:
        rate = res.rates[b]
        side = res.stable_side[b]
        print(f"  {b}: observed rate " + (f"N^-{rate:.2f}" if rate is not None else "n/a")
              + f", monotone {'yes' if res.monotone[b] else 'no'}"
              + ("" if side is None else f", from the stable side {'yes' if side else 'no'}"))
    if args.plot:
        print(f"  plot: {args.plot}")
    return 0


def register(sub):
    """Add ``convergence`` to the ``spinstab`` command line."""
    p = sub.add_parser("convergence", help="N-mode model vs exact: error table and log-log plot")
    p.add_argument("config", help="TOML system description")
    p.add_argument("--quantity", choices=QUANTITIES, default="margin",
                   help="margin (kg m^2), critical (a parameter's stability boundary) or "
                        "nutation (frequency); default margin")
    p.add_argument("--modes", default="1..16", metavar="N",
                   help="mode counts: 'A..B', a comma list or one integer (default 1..16)")
    p.add_argument("--basis", choices=("cantilever", "rotating", "both"), default="both",
                   help="assumed-mode basis (default both)")
    p.add_argument("--vary", metavar="PATH", default=None,
                   help="critical only: parameter path (default spin_rate)")
    p.add_argument("--range", nargs=2, type=finite_float, metavar=("LO", "HI"), default=None,
                   help="critical only: parameter range searched")
    p.add_argument("--samples", type=int_in(3, 10000, "each sample is a full solve"), default=DEFAULT_SAMPLES,
                   help=f"critical only: scan points of the range (default {DEFAULT_SAMPLES})")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.add_argument("--plot", metavar="FILE", default=None, help="write the log-log error plot (PNG)")
    p.set_defaults(func=_cmd_convergence)
