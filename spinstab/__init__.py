"""spinstab: attitude stability of spinning spacecraft carrying elastic booms.

The core package holds the system description every model reads
(:class:`System`, :class:`Body`, :class:`Rod`, :class:`Rotor`), its TOML
files (:func:`load_system`), composite mass properties and parameter paths.
The models live in ``spinstab.impedance`` (Kulla's exact model),
``spinstab.modal`` (N-mode truncation), ``spinstab.multibody`` (exudyn) and
``spinstab.comparisons`` (the cross-method harness and report).
"""

from .config import load_system, system_from_dict, system_to_toml
from .errors import ConfigError, NumericalError, SpinstabError
from .paths import get_parameter, set_parameter
from .system import Body, MassProperties, Rod, RodFrame, Rotor, System

__version__ = "0.1.0"

__all__ = [
    "Body", "Rod", "Rotor", "System", "RodFrame", "MassProperties",
    "load_system", "system_from_dict", "system_to_toml",
    "get_parameter", "set_parameter",
    "ConfigError", "NumericalError", "SpinstabError",
]
