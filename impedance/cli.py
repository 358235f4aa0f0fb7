"""Command-line commands of the exact model: stability, frequencies, limit, campbell, figures.

``--method modal --modes N [--basis cantilever|rotating]`` hands the same
question to the truncated modal model (``spinstab.modal``), with the same
JSON contract plus ``"modes"``.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from ..cli import print_json, table
from ..config import load_system
from ..errors import ConfigError
from . import critical_values, natural_frequencies, stability


def _add_method(p):
    p.add_argument("--method", choices=("impedance", "modal"), default="impedance",
                   help="exact impedance model (default) or the N-mode truncated model")
    p.add_argument("--modes", type=int, default=4, help="modal: modes per rod and bending plane (default 4)")
    p.add_argument("--basis", choices=("cantilever", "rotating"), default="cantilever",
                   help="modal: assumed-mode basis (default: non-rotating cantilever modes)")


def _modal(name):
    try:
        module = importlib.import_module("spinstab.modal")
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise ConfigError("--method", "the modal model is not available in this installation") from None


def _check_modes(args):
    if args.modes < 1:
        raise ConfigError("--modes", f"must be >= 1, got {args.modes}")


def _cmd_stability(args):
    system = load_system(args.config)
    if args.method == "modal":
        _check_modes(args)
        out = _modal("modal_stability_json")(system, args.modes, args.basis)
    else:
        out = stability(system).to_dict()
    if args.json:
        print_json(out)
        return 0
    K = out["margin_matrix"]
    print(f"{args.config}: {'STABLE' if out['stable'] else 'UNSTABLE'} ({out['method']}"
          + (f", {out['modes']} modes" if "modes" in out else "") + ")")
    print(f"  margin (smallest eigenvalue of K) = {out['margin']:.10g} kg m^2")
    print(f"  K = [[{K[0][0]:.10g}, {K[0][1]:.10g}], [{K[1][0]:.10g}, {K[1][1]:.10g}]] kg m^2")
    if out["supercritical_rods"]:
        print(f"  supercritical axial rods (spin above their first bending frequency): "
              f"{out['supercritical_rods']}")
    return 0


def _cmd_frequencies(args):
    system = load_system(args.config)
    if args.max_frequency is not None and not args.max_frequency > 0:
        raise ConfigError("--max-frequency", f"must be > 0, got {args.max_frequency}")
    if args.method == "modal":
        _check_modes(args)
        out = _modal("modal_frequencies_json")(system, args.modes, args.basis, args.max_frequency)
    else:
        out = natural_frequencies(system, args.max_frequency).to_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"{args.config}: natural frequencies, body frame ({out['method']})")
    def num(v, fmt):
        return "unresolved" if v is None else format(v, fmt)

    rows = [(num(r["frequency"], ".10g"), num(r["s"][0] if r["s"] else None, ".4e"),
             num(r.get("damping_ratio"), ".3e"), r["kind"]) for r in out["roots"]]
    print(table(rows, ["frequency [rad/s]", "growth rate [1/s]", "damping ratio", "kind"]))
    n = out["nutation"]
    print(f"nutation: {num(n['frequency'], '.10g')} rad/s, growth rate {num(n['growth_rate'], '.4e')} 1/s"
          + (f", {n['direction']}" if "direction" in n else ""))
    if out.get("decoupled"):
        print("decoupled rod frequencies (poles of det A), rad/s:")
        for d in out["decoupled"]:
            print(f"  rod {d['rod']} {d['plane']:>10}: " + ", ".join(f"{f:.8g}" for f in d["frequencies"]))
    c = out.get("certificate")
    if c:
        print(f"certificate: {c['zeros_counted']} zeros counted (argument principle), {c['roots_found']} accounted "
              f"for ({c['decoupled_modes']} decoupled modes; {c['counting']}): "
              f"{'certified complete' if c['certified'] else 'NOT certified'}, {c['evaluations']} evaluations"
              + (f"; added {len(c['located'])} root(s) the scan had missed" if c["located"] else "")
              + (f"; {len(c['above_band'])} zero(s) just above the band (Im s up to {c['region']['im'][1]:.6g})"
                 if c["above_band"] else ""))
    return 0


def _cmd_limit(args):
    system = load_system(args.config)
    lo, hi = args.range
    if args.method == "modal":
        _check_modes(args)
        out = _modal("modal_limit_json")(system, args.vary, lo, hi, args.modes, args.basis,
                                         samples=args.points)
    else:
        out = critical_values(system, args.vary, lo, hi, points=args.points).to_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"{args.config}: {args.vary} in [{lo:g}, {hi:g}] ({out['method']})")
    print("  critical values: " + (", ".join(f"{c:.12g}" for c in out["critical"]) or "none"))
    print("  stable intervals: " + (", ".join(f"[{a:.12g}, {b:.12g}]" for a, b in out["stable_intervals"])
                                    or "none"))
    return 0


def _cmd_campbell(args):
    import numpy as np

    from . import campbell

    system = load_system(args.config)
    lo, hi = args.range
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ConfigError("--range", f"needs 0 < LO < HI (spin rates, rad/s), got {lo!r}, {hi!r}")
    if args.points < 2:
        raise ConfigError("--points", f"must be >= 2, got {args.points}")
    if args.max_frequency is not None and not args.max_frequency > 0:
        raise ConfigError("--max-frequency", f"must be > 0, got {args.max_frequency}")
    speeds = np.linspace(lo, hi, args.points)
    result = campbell(system, speeds, args.max_frequency)
    critical = []
    if args.plot:
        critical = critical_values(system, "spin_rate", lo, hi).critical
        import matplotlib.pyplot as plt
        fig = result.plot(critical=critical)
        fig.savefig(args.plot, dpi=150, bbox_inches="tight")
        plt.close(fig)
    out = result.to_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"{args.config}: Campbell diagram, {args.points} spin rates in [{lo:g}, {hi:g}] rad/s "
          f"({result.full_solves} solved from scratch, the others continued)")
    rows = [(f"{w:.6g}", len(rs), f"{n.frequency:.8g}", f"{n.growth_rate:.4e}", n.direction)
            for w, rs, n in zip(result.spin_rates, result.roots, result.nutation)]
    print(table(rows, ["spin rate [rad/s]", "roots", "nutation [rad/s]", "growth rate [1/s]", "direction"]))
    certs = out.get("certificates") or []
    if certs:
        ok = sum(c["certified"] for c in certs)
        print(f"full solves certified complete (argument principle): {ok} of {len(certs)}"
              + "".join(f"; {c['spin_rate']:.6g} rad/s: {c['zeros_counted']} counted, {c['roots_found']} found"
                        for c in certs if not c["certified"]))
    if args.plot:
        print(f"plot: {args.plot}" + (f" (stability limits {', '.join(f'{c:.8g}' for c in critical)} rad/s)"
                                      if critical else ""))
    return 0


def _cmd_figures(args):
    from .figures import save_kulla_figures

    for path in save_kulla_figures(Path(args.out)):
        print(path)
    return 0


def register(sub):
    p = sub.add_parser("stability", help="zero-frequency stability: margin matrix K, verdict")
    p.add_argument("config")
    p.add_argument("--json", action="store_true")
    _add_method(p)
    p.set_defaults(func=_cmd_stability)

    p = sub.add_parser("frequencies", help="natural frequencies (roots of det A), nutation mode, poles")
    p.add_argument("config")
    p.add_argument("--max-frequency", type=float, default=None, metavar="W",
                   help="upper end of the band, rad/s (default max(3 spin, 2 rigid nutation))")
    p.add_argument("--json", action="store_true")
    _add_method(p)
    p.set_defaults(func=_cmd_frequencies)

    p = sub.add_parser("limit", help="critical values of a parameter and the stable intervals")
    p.add_argument("config")
    p.add_argument("--vary", required=True, metavar="PATH", help="parameter path, e.g. spin_rate")
    p.add_argument("--range", required=True, nargs=2, type=float, metavar=("LO", "HI"))
    p.add_argument("--points", type=int, default=41, help="scan points before refinement (default 41)")
    p.add_argument("--json", action="store_true")
    _add_method(p)
    p.set_defaults(func=_cmd_limit)

    p = sub.add_parser("campbell", help="natural frequencies versus spin rate (exact model), table and plot")
    p.add_argument("config")
    p.add_argument("--range", required=True, nargs=2, type=float, metavar=("LO", "HI"), help="spin rates, rad/s")
    p.add_argument("--points", type=int, default=50, help="spin rates (default 50)")
    p.add_argument("--max-frequency", type=float, default=None, metavar="W",
                   help="band, rad/s (default: that of the highest spin rate)")
    p.add_argument("--plot", metavar="PNG", help="save the Campbell diagram (coloured by growth rate)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_campbell)

    p = sub.add_parser("figures", help="Kulla's Figs. 4-7 as PNG")
    p.add_argument("--out", required=True, metavar="DIR")
    p.set_defaults(func=_cmd_figures)
