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


@pytest.fixture
def write_toml(tmp_path):
    """Write a TOML text to a file and return its path."""
    def _write(text, name="case.toml"):
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write
