"""Command line of the modal model: convergence, and --method modal on the exact model's commands."""

import json

import pytest

from spinstab import load_system
from spinstab.cli import main
from spinstab.modal import ModalModel

from conftest import EXAMPLES

AXIAL = str(EXAMPLES / "axial_booms.toml")
PROLATE = str(EXAMPLES / "prolate_radial_booms.toml")


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_convergence_margin_table_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "conv.png"
    code, out, _ = run(capsys, "convergence", AXIAL, "--modes", "1..4", "--plot", str(plot))
    assert code == 0
    assert "exact: 88.662084" in out and "cantilever: observed rate N^-" in out
    assert "from the stable side yes" in out
    assert plot.stat().st_size > 1000
    code, out, _ = run(capsys, "convergence", AXIAL, "--modes", "1,2,4", "--basis", "rotating",
                       "--json")
    data = json.loads(out)
    assert code == 0 and data["quantity"] == "margin" and data["modes"] == [1, 2, 4]
    assert list(data["values"]) == ["rotating"]
    assert data["monotone"]["rotating"] and data["stable_side"]["rotating"]
    assert data["values"]["rotating"][0] == pytest.approx(
        ModalModel(load_system(AXIAL), 1, "rotating").stability().margin, rel=1e-14)


def test_convergence_critical_needs_a_range_and_vary_needs_critical(capsys):
    code, _, err = run(capsys, "convergence", PROLATE, "--quantity", "critical")
    assert code == 2 and "--range" in err
    code, _, err = run(capsys, "convergence", PROLATE, "--vary", "spin_rate", "--range", "0.3", "1")
    assert code == 2 and "only used with --quantity critical" in err
    code, _, err = run(capsys, "convergence", PROLATE, "--modes", "1..x")
    assert code == 2 and "--modes" in err
    code, _, err = run(capsys, "convergence", PROLATE, "--quantity", "critical", "--vary",
                       "rods[*].stiffness", "--range", "10", "100")
    assert code == 2 and "rods[*].stiffness" in err


def test_convergence_critical_spin_rate(capsys):
    code, out, _ = run(capsys, "convergence", PROLATE, "--quantity", "critical", "--range", "0.3",
                       "1.2", "--modes", "1,2", "--samples", "7", "--json")
    data = json.loads(out)
    assert code == 0 and data["parameter"] == "spin_rate"
    assert data["exact"] == pytest.approx(0.62874846, rel=1e-7)
    assert all(v > data["exact"] for v in data["values"]["cantilever"])


def test_stability_method_modal_json_contract(capsys):
    code, out, _ = run(capsys, "stability", PROLATE, "--method", "modal", "--modes", "3", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["method"] == "modal" and data["modes"] == 3 and data["basis"] == "cantilever"
    assert set(data) >= {"stable", "margin", "margin_matrix", "supercritical_rods"}
    assert data["margin"] == pytest.approx(ModalModel(load_system(PROLATE), 3).stability().margin)
    code, exact_out, _ = run(capsys, "stability", PROLATE, "--json")
    exact = json.loads(exact_out)
    assert set(exact) <= set(data)  # the same contract, plus modes and basis


def test_frequencies_method_modal_json_contract(capsys):
    code, out, _ = run(capsys, "frequencies", PROLATE, "--method", "modal", "--modes", "6",
                       "--basis", "rotating", "--json")
    data = json.loads(out)
    assert code == 0 and data["method"] == "modal" and data["modes"] == 6
    nut = data["nutation"]
    assert nut["direction"] == "retrograde" and nut["growth_rate"] > 0 and nut["resolved"]
    assert [r["kind"] for r in data["roots"]].count("nutation") == 1
    assert {d["plane"] for d in data["decoupled"]} == {"meridian", "equatorial"}
    code, exact_out, _ = run(capsys, "frequencies", PROLATE, "--json")
    exact = json.loads(exact_out)
    # (the exact model's completeness certificate has no modal counterpart: an eigenvalue list is complete)
    assert set(exact) - {"certificate"} <= set(data)
    assert nut["frequency"] == pytest.approx(exact["nutation"]["frequency"], rel=1e-6)
    # the coupled roots of the exact model are all among the modal ones
    modal_s = [complex(*r["s"]) for r in data["roots"]]
    for r in exact["roots"]:
        assert min(abs(complex(*r["s"]) - s) for s in modal_s) < 1e-6


def test_limit_method_modal_json_contract(capsys):
    code, out, _ = run(capsys, "limit", PROLATE, "--vary", "spin_rate", "--range", "0.3", "1.2",
                       "--method", "modal", "--modes", "2", "--json")
    data = json.loads(out)
    assert code == 0 and data["method"] == "modal" and data["modes"] == 2
    assert data["range"] == [0.3, 1.2] and data["kinds"] == ["margin"]
    assert data["critical"][0] == pytest.approx(0.628965348, rel=1e-8)
    assert data["stable_intervals"] == [[0.3, data["critical"][0]]]
