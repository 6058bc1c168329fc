"""Data exchanged between the co-simulation driver and its callers.

These types are the contract between :mod:`vavlab.energyplus` (which owns the EnergyPlus
run) and the layers above it (plant, controllers, environment).
"""

from __future__ import annotations

from dataclasses import dataclass

from vavlab.energyplus.state import ZoneStepState

__all__ = ["ZoneGeometry", "ZoneStepState", "ZoneSupply"]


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
