"""What a controller sees at every HVAC step: :class:`ControlObservation`.

Compiled (``vavlab.COMPILED_MODULES``): a native class whose fields the compiled loop sets and
the compiled controllers read directly. It is a dataclass with an explicit ``__init__`` (same
fields, order, ``repr`` and ``==``); compiled, ``float`` fields hold Python floats, ``holiday``
and ``warmup`` hold ``bool(value)``, ``month``, ``day`` and ``day_of_week`` hold ``int(value)``.
Re-exported by :mod:`vavlab.control.base`, where the controller interface is.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, SupportsInt

import numpy as np

from vavlab.hvac.types import PlantState


@dataclass(init=False)
class ControlObservation:
    """What a controller sees at the start of an HVAC step.

    Attributes
    ----------
    time_s : float
        Simulation time since the start of the run [s] (restarts at 0 after warm-up).
    month, day : int
        Calendar date.
    hour : float
        Hour of day at the start of this HVAC step, standard time [h], 0 <= hour < 24.
    day_of_week : int
        1 = Sunday ... 7 = Saturday (EnergyPlus convention).
    holiday : bool
        Holiday in the building model.
    warmup : bool
        EnergyPlus warm-up day.
    dt : float
        HVAC step [s].
    outdoor_drybulb : float
        [°C]
    outdoor_humidity_ratio : float
        [kg/kg]
    zone_temperature : np.ndarray
        [°C], ordered as ``design.zones``.
    zone_humidity_ratio : np.ndarray
        [kg/kg]
    occupancy : float
        Building occupancy fraction from the people schedule [-].
    outdoor_forecast : np.ndarray
        Outdoor dry-bulb 1, 2, 3, 4 h ahead [°C].
    plant : PlantState or None
        Plant state at the end of the previous HVAC step (None on the very first step).
    """

    time_s: float
    month: int
    day: int
    hour: float
    day_of_week: int
    holiday: bool
    warmup: bool
    dt: float
    outdoor_drybulb: float
    outdoor_humidity_ratio: float
    zone_temperature: np.ndarray
    zone_humidity_ratio: np.ndarray
    occupancy: float
    outdoor_forecast: np.ndarray
    plant: PlantState | None

    def __init__(
        self,
        time_s: float,
        month: SupportsInt,
        day: SupportsInt,
        hour: float,
        day_of_week: SupportsInt,
        holiday: object,
        warmup: object,
        dt: float,
        outdoor_drybulb: float,
        outdoor_humidity_ratio: float,
        zone_temperature: np.ndarray,
        zone_humidity_ratio: np.ndarray,
        occupancy: float,
        outdoor_forecast: np.ndarray,
        plant: PlantState | None,
    ) -> None:
        self.time_s = time_s
        self.month = int(month)
        self.day = int(day)
        self.hour = hour
        self.day_of_week = int(day_of_week)
        self.holiday = bool(holiday)
        self.warmup = bool(warmup)
        self.dt = dt
        self.outdoor_drybulb = outdoor_drybulb
        self.outdoor_humidity_ratio = outdoor_humidity_ratio
        self.zone_temperature = zone_temperature
        self.zone_humidity_ratio = zone_humidity_ratio
        self.occupancy = occupancy
        self.outdoor_forecast = outdoor_forecast
        self.plant = plant

    def __reduce__(self) -> tuple[Any, ...]:
        # pickle and copy through __init__ (a native class has no instance dictionary to restore)
        return (type(self), tuple(getattr(self, f.name) for f in fields(self)))
