"""Sweeps that finish (issue 11): trial points stay in the band, a failing step falls back to a
full solve, a value that still fails is a gap with its reason; bad sweep arguments are input
errors (exit 2)."""

import json

import numpy as np
import pytest

from spinstab import Body, Rod, System
from spinstab.cli import main
from spinstab.config import system_to_toml
from spinstab.errors import ConfigError, NumericalError
from spinstab.impedance import campbell, natural_frequencies, track_roots
import spinstab.impedance.roots as roots_mod

from conftest import scispin


def test_scispin_low_speed_campbell_finishes_with_the_single_speed_roots(tmp_path):
    # issue 11: exit 3 "radial rod not resolved with 1080 Chebyshev coefficients (... |s/W| up
    # to 128)": a secant trial point at ~32 rad/s for a 3 rad/s band
    system = scispin(1.0)
    speeds = np.linspace(0.25, 0.4, 20)
    res = campbell(system, speeds, max_frequency=3.0)
    assert res.gaps == [] and len(res.spin_rates) == 20
    for k in (0, 7, 19):
        ref = natural_frequencies(system.replace(spin_rate=speeds[k]), max_frequency=3.0)
        got = np.array([r.s for r in res.roots[k]])
        exp = np.array([r.s for r in ref.roots])
        # the same roots as the certified single-speed solve (before the decoupled frequencies
        # covered the band, the fourth radial poles near 2.9 rad/s were unknown and the roots
        # beside them missing, swept and single-speed alike)
        assert ref.certificate["certified"]
        assert got.size == exp.size
        assert all(np.abs(exp - x).min() <= 1e-8 * abs(x) for x in got)
        assert res.nutation[k].frequency == pytest.approx(ref.nutation.frequency, rel=1e-9)


def test_secant_does_not_evaluate_outside_its_bound():
    seen = []

    def f(s, idx):  # root at 50j: the iterates head there
        seen.extend(np.abs(s))
        return s - 50j

    s, ok = roots_mod._secant(f, np.array([1j]), np.array([1.1j]), bound=6.0)
    assert not ok[0] and max(seen) <= 6.0 * 1.0 + 1e-12
    s, ok = roots_mod._secant(f, np.array([1j]), np.array([1.1j]))
    assert ok[0] and s[0] == pytest.approx(50j)


def test_a_value_that_cannot_be_solved_becomes_a_gap_and_the_sweep_goes_on(monkeypatch):
    system = scispin(1.0)
    speeds = np.linspace(0.9, 1.1, 5)
    real_solve = roots_mod.RootFinder.solve

    def failing(self):
        if abs(self.W - speeds[2]) < 1e-12:
            raise NumericalError("made to fail at this speed")
        return real_solve(self)

    real_step = roots_mod._Tracker._step

    def refusing(self, system, x, lenient=False, partial=False):
        return None if abs(x - speeds[2]) < 1e-12 else real_step(self, system, x, lenient, partial)

    monkeypatch.setattr(roots_mod.RootFinder, "solve", failing)
    monkeypatch.setattr(roots_mod._Tracker, "_step", refusing)
    res = campbell(system, speeds, max_frequency=3.0)
    (gap,) = res.gaps
    assert gap["value"] == speeds[2]
    # the solver's reason, then the band the sweep asked for, in rad/s and in units of W
    assert gap["reason"].startswith("made to fail at this speed [band asked for at this value: "
                                    "Im s up to 3 rad/s = 3 W (W = 1 rad/s)")
    assert list(res.spin_rates) == list(speeds[[0, 1, 3, 4]])
    assert res.to_dict()["gaps"][0]["value"] == speeds[2]


def test_every_value_failing_is_numerical_trouble(monkeypatch):
    def failing(self):
        raise NumericalError("made to fail")

    monkeypatch.setattr(roots_mod.RootFinder, "solve", failing)
    with pytest.raises(NumericalError, match="no value of spin_rate could be solved"):
        campbell(scispin(1.0), [0.9, 1.0], max_frequency=3.0)


SMALL = System(1.0, Body(300.0, (200.0, 200.0, 260.0)),
               tuple(Rod("radial", 5.0, 0.2, 50.0, root=1.0, azimuth_deg=a) for a in (0.0, 180.0)))


@pytest.mark.parametrize("values", [[], [1.0, np.nan], [1.0, np.inf], [1.0, 1.2, 1.1], [[1.0, 2.0]], ["a"]])
def test_bad_sweep_values_are_input_errors(values):
    with pytest.raises(ConfigError):
        campbell(SMALL, values)
    with pytest.raises(ConfigError):
        track_roots(SMALL, "spin_rate", values)


@pytest.mark.parametrize("band", [0.0, -1.0, np.inf, np.nan])
def test_bad_band_is_an_input_error(band):
    with pytest.raises(ConfigError):
        campbell(SMALL, [1.0, 1.1], max_frequency=band)
    with pytest.raises(ConfigError):
        track_roots(SMALL, "spin_rate", [1.0, 1.1], max_frequency=band)


def test_unknown_path_and_bad_check_every_are_input_errors():
    with pytest.raises(ConfigError):
        track_roots(SMALL, "rods[7].length", [1.0, 2.0])
    with pytest.raises(ConfigError):
        track_roots(SMALL, "no_such_key", [1.0, 2.0])
    with pytest.raises(ConfigError):
        campbell(SMALL, [1.0, 1.1], check_every=0)


def test_campbell_cli_gap_is_a_warning_with_exit_0(tmp_path, monkeypatch, capsys):
    path = tmp_path / "small.toml"
    path.write_text(system_to_toml(SMALL))
    real_solve = roots_mod.RootFinder.solve

    def failing(self):
        if abs(self.W - 1.05) < 1e-12:
            raise NumericalError("made to fail at 1.05")
        return real_solve(self)

    monkeypatch.setattr(roots_mod.RootFinder, "solve", failing)
    monkeypatch.setattr(roots_mod._Tracker, "_step", lambda self, sy, x, lenient=False, partial=False: None)
    rc = main(["campbell", str(path), "--range", "1.0", "1.1", "--points", "3", "--json"])
    out = capsys.readouterr()
    assert rc in (0, None)
    data = json.loads(out.out)
    assert [g["value"] for g in data["gaps"]] == [1.05]
    assert data["gaps"][0]["reason"].startswith("made to fail at 1.05 [band asked for at this value")
    assert "warning" in out.err and "1.05" in out.err


def _same_roots(a, b):
    miss = 0
    for ra, rb in zip(a.roots, b.roots):
        A = np.array([r.s for r in ra])
        miss += sum(int(np.abs(A - x.s).min() > 1e-7 * abs(x.s)) for x in rb)
    nut = max(abs(complex(x.growth_rate, x.frequency) - complex(y.growth_rate, y.frequency))
              for x, y in zip(a.nutation, b.nutation))
    return miss, nut


def test_scispin_continued_sweep_equals_solving_every_speed_from_scratch():
    # wire-like booms: roots hugging poles of four equal rods that move with W (the first step
    # after a full solve predicted with its pole; a second pole 10x farther than the factored
    # one not probed)
    system = scispin(1.0)
    speeds = np.linspace(0.3, 0.6, 12)
    cont = campbell(system, speeds, max_frequency=3.0)
    scratch = campbell(system, speeds, max_frequency=3.0, check_every=1)
    missing, nut = _same_roots(cont, scratch)
    assert missing == 0 and nut <= 1e-9
    assert cont.full_solves < len(speeds)


@pytest.mark.slow
def test_scispin_100_speed_sweep_equals_solving_every_speed_from_scratch():
    system = scispin(1.0)
    speeds = np.linspace(0.3, 2.0, 100)
    cont = campbell(system, speeds, max_frequency=3.0)
    scratch = campbell(system, speeds, max_frequency=3.0, check_every=1)
    missing, nut = _same_roots(cont, scratch)
    assert missing == 0 and nut <= 1e-9


@pytest.mark.slow
def test_wire_booms_with_heavy_probes_sweep_finishes_and_equals_solving_every_speed():
    # four 40 m wire booms (0.02 kg/m, EI 0.8 N m^2) with 3 kg probes (3.75 rod masses), 0.5-2
    # rad/s: eps 6.25e-5 -> 3.9e-6 with a root tension of 4.4 mu l^2 W^2. A coefficient ladder
    # started from another request's count had climbed into round-off and refused the rod:
    # the sweep aborted (the band's solve at 2 rad/s) or left 0.5 rad/s a gap
    rods = tuple(Rod("radial", 40.0, 0.02, 0.8, root=1.0, azimuth_deg=a, tip_mass=3.0) for a in (0, 90, 180, 270))
    system = System(1.0, Body(500.0, (400.0, 400.0, 450.0)), rods, name="heavy probes")
    speeds = np.linspace(0.5, 2.0, 6)
    cont = campbell(system, speeds)
    assert cont.gaps == []
    scratch = campbell(system, speeds, check_every=1)
    missing, nut = _same_roots(cont, scratch)
    assert missing == 0 and nut <= 1e-9
