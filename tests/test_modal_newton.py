"""The modal model's Newton refinement stops at the rounding floor instead of reporting failure.

SciSpin-1 (20 m wire booms with probes, eps 2.5e-4, plus an axial boom) with
2 cantilever modes, and with a 40 N m s wheel also 8 cantilever and 1
rotating mode, used to end in "did not converge in 60 iterations ... last
step 1.8e-16" (exit 3) although the root had converged. The refined root is
checked against the eigenvalues of the model's state matrix (an independent
computation of the same root).
"""

import dataclasses
import json

import numpy as np
import pytest

from spinstab.cli import main
from spinstab.modal import ModalModel

from conftest import scispin


@pytest.mark.parametrize("momentum, modes, basis", [(0.0, 2, "cantilever"), (40.0, 8, "cantilever"),
                                                    (40.0, 1, "rotating")])
def test_scispin_nutation_root_is_an_eigenvalue_of_the_state_matrix(momentum, modes, basis):
    m = ModalModel(scispin(momentum=momentum), modes, basis)
    nut = m.nutation(compare_plain=False)
    s = complex(nut.growth_rate or 0.0, nut.signed_frequency)
    poles = m.poles()
    nearest = poles[np.argmin(np.abs(poles - s))]
    # eigenvalues carry an absolute error of about u |A| (the state matrix's norm ~ 1e3 here)
    assert abs(nearest.imag - s.imag) <= 1e-9 * max(1.0, abs(s))
    assert nut.frequency > 0


def test_refining_a_converged_root_again_returns_it():
    m = ModalModel(scispin(), 2)
    s1, _, _, _ = m.refine_root(complex(0.0, 0.08))
    s2, _, _, it = m.refine_root(s1)
    assert abs(s2 - s1) <= 1e-13 * abs(s1)
    assert it <= 3


def test_cli_frequencies_modal_two_modes_and_convergence_nutation_exit_0(write_toml, capsys):
    from spinstab.config import system_to_toml

    path = str(write_toml(system_to_toml(scispin())))
    assert main(["frequencies", path, "--method", "modal", "--modes", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["nutation"]["frequency"] > 0
    assert main(["convergence", path, "--quantity", "nutation", "--modes", "1..3", "--json"]) == 0


def test_repr_names_modes_basis_and_rods():
    text = repr(ModalModel(scispin(), 2, "rotating"))
    assert text.startswith("ModalModel(SciSpin-1") and "2 modes" in text and "rotating" in text
    assert "4 radial, 1 axial" in text


def test_modal_system_copy_keeps_the_root():
    # the same craft built twice gives the same refined root (no state carried between models)
    a = ModalModel(scispin(), 2).nutation(compare_plain=False).frequency
    b = ModalModel(dataclasses.replace(scispin()), 2).nutation(compare_plain=False).frequency
    assert a == pytest.approx(b, rel=1e-14)
