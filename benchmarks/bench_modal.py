"""Benchmark of the N-mode truncated model (spinstab.modal) against the exact model.

Prints, for each configuration:

* the median time to build the N-mode model and compute the margin, and to
  build it and compute the refined nutation root, versus N (both bases);
* the smallest N (and its time) that reaches 1e-3 and 1e-6 relative error on
  the margin and on the nutation frequency, beside the exact model's time
  for the same quantity (``spinstab.impedance.stability`` /
  ``natural_frequencies``), and the ratio modal / exact;
* with ``--near-limit``: the plain eigenvalues of the full state matrix versus
  the refined nutation root close to the stability limit (the noise the
  refinement removes).

Usage::

    python benchmarks/bench_modal.py [CONFIG ...] [--repeat 7] [--near-limit]

OMP_NUM_THREADS (and the OpenBLAS/MKL equivalents) are pinned to 1 before
numpy is imported: the machine is shared and small matrices are slower with
threads.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from spinstab import load_system, set_parameter  # noqa: E402
from spinstab.impedance import natural_frequencies, stability  # noqa: E402
from spinstab.modal import ModalModel, critical_values  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = [ROOT / "examples" / "prolate_radial_booms.toml",
           ROOT / "examples" / "false_stability_radial_booms.toml",
           ROOT / "examples" / "axial_booms.toml"]
MODES = (1, 2, 3, 4, 6, 8, 12, 16, 24, 32)


def median_time(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def bench(path, repeat):
    system = load_system(path)
    print(f"\n=== {path.name}: {system.name} ===")
    t_ex_margin, ex = median_time(lambda: stability(system), repeat)
    t_ex_nut, exf = median_time(lambda: natural_frequencies(system), max(1, repeat // 3))
    ex_margin, ex_nut = ex.margin, exf.nutation.frequency
    print(f"exact: margin {ex_margin:.12g} kg m^2 in {t_ex_margin * 1e3:.2f} ms; "
          f"nutation {ex_nut:.12g} rad/s in {t_ex_nut * 1e3:.1f} ms (all roots in the band)")
    rows = {}
    for basis in ("cantilever", "rotating"):
        print(f"\n{basis} basis:")
        print(f"{'N':>3} {'states':>7} {'t margin [ms]':>14} {'err margin':>11} "
              f"{'t nutation [ms]':>16} {'err nutation':>13}")
        for n in MODES:
            tm, st = median_time(lambda: ModalModel(system, n, basis).stability(), repeat)
            tn, nu = median_time(lambda: ModalModel(system, n, basis).nutation(compare_plain=False),
                                 repeat)
            em = abs(st.margin - ex_margin) / abs(ex_margin)
            en = abs(nu.frequency - ex_nut) / abs(ex_nut)
            states = 6 + 2 * 2 * n * len(system.rods)
            rows[(basis, n)] = (tm, em, tn, en)
            print(f"{n:3d} {states:7d} {tm * 1e3:14.2f} {em:11.2e} {tn * 1e3:16.2f} {en:13.2e}")
    print("\nmodes and time to reach a relative error (modal time / exact time):")
    for qty, ti, ei, t_ex in (("margin", 0, 1, t_ex_margin), ("nutation", 2, 3, t_ex_nut)):
        for tol in (1e-3, 1e-6):
            for basis in ("cantilever", "rotating"):
                hit = next(((n, rows[(basis, n)]) for n in MODES if rows[(basis, n)][ei] <= tol), None)
                if hit is None:
                    print(f"  {qty:8s} {tol:.0e} {basis:10s}: not reached with N <= {MODES[-1]}")
                else:
                    n, r = hit
                    print(f"  {qty:8s} {tol:.0e} {basis:10s}: N = {n:2d}, {r[ti] * 1e3:8.2f} ms, "
                          f"exact {t_ex * 1e3:8.2f} ms, ratio {r[ti] / t_ex:7.3f}")


def near_limit():
    system = load_system(ROOT / "examples" / "prolate_radial_booms.toml")
    path, n = "rods[*].bending_stiffness", 16
    EIc = critical_values(system, path, 100.0, 300.0, n, samples=5).critical[0]
    print(f"\n=== near the limit: prolate example, {n} cantilever modes, critical EI = {EIc:.12g} ===")
    print(f"{'rel. distance':>13} {'tau [s]':>8} {'margin':>11} {'refined Re s':>13} {'bound':>8} "
          f"{'plain Re s':>11} {'refined Im s':>13} {'direction':>10}")
    for rel in (-1e-8, -1e-6, 1e-6, 1e-8):
        for tau in (0.01, 0.02):
            s = set_parameter(set_parameter(system, path, EIc * (1 + rel)), "rods[*].damping", tau)
            m = ModalModel(s, n)
            nu = m.nutation()
            print(f"{rel:13.0e} {tau:8.2f} {m.stability().margin:11.3e} {nu.s.real:13.5e} "
                  f"{nu.growth_rate_bound:8.1e} {nu.plain_s.real:11.3e} {nu.s.imag:13.6e} "
                  f"{nu.direction:>10}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="*", type=Path, default=DEFAULT)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--near-limit", action="store_true")
    args = ap.parse_args()
    print(f"numpy {np.__version__}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, "
          f"medians of {args.repeat} runs")
    for path in args.config:
        bench(path, args.repeat)
    if args.near_limit:
        near_limit()


if __name__ == "__main__":
    main()
