"""The plant's design (sizing) values: :class:`PlantDesign`.

Kept apart from the per-step interface types of :mod:`vavlab.hvac.types` (which re-exports it):
those are compiled into native classes, while a design is a frozen value that is pickled to
worker processes and stored with results, so it stays an ordinary frozen dataclass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlantDesign:
    """Design (sizing) values of the AHU, VAV boxes and chiller.

    Built by :func:`vavlab.hvac.sizing.size_plant` from the building's zones.

    Attributes
    ----------
    zones : tuple of str
        Zone names, one VAV box each, in array order.
    floor_area : np.ndarray
        Zone floor areas [m²].
    volume : np.ndarray
        Zone air volumes [m³].
    zone_design_mass_flow : np.ndarray
        Zone design (maximum cooling) supply air mass flow [kg/s].
    zone_min_oa : np.ndarray
        Zone outdoor air requirement V_oz [m³/s] (62.1 rates / E_z).
    fan_nominal_mass_flow : float
        Supply fan nominal mass flow [kg/s] (0.7 x sum of zone design flows).
    fan_design_pressure : float
        Fan design total pressure rise [Pa].
    fan_min_speed : float
        Minimum fan speed signal [-].
    duct_pressure_min, duct_pressure_max : float
        Duct static pressure setpoint range at fan discharge [Pa].
    oa_uncorrected : float
        System uncorrected outdoor air V_ou [m³/s].
    oa_design_total : float
        System design outdoor air V_ot = V_ou / E_v [m³/s].
    coil_design_duty : float
        Cooling coil design total duty [W].
    coil_design_water_flow : float
        Coil design chilled water mass flow [kg/s].
    coil_design_water_inlet : float
        Design chilled water supply temperature [°C].
    chiller_capacity : float
        Chiller reference capacity [W].
    chiller_cop : float
        Chiller reference COP [-].
    """

    zones: tuple[str, ...]
    floor_area: np.ndarray
    volume: np.ndarray
    zone_design_mass_flow: np.ndarray
    zone_min_oa: np.ndarray
    fan_nominal_mass_flow: float
    fan_design_pressure: float
    fan_min_speed: float
    duct_pressure_min: float
    duct_pressure_max: float
    oa_uncorrected: float
    oa_design_total: float
    coil_design_duty: float
    coil_design_water_flow: float
    coil_design_water_inlet: float
    chiller_capacity: float
    chiller_cop: float

    @property
    def n_zones(self) -> int:
        return len(self.zones)
