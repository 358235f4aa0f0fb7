"""Speed of the completeness certificate (issue 11: certified roots in the default band of the six-rod
craft <= 150 ms), side by side with the same solve uncertified and the machine reference workload.

Run:  OMP_NUM_THREADS=1 python benchmarks/bench_certify.py [--repeat 9]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_impedance import reference_workload, six_rod_craft  # noqa: E402

import spinstab.impedance.certify as certify_module  # noqa: E402
from spinstab.impedance import natural_frequencies  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    system = six_rod_craft()
    natural_frequencies(system)
    real = certify_module.certified_solve
    certified, plain = [], []
    try:
        for _ in range(args.repeat):  # alternating, so that both see the same machine load
            certify_module.certified_solve = real
            t = time.perf_counter()
            fr = natural_frequencies(system)
            certified.append(time.perf_counter() - t)
            certify_module.certified_solve = lambda finder, result: result
            t = time.perf_counter()
            natural_frequencies(system)
            plain.append(time.perf_counter() - t)
    finally:
        certify_module.certified_solve = real
    ref = reference_workload()
    c = fr.certificate
    print(f"reference workload: {ref * 1e3:.0f} ms")
    print(f"certified roots, default band ({len(fr.roots)} roots, {c['zeros_counted']} zeros counted, "
          f"{c['evaluations']} evaluations; <= 150 ms): median {statistics.median(certified) * 1e3:.1f} ms, "
          f"min {min(certified) * 1e3:.1f} ms")
    print(f"the same solve without the certificate: median {statistics.median(plain) * 1e3:.1f} ms, "
          f"min {min(plain) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
