"""Exact-model edge cases (issue 14's items inside impedance/): the real cause in every message,
the band respected, a bare hub answered."""

import warnings

import numpy as np
import pytest

from spinstab import Body, Rod, System
from spinstab.cli import main
from spinstab.config import system_to_toml
from spinstab.errors import NumericalError
from spinstab.impedance import natural_frequencies, nutation, stability
from spinstab.impedance.axial import cantilever_eigenvalues

from conftest import EXAMPLES
from spinstab import load_system


def critical_axial_craft():
    lam = cantilever_eigenvalues(0.0, 1)[0]
    W = float(np.sqrt(lam ** 4 * 1.0 / (1.0 * 2.0 ** 4)))  # first bending frequency of the rod
    return System(W, Body(500.0, (400.0, 400.0, 600.0)), (Rod("axial", 2.0, 1.0, 1.0, root=0.5),))


def test_axial_rod_exactly_at_its_critical_spin_is_named(tmp_path):
    system = critical_axial_craft()
    with pytest.raises(NumericalError, match="axial rod 0 at its static stability limit"):
        stability(system)
    path = tmp_path / "crit.toml"
    path.write_text(system_to_toml(system))
    assert main(["stability", str(path)]) == 3


@pytest.mark.parametrize("inertia, expected", [((400.0, 400.0, 400.0), 0.0), ((400.0, 400.0, 500.0), 0.25)])
def test_rigid_hub_nutation_is_the_closed_form(inertia, expected):
    # (I3 - I1)/I1 W for a symmetric rigid body; 0 for I1 = I2 = I3 (every axis a spin axis)
    system = System(1.0, Body(500.0, inertia))
    res = natural_frequencies(system)
    assert res.nutation.frequency == pytest.approx(expected, abs=1e-14)
    assert len(res.roots) == 1 and res.roots[0].kind == "nutation"
    assert nutation(system).frequency == pytest.approx(expected, abs=1e-14)
    if expected == 0.0:
        assert res.nutation.direction == "neutral"


def test_band_is_respected_and_an_out_of_band_nutation_marked():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    res = natural_frequencies(system, max_frequency=1e-9)
    assert all(r.frequency <= 1e-9 for r in res.roots)
    assert res.nutation.frequency == pytest.approx(0.0559186781, rel=1e-8)
    assert res.to_dict()["nutation"]["in_band"] is False


def test_heavy_tip_mass_message_names_the_tip_mass_not_eps():
    rods = tuple(Rod("radial", 6.0, 1.0, 400.0, root=1.0, tip_mass=1000.0, azimuth_deg=a) for a in (0.0, 180.0))
    system = System(1.0, Body(500.0, (400.0, 400.0, 600.0)), rods)
    with pytest.raises(NumericalError) as err:
        natural_frequencies(system)
    msg = str(err.value)
    assert "tip mass is" in msg and "rods 0, 1" in msg and "eps >= 1e-08 is supported" not in msg


def test_very_short_rod_message_names_its_length():
    system = System(1.0, Body(500.0, (400.0, 400.0, 600.0)), (Rod("radial", 1e-9, 1.0, 400.0, root=1.0),))
    with pytest.raises(NumericalError, match="shorter than its root radius"):
        natural_frequencies(system)


def test_no_floating_point_warnings_reach_the_user():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        natural_frequencies(system)
        nutation(system)
