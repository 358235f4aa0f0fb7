"""Cross-method comparisons, pytest gates and the verification report.

Public API (SI units)::

    from spinstab.comparisons import compare, load_case, catalogue, assert_methods_agree
    result = compare(load_case("comparisons/cases/prolate_radial_booms.toml"))
    print(result.table())          # the verification matrix
    result.save("result.json")     # ComparisonResult.load(...) reads it back
    fig = result.plot()

- :func:`compare` -> :class:`ComparisonResult` (``.entries``, ``.table()``,
  ``.to_json()``, ``.plot()``, ``.save()``, ``.load()``, ``.failures``)
- :func:`load_case`, :func:`catalogue`, :func:`get_case`: the case
  catalogue (``comparisons/cases/*.toml``: system + ``[compare]`` table)
- :func:`assert_methods_agree`, :func:`assert_matches_exact`, :func:`check_methods`,
  :func:`assert_literature`: pytest gates
- :class:`Method` (``from_function``, ``from_state_space``, ``from_time_history``,
  ``from_values``), :func:`load_method`: the protocol every model is compared through
- :func:`build_report`: ``spinstab report`` (``jobs=``, ``scheduler=``: :mod:`.parallel`)
- :func:`case_summary`: the answer of one case (verdict, margins, limits with
  headroom, falsely stable intervals per truncated model, exudyn, conclusion)
- :data:`ROTATING_CANTILEVER_TABLE`: the literature table (with provenance)
"""

from .cases import Case, catalogue, catalogue_paths, default_settings, get_case, load_case
from .gates import assert_literature, assert_matches_exact, assert_methods_agree, check_methods
from .methods import Method, Value, as_method, load_method
from .harness import ComparisonResult, Entry, compare
from .literature import REFERENCES, ROTATING_CANTILEVER_PROVENANCE, ROTATING_CANTILEVER_TABLE, Reference


def case_summary(*args, **kwargs):
    """See :func:`spinstab.comparisons.summary.case_summary`."""
    from .summary import case_summary as _summary

    return _summary(*args, **kwargs)


def build_report(*args, **kwargs):
    """See :func:`spinstab.comparisons.report.build_report`."""
    from .report import build_report as _build

    return _build(*args, **kwargs)


__all__ = ["Case", "catalogue", "catalogue_paths", "default_settings", "get_case", "load_case",
           "assert_literature", "assert_matches_exact", "assert_methods_agree", "Method", "Value", "as_method",
           "load_method", "check_methods", "ComparisonResult", "Entry", "compare",
           "REFERENCES", "ROTATING_CANTILEVER_PROVENANCE", "ROTATING_CANTILEVER_TABLE", "Reference", "build_report",
           "case_summary"]
