"""Time per method for the nutation frequency and the critical parameter, at 1e-3 and 1e-6.

Case: comparisons/cases/radial_booms_hub_inertia.toml (four flexible radial booms, limit in the
hub's I3 at W = 2 rad/s). For each method and target relative accuracy:

* impedance (exact): natural_frequencies (nutation) and critical_values(body.inertia[2], rtol)
  (critical); its own accuracy is ~1e-13, so one setting serves both targets;
* modal (cantilever and rotating bases): the smallest N of 1, 2, 4, ... 64 whose error against
  the exact value is below the target, timed at that N (model build + nutation root, or the
  boundary scan along the same range);
* multibody (exudyn): one quick record (3 nutation periods, 8 elements, default step) for the
  nutation; for the critical value two records on the two sides of the limit, the growth rate
  interpolated to zero. Its accuracy is what it reaches (printed), not the target.

Medians of repeated runs (exact and modal: 5, exudyn: 1 run, tens of seconds), with
OMP_NUM_THREADS=1 pinned, printed as seconds and as ratios to the exact model.

    OMP_NUM_THREADS=1 python benchmarks/bench_methods.py [--no-multibody]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from spinstab import set_parameter  # noqa: E402
from spinstab.comparisons import get_case  # noqa: E402
from spinstab.comparisons.harness import _signed  # noqa: E402
from spinstab.impedance import critical_values, natural_frequencies  # noqa: E402
from spinstab.modal import ModalModel  # noqa: E402
from spinstab.modal import critical_values as modal_critical  # noqa: E402

PATH, LO, HI = "body.inertia[2]", 150.0, 480.0
TARGETS = (1e-3, 1e-6)
LEVELS = (1, 2, 4, 8, 16, 32, 64)


def median_time(fn, repeats=5):
    times, value = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), value


def modal_nutation(system, n, basis):
    return ModalModel(system, n, basis).nutation(compare_plain=False).signed_frequency


def modal_crit(system, n, basis):
    res = modal_critical(system, PATH, LO, HI, n, basis)
    return res.critical[0] if res.critical else math.nan


def smallest_n(fn, exact, target):
    for n in LEVELS:
        v = fn(n)
        if abs(v - exact) <= target * abs(exact):
            return n, v
    return None, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-multibody", action="store_true")
    args = ap.parse_args()
    system = get_case("radial_booms_hub_inertia").system
    rows = []

    t_nut, nut = median_time(lambda: natural_frequencies(system).nutation)
    f_exact = _signed(nut)
    t_crit = {}
    for target in TARGETS:
        t_crit[target], res = median_time(lambda: critical_values(system, PATH, LO, HI, rtol=target * 1e-2))
    c_exact = critical_values(system, PATH, LO, HI).critical[0]
    for target in TARGETS:
        rows.append(("nutation frequency", target, "impedance (exact)", "-", t_nut, "~1e-13"))
    for target in TARGETS:
        rows.append(("critical I3", target, "impedance (exact)", "-", t_crit[target], f"{target * 1e-2:.0e} (rtol)"))

    for basis in ("cantilever", "rotating"):
        for target in TARGETS:
            n, _ = smallest_n(lambda n: modal_nutation(system, n, basis), f_exact, target)
            if n is None:
                rows.append(("nutation frequency", target, f"modal {basis}", f"> {LEVELS[-1]}", math.nan, "not reached"))
            else:
                t, v = median_time(lambda: modal_nutation(system, n, basis))
                rows.append(("nutation frequency", target, f"modal {basis}", n, t, f"{abs(v - f_exact) / abs(f_exact):.1e}"))
            n, _ = smallest_n(lambda n: modal_crit(system, n, basis), c_exact, target)
            if n is None:
                rows.append(("critical I3", target, f"modal {basis}", f"> {LEVELS[-1]}", math.nan, "not reached"))
            else:
                t, v = median_time(lambda: modal_crit(system, n, basis), repeats=3)
                rows.append(("critical I3", target, f"modal {basis}", n, t, f"{abs(v - c_exact) / c_exact:.1e}"))

    if not args.no_multibody:
        from spinstab.multibody import simulate

        period = 2 * math.pi / abs(f_exact)
        t0 = time.perf_counter()
        sim = simulate(system, duration=3 * period, elements=8)
        t_mb = time.perf_counter() - t0
        f_mb = sim.nutation.signed_frequency
        rows.append(("nutation frequency", "reachable", "multibody (exudyn)", "8 el", t_mb,
                     f"{abs(f_mb - f_exact) / abs(f_exact):.1e}"))
        t0 = time.perf_counter()
        sides = []
        for C in (162.88, 282.88):
            sp = set_parameter(system, PATH, C)
            nf = natural_frequencies(sp).nutation
            s = simulate(sp, duration=3 * 2 * math.pi / nf.frequency, elements=8)
            sides.append((C, s.nutation.growth_rate))
        (c1, g1), (c2, g2) = sides
        c_mb = c1 - g1 * (c2 - c1) / (g2 - g1)
        t_mbc = time.perf_counter() - t0
        rows.append(("critical I3", "reachable", "multibody (exudyn)", "8 el, 2 runs", t_mbc,
                     f"{abs(c_mb - c_exact) / c_exact:.1e}"))

    base = {("nutation frequency", t): t_nut for t in TARGETS}
    base.update({("critical I3", t): t_crit[t] for t in TARGETS})
    base[("nutation frequency", "reachable")] = t_nut
    base[("critical I3", "reachable")] = t_crit[TARGETS[0]]
    print(f"bench_methods: {datetime.date.today().isoformat()}, {platform.machine()} {os.cpu_count()} cores "
          f"({platform.processor() or platform.uname().machine}), {platform.system()} {platform.release()}, "
          f"Python {platform.python_version()}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}")
    print(f"case radial_booms_hub_inertia: exact nutation {f_exact:.10g} rad/s, critical I3 {c_exact:.10g} kg m^2")
    head = ("quantity", "target", "method", "N / setting", "time [s]", "ratio to exact", "accuracy reached")
    lines = [head]
    for q, target, method, n, t, acc in rows:
        ratio = t / base[(q, target)] if math.isfinite(t) else math.nan
        lines.append((q, target if isinstance(target, str) else f"{target:.0e}", method, str(n),
                      f"{t:.4g}" if math.isfinite(t) else "-", f"{ratio:.3g}" if math.isfinite(ratio) else "-", acc))
    widths = [max(len(str(r[i])) for r in lines) for i in range(len(head))]
    for k, r in enumerate(lines):
        print("  ".join(str(c).rjust(w) for c, w in zip(r, widths)))
        if k == 0:
            print("  ".join("-" * w for w in widths))


if __name__ == "__main__":
    main()
