"""The N-mode model: closed-form limits, structure, decoupling, verdict vs poles."""

import numpy as np
import pytest

from spinstab import Body, Rod, Rotor, System, load_system, set_parameter
from spinstab.errors import ConfigError
from spinstab.modal import ModalModel
from spinstab.modal.shapes import cantilever_betas

from conftest import EXAMPLES


def radial_pair(azimuth=0.0, **kw):
    base = dict(length=6.0, mass_per_length=0.3, bending_stiffness=40.0, root=0.8)
    base.update(kw)
    return tuple(Rod("radial", azimuth_deg=azimuth + a, **base) for a in (0.0, 180.0))


def axial_pair(**kw):
    base = dict(length=3.0, mass_per_length=1.0, bending_stiffness=2000.0)
    base.update(kw)
    return (Rod("axial", root=0.6, direction="+3", **base), Rod("axial", root=-0.6, direction="-3", **base))


def rigid_nutation(system):
    """The rigid gyrostat's rigid-limit body-frame nutation frequency, principal transverse axes."""
    J, W, R = system.mass_properties.inertia, system.spin_rate, system.rotor_momentum
    I1, I2 = np.linalg.eigvalsh(J[:2, :2])
    I3 = J[2, 2]
    return np.sqrt((W * (I3 - I1) + R) * (W * (I3 - I2) + R) / (I1 * I2))


def rigid_margin_matrix(system):
    J, W, R = system.mass_properties.inertia, system.spin_rate, system.rotor_momentum
    return np.array([[J[2, 2] - J[0, 0], -J[0, 1]], [-J[0, 1], J[2, 2] - J[1, 1]]]) + R / W * np.eye(2)


STIFF_CASES = {
    # unsymmetric hub, rotor, radial rods with tip masses and height offsets
    "unsymmetric_rotor": System(1.5, Body(300.0, (200.0, 240.0, 280.0)),
                                radial_pair(tip_mass=0.5, height=0.3) + radial_pair(90.0, length=4.0),
                                (Rotor(25.0),)),
    # rods on a diagonal: I12 != 0 (composite tensor component)
    "I12": System(1.2, Body(300.0, (250.0, 260.0, 330.0)), radial_pair(30.0, length=5.0)),
    # dual spin: prolate platform stabilised by the rotor, axial and radial rods
    "dual_spin_axial": System(0.5, Body(600.0, (500.0, 520.0, 300.0)),
                              radial_pair(length=2.5, mass_per_length=0.8, tip_mass=1.5) + axial_pair(),
                              (Rotor(150.0),)),
}


@pytest.mark.parametrize("case", sorted(STIFF_CASES))
def test_rigid_limit_nutation_unsymmetric_hub(case):
    system = STIFF_CASES[case]
    ref = rigid_nutation(system)
    errs = []
    for EI in (1e7, 1e8):
        stiff = set_parameter(system, "rods[*].bending_stiffness", EI)
        nu = ModalModel(stiff, 3).nutation()
        assert nu.direction == "prograde"  # oblate (or rotor-stabilised): nutation in the sense of the spin
        errs.append(abs(nu.frequency - ref) / ref)
    # the elastic correction is O(1/EI): relative error < 1e-5 and ten times smaller at 10 EI
    assert errs[1] < 1e-6
    assert 8 < errs[0] / errs[1] < 12


@pytest.mark.parametrize("case", sorted(STIFF_CASES))
def test_rigid_limit_margin_matrix(case):
    system = STIFF_CASES[case]
    K0 = rigid_margin_matrix(system)
    errs = []
    for EI in (1e7, 1e8):
        K = ModalModel(set_parameter(system, "rods[*].bending_stiffness", EI), 2).margin_matrix()
        assert np.all(np.linalg.eigvalsh(K0 - K) >= -1e-9)  # elastic dI destabilises
        errs.append(np.abs(K - K0).max() / np.abs(K0).max())
    assert errs[1] < 1e-6 and 8 < errs[0] / errs[1] < 12
    if case == "I12":
        assert abs(system.mass_properties.inertia[0, 1]) > 10


def test_margin_matrix_symmetric_general_configuration():
    system = STIFF_CASES["unsymmetric_rotor"]
    for translation in ("free", "fixed"):
        for basis in ("cantilever", "rotating"):
            m = ModalModel(system.replace(translation=translation), 5, basis)
            assert m.margin_asymmetry() < 1e-12
    m = ModalModel(STIFF_CASES["I12"], 4)
    assert m.margin_asymmetry() < 1e-12
    assert abs(m.margin_matrix()[0, 1]) > 1


def test_state_space_names_shapes_and_frequency_response():
    system = load_system(EXAMPLES / "dual_spin.toml")
    m = ModalModel(system, 3)
    ss = m.state_space()
    assert ss.ninputs == 6 and ss.noutputs == 6 and ss.nstates == 6 + 2 * 2 * 2 * 3
    assert list(ss.input_labels) == ["M1", "M2", "M3", "K1", "K2", "K3"]
    assert list(ss.output_labels) == ["Omega1", "Omega2", "Omega3", "c1", "c2", "c3"]
    assert "rod1.w3" in ss.state_labels and "rod0.v1_dot" in ss.state_labels
    W = system.spin_rate
    for s in (W * (0.2 + 0.3j), W * (0.05 + 1.7j), -0.1 * W + 0.4j * W):
        # two code paths: python-control's C (sI - A)^-1 B and the condensed impedance
        mob = m.mobility(s)
        inv = np.linalg.inv(m.impedance(s))
        assert np.abs(mob - inv).max() < 1e-10 * np.abs(inv).max()
    fixed = ModalModel(system.replace(translation="fixed"), 3)
    fss = fixed.state_space()
    assert fss.ninputs == fss.noutputs == 3 and fixed.impedance(0.3j).shape == (3, 3)
    assert list(fss.input_labels) == ["M1", "M2", "M3"]
    assert m.impedance(np.array([0.1j, 0.2j])).shape == (2, 6, 6)


def test_rigid_part_of_impedance_is_kulla_eq24_eq25():
    # without rods A_N is A_rig + A_rot (eq. 24 with I12, eq. 25)
    system = System(1.3, Body(100.0, (50.0, 60.0, 80.0)), (), (Rotor(7.0),))
    A = ModalModel(system, 1).impedance(0.7j)
    W, R = 1.3, 7.0
    ref = np.zeros((6, 6), complex)
    ref[0, 0], ref[0, 1] = 0.7j * 50, W * (80 - 60) + R
    ref[1, 0], ref[1, 1] = -W * (80 - 50) - R, 0.7j * 60
    ref[2, 2] = 0.7j * 80
    ref[3, 3] = ref[4, 4] = ref[5, 5] = 0.7j * 100
    ref[3, 4], ref[4, 3] = -W * 100, W * 100
    assert np.abs(A - ref).max() < 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("lam", [2, 6, 12])
def test_hodges_rutkowski_decoupled_radial_frequencies(lam):
    # two opposite rods rooted on the spin axis (rho = 0): decoupled frequencies of the
    # rotating basis = rotating cantilever table (flap 1-3, in-plane 1)
    from test_modal_shapes import HODGES_RUTKOWSKI, TABLE_TOL
    l, mu, EI = 2.0, 0.5, 30.0
    W = lam * np.sqrt(EI / (mu * l ** 4))
    system = System(W, Body(50.0, (40.0, 40.0, 60.0)), radial_pair(length=l, mass_per_length=mu,
                                                                   bending_stiffness=EI, root=0.0))
    assert system.rod_frames[0].rho == 0.0
    unit = np.sqrt(EI / (mu * l ** 4))
    f = ModalModel(system, 3, "rotating").decoupled_frequencies(0) / unit
    flap1, flap2, flap3, inplane1 = HODGES_RUTKOWSKI[lam]
    for ref in (flap1, flap2, flap3, inplane1):
        assert np.min(np.abs(f - ref)) < TABLE_TOL
    # cantilever basis: Rayleigh-Ritz from above, converging
    prev = np.inf
    for n in (1, 2, 4, 8, 16):
        fc = ModalModel(system, n).decoupled_frequencies(0) / unit
        lowest_flap = np.min(fc[np.abs(fc - flap1) < 0.5])
        assert flap1 - TABLE_TOL < lowest_flap <= prev
        prev = lowest_flap
    assert prev == pytest.approx(flap1, rel=1e-4)  # algebraic convergence, slow at large lambda


def test_decoupled_axial_frequencies_come_in_pairs():
    rods = axial_pair(tip_mass=0.4)
    system = System(2.0, Body(400.0, (300.0, 300.0, 420.0)), rods)
    fr = system.rod_frames[0]
    rod = fr.rod
    wn = cantilever_betas(3, fr.tip_mass_ratio) ** 2 * np.sqrt(rod.bending_stiffness
                                                               / (rod.mass_per_length * rod.length ** 4))
    f = ModalModel(system, 3).decoupled_frequencies(0)
    ref = np.sort(np.r_[wn - 2.0, wn + 2.0])
    assert np.allclose(f, ref, rtol=1e-10)


def test_supercritical_axial_rod_is_unstable_even_with_positive_margin():
    rods = axial_pair(bending_stiffness=20.0, damping=0.02)
    system = System(2.0, Body(400.0, (300.0, 300.0, 600.0)), rods)
    fr = system.rod_frames[0]
    assert fr.epsilon * cantilever_betas(1)[0] ** 4 < 1  # W above the first bending frequency
    m = ModalModel(system, 4)
    st = m.stability()
    assert st.supercritical_rods == [0, 1] and not st.stable
    assert m.rod_static_indicator() < 0
    assert np.max(m.poles().real) > 1e-4


VERDICT_CASES = [
    ("prolate EI=40 (unstable)", load_system(EXAMPLES / "prolate_radial_booms.toml"), False),
    ("prolate EI=400 (stable)", set_parameter(load_system(EXAMPLES / "prolate_radial_booms.toml"),
                                              "rods[*].bending_stiffness", 400.0), True),
    ("axial booms", load_system(EXAMPLES / "axial_booms.toml"), True),
    ("dual spin", load_system(EXAMPLES / "dual_spin.toml"), True),
    ("dual spin, rotor off", set_parameter(load_system(EXAMPLES / "dual_spin.toml"),
                                           "rotors[0].momentum", 0.0), False),
    ("unsymmetric, fixed", STIFF_CASES["unsymmetric_rotor"].replace(translation="fixed"), None),
]


@pytest.mark.parametrize("name,system,expected", VERDICT_CASES, ids=[c[0] for c in VERDICT_CASES])
def test_stability_verdict_matches_damped_poles(name, system, expected):
    system = set_parameter(system, "rods[*].damping", 0.02)
    m = ModalModel(system, 4)
    st = m.stability()
    if expected is not None:
        assert st.stable is expected
    p = m.poles()
    growth = np.max(p.real)
    scale = np.abs(p).max()
    if st.stable:
        assert growth < 1e-12 * scale  # only the trivial roots 0, +-jW on the axis
    else:
        assert growth > 1e-7


def test_suppressing_translation_makes_the_system_less_stable():
    # rods above the composite equatorial plane couple rotation and translation
    rods = radial_pair(height=0.6, tip_mass=0.3) + radial_pair(90.0, height=0.6)
    system = System(1.2, Body(150.0, (120.0, 120.0, 100.0)), rods)
    assert abs(system.rod_frames[0].h) > 0.3
    for basis in ("cantilever", "rotating"):
        free = ModalModel(system, 6, basis).margin_matrix()
        fixed = ModalModel(system.replace(translation="fixed"), 6, basis).margin_matrix()
        gap = np.linalg.eigvalsh(free - fixed)
        assert gap.min() > 1e-3  # free translation adds a positive (stabilising) term
    # h = 0 pairs: translation decouples, free = fixed
    flat = System(1.2, Body(150.0, (120.0, 120.0, 100.0)), radial_pair() + radial_pair(90.0))
    assert np.allclose(ModalModel(flat, 4).margin_matrix(),
                       ModalModel(flat.replace(translation="fixed"), 4).margin_matrix(), rtol=1e-13)


def test_kulla_decoupling_statements():
    W = 1.2
    s = W * (0.1 + 0.6j)
    # two equal opposite radial rods: c3 and Omega3~ decouple from the rest
    A = ModalModel(System(W, Body(200.0, (150.0, 170.0, 200.0)),
                          radial_pair(height=0.4, tip_mass=0.2)), 4).impedance(s)
    big = np.abs(A).max()
    for k in (2, 5):
        others = [i for i in range(6) if i != k]
        assert np.abs(A[k, others]).max() < 1e-13 * big and np.abs(A[others, k]).max() < 1e-13 * big
    # radial pairs at h = 0: rotation decouples from translation
    A = ModalModel(System(W, Body(200.0, (150.0, 170.0, 200.0)), radial_pair() + radial_pair(90.0)),
                   4).impedance(s)
    assert np.abs(A[:3, 3:]).max() < 1e-13 * np.abs(A).max()
    assert np.abs(A[3:, :3]).max() < 1e-13 * np.abs(A).max()
    # two equal opposite axial rods: rotation decouples from translation
    A = ModalModel(System(2.0, Body(400.0, (300.0, 300.0, 420.0)), axial_pair()), 4).impedance(s)
    assert np.abs(A[:3, 3:]).max() < 1e-13 * np.abs(A).max()
    # a single radial rod (with a counterweight hub) couples them
    single = System(W, Body(200.0, (150.0, 170.0, 200.0)), (Rod("radial", 4.0, 0.3, 40.0, root=0.5),))
    A = ModalModel(single, 4).impedance(s)
    assert np.abs(A[:3, 3:]).max() > 1e-3 * np.abs(A).max()


def test_undamped_nutation_growth_rate_is_zero():
    system = set_parameter(load_system(EXAMPLES / "axial_booms.toml"), "rods[*].damping", 0.0)
    nu = ModalModel(system, 4).nutation()
    assert nu.growth_rate == 0.0 and nu.frequency > 0 and nu.direction == "prograde"


def test_bad_arguments_name_the_key():
    system = load_system(EXAMPLES / "dual_spin.toml")
    with pytest.raises(ConfigError, match="modes"):
        ModalModel(system, 0)
    with pytest.raises(ConfigError, match="modes"):
        ModalModel(system, 2.5)
    with pytest.raises(ConfigError, match="basis"):
        ModalModel(system, 2, "legendre")
    with pytest.raises(ConfigError, match="rod"):
        ModalModel(system, 2).decoupled_frequencies(7)
