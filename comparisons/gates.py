"""Pytest gates: assertion helpers that fail with the comparison table as the message.

Use them in your own test suite on your own configuration::

    from spinstab import load_system
    from spinstab.comparisons import assert_methods_agree

    def test_my_craft_nutation_exudyn_agrees():
        assert_methods_agree(load_system("craft.toml"), quantity="nutation",
                             methods=("impedance", "multibody"), rtol=3e-3)

Each helper runs :func:`~.harness.compare` restricted to what it checks and
raises AssertionError whose message is the verification matrix of the
entries checked (value, reference, error, tolerance, verdict), so a failing
gate says what disagreed and by how much. With ``rtol`` the entries are held
to that relative tolerance instead of each method's own.
"""

from __future__ import annotations

from .cases import Case, load_case
from .harness import compare

_NEEDS = {"critical": ("critical",), "stable": ("stable",), "margin": ("margin",), "nutation": ("nutation",),
          "decoupled": ("decoupled",)}


def _case(system):
    if isinstance(system, (str, bytes)) or hasattr(system, "__fspath__"):
        return load_case(system)
    return system


def check_methods(system, quantity: str = "nutation", methods=("impedance", "modal"), rtol=None, *,
                  component=None, modes=(8,), bases=("cantilever",), at=None, **compare_kw):
    """Run the comparison and return ``(result, checked, failing)`` without asserting.

    Parameters
    ----------
    system : System, Case or path
    quantity : {"margin", "stable", "critical", "nutation", "decoupled"}
    methods : sequence of str
        The methods whose entries are checked ("impedance" checks it against
        the literature references of a case).
    rtol : float, optional
        Relative tolerance overriding each method's own (for "stable" the
        verdicts must be equal whatever rtol is).
    component : str, optional
        Restrict to one component (e.g. "frequency", "growth rate").
    modes, bases : modal settings.
    at : str, optional
        Restrict multibody entries to one run ("" nominal; e.g.
        "spin_rate=0.5"); default all runs.
    **compare_kw
        Passed to :func:`compare` (critical=, references=, multibody=, quick=).
    """
    system = _case(system)
    quantities = list(_NEEDS[quantity])
    result = compare(system, methods=methods, modes=modes, bases=bases, quantities=quantities, **compare_kw)
    checked = [e for e in result.select(quantity, methods=methods, component=component)
               if e.verdict not in ("reference",) and (at is None or e.at == at)]
    failing = []
    for e in checked:
        if e.verdict == "error":
            failing.append(e)
        elif rtol is not None and e.error is not None:
            if not e.error <= rtol:
                failing.append(e)
        elif e.verdict == "FAIL":
            failing.append(e)
    return result, checked, failing


def assert_methods_agree(system, quantity: str = "nutation", methods=("impedance", "modal"), rtol=None, **kw):
    """Assert that the methods agree on ``quantity`` (see :func:`check_methods`).

    Raises
    ------
    AssertionError
        If an entry fails, a method raised, or nothing could be checked; the
        message is the comparison table of the entries checked.

    Returns
    -------
    ComparisonResult
    """
    result, checked, failing = check_methods(system, quantity, methods, rtol, **kw)
    held = f" (held to rtol={rtol:g})" if rtol is not None else " (each method held to its own tolerance)"
    if not [e for e in checked if e.verdict != "n/a"]:
        raise AssertionError(f"nothing to compare for {quantity} with {', '.join(methods)}\n"
                             + result.table(result.select(quantity)))
    if failing:
        raise AssertionError(f"{len(failing)} of {len(checked)} {quantity} entries disagree{held}:\n"
                             + result.table(failing) + "\n\nall entries checked:\n" + result.table(checked))
    return result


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
