"""The exact model against the literature and Kulla's closed forms, through the comparison gates.

Literature at its printed digits (Hodges & Rutkowski: half a unit of the sixth decimal); closed
forms at the measured size of what they neglect (eq. 30: the rods' own mass mu l / m; eq. 29a:
the root boundary layer, 4.5 sqrt(eps)); eq. 34 exact (1e-10).
"""

import numpy as np
import pytest

from spinstab import set_parameter
from spinstab.comparisons import ROTATING_CANTILEVER_TABLE, assert_literature, compare, get_case
from spinstab.comparisons.literature import reference


@pytest.mark.parametrize("speed", sorted(k for k in ROTATING_CANTILEVER_TABLE if k > 0))
def test_hodges_rutkowski_table_every_speed(speed):
    case = get_case("rotating_cantilever")
    rod = case.system.rods[0]
    unit = np.sqrt(rod.bending_stiffness / (rod.mass_per_length * rod.length ** 4))
    case.system = set_parameter(case.system, "spin_rate", speed * unit)
    result = assert_literature(case, quantity="decoupled")
    checked = [e for e in result.entries if e.tolerance is not None]
    assert len(checked) == 4 and all(e.verdict == "pass" for e in checked)


def test_hodges_rutkowski_refuses_a_speed_not_in_the_table():
    from spinstab.errors import ConfigError

    case = get_case("rotating_cantilever")
    system = set_parameter(case.system, "spin_rate", 2.1)
    with pytest.raises(ConfigError, match="not in the rotating-cantilever"):
        reference(system, {"source": "hodges_rutkowski_1981"})


def test_kulla_eq30_model1_critical_stiffness():
    result = assert_literature(get_case("model1_eq30"))
    (e,) = [e for e in result.entries if e.quantity == "critical"]
    assert e.error < 0.5 * e.tolerance  # measured 0.41 mu l / m


def test_kulla_eq34_model2_critical_inertia_and_eq32_margin():
    result = assert_literature(get_case("model2_eq34"))
    checked = [e for e in result.entries if e.tolerance is not None]
    assert {e.quantity for e in checked} == {"critical", "margin"}
    assert all(e.error < 1e-12 for e in checked)


def test_kulla_eq29a_cable_margin_within_the_boundary_layer_law():
    case = get_case("cable_boom_eq29a")
    result = assert_literature(case, quantity="margin")
    (k11,) = [e for e in result.entries if e.component == "K11" and e.tolerance is not None]
    eps = case.system.rod_frames[0].epsilon
    # the measured law K11 - eq. 29a = 3.95 sqrt(eps) K11, to 2%
    assert k11.error == pytest.approx(3.95 * np.sqrt(eps), rel=0.02)


def test_literature_gate_fails_with_the_table_when_the_closed_form_does_not_apply():
    """eq. 29a is the eps -> 0 limit: at eps = 4e-5 the boundary layer is 2.5% > 0.71%."""
    case = get_case("cable_boom_eq29a")
    case.system = set_parameter(case.system, "rods[*].bending_stiffness", 0.512)
    with pytest.raises(AssertionError) as info:
        assert_literature(case, quantity="margin")
    msg = str(info.value)
    assert "FAIL" in msg and "rel. error" in msg and "Kulla eq. 27, 29a, 29b" in msg


def test_compare_reports_a_missing_exact_critical_value_as_failure():
    """A closed-form critical value the exact model does not find in its range fails."""
    case = get_case("model2_eq34")
    result = compare(case, methods=("impedance",), quantities=["critical"],
                     critical={"path": "body.inertia[2]", "lo": 60.0, "hi": 79.0})
    (e,) = [e for e in result.entries if e.reference_source.startswith("Kulla")]
    assert e.verdict == "FAIL" and "no critical value" in e.note
