"""The DRL observation vector (paper Table 3) and its gymnasium space.

For a building with N zones the vector has 15 + 2N values (25 for the 5-zone small office),
in this order (units):

====  =========================================  =======
 0    SAT, supply air temperature (sensor)       [°C]
 1    supply air volume flow                     [m³/s]
 2    outdoor air volume flow                    [m³/s]
 3…   zone air temperatures (N, design order)    [°C]
 .    outdoor dry-bulb temperature               [°C]
 .    VAV damper positions (N, design order)     [-]
 .    supply fan speed signal                    [-]
 .    mixed air temperature                      [°C]
 .    chilled water volume flow                  [m³/s]
 .    SWT, chiller supply water temperature      [°C]
 .    RWT, return water temperature              [°C]
 .    hour of day                                [h]
 .    occupancy fraction                         [-]
 .    outdoor temperature 1, 2, 3, 4 h ahead     [°C]
====  =========================================  =======

The small office's design order is south, east, north, west, core (Perimeter_ZN_1…4,
Core_ZN) for both the temperatures and the dampers. Values are clipped into the bounds of
:func:`observation_space` (wide physical bounds), which never bind in normal operation.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from vavlab.control.base import ControlObservation, measured_sat
from vavlab.hvac.sizing import RHO_AIR
from vavlab.hvac.types import PlantDesign

T_BOUNDS = (-40.0, 60.0)


def observation_names(design: PlantDesign) -> list[str]:
    """Names of the observation vector's entries, with units."""
    z = design.zones
    return (
        ["sat [°C]", "supply_air_flow [m3/s]", "outdoor_air_flow [m3/s]"]
        + [f"zat:{name} [°C]" for name in z]
        + ["outdoor_drybulb [°C]"]
        + [f"vav_damper:{name} [-]" for name in z]
        + [
            "fan_speed [-]",
            "mixed_air_temperature [°C]",
            "chw_flow [m3/s]",
            "swt [°C]",
            "rwt [°C]",
            "hour [h]",
            "occupancy [-]",
        ]
        + [f"outdoor_forecast_{h}h [°C]" for h in (1, 2, 3, 4)]
    )


def observation_bounds(design: PlantDesign) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the observation vector."""
    n = design.n_zones
    v_air = 2.0 * design.fan_nominal_mass_flow / RHO_AIR
    v_water = 2.0 * design.coil_design_water_flow / 1000.0
    lo_t, hi_t = T_BOUNDS
    low = [lo_t, 0.0, 0.0] + [lo_t] * n + [lo_t] + [0.0] * n + [0.0, lo_t, 0.0, lo_t, lo_t, 0.0, 0.0] + [lo_t] * 4
    high = (
        [hi_t, v_air, v_air]
        + [hi_t] * n
        + [hi_t]
        + [1.0] * n
        + [1.0, hi_t, v_water, hi_t, hi_t, 24.0, 1.0]
        + [hi_t] * 4
    )
    return np.array(low, dtype=np.float32), np.array(high, dtype=np.float32)


def observation_space(design: PlantDesign) -> spaces.Box:
    """The gymnasium Box of the observation vector."""
    low, high = observation_bounds(design)
    return spaces.Box(low=low, high=high, dtype=np.float32)


def observation_vector(obs: ControlObservation, design: PlantDesign) -> np.ndarray:
    """Table 3 observation of ``obs`` as float32, clipped into :func:`observation_bounds`."""
    p = obs.plant
    if p is None:  # before the first plant step: fan off, everything at ambient/zone values
        t_ret = float(np.mean(obs.zone_temperature))
        plant_part = [t_ret, 0.0, 0.0]
        dampers = np.zeros(design.n_zones)
        tail = [0.0, obs.outdoor_drybulb, 0.0, t_ret, t_ret]
    else:
        plant_part = [measured_sat(p), p.supply_air_volume_flow, p.outdoor_air_volume_flow]
        dampers = p.vav_damper
        tail = [
            p.fan_speed,
            p.mixed_air_temperature,
            p.chw_volume_flow,
            p.chw_supply_temperature,
            p.chw_return_temperature,
        ]
    vec = np.concatenate(
        [
            plant_part,
            obs.zone_temperature,
            [obs.outdoor_drybulb],
            dampers,
            tail,
            [obs.hour, obs.occupancy],
            obs.outdoor_forecast[:4],
        ]
    ).astype(np.float32)
    low, high = observation_bounds(design)
    return np.clip(vec, low, high)
