"""The exudyn model of a spinning flexible body, built from a :class:`~spinstab.System`.

Nothing here knows the linearised theory: the model is the nonlinear
multibody system (rigid hub, nonlinear 3D ANCF cable elements, point tip
masses, rigid rotors on frictionless revolute joints), set up in steady spin
and handed to exudyn's implicit integrator by :mod:`spinstab.multibody.simulation`.
See ``multibody/DESIGN.md`` for the choices and their measurements and
``multibody/DERIVATION.md`` for the initial-state formulas.

Frames and units
----------------
The inertial frame coincides at t = 0 with Kulla's body frame: origin at the
composite (undeformed) centre of mass, axes along the body axes. Everything
is SI (m, kg, s, rad/s, N, N m^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..derived import cantilever_eigenvalues
from ..errors import ConfigError
from ..system import RADIAL, System

#: Default number of cable elements per rod (DESIGN.md, "Element count").
DEFAULT_ELEMENTS = 4

#: Target centrifugal axial strain at the root of a radial rod: the axial
#: stiffness EA is chosen so that the steady-spin root strain is this value
#: (DESIGN.md, "Axial stiffness").
DEFAULT_AXIAL_STRAIN = 1e-5

#: Lower bound of EA in units of EI / l^2 (governs axial rods, which carry no
#: centrifugal tension, and slowly spinning radial rods).
MIN_AXIAL_STIFFNESS_RATIO = 1e6

#: Fraction of the largest admissible axial inertia that a rotor takes out of
#: the central body's inertia (DESIGN.md, "Rotors").
ROTOR_INERTIA_FRACTION = 0.5

#: Factor on the hub's inertia for a "driven" hub (constant spin about an
#: inertially fixed axis, used to measure the rods' decoupled frequencies).
DRIVE_FACTOR = 1e9

#: Fraction of the central body's mass given to the rotors together (they sit
#: at the body's centre of mass, so the split changes nothing physical).
ROTOR_MASS_FRACTION = 0.05


@dataclass
class RodModel:
    """Bookkeeping of one rod in the exudyn model.

    Attributes
    ----------
    index : int
        Rod index in ``System.rods``.
    nodes : list of int
        exudyn node numbers (``NodePointSlope1``), root first, ``elements + 1`` of them.
    elements : list of int
        exudyn object numbers of the ``ObjectANCFCable`` elements.
    positions : ndarray, shape (elements + 1, 3)
        Undeformed node positions, m, at t = 0 (inertial = body frame).
    arc : ndarray, shape (elements + 1,)
        Arc length of each node from the root, m.
    axial_stiffness : float
        EA used, N.
    tension : ndarray, shape (elements + 1,)
        Centrifugal tension of the steady spin at the nodes, N (pre-stretch).
    aux_node : int
        The massless rigid node of the clamp (slides along the hub-fixed rod axis).
    tip_object : int or None
        ``ObjectMassPoint`` of the tip mass.
    """

    index: int
    nodes: list
    elements: list
    positions: np.ndarray
    arc: np.ndarray
    axial_stiffness: float
    tension: np.ndarray
    aux_node: int
    tip_object: int | None


@dataclass
class RotorModel:
    """A rotor in the exudyn model: rigid body on a revolute joint about the hub's axis 3.

    Attributes
    ----------
    node, body : int
        exudyn node and object numbers.
    mass : float
        kg (taken out of the central body's mass).
    inertia : tuple of 3 floats
        Principal moments (transverse, transverse, axial) about its centre, kg m^2
        (taken out of the central body's inertia).
    relative_rate : float
        Spin relative to the hub at t = 0, rad/s: momentum / axial inertia.
    """

    node: int
    body: int
    mass: float
    inertia: tuple
    relative_rate: float


@dataclass
class MultibodyModel:
    """An assembled exudyn model of a :class:`~spinstab.System` in steady spin.

    Built by :func:`build_model`; integrated by
    :func:`spinstab.multibody.simulation.integrate`.

    Attributes
    ----------
    system : System
    elements : int
        Cable elements per rod.
    perturbation : float
        Transverse angular-velocity perturbation at t = 0, as a fraction of the
        spin rate, about body axis 1.
    omega0 : ndarray, shape (3,)
        Initial angular velocity of every part, rad/s, body (= inertial) axes.
    SC, mbs : exudyn SystemContainer and MainSystem
    hub_node, hub_body : int
    hub_mass : float
        Mass of the hub rigid body (body mass minus rotor masses), kg.
    hub_inertia : ndarray, shape (3,)
        Principal moments of the hub rigid body about its centre of mass
        (body inertia minus rotor inertias), kg m^2.
    hub_position : ndarray, shape (3,)
        Initial position of the hub's (= central body's) centre of mass, m.
    rods : list of RodModel
    rotors : list of RotorModel
    rate_sensor : int
        Sensor of the hub's body-frame angular velocity (``AngularVelocityLocal``).
    """

    system: System
    elements: int
    perturbation: float
    omega0: np.ndarray
    SC: object
    mbs: object
    hub_node: int
    hub_body: int
    hub_mass: float
    hub_inertia: np.ndarray
    hub_position: np.ndarray
    rods: list = field(default_factory=list)
    rotors: list = field(default_factory=list)
    rate_sensor: int = -1
    ground_joint: int | None = None

    # -- state access (used by the invariants check and the tests) -----------

    def hub_rotation(self) -> np.ndarray:
        """Current rotation matrix of the hub (body to inertial), shape (3, 3)."""
        import exudyn as exu

        return np.asarray(self.mbs.GetNodeOutput(self.hub_node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)

    def node_state(self, node: int) -> tuple[np.ndarray, np.ndarray]:
        """Current (position-like, velocity-like) coordinates of a node incl. reference values."""
        import exudyn as exu

        mbs = self.mbs
        q = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
        q_ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        v = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t))
        return q_ref + q, v

    def perturb_rod_velocity(self, rod: int, velocity, modes: int = 0) -> None:
        """Add a bending velocity field to rod ``rod`` (before integration).

        ``modes = 0``: the node velocities get the shape of the rod's static
        deflection under a tip load, ``x^2 (3 l - x) / (2 l^3)`` (arc length x
        from the root), scaled so that the tip gets ``velocity`` (m/s, body
        axes, shape (3,); its component along the rod is ignored).
        ``modes = n``: the sum of the first n clamped-free (non-rotating)
        cantilever mode shapes, each normalised to a unit tip value, scaled by
        ``velocity / n``, so that every mode up to n is excited with a
        comparable amplitude. Used to measure the rod's own frequencies.
        """
        rm = self.rods[rod]
        fr = self.system.rod_frames[rod]
        e = fr.direction
        dv = np.asarray(velocity, dtype=float)
        dv = dv - (dv @ e) * e
        l = fr.rod.length
        for node, x in zip(rm.nodes, rm.arc):
            if modes <= 0:
                shape = x ** 2 * (3 * l - x) / (2 * l ** 3)
                dshape = (6 * l * x - 3 * x ** 2) / (2 * l ** 3)
            else:
                shape, dshape = cantilever_modes_sum(x / l, modes)
                dshape /= l
            v0 = np.asarray(self.mbs.GetNodeParameter(node, "initialVelocities"), dtype=float)
            v0[:3] += shape * dv
            v0[3:] += dshape * dv
            self.mbs.SetNodeParameter(node, "initialVelocities", list(v0))
        self.mbs.Assemble()


#: Most clamped-free shapes summed by :func:`cantilever_modes_sum`.
MAX_SUMMED_MODES = 6


def cantilever_modes_sum(xi, n: int):
    """Sum of the first n clamped-free mode shapes (unit tip value each) and its xi-derivative.

    ``phi_k(xi) = cosh(b xi) - cos(b xi) - s_k (sinh(b xi) - sin(b xi))``,
    ``s_k = (cosh b + cos b) / (sinh b + sin b)``, divided by ``phi_k(1)``;
    returns the mean of the n shapes and of their derivatives.
    """
    n = max(1, min(int(n), MAX_SUMMED_MODES))
    val = der = 0.0
    # roots of 1 + cos b cosh b = 0 (clamped-free, no tip mass), from the core
    for b in cantilever_eigenvalues(0.0, n).tolist():
        sk = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b))

        def phi(z):
            return math.cosh(b * z) - math.cos(b * z) - sk * (math.sinh(b * z) - math.sin(b * z))

        tip = phi(1.0)
        val += phi(xi) / tip
        der += b * (math.sinh(b * xi) + math.sin(b * xi) - sk * (math.cosh(b * xi) - math.cos(b * xi))) / tip
    return val / n, der / n


# ---------------------------------------------------------------------------
# construction


def _add_rigid_node(mbs, kind: str, position, rotation, velocity, omega, displacement=(0.0, 0.0, 0.0)) -> int:
    """Add a rigid-body node with reference ``position`` and orientation
    ``rotation`` (body to inertial, 3x3), initial ``displacement`` from the
    reference, translational ``velocity`` and angular velocity ``omega``
    (inertial components); returns the node number."""
    from exudyn.itemInterface import NodeRigidBodyRotVecLG, NodeRigidBodyRxyz
    from exudyn.rigidBodyUtilities import RotationMatrix2RotationVector, RotationMatrix2RotXYZ, RotXYZ2G

    R = np.asarray(rotation, dtype=float)
    omega = np.asarray(omega, dtype=float)
    if kind == "RotVecLG":
        # Lie-group node: velocity coordinates are the body-fixed angular velocity
        return mbs.AddNode(NodeRigidBodyRotVecLG(
            referenceCoordinates=list(position) + list(RotationMatrix2RotationVector(R)),
            initialCoordinates=list(displacement) + [0.0, 0.0, 0.0],
            initialVelocities=list(velocity) + list(R.T @ omega)))
    if kind == "Rxyz":
        angles = np.asarray(RotationMatrix2RotXYZ(R))
        rates = np.linalg.solve(np.asarray(RotXYZ2G(angles)), omega)
        return mbs.AddNode(NodeRigidBodyRxyz(
            referenceCoordinates=list(position) + list(angles),
            initialCoordinates=list(displacement) + [0.0, 0.0, 0.0],
            initialVelocities=list(velocity) + list(rates)))
    raise ConfigError("rotation_node", f"must be 'RotVecLG' or 'Rxyz', got {kind!r}")


def _rotation_to(e: np.ndarray) -> np.ndarray:
    """A rotation matrix whose first column is the unit vector ``e``."""
    e = np.asarray(e, dtype=float)
    helper = np.array([0.0, 0.0, 1.0]) if abs(e[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    n1 = np.cross(helper, e)
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(e, n1)
    return np.column_stack([e, n1, n2])


def default_grading(epsilon: float) -> float:
    """Default mesh grading exponent of a rod with Kulla's eps (1 = uniform).

    ``p = 1 + log10(0.05 / eps) / 2`` between 1 and 2: uniform for eps >=
    0.05, quadratic (root elements n times shorter than the tip ones) at
    eps = 5e-4 (DESIGN.md, "Element count").
    """
    return float(min(2.0, max(1.0, 1.0 + 0.5 * math.log10(0.05 / epsilon))))


def hermite_bending_gram(length: float) -> np.ndarray:
    """``G_jk = int_0^L S_j'' S_k'' dx`` of the cubic Hermite shape functions, shape (4, 4).

    The shapes are exudyn's ANCF cable ones (position, slope, position, slope
    per element of length L), so G is the classical Euler-Bernoulli element
    stiffness matrix divided by EI.
    """
    L = float(length)
    return np.array([[12 / L ** 3, 6 / L ** 2, -12 / L ** 3, 6 / L ** 2],
                     [6 / L ** 2, 4 / L, -6 / L ** 2, 2 / L],
                     [-12 / L ** 3, -6 / L ** 2, 12 / L ** 3, -6 / L ** 2],
                     [6 / L ** 2, 2 / L, -6 / L ** 2, 4 / L]])


def axial_damping_correction(length: float, bending_damping: float, spin_rate: float) -> np.ndarray:
    """Stiffness-like matrix that makes exudyn's cable damping material for an axial rod, (12, 12).

    exudyn's ``ObjectANCFCable`` damps the inertial rate of its curvature
    vector ``kappa = r' x r'' / |r'|^2``; the material (Kelvin-Voigt) damping
    of the theory acts on the rate seen in the rod's own, spinning frame,
    ``kappa_dot - Omega x kappa``. For a rod along the spin axis (direction
    e3), linearised about the straight rod (``kappa = e3 x r''``,
    ``Omega x kappa = -W r''``), the missing term adds to the element's
    left-hand side ``d W int S_j'' (r'' x e3) dx``, i.e. ``K q`` with
    ``K = d W kron(G, E)``, G from :func:`hermite_bending_gram` and
    ``E q = q x e3`` (DERIVATION.md, "Damping"). K is antisymmetric (a
    circulatory force); radial rods need no such term at linear order.
    """
    E = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    return bending_damping * spin_rate * np.kron(hermite_bending_gram(length), E)


def rod_tension(system: System, index: int, x) -> np.ndarray:
    """Centrifugal tension of rod ``index`` in steady spin, N.

    Radial rod (root at signed distance r from the spin axis, length l, mass
    per length mu, tip mass m, spin W), at arc length x from the root::

        N(x) = mu W^2 [r (l - x) + (l^2 - x^2) / 2] + m W^2 (r + l)

    (the tension balances the centrifugal force of the part outboard of x).
    Axial rods lie on the spin axis and carry no tension. Elongation is
    neglected in the load (it changes N by a relative amount of the order of
    the strain, 1e-7).

    Parameters
    ----------
    system : System
    index : int
    x : array_like
        Arc lengths from the root, m.

    Returns
    -------
    ndarray, same shape as ``x``
    """
    fr = system.rod_frames[index]
    rod = fr.rod
    x = np.asarray(x, dtype=float)
    if rod.kind != RADIAL:
        return np.zeros_like(x)
    W2 = system.spin_rate ** 2
    l, r = rod.length, fr.r
    return rod.mass_per_length * W2 * (r * (l - x) + 0.5 * (l ** 2 - x ** 2)) + rod.tip_mass * W2 * (r + l)


def axial_stiffness(system: System, index: int, axial_strain: float = DEFAULT_AXIAL_STRAIN) -> float:
    """EA used for rod ``index``, N.

    ``max(N(0) / axial_strain, MIN_AXIAL_STIFFNESS_RATIO * EI / l^2)``, with
    N(0) the centrifugal root tension (:func:`rod_tension`).
    """
    rod = system.rods[index]
    n0 = float(rod_tension(system, index, 0.0))
    return max(abs(n0) / axial_strain, MIN_AXIAL_STIFFNESS_RATIO * rod.bending_stiffness / rod.length ** 2)


def _rotor_split(system: System):
    """Mass and inertia of each rotor carved out of the central body.

    Returns a list of (mass, (Jt, Jt, Ja)) and the remaining hub mass and
    principal inertia. A rotor with ``inertia`` set (``rotors[i].inertia``)
    has those moments; the others are thin discs (Jt = Ja / 2) at the body's
    centre of mass that together take ``ROTOR_INERTIA_FRACTION`` of the
    largest axial inertia that leaves the hub a physical rigid body
    (positive moments obeying the triangle inequality).
    """
    body = system.body
    i1, i2, i3 = body.inertia
    if not system.rotors:
        return [], body.mass, np.array(body.inertia, dtype=float)
    # With Jt = Ja / 2 the remaining moments (I1 - Ja/2, I2 - Ja/2, I3 - Ja)
    # stay positive and satisfy the triangle inequality iff
    # Ja <= min(I3, 2 I1, 2 I2, I2 + I3 - I1, I1 + I3 - I2).
    room = min(i3, 2 * i1, 2 * i2, i2 + i3 - i1, i1 + i3 - i2)
    if not room > 1e-9 * i3:
        raise ConfigError("rotors", "the multibody model carves each rotor's inertia out of body.inertia, "
                          f"but body.inertia = {list(body.inertia)} leaves no room for a rotor "
                          "(I1 + I3 - I2 or I2 + I3 - I1 is zero)")
    n = len(system.rotors)
    ja = ROTOR_INERTIA_FRACTION * room / n
    mass = ROTOR_MASS_FRACTION * body.mass / n
    parts = [(mass, tuple(r.inertia) if r.inertia is not None else (0.5 * ja, 0.5 * ja, ja))
             for r in system.rotors]
    hub_inertia = np.array([i1, i2, i3], dtype=float) - np.sum([p[1] for p in parts], axis=0)
    given = [i for i, r in enumerate(system.rotors) if r.inertia is not None]
    h1, h2, h3 = hub_inertia
    if given and not (min(hub_inertia) > 0 and h1 + h2 >= h3 and h2 + h3 >= h1 and h1 + h3 >= h2):
        raise ConfigError(f"rotors[{given[0]}].inertia",
                          f"the rotors' inertias do not fit inside body.inertia = {list(body.inertia)}: the "
                          f"hub would keep [{h1:g}, {h2:g}, {h3:g}] kg m^2, not a rigid body's moments "
                          "(positive, triangle inequality); the rotors' inertia is part of the body's")
    return parts, body.mass - n * mass, hub_inertia


def build_model(system: System, elements: int = DEFAULT_ELEMENTS, perturbation: float = 0.01, *,
                axial_strain: float = DEFAULT_AXIAL_STRAIN, prestretch: bool = True,
                rotation_node: str = "RotVecLG", rotor_node: str = "Rxyz", clamp_node: str = "Rxyz",
                driven: bool = False, grading: float | None = 1.0) -> MultibodyModel:
    """Build and assemble the exudyn model of ``system`` in steady spin.

    Parameters
    ----------
    system : System
    elements : int
        ANCF cable elements per rod, >= 1.
    perturbation : float
        Transverse angular-velocity perturbation, fraction of the spin rate:
        every part starts on the rigid-body velocity field of the angular
        velocity ``W (perturbation, 0, 1)`` about the composite centre of mass
        (body axes). 0 gives pure steady spin.
    axial_strain : float
        Target centrifugal root strain that sets EA (:func:`axial_stiffness`).
    prestretch : bool
        Start the radial rods stretched to their centrifugal equilibrium
        (the only deformation of steady spin with straight rods); False starts
        them unstretched (for measuring the start-up transient).
    rotation_node, rotor_node, clamp_node : {"RotVecLG", "Rxyz"}
        exudyn node type of the hub, of the rotors and of the massless clamp
        nodes (DESIGN.md, "Rotation parameters").
    grading : float or None
        Mesh grading exponent p: node i of a rod sits at arc length
        ``l (i / n)^p`` (p = 1 uniform; p > 1 refines the root, where a
        flexible boom's centrifugal boundary layer of width ~ sqrt(eps) l
        lies). None: :func:`default_grading` of each rod.
    driven : bool
        Hub driven at constant spin about the inertially fixed body axis 3
        through the composite centre of mass: its inertia is multiplied by
        ``DRIVE_FACTOR`` and that point is held fixed, so that the rods see
        Kulla's "decoupled" boundary condition (used to measure their own
        frequencies, :func:`spinstab.multibody.simulation.rod_frequencies`).

    Returns
    -------
    MultibodyModel

    Raises
    ------
    ConfigError
        ``elements`` < 1, a non-finite perturbation, or rotors that cannot be
        carved out of the body's inertia.
    """
    import exudyn as exu
    from exudyn.itemInterface import (MarkerBodyPosition, MarkerBodyRigid, MarkerNodeCoordinates,
                                      MarkerNodePosition, NodePointSlope1, ObjectANCFCable,
                                      ObjectConnectorCoordinateVector, ObjectGenericODE2, ObjectGround,
                                      ObjectJointPrismaticX, ObjectJointRevoluteZ,
                                      ObjectJointSpherical, ObjectMassPoint, ObjectRigidBody,
                                      SensorNode)
    from exudyn.rigidBodyUtilities import HomogeneousTransformation

    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) or elements < 1:
        raise ConfigError("elements", f"must be an integer >= 1, got {elements!r}")
    elements = int(elements)
    if not (isinstance(perturbation, (int, float)) and math.isfinite(perturbation)):
        raise ConfigError("perturbation", f"must be a finite number, got {perturbation!r}")
    if not axial_strain > 0:
        raise ConfigError("axial_strain", f"must be > 0, got {axial_strain!r}")

    W = system.spin_rate
    c = system.mass_properties.center_of_mass
    omega0 = W * np.array([float(perturbation), 0.0, 1.0])

    def rigid_velocity(p):
        return np.cross(omega0, p)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())

    # -- hub ------------------------------------------------------------------
    rotor_parts, hub_mass, hub_inertia = _rotor_split(system)
    if driven:
        hub_inertia = DRIVE_FACTOR * hub_inertia
    hub_pos = -np.asarray(c, dtype=float)
    hub_node = _add_rigid_node(mbs, rotation_node, hub_pos, np.eye(3), rigid_velocity(hub_pos), omega0)
    hub_body = mbs.AddObject(ObjectRigidBody(
        nodeNumber=hub_node, mass=hub_mass,
        inertia=[hub_inertia[0], hub_inertia[1], hub_inertia[2], 0.0, 0.0, 0.0]))
    model = MultibodyModel(system=system, elements=elements, perturbation=float(perturbation),
                           omega0=omega0, SC=SC, mbs=mbs, hub_node=hub_node, hub_body=hub_body,
                           hub_mass=hub_mass, hub_inertia=hub_inertia, hub_position=hub_pos)

    # -- fixed translation: the composite centre of mass is a fixed point ------
    if system.fixed_translation or driven:
        m_ground = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        m_hub = mbs.AddMarker(MarkerBodyPosition(bodyNumber=hub_body, localPosition=list(c)))
        model.ground_joint = mbs.AddObject(ObjectJointSpherical(markerNumbers=[m_ground, m_hub]))

    # -- rotors: rigid discs on frictionless revolute joints about axis 3 ------
    if rotor_parts:
        m_hub_center = mbs.AddMarker(MarkerBodyRigid(bodyNumber=hub_body, localPosition=[0.0, 0.0, 0.0]))
        for rotor, (mass, inertia) in zip(system.rotors, rotor_parts):
            rate = rotor.momentum / inertia[2]
            node = _add_rigid_node(mbs, rotor_node, hub_pos, np.eye(3), rigid_velocity(hub_pos),
                                   omega0 + [0.0, 0.0, rate])
            body = mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=mass,
                                                 inertia=[inertia[0], inertia[1], inertia[2], 0.0, 0.0, 0.0]))
            m_rotor = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
            mbs.AddObject(ObjectJointRevoluteZ(markerNumbers=[m_hub_center, m_rotor]))
            model.rotors.append(RotorModel(node=node, body=body, mass=mass, inertia=inertia,
                                           relative_rate=rate))

    # -- rods -----------------------------------------------------------------
    for fr in system.rod_frames:
        rod = fr.rod
        p0, e = fr.root_position, fr.direction
        l = rod.length
        ea = axial_stiffness(system, fr.index, axial_strain)
        p_grade = default_grading(fr.epsilon) if grading is None else float(grading)
        if not (math.isfinite(p_grade) and 1.0 <= p_grade <= 4.0):
            raise ConfigError("grading", f"must be between 1 and 4, got {grading!r}")
        arc = l * np.linspace(0.0, 1.0, elements + 1) ** p_grade
        tension = rod_tension(system, fr.index, arc) if prestretch else np.zeros_like(arc)
        # u(x) = int_0^x N / EA, exact for the quadratic N(x) with Simpson per interval
        strain = tension / ea
        stretch = np.zeros_like(arc)
        if prestretch and np.any(tension):
            mid = rod_tension(system, fr.index, 0.5 * (arc[1:] + arc[:-1])) / ea
            stretch[1:] = np.cumsum((arc[1:] - arc[:-1]) / 6.0 * (strain[1:] + 4 * mid + strain[:-1]))
        nodes, positions = [], []
        for x, u, eps in zip(arc, stretch, strain):
            ref = p0 + x * e
            pos = ref + u * e
            slope = (1.0 + eps) * e
            nodes.append(mbs.AddNode(NodePointSlope1(
                referenceCoordinates=list(ref) + list(e),
                initialCoordinates=list(u * e) + list(eps * e),
                initialVelocities=list(rigid_velocity(pos)) + list(np.cross(omega0, slope)))))
            positions.append(ref)
        objs = []
        d = rod.damping * rod.bending_stiffness
        for a, b, el_len in zip(nodes[:-1], nodes[1:], np.diff(arc)):
            correction = (axial_damping_correction(el_len, d, W) if rod.kind != RADIAL and d > 0 else None)
            objs.append(mbs.AddObject(ObjectANCFCable(
                nodeNumbers=[a, b], length=float(el_len), massPerLength=rod.mass_per_length,
                bendingStiffness=rod.bending_stiffness, axialStiffness=ea, bendingDamping=d,
                visualization={"show": False, "radius": 0.0, "color": [-1.0, -1.0, -1.0, -1.0]})))
            if correction is not None:
                mbs.AddObject(ObjectGenericODE2(nodeNumbers=[a, b], stiffnessMatrix=correction,
                                                massMatrix=np.zeros((12, 12)), dampingMatrix=np.zeros((12, 12))))
        # clamp, part 1: root point fixed to the hub
        local_root = p0 - hub_pos  # hub axes = body axes, hub rotation = identity at t = 0
        m_h = mbs.AddMarker(MarkerBodyPosition(bodyNumber=hub_body, localPosition=list(local_root)))
        m_n = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[0]))
        mbs.AddObject(ObjectJointSpherical(markerNumbers=[m_h, m_n]))
        # clamp, part 2: a massless rigid node slides along the hub-fixed rod axis
        # (prismatic joint) and the root slope is tied to it: slope = aux - root,
        # i.e. parallel to the hub-fixed axis with its length left free.
        # The aux node carries the hub's orientation (identity at t = 0, so that
        # Tait-Bryan angles stay far from their singularity); the joint frames
        # on both sides are rotated by Re, whose first column is the rod axis.
        Re = _rotation_to(e)
        aux_ref = p0 + e
        aux_pos = p0 + (1.0 + strain[0]) * e
        aux = _add_rigid_node(mbs, clamp_node, aux_ref, np.eye(3), rigid_velocity(aux_pos), omega0,
                              displacement=strain[0] * e)
        aux_body = mbs.AddObject(ObjectRigidBody(nodeNumber=aux, mass=0.0, inertia=[0.0] * 6))
        m_axis = mbs.AddMarker(MarkerBodyRigid(bodyNumber=hub_body,
                                               localHT=HomogeneousTransformation(Re, local_root)))
        m_aux = mbs.AddMarker(MarkerBodyRigid(bodyNumber=aux_body,
                                              localHT=HomogeneousTransformation(Re, [0.0, 0.0, 0.0])))
        mbs.AddObject(ObjectJointPrismaticX(markerNumbers=[m_axis, m_aux]))
        m_aux_q = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=aux))
        m_root_q = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=nodes[0]))
        # X1 q_root - X0 q_aux = 0 with X1 q_root = position + slope displacements
        mbs.AddObject(ObjectConnectorCoordinateVector(
            markerNumbers=[m_aux_q, m_root_q],
            scalingMarker0=np.hstack([np.eye(3), np.zeros((3, 3))]),
            scalingMarker1=np.hstack([np.eye(3), np.eye(3)])))
        tip = None
        if rod.tip_mass > 0:
            tip = mbs.AddObject(ObjectMassPoint(nodeNumber=nodes[-1], mass=rod.tip_mass))
        model.rods.append(RodModel(index=fr.index, nodes=nodes, elements=objs,
                                   positions=np.array(positions), arc=arc, axial_stiffness=ea,
                                   tension=tension, aux_node=aux, tip_object=tip))

    model.rate_sensor = mbs.AddSensor(SensorNode(
        nodeNumber=hub_node, outputVariableType=exu.OutputVariableType.AngularVelocityLocal,
        storeInternal=True, writeToFile=False))
    mbs.Assemble()
    return model
