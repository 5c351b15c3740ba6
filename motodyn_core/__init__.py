"""motodyn_core: the thesis's motorcycle models in pure numpy/scipy.

Modules: :mod:`.tyre` (1.1), :mod:`.rectilinear` (1.2-1.8 and the corrected
launch model), :mod:`.gearing`, :mod:`.turning` (2.1-2.3), :mod:`.setup` and
:mod:`.presets` (parameters as data), :mod:`.machine` (the consistent
machine every corrected model uses). SI units throughout.
"""

from .errors import ValidationError
from .presets import ducati_848
from .machine import MassProperties, mass_properties
from .setup import (CV, RPM, Chassis, Engine, Published, Setup, Transmission, Tyres, Vehicle,
                    setup_from_json, setup_to_json)
from .tyre import TyreSize, parse_tyre_code, tyre_size

__all__ = ["ValidationError", "ducati_848", "CV", "RPM", "Chassis", "Engine", "Published", "Setup",
           "MassProperties", "mass_properties",
           "Transmission", "Tyres", "Vehicle", "setup_from_json", "setup_to_json",
           "TyreSize", "parse_tyre_code", "tyre_size"]
