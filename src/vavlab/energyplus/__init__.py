"""vavlab.energyplus: EnergyPlus 25.2 through its C API, and the co-simulation driver.

- :mod:`~vavlab.energyplus.api`: ctypes binding (:class:`State`).
- :func:`run_energyplus`: plain run of a model (validation, baseline).
- :class:`CoSimulation`: EnergyPlus zones supplied from Python through ideal-loads actuators,
  run whole (:meth:`CoSimulation.run`) or step by step (:meth:`CoSimulation.step`).
"""

from vavlab.energyplus.api import APIDataEntry, State
from vavlab.energyplus.cosim import CoSimulation, ideal_loads_name, supply_vector
from vavlab.energyplus.errors import (
    EnergyPlusError,
    EnergyPlusRunError,
    MissingInputFileError,
    UnknownActuatorError,
    UnknownVariableError,
    UnknownZoneError,
)
from vavlab.energyplus.runner import run_energyplus
from vavlab.energyplus.types import ZoneGeometry, ZoneStepState, ZoneSupply

__all__ = [
    "APIDataEntry",
    "CoSimulation",
    "EnergyPlusError",
    "EnergyPlusRunError",
    "MissingInputFileError",
    "State",
    "UnknownActuatorError",
    "UnknownVariableError",
    "UnknownZoneError",
    "ZoneGeometry",
    "ZoneStepState",
    "ZoneSupply",
    "ideal_loads_name",
    "run_energyplus",
    "supply_vector",
]
