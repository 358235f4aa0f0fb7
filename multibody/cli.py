"""Command line of the multibody witness: ``spinstab simulate``.

``spinstab simulate CONFIG [--duration T] [--elements N] [--step H]
[--perturbation P] [--json] [--plot FILE]`` integrates the exudyn model of the
craft and prints the fitted nutation; ``--json`` prints one object (SI, body
frame)::

    {"method": "multibody",
     "nutation": {"frequency": f, "growth_rate": g, "frequency_uncertainty": df,
                  "growth_rate_uncertainty": dg, "direction": "prograde" | "retrograde"},
     "stable": true | false | null, "elements": N, "step": H, "duration": T,
     "wall_time": s, "verdict": ..., "message": ..., ...}

A text progress bar goes to the terminal (stderr) unless ``--json`` is given
or stderr is not a terminal.
"""

from __future__ import annotations

import sys
import time

from ..cli import fmt_signed, int_in, positive_float, print_json
from ..config import load_system
from ..errors import ConfigError
from ..outputs import check_output_file, make_output_parent


class ProgressBar:
    """A one-line text progress bar on a stream (default stderr).

    Call the instance with the completed fraction (0..1); :meth:`close`
    ends the line.
    """

    def __init__(self, label: str = "simulating", width: int = 30, stream=None):
        self.label = label
        self.width = width
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.last = -1

    def __call__(self, fraction: float) -> None:
        fraction = min(max(float(fraction), 0.0), 1.0)
        percent = int(100 * fraction)
        if percent == self.last:
            return
        self.last = percent
        filled = int(round(self.width * fraction))
        elapsed = time.perf_counter() - self.start
        eta = elapsed * (1 - fraction) / fraction if fraction > 0 else float("nan")
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {percent:3d}%  {elapsed:6.1f} s elapsed, "
                          f"{eta:6.1f} s to go ")
        self.stream.flush()

    def close(self) -> None:
        if self.last >= 0:
            self.stream.write("\n")
            self.stream.flush()


def _cmd_simulate(args) -> int:
    from . import simulate

    if args.plot:
        check_output_file(args.plot, "--plot")
    system = load_system(args.config)
    duration, step, perturbation = args.duration, args.step, args.perturbation
    bar = None
    if not args.json and sys.stderr.isatty():
        bar = ProgressBar(f"{args.config}")
    try:
        result = simulate(system, duration=duration, elements=args.elements, step=step,
                          perturbation=perturbation, progress=bar, companion=not args.no_companion)
    except ConfigError as err:  # a key of the file (e.g. rotors[0].inertia): name the file
        if err.source is None and err.key.startswith(("rods", "rotors", "body")):
            raise err.with_source(str(args.config)) from None
        raise
    finally:
        if bar is not None:
            bar.close()
    for note in result.notes:
        print(f"spinstab simulate: {note}", file=sys.stderr)
    if args.plot:
        fig = result.plot()
        fig.savefig(make_output_parent(args.plot), dpi=120)
    if args.json:
        out = result.to_dict()
        out["nutation"]["direction"] = result.nutation.direction
        print_json(out)
        return 0
    nf = result.nutation
    print(f"{args.config}: {system.name or '(unnamed)'}: multibody simulation (exudyn)")
    print(f"  {result.elements} elements per rod, step {result.step:.6g} s, {result.duration:.6g} s "
          f"simulated in {result.wall_time:.3g} s wall"
          + (f" (stopped early: {result.stopped})" if result.stopped else ""))
    print(f"  nutation frequency {nf.frequency:.8g} +/- {result.frequency_uncertainty:.2g} rad/s "
          f"(body frame, {nf.direction})")
    print(f"  growth rate        {fmt_signed(nf.growth_rate, '.6g')} +/- {result.growth_rate_uncertainty:.2g} 1/s")
    if result.companion:
        c = result.companion
        df, da = result.discretisation_error[0], result.amplitude_error[0]
        print(f"  frequency uncertainty: fit {nf.frequency_uncertainty:.2g} + discretisation {df:.2g} + "
              f"amplitude {da:.2g} rad/s (companion runs: {c['elements']} elements, step {c['step']:.4g} s, "
              f"{c['frequency']:.8g} rad/s; at half the perturbation {c['half_amplitude_frequency']:.8g} rad/s)")
    else:
        print("  uncertainty: the fit's only (--no-companion: discretisation and amplitude errors not included)")
    verdict = {True: "STABLE (nutation decays)", False: "UNSTABLE (grows)", None: "UNDECIDED"}[result.stable]
    print(f"  verdict: {verdict}: {nf.message}")
    if args.plot:
        print(f"  plot written to {args.plot}")
    return 0


def register(subparsers) -> None:
    """Add ``simulate`` to the ``spinstab`` command line."""
    p = subparsers.add_parser(
        "simulate", help="exudyn time simulation: measured nutation frequency, growth rate, verdict",
        description="Simulate the nonlinear flexible craft in exudyn (rigid hub, ANCF cable rods, "
                    "tip masses, rotors), started in steady spin with a small transverse kick, and "
                    "fit the nutation frequency and growth rate from the hub's body-frame rates.")
    p.add_argument("config", help="TOML system description")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="simulated time in s (default: 12 nutation periods of the exact model, fewer when "
                        "its growth rate decides the verdict sooner, capped at 2e6 element-steps; at most "
                        "5e6 steps)")
    p.add_argument("--elements", type=int_in(1, 256), default=None,
                   help="cable elements per rod (default ceil(0.5/sqrt(eps)) + 2, 4..32, root-graded mesh)")
    p.add_argument("--step", type=positive_float, default=None,
                   help="time step in s (default: 140 steps per period of the fastest relevant motion)")
    p.add_argument("--perturbation", type=positive_float, default=0.01,
                   help="initial transverse rate as a fraction of the spin rate (default 0.01)")
    p.add_argument("--no-companion", action="store_true",
                   help="skip the two companion runs (half the elements, twice the step, at the "
                        "perturbation and at half of it; together about half the cost) whose differences "
                        "are added to the quoted uncertainties")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE", default=None, help="write a plot of the body rates (png, pdf, svg)")
    p.set_defaults(func=_cmd_simulate)
