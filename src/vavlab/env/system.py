"""The closed-loop system: EnergyPlus building + AHU/VAV plant, stepped at the HVAC step.

EnergyPlus advances in zone steps (default 5 min); the plant is solved at a fixed HVAC step
(default 60 s) inside each zone step, with the zone conditions of the start of the zone step
held constant. The zone supply passed to EnergyPlus for a zone step is the average of the
plant's HVAC steps in it (mass flow averaged, temperature and humidity ratio flow-weighted),
so the energy delivered to each zone is the energy the plant produced.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vavlab.control.base import ControlObservation
from vavlab.control.schedule import StudySchedule
from vavlab.energyplus.cosim import CoSimulation
from vavlab.energyplus.types import ZoneStepState, ZoneSupply
from vavlab.hvac.plant import Plant
from vavlab.hvac.sizing import size_plant
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantInputs, PlantState
from vavlab.weather import OutdoorForecast


@dataclass
class SystemConfig:
    """Numerical settings of the closed loop.

    Attributes
    ----------
    hvac_step_s : float
        Plant/controller step [s]; must divide the EnergyPlus zone step. Default 60 s.
    ach : float or mapping, optional
        Air changes per hour for zone design airflow (see :func:`vavlab.hvac.sizing.size_plant`).
    """

    hvac_step_s: float = 60.0
    ach: float | Mapping[str, float] | None = None


class HVACSystem:
    """EnergyPlus building and AHU/VAV plant coupled at the HVAC step.

    Parameters
    ----------
    idf : path
        Prepared EnergyPlus model (one ideal-loads object per conditioned zone).
    epw : path
        Weather file.
    out_dir : path
        EnergyPlus output folder.
    zones : sequence of str
        Conditioned zones in array order.
    forecast : OutdoorForecast
        Outdoor temperature forecasts for the observations.
    schedule : StudySchedule, optional
        Occupancy schedule for the observations (occupancy fraction).
    config : SystemConfig, optional
    """

    def __init__(
        self,
        idf: str | Path,
        epw: str | Path,
        out_dir: str | Path,
        zones: tuple[str, ...],
        forecast: OutdoorForecast,
        schedule: StudySchedule | None = None,
        config: SystemConfig | None = None,
    ) -> None:
        self.config = config or SystemConfig()
        if not (self.config.hvac_step_s > 0 and math.isfinite(self.config.hvac_step_s)):
            raise ValueError(f"hvac_step_s must be > 0 s, got {self.config.hvac_step_s}")
        self.zones = tuple(zones)
        self.forecast = forecast
        self.schedule = schedule or StudySchedule()
        self.cosim = CoSimulation(idf, epw, out_dir, zones=self.zones)
        self.design: PlantDesign | None = None
        self.plant: Plant | None = None
        self.plant_state: PlantState | None = None
        self._zstate: ZoneStepState | None = None
        self._n_sub = 0
        self._sub = 0
        self._time_s = 0.0
        self._was_warmup = True
        self._acc = np.zeros((3, len(self.zones)))  # Σm, Σm·T, Σm·w over the zone step

    # ------------------------------------------------------------------ helpers
    @property
    def dt(self) -> float:
        """HVAC step [s]."""
        return self.config.hvac_step_s

    @property
    def zone_state(self) -> ZoneStepState:
        """EnergyPlus state of the current zone step."""
        assert self._zstate is not None, "call reset() first"
        return self._zstate

    @property
    def substep(self) -> int:
        """Index of the current HVAC step inside the zone step (0 = first)."""
        return self._sub

    @property
    def steps_per_zone_step(self) -> int:
        return self._n_sub

    def _observation(self) -> ControlObservation:
        z = self.zone_state
        hour = z.hour - z.timestep_s / 3600.0 + self._sub * self.dt / 3600.0
        return ControlObservation(
            time_s=self._time_s,
            month=z.month,
            day=z.day,
            hour=hour,
            day_of_week=z.day_of_week,
            holiday=z.holiday,
            warmup=z.warmup,
            dt=self.dt,
            outdoor_drybulb=z.outdoor_drybulb,
            outdoor_humidity_ratio=z.outdoor_humidity_ratio,
            zone_temperature=z.zone_temperature,
            zone_humidity_ratio=z.zone_humidity_ratio,
            occupancy=self.schedule.occupancy_fraction(hour, z.day_of_week, z.holiday),
            outdoor_forecast=self.forecast(z.month, z.day, hour),
            plant=self.plant_state,
        )

    # ------------------------------------------------------------------ API
    def reset(self) -> ControlObservation:
        """Start a new run; return the observation of the first HVAC step (warm-up included)."""
        self._zstate = self.cosim.reset()
        geometry = self.cosim.geometry
        self.design = size_plant(
            self.zones,
            np.array([g.floor_area for g in geometry]),
            np.array([g.volume for g in geometry]),
            ach=self.config.ach,
        )
        ratio = self._zstate.timestep_s / self.dt
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"hvac_step_s = {self.dt:g} s must divide the EnergyPlus zone step "
                f"({self._zstate.timestep_s:g} s). Fix: choose e.g. 60, 30 or 20 s."
            )
        self._n_sub = int(round(ratio))
        self.plant = Plant(self.design, dt=self.dt)
        self.plant_state = None
        self._sub = 0
        self._time_s = 0.0
        self._was_warmup = self._zstate.warmup
        self._acc[:] = 0.0
        return self._observation()

    def step(self, commands: PlantCommands) -> ControlObservation | None:
        """Apply ``commands`` for one HVAC step; return the next observation, or None at the end."""
        if self.plant is None or self._zstate is None:
            raise RuntimeError("HVACSystem.step() called before reset()")
        z = self._zstate
        inputs = PlantInputs(
            outdoor_drybulb=z.outdoor_drybulb,
            outdoor_humidity_ratio=z.outdoor_humidity_ratio,
            pressure=z.outdoor_pressure,
            zone_temperature=z.zone_temperature,
            zone_humidity_ratio=z.zone_humidity_ratio,
        )
        state = self.plant.step(inputs, commands)
        self.plant_state = state
        m = state.zone_mass_flow
        self._acc[0] += m
        self._acc[1] += m * state.supply_air_temperature
        self._acc[2] += m * state.supply_air_humidity_ratio
        self._sub += 1
        if not z.warmup:
            self._time_s += self.dt
        if self._sub < self._n_sub:
            return self._observation()
        # Zone step complete: hand the averaged supply to EnergyPlus.
        supply = self._averaged_supply(z)
        self._acc[:] = 0.0
        self._sub = 0
        nxt = self.cosim.step(supply)
        if nxt is None:
            self._zstate = None
            return None
        if self._was_warmup and not nxt.warmup:
            self._time_s = 0.0  # the run period proper starts
        self._was_warmup = nxt.warmup
        self._zstate = nxt
        return self._observation()

    def _averaged_supply(self, z: ZoneStepState) -> list[ZoneSupply]:
        msum, mt, mw = self._acc
        out = []
        for i in range(len(self.zones)):
            if msum[i] <= 0.0:
                out.append(ZoneSupply(0.0, float(z.zone_temperature[i]), float(z.zone_humidity_ratio[i])))
            else:
                out.append(ZoneSupply(float(msum[i] / self._n_sub), float(mt[i] / msum[i]), float(mw[i] / msum[i])))
        return out

    def close(self) -> None:
        """Stop EnergyPlus and release its state."""
        self.cosim.close()

    def __enter__(self) -> "HVACSystem":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
