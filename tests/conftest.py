import os

# BLAS threads fight each other on this shared 2-core machine (a batched solve ran 400x
# slower with the default thread count): pin them before numpy is imported.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def six_rod_craft():
    """The six-rod craft of benchmarks/bench_impedance.py (four radial booms with tip masses, two axial)."""
    import sys
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_impedance import six_rod_craft as craft
    return craft()


def scispin(spin_rate=1.0, damping=0.0, momentum=0.0):
    """SciSpin-1 of issue 11: an oblate hub, four 20 m wire-like radial booms with 0.3 kg probes
    (eps = 2.5e-4 at 1 rad/s) and a 4 m axial magnetometer boom with a 1.5 kg tip; ``damping`` (s) on
    every rod, an optional wheel of ``momentum`` (N m s). A craft nobody had tuned the code to."""
    from spinstab import Body, Rod, Rotor, System

    radial = dict(length=20.0, mass_per_length=0.05, bending_stiffness=2.0, root=1.0, tip_mass=0.3,
                  damping=damping)
    rods = tuple(Rod("radial", azimuth_deg=a, **radial) for a in (0.0, 180.0, 90.0, 270.0))
    rods += (Rod("axial", 4.0, 0.8, 300.0, root=0.9, direction="+3", tip_mass=1.5, damping=damping),)
    rotors = (Rotor(momentum),) if momentum else ()
    return System(spin_rate, Body(450.0, (380.0, 380.0, 420.0)), rods, rotors=rotors, name="SciSpin-1")


@pytest.fixture
def write_toml(tmp_path):
    """Write a TOML text to a file and return its path."""
    def _write(text, name="case.toml"):
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write
