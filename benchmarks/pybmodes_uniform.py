"""A uniform rotating cantilever in pybmodes (optional benchmark dependency).

pybmodes (https://github.com/SMI-Lab-Inha/pyBModes, Apache 2.0) is a Python port of
NREL's BModes: a 15-DOF-per-element finite-element model of a rotating blade (axial
u: cubic Lagrange; lag v and flap w: Hermite cubics; torsion: quadratic), with the
centrifugal stiffening of the flap and lag bending and the in-plane centrifugal
softening -W^2 mu v. It is driven by a BModes ``.bmi`` main deck plus a
section-properties ``.dat`` table; this module writes both for a uniform blade
(the format of pybmodes' own sample ``03_rotating_uniform_blade``) into a
directory and reads them back with the public ``pybmodes.models.RotatingBlade``.

Dimensionless case -> deck: length l = 1 m, mu = 1 kg/m, EI_flap = EI_edge = 1 N m^2,
so sqrt(EI / (mu l^4)) = 1 rad/s and the spin rate W = lambda rad/s
(``rot_rpm = 30 lambda / pi``); hub radius 0, no precone, no pitch, no tip mass, no
gravity (``RotatingBlade.run`` leaves gravity out). The beam theory of the table is
inextensible, without rotary inertia and torsion: the deck makes the axial stiffness
``EA = AXIAL_RATIO * EI / l^2`` and the flap/lag mass moments of inertia
``ROTARY_INERTIA * mu l^2``, with GJ = EI, so that axial and torsion modes lie far
above the third flap mode (the mode filter below drops any twist-dominated mode).
Measured: raising EA to 1e8 EI / l^2, or the inertias to 1e-8 mu l^2, moves the
flap 1-3 and lag 1 frequencies at 20 and 80 elements by less than 1e-10 relative
(lambda = 0, 4, 12).

pybmodes has no default mesh for a deck (the ``.bmi`` lists its element boundaries);
its sample uniform-blade decks use 20 equal elements, taken as its default accuracy.
Its cubic Hermite elements converge as h^4: relative errors ~1.6e-5 (flap 3) at 20
elements, < 1e-6 from 44 elements on; beyond ~160 elements round-off stops the
convergence of the lowest modes (at 320 elements flap 1 and lag 1 are off by 1e-8 to
4e-7 while flap 3 agrees with spinstab to 4e-10).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

#: EA l^2 / EI: axial stiffness of the deck (pybmodes' ElastoDyn adapter uses 1e6).
AXIAL_RATIO = 1e6
#: flap and lag mass moments of inertia per length, over mu l^2.
ROTARY_INERTIA = 1e-12
#: GJ / EI.
TORSION_RATIO = 1.0

_BMI = """==========================   Main Input File   ==========================
Uniform rotating cantilever, dimensionless speed lambda = {lam!r} (spinstab benchmark)

--------- General parameters ---------------------------------------------------------------------
false     Echo        Echo input file contents to *.echo file if true.
1         beam_type   1: blade, 2: tower (-)
{rpm!r}   rot_rpm:    rotor speed (rpm)
1.0       rpm_mult:   rotor speed multiplicative factor (-)
{length!r}  radius:     blade tip radius (m)
0.0       hub_rad:    hub radius (m)
0.        precone:    built-in precone angle (deg)
0.        bl_thp:     blade pitch setting (deg)
1         hub_conn:   1 = cantilevered root
20        modepr:     number of modes to be printed (-)
t         TabDelim    (true: tab-delimited output tables)
f         mid_node_tw  (false: no mid-node twist outputs)

--------- Blade-tip or tower-top mass properties --------------------------------------------
0.        tip_mass    blade-tip mass (kg)
0.        cm_loc      tip-mass c.m. transverse offset (m)
0.        cm_axial    tip-mass c.m. axial offset (m)
0.        ixx_tip     (kg-m^2)
0.        iyy_tip     (kg-m^2)
0.        izz_tip     (kg-m^2)
0.        ixy_tip     (kg-m^2)
0.        izx_tip     (kg-m^2)
0.        iyz_tip     (kg-m^2)

--------- Distributed-property identifiers --------------------------------------------------------
1         id_mat:     material_type [1: isotropic]
'{sec}' sec_props_file   name of beam section properties file (-)

Property scaling factors..............................
1.0       sec_mass_mult:   mass density multiplier (-)
1.0       flp_iner_mult:   blade flap inertia multiplier (-)
1.0       lag_iner_mult:   blade lag inertia multiplier (-)
1.0       flp_stff_mult:   blade flap bending stiffness multiplier (-)
1.0       edge_stff_mult:  blade lag bending stiffness multiplier (-)
1.0       tor_stff_mult:   torsion stiffness multiplier (-)
1.0       axial_stff_mult: axial stiffness multiplier (-)
1.0       cg_offst_mult:   cg offset multiplier (-)
1.0       sc_offst_mult:   shear center multiplier (-)
1.0       tc_offst_mult:   tension center multiplier (-)

--------- Finite element discretization --------------------------------------------------
{nel}        nselt:     number of beam elements (-)
Distance of element boundary nodes from blade root (normalized wrt blade length), el_loc()
{el_loc}

END of Main Input File Data *********************************************************************
*************************************************************************************************
"""

_SEC_HEADER = """Uniform blade section properties (spinstab benchmark)
2         n_secs:     number of stations at which properties are specified (-)

sec_loc  str_tw  tw_iner   mass_den  flp_iner  edge_iner  flp_stff   edge_stff   tor_stff   axial_stff  cg_offst  sc_offst tc_offst
(-)      (deg)   (deg)     (kg/m)    (kg-m)    (kg-m)     (Nm^2)     (Nm^2)      (Nm^2)     (N)         (m)       (m)      (m)
"""


def write_uniform_blade(directory, lam: float, n_elements: int = 20, length: float = 1.0,
                        mass_per_length: float = 1.0, bending_stiffness: float = 1.0) -> pathlib.Path:
    """Write a ``.bmi`` deck and its section table for a uniform rotating cantilever.

    Parameters
    ----------
    directory : str or path
        Existing directory; files ``uniform_<lam>_<n>.bmi`` / ``.dat`` are written there.
    lam : float
        Dimensionless spin rate W / sqrt(EI / (mu l^4)) (>= 0).
    n_elements : int
        Number of equal finite elements (pybmodes' sample deck uses 20).
    length, mass_per_length, bending_stiffness : float
        l [m], mu [kg/m], EI [N m^2] (flap = edge).

    Returns
    -------
    pathlib.Path
        The ``.bmi`` path.
    """
    directory = pathlib.Path(directory)
    omega_ref = math.sqrt(bending_stiffness / (mass_per_length * length ** 4))  # rad/s
    rpm = lam * omega_ref * 30.0 / math.pi
    stem = f"uniform_{lam:g}_{n_elements}"
    sec = directory / f"{stem}.dat"
    mu, ei = mass_per_length, bending_stiffness
    iner = ROTARY_INERTIA * mu * length ** 2
    row = (f"{mu!r} {iner!r} {iner!r} {ei!r} {ei!r} {TORSION_RATIO * ei!r} "
           f"{AXIAL_RATIO * ei / length ** 2!r} 0.0 0.0 0.0\n")
    sec.write_text(_SEC_HEADER + "0.0 0.0 0.0 " + row + "1.0 0.0 0.0 " + row)
    el_loc = " ".join(repr(float(x)) for x in np.linspace(0.0, 1.0, n_elements + 1))
    bmi = directory / f"{stem}.bmi"
    bmi.write_text(_BMI.format(lam=lam, rpm=rpm, length=float(length), sec=sec.name, nel=n_elements,
                               el_loc=el_loc))
    return bmi


def cantilever_frequencies(bmi_path, n_flap: int = 3, n_lag: int = 1, check_model: bool = False):
    """Flap and lag frequencies [rad/s] of the blade in ``bmi_path`` (from pybmodes).

    Bending modes are told apart by their nodal shapes (flap w vs lag v energy); with
    equal stiffness and W = 0 each flap mode is degenerate with a lag mode and the
    eigensolver may return any mix of the pair: the more flap-like member is taken
    as the flap mode.

    Returns
    -------
    (ndarray shape (n_flap,), ndarray shape (n_lag,))
    """
    from pybmodes.models import RotatingBlade

    result = RotatingBlade(bmi_path).run(n_modes=2 * (n_flap + n_lag) + 4, check_model=check_model)
    omega = 2 * np.pi * np.asarray(result.frequencies)
    modes = []
    for w, sh in zip(omega, result.shapes):
        flap = np.sum(sh.flap_disp ** 2) + np.sum(sh.flap_slope ** 2)
        lag = np.sum(sh.lag_disp ** 2) + np.sum(sh.lag_slope ** 2)
        twist = np.sum(sh.twist ** 2)
        if flap + lag > twist:  # a bending mode (axial/torsion modes are far above)
            modes.append((w, flap / (flap + lag)))
    flap, lag = [], []
    i = 0
    while i < len(modes):
        if i + 1 < len(modes) and abs(modes[i + 1][0] - modes[i][0]) <= 1e-6 * modes[i][0]:
            a, b = sorted(modes[i:i + 2], key=lambda m: -m[1])  # degenerate pair
            flap.append(a[0])
            lag.append(b[0])
            i += 2
            continue
        (flap if modes[i][1] >= 0.5 else lag).append(modes[i][0])
        i += 1
    if len(flap) < n_flap or len(lag) < n_lag:
        raise RuntimeError(f"pybmodes: found {len(flap)} flap and {len(lag)} lag modes in {bmi_path}")
    return np.array(flap[:n_flap]), np.array(lag[:n_lag])
