"""The one controller interface shared by every controller in vavlab.

Rule-based sequences (ASHRAE 2006, Guideline 36), the learned SAC policy and the extracted
rules all implement :class:`Controller`, so one evaluation loop
(:func:`vavlab.env.loop.evaluate`) serves them all. A controller is called once per HVAC step
with a :class:`ControlObservation` and returns :class:`~vavlab.hvac.types.PlantCommands`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from vavlab.control.schedule import StudySchedule
from vavlab.hvac.plant import measured_sat  # noqa: F401  (re-exported: the controllers' SAT reading)
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantState


@dataclass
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


class Controller(ABC):
    """Supervisory controller: observations in, plant commands out, once per HVAC step."""

    #: Short name used in file names and tables (e.g. ``"a2006"``).
    name: str = "controller"

    #: The occupancy / HVAC-availability schedule the controller follows (frozen, so one
    #: default instance is shared); :func:`vavlab.env.run.simulate` gives this same object to
    #: the system, so the recorded ``occupied`` / ``operating`` flags and the observations
    #: follow it too.
    schedule: StudySchedule = StudySchedule()

    @abstractmethod
    def reset(self, design: PlantDesign, dt: float) -> None:
        """Prepare for a new run of the plant ``design`` at HVAC step ``dt`` [s]."""

    @abstractmethod
    def predict(self, obs: ControlObservation) -> PlantCommands:
        """Return the commands for the HVAC step that starts at ``obs``."""

    def info(self) -> dict[str, float]:
        """Internal signals worth logging for the last step (setpoints, modes...)."""
        return {}
