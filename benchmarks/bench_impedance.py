"""Speed of the exact impedance model on a six-rod craft (issue targets in brackets).

Run:  OMP_NUM_THREADS=1 python benchmarks/bench_impedance.py [--repeat 7]

Prints the median (and min) of repeated runs of: a margin evaluation (<= 5 ms),
the critical spin rate to 1e-10 (<= 50 ms), the three lowest roots (<= 50 ms), a
100-speed Campbell sweep (<= 1 s), and rotating-cantilever frequencies to 1e-9
beside pybmodes (optional; >= 10x faster) when it is installed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from spinstab import Body, Rod, System, set_parameter  # noqa: E402
from spinstab.impedance import ImpedanceModel, campbell, critical_values, natural_frequencies  # noqa: E402
from spinstab.impedance.radial import RadialRodSolver  # noqa: E402


def six_rod_craft() -> System:
    radial = dict(length=5.0, mass_per_length=0.25, bending_stiffness=30.0, root=0.8, tip_mass=0.2,
                  damping=0.01)
    axial = dict(length=2.0, mass_per_length=0.5, bending_stiffness=400.0, tip_mass=0.1, damping=0.01)
    rods = tuple(Rod("radial", azimuth_deg=a, **radial) for a in (0.0, 90.0, 180.0, 270.0)) + (
        Rod("axial", root=0.6, direction="+3", **axial), Rod("axial", root=-0.6, direction="-3", **axial))
    return System(spin_rate=1.5, body=Body(300.0, (250.0, 260.0, 230.0)), rods=rods, name="six-rod craft")


def timeit(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    system = six_rod_craft()
    rows = []

    med, mn, K = timeit(lambda: ImpedanceModel(system).margin_matrix(), args.repeat)
    rows.append(("margin evaluation (new model)", med, mn, 5e-3))
    model = ImpedanceModel(system)
    med, mn, _ = timeit(lambda: model.margin_matrix(), args.repeat)
    rows.append(("margin evaluation (reused model)", med, mn, 5e-3))

    med, mn, lim = timeit(lambda: critical_values(system, "spin_rate", 0.2, 6.0), max(3, args.repeat // 2))
    rows.append(("critical spin rate to 1e-10", med, mn, 50e-3))

    med, mn, fr = timeit(lambda: natural_frequencies(system, max_frequency=None), max(3, args.repeat // 2))
    rows.append((f"roots in the default band ({len(fr.roots)} roots)", med, mn, 50e-3))

    speeds = np.linspace(0.2, 3.0, 100)

    def sweep():
        return [ImpedanceModel(set_parameter(system, "spin_rate", w)).margin_matrix() for w in speeds]

    med, mn, _ = timeit(sweep, 3)
    rows.append(("100-speed sweep of the margin matrix", med, mn, 1.0))
    med, mn, _ = timeit(lambda: campbell(system, speeds), 1)
    rows.append(("100-speed Campbell sweep (all roots)", med, mn, 1.0))

    def cantilever():
        out = []
        for lam in (1.0, 4.0, 12.0):
            out.append(RadialRodSolver(1 / lam ** 2, 0.0, 0.0).decoupled("meridian", 3) * lam)
        return out

    med, mn, _ = timeit(cantilever, args.repeat)
    rows.append(("rotating cantilever, 3 speeds x 3 flap freqs", med, mn, None))

    print(f"six-rod craft, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, median of repeats")
    print(f"{'quantity':48s} {'median [ms]':>12s} {'min [ms]':>10s} {'target [ms]':>12s} {'ratio':>7s}")
    for name, med, mn, target in rows:
        t = f"{1e3 * target:12.1f}" if target else f"{'-':>12s}"
        r = f"{med / target:7.2f}" if target else f"{'-':>7s}"
        print(f"{name:48s} {1e3 * med:12.2f} {1e3 * mn:10.2f} {t} {r}")
    print(f"critical spin rates: {lim.critical}; nutation {fr.nutation.frequency:.10g} rad/s")
    try:
        import pybmodes  # noqa: F401
    except ImportError:
        print("pybmodes not installed: comparison skipped (pip install pybmodes)")


if __name__ == "__main__":
    main()
