"""Pytest gates: assertion helpers that fail with the comparison table as the message.

Use them in your own test suite on your own configuration::

    from spinstab import load_system
    from spinstab.comparisons import assert_methods_agree

    def test_my_craft_nutation_exudyn_agrees():
        assert_methods_agree(load_system("craft.toml"), quantity="nutation",
                             methods=("impedance", "multibody"), rtol=3e-3)

Your own model (a function, a python-control state space, a time history or
a values file, see :mod:`.methods`) against the exact one::

    from spinstab.comparisons import assert_matches_exact
    assert_matches_exact("craft.toml", my_model, quantity="nutation", rtol=1e-3)

Each helper runs :func:`~.harness.compare` restricted to what it checks and
raises AssertionError whose message is the verification matrix of the
entries checked (value, reference, error, tolerance, verdict), so a failing
gate says what disagreed and by how much. With ``rtol`` the entries are also
held to that accuracy requirement (the table's "required" and "accuracy"
columns); each method's own check (its "tolerance" and "verdict") always
applies.
"""

from __future__ import annotations

from .cases import Case, load_case
from .harness import FAILING, compare

_NEEDS = {"critical": ("critical",), "stable": ("stable",), "margin": ("margin",), "nutation": ("nutation",),
          "decoupled": ("decoupled",), "mobility": ("mobility",)}


def _case(system):
    if isinstance(system, (str, bytes)) or hasattr(system, "__fspath__"):
        return load_case(system)
    return system


def _is_builtin(m):
    return isinstance(m, str) and m in ("impedance", "modal", "multibody")


def check_methods(system, quantity: str = "nutation", methods=("impedance", "modal"), rtol=None, *,
                  component=None, modes=(8,), bases=("cantilever",), at=None, **compare_kw):
    """Run the comparison and return ``(result, checked, failing)`` without asserting.

    Parameters
    ----------
    system : System, Case or path
    quantity : {"margin", "stable", "critical", "nutation", "decoupled", "mobility"}
    methods : sequence
        The methods whose entries are checked: built-in names ("impedance"
        checks it against the literature references of a case) and user
        models (a :class:`~.methods.Method`, a callable ``f(system)``, a
        python-control LTI, a values file or a time history).
    rtol : float, optional
        The accuracy requirement (relative error): an entry fails when its
        ``accuracy`` is "INACCURATE" (for "stable": the verdicts differ).
        Without it each method is held to its own tolerance only (its verdict).
    component : str, optional
        Restrict to one component (e.g. "frequency", "growth rate").
    modes, bases : modal settings.
    at : str, optional
        Restrict multibody entries to one run ("" nominal; e.g.
        "spin_rate=0.5"); default all runs.
    **compare_kw
        Passed to :func:`compare` (critical=, references=, multibody=, quick=).
    """
    from .methods import as_method

    system = _case(system)
    quantities = list(_NEEDS[quantity])
    methods = [m if _is_builtin(m) else as_method(m) for m in methods]
    names = [m if isinstance(m, str) else m.name for m in methods]
    result = compare(system, methods=methods, modes=modes, bases=bases, quantities=quantities, rtol=rtol,
                     **compare_kw)
    checked = [e for e in result.select(quantity, methods=names, component=component)
               if e.verdict not in ("reference",) and (at is None or e.at == at)]
    failing = []
    for e in checked:
        if e.verdict in FAILING:
            failing.append(e)
        elif rtol is not None and e.accuracy == "INACCURATE":
            failing.append(e)
    return result, checked, failing


def _held(rtol, checked):
    own = sorted({e.verdict for e in checked if e.verdict not in ("n/a", "undecided")})
    if rtol is not None:
        return (f" (held to rtol={rtol:g}: the 'accuracy' column; each method also to its own tolerance, "
                f"the 'verdict' column)")
    return f" (each method held to its own tolerance: the 'tolerance' and 'verdict' columns, {', '.join(own)})"


def _gate(result, checked, failing, quantity, names, rtol):
    if not [e for e in checked if e.verdict not in ("n/a", "undecided")]:
        raise AssertionError(f"nothing to compare for {quantity} with {', '.join(names)}\n"
                             + result.table(result.select(quantity)))
    if failing:
        raise AssertionError(f"{len(failing)} of {len(checked)} {quantity} entries disagree{_held(rtol, checked)}:\n"
                             + result.table(failing) + "\n\nall entries checked:\n" + result.table(checked))
    return result


def assert_methods_agree(system, quantity: str = "nutation", methods=("impedance", "modal"), rtol=None, **kw):
    """Assert that the methods agree on ``quantity`` (see :func:`check_methods`).

    Raises
    ------
    AssertionError
        If an entry fails, a method raised, or nothing could be checked; the
        message is the comparison table of the entries checked, with the
        tolerance, verdict, requirement and accuracy actually applied.

    Returns
    -------
    ComparisonResult
    """
    result, checked, failing = check_methods(system, quantity, methods, rtol, **kw)
    names = [m if isinstance(m, str) else getattr(m, "name", str(m)) for m in methods]
    return _gate(result, checked, failing, quantity, names, rtol)


def assert_matches_exact(system, model, quantity=None, rtol=1e-3, *, component=None, name=None, **compare_kw):
    """Assert that a user's model matches the exact model to ``rtol``.

    Parameters
    ----------
    system : System, Case or path
    model : Method, callable, python-control LTI or path
        The model (see :func:`~.methods.as_method`): ``f(system)`` returning
        typed results or ``{quantity: {component: value}}``, a state space with
        the hub channels, a values file (.toml/.json) or a time history
        (.csv/.npz).
    quantity : str or sequence of str, optional
        What to check (default: everything the model answers among
        "margin", "stable", "critical", "nutation", "decoupled", "mobility").
    rtol : float
        Accuracy requirement (relative error, see :mod:`.harness`).
    component : str, optional
    name : str, optional
        The model's name in the table.
    **compare_kw
        Passed to :func:`compare`.

    Raises
    ------
    AssertionError
        An entry of the model is INACCURATE or fails its own check (e.g. a
        fitted record outside 3 uncertainties), or nothing was checked; the
        message is the table of the model's entries.

    Returns
    -------
    ComparisonResult
    """
    from .methods import as_method

    system = _case(system)
    method = as_method(model, name=name)
    if quantity is None:
        quantities = None
    else:
        quantities = [quantity] if isinstance(quantity, str) else list(quantity)
    result = compare(system, methods=("impedance",), against=[method], quantities=quantities, rtol=rtol,
                     **compare_kw)
    checked = [e for e in result.entries if e.method == method.name and (component is None or e.component == component)]
    failing = [e for e in checked if e.verdict in FAILING or e.accuracy == "INACCURATE"]
    what = quantity if isinstance(quantity, str) else ", ".join(quantities or ["all"])
    return _gate(result, checked, failing, what, [method.name], rtol)


def assert_literature(case, quantity=None, **kw):
    """Assert that the exact model matches every literature/closed-form reference of a case.

    Parameters
    ----------
    case : Case or path
    quantity : str, optional
        Check only the references of this quantity.
    """
    from .literature import reference

    case = _case(case)
    if not isinstance(case, Case) or not case.settings["reference"]:
        raise AssertionError("the case names no literature reference ([[compare.reference]])")
    tables = [t for t in case.settings["reference"]
              if quantity is None or reference(case.system, t).quantity == quantity]
    if not tables:
        raise AssertionError(f"the case names no literature reference for {quantity!r}")
    quantities = sorted({reference(case.system, t).quantity for t in tables})
    result = compare(case, methods=("impedance",), quantities=quantities, references=tables, **kw)
    checked = [e for e in result.entries if e.method == "impedance" and e.tolerance is not None]
    failing = [e for e in result.entries if e.method == "impedance" and e.verdict in ("FAIL", "error")]
    if not checked:
        raise AssertionError("no literature entry was checked\n" + result.table())
    if failing:
        raise AssertionError("the exact model disagrees with the literature:\n" + result.table(failing)
                             + "\n\n" + result.table(checked))
    return result
