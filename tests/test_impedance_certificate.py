"""Roots certified complete: the argument-principle count against independently known root counts."""

import json

import numpy as np
import pytest

from spinstab import Body, Rod, System, load_system, set_parameter
from spinstab.cli import main
from spinstab.impedance import campbell, natural_frequencies
from spinstab.impedance.certify import certify
from spinstab.literature import ROTATING_CANTILEVER_TABLE
from spinstab.modal import ModalModel

from conftest import EXAMPLES, scispin

EXAMPLE_FILES = sorted(EXAMPLES.glob("*.toml"))
def zeros_in_rectangle(ev, certificate):
    """Eigenvalues inside the certificate's rectangle (both half-planes, as it counts)."""
    (a, b), (_, H) = certificate["region"]["re"], certificate["region"]["im"]
    return int(np.sum((ev.real > a) & (ev.real < b) & (np.abs(ev.imag) < H)))


def test_rigid_body_has_exactly_its_nutation_pair():
    # rigid axisymmetric body, fixed translation: det A = I3 (I1^2 s^2 + W^2 (I3 - I1)^2), one pair
    system = System(spin_rate=2.0, body=Body(100.0, (40.0, 40.0, 60.0)), rods=(), translation="fixed")
    w = 2.0 * (60.0 - 40.0) / 40.0
    cert = certify(system, [1j * w], max_frequency=3.0)
    assert (cert.zeros_counted, cert.roots_found, cert.certified) == (2, 2, True)
    empty = certify(system, [], max_frequency=3.0)
    assert not empty.certified and empty.zeros_counted == 2
    np.testing.assert_allclose(empty.located, [1j * w], rtol=1e-12)


@pytest.mark.parametrize("speed", [1, 4, 12])
def test_single_cantilever_on_heavy_hub_counts_the_tabulated_frequencies(speed):
    # Hodges-Rutkowski: flap 1-3 and lag 1 of the rotating cantilever (units sqrt(EI/(mu l^4)) = 1),
    # lag n from the exact omega_lag^2 = omega_flap^2 - W^2; band between flap 2 and lag 3. A hub 1e4
    # times the rod's inertia barely moves the modes; with the nutation: zeros = 2 (1 + modes below).
    flap1, flap2, flap3, lag1 = ROTATING_CANTILEVER_TABLE[speed]
    W = float(speed)
    lag = np.sqrt(np.array([flap1, flap2, flap3]) ** 2 - W ** 2)
    band = 0.5 * (flap2 + lag[2])
    rod = Rod("radial", 1.0, 1.0, 1.0, root=0.0, azimuth_deg=0.0)
    system = System(spin_rate=W, body=Body(1e4, (1e4, 1e4, 1.3e4)), rods=(rod,), translation="fixed")
    expected = 1 + sum(f < band for f in (flap1, flap2, flap3, *lag))
    fr = natural_frequencies(system, max_frequency=band)
    assert fr.certificate["zeros_counted"] == 2 * expected
    assert fr.certificate["certified"]


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_bundled_examples_root_lists_are_certified(path):
    fr = natural_frequencies(load_system(path))
    c = fr.certificate
    assert c["certified"] and c["zeros_counted"] == c["roots_found"]
    # every root in the band stands for one zero (two with its mirror) of the count
    real = sum(abs(r.s.imag) <= 1e-9 * abs(r.s) for r in fr.roots)
    listed = 2 * len(fr.roots) - real
    above = 2 * len(c["above_band"])
    assert c["zeros_counted"] == listed + c["decoupled_modes"] + above


@pytest.mark.parametrize("name", ["prolate_radial_booms", "false_stability_radial_booms"])
def test_count_equals_converged_modal_model_eigenvalues(name):
    # an independent count: the eigenvalues of the converged modal model (rotating basis, N = 32)
    # in the same rectangle, equal rods' decoupled modes included (undamped and damped crafts)
    system = load_system(EXAMPLES / f"{name}.toml")
    fr = natural_frequencies(system)
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    assert fr.certificate["zeros_counted"] == zeros_in_rectangle(ev, fr.certificate)


def test_dropped_root_is_detected_and_located():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    fr = natural_frequencies(system)
    full = certify(system, fr.roots, fr.max_frequency)
    assert full.certified and not full.located
    for k in (0, len(fr.roots) // 2):
        short = [r for i, r in enumerate(fr.roots) if i != k]
        cert = certify(system, short, fr.max_frequency)
        assert not cert.certified and cert.zeros_counted == full.zeros_counted
        assert cert.roots_found == full.roots_found - 2
        np.testing.assert_allclose(cert.located, [fr.roots[k].s], rtol=1e-9)


def test_equal_rods_decoupled_modes_are_counted():
    # four equal radial booms: modes exactly at the decoupled frequencies, which det A does not show
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    fr = natural_frequencies(system)
    c = fr.certificate
    assert c["decoupled_modes"] > 0 and c["certified"]
    # without them the list falls short by exactly those modes
    assert c["zeros_counted"] - c["decoupled_modes"] == 2 * len(fr.roots) - sum(r.s.imag == 0 for r in fr.roots)


def test_count_is_stable_when_the_band_edge_moves_between_roots():
    system = load_system(EXAMPLES / "cable_booms.toml")
    fr = natural_frequencies(system)
    top = max(r.frequency for r in fr.roots)
    a = certify(system, fr.roots, fr.max_frequency)
    b = certify(system, fr.roots, 0.5 * (top + fr.max_frequency))
    assert a.certified and b.certified and a.zeros_counted == b.zeros_counted


@pytest.mark.parametrize("spin_rate,damping", [(1.0, 0.0), (1.4, 0.0), (1.0, 0.05), (1.4, 0.05)])
def test_scispin_roots_certified_both_sides_of_its_limit(spin_rate, damping):
    # SciSpin-1's stability limit is 1.178 rad/s (`spinstab limit`): stable at 1.0, unstable at 1.4
    fr = natural_frequencies(scispin(spin_rate, damping))
    c = fr.certificate
    assert c["certified"] and c["zeros_counted"] == c["roots_found"]
    assert c["decoupled_modes"] > 0  # the four equal wire booms


def test_scispin_count_equals_modal_model_beyond_its_limit_damped():
    system = scispin(1.4, 0.05)
    fr = natural_frequencies(system)
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    assert fr.certificate["zeros_counted"] == zeros_in_rectangle(ev, fr.certificate)


def test_campbell_checkpoints_are_certified():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    W = system.spin_rate
    res = campbell(system, np.linspace(0.9 * W, 1.1 * W, 5), check_every=2)
    certs = res.to_dict()["certificates"]
    assert len(certs) == res.full_solves and all(c["certified"] for c in certs)
    assert sorted({c["spin_rate"] for c in certs}) == sorted({float(w) for w in res.spin_rates[[0, 2, 4]]})


def test_frequencies_json_has_the_certificate(capsys):
    assert main(["frequencies", str(EXAMPLES / "dual_spin.toml"), "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["certificate"]
    assert {"zeros_counted", "roots_found", "certified", "evaluations"} <= set(c)
    assert c["certified"] and c["evaluations"] > 0


def test_a_list_with_a_spurious_root_is_not_certified():
    system = load_system(EXAMPLES / "dual_spin.toml")
    fr = natural_frequencies(system)
    cert = certify(system, list(fr.roots) + [fr.roots[0]], fr.max_frequency)
    assert not cert.certified and cert.roots_found == cert.zeros_counted + 2


def test_cxroots_counts_the_same_zeros():
    # the Kravanja-Van Barel implementation cxroots (optional), on det A times the pole factors
    cxroots = pytest.importorskip("cxroots")
    from spinstab.impedance.roots import CharacteristicFunction, RootFinder

    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    fr = natural_frequencies(system)
    (a, b), (_, H) = fr.certificate["region"]["re"], fr.certificate["region"]["im"]
    finder = RootFinder(system, fr.max_frequency)
    D = CharacteristicFunction(finder.damped)
    poles = [1j * f for d in fr.decoupled for f in d["frequencies"] if f < H]
    poles += [p.conjugate() for p in poles]

    def F(s):
        s = np.asarray(s, dtype=complex)
        v = D(s.ravel()) * np.prod([(s.ravel() - p) / abs(p) for p in poles], axis=0)
        return v.reshape(s.shape)

    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n = cxroots.Rectangle([a, b], [-H, H]).count_roots(F)
    assert n == fr.certificate["zeros_counted"]


def _supercritical_axial_craft(damping):
    # an axial boom spinning above its own first bending frequency (with tip mass), two radial booms
    rods = (Rod("axial", 3.0, 0.5, 20.0, root=0.5, direction="+3", tip_mass=0.5, damping=damping),
            Rod("radial", 3.0, 0.4, 40.0, root=0.6, azimuth_deg=0.0, damping=damping),
            Rod("radial", 3.0, 0.4, 40.0, root=0.6, azimuth_deg=180.0, damping=damping))
    return System(spin_rate=3.0, body=Body(100.0, (50.0, 55.0, 80.0)), rods=rods)


def _unsymmetric(translation, damping):
    from test_impedance_system import unsymmetric_craft
    return unsymmetric_craft(translation, damping)


@pytest.mark.parametrize("make", [
    lambda: _unsymmetric("free", 0.02),                       # rotor, h != 0, two unequal pairs, damped
    lambda: _unsymmetric("fixed", 0.02),                      # fixed translation: decoupled modes of pairs
    lambda: _supercritical_axial_craft(0.01),                 # growing rod mode (damped pole in Re s > 0)
    lambda: set_parameter(load_system(EXAMPLES / "axial_booms.toml"), "spin_rate", 2.0),
], ids=["unsymmetric-free-damped", "unsymmetric-fixed-damped", "supercritical-axial-damped", "axial-2"])
def test_count_equals_modal_model_on_a_battery(make):
    system = make()
    fr = natural_frequencies(system)
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    assert fr.certificate["certified"]
    assert fr.certificate["zeros_counted"] == zeros_in_rectangle(ev, fr.certificate)


def test_second_real_root_of_a_pair_is_located_and_listed():
    # past the six-rod craft's limit (0.639 rad/s) the damped nutation pair is real, +-0.01629;
    # the scan brackets s > 0 only: the certificate locates the negative one and it is listed
    from conftest import six_rod_craft
    fr = natural_frequencies(set_parameter(six_rod_craft(), "spin_rate", 0.99), max_frequency=3.0)
    real = sorted(r.s.real for r in fr.roots if r.s.imag == 0)
    assert len(real) == 2 and real[0] < 0 < real[1]
    np.testing.assert_allclose(fr.certificate["located"], [[real[0], 0.0]], rtol=1e-9)
    assert fr.certificate["certified"]


def test_unreconciled_count_exits_3_naming_what_is_missing(monkeypatch, write_toml, capsys):
    # fault injection: a search that locates nothing leaves the six-rod craft's list at 0.99 rad/s
    # one real root short (see above); the solve must not return the short list
    import spinstab.impedance.certify as certify_module
    monkeypatch.setattr(certify_module, "_locate", lambda *args: [])
    radial = ("kind = 'radial'\nlength = 5.0\nmass_per_length = 0.25\nbending_stiffness = 30.0\nroot = 0.8\n"
              "tip_mass = 0.2\ndamping = 0.01\n")
    axial = "kind = 'axial'\nlength = 2.0\nmass_per_length = 0.5\nbending_stiffness = 400.0\ntip_mass = 0.1\n" \
            "damping = 0.01\n"
    text = "spin_rate = 0.99\n[body]\nmass = 300.0\ninertia = [250.0, 260.0, 230.0]\n"
    text += "".join(f"[[rods]]\n{radial}azimuth_deg = {a}\n" for a in (0.0, 90.0, 180.0, 270.0))
    text += f"[[rods]]\n{axial}root = 0.6\ndirection = '+3'\n[[rods]]\n{axial}root = -0.6\ndirection = '-3'\n"
    path = write_toml(text)
    assert main(["frequencies", str(path), "--max-frequency", "3.0", "--json"]) == 3
    err = capsys.readouterr().err
    assert "not certified complete: 18 zeros counted" in err and "1 zero(s) of det A not located" in err


@pytest.mark.parametrize("name", ["prolate_radial_booms", "cable_booms"])
def test_search_from_an_empty_list_rebuilds_every_scanned_root(name):
    # the locator (subdivision, secant on det A with the found zeros divided out) is independent of
    # the scan: from no roots at all it finds the same list (the six-rod craft and SciSpin-1 too, to 4e-15)
    system = load_system(EXAMPLES / f"{name}.toml")
    fr = natural_frequencies(system)
    cert = certify(system, [], fr.max_frequency)
    def key(s):
        return (round(s.imag, 9), s.real)
    np.testing.assert_allclose(sorted(cert.located, key=key), sorted((r.s for r in fr.roots), key=key),
                               rtol=1e-12)


def test_scispin_roots_next_to_fourth_rod_modes_are_found_and_counted():
    # SciSpin-1 at 0.3 rad/s, band 3 rad/s: the radial booms' fourth decoupled frequencies (~2.90 rad/s)
    # are in the band. With three decoupled frequencies per plane the scan missed the four roots
    # beside them and the certificate located them; the decoupled frequencies now cover the band, the
    # scan finds them itself: zeros of det A (smallest singular value of A), listed, nothing left to
    # locate, and the count equals the modal model's eigenvalues in the rectangle
    from spinstab.impedance import ImpedanceModel
    system = scispin(0.3)
    fr = natural_frequencies(system, max_frequency=3.0)
    c = fr.certificate
    assert c["certified"] and c["located"] == []
    assert any(2.9 < f < 2.92 for d in fr.decoupled for f in d["frequencies"])
    listed = np.array([r.s for r in fr.roots])
    s = listed[(listed.imag > 2.9) & (listed.imag < 2.92)]
    sv = np.linalg.svd(ImpedanceModel(system).active(s), compute_uv=False)
    assert np.all(sv[:, -1] <= 1e-9 * sv[:, 0])
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    # the converged modal model's eigenvalues there: the listed roots, plus the modes of the equal
    # rods that sit exactly at the decoupled frequencies (counted by the certificate, not listed)
    window = np.sort(ev.imag[(ev.imag > 2.9) & (ev.imag < 2.92)])
    poles = sorted({f for d in fr.decoupled for f in d["frequencies"] if 2.9 < f < 2.92})
    expected = np.sort(np.concatenate([s.imag, poles]))
    assert s.size >= 4 and window.size == expected.size
    assert np.allclose(window, expected, rtol=1e-7)
    assert c["zeros_counted"] == zeros_in_rectangle(ev, c)


def test_damped_root_below_the_band_top_from_an_undamped_one_above_is_located():
    # six-rod craft at 1.3085 rad/s, band 9 rad/s: a rod mode above 9 rad/s undamped has its damped
    # frequency below it (-0.337 + 8.998j); the scan starts from undamped roots in the band only
    from conftest import six_rod_craft
    from spinstab.impedance import ImpedanceModel
    system = set_parameter(six_rod_craft(), "spin_rate", 1.3085)
    fr = natural_frequencies(system, max_frequency=9.0)
    c = fr.certificate
    assert c["certified"] and len(c["located"]) == 1
    s = complex(*c["located"][0])
    assert s.imag < 9.0 and s.real < -0.3
    sv = np.linalg.svd(ImpedanceModel(system).active(np.array([s])), compute_uv=False)
    assert sv[0, -1] <= 1e-9 * sv[0, 0]


def test_slowly_spinning_cable_booms_in_a_wide_band_are_certified_against_the_modal_model():
    # cable_booms at 0.5 rad/s with the 9 rad/s band of a sweep up to 3 rad/s (18 W): the
    # certificate's pole list had doubled the modes per rod to 16, whose top mode (~70 W) no
    # coefficient count resolves ("round-off ... at |s/W| up to 128"), and the speed became a
    # gap. The list now ends one spacing above the reach; count and roots against the converged
    # modal model (N = 32, rotating basis: its eigenvalues in the same rectangle, and each root)
    system = set_parameter(load_system(EXAMPLES / "cable_booms.toml"), "spin_rate", 0.5)
    fr = natural_frequencies(system, max_frequency=9.0)
    c = fr.certificate
    assert c["certified"] and c["zeros_counted"] == c["roots_found"] == 58
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    assert c["zeros_counted"] == zeros_in_rectangle(ev, c)
    for r in fr.roots:
        assert np.min(np.abs(ev - r.s)) <= 1e-9 * abs(r.s)


def test_cable_booms_campbell_from_half_a_radian_per_second_has_no_gaps():
    system = load_system(EXAMPLES / "cable_booms.toml")
    result = campbell(system, np.linspace(0.5, 3.0, 25))
    assert result.gaps == []
    assert all(c["certified"] for c in result.certificates)
