"""The N-mode model against Kulla's exact (impedance) model and his closed forms."""

import numpy as np
import pytest

from spinstab import Body, Rod, System, load_system, set_parameter
from spinstab.modal import ModalModel, convergence, critical_values, false_stability

from conftest import EXAMPLES
from test_modal_model import STIFF_CASES, axial_pair, radial_pair


def exact(name):
    import spinstab.impedance as imp

    fn = getattr(imp, name, None)
    for sub in ("model", "roots"):  # until the package exports its API
        if fn is None:
            try:
                fn = getattr(__import__(f"spinstab.impedance.{sub}", fromlist=[sub]), name, None)
            except ImportError:
                pass
    if fn is None:
        pytest.skip(f"spinstab.impedance.{name} not available yet")
    return fn


def soft(system, EI):
    return set_parameter(system, "rods[*].bending_stiffness", EI)


MOBILITY_CASES = {
    "prolate_radial": load_system(EXAMPLES / "prolate_radial_booms.toml"),
    "axial": load_system(EXAMPLES / "axial_booms.toml"),
    "dual_spin": load_system(EXAMPLES / "dual_spin.toml"),
    "unsymmetric_rotor_h_tip": soft(STIFF_CASES["unsymmetric_rotor"], 60.0),
    "I12": soft(STIFF_CASES["I12"], 50.0),
    "dual_spin_axial_fixed": soft(STIFF_CASES["dual_spin_axial"], 300.0).replace(translation="fixed"),
    "axial_tip_mass_damped_unequal": System(
        1.5, Body(300.0, (200.0, 230.0, 330.0)),
        (Rod("axial", 2.5, 0.8, 400.0, root=0.5, direction="+3", tip_mass=0.6, damping=0.01),
         Rod("axial", 2.0, 0.8, 300.0, root=-0.4, direction="-3", tip_mass=0.2, damping=0.02)
         ) + radial_pair(length=3.0, tip_mass=0.3, damping=0.01)),
}


@pytest.mark.parametrize("case", sorted(MOBILITY_CASES))
def test_mobility_converges_to_inverse_exact_impedance(case):
    system = MOBILITY_CASES[case]
    impedance_matrix = exact("impedance_matrix")
    W = system.spin_rate
    h = 3 if system.fixed_translation else 6
    svals = [W * (0.3 + 0.2j), W * (0.05 + 0.7j), W * (0.1 + 1.3j), W * (-0.2 + 0.5j)]
    ref = [np.linalg.inv(impedance_matrix(system, s)[:h, :h]) for s in svals]

    def err(n, basis):
        m = ModalModel(system, n, basis)
        return max(np.abs(m.mobility(s) - r).max() / np.abs(r).max() for s, r in zip(svals, ref))

    rot = [err(n, "rotating") for n in (2, 4, 8, 16)]
    assert rot[-1] < 1e-8
    assert rot[0] > rot[1] > rot[2] > rot[3]
    cant = [err(n, "cantilever") for n in (4, 16)]
    assert cant[1] < 1e-5 and cant[1] < cant[0] / 10


@pytest.mark.parametrize("case", ["prolate_radial", "unsymmetric_rotor_h_tip", "dual_spin_axial_fixed"])
def test_impedance_matrix_converges_entrywise(case):
    system = MOBILITY_CASES[case]
    h = 3 if system.fixed_translation else 6
    s = system.spin_rate * (0.15 + 0.45j)
    A = exact("impedance_matrix")(system, s)[:h, :h]
    AN = ModalModel(system, 16, "rotating").impedance(s)
    assert np.abs(AN - A).max() < 1e-8 * np.abs(A).max()


MARGIN_CASES = {
    "prolate_radial": load_system(EXAMPLES / "prolate_radial_booms.toml"),
    "false_stability_example": load_system(EXAMPLES / "false_stability_radial_booms.toml"),
    "unsymmetric_rotor_fixed": soft(STIFF_CASES["unsymmetric_rotor"], 60.0).replace(translation="fixed"),
    "I12": soft(STIFF_CASES["I12"], 50.0),
    "axial": load_system(EXAMPLES / "axial_booms.toml"),
    "axial_tip_mass_damped_unequal": MOBILITY_CASES["axial_tip_mass_damped_unequal"],
}


@pytest.mark.parametrize("basis", ["cantilever", "rotating"])
@pytest.mark.parametrize("case", sorted(MARGIN_CASES))
def test_margin_converges_monotonically_from_the_stable_side(case, basis):
    system = MARGIN_CASES[case]
    K = exact("margin_matrix")(system)
    Ks = [ModalModel(system, n, basis).margin_matrix() for n in range(1, 13)]
    scale = np.abs(K).max()
    for a, b in zip(Ks, Ks[1:]):
        # nested Ritz bases: K_N decreases in the Loewner order ...
        assert np.linalg.eigvalsh(a - b).min() >= -1e-12 * scale
    for KN in Ks:
        # ... and stays above the exact K (truncation is stiff: the stable side)
        assert np.linalg.eigvalsh(KN - K).min() >= -1e-10 * scale
    margins = [np.linalg.eigvalsh(k)[0] for k in Ks]
    assert all(a >= b - 1e-12 * scale for a, b in zip(margins, margins[1:]))
    tol = {"rotating": 2e-6, "cantilever": 1e-2}[basis]  # cantilever: slow for small eps
    assert np.abs(Ks[-1] - K).max() < tol * scale


def test_margin_convergence_rate_is_algebraic_and_slow_for_cable_like_booms():
    ex = load_system(EXAMPLES / "false_stability_radial_booms.toml")
    rates, err8 = {}, {}
    for EI in (2.0, 2000.0):  # eps = 2.3e-3 and 2.3
        c = convergence(soft(ex, EI), "margin", modes="1..16")
        rates[EI], err8[EI] = c.rates, {b: c.errors[b][7] for b in c.errors}
        assert all(c.monotone.values()) and all(c.stable_side.values())
    # measured: cantilever 4.1 (eps 2.3e-3) and 5.2 (eps 2.3), rotating 5.1 and 5.5
    for EI in rates:
        for b in rates[EI]:
            assert 3.5 < rates[EI][b] < 6.5
    assert rates[2.0]["cantilever"] < rates[2000.0]["cantilever"]
    # the root boundary layer: eight non-rotating modes err by 1e-2 at eps = 2.3e-3
    assert err8[2.0]["cantilever"] > 1e-3 > 1e-8 > err8[2000.0]["cantilever"]
    assert err8[2.0]["rotating"] < 1e-2 * err8[2.0]["cantilever"]


def test_critical_spin_rate_converges_from_the_stable_side():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    stability = exact("stability")
    c = convergence(system, "critical", modes=[1, 2, 4, 8], path="spin_rate", lo=0.3, hi=1.2,
                    samples=9)
    Wc = c.exact
    assert stability(set_parameter(system, "spin_rate", Wc * (1 - 1e-6))).stable
    assert not stability(set_parameter(system, "spin_rate", Wc * (1 + 1e-6))).stable
    for b in ("cantilever", "rotating"):
        vals = c.values[b]
        assert all(v > Wc for v in vals)  # the N-mode limit lies in the exact unstable region
        assert c.monotone[b] and c.stable_side[b]
    assert c.errors["rotating"][-1] < 1e-7 and c.errors["cantilever"][-1] < 1e-6
    assert c.errors["cantilever"][0] > 3e-3  # one non-rotating mode: 0.4 % too high


def test_false_stability_example_radial_booms(tmp_path):
    system = load_system(EXAMPLES / "false_stability_radial_booms.toml")
    res = false_stability(system, "spin_rate", 0.3, 3.0, modes=(1, 2), samples=25)
    assert len(res.exact.critical) == 1
    Wc = res.exact.critical[0]
    assert Wc == pytest.approx(0.79199, rel=1e-4)
    for n in (1, 2):
        (a, b), = res.intervals[n]
        assert a == pytest.approx(Wc, rel=1e-9)
        assert res.widths[n] >= 0.05
        assert a < system.spin_rate < b  # the nominal spin rate is falsely cleared
    assert res.intervals[1] == [[pytest.approx(Wc), 3.0]]  # one mode: stable up to 3 rad/s
    assert res.intervals[2][0][1] == pytest.approx(1.46885, rel=1e-4)
    assert not exact("stability")(system).stable
    assert ModalModel(system, 2).stability().stable
    # enough rotating modes close the gap to below 1e-5
    res16 = false_stability(system, "spin_rate", 0.3, 3.0, modes=(16,), basis="rotating", samples=25)
    assert res16.widths[16] < 1e-5
    fig = res.plot(system, samples=12)
    fig.savefig(tmp_path / "fs.png")
    assert (tmp_path / "fs.png").stat().st_size > 1000


def test_axial_rods_margin_converges_to_kulla_eq32():
    # Kulla eq. 28/32 with Z9 from F15-F17 (eq. 20c, 26b) at omega = 0 (nu = W):
    # K = I3 - I1 - 2 mu l^3 Z9 for two equal opposite axial rods (translation decoupled)
    system = load_system(EXAMPLES / "axial_booms.toml")
    fr = system.rod_frames[0]
    lam, rho = fr.epsilon ** -0.25, fr.rho
    ch, sh, c, s = np.cosh(lam), np.sinh(lam), np.cos(lam), np.sin(lam)
    d = ch * c + 1
    F15 = -lam * (ch * s - sh * c) / d + lam ** 4 / 3
    F16 = lam ** 2 * sh * s / d - lam ** 4 / 2
    F17 = -lam ** 3 * (ch * s + sh * c) / d + lam ** 4
    Z9 = (-F15 + 2 * rho * F16 - rho ** 2 * F17) / lam ** 4
    J = system.mass_properties.inertia
    K = J[2, 2] - J[0, 0] - 2 * fr.rod.mass_per_length * fr.rod.length ** 3 * Z9
    errs = []
    for n in (1, 2, 4, 8):
        for translation in ("free", "fixed"):
            m = ModalModel(system.replace(translation=translation), n).stability().margin
            assert m >= K
        errs.append(m - K)
    assert errs[-1] < 2e-10 * K and errs[0] / errs[-1] > 1e4


@pytest.mark.parametrize("case,freq_tol,growth_tol", [("prolate_radial", 1e-8, 1e-6),
                                                      ("axial", 1e-10, 1e-8),
                                                      ("dual_spin", 1e-10, 1e-8)])
def test_nutation_frequency_converges_to_exact(case, freq_tol, growth_tol):
    natural_frequencies = exact("natural_frequencies")
    system = MOBILITY_CASES[case]
    ref = natural_frequencies(system).nutation
    errs = []
    for n in (4, 16):
        nu = ModalModel(system, n, "rotating").nutation()
        assert nu.direction == ref.direction
        errs.append(abs(nu.frequency - ref.frequency) / ref.frequency)
    # measured at 16 modes: 2.5e-9 (prolate), 7e-12 (axial), 4e-13 (dual spin)
    assert errs[1] < freq_tol and errs[1] < errs[0]
    assert nu.growth_rate == pytest.approx(ref.growth_rate, rel=growth_tol)


def test_modal_critical_values_agree_with_the_exact_boundary_procedure():
    # same scan-and-bracket on both models: a pair of axial rods spun up towards and through
    # its first bending frequency. The margin has a pole at the supercritical boundary and
    # is negative just below it, so the verdict changes once, at the margin boundary.
    from spinstab import Body, System
    from spinstab.modal import exact_critical_values

    # (an unsymmetric hub: the exact K must not vanish as a whole at the margin boundary)
    system = System(2.0, Body(400.0, (300.0, 330.0, 420.0)), axial_pair(bending_stiffness=200.0))
    ex = exact_critical_values(system, "spin_rate", 0.5, 8.0, samples=17)
    md = critical_values(system, "spin_rate", 0.5, 8.0, 8, samples=17)
    assert ex.kinds == md.kinds == ["margin"]
    assert md.critical[0] == pytest.approx(ex.critical[0], rel=1e-8)
    assert md.critical[0] >= ex.critical[0]
    assert ex.stable_intervals == [[0.5, pytest.approx(ex.critical[0])]]
    fast = set_parameter(system, "spin_rate", 7.0)
    assert exact("stability")(fast).supercritical_rods == [0, 1]
    assert ModalModel(fast, 8).stability().supercritical_rods == [0, 1]


def test_convergence_of_the_signed_nutation_frequency():
    system = load_system(EXAMPLES / "prolate_radial_booms.toml")
    c = convergence(system, "nutation", modes=[2, 4, 8, 16])
    assert c.exact < 0  # retrograde beyond the limit, in the exact model too
    for b in ("cantilever", "rotating"):
        assert all(v < 0 for v in c.values[b])
        assert all(e1 > e2 for e1, e2 in zip(c.errors[b], c.errors[b][1:]))
        assert c.monotone[b]
    # measured: 16 modes 3.6e-7 (cantilever), 2.5e-9 (rotating)
    assert c.errors["cantilever"][-1] < 1e-6 and c.errors["rotating"][-1] < 1e-8
