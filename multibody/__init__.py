"""exudyn multibody simulation of the spinning flexible body (the independent witness).

A nonlinear flexible multibody model built from the same
:class:`~spinstab.System` as the exact and modal models, knowing nothing of
either: a rigid hub, each rod a chain of 3D ANCF cable elements clamped to
it, tip masses as mass points, rotors as rigid discs on frictionless revolute
joints, Kelvin-Voigt bending damping. It starts in steady spin, gets a small
transverse angular-velocity kick and is integrated in time; the nutation
frequency and growth rate are fitted from the hub's body-frame angular
velocity.

Public API (SI units, body frame):

- :func:`simulate` (system, duration, elements, step, perturbation, progress)
  -> :class:`SimulationResult` (``.nutation`` frequency/growth rate and their
  uncertainties, ``.stable``, ``.time``, ``.rates``, ``.to_dict()``, ``.plot()``)
- :func:`fit_nutation` (time, rates) -> :class:`NutationFit`, usable on any record
- :func:`build_model` and :func:`integrate` for custom experiments
- :func:`rod_frequencies`: a rod's own frequencies on a hub driven at constant spin
- :func:`default_step`, :func:`default_duration`, :func:`default_record` (length and
  why: exact-model nutation periods, capped), :func:`default_elements`,
  :func:`mesh_warning`, :func:`exact_nutation`, :func:`rigid_nutation_frequency`
- ``simulate(..., companion=True)``: two companion runs whose differences enter
  ``SimulationResult.frequency_uncertainty`` / ``.growth_rate_uncertainty``

Design, element choice and measured convergence: ``multibody/DESIGN.md``.
"""

from .fit import Mode, NutationFit, fit_nutation
from .model import DEFAULT_ELEMENTS, MultibodyModel, build_model
from .simulation import (Integration, RodFrequencies, SimulationResult, angular_momentum, default_duration,
                         default_elements, default_record, default_step, exact_nutation, integrate,
                         mesh_warning, rigid_nutation_frequency, rod_frequencies, simulate)

__all__ = [
    "simulate", "SimulationResult", "fit_nutation", "NutationFit", "Mode",
    "build_model", "MultibodyModel", "integrate", "Integration", "angular_momentum",
    "default_step", "default_duration", "default_record", "default_elements", "mesh_warning",
    "exact_nutation", "rigid_nutation_frequency", "DEFAULT_ELEMENTS",
    "rod_frequencies", "RodFrequencies",
]
