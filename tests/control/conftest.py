"""Shared fixtures for the control tests: the small-office design and observation factories."""

from __future__ import annotations

import numpy as np
import pytest

from vavlab.control.base import ControlObservation
from vavlab.hvac.types import PlantDesign, PlantState

# sequences.md §1 / system.md §2 and §5; zone order Perimeter_ZN_1..4 (S, E, N, W), Core_ZN
AREA = np.array([113.45, 67.30, 113.45, 67.30, 149.66])
MASS_FLOW = np.array([0.461, 0.411, 0.461, 0.411, 0.609])


def small_office_design() -> PlantDesign:
    return PlantDesign(
        zones=("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN"),
        floor_area=AREA.copy(),
        volume=np.array([346.02, 205.27, 346.02, 205.27, 456.46]),
        zone_design_mass_flow=MASS_FLOW.copy(),
        zone_min_oa=5.3125e-4 * AREA,
        fan_nominal_mass_flow=1.647,
        fan_design_pressure=802.0,
        fan_min_speed=0.1,
        duct_pressure_min=50.0,
        duct_pressure_max=410.0,
        oa_uncorrected=3.875e-4 * AREA.sum(),
        oa_design_total=3.875e-4 * AREA.sum() / 0.75,
        coil_design_duty=38.8e3,
        coil_design_water_flow=1.54,
        coil_design_water_inlet=6.0,
        chiller_capacity=38.8e3,
        chiller_cop=3.0,
    )


def plant_state(
    *,
    sat: float = 13.0,
    fan_speed: float = 0.6,
    oa_flow: float = 0.3,
    t_mix: float = 22.0,
    t_ret: float = 24.0,
    damper=0.6,
    zone_flow=0.2,
    static_pressure: float = 200.0,
) -> PlantState:
    """A PlantState with plausible values; scalars broadcast to the 5 zones."""
    zf = np.broadcast_to(np.asarray(zone_flow, dtype=float), (5,)).copy()
    return PlantState(
        supply_air_temperature=sat,
        supply_air_humidity_ratio=0.008,
        supply_air_mass_flow=1.2 * zf.sum(),
        supply_air_volume_flow=zf.sum(),
        outdoor_air_volume_flow=oa_flow,
        mixed_air_temperature=t_mix,
        mixed_air_humidity_ratio=0.009,
        return_air_temperature=t_ret,
        coil_leaving_temperature=sat - 0.5,
        duct_static_pressure=static_pressure,
        fan_speed=fan_speed,
        fan_pressure_rise=500.0,
        fan_efficiency=0.6,
        fan_power=800.0,
        zone_mass_flow=1.2 * zf,
        zone_volume_flow=zf,
        vav_damper=np.broadcast_to(np.asarray(damper, dtype=float), (5,)).copy(),
        oa_damper=0.3,
        return_damper=0.7,
        cooling_valve=0.5,
        chw_volume_flow=1e-3,
        chw_mass_flow=1.0,
        chw_supply_temperature=7.0,
        chw_return_temperature=12.0,
        chw_supply_setpoint=7.0,
        coil_sensible_load=20e3,
        coil_latent_load=5e3,
        coil_total_load=25e3,
        coil_water_side_load=25e3,
        chiller_load=25e3,
        chiller_power=8e3,
        chiller_cop=3.1,
        chiller_plr=0.6,
    )


def observation(
    *,
    hour: float = 10.0,
    day_of_week: int = 3,
    t_zone=24.0,
    t_out: float = 25.0,
    plant: PlantState | None = None,
    dt: float = 60.0,
    time_s: float = 0.0,
    holiday: bool = False,
) -> ControlObservation:
    tz = np.broadcast_to(np.asarray(t_zone, dtype=float), (5,)).copy()
    return ControlObservation(
        time_s=time_s,
        month=7,
        day=15,
        hour=hour,
        day_of_week=day_of_week,
        holiday=holiday,
        warmup=False,
        dt=dt,
        outdoor_drybulb=t_out,
        outdoor_humidity_ratio=0.010,
        zone_temperature=tz,
        zone_humidity_ratio=np.full(5, 0.009),
        occupancy=0.5,
        outdoor_forecast=np.full(4, t_out),
        plant=plant,
    )


class Clock:
    """Walks calendar time step by step (EnergyPlus day-of-week convention)."""

    def __init__(self, day_of_week: int, hour: float, dt: float = 60.0) -> None:
        self.dow0, self.hour0, self.dt, self.k = day_of_week, hour, dt, 0
        self.dow, self.hour, self.t = day_of_week, hour, 0.0

    def advance(self) -> None:
        # accumulate like EnergyPlus does (sums of step fractions), so boundaries are inexact
        self.k += 1
        self.t += self.dt
        self.hour += self.dt / 3600.0
        if self.hour >= 24.0 - 1e-9:
            self.hour = max(self.hour - 24.0, 0.0)
            self.dow = self.dow % 7 + 1


@pytest.fixture
def design() -> PlantDesign:
    return small_office_design()


@pytest.fixture
def make_state():
    return plant_state


@pytest.fixture
def make_obs():
    return observation


@pytest.fixture
def clock_factory():
    return Clock
