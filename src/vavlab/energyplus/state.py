"""What EnergyPlus reports at every zone step: :class:`ZoneStepState`.

Compiled (``vavlab.COMPILED_MODULES``): a native class, built by the compiled EnergyPlus callback
and read by the compiled loop and recorder without an instance dictionary. It is a dataclass
with an explicit ``__init__`` (same fields, order, ``repr`` and ``==``; ``extra`` defaults to a
new empty dict); compiled, ``float`` fields hold Python floats, ``holiday`` and ``warmup`` hold
``bool(value)``, ``month``, ``day`` and ``day_of_week`` hold ``int(value)``. Re-exported by
:mod:`vavlab.energyplus.types`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, SupportsInt

import numpy as np


@dataclass(init=False)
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
    extra: dict[tuple[str, str], float]

    def __init__(
        self,
        zones: tuple[str, ...],
        month: SupportsInt,
        day: SupportsInt,
        hour: float,
        day_of_week: SupportsInt,
        holiday: object,
        warmup: object,
        timestep_s: float,
        zone_temperature: np.ndarray,
        zone_humidity_ratio: np.ndarray,
        outdoor_drybulb: float,
        outdoor_humidity_ratio: float,
        outdoor_pressure: float,
        extra: dict[tuple[str, str], float] | None = None,
    ) -> None:
        self.zones = zones
        self.month = int(month)
        self.day = int(day)
        self.hour = hour
        self.day_of_week = int(day_of_week)
        self.holiday = bool(holiday)
        self.warmup = bool(warmup)
        self.timestep_s = timestep_s
        self.zone_temperature = zone_temperature
        self.zone_humidity_ratio = zone_humidity_ratio
        self.outdoor_drybulb = outdoor_drybulb
        self.outdoor_humidity_ratio = outdoor_humidity_ratio
        self.outdoor_pressure = outdoor_pressure
        self.extra = {} if extra is None else extra

    def __reduce__(self) -> tuple[Any, ...]:
        # pickle and copy through __init__ (a native class has no instance dictionary to restore)
        return (type(self), tuple(getattr(self, f.name) for f in fields(self)))
