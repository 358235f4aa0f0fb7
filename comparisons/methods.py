"""One protocol for every model compared: the three built-in ones and any model a user brings.

Modelled on python-control's LTI family (one interface, many
representations): a :class:`Method` has a ``name``, a ``label`` with its
settings, and answers some of the questions the harness asks, each optional:

==========================  ===================================================================
``stability(system)``       :class:`~spinstab.results.Stability` (verdict, margin, K)
``nutation(system)``        :class:`~spinstab.results.Nutation` (signed body-frame frequency,
                            growth rate, root, uncertainties)
``critical(system, p, a, b)`` :class:`~spinstab.results.Limits` of parameter path ``p`` in [a, b]
``decoupled(system)``       list of :class:`~spinstab.results.DecoupledFrequencies`
``frequency_response(system, s)``  the hub mobility ``inv(A(s))``, shape ``s.shape + (h, h)``
``values(system)``          given numbers: ``{quantity: {component: Value}}`` (values files)
==========================  ===================================================================

A method that cannot answer a question leaves it out (``answers`` lists the
ones it can). :func:`~.harness.compare` loops methods x quantities and holds
each method to its own tolerance policy (``policy``):

``"reference"``   the exact model (held only to the literature);
``"convergence"`` the modal model: 3 |q_N - q_2N|, verdict "converged";
``"uncertainty"`` a record (exudyn, a user's time history) or values with
                  a stated uncertainty: 3 standard uncertainties;
``"requirement"`` everything else a user brings: the accuracy requirement.

Every entry also gets an accuracy verdict against the requirement (``rtol``,
a case's ``required_accuracy``, default 1e-3): "accurate" or "INACCURATE".

Ways in for a user's model
--------------------------
:meth:`Method.from_function`
    ``f(system)`` returning typed results or a plain dict
    ``{"nutation": {"frequency": 0.83, "growth rate": -1e-3}, "margin": {"min eig": 96.8}}``.
:meth:`Method.from_state_space`
    a python-control LTI (or ``f(system)`` returning one) with the modal
    model's hub inputs ``M1, M2, M3[, K1, K2, K3]`` (N m, N) and outputs
    ``Omega1, Omega2, Omega3[, c1, c2, c3]`` (rad/s, m/s); its poles,
    nutation, margin and frequency response (quantity ``mobility``) are derived.
:meth:`Method.from_time_history`
    body rates of the user's own simulator: CSV with header
    ``t,Omega1,Omega2[,Omega3]`` or NPZ with arrays of those names (s, rad/s,
    body frame), fitted by :func:`spinstab.multibody.fit_nutation` and held
    to the fit's uncertainty.
:meth:`Method.from_values`
    a TOML or JSON values file: ``name = "my FE model"`` and ``[[values]]``
    tables (JSON: a ``"values"`` list) of ``quantity``, ``component``,
    ``value`` and optionally ``uncertainty``.
:func:`load_method` reads any of the files (or ``package.module:function``).
"""

from __future__ import annotations

import csv
import importlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, NumericalError
from ..results import DecoupledFrequencies, Limits, Nutation, Stability

#: The questions a method may answer (harness quantities they serve).
QUESTIONS = ("stability", "nutation", "critical", "decoupled", "frequency_response", "values")
#: Quantities a user may give in a values file or a returned dict.
VALUE_QUANTITIES = ("margin", "stable", "critical", "nutation", "decoupled", "mobility")
#: The hub channels of a state space (the modal model's names).
HUB_INPUTS = ("M1", "M2", "M3", "K1", "K2", "K3")
HUB_OUTPUTS = ("Omega1", "Omega2", "Omega3", "c1", "c2", "c3")


@dataclass
class Value:
    """A number a method gives directly, with its optional standard uncertainty (SI units)."""

    value: object
    uncertainty: float | None = None
    note: str = ""


class Method:
    """A model that answers the harness's questions (see the module docstring).

    Attributes
    ----------
    name : str
        Shown in the "method" column and JSON key of every entry.
    label : str
        Name with settings (e.g. "modal N=4 cantilever").
    policy : str
        "reference", "convergence", "uncertainty" or "requirement".
    builtin : bool
    """

    name = "method"
    policy = "requirement"
    builtin = False

    def __init__(self, name=None, label=None):
        if name is not None:
            self.name = str(name)
        self._label = label

    @property
    def label(self) -> str:
        return self._label or self.name

    @property
    def answers(self) -> tuple:
        """The questions this method answers (names of :data:`QUESTIONS` it implements)."""
        return tuple(q for q in QUESTIONS if getattr(type(self), q, None) is not getattr(Method, q, None))

    def __repr__(self):
        return f"<{type(self).__name__} {self.label!r}>"

    # the questions (each optional) -------------------------------------------------------
    def stability(self, system) -> Stability:  # pragma: no cover - protocol stub
        raise NotImplementedError

    def nutation(self, system) -> Nutation:  # pragma: no cover
        raise NotImplementedError

    def critical(self, system, path, lo, hi, points=41) -> Limits:  # pragma: no cover
        raise NotImplementedError

    def decoupled(self, system) -> list:  # pragma: no cover
        raise NotImplementedError

    def frequency_response(self, system, s) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def values(self, system) -> dict:  # pragma: no cover
        raise NotImplementedError

    # the four ways in ----------------------------------------------------------------------
    @staticmethod
    def from_function(name, function, label=None) -> "FunctionMethod":
        """A method from ``function(system)`` returning typed results or a dict (module docstring)."""
        return FunctionMethod(name, function, label)

    @staticmethod
    def from_state_space(name, lti, label=None) -> "StateSpaceMethod":
        """A method from a python-control LTI with the hub channels, or ``f(system)`` returning one."""
        return StateSpaceMethod(name, lti, label)

    @staticmethod
    def from_time_history(source, name=None, skip=0.0) -> "TimeHistoryMethod":
        """A method from a body-rate record: a CSV/NPZ path or ``(time, rates)``."""
        return TimeHistoryMethod(source, name=name, skip=skip)

    @staticmethod
    def from_values(source, name=None) -> "ValuesMethod":
        """A method from a TOML/JSON values file, or its parsed dict."""
        return ValuesMethod(source, name=name)


# ================================================================================ built-ins
class ImpedanceMethod(Method):
    """Kulla's exact model (:mod:`spinstab.impedance`), the reference."""

    name = "impedance"
    policy = "reference"
    builtin = True

    def __init__(self):
        super().__init__()
        self._cache = {}

    def _get(self, system, key, fn):
        k = (id(system), key)
        if k not in self._cache:
            self._cache[k] = (system, fn())
        return self._cache[k][1]

    def native_stability(self, system):
        from .. import impedance

        return self._get(system, "stab", lambda: impedance.stability(system))

    def native_nutation(self, system):
        from .. import impedance

        return self._get(system, "nut", lambda: impedance.natural_frequencies(system).nutation)

    def stability(self, system) -> Stability:
        return Stability.of(self.native_stability(system))

    def nutation(self, system) -> Nutation:
        return Nutation.of(self.native_nutation(system))

    def critical(self, system, path, lo, hi, points=41) -> Limits:
        from ..impedance import critical_values

        res = critical_values(system, path, lo, hi, points=points)
        return Limits(path, [float(c) for c in res.critical], res.stable_intervals)

    def decoupled(self, system) -> list:
        from .. import impedance

        dec = self._get(system, "dec", lambda: impedance.decoupled_frequencies(system))
        return [DecoupledFrequencies.of(d) for d in dec]

    def frequency_response(self, system, s) -> np.ndarray:
        from ..impedance import impedance_matrix

        A = impedance_matrix(system, s)
        h = 3 if system.translation == "fixed" else 6
        return np.linalg.inv(A[..., :h, :h])


class ModalMethod(Method):
    """The N-mode truncated model (:mod:`spinstab.modal`) in one basis."""

    name = "modal"
    policy = "convergence"
    builtin = True

    def __init__(self, modes=4, basis="cantilever"):
        super().__init__()
        self.modes, self.basis = int(modes), str(basis)
        self._models = {}

    @property
    def label(self) -> str:
        return f"modal N={self.modes} {self.basis}"

    def model(self, system):
        from ..modal import ModalModel

        k = id(system)
        if k not in self._models:
            self._models[k] = (system, ModalModel(system, self.modes, self.basis))
        return self._models[k][1]

    def stability(self, system) -> Stability:
        return Stability.of(self.model(system).stability())

    def native_nutation(self, system):
        return self.model(system).nutation(compare_plain=False)

    def nutation(self, system) -> Nutation:
        return Nutation.of(self.native_nutation(system))

    def critical(self, system, path, lo, hi, points=41) -> Limits:
        from ..modal import critical_values

        res = critical_values(system, path, lo, hi, self.modes, self.basis, samples=points)
        return Limits(path, list(res.critical), getattr(res, "stable_intervals", None))

    def decoupled(self, system) -> list:
        return [DecoupledFrequencies.of(d) for d in self.model(system).decoupled(3)]

    def frequency_response(self, system, s) -> np.ndarray:
        return self.model(system).mobility(s)

    def state_space(self, system):
        """The python-control StateSpace (hub channels, see :meth:`Method.from_state_space`)."""
        return self.model(system).state_space()


class MultibodyMethod(Method):
    """The exudyn witness (:mod:`spinstab.multibody`): a simulated record, fitted."""

    name = "multibody"
    policy = "uncertainty"
    builtin = True

    def __init__(self, elements=8, step=None, duration=None, perturbation=0.01):
        super().__init__()
        self.elements, self.step, self.duration, self.perturbation = int(elements), step, duration, perturbation
        self.last = None
        self._runs = {}

    @property
    def label(self) -> str:
        return f"multibody {self.elements} el"

    def simulate(self, system, progress=None):
        """One exudyn run (:func:`spinstab.multibody.simulate`) with this method's settings; kept in ``last``."""
        from .. import multibody as mb

        self.last = mb.simulate(system, duration=self.duration, elements=self.elements, step=self.step,
                                perturbation=self.perturbation, progress=progress)
        return self.last

    def run(self, system):
        """The run of ``system`` (simulated once per system)."""
        k = id(system)
        if k not in self._runs:
            self._runs[k] = (system, self.simulate(system))
        return self._runs[k][1]

    def nutation(self, system) -> Nutation:
        return Nutation.of(self.run(system).nutation)

    def stability(self, system) -> Stability:
        """The record's verdict (None when its growth rate is not significant); no margin."""
        return Stability(stable=self.run(system).stable)


BUILTIN = {"impedance": ImpedanceMethod, "modal": ModalMethod, "multibody": MultibodyMethod}


# ================================================================================ user methods
def _row_key(where, key):
    """``values[k].key`` (the key of a values-file row)."""
    return where if key == "values" else f"{where}.{key}"


def _where(method):
    return getattr(method, "source", "") or method.name


def _component_dict(method, quantity, comps) -> dict:
    if not isinstance(comps, dict):
        if quantity == "stable" and isinstance(comps, (bool, np.bool_)):
            return {"": Value(bool(comps))}
        raise ConfigError(f"{quantity}", f"{_where(method)}: the components of {quantity!r} must be a "
                          f"table of component -> value, got {type(comps).__name__}")
    out = {}
    for comp, v in comps.items():
        if isinstance(v, Value):
            out[str(comp)] = v
        elif isinstance(v, dict):
            out[str(comp)] = _value_of(method, quantity, comp, v.get("value"), v.get("uncertainty"))
        else:
            out[str(comp)] = _value_of(method, quantity, comp, v, None)
    return out


def _value_of(method, quantity, comp, v, u, where=None) -> Value:
    where = f"{_where(method)}: {quantity} {comp!r}: " if where is None else where
    if quantity == "stable":
        if not isinstance(v, (bool, np.bool_)):
            raise ConfigError("value", f"{where}a stability verdict must be true or false, got {v!r}")
        return Value(bool(v))
    if v is None:
        return Value(None)
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ConfigError("value", f"{where}must be a number (SI units), got {v!r}")
    if not math.isfinite(float(v)):
        raise ConfigError("value", f"{where}must be finite, got {v!r}")
    if u is not None:
        if isinstance(u, bool) or not isinstance(u, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(u)) or float(u) < 0:
            raise ConfigError("uncertainty", f"{where}must be a finite number >= 0, got {u!r}")
        u = float(u)
    return Value(float(v), u)


def typed_values(method, answer) -> dict:
    """``{quantity: {component: Value}}`` from typed results, a dict, or a list of typed results."""
    out = {}
    items = answer if isinstance(answer, (list, tuple)) else [answer]
    for a in items:
        if isinstance(a, Nutation):
            comps = {k: Value(v) for k, v in a.components().items()}
            if a.frequency_uncertainty is not None:
                comps["frequency"].uncertainty = float(a.frequency_uncertainty)
            if a.growth_rate_uncertainty is not None:
                comps["growth rate"].uncertainty = float(a.growth_rate_uncertainty)
            out["nutation"] = comps
        elif isinstance(a, Stability):
            if a.margin is not None:
                out["margin"] = {k: Value(v) for k, v in a.components().items()}
            if a.stable is not None:
                out["stable"] = {"": Value(bool(a.stable))}
        elif isinstance(a, Limits):
            from .quantities import critical_component

            out["critical"] = {critical_component(a.path, k + 1): Value(float(c)) for k, c in enumerate(a.critical)}
        elif isinstance(a, dict):
            for q, comps in a.items():
                if q not in VALUE_QUANTITIES:
                    raise ConfigError("quantity", f"{_where(method)}: unknown quantity {q!r}; known: "
                                      f"{', '.join(VALUE_QUANTITIES)}")
                out.setdefault(q, {}).update(_component_dict(method, q, comps))
        else:
            raise ConfigError("result", f"{_where(method)}: returned {type(a).__name__}; expected a dict of "
                              "quantity -> {component: value} or spinstab.results Stability/Nutation/Limits")
    return out


class FunctionMethod(Method):
    """A user's Python callable ``f(system)`` (see :meth:`Method.from_function`)."""

    def __init__(self, name, function, label=None):
        if not callable(function):
            raise ConfigError("function", f"{name}: must be callable f(system), got {type(function).__name__}")
        super().__init__(name, label)
        self.function = function
        self.source = getattr(function, "__module__", "") + ":" + getattr(function, "__qualname__", "")

    def values(self, system) -> dict:
        return typed_values(self, self.function(system))


class ValuesMethod(Method):
    """Numbers from another tool or report: a TOML or JSON values file (:meth:`Method.from_values`).

    Schema::

        name = "my FE model"              # optional (else --name, else the file's stem)
        [[values]]
        quantity = "nutation"             # margin, stable, critical, nutation, decoupled, mobility
        component = "frequency"           # as in the tables: "min eig", "growth rate", "spin_rate #1", ...
        value = 0.8279                    # SI units of the quantity (stable: true / false)
        uncertainty = 1e-5                # optional standard uncertainty, same units

    With an uncertainty the value is held to 3 uncertainties (verdict
    "pass"/"FAIL"), without one to the accuracy requirement.
    """

    KEYS = ("quantity", "component", "value", "uncertainty", "note")

    def __init__(self, source, name=None):
        if isinstance(source, dict):
            data, self.source = source, "values"
        else:
            path = Path(source)
            self.source = str(path)
            if not path.is_file():
                raise ConfigError("--against", f"no such file", source=str(path))
            try:
                if path.suffix.lower() == ".json":
                    data = json.loads(path.read_text(encoding="utf-8"))
                else:
                    from ..config import read_toml

                    data = read_toml(path)
            except ConfigError:
                raise
            except (ValueError, OSError) as err:
                raise ConfigError("values", f"not a readable values file: {err}", source=str(path)) from err
        if not isinstance(data, dict):
            raise ConfigError("values", "must be a table with 'values'", source=str(self.source))
        unknown = set(data) - {"name", "label", "values"}
        if unknown:
            raise ConfigError(sorted(unknown)[0], "unknown key; known: name, label, values", source=self.source)
        file_name = data.get("name")
        if file_name is not None and not isinstance(file_name, str):
            raise ConfigError("name", "must be a string", source=str(self.source))
        default = Path(self.source).stem if self.source != "values" else "values"
        super().__init__(file_name or name or default, data.get("label"))
        rows = data.get("values")
        if not isinstance(rows, list) or not rows:
            raise ConfigError("values", "needs a non-empty list of values ([[values]] tables in TOML, a "
                              "\"values\" list in JSON)", source=self.source)
        self._values = {}
        for k, row in enumerate(rows):
            where = f"values[{k}]"
            if not isinstance(row, dict):
                raise ConfigError(_row_key(where, "values"), "must be a table", source=self.source)
            bad = set(row) - set(self.KEYS)
            if bad:
                raise ConfigError(_row_key(where, sorted(bad)[0]), f"unknown key; known: {', '.join(self.KEYS)}", source=self.source)
            for key in ("quantity", "value"):
                if key not in row:
                    raise ConfigError(_row_key(where, key), "missing", source=self.source)
            q = row["quantity"]
            if q not in VALUE_QUANTITIES:
                raise ConfigError(_row_key(where, "quantity"), f"unknown quantity {q!r}; known: {', '.join(VALUE_QUANTITIES)}", source=self.source)
            comp = row.get("component", "")
            if not isinstance(comp, str):
                raise ConfigError(_row_key(where, "component"), "must be a string", source=self.source)
            try:
                v = _value_of(self, q, comp, row["value"], row.get("uncertainty"), where="")
            except ConfigError as err:
                raise ConfigError(_row_key(where, err.key), err.reason, source=self.source) from None
            v.note = str(row.get("note", ""))
            if comp in self._values.get(q, {}):
                raise ConfigError(_row_key(where, "component"), f"{q} {comp!r} given twice", source=self.source)
            self._values.setdefault(q, {})[comp] = v

    def values(self, system) -> dict:
        return {q: dict(c) for q, c in self._values.items()}


class TimeHistoryMethod(Method):
    """A body-rate record of the user's own simulator, fitted like the exudyn runs.

    CSV: a header row ``t,Omega1,Omega2[,Omega3]`` then one row per sample;
    NPZ: arrays ``t``, ``Omega1``, ``Omega2`` [, ``Omega3``]. Times in s
    (uniform), body-frame rates in rad/s; the nutation is prograde when
    (Omega1, Omega2) turns in the sense of the spin (+3). Fitted with
    :func:`spinstab.multibody.fit_nutation`; the frequency and growth rate are
    held to 3 of the fit's combined standard uncertainties, the stability
    verdict (when the record decides it) must equal the exact one.
    """

    policy = "uncertainty"
    COLUMNS = ("t", "Omega1", "Omega2", "Omega3")

    def __init__(self, source, name=None, skip=0.0):
        self.skip = float(skip)
        if isinstance(source, (tuple, list)) and len(source) == 2:
            self.source = "time history"
            t, rates = source
            super().__init__(name or "time history")
        else:
            path = Path(source)
            self.source = str(path)
            super().__init__(name or path.stem)
            t, rates = self._read(path)
        self.time, self.rates = np.asarray(t, dtype=float), np.asarray(rates, dtype=float)
        self._fit = None

    def _read(self, path):
        if not path.is_file():
            raise ConfigError("--against", f"no such file", source=str(path))
        if path.suffix.lower() == ".npz":
            try:
                with np.load(path, allow_pickle=False) as data:
                    cols = {k: np.asarray(data[k], dtype=float) for k in data.files}
            except (ValueError, OSError) as err:
                raise ConfigError("time history", f"not a readable NPZ file: {err}", source=str(path)) from err
        else:
            try:
                with open(path, newline="", encoding="utf-8") as fh:
                    rows = list(csv.reader(fh))
            except (OSError, UnicodeDecodeError) as err:
                raise ConfigError("time history", f"not a readable CSV file: {err}", source=str(path)) from err
            if not rows:
                raise ConfigError("header", f"empty file; expected a header row t,Omega1,Omega2[,Omega3]", source=str(path))
            header = [h.strip() for h in rows[0]]
            try:
                body = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float)
            except ValueError as err:
                raise ConfigError("rows", f"non-numeric sample ({err})", source=str(path)) from None
            if body.ndim != 2 or body.shape[1] != len(header):
                raise ConfigError("rows", f"every row needs {len(header)} numbers (as the header)", source=str(path))
            cols = {h: body[:, k] for k, h in enumerate(header)}
        for need in self.COLUMNS[:3]:
            if need not in cols:
                raise ConfigError(need, "missing column; expected t,Omega1,Omega2[,Omega3] "
                                  f"(s, rad/s body frame), got {', '.join(cols)}", source=str(path))
        extra = set(cols) - set(self.COLUMNS)
        if extra:
            raise ConfigError(sorted(extra)[0], "unknown column; expected t,Omega1,Omega2[,Omega3]", source=str(path))
        t = cols["t"]
        rates = np.column_stack([cols[c] for c in self.COLUMNS[1:] if c in cols])
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(rates))):
            raise ConfigError("rows", f"NaN or infinite samples", source=str(path))
        return t, rates

    def fit(self):
        """The :class:`~spinstab.multibody.NutationFit` of the record (computed once)."""
        if self._fit is None:
            from ..multibody import fit_nutation

            try:
                self._fit = fit_nutation(self.time, self.rates, skip=self.skip)
            except ValueError as err:
                raise ConfigError("time history", f"{err}", source=str(self.source)) from None
        return self._fit

    @property
    def label(self) -> str:
        T = float(self.time[-1] - self.time[0]) if len(self.time) else 0.0
        return self._label or f"{self.name} (record T={T:.4g} s)"

    def nutation(self, system) -> Nutation:
        return Nutation.of(self.fit())

    def stability(self, system) -> Stability:
        return Stability(stable=self.fit().stable)


class StateSpaceMethod(Method):
    """A python-control LTI with the hub channels (:meth:`Method.from_state_space`).

    Derived: the poles (eigenvalues of the state matrix); the nutation, chosen
    among the poles (Im s >= 0, |s| > 1e-6 W) by the exact model's rule
    (:func:`spinstab.nutation.identify`, impedance/DERIVATION.md, "The
    nutation mode on both sides of the limit") with each pole's residue in
    the transverse block (M1, M2) -> (Omega1, Omega2), relative to the
    largest, as its hub share: beyond the state space's own limit the
    growing hub mode, below it the strongest non-growing one (the largest
    residue alone had taken SciSpin-1's decaying 1.17 rad/s rod mode at
    2 rad/s; past Model 2's limit the models still disagree on the
    labelling); its
    direction from the pole's (Omega1, Omega2) eigenvector: prograde when
    they turn in the sense of the spin; the margin matrix ``K = P A(0)_12 / W`` from the frequency
    response (``A = inv(G)``, extrapolated to s = 0 from s = +-1e-5 W on the
    real axis, translation condensed as in the models); the verdict (K
    positive definite, no real pole in the right half plane); and the
    mobility ``G(s)``.
    """

    def __init__(self, name, lti, label=None):
        super().__init__(name, label)
        self.lti = lti
        self.source = name
        self._cache = {}

    def state_space(self, system):
        k = id(system)
        if k in self._cache:
            return self._cache[k][1]
        import control

        lti = self.lti
        if callable(lti) and not isinstance(lti, control.LTI):
            lti = lti(system)
        if not isinstance(lti, control.LTI):
            raise ConfigError("state space", f"{self.name}: expected a python-control LTI (or f(system) returning "
                              f"one), got {type(lti).__name__}")
        ss = control.ss(lti)
        h = 3 if system.translation == "fixed" else 6
        ins, outs = list(ss.input_labels), list(ss.output_labels)
        want_in, want_out = list(HUB_INPUTS[:h]), list(HUB_OUTPUTS[:h])
        if sorted(ins) != sorted(want_in) or sorted(outs) != sorted(want_out):
            raise ConfigError("state space", f"{self.name}: inputs must be {', '.join(want_in)} and outputs "
                              f"{', '.join(want_out)} (translation {system.translation}); got inputs "
                              f"{', '.join(ins)}, outputs {', '.join(outs)}")
        # reorder to the hub order
        iperm, operm = [ins.index(n) for n in want_in], [outs.index(n) for n in want_out]
        A, B, C, D = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
        ss = (A, B[:, iperm], C[operm, :], D[np.ix_(operm, iperm)])
        self._cache[k] = (system, ss)
        return ss

    def frequency_response(self, system, s) -> np.ndarray:
        A, B, C, D = self.state_space(system)
        s_arr = np.asarray(s, dtype=complex)
        n = A.shape[0]
        out = np.empty(s_arr.shape + (D.shape[0], D.shape[1]), dtype=complex)
        for idx in np.ndindex(s_arr.shape):
            try:
                out[idx] = C @ np.linalg.solve(s_arr[idx] * np.eye(n) - A, B) + D
            except np.linalg.LinAlgError as err:
                raise NumericalError(f"{self.name}: s = {complex(s_arr[idx])} is a pole of the state space") from err
        return out

    def poles(self, system) -> np.ndarray:
        """All poles, rad/s (body frame)."""
        A = self.state_space(system)[0]
        return np.linalg.eigvals(A)

    def margin_matrix(self, system) -> np.ndarray:
        W = system.spin_rate
        d = 1e-5 * W
        Ap, Am = (np.linalg.inv(self.frequency_response(system, x)).real for x in (d, -d))
        A0 = 0.5 * (Ap + Am)
        sel = [0, 1] if system.translation == "fixed" else [0, 1, 3, 4]
        A0 = A0[np.ix_(sel, sel)]
        if len(sel) == 4:
            A0 = A0[:2, :2] - A0[:2, 2:] @ np.linalg.solve(A0[2:, 2:], A0[2:, :2])
        K = np.array([[0.0, -1.0], [1.0, 0.0]]) @ A0 / W
        return 0.5 * (K + K.T)

    def stability(self, system) -> Stability:
        K = self.margin_matrix(system)
        lam = float(np.linalg.eigvalsh(K)[0])
        p = self.poles(system)
        scale = max(float(np.max(np.abs(p))), system.spin_rate) if p.size else system.spin_rate
        real_unstable = [x for x in p if abs(x.imag) <= 1e-9 * scale and x.real > 1e-9 * scale]
        return Stability(stable=bool(lam > 0 and not real_unstable), margin=lam, margin_matrix=K)

    def nutation(self, system) -> Nutation:
        from ..nutation import identify

        A, B, C, _ = self.state_space(system)
        w, V = np.linalg.eig(A)
        try:
            L = np.linalg.inv(V)
        except np.linalg.LinAlgError as err:
            raise NumericalError(f"{self.name}: the state matrix is defective (no eigenvector basis)") from err
        W = system.spin_rate
        ks = [k for k in range(len(w)) if w[k].imag >= 0 and abs(w[k]) > 1e-6 * W]
        if not ks:
            raise NumericalError(f"{self.name}: no pole away from s = 0 (no nutation)")
        # the hub share of each pole: its residue in the transverse block (M1, M2) -> (Omega1, Omega2),
        # relative to the largest; the root is then chosen by the exact model's rule (spinstab.nutation):
        # beyond the model's own limit the growing hub mode, below it the strongest non-growing one
        r = np.array([np.linalg.norm(np.outer(C[:2] @ V[:, k], L[k] @ B[:, :2]), 2) for k in ks])
        grows = np.array([w[k].real > 1e-10 * abs(w[k]) for k in ks])
        ident = identify(w[ks], r / r.max(), grows, not self.stability(system).stable)
        k_best = ks[ident.index]
        cands = [complex(w[ks[j]]) for j in ident.candidates] if ident.ambiguous else []
        s = complex(w[k_best])
        if abs(s.imag) <= 1e-12 * abs(s):
            return Nutation(0.0, float(s.real), s=complex(s.real, 0.0), ambiguous=ident.ambiguous, candidates=cands)
        a, b = C[:2] @ V[:, k_best]
        sign = 1.0 if abs(a + 1j * b) >= abs(a - 1j * b) else -1.0
        return Nutation(sign * abs(s.imag), float(s.real), s=complex(s.real, abs(s.imag)),
                        ambiguous=ident.ambiguous, candidates=cands)


# ================================================================================ loading
def load_method(spec, name=None) -> Method:
    """A user's method from a command-line spec.

    Parameters
    ----------
    spec : str, path or Method
        ``.csv``/``.npz``: a time history; ``.toml``/``.json``: a values file;
        ``package.module:function``: a callable ``f(system)`` (returning typed
        results, a dict, or a python-control LTI with the hub channels).
    name : str, optional
        The method's name when the file gives none (default: the file's stem
        or the function's name).

    Raises
    ------
    ConfigError
        Unknown kind, missing file, bad contents (key and reason).
    """
    if isinstance(spec, Method):
        return spec
    text = str(spec)
    suffix = Path(text).suffix.lower()
    if suffix in (".csv", ".npz"):
        return TimeHistoryMethod(text, name=name)
    if suffix in (".toml", ".json"):
        return ValuesMethod(text, name=name)
    if ":" in text and not Path(text).exists():
        mod, _, attr = text.partition(":")
        try:
            module = importlib.import_module(mod)
        except ImportError as err:
            raise ConfigError("--against", f"cannot import module {mod!r}: {err}", source=str(text)) from None
        obj = module
        for part in attr.split("."):
            if not hasattr(obj, part):
                raise ConfigError("--against", f"module {mod!r} has no attribute {attr!r}", source=str(text))
            obj = getattr(obj, part)
        if isinstance(obj, Method):
            if name:
                obj.name = name
            return obj
        try:
            import control

            if isinstance(obj, control.LTI):
                return StateSpaceMethod(name or attr, obj)
        except ImportError:  # pragma: no cover
            pass
        if not callable(obj):
            raise ConfigError("--against", f"not callable", source=str(text))
        return AutoFunctionMethod(name or attr, obj)
    raise ConfigError("--against", f"{text}: unknown kind of model; give a .csv/.npz time history, a "
                      ".toml/.json values file or package.module:function")


class AutoFunctionMethod(FunctionMethod):
    """A callable whose return decides its kind: an LTI becomes a state space, else values.

    The function is called once per system.
    """

    def __init__(self, name, function, label=None):
        super().__init__(name, function, label)
        self._out = {}

    def _call(self, system):
        k = id(system)
        if k not in self._out:
            self._out[k] = (system, self.function(system))
        return self._out[k][1]

    def _is_lti(self, out):
        try:
            import control
        except ImportError:  # pragma: no cover
            return False
        return isinstance(out, control.LTI)

    def values(self, system) -> dict:
        out = self._call(system)
        return {} if self._is_lti(out) else typed_values(self, out)

    def delegate(self, system):
        """The state-space method when the function returns an LTI, else None."""
        out = self._call(system)
        return StateSpaceMethod(self.name, out, self._label) if self._is_lti(out) else None


def as_method(m, name=None) -> Method:
    """A :class:`Method` from a built-in name, a Method, a file spec, an LTI or a callable."""
    if isinstance(m, Method):
        return m
    if isinstance(m, str) and m in BUILTIN:
        return BUILTIN[m]()
    try:
        import control

        if isinstance(m, control.LTI):
            return StateSpaceMethod(name or "state space", m)
    except ImportError:  # pragma: no cover
        pass
    if callable(m):
        return AutoFunctionMethod(name or getattr(m, "__name__", "function"), m)
    if isinstance(m, (str, Path)):
        return load_method(m, name=name)
    raise ConfigError("methods", f"unknown method {m!r}: give a built-in name ({', '.join(BUILTIN)}), a Method, "
                      "a callable, a python-control LTI or a file")
