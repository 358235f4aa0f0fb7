"""Time simulation of the spinning flexible body and the measured nutation.

:func:`simulate` builds the exudyn model (:func:`~spinstab.multibody.model.build_model`),
integrates it with exudyn's implicit generalised-alpha solver, records the
hub's body-frame angular velocity and fits the nutation
(:func:`~spinstab.multibody.fit.fit_nutation`). Numerical trouble (Newton
failure, non-finite states, angular-momentum drift) raises
:class:`~spinstab.errors.NumericalError` with the settings used; a result
is never silently wrong.

The solver settings and the defaults for the step, element count and record
length are justified by measurements in ``multibody/DESIGN.md``.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, NumericalError
from ..system import RADIAL, System
from .fit import SIGNIFICANCE, NutationFit, fit_nutation
from .model import DEFAULT_AXIAL_STRAIN, DEFAULT_ELEMENTS, MultibodyModel, build_model

#: Generalised-alpha spectral radius at infinite frequency (DESIGN.md).
SPECTRAL_RADIUS = 0.9

#: Newton tolerance (on the increments, ``residualMode = 1``), DESIGN.md.
NEWTON_TOLERANCE = 1e-10

#: Steps per period of the fastest motion the step must resolve (DESIGN.md).
STEPS_PER_PERIOD = 140

#: Default record length in nutation periods of the exact model's nutation.
DEFAULT_PERIODS = 12

#: Fewest nutation periods of the default record when the exact growth rate
#: decides the verdict sooner (two e-folding times).
MIN_PERIODS = 4

#: Cap of the default record, in element-steps (cable elements of all rods
#: times steps; about 0.45 ms each, DESIGN.md "Cost": 2e6 is some 15 min).
DEFAULT_WORK = 2.0e6

#: Largest number of time steps of any run (an explicit --duration too).
MAX_STEPS = 5_000_000

#: Companion run of the discretisation estimate: elements divided and step
#: multiplied by this factor.
COMPANION_FACTOR = 2

#: The simulation stops when the transverse rate exceeds this fraction of the
#: spin rate (nutation cone of about 6 degrees: beyond it the motion is no
#: longer the small nutation the fit and the linear theory describe).
AMPLITUDE_LIMIT = 0.1

#: Largest tolerated relative drift of the total angular momentum. The
#: integrator's own drift is O((W h)^2), about 1e-6 at 50 steps per spin
#: period, and exudyn's cable damping drains a little spin at second order in
#: the bending amplitude (up to 1e-4 in 100 s for very flexible, heavily
#: damped booms; DESIGN.md); a numerical blow-up exceeds 1e-3 within steps.
MOMENTUM_TOLERANCE = 1e-3

#: Start-up transient left out of the fit, in steps (high-frequency content
#: of the initial state is damped by the integrator within this time).
SKIP_STEPS = 100

#: Default record of a divergent (real) exact nutation root: e-foldings of its growth rate.
DIVERGENT_EFOLDS = 4.0


# ---------------------------------------------------------------------------
# defaults


def rigid_nutation_frequency(system: System) -> float:
    """Signed body-frame nutation frequency of the rigidised craft, rad/s (NaN: divergent).

    One definition for every model: :func:`spinstab.derived.rigid_nutation_frequency`.
    """
    from ..derived import rigid_nutation_frequency as _rigid

    return _rigid(system)


def rod_frequency_estimate(system: System, index: int) -> float:
    """Rough first body-frame bending frequency of a rod, rad/s (for the step only).

    Radial rods: Southwell form of the rotating-cantilever flap frequency,
    ``sqrt(w0^2 + (1.19 + 1.5 rho) W^2)`` (non-rotating frequency w0 with the
    tip mass by Rayleigh's quotient); axial rods: ``w0 + W``. Only used to
    choose a default step; no result depends on it.
    """
    fr = system.rod_frames[index]
    rod = fr.rod
    W = system.spin_rate
    # non-rotating first frequency with a tip mass (Rayleigh: effective mass 0.2427 mu l)
    w0 = math.sqrt(3 * rod.bending_stiffness / rod.length ** 3
                   / (0.2427 * rod.mass_per_length * rod.length + rod.tip_mass))
    if rod.kind == RADIAL:
        return math.sqrt(w0 ** 2 + (1.19 + 1.5 * max(fr.rho, 0.0)) * W ** 2)
    return w0 + W


def default_elements(system: System) -> int:
    """Default cable elements per rod: ``ceil(0.5 / sqrt(eps)) + 2`` for the
    most flexible rod, between 4 and 32, on the mesh graded by
    :func:`~spinstab.multibody.model.default_grading`.

    The root boundary layer of a flexible boom in the centrifugal field is
    about ``sqrt(eps) l`` wide (DESIGN.md, "Element count": eps = 0.0625, 4
    uniform elements: +3e-5; eps = 2.3e-3, 12 elements graded with p = 2:
    element error below 2e-4, uniform 24 elements: -3.6e-3).
    """
    if not system.rods:
        return DEFAULT_ELEMENTS
    eps = min(fr.epsilon for fr in system.rod_frames)
    return int(min(32, max(DEFAULT_ELEMENTS, math.ceil(0.5 / math.sqrt(eps)) + 2)))


def default_step(system: System) -> float:
    """Default time step, s: ``STEPS_PER_PERIOD`` steps per period of the
    fastest motion that matters for the nutation.

    That is the largest of the spin rate, the rigid nutation frequency, each
    rotor's absolute spin rate and the first rod frequencies, the latter capped
    at three times the largest of the others: a rod mode well above the
    nutation responds quasi-statically, and its period error then enters the
    nutation only through (nutation frequency x step)^2 (DESIGN.md, "Time step").
    """
    W = system.spin_rate
    nut = abs(rigid_nutation_frequency(system)) if math.isfinite(rigid_nutation_frequency(system)) else W
    fast = max(W, nut)
    rates = [fast]
    if system.rotors:
        from .model import _rotor_split

        parts, _, _ = _rotor_split(system)
        rates += [W + abs(r.momentum) / p[1][2] for r, p in zip(system.rotors, parts)]
    cap = 3 * max(rates)
    rates += [min(rod_frequency_estimate(system, i), cap) for i in range(len(system.rods))]
    return 2 * math.pi / (STEPS_PER_PERIOD * max(rates))


def exact_nutation(system: System):
    """The exact (impedance) model's nutation ``(frequency rad/s, growth rate 1/s)``, or None.

    None when the exact model cannot give it (numerical trouble); the
    defaults then fall back on the rigid-body estimate.
    """
    try:
        from ..impedance import natural_frequencies

        n = natural_frequencies(system).nutation
    except (NumericalError, ArithmeticError, ValueError):
        return None
    f, g = float(n.frequency), float(n.growth_rate)
    if not (math.isfinite(f) and math.isfinite(g)):
        return None
    return f, g


def default_record(system: System, elements: int | None = None, step: float | None = None):
    """Default record length and why, ``(duration s, note)``.

    ``DEFAULT_PERIODS`` periods of the exact model's nutation
    (:func:`exact_nutation`; the flexible craft's, which can be several times
    longer than the rigid body's: SciSpin-1 432 s against 140 s), shortened
    to two e-folding times of its growth rate when that decides the verdict
    sooner (at least ``MIN_PERIODS`` periods), and capped at ``DEFAULT_WORK``
    element-steps (the note then says so and how long a full record would
    be). A divergent exact root (real, growing): ``DIVERGENT_EFOLDS``
    e-foldings of it. Without the exact nutation (or a non-oscillating one): the
    rigid-body period, or the spin period when that is slower than 2 % of
    the spin.
    """
    W = system.spin_rate
    elements = default_elements(system) if elements is None else elements
    step = default_step(system) if step is None else step
    exact = exact_nutation(system)
    source = "exact-model"
    if exact is not None and exact[0] <= 1e-6 * W and exact[1] > 0:
        # a divergent (real) root: a few e-foldings; the amplitude limit ends the run after ~2.3
        duration = DIVERGENT_EFOLDS / exact[1]
        work = max(1, elements * len(system.rods))
        cap = DEFAULT_WORK / work * step
        note = f"{DIVERGENT_EFOLDS:g} e-foldings of the exact model's divergent root ({exact[1]:.4g} 1/s)"
        if duration > cap:
            note += f", capped at {cap:.4g} s ({DEFAULT_WORK:.0e} element-steps)"
            duration = cap
        return duration, note
    if exact is not None and exact[0] > 1e-6 * W:
        nut, g = exact
    else:
        nut, g, source = rigid_nutation_frequency(system), 0.0, "rigid-body"
        if not math.isfinite(nut) or abs(nut) < 0.02 * W:
            nut, source = W, "spin"
    period = 2 * math.pi / abs(nut)
    periods = DEFAULT_PERIODS
    if g != 0:
        periods = min(DEFAULT_PERIODS, max(MIN_PERIODS, 2.0 / abs(g) / period))
    duration = periods * period
    work = max(1, elements * len(system.rods))
    cap = DEFAULT_WORK / work * step
    note = f"{periods:.3g} {source} nutation periods of {period:.4g} s"
    if duration > cap:
        note = (f"capped at {cap:.4g} s ({DEFAULT_WORK:.0e} element-steps, {cap / period:.2g} of the "
                f"{period:.4g} s {source} nutation periods; {duration:.4g} s would take about "
                f"{duration / cap:.2g} times longer): give --duration for a longer record"
                + (", or fewer --elements for cheaper steps" if cap < MIN_PERIODS * period else ""))
        duration = cap
    return duration, note


def default_duration(system: System) -> float:
    """Default record length, s (:func:`default_record`)."""
    return default_record(system)[0]


def mesh_warning(system: System, elements: int) -> str:
    """A warning when ``elements`` is coarser than the rods need, else "".

    Warns below ``ceil(0.5 / sqrt(eps))`` elements (capped at 32) for the
    most flexible rod: about one element across its root boundary layer of
    width ``sqrt(eps) l`` (:func:`default_elements` adds a margin of 2;
    DESIGN.md "Element count"). SciSpin-1's wire booms (eps = 2.5e-4) need 32.
    """
    if not system.rods:
        return ""
    fr = min(system.rod_frames, key=lambda f: f.epsilon)
    need = min(32, math.ceil(0.5 / math.sqrt(fr.epsilon)) + 2)
    if elements >= min(need, math.ceil(0.5 / math.sqrt(fr.epsilon))):
        return ""  # (the + 2 of the default is a margin: warn only below the layer's own count)
    return (f"warning: {elements} elements per rod are fewer than rod {fr.index} needs (eps = "
            f"{fr.epsilon:.3g}: about {need}); the discretisation error can reach percents")


# ---------------------------------------------------------------------------
# invariants


def _gauss(n=5):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1), 0.5 * w


def angular_momentum(model: MultibodyModel) -> np.ndarray:
    """Total angular momentum about the inertial origin, N m s, shape (3,).

    Hub and rotors as rigid bodies, cables by exact Gauss quadrature of
    ``mu r x r_t`` over the cubic Hermite interpolation, tip masses as points.
    Conserved by the physics (no external moment about the origin: free
    flight, or the fixed translation's constraint force acting at the origin).
    """
    import exudyn as exu

    mbs = model.mbs
    OV = exu.OutputVariableType
    L = np.zeros(3)

    def rigid(node, mass, inertia):
        x = np.asarray(mbs.GetNodeOutput(node, OV.Position))
        v = np.asarray(mbs.GetNodeOutput(node, OV.Velocity))
        Rm = np.asarray(mbs.GetNodeOutput(node, OV.RotationMatrix)).reshape(3, 3)
        w_loc = np.asarray(mbs.GetNodeOutput(node, OV.AngularVelocityLocal))
        return mass * np.cross(x, v) + Rm @ (np.asarray(inertia) * w_loc)

    L += rigid(model.hub_node, model.hub_mass, model.hub_inertia)
    for r in model.rotors:
        L += rigid(r.node, r.mass, r.inertia)
    xi, wq = _gauss(5)
    N1, N2 = 1 - 3 * xi ** 2 + 2 * xi ** 3, xi - 2 * xi ** 2 + xi ** 3
    N3, N4 = 3 * xi ** 2 - 2 * xi ** 3, -xi ** 2 + xi ** 3
    for rm in model.rods:
        rod = model.system.rods[rm.index]
        states = [model.node_state(n) for n in rm.nodes]
        for (qa, va), (qb, vb), h in zip(states[:-1], states[1:], np.diff(rm.arc)):
            r = np.outer(N1, qa[:3]) + np.outer(N2 * h, qa[3:]) + np.outer(N3, qb[:3]) + np.outer(N4 * h, qb[3:])
            v = np.outer(N1, va[:3]) + np.outer(N2 * h, va[3:]) + np.outer(N3, vb[:3]) + np.outer(N4 * h, vb[3:])
            L += rod.mass_per_length * h * (wq[:, None] * np.cross(r, v)).sum(axis=0)
        if rod.tip_mass > 0:
            q, v = states[-1]
            L += rod.tip_mass * np.cross(q[:3], v[:3])
    return L


# ---------------------------------------------------------------------------
# integration


@dataclass
class Integration:
    """Raw output of :func:`integrate`.

    Attributes
    ----------
    time : ndarray, shape (n,)
        s.
    rates : ndarray, shape (n, 3)
        Hub angular velocity in body axes, rad/s.
    stopped : str
        Why integration ended before the requested time ("" if it did not).
    momentum_drift : float
        Largest relative change of the total angular momentum seen.
    newton_iterations : float
        Mean Newton iterations per step.
    wall_time : float
        s.
    """

    time: np.ndarray
    rates: np.ndarray
    stopped: str
    momentum_drift: float
    newton_iterations: float
    wall_time: float


def solver_settings(step: float, duration: float, *, spectral_radius: float = SPECTRAL_RADIUS,
                    newton_tolerance: float = NEWTON_TOLERANCE):
    """exudyn simulation settings used for every run (DESIGN.md, "Solver")."""
    import exudyn as exu

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = duration
    ti.numberOfSteps = int(round(duration / step))
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.newton.useModifiedNewton = False
    ti.newton.residualMode = 1
    ti.newton.relativeTolerance = newton_tolerance
    ti.newton.absoluteTolerance = newton_tolerance
    ti.adaptiveStep = False  # a step that silently shrinks would change the results' accuracy
    ti.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.5 * step  # every step (a period > step skips samples)
    ss.show.statistics = False
    ss.show.computationTime = False
    return ss


def integrate(model: MultibodyModel, duration: float, step: float, *, progress=None,
              amplitude_limit: float = AMPLITUDE_LIMIT, momentum_tolerance: float = MOMENTUM_TOLERANCE,
              spectral_radius: float = SPECTRAL_RADIUS,
              newton_tolerance: float = NEWTON_TOLERANCE) -> Integration:
    """Integrate an assembled model and return the hub's body-frame rates.

    Parameters
    ----------
    model : MultibodyModel
    duration, step : float
        Simulated time and time step, s.
    progress : callable(float) or None
        Called with the completed fraction (0..1) about a hundred times.
    amplitude_limit : float
        Stop when the transverse rate exceeds this fraction of the spin rate
        (and five times the initial perturbation).
    momentum_tolerance : float
        Raise NumericalError when the total angular momentum drifts by more
        than this (relative).
    spectral_radius, newton_tolerance : float
        Solver settings (DESIGN.md).

    Returns
    -------
    Integration

    Raises
    ------
    NumericalError
        Newton failure, non-finite rates or angular-momentum drift; the
        message gives the settings.
    """
    import exudyn as exu

    system = model.system
    W = system.spin_rate
    mbs = model.mbs
    n_steps = int(round(duration / step))
    if n_steps < 1:
        raise ConfigError("duration", f"must be at least one step ({step:g} s), got {duration!r}")
    ss = solver_settings(step, n_steps * step, spectral_radius=spectral_radius,
                         newton_tolerance=newton_tolerance)
    settings_text = (f"elements={model.elements}, step={step:.6g} s, duration={n_steps * step:.6g} s, "
                     f"perturbation={model.perturbation:g}, spectral radius={spectral_radius:g}, "
                     f"Newton tolerance={newton_tolerance:g}")
    L0 = angular_momentum(model)
    L0n = float(np.linalg.norm(L0))
    check_every = max(1, n_steps // 100)
    state = {"k": 0, "stopped": "", "drift": 0.0, "error": ""}

    def post_step(mbs_, t):
        state["k"] += 1
        k = state["k"]
        if k % check_every and k != n_steps:
            return True
        w = np.asarray(mbs_.GetSensorValues(model.rate_sensor))
        if not np.all(np.isfinite(w)):
            state["error"] = f"non-finite hub angular velocity at t = {t:.6g} s"
            return False
        drift = float(np.linalg.norm(angular_momentum(model) - L0)) / L0n
        state["drift"] = max(state["drift"], drift)
        if not drift <= momentum_tolerance:
            state["error"] = (f"total angular momentum drifted by {drift:.3g} (relative) at t = {t:.6g} s, "
                              f"more than the tolerated {momentum_tolerance:g}")
            return False
        if math.hypot(w[0], w[1]) > max(amplitude_limit, 5 * abs(model.perturbation)) * W:
            state["stopped"] = (f"transverse rate exceeded {amplitude_limit:g} x spin at t = {t:.6g} s "
                                "(nutation grown beyond the small-angle regime)")
            return False
        if progress is not None:
            progress(min(1.0, k / n_steps))
        return True

    mbs.SetPostStepUserFunction(post_step)
    printing = exu.config.printToConsole
    exu.config.printToConsole = False
    wall = _time.perf_counter()
    try:
        mbs.SolveDynamic(ss)
    except exu.SolverError as err:
        solver = mbs.sys.get("dynamicSolver")
        t_fail = solver.it.currentTime if solver is not None else float("nan")
        raise NumericalError(f"exudyn's time integration failed at t = {t_fail:.6g} s (Newton did not "
                             f"converge): {settings_text}; try a smaller --step (a stiff rod mode or a "
                             "fast rotor needs it) or more --elements") from err
    finally:
        exu.config.printToConsole = printing
        mbs.SetPostStepUserFunction(0)
    wall = _time.perf_counter() - wall
    if state["error"]:
        raise NumericalError(f"multibody simulation: {state['error']}: {settings_text}; try a smaller "
                             "--step, or a smaller --perturbation if the motion left the small-angle regime")
    data = np.asarray(mbs.GetSensorStoredData(model.rate_sensor))
    solver = mbs.sys["dynamicSolver"]
    iterations = solver.it.newtonStepsCount / max(1, state["k"])
    if not np.all(np.isfinite(data)):
        raise NumericalError(f"multibody simulation: non-finite hub angular velocity: {settings_text}; try a "
                             "smaller --step")
    return Integration(time=data[:, 0], rates=data[:, 1:4], stopped=state["stopped"],
                       momentum_drift=state["drift"], newton_iterations=float(iterations), wall_time=wall)


# ---------------------------------------------------------------------------
# the public entry point


@dataclass
class SimulationResult:
    """Result of :func:`simulate`.

    Attributes
    ----------
    nutation : NutationFit
        Fitted nutation: ``.frequency`` (signed body-frame frequency, rad/s,
        positive in the sense of the spin), ``.growth_rate`` (1/s),
        ``.frequency_uncertainty``, ``.growth_rate_uncertainty``, verdict.
    stable : bool or None
        The simulation's stability verdict (None: undecided, see
        ``nutation.message``).
    time : ndarray, shape (n,)
        Sample times, s.
    rates : ndarray, shape (n, 3)
        Hub angular velocity in body axes, rad/s.
    elements : int
        Cable elements per rod.
    step : float
        Time step, s.
    duration : float
        Simulated time, s (shorter than requested if ``stopped``).
    requested_duration : float
        s.
    perturbation : float
        Initial transverse rate / spin rate.
    wall_time : float
        Wall-clock time of build, integration and fit, s.
    stopped : str
        Reason for an early stop ("" if none).
    momentum_drift : float
        Largest relative drift of the total angular momentum.
    newton_iterations : float
        Mean Newton iterations per step.
    settings : dict
        Solver settings used.
    """

    nutation: NutationFit
    stable: bool | None
    time: np.ndarray
    rates: np.ndarray
    elements: int
    step: float
    duration: float
    requested_duration: float
    perturbation: float
    wall_time: float
    stopped: str = ""
    momentum_drift: float = 0.0
    newton_iterations: float = 0.0
    settings: dict = field(default_factory=dict)
    system_name: str = ""
    notes: list = field(default_factory=list)
    companion: dict | None = None

    @property
    def discretisation_error(self) -> tuple:
        """Estimated discretisation error ``(frequency rad/s, growth rate 1/s)``.

        ``|value - companion value|`` of the companion run with
        ``COMPANION_FACTOR`` times fewer elements and a ``COMPANION_FACTOR``
        times larger step (``simulate(..., companion=True)``); NaN without
        companion runs.
        """
        if not self.companion:
            return float("nan"), float("nan")
        c = self.companion
        return (abs(self.nutation.frequency - c["frequency"]), abs(self.nutation.growth_rate - c["growth_rate"]))

    @property
    def amplitude_error(self) -> tuple:
        """Estimated shift by the finite nutation amplitude ``(frequency rad/s, growth rate 1/s)``.

        The exact model is linear; the simulated craft nutates at the
        amplitude ``perturbation``. The shift grows as the amplitude squared
        (rods' geometric nonlinearity), so ``4/3`` times the difference of two
        companion runs at ``perturbation`` and ``perturbation / 2`` (both on
        the companion's coarse mesh) estimates it. NaN without companion runs.
        """
        if not self.companion:
            return float("nan"), float("nan")
        c = self.companion
        return (4.0 / 3.0 * abs(c["frequency"] - c["half_amplitude_frequency"]),
                4.0 / 3.0 * abs(c["growth_rate"] - c["half_amplitude_growth_rate"]))

    @property
    def frequency_uncertainty(self) -> float:
        """Quoted frequency uncertainty, rad/s: the fit's plus the discretisation
        and amplitude estimates (the fit's alone without companion runs)."""
        extra = self.discretisation_error[0] + self.amplitude_error[0]
        return self.nutation.frequency_uncertainty + (extra if math.isfinite(extra) else 0.0)

    @property
    def growth_rate_uncertainty(self) -> float:
        """Quoted growth-rate uncertainty, 1/s (as :attr:`frequency_uncertainty`)."""
        extra = self.discretisation_error[1] + self.amplitude_error[1]
        return self.nutation.growth_rate_uncertainty + (extra if math.isfinite(extra) else 0.0)

    @property
    def frequency(self) -> float:
        """Signed body-frame nutation frequency, rad/s."""
        return self.nutation.frequency

    @property
    def growth_rate(self) -> float:
        """Nutation growth rate, 1/s."""
        return self.nutation.growth_rate

    def to_dict(self, series: bool = False) -> dict:
        """The ``spinstab simulate --json`` object (SI units, body frame).

        ``series=True`` adds the sampled ``time`` (s) and ``rates`` (rad/s).
        """
        nf = self.nutation
        out = {
            "method": "multibody",
            "nutation": {"frequency": nf.frequency, "growth_rate": nf.growth_rate,
                         "frequency_uncertainty": self.frequency_uncertainty,
                         "growth_rate_uncertainty": self.growth_rate_uncertainty,
                         "fit_frequency_uncertainty": nf.frequency_uncertainty,
                         "fit_growth_rate_uncertainty": nf.growth_rate_uncertainty,
                         "discretisation_error": [None if not math.isfinite(v) else v
                                                  for v in self.discretisation_error],
                         "amplitude_error": [None if not math.isfinite(v) else v
                                             for v in self.amplitude_error]},
            "stable": self.stable,
            "elements": self.elements,
            "step": self.step,
            "duration": self.duration,
            "wall_time": self.wall_time,
            "verdict": nf.verdict,
            "message": nf.message,
            "requested_duration": self.requested_duration,
            "perturbation": self.perturbation,
            "stopped": self.stopped,
            "momentum_drift": self.momentum_drift,
            "newton_iterations": self.newton_iterations,
            "fit": nf.to_dict(),
            "settings": dict(self.settings),
            "notes": list(self.notes),
            "companion": dict(self.companion) if self.companion else None,
        }
        if series:
            out["time"] = self.time
            out["rates"] = self.rates
        return out

    def plot(self):
        """Figure: transverse body rates and the fitted nutation envelope.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from matplotlib.figure import Figure  # no pyplot: no display, no global state

        fig = Figure(figsize=(8, 5.5), layout="constrained")
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        t, w = self.time, self.rates
        ax1.plot(t, w[:, 0], lw=0.8, label=r"$\Omega_1$")
        ax1.plot(t, w[:, 1], lw=0.8, label=r"$\Omega_2$")
        nf = self.nutation
        env = nf.amplitude * np.exp(nf.growth_rate * (t - t[0]))
        ax1.plot(t, env, "k--", lw=0.8, label=f"fit envelope, growth {nf.growth_rate:.3g} 1/s")
        ax1.plot(t, -env, "k--", lw=0.8)
        ax1.set_ylabel("transverse rate [rad/s]")
        ax1.legend(loc="upper right", fontsize=8)
        ax1.set_title(f"{self.system_name or 'multibody simulation'}: nutation {nf.frequency:.6g} rad/s "
                      f"(+/- {self.frequency_uncertainty:.2g}), {nf.verdict}")
        W = float(self.settings.get("spin_rate", np.median(w[:, 2])))
        ax2.plot(t, w[:, 2] - W, lw=0.8, color="C2")
        ax2.set_ylabel(r"$\Omega_3 - W$ [rad/s]")
        ax2.set_xlabel("time [s]")
        return fig


def simulate(system: System, duration: float | None = None, elements: int | None = None,
             step: float | None = None, perturbation: float = 0.01, progress=None, *,
             axial_strain: float = DEFAULT_AXIAL_STRAIN, spectral_radius: float = SPECTRAL_RADIUS,
             newton_tolerance: float = NEWTON_TOLERANCE,
             amplitude_limit: float = AMPLITUDE_LIMIT, grading: float | None = None,
             companion: bool = False) -> SimulationResult:
    """Simulate the nonlinear flexible craft in exudyn and fit its nutation.

    The craft starts in steady spin about body axis 3 (rods pre-stretched to
    their centrifugal equilibrium, every node on the rigid-body velocity field)
    with a transverse angular velocity ``perturbation * W`` about axis 1.

    Parameters
    ----------
    system : System
    duration : float, optional
        Simulated time, s. Default :func:`default_duration`
        (``DEFAULT_PERIODS`` rigid nutation periods).
    elements : int, optional
        ANCF cable elements per rod. Default :func:`default_elements`
        (``ceil(0.5 / sqrt(eps)) + 2``, 4 to 32).
    step : float, optional
        Time step, s. Default :func:`default_step`.
    perturbation : float
        Initial transverse rate as a fraction of the spin rate, > 0.
    progress : callable(float) or None
        Progress callback, called with the completed fraction.
    axial_strain, spectral_radius, newton_tolerance, amplitude_limit : float
        Expert settings (DESIGN.md): centrifugal root strain that sets EA,
        generalised-alpha spectral radius, Newton tolerance, early-stop
        amplitude (fraction of the spin rate).
    grading : float or None
        Mesh grading exponent (1 uniform, up to 4); None: from each rod's eps
        (:func:`~spinstab.multibody.model.default_grading`).
    companion : bool
        Also run two companion simulations with ``COMPANION_FACTOR`` times
        fewer elements and a ``COMPANION_FACTOR`` times larger step (each
        about a quarter of the cost), at ``perturbation`` and at half of it,
        and add their estimates of the discretisation error and of the
        finite-amplitude shift to the quoted uncertainties
        (:attr:`SimulationResult.frequency_uncertainty`): the error of the
        coarser run bounds that of the finer one when the error falls with
        refinement. A verdict that these estimates make insignificant is
        turned into "undecided" (``stable`` None, a note says why). The ``duration`` default is
        :func:`default_record` (exact-model nutation periods, capped).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ConfigError
        Bad settings (non-positive duration, step or perturbation, ...).
    NumericalError
        The integration failed or cannot be trusted, or no nutation could be
        fitted; the message states the settings.
    """
    wall0 = _time.perf_counter()
    if elements is None:
        elements = default_elements(system)
    if step is None:
        step = default_step(system)
    notes = []
    for key, value in (("duration", duration), ("step", step), ("perturbation", perturbation)):
        if value is None and key == "duration":
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ConfigError(key, f"must be a positive number, got {value!r}")
    if duration is None:
        duration, note = default_record(system, elements, step)
        notes.append(f"default record: {note}")
    if duration / step > MAX_STEPS:
        raise ConfigError("duration", f"{duration:g} s at the step {step:g} s is {duration / step:.3g} steps; "
                          f"at most {MAX_STEPS:.0e} (give a shorter --duration or a larger --step)")
    if step > duration / 50:
        raise ConfigError("step", f"{step:g} s leaves fewer than 50 steps in the duration {duration:g} s")
    if perturbation > 0.2:
        raise ConfigError("perturbation", f"{perturbation:g} is not a small perturbation (at most 0.2 of the spin)")
    warn = mesh_warning(system, elements)
    if warn:
        notes.append(warn)
    share = 1.0 / (1.0 + 2.0 / COMPANION_FACTOR ** 2) if companion else 1.0
    main_progress = (lambda f: progress(share * f)) if (progress and companion) else progress
    model = build_model(system, elements, perturbation, axial_strain=axial_strain, grading=grading)
    run = integrate(model, duration, step, progress=main_progress, amplitude_limit=amplitude_limit,
                    spectral_radius=spectral_radius, newton_tolerance=newton_tolerance)
    settings = {"spin_rate": system.spin_rate, "spectral_radius": spectral_radius, "newton_tolerance": newton_tolerance,
                "axial_strain": axial_strain, "amplitude_limit": amplitude_limit,
                "axial_stiffness": [r.axial_stiffness for r in model.rods],
                "grading": [float(np.log(r.arc[1] / r.arc[-1]) / np.log(1.0 / elements)) if elements > 1 else 1.0
                            for r in model.rods],
                "rotor_inertia": [list(r.inertia) for r in model.rotors]}
    skip = min(SKIP_STEPS * step, 0.1 * (run.time[-1] - run.time[0]))
    try:
        nut = fit_nutation(run.time, run.rates, skip=skip)
    except (ValueError, NumericalError) as err:
        raise NumericalError(f"no nutation could be fitted to the simulated record ({err}): elements="
                             f"{elements}, step={step:g} s, duration={run.time[-1]:g} s; try a longer "
                             "--duration (a few nutation periods at least)") from err
    if run.stopped and nut.stable is not False:
        # the amplitude limit was hit: the record ends in growth whatever the fit says
        nut.message += f"; {run.stopped}"
    partner = None
    verdict_stable = nut.stable
    if companion:
        c_elements = max(1, elements // COMPANION_FACTOR)
        c_step = min(COMPANION_FACTOR * step, duration / 50)
        coarse = []
        for k, p in enumerate((perturbation, 0.5 * perturbation)):
            lo = share + k * (1 - share) / 2
            try:
                coarse.append(simulate(
                    system, duration=duration, elements=c_elements, step=c_step, perturbation=p,
                    axial_strain=axial_strain, spectral_radius=spectral_radius,
                    newton_tolerance=newton_tolerance, amplitude_limit=amplitude_limit, grading=grading,
                    progress=(lambda f, lo=lo: progress(lo + (1 - share) / 2 * f)) if progress else None))
            except NumericalError as err:
                raise NumericalError(f"the companion run of the error estimate ({c_elements} elements, step "
                                     f"{c_step:.4g} s, perturbation {p:g}) failed: {err}; try more elements "
                                     "(the companion has half as many), or --no-companion (the quoted "
                                     "uncertainty is then the fit's only)") from err
        partner = {"elements": c_elements, "step": float(c_step),
                   "frequency": coarse[0].nutation.frequency, "growth_rate": coarse[0].nutation.growth_rate,
                   "half_amplitude_frequency": coarse[1].nutation.frequency,
                   "half_amplitude_growth_rate": coarse[1].nutation.growth_rate,
                   "wall_time": coarse[0].wall_time + coarse[1].wall_time}
        dg = abs(nut.growth_rate - partner["growth_rate"]) + 4.0 / 3.0 * abs(
            partner["growth_rate"] - partner["half_amplitude_growth_rate"])
        u_g = nut.growth_rate_uncertainty + dg
        if nut.stable is not None and abs(nut.growth_rate) <= SIGNIFICANCE * u_g:
            verdict_stable = None
            notes.append(f"verdict undecided: the growth rate {nut.growth_rate:.3g} 1/s is within "
                         f"{SIGNIFICANCE:g} x its uncertainty {u_g:.2g} 1/s once the discretisation and "
                         f"amplitude estimates ({dg:.2g} 1/s) are included; refine the mesh (--elements), "
                         "the step (--step) or the perturbation")
    return SimulationResult(
        nutation=nut, stable=verdict_stable, time=run.time, rates=run.rates, elements=elements,
        step=float(step), duration=float(run.time[-1] - run.time[0]), requested_duration=float(duration),
        perturbation=float(perturbation), wall_time=_time.perf_counter() - wall0, stopped=run.stopped,
        momentum_drift=run.momentum_drift, newton_iterations=run.newton_iterations,
        settings=settings, system_name=system.name, notes=notes, companion=partner)


# ---------------------------------------------------------------------------
# decoupled rod frequencies (rod on a hub driven at constant spin)


@dataclass
class RodFrequencies:
    """Measured body-frame bending frequencies of one rod on a driven hub.

    Attributes
    ----------
    out_of_plane : list of float
        Frequencies of the bending normal to the rod-spin-axis plane
        (radial rods: flapwise, along body axis 3), rad/s, ascending.
    in_plane : list of float
        Frequencies of the bending in that plane (radial rods: in the
        equatorial plane, lead-lag), rad/s, ascending.
    elements : int
    step : float
        s.
    duration : float
        s.
    """

    out_of_plane: list
    in_plane: list
    elements: int
    step: float
    duration: float

    def to_dict(self) -> dict:
        return {"out_of_plane": list(self.out_of_plane), "in_plane": list(self.in_plane),
                "elements": self.elements, "step": self.step, "duration": self.duration}


def rod_frequencies(system: System, rod: int = 0, elements: int = 8, step: float | None = None,
                    duration: float | None = None, count: int = 3, amplitude: float = 1e-3,
                    floor: float = 1e-4) -> RodFrequencies:
    """Measure a rod's frequencies on a hub driven at constant spin (Kulla's "decoupled" ones).

    The hub is made effectively rigidly driven (:func:`build_model` with
    ``driven=True``: constant spin about the inertially fixed axis 3 through
    the composite centre of mass), the rod starts in its centrifugal
    equilibrium with a small bending velocity in both planes (the mean of the
    first ``count`` cantilever mode shapes, tip speed ``amplitude`` times the
    rod length times the larger of the spin rate and the rod's frequency
    scale sqrt(EI / (mu l^4))), and the tip deflection in hub axes is fitted
    by the matrix pencil.

    Parameters
    ----------
    system : System
    rod : int
        Rod index.
    elements : int
        Cable elements of every rod.
    step, duration : float, optional
        s; defaults: 40 steps per period of the ``count``-th out-of-plane
        frequency estimate, 6 periods of the first.
    count : int
        Number of frequencies to return per plane (the weakest modes may be
        missing if their amplitude is below ``floor`` of the strongest).
    amplitude : float
        Initial tip speed divided by (rod length times frequency scale).
    floor : float
        Relative amplitude below which a fitted mode is ignored.

    Returns
    -------
    RodFrequencies

    Raises
    ------
    NumericalError
        The integration failed, or no mode was found.
    """
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    from .fit import _amplitudes, _decimate, _matrix_pencil, _rms_of_terms

    fr = system.rod_frames[rod]
    r_ = fr.rod
    w_scale = max(system.spin_rate, math.sqrt(r_.bending_stiffness / (r_.mass_per_length * r_.length ** 4)))
    w1 = rod_frequency_estimate(system, rod)
    # the count-th cantilever frequency grows like ((2 n - 1) pi / 2 / 1.875)^2 times the first
    wn = w1 * ((2 * count - 1) * math.pi / 2 / 1.8751) ** 2 + system.spin_rate
    if step is None:
        step = 2 * math.pi / (40 * wn)
    if duration is None:
        # eight periods of the slowest mode, the first in-plane one (for a
        # radial rod about sqrt(w1^2 - W^2), Southwell)
        w_in = math.sqrt(max(w1 ** 2 - system.spin_rate ** 2, 0.1 * w1 ** 2)) if r_.kind == RADIAL else w1
        duration = 8 * 2 * math.pi / w_in
    model = build_model(system, elements, 0.0, driven=True)
    e = fr.direction
    n_out = np.array([0.0, 0.0, 1.0]) if r_.kind == RADIAL else np.array([1.0, 0.0, 0.0])
    n_in = np.cross(n_out, e) if r_.kind == RADIAL else np.array([0.0, 1.0, 0.0])
    model.perturb_rod_velocity(rod, amplitude * r_.length * w_scale * (n_out + n_in), modes=count)
    mbs = model.mbs
    tip = mbs.AddSensor(SensorNode(nodeNumber=model.rods[rod].nodes[-1], storeInternal=True, writeToFile=False,
                                   outputVariableType=exu.OutputVariableType.Position))
    hub_rot = mbs.AddSensor(SensorNode(nodeNumber=model.hub_node, storeInternal=True, writeToFile=False,
                                       outputVariableType=exu.OutputVariableType.RotationMatrix))
    hub_pos = mbs.AddSensor(SensorNode(nodeNumber=model.hub_node, storeInternal=True, writeToFile=False,
                                       outputVariableType=exu.OutputVariableType.Position))
    mbs.Assemble()
    run = integrate(model, duration, step, amplitude_limit=np.inf)
    P = np.asarray(mbs.GetSensorStoredData(tip))[:, 1:4]
    Rm = np.asarray(mbs.GetSensorStoredData(hub_rot))[:, 1:10].reshape(-1, 3, 3)
    H = np.asarray(mbs.GetSensorStoredData(hub_pos))[:, 1:4]
    # tip relative to the hub's centre of mass, in hub axes
    local = np.einsum("nji,nj->ni", Rm, P - H)
    dt = float(run.time[1] - run.time[0])
    # decimate to about 12 samples per period of the fastest wanted mode (the
    # pencil's window must span a good part of the slowest one)
    q = max(1, int(2 * math.pi / (12 * 1.3 * wn * dt)))
    out = {}
    for name, n in (("out_of_plane", n_out), ("in_plane", n_in)):
        t, y, _ = _decimate(run.time, (local @ n).astype(complex), q)
        s_all = _matrix_pencil(y, dt * q)
        amps, _ = _amplitudes(t - t[0], y, s_all)
        rms = _rms_of_terms(t - t[0], s_all, amps)
        # lightly damped oscillations only: the rod's Kelvin-Voigt damping ratio is
        # tau omega / 2; the integrator damps resolved modes far less than 0.5 %
        zeta = 0.005 + r_.damping * s_all.imag
        keep = (s_all.imag > 1e-6 * w_scale) & (rms > floor * rms.max()) & (np.abs(s_all.real) < zeta * s_all.imag)
        freqs = sorted(float(v) for v in s_all.imag[keep])
        if not freqs:
            raise NumericalError(f"rod_frequencies: no {name.replace('_', '-')} mode found: elements={elements}, "
                                 f"step={step:g} s, duration={duration:g} s")
        out[name] = freqs[:count]
    return RodFrequencies(out_of_plane=out["out_of_plane"], in_plane=out["in_plane"], elements=elements,
                          step=float(step), duration=float(duration))
