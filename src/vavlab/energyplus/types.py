"""Data exchanged between the co-simulation driver and its callers.

These types are the contract between :mod:`vavlab.energyplus` (which owns the EnergyPlus
run) and the layers above it (plant, controllers, environment).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ZoneSupply:
    """Supply air delivered to one zone through its ideal-loads object during one zone step.

    Attributes
    ----------
    mass_flow : float
        Dry-air mass flow rate [kg/s], >= 0.
    temperature : float
        Supply air dry-bulb temperature [°C].
    humidity_ratio : float
        Supply air humidity ratio [kg/kg], at or below saturation at ``temperature``.
    """

    mass_flow: float
    temperature: float
    humidity_ratio: float


@dataclass
class ZoneStepState:
    """What EnergyPlus reports at the start of a zone time step.

    Zone values are those at the end of the previous zone step (EnergyPlus's
    ``BeginZoneTimeStepAfterInitHeatBalance`` calling point), ordered as ``zones``.

    Attributes
    ----------
    zones : tuple of str
        Conditioned zone names, in the order of the arrays below.
    month, day : int
        Calendar date of the step (standard time).
    hour : float
        Hour of day at the *end* of this zone step, standard time [h]:
        ``hour() + zoneTimeStepNum()/numTimeStepsInHour()``; 0 < hour <= 24.
    day_of_week : int
        EnergyPlus convention: 1 = Sunday ... 7 = Saturday.
    holiday : bool
        True when the weather-file day is a holiday in the model.
    warmup : bool
        True during EnergyPlus warm-up days (control must be applied there too).
    timestep_s : float
        Length of the zone step [s].
    zone_temperature : np.ndarray
        Zone mean air temperature [°C].
    zone_humidity_ratio : np.ndarray
        Zone air humidity ratio [kg/kg].
    outdoor_drybulb : float
        Site outdoor air dry-bulb temperature [°C].
    outdoor_humidity_ratio : float
        Site outdoor air humidity ratio [kg/kg].
    outdoor_pressure : float
        Site outdoor barometric pressure [Pa].
    extra : dict
        Values of any extra variables requested by the caller, keyed ``(name, key)``.
    """

    zones: tuple[str, ...]
    month: int
    day: int
    hour: float
    day_of_week: int
    holiday: bool
    warmup: bool
    timestep_s: float
    zone_temperature: np.ndarray
    zone_humidity_ratio: np.ndarray
    outdoor_drybulb: float
    outdoor_humidity_ratio: float
    outdoor_pressure: float
    extra: dict[tuple[str, str], float] = field(default_factory=dict)


@dataclass(frozen=True)
class ZoneGeometry:
    """Zone size as EnergyPlus computed it.

    Attributes
    ----------
    name : str
        Zone name.
    floor_area : float
        Floor area [m²] (zone multipliers applied).
    volume : float
        Air volume [m³] (zone multipliers applied).
    """

    name: str
    floor_area: float
    volume: float
