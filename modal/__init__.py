"""N-mode truncated (assumed-modes) model: state space, margin, nutation, truncation error.

Public API::

    from spinstab.modal import ModalModel, convergence, false_stability, critical_values
    model = ModalModel(system, modes=4, basis="cantilever")   # or basis="rotating"
    model.state_space()      # python-control StateSpace, inputs M1..K3, outputs Omega1..c3
    model.mobility(s)        # frequency response = A_N(s)^-1
    model.impedance(s)       # A_N(s), the N-mode counterpart of Kulla's A(s)
    model.margin_matrix()    # K_N, kg m^2
    model.stability()        # .stable, .margin, .margin_matrix, .supercritical_rods
    model.nutation()         # refined nutation root, signed frequency, growth rate or None
    model.poles()            # python-control poles

See modal/DERIVATION.md for the equations.
"""

from .model import ModalModel, NutationResult, StabilityResult
from .shapes import BASES

__all__ = ["ModalModel", "NutationResult", "StabilityResult", "BASES"]
from .truncation import (ConvergenceResult, FalseStabilityResult, LimitResult, convergence,
                         critical_values, exact_critical_values, false_stability)

__all__ += ["ConvergenceResult", "FalseStabilityResult", "LimitResult", "convergence",
            "critical_values", "exact_critical_values", "false_stability"]
from .cli import modal_frequencies_json, modal_limit_json, modal_stability_json

__all__ += ["modal_stability_json", "modal_frequencies_json", "modal_limit_json"]
