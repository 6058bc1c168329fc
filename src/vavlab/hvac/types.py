"""Plant interface: design values, commands, boundary conditions and state.

The plant (:class:`vavlab.hvac.plant.Plant`) is solved at a fixed HVAC step. At every step it
takes :class:`PlantInputs` (outdoor and zone conditions from EnergyPlus) and
:class:`PlantCommands` (from a controller) and returns a :class:`PlantState`.

Fast inner loops are treated as converged within one HVAC step: the supply fan VFD holds
the duct static pressure at its setpoint (fan speed clamped to [min speed, 1]) and each VAV
box damper holds its airflow setpoint (position clamped to [0, 1]). Where a limit binds,
the network solution decides what pressure and flows result.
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


@dataclass
class PlantCommands:
    """Actuator commands for one HVAC step.

    Attributes
    ----------
    fan_on : bool
        Supply fan enable. When False there is no airflow, the valve closes and the chiller
        is off whatever the other fields say.
    duct_static_pressure_setpoint : float
        Fan discharge static pressure setpoint [Pa]; the VFD tracks it.
    zone_flow_setpoint : np.ndarray
        VAV box airflow setpoints [m³/s] (at standard air density 1.2 kg/m³).
    oa_damper : float
        Outdoor air damper position [0–1].
    return_damper : float
        Return air damper position [0–1] (A2006: 1 − oa_damper; G36 drives it separately).
    cooling_valve : float
        Cooling coil two-way valve position [0–1].
    chw_supply_setpoint : float
        Chiller leaving (supply) water temperature setpoint [°C].
    """

    fan_on: bool
    duct_static_pressure_setpoint: float
    zone_flow_setpoint: np.ndarray
    oa_damper: float
    return_damper: float
    cooling_valve: float
    chw_supply_setpoint: float


@dataclass
class PlantInputs:
    """Boundary conditions for one HVAC step (held constant over the step).

    Attributes
    ----------
    outdoor_drybulb : float
        [°C]
    outdoor_humidity_ratio : float
        [kg/kg]
    pressure : float
        Barometric pressure [Pa].
    zone_temperature : np.ndarray
        Zone air temperatures (return air from each zone) [°C].
    zone_humidity_ratio : np.ndarray
        [kg/kg]
    """

    outdoor_drybulb: float
    outdoor_humidity_ratio: float
    pressure: float
    zone_temperature: np.ndarray
    zone_humidity_ratio: np.ndarray


@dataclass
class PlantState:
    """Plant state after one HVAC step; every DRL observation of the plant is here.

    Flow rates in [m³/s] are at standard air density 1.2 kg/m³ (as the sequences use them);
    water volume flow at 1000 kg/m³. Powers are averages over the step.

    Attributes
    ----------
    supply_air_temperature : float
        SAT downstream of the (draw-through) fan [°C].
    supply_air_humidity_ratio : float
        [kg/kg]
    supply_air_mass_flow : float
        [kg/s]
    supply_air_volume_flow : float
        [m³/s]
    outdoor_air_volume_flow : float
        [m³/s]
    mixed_air_temperature : float
        [°C]
    mixed_air_humidity_ratio : float
        [kg/kg]
    return_air_temperature : float
        Flow-weighted mean of the zone temperatures [°C].
    coil_leaving_temperature : float
        Air temperature leaving the cooling coil [°C].
    duct_static_pressure : float
        Fan discharge static pressure [Pa].
    fan_speed : float
        Fan speed signal [-] (0 when off).
    fan_pressure_rise : float
        [Pa]
    fan_efficiency : float
        Total (impeller x motor x VFD) efficiency V·dp / P_elec [-].
    fan_power : float
        Fan electric power (VFD input) [W].
    zone_mass_flow : np.ndarray
        Supply air to each zone [kg/s].
    zone_volume_flow : np.ndarray
        [m³/s]
    vav_damper : np.ndarray
        VAV damper positions [0–1].
    oa_damper, return_damper, cooling_valve : float
        Applied positions [0–1].
    chw_volume_flow : float
        Coil chilled water volume flow [m³/s].
    chw_mass_flow : float
        [kg/s]
    chw_supply_temperature : float
        SWT, chiller leaving water temperature actually achieved [°C].
    chw_return_temperature : float
        RWT [°C].
    chw_supply_setpoint : float
        [°C]
    coil_sensible_load, coil_latent_load, coil_total_load : float
        Air-side coil duty [W] (positive = cooling).
    coil_water_side_load : float
        Water-side duty m_w c_p (RWT − SWT) [W].
    chiller_load : float
        Chiller evaporator load [W].
    chiller_power : float
        Chiller electric power [W].
    chiller_cop : float
        chiller_load / chiller_power (nan when off).
    chiller_plr : float
        Part-load ratio [-].
    supply_air_temperature_measured : float
        SAT seen by the controllers through the coil/sensor thermal lag [°C].
    """

    supply_air_temperature: float
    supply_air_humidity_ratio: float
    supply_air_mass_flow: float
    supply_air_volume_flow: float
    outdoor_air_volume_flow: float
    mixed_air_temperature: float
    mixed_air_humidity_ratio: float
    return_air_temperature: float
    coil_leaving_temperature: float
    duct_static_pressure: float
    fan_speed: float
    fan_pressure_rise: float
    fan_efficiency: float
    fan_power: float
    zone_mass_flow: np.ndarray
    zone_volume_flow: np.ndarray
    vav_damper: np.ndarray
    oa_damper: float
    return_damper: float
    cooling_valve: float
    chw_volume_flow: float
    chw_mass_flow: float
    chw_supply_temperature: float
    chw_return_temperature: float
    chw_supply_setpoint: float
    coil_sensible_load: float
    coil_latent_load: float
    coil_total_load: float
    coil_water_side_load: float
    chiller_load: float
    chiller_power: float
    chiller_cop: float
    chiller_plr: float
    #: SAT as the supply air temperature sensor reports it [°C]: first-order lag of
    #: ``supply_air_temperature`` (see :class:`vavlab.hvac.plant.Plant`); controllers use this.
    supply_air_temperature_measured: float = float("nan")
    #: Fan shaft power [W] (impeller only; :mod:`vavlab.hvac.fan`).
    fan_shaft_power: float = 0.0
    #: Fan heat to the supply air [W]: shaft power + motor losses in the air stream.
    fan_heat_to_air: float = 0.0
