"""Kulla's exact impedance model (frequency domain, no modal truncation).

Each rod is a black box whose 6x6 impedance at the hub is computed from its
partial differential equations (radial rods: ultraspherical spectral
solution of eq. 9 to ~1e-13; axial rods: closed form, eq. 20); the
impedances of hub, rotors and rods add (eq. 1, 2), the natural frequencies
are the zeros of det A and the stability limit is the zero body-frame
nutation frequency, independent of damping.

Public API (SI units; see each docstring):

- :func:`impedance_matrix` (system, s) -> A(s), shape (..., 6, 6)
- :func:`margin_matrix` (system) -> K, (2, 2) kg m^2
- :func:`stability` (system) -> :class:`StabilityResult`
- :func:`natural_frequencies` (system, max_frequency) -> :class:`FrequencyResult`
- :func:`decoupled_frequencies` (system) -> poles per rod and plane
- :func:`critical_values` (system, path, lo, hi) -> :class:`LimitResult`
- :func:`campbell` (system, spin_rates) -> :class:`CampbellResult` (with ``.plot()``),
  roots continued across spin rates with periodic full solves
- :func:`track_roots` (system, path, values) -> roots along any parameter path
- :func:`nutation` (system) -> :class:`NutationMode`: the nutation root alone
- :class:`ImpedanceModel`: the same, reusing the rod solvers

Modules: ``model`` (A(s), K, verdict), ``radial`` / ``axial`` / ``ultraspherical`` (rod
impedances), ``poles`` (decoupled frequencies), ``characteristic`` (D(s), blocks, hub null
vectors), ``kernels`` (secant, Illinois, disk zeros, Lagrange weights), ``solve`` (one solve
and the nutation alone), ``certify`` (the root count), ``tracking`` (sweeps), ``types``
(result types), ``limits``, ``closed_forms``, ``figures``, ``cli``; ``roots`` re-exports the
root finder's names for existing imports.
"""

from .limits import LimitResult, critical_values
from .model import ImpedanceModel, ImpedanceRod, StabilityResult, impedance_matrix, margin_matrix, stability
from .poles import decoupled_frequencies
from .solve import natural_frequencies, nutation
from .tracking import campbell, track_roots
from .types import CampbellResult, FrequencyResult, NutationMode, Root

__all__ = [
    "ImpedanceModel", "ImpedanceRod", "impedance_matrix", "margin_matrix", "stability", "StabilityResult",
    "natural_frequencies", "decoupled_frequencies", "FrequencyResult", "NutationMode", "Root",
    "critical_values", "LimitResult", "campbell", "CampbellResult", "track_roots", "nutation",
]
