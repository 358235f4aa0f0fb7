"""Command-line commands of the exact model: stability, frequencies, limit, campbell, figures.

``--method modal --modes N [--basis cantilever|rotating]`` hands the same
question to the truncated modal model (``spinstab.modal``), with the same
JSON contract plus ``"modes"``.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

from ..cli import finite_float, fmt_signed, int_in, positive_float, print_json, table
from ..config import load_system
from ..errors import ConfigError
from ..outputs import check_output_dir, check_output_file, make_output_parent

#: Largest scan of ``limit --points`` and ``campbell --points`` (each point is
#: one full solve; 10000 already takes minutes).
MAX_POINTS = 10000
#: Largest ``--modes`` of ``frequencies`` and ``limit`` with ``--method modal``:
#: the all-roots search grows as N^2.5 (SciSpin-1: 32 modes 2.7 s, 64 modes
#: 7.6 s, 100 modes 23 s, 200 modes past 120 s) and ``limit`` solves at every
#: scan point.
MAX_FREQUENCY_MODES = 64
#: Largest ``--modes`` otherwise (the modal model's own bound).
MAX_MODES = 200
from . import critical_values, natural_frequencies, stability


def _add_method(p):
    p.add_argument("--method", choices=("impedance", "modal"), default="impedance",
                   help="exact impedance model (default) or the N-mode truncated model")
    p.add_argument("--modes", type=int_in(1, MAX_MODES), default=None,
                   help=f"modal: modes per rod and bending plane (default 4, at most {MAX_MODES}; "
                        f"frequencies: at most {MAX_FREQUENCY_MODES})")
    p.add_argument("--basis", choices=("cantilever", "rotating"), default=None,
                   help="modal: assumed-mode basis (default: non-rotating cantilever modes)")


def _modal(name):
    try:
        module = importlib.import_module("spinstab.modal")
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise ConfigError("--method", "the modal model is not available in this installation") from None


def _check_method(args, max_modes: int = MAX_MODES):
    """Refuse --modes/--basis without --method modal; fill in the modal defaults."""
    if args.method != "modal":
        for flag, value in (("--modes", args.modes), ("--basis", args.basis)):
            if value is not None:
                raise ConfigError(flag, "is a setting of the modal model: add --method modal, or drop "
                                  f"{flag} (the exact impedance model has no modes)")
        return
    if args.modes is None:
        args.modes = 4
    if args.basis is None:
        args.basis = "cantilever"
    if args.modes > max_modes:
        raise ConfigError("--modes", f"at most {max_modes} for this command, got {args.modes} (its cost "
                          f"grows as N^2.5 to N^3 per solve and it solves many times); stability accepts "
                          f"up to {MAX_MODES}")


def _cmd_stability(args):
    _check_method(args)
    system = load_system(args.config)
    if args.method == "modal":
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
    _check_method(args, MAX_FREQUENCY_MODES)
    system = load_system(args.config)
    if args.method == "modal":
        out = _modal("modal_frequencies_json")(system, args.modes, args.basis, args.max_frequency)
    else:
        out = natural_frequencies(system, args.max_frequency).to_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"{args.config}: natural frequencies, body frame ({out['method']})")
    def num(v, fmt):  # no "-0.000e+00" for a value that rounds to zero
        return "unresolved" if v is None else fmt_signed(v, fmt)

    rows = [(num(r["frequency"], ".10g"), num(r["s"][0] if r["s"] else None, ".4e"),
             num(r.get("damping_ratio"), ".3e"), r["kind"]) for r in out["roots"]]
    print(table(rows, ["frequency [rad/s]", "growth rate [1/s]", "damping ratio", "kind"]))
    n = out["nutation"]
    print(f"nutation: {num(n['frequency'], '.10g')} rad/s, growth rate {num(n['growth_rate'], '.4e')} 1/s"
          + (f", {n['direction']}" if "direction" in n else ""))
    if n.get("in_band") is False:
        print(f"  (the nutation lies above the band asked for, 0..{out['max_frequency']:g} rad/s: "
              "not among the roots listed)")
    if n.get("ambiguous"):
        print("  ambiguous (another hub mode of the same kind could carry the name); candidates: "
              + ", ".join(f"{c[1]:.8g} rad/s (growth {c[0]:.3e})" for c in n.get("candidates", [])))
    for g in out.get("growing_rod_modes", []):
        print(f"growing rod mode {g['s'][1]:.8g} rad/s, growth rate {g['s'][0]:.4e} 1/s "
              f"(supercritical axial rod(s) {', '.join(str(i) for i in g['rods'])})")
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
    _check_method(args, MAX_FREQUENCY_MODES)
    lo, hi = args.range
    if args.method == "modal" and args.points < 3:
        raise ConfigError("--points", f"the modal model's scan needs >= 3 points, got {args.points}")
    system = load_system(args.config)
    if args.method == "modal":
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

    lo, hi = args.range
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ConfigError("--range", f"needs 0 < LO < HI (spin rates, rad/s), got {lo!r}, {hi!r}")
    if args.plot:
        check_output_file(args.plot, "--plot")
    system = load_system(args.config)
    speeds = np.linspace(lo, hi, args.points)
    result = campbell(system, speeds, args.max_frequency)
    critical = []
    if args.plot:
        critical = critical_values(system, "spin_rate", lo, hi).critical
        import matplotlib.pyplot as plt

        from ..derived import axial_critical_spin_rates
        fig = result.plot(critical=critical, rod_critical=axial_critical_spin_rates(system))
        fig.savefig(make_output_parent(args.plot), dpi=150, bbox_inches="tight")
        plt.close(fig)
    out = result.to_dict()
    for g in result.gaps:
        print(f"spinstab: warning: spin rate {g['value']:.8g} rad/s not solved (a gap in the sweep): "
              f"{g['reason']}", file=sys.stderr)
    if args.json:
        print_json(out)
        return 0
    print(f"{args.config}: Campbell diagram, {args.points} spin rates in [{lo:g}, {hi:g}] rad/s "
          f"({result.full_solves} solved from scratch, {result.window_solve_count} with refused roots re-solved on "
          f"certified frequency windows, the others continued)")
    rows = [(f"{w:.6g}", len(rs), f"{n.frequency:.8g}", f"{n.growth_rate:.4e}", n.direction)
            for w, rs, n in zip(result.spin_rates, result.roots, result.nutation)]
    print(table(rows, ["spin rate [rad/s]", "roots", "nutation [rad/s]", "growth rate [1/s]", "direction"]))
    certs = out.get("certificates") or []
    if certs:
        ok = sum(c["certified"] for c in certs)
        print(f"full solves certified complete (argument principle): {ok} of {len(certs)}"
              + "".join(f"; {c['spin_rate']:.6g} rad/s: {c['zeros_counted']} counted, {c['roots_found']} found"
                        for c in certs if not c["certified"]))
    wins = [w for ws in result.window_solves for w in ws["windows"]]
    if wins:
        print(f"frequency windows certified complete (argument principle): {sum(w['certified'] for w in wins)} "
              f"of {len(wins)}")
    if args.plot:
        print(f"plot: {args.plot}" + (f" (stability limits {', '.join(f'{c:.8g}' for c in critical)} rad/s)"
                                      if critical else ""))
    return 0


def _cmd_figures(args):
    from .figures import save_kulla_figures

    check_output_dir(args.out, "--out")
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
    p.add_argument("--max-frequency", type=positive_float, default=None, metavar="W",
                   help="upper end of the band, rad/s (finite, > 0; default max(3 spin, 2 rigid nutation))")
    p.add_argument("--json", action="store_true")
    _add_method(p)
    p.set_defaults(func=_cmd_frequencies)

    p = sub.add_parser("limit", help="critical values of a parameter and the stable intervals")
    p.add_argument("config")
    p.add_argument("--vary", required=True, metavar="PATH", help="parameter path, e.g. spin_rate")
    p.add_argument("--range", required=True, nargs=2, type=finite_float, metavar=("LO", "HI"))
    p.add_argument("--points", type=int_in(2, MAX_POINTS, "each point is a full solve"), default=41,
                   help=f"scan points before refinement (default 41; 2 to {MAX_POINTS}, modal >= 3)")
    p.add_argument("--json", action="store_true")
    _add_method(p)
    p.set_defaults(func=_cmd_limit)

    p = sub.add_parser("campbell", help="natural frequencies versus spin rate (exact model), table and plot")
    p.add_argument("config")
    p.add_argument("--range", required=True, nargs=2, type=finite_float, metavar=("LO", "HI"),
                   help="spin rates, rad/s")
    p.add_argument("--points", type=int_in(2, MAX_POINTS, "each point is a full solve"), default=50,
                   help=f"spin rates (default 50; 2 to {MAX_POINTS})")
    p.add_argument("--max-frequency", type=positive_float, default=None, metavar="W",
                   help="band, rad/s (default: that of the highest spin rate)")
    p.add_argument("--plot", metavar="PNG", help="save the Campbell diagram (coloured by growth rate; "
                   "png, pdf, svg, ...; a missing folder is created)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_campbell)

    p = sub.add_parser("figures", help="Kulla's Figs. 4-7 as PNG")
    p.add_argument("--out", required=True, metavar="DIR")
    p.set_defaults(func=_cmd_figures)
