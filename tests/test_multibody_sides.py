"""Where the exudyn witness runs beyond a limit, how long its record is, and what an
undecided record is called (the exact model is the reference of every number here).

dual_spin and nonsymmetric_axial_* have two limits close together: between them the
nutation pair is real (divergence), past the second one the craft is unstable only
through its energy sink, by a growth rate a record cannot resolve reliably (dual_spin at
the old mirror point R = 66.7 N m s: 5.4e-7 1/s; exudyn's fit read decay there).
"""

import math

import numpy as np
import pytest

from spinstab.comparisons.cases import load_case
from spinstab.comparisons.harness import (DIVERGENT_EFOLDS, SIDE_CANDIDATES, beyond_limit, compare,
                                          multibody_duration)
from spinstab.comparisons.methods import ImpedanceMethod, MultibodyMethod
from spinstab.impedance import critical_values
from spinstab.multibody import fit_nutation
from spinstab.paths import get_parameter, set_parameter

CASES = "comparisons/cases"


def _nearest_limit(case):
    cr = case.settings["critical"]
    x0 = get_parameter(case.system, cr["path"])
    values = critical_values(case.system, cr["path"], cr["lo"], cr["hi"]).critical
    return cr, x0, min(values, key=lambda c: abs(c - x0))


@pytest.mark.parametrize("name", ["dual_spin", "nonsymmetric_axial_fixed", "nonsymmetric_axial_free"])
def test_the_point_beyond_the_limit_is_the_candidate_with_the_largest_exact_growth(name):
    case = load_case(f"{CASES}/{name}.toml")
    cr, x0, c = _nearest_limit(case)
    x = beyond_limit(case.system, cr["path"], c, cr["lo"], cr["hi"])
    imp = ImpedanceMethod()
    nominal = imp.stability(case.system).stable
    assert (x - c) * (x0 - c) < 0  # on the other side of the limit
    sp = set_parameter(case.system, cr["path"], x)
    assert imp.stability(sp).stable != nominal
    g = abs(imp.nutation(sp).growth_rate)
    mirror = set_parameter(case.system, cr["path"], c * c / x0)
    # the candidates (the mirror point the last) grow no faster than the chosen one
    for k in range(1, SIDE_CANDIDATES + 1):
        xk = set_parameter(case.system, cr["path"], c * (c / x0) ** (k / SIDE_CANDIDATES))
        if imp.stability(xk).stable != nominal:
            assert abs(imp.nutation(xk).growth_rate) <= g
    # here the chosen point diverges (a real root) at least 40 times faster than the mirror point grows
    assert imp.nutation(sp).signed_frequency == 0.0 and g > 0
    assert g > 40 * abs(imp.nutation(mirror).growth_rate)


def test_a_divergent_root_is_recorded_for_a_few_e_foldings_an_oscillating_one_for_periods():
    W = 2.76
    assert multibody_duration(0.0, 0.0717, W, 8, 900.0) == pytest.approx(DIVERGENT_EFOLDS / 0.0717)
    assert multibody_duration(0.0, 1e-5, W, 8, 900.0) == 900.0  # capped
    assert multibody_duration(-0.1716, 0.0015, W, 8, 900.0) == pytest.approx(8 * 2 * math.pi / 0.1716)
    assert multibody_duration(0.02, -1e-7, 0.5, 8, 900.0) == 900.0


class _Record:
    """A stand-in for an exudyn run: an undamped elliptic nutation (exactly zero growth)."""

    def __init__(self, elements, step, duration):
        self.time = np.arange(0.0, duration, step)
        z = 0.005 * np.exp(0.156j * self.time) + 0.001 * np.exp(-0.156j * self.time)
        self.rates = np.column_stack([z.real, z.imag, np.full(z.shape, 2.0)])
        self.nutation = fit_nutation(self.time, self.rates)
        self.stable, self.step, self.elements = self.nutation.stable, step, elements
        self.duration, self.wall_time, self.stopped, self.momentum_drift = duration, 0.0, "", 0.0


def test_a_record_that_cannot_decide_is_undecided_not_pass_or_fail(monkeypatch):
    def fake(self, system, progress=None):
        return _Record(self.elements, self.step, self.duration)

    monkeypatch.setattr(MultibodyMethod, "simulate", fake)
    case = load_case(f"{CASES}/nonsymmetric_axial_fixed.toml")
    res = compare(case, methods=("multibody",), quantities=["nutation", "stable"],
                  multibody={"sides": [2.0]})
    (st,) = res.select("stable", methods=("multibody",))
    assert st.value is None and st.verdict == "undecided"
    assert "not significant" in st.note
    assert st not in res.failures  # undecided is neither a failure ...
    assert st.verdict != "pass"  # ... nor a pass
