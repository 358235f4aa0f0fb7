"""The cross-method harness: one system, three methods, the literature, with numbers.

:func:`compare` evaluates, for one system (or :class:`~.cases.Case`), each
quantity with each method and holds every value to an explicit tolerance:

=====================  ============================================================
quantity               components (SI units)
=====================  ============================================================
margin                 ``min eig`` (smallest eigenvalue of K), ``K11``, ``K22``: kg m^2
stable                 the verdict, stable with internal damping (bool)
critical               the critical values of ``[compare.critical] path`` in its range
nutation               ``frequency`` (signed body-frame frequency, rad/s, > 0
                       prograde), ``growth rate`` (1/s)
decoupled              the three lowest decoupled frequencies of each distinct rod
                       and plane (rad/s, body frame)
mobility               ``max rel. error`` of a state space's hub mobility against
                       the exact inv(A(s)) (dimensionless; user state spaces)
=====================  ============================================================

(:mod:`.quantities`: the components, units and checks as types.) Every model
is a :class:`~.methods.Method`; the three built-in ones are adapters of the
models' APIs, a user's model comes in through ``against=`` (or ``methods=``)
in one of four ways (:mod:`.methods`) and is held to the exact model under its
own policy: 3 stated/fitted uncertainties where it has them, else the
accuracy requirement.

Methods and what they are held to
---------------------------------
``impedance`` (Kulla's exact model)
    The reference of the other two. It is itself held to the literature and
    closed forms where a case names one (``[[compare.reference]]``, see
    :mod:`.literature`): at the source's printed digits, or at the measured
    size of what the closed form neglects. Without one its verdict is
    "reference".
``modal`` (N assumed modes per rod and plane; both bases)
    Held to its own measured convergence: the tolerance of the N-mode value
    is ``3 |q_N - q_2N|`` relative (the a-posteriori estimate from doubling
    N; valid when the error contracts by at least a factor 2/3 per doubling,
    the bundled cases contract by 0.04-0.56), plus a floor of 1e-9 for the
    rounding of refined roots. So a pass means "the modal model is as
    accurate as its convergence says", and the verdict on ``stable`` must
    equal the exact one, where truncation's false stability shows.
``multibody`` (exudyn, nonlinear, time domain)
    Held to its discretisation and record length: ``3 u_fit + e_h``, with
    ``u_fit`` the fit's combined uncertainty (least squares and the
    difference of the two half records: it shrinks with the record length)
    and ``e_h`` the time-step estimate of generalised-alpha, relative phase
    error ``(omega_i h)^2 / 12`` of the inertial-frame motion (omega_i =
    W + omega for the body-frame frequency omega) and algorithmic damping
    ``omega_i (omega_i h)^3`` for the growth rate (measured on
    radial_booms_hub_inertia: step error 1.3e-4 rad/s at h = 0.024 s where
    the formula gives 1.9e-4), plus the element error measured by a
    companion run with half the elements (8 vs 4 by default: the 4-element
    value was 3.8e-4 rad/s off the 8-element one there, the 8-element one
    1.7e-4 off the exact model, which step and element terms explain). Its
    stability verdict must equal the exact one on both sides of the limit;
    a record whose growth rate is not significant at 3 sigma is "undecided"
    (neither pass nor FAIL). The record is sized from the exact root
    (:func:`multibody_duration`), the point beyond the limit chosen where the
    exact growth is largest (:func:`beyond_limit`).

Errors are relative: ``|value - reference| / scale`` with ``scale =
|reference|`` (margins: at least 1e-9 of the largest principal inertia;
growth rates: ``|s|`` of the exact nutation root, i.e. the error of the
growth rate relative to the nutation frequency). Verdicts (the method's own
check): "pass" / "FAIL" (literature, uncertainty, equal stability verdicts),
"converged" / "FAIL" (the modal self-consistency: the error is within its
own convergence estimate, which says nothing about accuracy), "accurate" /
"INACCURATE" (a user's value without uncertainty), "reference" (the exact
model without literature), "undecided" (the exudyn record cannot decide the
stability: growth rate within 3 sigma of zero), "n/a" (not computable for that method, e.g.
decoupled frequencies from exudyn, or N < component), "error" (the method
raised; the note says why).

Accuracy (every method but the exact one, :func:`judge_accuracy`): the
relative error against the requirement ``rtol`` (``compare(..., rtol=)``,
else the case's ``required_accuracy``, default 1e-3): "accurate",
"INACCURATE" or None; in the entry's ``requirement`` and ``accuracy``.
"""

from __future__ import annotations

import datetime
import json
import math
import platform
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import ConfigError, NumericalError
from ..paths import get_parameter, set_parameter
from ..results import Nutation, Stability
from ..system import System
from .cases import METHODS, QUANTITIES, REQUIRED_ACCURACY, Case, default_settings
from .quantities import QUANTITY, critical_component, decoupled_component

#: Modal tolerance: safety factor on |q_N - q_2N|.
MODAL_SAFETY = 3.0
#: Modal tolerance floor (rounding of the refined quantities).
MODAL_FLOOR = 1e-9
#: Multibody: number of combined standard uncertainties allowed.
MULTIBODY_SIGMAS = 3.0
#: Multibody: relative error of four ANCF cable elements (multibody/DESIGN.md, "Element count and time step").
MULTIBODY_ELEMENT_ERROR = 1e-5
#: Default mode counts and bases.
DEFAULT_MODES = (1, 2, 4, 8, 16)
BASES = ("cantilever", "rotating")
#: Samples kept of a multibody record in the result (for plots and JSON).
RECORD_SAMPLES = 4000


@dataclass(kw_only=True)
class Entry:
    """One cell of the verification matrix.

    Attributes
    ----------
    quantity : str
        "margin", "stable", "critical", "nutation" or "decoupled".
    component : str
        E.g. "min eig", "frequency", "growth rate", "rod0 meridian 1",
        "spin_rate #1".
    method : str
        "impedance", "modal" or "multibody".
    label : str
        Method with its settings, e.g. "modal N=4 cantilever".
    value, reference : float, bool or None
        SI units (see the module docstring); bool for "stable".
    reference_source : str
        "exact model", or the literature/closed form.
    error, tolerance : float or None
        Relative (module docstring); None where not applicable.
    tolerance_basis : str
        Why that tolerance.
    verdict : str
        The method's own check (its tolerance policy): "pass" / "FAIL"
        (literature, uncertainty, equal stability verdicts), "converged" /
        "FAIL" (modal self-consistency), "accurate" / "INACCURATE" (a user's
        value without an uncertainty: held to the requirement), "reference",
        "undecided" (an exudyn record whose growth rate is not significant),
        "n/a" or "error".
    note : str
    unit : str
    modes : int or None
    basis : str or None
    at : str
        Where the system differs from the nominal one (multibody side runs),
        e.g. "spin_rate=0.5"; "" for the nominal system.
    requirement : float or None
        The accuracy requirement (relative error) the entry was judged
        against: ``compare(..., rtol=)``, else the case's
        ``required_accuracy`` (default 1e-3); None for the exact model.
    accuracy : str or None
        "accurate" (error <= requirement; for "stable": the verdict equals
        the exact one), "INACCURATE", or None (nothing to judge).
    path, index : str and int, or None
        "critical": the parameter path and the 1-based (ascending) number of
        the critical value (``component`` "spin_rate #1": "spin_rate", 1).
    rod, plane, order : int, str and int, or None
        "decoupled": rod index, plane ("meridian", "equatorial", "axial") and
        1-based order of the frequency (``component`` "rod0 meridian 1").
    """

    quantity: str
    component: str
    method: str
    label: str
    value: object
    reference: object
    reference_source: str
    error: float | None
    tolerance: float | None
    tolerance_basis: str
    verdict: str
    note: str = ""
    unit: str = ""
    modes: int | None = None
    basis: str | None = None
    at: str = ""
    requirement: float | None = None
    accuracy: str | None = None
    path: str | None = None
    index: int | None = None
    rod: int | None = None
    plane: str | None = None
    order: int | None = None

    def to_dict(self) -> dict:
        return asdict(self)


UNITS = {"margin": "kg m^2", "stable": "", "nutation frequency": "rad/s", "nutation growth rate": "1/s",
         "decoupled": "rad/s", "critical": "", "mobility": ""}
#: Verdicts of a failed check.
FAILING = ("FAIL", "error", "INACCURATE")
#: Quantities of the harness (the case's plus the state-space ``mobility``).
ALL_QUANTITIES = tuple(QUANTITIES) + ("mobility",)


def unit_of(system_or_path, quantity: str, component: str = "", path: str | None = None) -> str:
    """SI unit of a quantity's component (:class:`~.quantities.Quantity`); ``path``: of a critical value."""
    q = QUANTITY.get(quantity)
    return q.unit(component, path) if q is not None else ""


def _fmt(v, digits=10):
    if v is None:
        return "-"
    if isinstance(v, (bool, np.bool_)):
        return "stable" if v else "unstable"
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return f"{v:.{digits}g}"


def _rel(value, ref, scale):
    if value is None or ref is None:
        return None
    return abs(float(value) - float(ref)) / scale


def _verdict(error, tol):
    if error is None or tol is None:
        return "n/a"
    return "pass" if error <= tol else "FAIL"


@dataclass
class ComparisonResult:
    """The verification matrix of one system, with what is needed to draw it.

    Attributes
    ----------
    name : str
        Case name.
    title : str
    system : dict
        Summary (mass properties, rods) of the nominal system.
    settings : dict
        What was asked for: the case's ``[compare]`` settings with the
        arguments of :func:`compare` applied (``required_accuracy`` from
        ``rtol``, ``critical``, ``reference``, ``multibody``, ``modes``,
        ``bases``, ``quick``); never a result.
    entries : list of Entry
    convergence : dict
        quantity component -> basis -> {"modes": [...], "values": [...]}
        plus "exact" (the modal values versus N; for the error-versus-N plot).
    runs : list of dict
        Multibody runs: ``{"at", "parameter", "value", "time", "rates",
        "fit", "exact": {"frequency", "growth_rate"}, "step", "elements",
        "duration", "wall_time", "error"}`` (records decimated to
        ``RECORD_SAMPLES``).
    timings : dict
        Wall time per method, s.
    created : str
        ISO date and time.
    machine : str
    methods_run : list of str
        Names of the methods compared, in order: the built-in ones run
        (always "impedance" first), then the user's models.
    modal_critical : dict
        "<basis> <N>" -> the modal model's critical values along the case's
        critical path (units of that parameter), for every N computed
        (the mode counts and their doubles); empty when no critical value
        was asked for or the modal model was not run.
    """

    name: str
    title: str
    system: dict
    settings: dict
    entries: list
    convergence: dict = field(default_factory=dict)
    runs: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    created: str = ""
    machine: str = ""
    methods_run: list = field(default_factory=list)
    modal_critical: dict = field(default_factory=dict)

    # -- selection ----------------------------------------------------------------
    def select(self, quantity=None, methods=None, component=None, modes=None):
        """Entries filtered by quantity, methods, component and mode counts."""
        out = []
        for e in self.entries:
            if quantity is not None and e.quantity != quantity:
                continue
            if methods is not None and e.method not in methods:
                continue
            if component is not None and e.component != component:
                continue
            if modes is not None and e.method == "modal" and e.modes not in modes:
                continue
            out.append(e)
        return out

    @property
    def failures(self) -> list:
        """Entries whose own check failed: verdict "FAIL", "error" or "INACCURATE"."""
        return [e for e in self.entries if e.verdict in FAILING]

    @property
    def passed(self) -> bool:
        """No entry failed its own check (n/a and reference entries do not count)."""
        return not self.failures

    def inaccurate(self, methods=None) -> list:
        """Entries (of ``methods``, default all) failing the accuracy requirement or their own check.

        An entry counts when its accuracy is "INACCURATE" or its verdict is a
        failure ("FAIL", "error", "INACCURATE").
        """
        return [e for e in self.entries if (methods is None or e.method in methods)
                and (e.accuracy == "INACCURATE" or e.verdict in FAILING)]

    def accurate(self, methods=None) -> bool:
        """Every checked entry of ``methods`` (default all) is accurate and passed its own check."""
        return not self.inaccurate(methods)

    @property
    def user_methods(self) -> list:
        """Names of the methods that are not built in (in order of appearance)."""
        out = []
        for e in self.entries:
            if e.method not in METHODS and e.method not in out:
                out.append(e.method)
        return out

    def counts(self) -> dict:
        out = {}
        for e in self.entries:
            out[e.verdict] = out.get(e.verdict, 0) + 1
        return out

    # -- text -------------------------------------------------------------------------
    def table_rows(self, entries=None):
        rows = []
        for e in entries if entries is not None else self.entries:
            qty = e.quantity + (f" {e.component}" if e.component else "") + (f" @ {e.at}" if e.at else "")
            rows.append([qty, e.label, _fmt(e.value), _fmt(e.reference), e.reference_source,
                         "-" if e.error is None else f"{e.error:.2e}",
                         "-" if e.tolerance is None else f"{e.tolerance:.2e}", e.verdict,
                         "-" if e.requirement is None else f"{e.requirement:.2e}", e.accuracy or "-",
                         e.unit or "-"])
        return rows

    #: Columns of :meth:`table`; the verdict stays the 8th (index 7) column.
    HEADERS = ["quantity", "method", "value", "reference", "reference source", "rel. error", "tolerance",
               "verdict", "required", "accuracy", "unit"]

    def table(self, entries=None) -> str:
        """The verification matrix as plain text (quantity x method)."""
        from ..cli import table

        head = f"{self.title} ({self.name}): " + ", ".join(f"{v} {k}" for k, v in sorted(self.counts().items()))
        acc = {}
        for e in self.entries:
            if e.accuracy:
                acc[e.accuracy] = acc.get(e.accuracy, 0) + 1
        if acc:
            req = sorted({e.requirement for e in self.entries if e.requirement is not None})
            head += (f"; accuracy (required rel. error {', '.join(f'{r:g}' for r in req)}): "
                     + ", ".join(f"{v} {k}" for k, v in sorted(acc.items())))
        return head + "\n" + table(self.table_rows(entries), self.HEADERS)

    def markdown(self, entries=None) -> str:
        rows = self.table_rows(entries)
        lines = ["| " + " | ".join(self.HEADERS) + " |", "|" + "---|" * len(self.HEADERS)]
        for r in rows:
            r = list(r)
            r[7] = f"**{r[7]}**" if r[7] in FAILING else r[7]
            r[9] = f"**{r[9]}**" if r[9] == "INACCURATE" else r[9]
            lines.append("| " + " | ".join(str(c).replace("|", "/") for c in r) + " |")
        return "\n".join(lines)

    # -- JSON ----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        from ..cli import to_jsonable

        return to_jsonable({
            "name": self.name, "title": self.title, "system": self.system, "settings": self.settings,
            "methods_run": self.methods_run, "modal_critical": self.modal_critical,
            "entries": [e.to_dict() for e in self.entries], "convergence": self.convergence,
            "runs": self.runs, "timings": self.timings, "created": self.created, "machine": self.machine,
            "passed": self.passed, "counts": self.counts()})

    def to_json(self, indent=None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def save(self, path) -> None:
        """Write :meth:`to_json` to ``path``."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(self.to_json(indent=1))

    @classmethod
    def from_dict(cls, data: dict) -> "ComparisonResult":
        entries = [Entry(**e) for e in data["entries"]]  # older files: no requirement/accuracy (None)
        settings = dict(data["settings"])
        # older files kept these results in the settings
        methods_run = settings.pop("methods_run", [])
        modal_critical = settings.pop("modal_critical", {})
        return cls(name=data["name"], title=data["title"], system=data["system"], settings=settings,
                   entries=entries, convergence=data.get("convergence", {}), runs=data.get("runs", []),
                   timings=data.get("timings", {}), created=data.get("created", ""),
                   machine=data.get("machine", ""), methods_run=list(data.get("methods_run", methods_run)),
                   modal_critical=dict(data.get("modal_critical", modal_critical)))

    @classmethod
    def load(cls, path) -> "ComparisonResult":
        """Read a result written by :meth:`save`."""
        with open(path, encoding="utf-8") as fh:
            return cls.from_dict(json.load(fh))

    # -- figure --------------------------------------------------------------------------
    def plot(self):
        """Error / tolerance of every checked entry (log scale; right of 1 fails).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from matplotlib.figure import Figure

        checked = [e for e in self.entries if e.error is not None and e.tolerance is not None]
        fig = Figure(figsize=(8, 0.22 * len(checked) + 1.5), layout="constrained")
        ax = fig.subplots()
        if not checked:
            ax.text(0.5, 0.5, "no checked entries", ha="center", transform=ax.transAxes)
            return fig
        ratio = [max(e.error, 1e-17) / max(e.tolerance, 1e-300) for e in checked]
        colours = {"impedance": "C0", "modal": "C1", "multibody": "C2"}
        for k, m in enumerate(self.user_methods):  # not C3 (red: the failure line and edges)
            colours[m] = ("C4", "C5", "C6", "C8", "C9", "C7")[k % 6]
        y = np.arange(len(checked))
        ax.barh(y, ratio, color=[colours.get(e.method, "grey") for e in checked],
                edgecolor=["red" if r > 1 else "none" for r in ratio])
        ax.set_xscale("log")
        ax.axvline(1.0, color="red", lw=1)
        ax.set_yticks(y, [f"{e.quantity} {e.component} {'@ ' + e.at if e.at else ''} | {e.label}"
                          for e in checked], fontsize=6)
        ax.invert_yaxis()
        from matplotlib.patches import Patch

        shown = list(dict.fromkeys(e.method for e in checked))
        ax.legend(handles=[Patch(color=colours.get(m, "grey"), label=m) for m in shown], fontsize=6,
                  loc="lower right")
        ax.set_xlabel("relative error / tolerance (fails right of the red line)")
        ax.set_title(f"{self.title}: verification matrix", fontsize=9)
        return fig


# =============================================================================== evaluation
def system_summary(system: System) -> dict:
    """JSON-able summary of a system (composite mass properties, rods, rotors)."""
    mp = system.mass_properties
    return {
        "name": system.name, "spin_rate": system.spin_rate, "translation": system.translation,
        "rotor_momentum": system.rotor_momentum, "mass": mp.mass,
        "center_of_mass": np.asarray(mp.center_of_mass).tolist(), "inertia": np.asarray(mp.inertia).tolist(),
        "body": {"mass": system.body.mass, "inertia": list(system.body.inertia)},
        "rods": [{"kind": f.rod.kind, "length": f.rod.length, "mass_per_length": f.rod.mass_per_length,
                  "bending_stiffness": f.rod.bending_stiffness, "tip_mass": f.rod.tip_mass,
                  "damping": f.rod.damping, "r": f.r, "h": f.h, "azimuth_deg": f.rod.azimuth_deg,
                  "direction": f.rod.direction, "epsilon": f.epsilon, "rho": f.rho,
                  "tip_mass_ratio": f.tip_mass_ratio} for f in system.rod_frames],
    }


def _distinct_rods(system: System) -> list:
    """Indices of rods that are not copies of an earlier one (:func:`spinstab.derived.equal_rod_classes`)."""
    from ..derived import equal_rod_classes

    return [c[0] for c in equal_rod_classes(system)]


def _decoupled_components(dec: list, rods: list, count: int = 3, parts: dict | None = None) -> dict:
    """Component -> frequency (rad/s) of the first ``count`` decoupled frequencies of the ``rods``.

    ``parts`` (optional) receives ``("decoupled", component) -> {"rod", "plane", "order"}``.
    """
    out = {}
    for d in dec:
        if d["rod"] not in rods:
            continue
        for k, f in enumerate(sorted(d["frequencies"])[:count]):
            comp = decoupled_component(d["rod"], d["plane"], k + 1)
            out[comp] = float(f)
            if parts is not None:
                parts[("decoupled", comp)] = {"rod": int(d["rod"]), "plane": d["plane"], "order": k + 1}
    return out


def _parts(ex, quantity, comp, crit_cfg=None) -> dict:
    """The structured fields (Entry keywords) of an exact component; for "critical" at least its path."""
    out = dict(ex.get("parts", {}).get((quantity, comp), {}))
    if quantity == "critical" and "path" not in out and crit_cfg is not None:
        out["path"] = crit_cfg["path"]
    return out


def _margin_components(stab) -> dict:
    return Stability.of(stab).components() if not isinstance(stab, Stability) else stab.components()


def _signed(nut) -> float:
    return float(Nutation.of(nut).signed_frequency)


class _Exact:
    """The exact model's quantities of one system (lazily computed)."""

    def __init__(self, system, method=None):
        from .methods import ImpedanceMethod

        self.method = method or ImpedanceMethod()
        self.system = system

    @property
    def stab(self):
        return self.method.stability(self.system)

    @property
    def nutation(self):
        return self.method.nutation(self.system)

    @property
    def decoupled(self):
        return [{"rod": d.rod, "plane": d.plane, "frequencies": d.frequencies}
                for d in self.method.decoupled(self.system)]


def _progress_wrapper(progress):
    if progress is None:
        return lambda frac, msg="": None
    return progress


def compare(system, methods=METHODS, modes=DEFAULT_MODES, *, bases=BASES, quantities=None,
            critical=None, references=None, multibody=None, quick=False, progress=None,
            name=None, rtol=None, against=()) -> ComparisonResult:
    """Compare the exact, modal and multibody models (and the literature) on one system.

    Parameters
    ----------
    system : System or Case
        A Case brings its ``[compare]`` settings (critical path, references,
        multibody runs); a System gets :func:`~.cases.default_settings`.
    methods : sequence of {"impedance", "modal", "multibody"} or Method
        Built-in names, and any user model: a :class:`~.methods.Method`, a
        callable ``f(system)``, a python-control LTI with the hub channels or
        a file (see :func:`~.methods.as_method`). "impedance" is always
        evaluated (it is the reference).
    modes : sequence of int
        Mode counts N of the modal model (the model is also evaluated at
        2 N for the tolerance).
    bases : sequence of {"cantilever", "rotating"}
    quantities : sequence of str, optional
        Subset of "margin", "stable", "critical", "nutation", "decoupled"
        (default: the case's list).
    critical : dict, optional
        ``{"path", "lo", "hi"[, "points"]}`` overriding the case's.
    references : list of dict, optional
        ``[[compare.reference]]`` tables overriding the case's.
    multibody : dict, optional
        Overrides of ``[compare.multibody]`` (``sides``, ``periods``,
        ``max_duration``, ``elements``, ``step``, ``perturbation``).
    quick : bool
        Shorter exudyn records (``quick_periods``, ``quick_max_duration``).
    progress : callable(fraction, message), optional
    name : str, optional
    rtol : float, optional
        Accuracy requirement (relative error) of every method compared:
        each entry's ``accuracy`` is "accurate" when its error is within it
        (default: the case's ``required_accuracy``, 1e-3).
    against : sequence, optional
        More user models (as in ``methods``); always compared.

    Returns
    -------
    ComparisonResult

    Raises
    ------
    ConfigError
        Unknown method or quantity, bad ranges or references.
    """
    if isinstance(system, Case):
        case = system
        system, settings = case.system, json.loads(json.dumps(case.settings))
        name = name or case.name
    elif isinstance(system, System):
        settings = default_settings(system)
        name = name or (system.name or "system")
    else:
        raise ConfigError("system", f"must be a System or Case, got {type(system).__name__}")
    from .methods import as_method

    builtin, users = [], []
    for m in tuple(methods) + tuple(against or ()):
        if isinstance(m, str) and m in METHODS:
            builtin.append(m)
        elif isinstance(m, str) and not any(c in m for c in ".:/\\"):
            raise ConfigError("methods", f"unknown method {m!r}; known: {', '.join(METHODS)}, or a user model "
                              "(Method, callable, python-control LTI, values file, time history)")
        else:
            users.append(as_method(m))
    names = [u.name for u in users]
    for n in names:
        if n in METHODS or names.count(n) > 1:
            raise ConfigError("name", f"method name {n!r} is taken (built-in or given twice): give each model "
                              "its own name (--name, the file's 'name')")
    methods = tuple(builtin)
    if "impedance" not in methods:
        methods = ("impedance",) + methods
    auto_quantities = quantities is None
    quantities = tuple(quantities) if quantities is not None else tuple(settings["quantities"])
    for q in quantities:
        if q not in ALL_QUANTITIES:
            raise ConfigError("quantities", f"unknown quantity {q!r}; known: {', '.join(ALL_QUANTITIES)}")
    if rtol is not None:
        if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not math.isfinite(rtol) or rtol <= 0:
            raise ConfigError("rtol", f"must be a positive relative error, got {rtol!r}")
        settings["required_accuracy"] = float(rtol)
    requirement = float(settings.get("required_accuracy", REQUIRED_ACCURACY))
    modes = sorted({int(n) for n in modes})
    if not modes or modes[0] < 1:
        raise ConfigError("modes", f"must be positive integers, got {modes!r}")
    if critical is not None:
        settings["critical"] = dict(critical)
    if references is not None:
        settings["reference"] = list(references)
    if multibody:
        settings["multibody"].update(multibody)
    settings["modes"], settings["bases"] = list(modes), list(bases)
    settings["quick"] = bool(quick)
    report = _progress_wrapper(progress)

    result = ComparisonResult(name=name, title=system.name or name, system=system_summary(system),
                              settings=settings, entries=[], methods_run=list(methods) + [u.name for u in users],
                              created=datetime.datetime.now().isoformat(timespec="seconds"),
                              machine=f"{platform.machine()} {platform.processor() or ''} "
                                      f"{platform.system()} Python {platform.python_version()}".strip())
    exact = _Exact(system)
    refs = [r for r in _references(system, settings["reference"]) if r.quantity in quantities]
    crit_cfg = settings["critical"] if "critical" in quantities else None

    # ---- exact model
    report(0.02, "exact model")
    t0 = time.perf_counter()
    ex = _exact_values(system, exact, quantities, crit_cfg,
                       keep_diagonal=any(r.quantity == "margin" for r in refs))
    result.timings["impedance"] = time.perf_counter() - t0
    _impedance_entries(result, ex, refs, system)

    # ---- modal model
    if "modal" in methods:
        t0 = time.perf_counter()
        _modal_entries(result, system, ex, quantities, crit_cfg, modes, bases,
                       lambda f, m="": report(0.05 + 0.45 * f, m))
        result.timings["modal"] = time.perf_counter() - t0
    # ---- multibody
    if "multibody" in methods:
        t0 = time.perf_counter()
        # explicit exudyn points ("sides") lie on the case's critical path whether or not the
        # critical value itself was asked for
        mb_crit = crit_cfg if crit_cfg is not None or not settings["multibody"].get("sides") \
            else settings.get("critical")
        _multibody_entries(result, system, ex, quantities, mb_crit, settings["multibody"], quick,
                           lambda f, m="": report(0.5 + 0.5 * f, m))
        result.timings["multibody"] = time.perf_counter() - t0
    # ---- the user's models, each through the Method protocol
    for k, um in enumerate(users):
        report(0.95, f"{um.name}")
        t0 = time.perf_counter()
        _user_entries(result, um, system, ex, exact, quantities, crit_cfg, requirement, auto_quantities)
        result.timings[um.name] = time.perf_counter() - t0
    for e in result.entries:  # every entry with its unit (today's tables left some out)
        if not e.unit:
            e.unit = unit_of(system, e.quantity, e.component, e.path)
    judge_accuracy(result.entries, requirement)
    report(1.0, "done")
    return result


def judge_accuracy(entries, requirement: float) -> None:
    """Set each entry's ``requirement`` and ``accuracy`` (the exact model's entries are not judged).

    "accurate": relative error <= requirement (for "stable": the verdict
    equals the exact one); "INACCURATE" otherwise, or when the method gave
    no value where the exact model has one; None when nothing is judged
    (reference, n/a entries).
    """
    for e in entries:
        if e.method == "impedance":
            continue
        e.requirement = float(requirement)
        if e.verdict == "error":
            e.accuracy = "INACCURATE"
        elif e.quantity == "stable":
            e.accuracy = None if e.value is None or e.reference is None else (
                "accurate" if bool(e.value) == bool(e.reference) else "INACCURATE")
        elif e.error is not None:
            e.accuracy = "accurate" if e.error <= requirement else "INACCURATE"
        elif e.reference is not None and e.value is None and e.verdict in FAILING:
            e.accuracy = "INACCURATE"
        else:
            e.accuracy = None


def _references(system, tables):
    from .literature import reference

    return [reference(system, t) for t in tables]


def _exact_values(system, exact, quantities, crit_cfg, keep_diagonal=False) -> dict:
    out = {"errors": {}, "parts": {}}

    def attempt(quantity, fn):
        try:
            fn()
        except ConfigError:
            raise
        except Exception as err:  # a failing exact model is reported, not hidden
            out["errors"][quantity] = f"{type(err).__name__}: {err}"

    def margin():
        comps = _margin_components(exact.stab)
        if not keep_diagonal and abs(comps["K11"] - comps["K22"]) <= 1e-12 * max(abs(comps["K11"]), 1.0):
            comps = {"min eig": comps["min eig"]}
        out["margin"] = comps

    def nutation():
        out["nutation"] = exact.nutation.components()

    def critical():
        res = exact.method.critical(system, crit_cfg["path"], crit_cfg["lo"], crit_cfg["hi"],
                                    points=crit_cfg.get("points", 41))
        out["critical"] = {}
        for k, c in enumerate(res.critical):
            comp = critical_component(crit_cfg["path"], k + 1)
            out["critical"][comp] = float(c)
            out["parts"][("critical", comp)] = {"path": crit_cfg["path"], "index": k + 1}
        out["critical_intervals"] = res.stable_intervals

    if "margin" in quantities:
        attempt("margin", margin)
    if "stable" in quantities:
        attempt("stable", lambda: out.__setitem__("stable", {"": bool(exact.stab.stable)}))
    if "nutation" in quantities:
        attempt("nutation", nutation)
    if "decoupled" in quantities and system.rods:
        attempt("decoupled", lambda: out.__setitem__(
            "decoupled", _decoupled_components(exact.decoupled, _distinct_rods(system), parts=out["parts"])))
    if crit_cfg is not None:
        attempt("critical", critical)
    return out


def _scale(quantity, component, ref, ex, system):
    if quantity == "margin":
        return max(abs(ref), 1e-9 * float(np.max(np.diag(system.mass_properties.inertia))))
    if quantity == "nutation" and component == "growth rate":
        nut = ex.get("nutation", {})
        return max(math.hypot(nut.get("frequency", 0.0), nut.get("growth rate", 0.0)), 1e-300)
    return max(abs(ref), 1e-300)


def _impedance_entries(result, ex, refs, system):
    byq = {}
    for r in refs:
        for comp, v in r.values.items():
            byq[(r.quantity, comp)] = (v, r.rtol[comp], r)
    for quantity, msg in ex.get("errors", {}).items():
        result.entries.append(Entry(quantity=quantity, component="", method="impedance", label="impedance",
                                    value=None, reference=None, reference_source="exact model", error=None,
                                    tolerance=None, tolerance_basis="", verdict="error", note=msg))
    for quantity in ("margin", "stable", "critical", "nutation", "decoupled"):
        comps = ex.get(quantity)
        if comps is None:
            continue
        if quantity == "critical" and not comps:
            result.entries.append(Entry(quantity="critical", component=f"{result.settings['critical']['path']}",
                                        method="impedance", label="impedance", value=None, reference=None,
                                        reference_source="exact model", error=None, tolerance=None,
                                        tolerance_basis="", verdict="reference",
                                        note="no critical value in the range searched",
                                        path=result.settings["critical"]["path"]))
        for comp, value in comps.items():
            ref = None
            parts = _parts(ex, quantity, comp)
            if quantity == "critical":
                ref = byq.get(("critical", parts["path"]))
            else:
                ref = byq.get((quantity, comp))
            if ref is None:
                result.entries.append(Entry(quantity=quantity, component=comp, method="impedance", label="impedance",
                                            value=value, reference=value, reference_source="exact model", error=None,
                                            tolerance=None, tolerance_basis="", verdict="reference",
                                            unit=UNITS.get(quantity, ""), **parts))
                continue
            rv, rtol, r = ref
            err = _rel(value, rv, _scale(quantity, comp, rv, ex, system))
            result.entries.append(Entry(quantity=quantity, component=comp, method="impedance", label="impedance",
                                        value=value, reference=rv, reference_source=r.source, error=err,
                                        tolerance=rtol, tolerance_basis=r.basis, verdict=_verdict(err, rtol),
                                        unit=UNITS.get(quantity, ""), **parts))
    # literature components the exact model did not produce (e.g. a missing critical value)
    for (quantity, comp), (rv, rtol, r) in byq.items():
        if quantity == "critical":
            if not any(q == "critical" and p["path"] == comp for (q, _), p in ex.get("parts", {}).items()):
                result.entries.append(Entry(quantity=quantity, component=comp, method="impedance", label="impedance",
                                            value=None, reference=rv, reference_source=r.source, error=None,
                                            tolerance=rtol, tolerance_basis=r.basis, verdict="FAIL",
                                            note="the exact model found no critical value", path=comp))
        elif comp not in ex.get(quantity, {}):
            result.entries.append(Entry(quantity=quantity, component=comp, method="impedance", label="impedance",
                                        value=None, reference=rv, reference_source=r.source, error=None,
                                        tolerance=rtol, tolerance_basis=r.basis, verdict="FAIL",
                                        note="the exact model gave no such component"))


# ------------------------------------------------------------------------------------ modal
def _modal_values(system, N, basis, quantities, crit_cfg, exact_crit):
    from .methods import ModalMethod

    out, notes = {}, {}
    method = ModalMethod(N, basis)
    model = method.model(system)
    if "margin" in quantities or "stable" in quantities:
        st = method.stability(system)
        if "margin" in quantities:
            out["margin"] = _margin_components(st)
        if "stable" in quantities:
            out["stable"] = {"": bool(st.stable)}
    if "nutation" in quantities:
        try:
            nut = method.native_nutation(system)
            out["nutation"] = Nutation.of(nut).components()
            out["roots"] = [complex(r.s) for r in model.roots(nutation=nut)]
            if nut.growth_rate is None:
                notes[("nutation", "growth rate")] = "growth rate below the rounding bound"
        except Exception as err:  # reported as an "error" entry
            notes[("nutation", "*")] = f"error: {type(err).__name__}: {err}"
    if "decoupled" in quantities and system.rods:
        out["decoupled"] = _decoupled_components([{"rod": d.rod, "plane": d.plane, "frequencies": d.frequencies}
                                                  for d in method.decoupled(system)], _distinct_rods(system))
    if crit_cfg is not None:
        try:
            res = method.critical(system, crit_cfg["path"], crit_cfg["lo"], crit_cfg["hi"],
                                  points=crit_cfg.get("points", 41))
        except Exception as err:  # reported as an "error" entry
            notes[("critical", "*")] = f"error: {type(err).__name__}: {err}"
            return out, notes
        vals = {}
        for comp, c_exact in exact_crit.items():
            vals[comp] = min(res.critical, key=lambda c: abs(c - c_exact)) if res.critical else None
        out["critical"] = vals
        out["critical_all"] = list(res.critical)
    return out, notes


def _modal_entries(result, system, ex, quantities, crit_cfg, modes, bases, progress):
    levels = sorted(set(modes) | {2 * n for n in modes})
    exact_crit = ex.get("critical", {})
    total = len(levels) * len(bases)
    done = 0
    vals = {}
    for basis in bases:
        for N in levels:
            progress(done / total, f"modal N={N} {basis}")
            vals[(basis, N)] = _modal_values(system, N, basis, quantities, crit_cfg, exact_crit)
            done += 1
    conv = {}
    for quantity in ("margin", "stable", "critical", "nutation", "decoupled"):
        comps = ex.get(quantity)
        if comps is None:
            continue
        for basis in bases:
            for N in modes:
                v, notes = vals[(basis, N)]
                v2, _ = vals[(basis, 2 * N)]
                label = f"modal N={N} {basis}"
                for comp, ref in comps.items():
                    value = v.get(quantity, {}).get(comp)
                    note = notes.get((quantity, comp)) or notes.get((quantity, "*"), "")
                    if quantity == "stable":
                        verdict = "pass" if value == ref else ("FAIL" if value is not None else "n/a")
                        if verdict == "FAIL" and value and not ref:
                            note = "false stability: the truncated model calls an unstable craft stable"
                        result.entries.append(Entry(quantity=quantity, component=comp, method="modal", label=label,
                                                    value=value, reference=ref, reference_source="exact model",
                                                    error=None, tolerance=None,
                                                    tolerance_basis="verdict must equal the exact one",
                                                    verdict=verdict, note=note, modes=N, basis=basis,
                                                    **_parts(ex, quantity, comp)))
                        continue
                    scale = _scale(quantity, comp, ref, ex, system)
                    err = _rel(value, ref, scale)
                    v2c = v2.get(quantity, {}).get(comp)
                    tol = None
                    if value is not None and v2c is not None:
                        tol = max(MODAL_SAFETY * abs(value - v2c) / scale, MODAL_FLOOR)
                    verdict = _verdict(err, tol)
                    if verdict == "pass":  # within its own convergence estimate: converged, not "accurate"
                        verdict = "converged"
                    if note.startswith("error"):
                        verdict = "error"
                    elif quantity == "critical" and value is None:
                        verdict = "FAIL"
                        note = "no stability boundary in the range (the exact model has one)"
                    if verdict == "FAIL" and quantity == "nutation" and comp == "frequency" and v.get("roots"):
                        near = min(v["roots"], key=lambda r: abs(abs(r.imag) - abs(ref)))
                        note = (f"the modal model has a root at |Im s| = {abs(near.imag):.10g} "
                                f"(rel. diff {abs(abs(near.imag) - abs(ref)) / abs(ref):.1e}): the two models "
                                "call different roots the nutation")
                    result.entries.append(Entry(quantity=quantity, component=comp, method="modal", label=label,
                                                value=value, reference=ref, reference_source="exact model", error=err,
                                                tolerance=tol,
                                                tolerance_basis=f"{MODAL_SAFETY:g} |q_N - q_2N| (N={N} vs {2 * N})",
                                                verdict=verdict, note=note, unit=UNITS.get(quantity, ""), modes=N,
                                                basis=basis, **_parts(ex, quantity, comp)))
                    key = f"{quantity} {comp}".strip()
                    c = conv.setdefault(key, {"exact": ref, "scale": scale})
                    c.setdefault(basis, {"modes": [], "values": []})
            # convergence record over every level computed
            for comp, ref in comps.items():
                if quantity == "stable":
                    continue
                key = f"{quantity} {comp}".strip()
                c = conv.setdefault(key, {"exact": ref, "scale": _scale(quantity, comp, ref, ex, system)})
                c[basis] = {"modes": levels,
                            "values": [vals[(basis, N)][0].get(quantity, {}).get(comp) for N in levels]}
    result.convergence = conv
    # the modal model's boundaries per N (for the report)
    if crit_cfg is not None:
        result.modal_critical = {f"{basis} {N}": vals[(basis, N)][0].get("critical_all", [])
                                 for basis in bases for N in levels}
    progress(1.0, "modal done")


# -------------------------------------------------------------------------------- multibody
def multibody_tolerances(freq: float, growth: float, W: float, step: float, fit) -> tuple:
    """Absolute tolerances (rad/s, 1/s) of a multibody nutation fit.

    ``3 u_fit + e_h``: the fit's combined uncertainty (record length) plus the
    time-step estimate of generalised-alpha on the inertial-frame motion at
    ``omega_i = W + omega`` (relative phase error (omega_i h)^2/12, algorithmic
    damping omega_i (omega_i h)^3) plus four-element discretisation 1e-5 |omega|.
    """
    wi = abs(W + freq)
    e_f = wi * (wi * step) ** 2 / 12 + MULTIBODY_ELEMENT_ERROR * abs(freq)
    e_g = wi * (wi * step) ** 3
    tol_f = MULTIBODY_SIGMAS * float(fit.frequency_uncertainty) + e_f
    tol_g = MULTIBODY_SIGMAS * float(fit.growth_rate_uncertainty) + e_g
    return tol_f, tol_g, e_f, e_g


def multibody_duration(freq: float, growth: float, W: float, periods: float, cap: float) -> float:
    """Record length of an exudyn run from the exact nutation root, s.

    ``periods`` nutation periods, capped at ``cap``; a divergent root
    (frequency below 1e-6 W, growing) gets ``DIVERGENT_EFOLDS`` e-foldings of
    its growth rate instead (its run stops at the amplitude limit; sized from
    the period floor 1e-3 W it would ask for the whole cap). An oscillating
    root is not given a number of e-foldings: the fit resolves far less than
    one (dual_spin at R = 66.7 N m s: 5.43e-7 +/- 1.5e-8 1/s from 900 s,
    5e-4 e-foldings), and half an e-folding would lengthen six of the
    catalogue's runs to the 900 s cap. A record too short to decide leaves
    the verdict "undecided"; the fit's note says how long it would need.

    Parameters
    ----------
    freq, growth : float
        Exact nutation frequency (rad/s, signed) and growth rate (1/s).
    W : float
        Spin rate, rad/s.
    periods, cap : float
        Nutation periods wanted, maximum duration (s).
    """
    if abs(freq) < 1e-6 * W and growth > 0:
        return min(DIVERGENT_EFOLDS / growth, cap)
    return min(periods * 2 * math.pi / max(abs(freq), 1e-3 * W), cap)


def _decimate(t, y, n=RECORD_SAMPLES):
    k = max(1, len(t) // n)
    return np.asarray(t)[::k], np.asarray(y)[::k]


#: Candidate exudyn points beyond a limit c: c (c / x0)^(k / SIDE_CANDIDATES), k = 1 .. SIDE_CANDIDATES.
SIDE_CANDIDATES = 4
#: Multibody record of a divergent (real) nutation root: this many e-foldings (the run's
#: amplitude limit, 0.1 x spin from 0.01, usually ends it after ln 10 = 2.3).
DIVERGENT_EFOLDS = 4.0


def beyond_limit(system, path, c, lo=-math.inf, hi=math.inf):
    """The exudyn point on the other side of the limit ``c`` from the nominal value x0.

    Candidates: ``x_k = c (c / x0)^(k / SIDE_CANDIDATES)``, k = 1 .. SIDE_CANDIDATES
    (the last one the mirror point ``c^2 / x0``), within [lo, hi]. Of those whose exact
    verdict differs from the nominal one, the one with the largest exact nutation
    |growth rate| (the most e-foldings in a record of given length, so the one a time
    record decides soonest); None if no candidate qualifies. Past a second limit a craft can
    be unstable only by a weak energy sink (dual_spin at the mirror point R = 66.7 N m s:
    growth 5.4e-7 1/s, 5e-4 e-foldings in 900 s) while between the two limits it diverges
    (R = 90 N m s: a real root, 0.026 1/s).

    Parameters
    ----------
    system : System
    path : str
        Parameter path of the critical value (units of that parameter).
    c : float
        The exact limit, > 0, same units.
    lo, hi : float
        Range of the parameter.

    Returns
    -------
    float or None
    """
    from .methods import ImpedanceMethod

    x0 = get_parameter(system, path)
    if not (x0 > 0 and c > 0) or abs(x0 - c) <= 1e-12 * c:
        return None
    imp = ImpedanceMethod()
    try:
        nominal = bool(imp.stability(system).stable)
    except Exception:
        nominal = None
    best, best_g = None, -1.0
    for k in range(1, SIDE_CANDIDATES + 1):
        x = c * (c / x0) ** (k / SIDE_CANDIDATES)
        if not lo <= x <= hi:
            continue
        sp = set_parameter(system, path, x)
        try:
            stable = bool(imp.stability(sp).stable)
            g = abs(float(imp.nutation(sp).growth_rate))
        except Exception:
            continue
        if stable != nominal and math.isfinite(g) and g > best_g:
            best, best_g = x, g
    if best is None and lo <= c * c / x0 <= hi:
        best = c * c / x0  # the exact model could not rank the candidates: the mirror point
    return best


def multibody_points(system, crit_cfg, ex, sides):
    """The (label, system) pairs to simulate: the nominal system and one beyond the limit.

    ``sides``: explicit parameter values along the critical path (the nominal
    system is then simulated only if it is among them); default: the nominal
    value x0 and, when the exact model has a critical value c, the point
    :func:`beyond_limit` chooses on the other side of the nearest one.
    """
    pts = []
    if crit_cfg is None:
        return [("", system)]
    path = crit_cfg["path"]
    x0 = get_parameter(system, path)
    if sides:
        for x in sides:
            x = float(x)
            if abs(x - x0) <= 1e-12 * max(abs(x0), 1.0):
                pts.append(("", system))
            else:
                pts.append((f"{path}={x:.6g}", set_parameter(system, path, x)))
        return pts
    pts.append(("", system))
    crits = list(ex.get("critical", {}).values())
    if crits and x0 > 0:
        c = min(crits, key=lambda c: abs(c - x0))
        x = beyond_limit(system, path, c, crit_cfg["lo"], crit_cfg["hi"])
        if x is not None:
            pts.append((f"{path}={x:.6g}", set_parameter(system, path, x)))
    return pts


def _refit(sim, expected):
    """The nutation fit of a simulated record with the exact root ``expected`` (1/s) as the hint."""
    from ..multibody import fit_nutation
    from ..multibody.simulation import SKIP_STEPS

    t = np.asarray(sim.time)
    skip = min(SKIP_STEPS * sim.step, 0.1 * (t[-1] - t[0]))
    fit = fit_nutation(t, sim.rates, skip=skip, expected=expected)
    if getattr(sim, "stopped", "") and fit.stable is not False:
        fit.message += f"; {sim.stopped}"
    return fit


def _multibody_entries(result, system, ex, quantities, crit_cfg, cfg, quick, progress):
    from .. import multibody as mb
    from .methods import ImpedanceMethod, MultibodyMethod

    points = multibody_points(system, crit_cfg, ex, cfg.get("sides"))
    periods = cfg["quick_periods"] if quick else cfg["periods"]
    cap = cfg["quick_max_duration"] if quick else cfg["max_duration"]
    for k, (at, sp) in enumerate(points):
        progress(k / len(points), f"exudyn run {k + 1}/{len(points)}" + (f" ({at})" if at else ""))
        try:
            side = ImpedanceMethod()
            if at or "nutation" not in ex:
                nut = side.nutation(sp)
                ref_f, ref_g = float(nut.signed_frequency), float(nut.growth_rate)
            else:
                ref_f, ref_g = ex["nutation"]["frequency"], ex["nutation"]["growth rate"]
            ref_stable = bool(side.stability(sp).stable)
        except Exception as err:  # the exact prediction is needed for the record length
            result.entries.append(Entry(quantity="nutation", component="frequency", method="multibody",
                                        label="multibody", value=None, reference=None, reference_source="exact model",
                                        error=None, tolerance=None, tolerance_basis="", verdict="error",
                                        note=f"exact model failed: {type(err).__name__}: {err}", at=at))
            continue
        W = sp.spin_rate
        duration = multibody_duration(ref_f, ref_g, W, periods, cap)
        step = cfg.get("step") or mb.default_step(sp)
        duration = max(duration, 60 * step)
        run = {"at": at, "parameter": crit_cfg["path"] if crit_cfg else None,
               "value": get_parameter(sp, crit_cfg["path"]) if crit_cfg else None,
               "exact": {"frequency": ref_f, "growth_rate": ref_g, "stable": ref_stable},
               "requested_duration": duration, "elements": cfg["elements"], "step": step, "error": ""}
        label = f"multibody {cfg['elements']} el, h={step:.3g} s, T={duration:.4g} s"
        t0 = time.perf_counter()
        companion = int(cfg.get("companion_elements", int(cfg["elements"]) // 2) or 0)
        share = 0.7 if companion else 1.0
        try:
            # the reported run and its companion with fewer elements, each a MultibodyMethod
            sim = MultibodyMethod(int(cfg["elements"]), step, duration, float(cfg["perturbation"])).simulate(
                sp, progress=lambda f, k=k: progress((k + share * f) / len(points), f"exudyn run {k + 1}"))
            coarse = None
            if companion:
                coarse = MultibodyMethod(companion, step, duration, float(cfg["perturbation"])).simulate(
                    sp, progress=lambda f, k=k: progress((k + share + (1 - share) * f) / len(points),
                                                         f"exudyn run {k + 1} ({companion} el)"))
        except Exception as err:  # NumericalError, or exudyn's own: reported, never hidden
            run["error"] = f"{type(err).__name__}: {err}"
            run["wall_time"] = time.perf_counter() - t0
            result.runs.append(run)
            for q, c in (("nutation", "frequency"), ("nutation", "growth rate"), ("stable", "")):
                if q in quantities or (q == "stable" and at):
                    result.entries.append(Entry(quantity=q, component=c, method="multibody", label=label, value=None,
                                                reference=None, reference_source="exact model", error=None,
                                                tolerance=None, tolerance_basis="", verdict="error", note=str(err),
                                                at=at))
            continue
        fit, fit_stable = sim.nutation, sim.stable
        if hasattr(sim, "time") and hasattr(sim, "rates"):
            # the nutation is the fitted mode nearest the exact root (not merely the strongest one:
            # nonsymmetric_axial_fixed at W = 3.08 rad/s, a decaying rod mode at 1.63 rad/s had more RMS
            # over 31 s than the growing nutation at -0.17 rad/s and was read as the nutation)
            fit = _refit(sim, complex(ref_g, ref_f))
            fit_stable = fit.stable
        f_mb = float(fit.signed_frequency) if hasattr(fit, "signed_frequency") else _signed(fit)
        g_mb = float(fit.growth_rate)
        tol_f, tol_g, e_f, e_g = multibody_tolerances(f_mb, g_mb, W, sim.step, fit)
        el_f = el_g = 0.0
        if coarse is not None:
            cf = _refit(coarse, complex(ref_g, ref_f)) if hasattr(coarse, "rates") else coarse.nutation
            el_f = abs(f_mb - (float(cf.signed_frequency) if hasattr(cf, "signed_frequency") else _signed(cf)))
            el_g = abs(g_mb - float(cf.growth_rate))
            # the element term replaces the fixed estimate by the measured E/2 vs E difference
            tol_f += el_f - MULTIBODY_ELEMENT_ERROR * abs(f_mb)
            e_f += el_f - MULTIBODY_ELEMENT_ERROR * abs(f_mb)
            tol_g += el_g
            run["companion"] = {"elements": companion, "fit": cf.to_dict()}
        t, y = _decimate(sim.time, sim.rates)
        run.update(time=t, rates=y, fit=fit.to_dict(), duration=sim.duration, wall_time=sim.wall_time,
                   step=sim.step, stopped=getattr(sim, "stopped", ""), momentum_drift=getattr(sim, "momentum_drift", None))
        result.runs.append(run)
        label = f"multibody {sim.elements} el, h={sim.step:.3g} s, T={sim.duration:.4g} s"
        if "nutation" in quantities or at:
            sc = abs(ref_f) if ref_f else 1.0
            err = abs(f_mb - ref_f) / sc
            tol = tol_f / sc
            result.entries.append(Entry(quantity="nutation", component="frequency", method="multibody", label=label,
                                        value=f_mb, reference=ref_f, reference_source="exact model", error=err,
                                        tolerance=tol,
                                        tolerance_basis=f"3 x fit uncertainty {fit.frequency_uncertainty:.2g} rad/s "
                                                        f"+ time step {e_f - el_f:.2g} + elements {el_f:.2g} rad/s",
                                        verdict=_verdict(err, tol), unit="rad/s", at=at))
            if ref_g is not None:
                sg = max(math.hypot(ref_f, ref_g), 1e-300)
                err = abs(g_mb - ref_g) / sg
                tol = tol_g / sg
                result.entries.append(Entry(quantity="nutation", component="growth rate", method="multibody",
                                            label=label, value=g_mb, reference=ref_g, reference_source="exact model",
                                            error=err, tolerance=tol,
                                            tolerance_basis=(f"3 x fit uncertainty {fit.growth_rate_uncertainty:.2g} "
                                                             f"1/s + algorithmic damping {e_g:.2g} + elements "
                                                             f"{el_g:.2g} 1/s"),
                                            verdict=_verdict(err, tol), note=fit.message, unit="1/s", at=at))
        if "stable" in quantities or at:
            v = fit_stable
            verdict = "undecided" if v is None else ("pass" if bool(v) == ref_stable else "FAIL")
            result.entries.append(Entry(quantity="stable", component="", method="multibody", label=label, value=v,
                                        reference=ref_stable, reference_source="exact model", error=None,
                                        tolerance=None, tolerance_basis="record decides growth/decay at 3 sigma",
                                        verdict=verdict, note=fit.message, at=at))
    progress(1.0, "multibody done")


# ------------------------------------------------------------------------------- user methods
#: The band of the ``mobility`` check: s = W (MOBILITY_SHIFT + j x), |x| <= MOBILITY_SPAN.
MOBILITY_SHIFT = 0.2
MOBILITY_SPAN = 2.0
MOBILITY_POINTS = 81


def mobility_error(method, system, exact_method=None, points: int = MOBILITY_POINTS) -> float:
    """Largest relative error of a method's hub mobility against the exact ``inv(A(s))`` over the band.

    ``max_s ||G(s) - A(s)^-1||_2 / ||A(s)^-1||_2`` over ``s = W (0.2 + j x)``,
    ``x`` in [-2, 2] (``points`` samples): right of the lightly damped poles,
    both senses of rotation, up to twice the spin rate. ``G`` is the
    method's ``frequency_response`` (shape (h, h), h = 6, or 3 with fixed
    translation). Dimensionless.
    """
    from .methods import ImpedanceMethod

    exact_method = exact_method or ImpedanceMethod()
    W = system.spin_rate
    s = W * (MOBILITY_SHIFT + 1j * np.linspace(-MOBILITY_SPAN, MOBILITY_SPAN, points))
    Ge = exact_method.frequency_response(system, s)
    Gu = np.asarray(method.frequency_response(system, s))
    if Gu.shape != Ge.shape:
        raise ConfigError("frequency_response", f"{method.name}: shape {Gu.shape}, expected {Ge.shape}")
    err = np.linalg.norm(Gu - Ge, 2, axis=(-2, -1)) / np.linalg.norm(Ge, 2, axis=(-2, -1))
    return float(np.max(err))


def _check_component(method, quantity, comp, crit_cfg):
    where = f"{getattr(method, 'source', '') or method.name}: {quantity} {comp!r}"
    QUANTITY[quantity].check(comp, where, crit_cfg["path"] if crit_cfg else "spin_rate")


def _user_values(method, system, quantities, crit_cfg, auto):
    """The user's method's answers as ``{quantity: {component: Value}}`` (plus notes of failures)."""
    from .methods import AutoFunctionMethod, Value, typed_values

    vals, notes = {}, {}
    if isinstance(method, AutoFunctionMethod):
        try:
            delegate = method.delegate(system)
        except ConfigError:
            raise
        except Exception as err:  # the user's function failing is reported, not hidden
            return method, {}, {"*": f"error: {type(err).__name__}: {err}"}
        if delegate is not None:
            method = delegate
    answers = method.answers

    def attempt(quantity, fn):
        try:
            fn()
        except ConfigError:
            raise
        except Exception as err:  # the user's model failing is reported per quantity
            notes[quantity] = f"error: {type(err).__name__}: {err}"

    if "values" in answers:
        attempt("*", lambda: vals.update(method.values(system)))
    if "stability" in answers and ("margin" in quantities or "stable" in quantities):
        def st():
            for q, c in typed_values(method, method.stability(system)).items():
                vals.setdefault(q, {}).update(c)
        attempt("margin", st)
        if "margin" in notes:
            notes["stable"] = notes["margin"]
    if "nutation" in answers and "nutation" in quantities:
        attempt("nutation", lambda: vals.setdefault("nutation", {}).update(
            typed_values(method, method.nutation(system))["nutation"]))
    if "critical" in answers and crit_cfg is not None:
        def cr():
            lim = method.critical(system, crit_cfg["path"], crit_cfg["lo"], crit_cfg["hi"],
                                  points=crit_cfg.get("points", 41))
            vals["critical_all"] = [float(c) for c in lim.critical]
        attempt("critical", cr)
    if "decoupled" in answers and "decoupled" in quantities and system.rods:
        def dec():
            comps = _decoupled_components([{"rod": d.rod, "plane": d.plane, "frequencies": d.frequencies}
                                           for d in method.decoupled(system)], _distinct_rods(system))
            vals["decoupled"] = {k: Value(v) for k, v in comps.items()}
        attempt("decoupled", dec)
    if "frequency_response" in answers and ("mobility" in quantities or auto):
        attempt("mobility", lambda: vals.__setitem__(
            "mobility", {"max rel. error": Value(mobility_error(method, system))}))
    return method, vals, notes


def _user_entries(result, method, system, ex, exact, quantities, crit_cfg, requirement, auto):
    """Entries of one user method: each value against the exact model, under the method's policy."""
    name = method.name
    method, vals, notes = _user_values(method, system, quantities, crit_cfg, auto)
    label = method.label if method.name == name else f"{name} ({method.label})"
    if "*" in notes:
        result.entries.append(Entry(quantity="", component="", method=name, label=label, value=None, reference=None,
                                    reference_source="exact model", error=None, tolerance=None, tolerance_basis="",
                                    verdict="error", note=notes["*"]))
        return
    for q, msg in notes.items():
        result.entries.append(Entry(quantity=q, component="", method=name, label=label, value=None, reference=None,
                                    reference_source="exact model", error=None, tolerance=None, tolerance_basis="",
                                    verdict="error", note=msg, unit=unit_of(system, q)))
    # the case's critical values: a list (Limits) is matched value by value to the exact ones
    if "critical_all" in vals:
        from .methods import Value

        crit_all = vals.pop("critical_all")
        vals["critical"] = {comp: Value(min(crit_all, key=lambda c: abs(c - ref)) if crit_all else None)
                            for comp, ref in ex.get("critical", {}).items()}
    asked = set(quantities) | ({"mobility"} if auto else set())
    full_margin = None
    for quantity in ALL_QUANTITIES:
        comps = vals.get(quantity)
        if not comps or quantity not in asked:
            continue
        for comp, v in comps.items():
            _check_component(method, quantity, comp, crit_cfg)
            parts = _parts(ex, quantity, comp, crit_cfg)
            unit = unit_of(system, quantity, comp, parts.get("path"))
            if quantity == "mobility":
                err = float(v.value)
                result.entries.append(Entry(quantity=quantity, component=comp, method=name, label=label, value=err,
                                            reference=0.0,
                                            reference_source="exact inv(A(s)), s = W (0.2 + j x), |x| <= 2",
                                            error=err, tolerance=requirement, tolerance_basis="accuracy requirement",
                                            verdict="accurate" if err <= requirement else "INACCURATE", unit=unit,
                                            **parts))
                continue
            ref_comps = ex.get(quantity, {})
            if quantity == "margin" and comp not in ref_comps and "margin" in ex:
                if full_margin is None:
                    full_margin = exact.stab.components()
                ref_comps = full_margin
            if ex.get("errors", {}).get(quantity):
                result.entries.append(Entry(quantity=quantity, component=comp, method=name, label=label,
                                            value=v.value, reference=None, reference_source="exact model", error=None,
                                            tolerance=None, tolerance_basis="", verdict="error",
                                            note="the exact model failed: " + ex["errors"][quantity], unit=unit,
                                            **parts))
                continue
            ref = ref_comps.get(comp)
            if ref is None:
                known = ", ".join(repr(c) for c in ref_comps) or "none"
                result.entries.append(Entry(quantity=quantity, component=comp, method=name, label=label,
                                            value=v.value, reference=None, reference_source="exact model", error=None,
                                            tolerance=None, tolerance_basis="", verdict="n/a",
                                            note=f"the exact model has no such component here (it has {known})",
                                            unit=unit, **parts))
                continue
            if quantity == "stable":
                verdict = "n/a" if v.value is None else ("pass" if bool(v.value) == bool(ref) else "FAIL")
                note = v.note
                if verdict == "FAIL" and v.value and not ref:
                    note = "false stability: the model calls an unstable craft stable"
                result.entries.append(Entry(quantity=quantity, component=comp, method=name, label=label,
                                            value=v.value, reference=ref, reference_source="exact model", error=None,
                                            tolerance=None, tolerance_basis="verdict must equal the exact one",
                                            verdict=verdict, note=note, unit=unit, **parts))
                continue
            scale = _scale(quantity, comp, ref, ex, system)
            err = _rel(v.value, ref, scale)
            if v.uncertainty is not None:
                tol = MULTIBODY_SIGMAS * v.uncertainty / scale
                basis = f"{MULTIBODY_SIGMAS:g} x stated uncertainty {v.uncertainty:.2g} {unit}".rstrip()
                verdict = _verdict(err, tol)
            else:
                tol, basis = requirement, "accuracy requirement"
                verdict = "n/a" if err is None else ("accurate" if err <= tol else "INACCURATE")
            if v.value is None and quantity == "critical":
                verdict, v.note = "FAIL", "no stability boundary in the range (the exact model has one)"
            result.entries.append(Entry(quantity=quantity, component=comp, method=name, label=label, value=v.value,
                                        reference=ref, reference_source="exact model", error=err, tolerance=tol,
                                        tolerance_basis=basis, verdict=verdict, note=v.note, unit=unit, **parts))
