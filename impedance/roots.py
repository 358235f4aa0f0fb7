"""Compatibility module: the root finder now lives in modules by responsibility.

- :mod:`.types`: NutationMode, FrequencyResult, CampbellResult (Root from spinstab.results)
- :mod:`.kernels`: secant, Illinois brackets, disk zeros, Lagrange weights (pure numerics)
- :mod:`.poles`: decoupled frequencies (the poles of det A)
- :mod:`.characteristic`: D(s), decoupled blocks, hub null vectors
- :mod:`.solve`: one solve with its certificate (RootFinder, natural_frequencies, nutation)
- :mod:`.tracking`: roots along a parameter (track_roots, campbell)

The names below are re-exported so that ``spinstab.impedance.roots`` keeps
working for existing imports; new code imports from the modules above.
"""

from .characteristic import (CharacteristicFunction, _BlockDeterminants, decoupled_blocks, hub_null_vector,
                             nutation_direction)
from .kernels import _illinois, _lagrange, _origin_pair, _plain, _secant
from .poles import _axial_bending_frequencies, _axial_decoupled, _damped_axial_pole, decoupled_frequencies
from .solve import RootFinder, natural_frequencies, nutation
from .tracking import _Tracker, campbell, track_roots
from .types import CampbellResult, FrequencyResult, NutationMode, Root

__all__ = ["CharacteristicFunction", "decoupled_blocks", "hub_null_vector", "nutation_direction",
           "decoupled_frequencies", "RootFinder", "natural_frequencies", "nutation", "campbell", "track_roots",
           "CampbellResult", "FrequencyResult", "NutationMode", "Root"]
