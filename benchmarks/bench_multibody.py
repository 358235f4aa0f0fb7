"""Speed of the multibody witness (spinstab.multibody), single-threaded.

Prints medians of repeated runs:

1. wall time per simulated second against cable elements per rod and time
   step, for a four-boom craft (oblate hub, four flexible radial booms,
   eps = 0.0625) and, with the element count, for one boom pair;
2. the wall time needed to get the nutation frequency within 1 % and within
   0.3 % of the exact model (spinstab.impedance), over a ladder of settings
   (elements, step, record length in nutation periods), for the four-boom
   craft and for the harder four-boom wire-boom example
   (examples/false_stability_radial_booms.toml: eps = 2.3e-3, tip masses,
   nutation period 219 s; one run per setting, ``--long-repeats``); the
   target is 0.3 % in under 2 minutes;
3. the wall time of the CI gate case (tests/test_multibody_exact.py's
   flexible-boom test: 4 elements, h = 0.02 s, 40 s simulated).

Usage: ``OMP_NUM_THREADS=1 python benchmarks/bench_multibody.py [--repeats N] [--quick]``
(the thread count is pinned here too, before numpy is imported).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from pathlib import Path  # noqa: E402

from spinstab import Body, Rod, System, load_system  # noqa: E402
from spinstab.cli import table  # noqa: E402
from spinstab.impedance import natural_frequencies  # noqa: E402
from spinstab.multibody import build_model, integrate, simulate  # noqa: E402


def four_boom(n_booms=4, damping=0.02):
    azimuths = (0, 90, 180, 270) if n_booms == 4 else (0, 180)
    rods = tuple(Rod("radial", 5.0, 0.2, 31.25, root=2.5, azimuth_deg=a, damping=damping) for a in azimuths)
    return System(spin_rate=2.0, body=Body(300.0, (200.0, 200.0, 260.0)), rods=rods, name=f"{n_booms}-boom craft")


def median_wall(fn, repeats):
    walls = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), out


def per_simulated_second(system, elements, step, duration, repeats):
    def run():
        model = build_model(system, elements, 0.01)
        return integrate(model, duration, step)
    wall, res = median_wall(run, repeats)
    return wall / duration, res.newton_iterations


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--long-repeats", type=int, default=1, help="repeats of the wire-boom ladder")
    ap.add_argument("--quick", action="store_true", help="fewer settings (smoke run)")
    args = ap.parse_args(argv)
    R = args.repeats

    print("1. wall time per simulated second (median of %d runs, 10 s simulated)" % R)
    rows = []
    grid_n = (2, 4, 8) if args.quick else (2, 4, 8, 16)
    grid_h = (0.02, 0.01) if args.quick else (0.02, 0.01, 0.005)
    base = None
    for booms in (2, 4):
        system = four_boom(booms)
        for n in grid_n:
            for h in grid_h:
                if booms == 2 and h != 0.01:
                    continue
                w, nit = per_simulated_second(system, n, h, 10.0, R)
                if booms == 4 and n == 4 and h == 0.02:
                    base = w
                rows.append((booms, n, h, f"{1e3 * w:.0f}", f"{1e3 * w * h:.2f}", f"{nit:.2f}"))
    print(table(rows, ["booms", "elements", "step [s]", "ms per sim. s", "ms per step", "Newton it./step"]))
    if base:
        print(f"   (ratios to 4 booms, 4 elements, h = 0.02 s: "
              + ", ".join(f"{r[1]} el h={r[2]}: {float(r[3]) / (1e3 * base):.2f}" for r in rows if r[0] == 4) + ")")

    def ladder_table(system, ladder, repeats, title):
        print(f"\n2. wall time to reach 1 % and 0.3 % on the nutation frequency: {title}")
        exact = natural_frequencies(system).nutation.frequency
        period = 2 * math.pi / exact
        rows, best = [], {}
        for entry in ladder:
            n, h, periods = entry[:3]
            grading = entry[3] if len(entry) > 3 else None
            wall, res = median_wall(lambda: simulate(system, duration=periods * period, elements=n, step=h,
                                                     grading=grading), repeats)
            err = res.nutation.frequency / exact - 1
            rows.append((n, res.settings["grading"][0] if res.settings["grading"] else 1.0,
                         f"{res.step:.4g}", periods, f"{periods * period:.1f}", f"{err:+.2e}",
                         f"{res.nutation.frequency_uncertainty / exact:.1e}", f"{wall:.2f}"))
            for target in (1e-2, 3e-3):
                if abs(err) < target and (target not in best or wall < best[target][0]):
                    best[target] = (wall, n, res.step, periods)
        print(f"   exact nutation frequency {exact:.10g} rad/s (period {period:.3f} s); "
              f"median of {repeats} run(s)")
        print(table([(r[0], f"{r[1]:.2f}") + r[2:] for r in rows],
                    ["elements", "grading", "step [s]", "periods", "simulated [s]", "error", "rel. uncertainty",
                     "wall [s]"]))
        for target, label in ((1e-2, "1 %"), (3e-3, "0.3 %")):
            if target in best:
                w, n, h, p = best[target]
                print(f"   {label}: {w:.2f} s wall ({n} elements, h = {h:.4g} s, {p} periods)")
            else:
                print(f"   {label}: not reached by the ladder")
        return exact

    system = four_boom(4)
    ladder = [(2, 0.04, 1.5), (2, 0.02, 1.5), (3, 0.04, 1.5), (3, 0.02, 2.0), (4, 0.04, 1.5), (4, 0.02, 2.0),
              (4, 0.02, 5.0), (8, 0.01, 5.0), (4, None, 12.0)]
    if args.quick:
        ladder = ladder[:2] + ladder[4:6]
    exact = ladder_table(system, ladder, R, "four-boom craft (eps = 0.0625)")
    if not args.quick:
        wire = load_system(Path(__file__).resolve().parents[1] / "examples" / "false_stability_radial_booms.toml")
        ladder_table(wire, [(8, None, 1.0), (13, None, 1.0), (16, None, 1.0), (13, None, 1.5),
                            (24, None, 1.0, 1.0), (13, 0.0226, 1.0)],
                     args.long_repeats, "wire-boom example (eps = 2.3e-3; default step and grading unless given)")

    print("\n3. CI gate case (4 elements, h = 0.02 s, 40 s simulated)")
    wall, res = median_wall(lambda: simulate(system, duration=40.0, elements=4, step=0.02), R)
    print(f"   {wall:.2f} s wall (median of {R}); frequency error {res.nutation.frequency / exact - 1:+.2e}")


if __name__ == "__main__":
    main()
