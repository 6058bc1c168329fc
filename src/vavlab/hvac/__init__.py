"""vavlab.hvac: AHU + VAV + chilled-water plant physics.

Pure physics functions by topic (:mod:`~vavlab.hvac.psychro`, :mod:`~vavlab.hvac.fan`,
:mod:`~vavlab.hvac.damper`, :mod:`~vavlab.hvac.valve`, :mod:`~vavlab.hvac.mixing`,
:mod:`~vavlab.hvac.network`, :mod:`~vavlab.hvac.coil`, :mod:`~vavlab.hvac.chiller`), sizing
(:mod:`~vavlab.hvac.sizing`) and the assembled plant (:mod:`~vavlab.hvac.plant`).
"""

from vavlab.hvac.plant import EnergyMeter, Plant, supply_for_zones
from vavlab.hvac.sizing import size_plant, size_plant_from_geometry
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantInputs, PlantState

__all__ = [
    "EnergyMeter",
    "Plant",
    "PlantCommands",
    "PlantDesign",
    "PlantInputs",
    "PlantState",
    "size_plant",
    "size_plant_from_geometry",
    "supply_for_zones",
]
