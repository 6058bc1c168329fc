"""Building models for co-simulation: the generated DOE small office and model preparation.

- :mod:`vavlab.building.idf`: read, edit and write EnergyPlus input text.
- :mod:`vavlab.building.small_office`: the DOE small office generated from its facts
  (system.md §2), parametric in envelope, orientation and gains.
- :mod:`vavlab.building.prepare`: reduce any EnergyPlus model (e.g. a user's own) to
  envelope and loads with one ideal-loads air system per conditioned zone.
"""

from vavlab.building.idf import Idf, IdfObject, IdfSyntaxError, parse_idf
from vavlab.building.prepare import (
    DEFAULT_RUN_PERIOD,
    DEFAULT_YEAR,
    DOE_ZONE_ORDER,
    BuildingModelError,
    PreparedModel,
    find_conditioned_zones,
    prepare_model,
)
from vavlab.building.small_office import (
    SmallOfficeParameters,
    read_parameters,
    small_office_idf,
    write_small_office,
)

__all__ = [
    "DEFAULT_RUN_PERIOD",
    "DEFAULT_YEAR",
    "DOE_ZONE_ORDER",
    "BuildingModelError",
    "Idf",
    "IdfObject",
    "IdfSyntaxError",
    "PreparedModel",
    "SmallOfficeParameters",
    "find_conditioned_zones",
    "parse_idf",
    "prepare_model",
    "read_parameters",
    "small_office_idf",
    "write_small_office",
]
