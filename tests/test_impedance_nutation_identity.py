"""The nutation, defined on both sides of the stability limit (impedance/DERIVATION.md,
"The nutation mode on both sides of the limit").

Reproduces: with damping on every rod and no supercritical rod, Kulla's K verdict and the sign
of the reported nutation's growth rate agree (unstable <=> the nutation grows, retrograde);
undamped, the nutation is continuous through the limit (its signed body-frame frequency passes
through zero, never jumps to another branch); the exact roots against the converged N-mode model
(rotating basis) and the modal nutation following the same definition. SciSpin-1 (a craft no
model was tuned to: 20 m wire-like radial booms, eps ~ 2.5e-4 at 1 rad/s, an axial boom) among
the cases.
"""

import dataclasses

import numpy as np
import pytest

from spinstab import Body, Rod, Rotor, System
from spinstab.impedance import campbell, natural_frequencies, nutation, stability
from spinstab.modal import ModalModel
from spinstab.nutation import identify, quasi_static_nutation

from conftest import scispin


def signed(nut):
    """Body-frame nutation frequency with its direction: + prograde, - retrograde."""
    return -nut.frequency if nut.direction == "retrograde" else nut.frequency


def test_scispin_damped_beyond_the_limit_nutation_is_the_growing_retrograde_root():
    # issue 11: stability says UNSTABLE (margin -97.6 kg m^2) at 2 rad/s, but the decaying
    # 1.17 rad/s prograde root had been reported as the nutation
    system = scispin(2.0, damping=0.05)
    st = stability(system)
    assert not st.stable and st.margin == pytest.approx(-97.62, abs=0.01) and not st.supercritical_rods
    res = natural_frequencies(system, max_frequency=3.0)
    nut = res.nutation
    assert nut.growth_rate > 0 and nut.direction == "retrograde"
    # the only growing root of the band is the nutation
    growing = [r for r in res.roots if r.growth_rate > 0]
    assert [r.kind for r in growing] == ["nutation"]
    # the quasi-static prediction of K (rigid-body formula with the elastic K: |K| W / I_T)
    est = quasi_static_nutation(st.margin_matrix, system.mass_properties.inertia, 2.0)
    assert nut.frequency == pytest.approx(abs(est), rel=0.05)
    assert res.to_dict()["nutation"]["ambiguous"] is False


def test_scispin_damped_modal_model_reports_the_same_growing_nutation():
    system = scispin(2.0, damping=0.05)
    exact = natural_frequencies(system, max_frequency=3.0).nutation
    modal = ModalModel(system, modes=8, basis="rotating").nutation(compare_plain=False)
    assert modal.direction == exact.direction == "retrograde"
    assert modal.frequency == pytest.approx(exact.frequency, rel=1e-5)
    assert modal.growth_rate == pytest.approx(exact.growth_rate, rel=1e-3)


@pytest.mark.parametrize("W", [1.0, 1.5, 2.0])
def test_scispin_damped_verdict_and_growth_sign_agree(W):
    system = scispin(W, damping=0.05)
    st = stability(system)
    nut = natural_frequencies(system, max_frequency=3.0).nutation
    assert (nut.growth_rate > 0) == (not st.stable)
    assert (nut.direction == "retrograde") == (not st.stable)


def test_scispin_undamped_nutation_is_continuous_through_the_limit():
    # issue 11: from ~1.64 rad/s the label had jumped to a 1.36 rad/s prograde root, the
    # retrograde nutation continued from below being labelled "rod"
    system = scispin(1.0)
    speeds = np.linspace(1.0, 2.0, 11)
    sweep = campbell(system, speeds, max_frequency=3.0)
    f = np.array([signed(n) for n in sweep.nutation])
    margins = np.array([stability(dataclasses.replace(system, spin_rate=w)).margin for w in speeds])
    # the direction follows K: prograde below the limit, retrograde beyond
    assert np.all((f > 0) == (margins > 0))
    assert (margins > 0).any() and (margins < 0).any()
    # continuous: the signed frequency decreases steadily (no jump by the ~1 rad/s to the rod branch)
    assert np.all(np.diff(f) < 0) and np.abs(np.diff(f)).max() < 0.05
    # every point the root a full solve identifies
    for w, fi in zip(speeds[[0, 5, 7, 10]], f[[0, 5, 7, 10]]):
        full = natural_frequencies(dataclasses.replace(system, spin_rate=w), max_frequency=3.0).nutation
        assert signed(full) == pytest.approx(fi, rel=1e-7, abs=1e-10)


def soft_mast_craft(spin_rate, damping=0.0):
    """An oblate craft with one soft axial mast (2 m, 1 kg/m, EI 8 N m^2; critical spin 2.486
    rad/s, just above the craft's stability limit 2.420 rad/s)."""
    return System(spin_rate, Body(200.0, (100.0, 100.0, 180.0)),
                  (Rod("axial", 2.0, 1.0, 8.0, root=0.5, direction="+3", damping=damping),))


@pytest.mark.parametrize("spin_rate", [1.0, 2.0, 2.4])
def test_critical_inertia_shift_puts_the_craft_at_its_limit(spin_rate):
    # the definition's start (spinstab.branch.critical_delta = -lambda_min(K)), checked through
    # the public model: the craft whose hub I3 is shifted by it has its margin at zero
    from spinstab.branch import critical_delta

    system = soft_mast_craft(spin_rate)
    delta = critical_delta(stability(system).margin_matrix)
    assert delta < 0
    I1, I2, I3 = system.body.inertia
    shifted = dataclasses.replace(system, body=Body(system.body.mass, (I1, I2, I3 + delta)))
    assert abs(stability(shifted).margin) <= 1e-10 * I3


@pytest.mark.parametrize("damping", [0.0, 0.01])
def test_nutation_is_continuous_through_the_limit_next_to_a_soft_axial_mast(damping):
    # an oblate craft with one soft axial mast (2 m, 1 kg/m, EI 8 N m^2; its critical spin 2.486
    # rad/s, just above the stability limit 2.420 rad/s): two hub modes (hub shares 0.94-1.0
    # both). The homotopy from the rigid craft had named the upper one from 1.5 rad/s on (1.497 ->
    # 1.994 rad/s) and the reported nutation jumped by ~0.8 rad/s there and again at the limit.
    # The root reached from s = 0 at the critical hub I3 (DERIVATION.md, "The nutation below the
    # limit: from the critical hub inertia") is the mode K governs: it descends to zero at the
    # limit (0.655, 0.737, 0.711, 0.538, 0.202, 0.0187 rad/s) and is the retrograde root beyond
    speeds = [1.0, 1.4, 1.5, 1.8, 2.2, 2.4, 2.43]
    full = [natural_frequencies(soft_mast_craft(w, damping), max_frequency=4.0).nutation for w in speeds]
    f = np.array([signed(n) for n in full])
    # prograde below the limit, retrograde beyond, and no jump to another branch
    assert np.all(f[:-1] > 0) and f[-1] < 0
    assert np.abs(np.diff(f)).max() < 0.4
    for w, n in zip(speeds[2::2], full[2::2]):
        # the nutation alone and the N-mode model (12 rotating modes) follow the same definition
        alone = nutation(soft_mast_craft(w, damping))
        assert signed(alone) == pytest.approx(signed(n), rel=1e-12)
        modal = ModalModel(soft_mast_craft(w, damping), 12, "rotating").nutation(compare_plain=False)
        assert modal.frequency == pytest.approx(n.frequency, rel=1e-7)
    if damping:
        # the growth sign follows the verdict (decaying below, growing beyond)
        assert all(n.growth_rate < 0 for n in full[:-1]) and full[-1].growth_rate > 0


def probesat(spin_rate, damping=0.02):
    """ProbeSat (a craft no model was tuned to): four 40 m wire booms with probes (eps ~ 1e-5 at
    0.8 rad/s), an axial mast with a 3 kg tip (critical spin ~0.87 rad/s), a 30 N m s wheel,
    an unsymmetric hub (I1 != I2)."""
    rods = tuple(Rod("radial", 40.0, 0.015, 0.3, root=1.1, azimuth_deg=a, tip_mass=0.2, damping=damping)
                 for a in (0.0, 90.0, 180.0, 270.0))
    rods += (Rod("axial", 6.0, 0.5, 200.0, root=0.9, direction="+3", tip_mass=3.0, damping=damping),)
    return System(spin_rate, Body(600.0, (520.0, 500.0, 610.0)), rods, rotors=(Rotor(30.0),), name="ProbeSat")


def test_probesat_growing_nutation_next_to_a_rod_mode_is_named_where_the_scan_missed_it():
    # beyond the limit (K negative definite, the mast subcritical, damping on every rod) the
    # growing retrograde nutation sits 0.6% from a decaying rod mode; the scan had missed it,
    # the certificate located it, but the nutation had been named before: the decaying prograde
    # 0.59 rad/s root, against the verdict
    system = probesat(0.7793103448275862)
    st = stability(system)
    assert st.margin < 0 and not st.supercritical_rods
    res = natural_frequencies(system, max_frequency=1.5)
    assert res.nutation.growth_rate > 0 and res.nutation.direction == "retrograde"
    assert [r.kind for r in res.roots if r.growth_rate > 0] == ["nutation"]
    from spinstab.impedance import nutation

    alone = nutation(system)
    assert abs(complex(alone.growth_rate, alone.frequency) - complex(res.nutation.growth_rate,
                                                                      res.nutation.frequency)) <= 1e-12


@pytest.mark.slow
def test_probesat_nutation_beyond_the_limit_against_converged_modal_model():
    system = probesat(0.7793103448275862)
    exact = natural_frequencies(system, max_frequency=1.5).nutation
    modal = ModalModel(system, modes=16, basis="rotating").nutation(compare_plain=False)
    assert modal.direction == exact.direction == "retrograde"
    assert modal.frequency == pytest.approx(exact.frequency, rel=1e-7)
    assert modal.growth_rate == pytest.approx(exact.growth_rate, rel=1e-5)


def test_identify_reports_a_veering_as_ambiguous():
    # two hub modes of comparable share 3% apart, both decaying, below the limit
    s = np.array([0.3j - 1e-3, 0.309j - 1e-3, 1.2j - 1e-3])
    ident = identify(s, share=[0.4, 0.3, 0.2], growing=[False] * 3, unstable=False, continued=0)
    assert ident.index == 0 and ident.ambiguous and ident.candidates == [0, 1]
    # far apart: unambiguous
    ident = identify(s[[0, 2]], share=[0.4, 0.2], growing=[False] * 2, unstable=False, continued=0)
    assert not ident.ambiguous and ident.candidates == [0]
    # beyond the limit the growing hub mode, whatever the continuation says
    ident = identify(s, share=[0.4, 0.3, 0.2], growing=[False, False, True], unstable=True, continued=0)
    assert ident.index == 2


def supercritical_craft(damping=0.01):
    """An oblate craft (K > 0) whose axial boom spins above its first bending frequency."""
    rods = (Rod("axial", 2.0, 1.0, 8.0, root=0.5, direction="+3", damping=damping),)
    return System(3.0, Body(200.0, (100.0, 100.0, 180.0)), rods)


def test_supercritical_axial_rod_growing_mode_is_named_and_nutation_decays():
    system = supercritical_craft()
    st = stability(system)
    assert st.margin > 0 and st.supercritical_rods == [0]
    res = natural_frequencies(system)
    assert res.nutation.growth_rate < 0 and res.nutation.direction == "prograde"
    assert res.growing_rod_modes and res.growing_rod_modes[0]["rods"] == [0]
    grown = complex(*res.growing_rod_modes[0]["s"])
    assert grown.real > 0
    assert any(abs(r.s - grown) < 1e-9 and r.kind == "rod" for r in res.roots)


# -- the battery: eps 1e-1 .. 1e-5, tip masses, axial rods, a rotor, both sides, damped/undamped --

def battery_craft(eps, tip, axial, rotor, damped, oblate, azimuths=(0.0, 180.0, 90.0, 270.0)):
    W = 1.0
    L, mu = 8.0, 0.2
    tau = 0.02 if damped else 0.0
    rods = tuple(Rod("radial", L, mu, eps * mu * W ** 2 * L ** 4, root=1.0, azimuth_deg=a,
                     tip_mass=0.5 if tip else 0.0, damping=tau) for a in azimuths)
    if axial:
        rods += (Rod("axial", 2.0, 0.8, 60.0, root=0.8, direction="+3", tip_mass=0.3 if tip else 0.0,
                     damping=tau),)
    I3 = 260.0 if oblate else 150.0
    rotors = (Rotor(15.0),) if rotor else ()
    return System(W, Body(300.0, (200.0, 200.0, I3)), rods, rotors=rotors)


def check_craft(system, modes):
    st = stability(system)
    res = natural_frequencies(system, max_frequency=2.5)
    nut = res.nutation
    damped = any(r.damping > 0 for r in system.rods)
    if not st.supercritical_rods:
        # beyond the limit retrograde (K negative definite) or divergent (K indefinite: a real
        # root, an unsymmetric craft between its two limits); below it prograde
        beyond = "divergent" if np.linalg.det(st.margin_matrix) < 0 else "retrograde"
        assert nut.direction == (beyond if not st.stable else "prograde")
        if damped or np.linalg.det(st.margin_matrix) < 0:
            assert (nut.growth_rate > 0) == (not st.stable)
    # the nutation alone (below the limit the pencil branch, homotopy.py; beyond it the growing
    # mode from the quasi-static estimate; else the continuation in g) is the full solve's
    from spinstab.impedance import nutation

    alone = nutation(system)
    assert alone.direction == nut.direction
    a, b = complex(alone.growth_rate, alone.frequency), complex(nut.growth_rate, nut.frequency)
    assert abs(a - b) <= 1e-12 * max(abs(b), 1e-3)
    modal = ModalModel(system, modes=modes, basis="rotating")
    mnut = modal.nutation(compare_plain=False)
    assert mnut.direction == nut.direction
    assert mnut.frequency == pytest.approx(nut.frequency, rel=1e-3, abs=1e-6)
    # every exact root below 2 rad/s has a modal root next to it
    mroots = np.array([r.s for r in modal.roots(max_frequency=2.5)])
    for r in res.roots:
        if r.frequency < 2.0:
            assert np.abs(mroots - r.s).min() <= 2e-3 * max(abs(r.s), 0.05), r
    return st.stable


FAST = [(1e-2, True, True, False, True, True), (1e-2, True, True, False, True, False),
        (1e-3, False, False, True, False, False)]


@pytest.mark.parametrize("params", FAST)
def test_nutation_identity_and_roots_against_modal_fast_subset(params):
    check_craft(battery_craft(*params), modes=16)


@pytest.mark.parametrize("damped", [False, True])
def test_unsymmetric_craft_beyond_the_limit_nutation_is_the_divergent_root(damped):
    # one radial pair: I1 != I2, K indefinite: the nutation pair has met on the real axis
    system = battery_craft(1e-1, False, False, False, damped, False, azimuths=(0.0, 180.0))
    assert np.linalg.det(stability(system).margin_matrix) < 0
    check_craft(system, modes=16)


BATTERY = [(eps, tip, axial, rotor, damped, oblate)
           for eps in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5) for tip in (False, True) for axial in (False, True)
           for rotor in (False, True) for damped in (False, True) for oblate in (False, True)
           if not (rotor and axial and tip)]


@pytest.mark.slow
@pytest.mark.parametrize("params", BATTERY)
def test_nutation_identity_and_roots_against_converged_modal_battery(params):
    check_craft(battery_craft(*params), modes=32)


# -- the nutation root alone (spinstab.impedance.nutation) ----------------------------------------

def _six_rod():
    from conftest import six_rod_craft

    return six_rod_craft()


def _examples():
    from conftest import EXAMPLES
    from spinstab import load_system

    return [(p.stem, load_system(p)) for p in sorted(EXAMPLES.glob("*.toml"))]


@pytest.mark.parametrize("name, system", _examples() + [
    ("scispin_damped_2", scispin(2.0, damping=0.05)), ("scispin_1", scispin(1.0)),
    ("scispin_2", scispin(2.0)), ("supercritical", supercritical_craft())] + [
    # beyond the limit with damping on every rod (nutation() takes the one growing mode from the
    # quasi-static estimate): the six-rod benchmark craft, a divergent unsymmetric craft, prolate
    # battery crafts from eps 1e-1 to 1e-5 with tip masses, an axial rod or a rotor
    ("six_rod", _six_rod()),
    ("divergent_damped", battery_craft(1e-1, False, False, False, True, False, azimuths=(0.0, 180.0))),
    # the same undamped (the one mode of negative energy from the quasi-static estimate)
    ("divergent_undamped", battery_craft(1e-1, False, False, False, False, False, azimuths=(0.0, 180.0)))] + [
    (f"prolate_undamped_{eps:g}_{tip}_{axial}_{rotor}", battery_craft(eps, tip, axial, rotor, False, False))
    for eps, tip, axial, rotor in [(1e-2, True, True, False), (1e-4, False, False, True)]] + [
    (f"prolate_damped_{eps:g}_{tip}_{axial}_{rotor}", battery_craft(eps, tip, axial, rotor, True, False))
    for eps, tip, axial, rotor in [(1e-4, True, True, False), (1e-3, False, True, False),
                                   (1e-5, True, False, True), (1e-2, False, False, True)]] + [
    # below the limit (nutation() follows the elastic-scale pencil's branch from the rigid
    # nutation, homotopy.py, or continues in g where that branch is not followed), damped
    # and undamped, from eps 1e-1 to 1e-5
    (f"oblate_{'damped' if damped else 'undamped'}_{eps:g}_{tip}_{axial}_{rotor}",
     battery_craft(eps, tip, axial, rotor, damped, True))
    for eps, tip, axial, rotor, damped in [(1e-1, True, True, False, True), (1e-2, False, False, True, False),
                                           (1e-3, True, False, True, True), (1e-4, False, True, False, False),
                                           (1e-5, True, False, False, True)]])
def test_nutation_alone_is_the_full_solves_nutation_to_1e12(name, system):
    from spinstab.impedance import nutation

    alone = nutation(system)
    full = natural_frequencies(system).nutation
    assert alone.direction == full.direction
    a, b = complex(alone.growth_rate, alone.frequency), complex(full.growth_rate, full.frequency)
    assert abs(a - b) <= 1e-12 * max(abs(b), 1e-3)


def test_ambiguous_nutation_json_lists_the_candidates():
    from spinstab.impedance import NutationMode

    mode = NutationMode(0.3, -1e-3, "prograde", ambiguous=True, candidates=[[-1e-3, 0.3], [-1e-3, 0.309]])
    d = mode.to_dict()
    assert d["ambiguous"] is True and d["candidates"] == [[-1e-3, 0.3], [-1e-3, 0.309]]
    assert "candidates" not in NutationMode(0.3, -1e-3, "prograde").to_dict()


def prowheel(spin_rate):
    """ProWheel (a user's craft): prolate hub, 40 N m s wheel, four damped 12 m booms with tips,
    an axial boom along -3 (supercritical from 3.416 rad/s)."""
    radial = dict(length=12.0, mass_per_length=0.08, bending_stiffness=6.0, root=0.9, tip_mass=0.5, damping=0.01)
    rods = tuple(Rod("radial", azimuth_deg=a, **radial) for a in (0.0, 90.0, 180.0, 270.0))
    rods += (Rod("axial", 3.0, 0.6, 150.0, root=1.2, direction="-3", tip_mass=1.0, damping=0.01),)
    return System(spin_rate=spin_rate, body=Body(800.0, (900.0, 850.0, 500.0)), rods=rods,
                  rotors=(Rotor(momentum=40.0),), name="ProWheel")


@pytest.mark.parametrize("spin_rate", [4.0, 4.3])
def test_two_growing_hub_modes_beyond_the_limit_with_a_supercritical_rod_are_reported_ambiguous(spin_rate):
    # ProWheel beyond its limit (K negative definite) with its axial boom supercritical: two hub
    # modes grow (share 0.98 and 1.0), the one K governs (1.49 / 1.62 rad/s, continuous from below
    # the boom's critical spin) and the boom's own (0.55 / 0.84 rad/s, born at zero frequency at
    # 3.416 rad/s). The rule's choice (nearest the quasi-static estimate) changes between them at
    # ~4.25 rad/s (neither the estimate, the continuation from the rigid craft nor the branch from
    # the critical inertia follows one of them at every speed): the result says it is ambiguous
    # and lists both, the other as the growing rod mode; the roots against the modal model
    system = prowheel(spin_rate)
    st = stability(system)
    assert not st.stable and st.margin < 0 and st.supercritical_rods == [4]
    res = natural_frequencies(system, max_frequency=2.0)
    nut = res.nutation
    assert nut.ambiguous and nut.growth_rate > 0 and nut.direction == "retrograde"
    cands = sorted((complex(*c) for c in nut.candidates), key=lambda c: c.imag)
    assert len(cands) == 2 and all(c.real > 0 for c in cands)
    other = [c for c in cands if abs(c - complex(nut.growth_rate, nut.frequency)) > 1e-9]
    assert [complex(*g["s"]) for g in res.growing_rod_modes] == pytest.approx(other, rel=1e-12)
    ev, _ = ModalModel(system, 32, "rotating").nontrivial_poles()
    for c in cands:
        assert np.min(np.abs(ev - c)) <= 1e-7 * abs(c)
    alone = nutation(system)
    assert alone.ambiguous and complex(alone.growth_rate, alone.frequency) == pytest.approx(
        complex(nut.growth_rate, nut.frequency), rel=1e-12)
