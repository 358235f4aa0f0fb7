"""Speed of the exact impedance model on a six-rod craft (issue targets in brackets).

Run:  OMP_NUM_THREADS=1 python benchmarks/bench_impedance.py [--repeat 7]

Prints the median (and min) of repeated runs of: a margin evaluation (<= 5 ms), the nutation
root alone (<= 5 ms; and its time against the N = 8 modal model's on every bundled example,
ratio >= 5), SciSpin-1's 100-speed Campbell sweep over 0.3-2 rad/s (<= 2 s; the first sweep of
the craft in the process, and repeated),
the critical spin rate to 1e-10 (<= 30 ms), the certified roots in the default band (<= 150 ms) and the
three lowest (band to 5% above the third; <= 50 ms), a 100-speed Campbell sweep (<= 1 s; continued, and
for reference every speed from scratch), and rotating-cantilever frequencies to 1e-9
beside pybmodes (optional; >= 10x faster than pybmodes at its default accuracy) when it
is installed: errors against the Hodges-Rutkowski / Wright table, spinstab's n vs 2n
coefficients, the pybmodes mesh needed for 1e-6 and the time ratios.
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
from spinstab.impedance import ImpedanceModel, campbell, critical_values, natural_frequencies, nutation  # noqa: E402
from spinstab.modal import ModalModel  # noqa: E402
from spinstab.impedance.radial import RadialRodSolver  # noqa: E402
from spinstab.literature import ROTATING_CANTILEVER_TABLE  # noqa: E402


def six_rod_craft() -> System:
    radial = dict(length=5.0, mass_per_length=0.25, bending_stiffness=30.0, root=0.8, tip_mass=0.2,
                  damping=0.01)
    axial = dict(length=2.0, mass_per_length=0.5, bending_stiffness=400.0, tip_mass=0.1, damping=0.01)
    rods = tuple(Rod("radial", azimuth_deg=a, **radial) for a in (0.0, 90.0, 180.0, 270.0)) + (
        Rod("axial", root=0.6, direction="+3", **axial), Rod("axial", root=-0.6, direction="-3", **axial))
    return System(spin_rate=1.5, body=Body(300.0, (250.0, 260.0, 230.0)), rods=rods, name="six-rod craft")


def scispin() -> System:
    """SciSpin-1 (issue 11): four 20 m wire-like radial booms with probes (eps 2.5e-4 at 1 rad/s), an axial boom."""
    radial = dict(length=20.0, mass_per_length=0.05, bending_stiffness=2.0, root=1.0, tip_mass=0.3)
    rods = tuple(Rod("radial", azimuth_deg=a, **radial) for a in (0.0, 180.0, 90.0, 270.0))
    rods += (Rod("axial", 4.0, 0.8, 300.0, root=0.9, direction="+3", tip_mass=1.5),)
    return System(spin_rate=1.0, body=Body(450.0, (380.0, 380.0, 420.0)), rods=rods, name="SciSpin-1")


def reference_workload(repeat=5):
    """Seconds for a fixed LAPACK workload (min of repeats): the machine's speed at the time."""
    a = np.random.default_rng(0).standard_normal((13, 24, 24)) + 0j
    b = np.ones((13, 24, 2), dtype=complex)
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(1000):
            np.linalg.solve(a, b)
        best = min(best, time.perf_counter() - t)
    return best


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
    rows.append(("critical spin rate to 1e-10", med, mn, 30e-3))

    med, mn, fr = timeit(lambda: natural_frequencies(system, max_frequency=None), max(3, args.repeat // 2))
    rows.append((f"certified roots in the default band ({len(fr.roots)} roots, "
                 f"{fr.certificate['zeros_counted']} counted)", med, mn, 150e-3))
    # the "three lowest roots": the band up to 5% above the third
    band3 = 1.05 * sorted(r.frequency for r in fr.roots)[2]
    med, mn, fr3 = timeit(lambda: natural_frequencies(system, max_frequency=band3), max(3, args.repeat // 2))
    rows.append((f"three lowest roots (band {band3:.3g} rad/s, {len(fr3.roots)} roots)", med, mn, 50e-3))

    speeds = np.linspace(0.2, 3.0, 100)

    def sweep():
        return [ImpedanceModel(set_parameter(system, "spin_rate", w)).margin_matrix() for w in speeds]

    med, mn, _ = timeit(sweep, 3)
    rows.append(("100-speed sweep of the margin matrix", med, mn, 1.0))
    med, mn, camp = timeit(lambda: campbell(system, speeds), 3)
    rows.append((f"100-speed Campbell sweep ({camp.full_solves} full solves)", med, mn, 1.0))
    med1, mn1, scratch = timeit(lambda: campbell(system, speeds, check_every=1), 1)
    rows.append(("100-speed Campbell sweep, every speed from scratch", med1, mn1, None))

    med, mn, nut = timeit(lambda: nutation(system), args.repeat)
    rows.append(("nutation root alone, impedance.nutation()", med, mn, 5e-3))
    sci = scispin()
    sci_speeds = np.linspace(0.3, 2.0, 100)
    # the first sweep of this craft in the process fills the booms' caches (modal expansions,
    # verified coefficient counts: ~0.4 s); a repeated sweep (e.g. a report's second figure) not
    med, mn, sc = timeit(lambda: campbell(sci, sci_speeds, max_frequency=3.0), 1)
    rows.append((f"SciSpin-1 100-speed Campbell 0.3-2 ({sc.full_solves} full, {sc.window_solve_count} windowed, "
                 f"{len(sc.gaps)} gaps), first",
                 med, mn, 2.0))
    med, mn, _ = timeit(lambda: campbell(sci, sci_speeds, max_frequency=3.0), 3)
    rows.append(("SciSpin-1 100-speed Campbell, repeated (caches filled)", med, mn, 2.0))

    def cantilever():
        out = []
        for lam in (1.0, 4.0, 12.0):
            out.append(RadialRodSolver(1 / lam ** 2, 0.0, 0.0).decoupled("meridian", 3) * lam)
        return out

    med, mn, _ = timeit(cantilever, args.repeat)
    rows.append(("rotating cantilever, 3 speeds x 3 flap freqs", med, mn, None))

    print(f"six-rod craft, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, median of repeats; "
          f"machine reference (1000 batched solves of 13 complex 24x24 systems): {1e3 * reference_workload():.0f} ms "
          "(it varied 93-160 ms on this shared machine: timings scale with it)")
    print(f"{'quantity':48s} {'median [ms]':>12s} {'min [ms]':>10s} {'target [ms]':>12s} {'ratio':>7s}")
    for name, med, mn, target in rows:
        t = f"{1e3 * target:12.1f}" if target else f"{'-':>12s}"
        r = f"{med / target:7.2f}" if target else f"{'-':>7s}"
        print(f"{name:48s} {1e3 * med:12.2f} {1e3 * mn:10.2f} {t} {r}")
    print(f"critical spin rates: {lim.critical}; nutation {fr.nutation.frequency:.10g} rad/s")
    # the continued sweep against the from-scratch one: roots of the latter missing in the
    # former (1e-7), and roots per speed (the scan can miss one of a tight pair next to a pole)
    missing = sum(int(np.min(np.abs(np.array([r.s for r in a]) - x.s)) > 1e-7 * abs(x.s))
                  for a, b in zip(camp.roots, scratch.roots) for x in b)
    nut = max(abs(complex(a.growth_rate, a.frequency) - complex(b.growth_rate, b.frequency))
              for a, b in zip(camp.nutation, scratch.nutation))
    print(f"Campbell: {sum(map(len, camp.roots))} roots continued, {sum(map(len, scratch.roots))} from scratch; "
          f"from-scratch roots not in the continued sweep: {missing}; nutation: max difference {nut:.1e} rad/s, "
          f"directions {'equal' if [a.direction for a in camp.nutation] == [b.direction for b in scratch.nutation] else 'DIFFER'}")
    nutation_ratios(system, args.repeat)
    rotating_cantilever_comparison(args.repeat)


def nutation_ratios(system, repeat):
    """impedance.nutation() against ModalModel(modes=8, basis="rotating").nutation(), side by side."""
    import glob

    from spinstab import load_system

    here = os.path.dirname(os.path.abspath(__file__))
    crafts = [("six-rod craft", system)] + [
        (os.path.basename(f), load_system(f)) for f in sorted(glob.glob(os.path.join(here, "..", "examples", "*.toml")))]
    print()
    print("nutation root alone: impedance.nutation(system) vs ModalModel(system, 8, 'rotating').nutation() "
          "(median; issue target: ratio >= 5)")
    print(f"{'craft':36s} {'exact [ms]':>11s} {'modal N=8 [ms]':>15s} {'ratio':>7s} {'|s_exact - s_modal|':>20s}")
    for name, sy in crafts:
        te, _, ne = timeit(lambda: nutation(sy), repeat)
        tm, _, nm = timeit(lambda: ModalModel(sy, modes=8, basis="rotating").nutation(compare_plain=False), repeat)
        d = abs(complex(ne.growth_rate, ne.frequency) - complex(nm.growth_rate or 0.0, nm.frequency))
        print(f"{name:36s} {1e3 * te:11.2f} {1e3 * tm:15.2f} {tm / te:7.2f} {d:20.2e}")


#: The literature table (spinstab.literature) at the speeds benchmarked.
CANTILEVER_TABLE = {k: ROTATING_CANTILEVER_TABLE[k] for k in (0, 1, 4, 12)}


def spinstab_cantilever(lam, doubled=False):
    """Flap 1-3 and lag 1 of the uniform rotating cantilever, omega / sqrt(EI/(mu l^4))."""
    eps = 1.0 / lam ** 2 if lam else 1e10  # lambda = 0: a non-rotating rod (eps -> infinity)
    solver = RadialRodSolver(eps, 0.0, 0.0)
    if doubled:  # the self-consistency check: twice the verified number of coefficients
        needed = solver.coefficients_needed
        solver.coefficients_needed = lambda pmax, shift: 2 * needed(pmax, shift)
    unit = np.sqrt(eps)
    return np.concatenate([solver.decoupled("meridian", 3), solver.decoupled("equatorial", 1)]) / unit


def rotating_cantilever_comparison(repeat):
    """spinstab vs the table and vs pybmodes (finite elements), accuracy and speed."""
    speeds = tuple(CANTILEVER_TABLE)
    names = ("flap 1", "flap 2", "flap 3", "lag 1")
    table = {lam: np.array(CANTILEVER_TABLE[lam]) for lam in speeds}

    def run_spinstab():
        return {lam: spinstab_cantilever(lam) for lam in speeds}

    t = time.perf_counter()
    ours = run_spinstab()  # the first call verifies the coefficient counts (cold)
    cold = time.perf_counter() - t
    warm, _, _ = timeit(run_spinstab, repeat)
    doubled = {lam: spinstab_cantilever(lam, doubled=True) for lam in speeds}
    self_diff = max(np.max(np.abs(doubled[lam] / ours[lam] - 1)) for lam in speeds)
    table_err = max(np.max(np.abs(ours[lam] - table[lam])) for lam in speeds)
    identity = max(abs(ours[lam][3] ** 2 - (ours[lam][0] ** 2 - lam ** 2)) / ours[lam][3] ** 2 for lam in speeds)

    print()
    print(f"uniform rotating cantilever, lambda in {speeds}: flap 1-3 + lag 1 "
          "[omega / sqrt(EI/(mu l^4))]")
    print(f"spinstab: max |spinstab - table| = {table_err:.1e} (table has 6 decimals); "
          f"n vs 2n coefficients: max rel. diff {self_diff:.1e}; "
          f"lag^2 = flap1^2 - lambda^2: rel. residual {identity:.1e}")
    try:
        import pybmodes
    except ImportError:
        print("pybmodes not installed: comparison with pybmodes skipped (pip install pybmodes; "
              "it is an optional benchmark dependency, not a spinstab dependency)")
        print(f"spinstab: cold {1e3 * cold:.2f} ms, median {1e3 * warm:.2f} ms for the 4 speeds")
        return
    import sys
    import tempfile

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from pybmodes_uniform import cantilever_frequencies, write_uniform_blade

    default_mesh = 20  # elements of pybmodes' own sample deck 03_rotating_uniform_blade

    with tempfile.TemporaryDirectory() as tmp:
        def solve(n_elements):
            decks = {lam: write_uniform_blade(tmp, float(lam), n_elements) for lam in speeds}

            def run():
                return {lam: np.concatenate(cantilever_frequencies(decks[lam])) for lam in speeds}

            run()  # warm-up (imports, first LAPACK calls)
            med, _, out = timeit(run, max(3, repeat // 2) if n_elements > 80 else repeat)
            err = max(np.max(np.abs(out[lam] / ours[lam] - 1)) for lam in speeds)
            return med, out, err

        med20, fem, err20 = solve(default_mesh)
        print(f"pybmodes {pybmodes.__version__}, {default_mesh} equal elements (its sample deck's mesh), "
              "l = 1 m, mu = 1 kg/m, EI_flap = EI_edge = 1 N m^2, W = lambda rad/s")
        print(f"{'lambda':>6s} {'mode':>7s} {'table':>11s} {'spinstab':>17s} {'spinstab-table':>15s} "
              f"{'pybmodes':>13s} {'pybmodes-table':>15s} {'pyb/spinstab-1':>15s}")
        for lam in speeds:
            for k, name in enumerate(names):
                print(f"{lam:6g} {name:>7s} {table[lam][k]:11.6f} {ours[lam][k]:17.12f} "
                      f"{ours[lam][k] - table[lam][k]:15.1e} {fem[lam][k]:13.8f} "
                      f"{fem[lam][k] - table[lam][k]:15.1e} {fem[lam][k] / ours[lam][k] - 1:15.1e}")

        # smallest uniform mesh with every frequency within 1e-6 of spinstab's
        n6 = None
        for n in range(24, 81, 4):
            med6, _, err6 = solve(n)
            if err6 < 1e-6:
                n6 = n
                break
        med160, _, err160 = solve(160)

    print(f"{'pybmodes mesh':36s} {'max rel. error':>15s} {'median [ms]':>12s} {'pybmodes/spinstab':>18s}")
    rows = [(f"{default_mesh} elements (default)", err20, med20)]
    if n6 is not None:
        rows.append((f"{n6} elements (first within 1e-6)", err6, med6))
    rows.append(("160 elements", err160, med160))
    for name, err, med in rows:
        print(f"{name:36s} {err:15.1e} {1e3 * med:12.2f} {med / warm:18.1f}")
    print(f"spinstab: cold {1e3 * cold:.2f} ms, "
          f"median {1e3 * warm:.2f} ms for the 4 speeds")
    print(f"time(pybmodes, default mesh) / time(spinstab): {med20 / warm:.1f} (median), "
          f"{med20 / cold:.1f} (spinstab cold); issue target >= 10")


if __name__ == "__main__":
    main()
