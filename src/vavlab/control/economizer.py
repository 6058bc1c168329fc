"""Economizer high-limit shutoff by climate zone (ASHRAE 90.1-2019 §6.5.1.1.3).

Table 6.5.1.1.3 of ASHRAE 90.1 (2016 and 2019 editions) lists, per climate zone, the allowed
high-limit controls and the condition under which each shuts the economizer off; the Modelica
Buildings library implements the same table (``Buildings.Controls.OBC.ASHRAE.G36.Generic.
AirEconomizerHighLimits``: 24 / 21 / 18 °C cut-offs, enthalpy cut-off). The project's choice
per zone (:func:`high_limit_for_climate`):

=====================  ==============================  =========================================
zones                  high limit                      shut off when
=====================  ==============================  =========================================
0A, 1A, 2A, 3A, 4A     fixed enthalpy + fixed dry-bulb h_OA > 28 Btu/lb or T_OA > 75 °F (23.9 °C)
5A, 6A                 fixed dry-bulb                  T_OA > 70 °F (21.1 °C)
all others (B, C, 7,   differential dry-bulb           T_OA > T_RA (return air)
8)
=====================  ==============================  =========================================

(Differential dry-bulb is not allowed in 1A–4A; in the humid zones an enthalpy limit keeps the
economizer from bringing in air that is cool but wetter than the return.) A fixed dry-bulb
limit chosen by the user takes the table's set point for the zone: 75 °F in 0B, 1B, 2B, 3B,
3C, 4B, 4C, 5B, 5C, 6B, 7, 8; 70 °F in 5A, 6A; 65 °F (18.3 °C) in 0A, 1A, 2A, 3A, 4A.

The table's 28 Btu/lb is an enthalpy on the I-P datum (dry air at 0 °F). On the 0 °C datum of
:func:`vavlab.hvac.psychro.enthalpy` it is 28 · 2326 J/kg − 1006 J/(kg K) · 17.78 K =
47.2 kJ/kg (a state of 26.7 °C, 36.8 % RH has 28.0 Btu/lb and 47.3 kJ/kg), not the 65.1 kJ/kg
of a plain unit conversion.

Each limit has a hysteresis: the economizer is re-enabled only when the outdoor air is below
the limit by the band (1 K dry-bulb by default, 1 kJ/kg enthalpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from vavlab.control.blocks import Hysteresis
from vavlab.errors import ConfigError
from vavlab.hvac.psychro import enthalpy
from vavlab.spec import ECONOMIZER_HIGH_LIMITS

FIXED_DRY_BULB = "fixed-dry-bulb"
DIFFERENTIAL_DRY_BULB = "differential-dry-bulb"
FIXED_ENTHALPY = "fixed-enthalpy"
#: High-limit settings a user may give (``"auto"``: by climate zone).
HIGH_LIMIT_SETTINGS: tuple[str, ...] = ECONOMIZER_HIGH_LIMITS


def fahrenheit_to_celsius(t_f: float) -> float:
    """[°F] → [°C]."""
    return (t_f - 32.0) / 1.8


#: 28 Btu/lb (I-P datum, dry air at 0 °F) on the 0 °C datum of vavlab.hvac.psychro [J/kg].
FIXED_ENTHALPY_LIMIT = 28.0 * 2326.0 - 1006.0 * (32.0 / 1.8)
_HUMID = ("0A", "1A", "2A", "3A", "4A")
_COOL_HUMID = ("5A", "6A")


@dataclass(frozen=True)
class HighLimit:
    """One economizer high limit.

    Attributes
    ----------
    kind : str
        ``"fixed-dry-bulb"``, ``"differential-dry-bulb"`` or ``"fixed-enthalpy"`` (with the
        fixed dry-bulb limit as well).
    drybulb_limit : float
        Outdoor dry-bulb above which the economizer is off [°C]; NaN for differential.
    enthalpy_limit : float
        Outdoor enthalpy above which it is off [J/kg]; NaN unless fixed enthalpy.
    climate_zone : str or None
        The zone it was chosen for.
    """

    kind: str
    drybulb_limit: float = math.nan
    enthalpy_limit: float = math.nan
    climate_zone: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in HIGH_LIMIT_SETTINGS[1:]:
            raise ConfigError(f"economizer high limit must be one of {HIGH_LIMIT_SETTINGS[1:]}, got {self.kind!r}")
        if self.kind != DIFFERENTIAL_DRY_BULB and not math.isfinite(self.drybulb_limit):
            raise ConfigError(f"a {self.kind} high limit needs a finite dry-bulb limit, got {self.drybulb_limit}")
        if self.kind == FIXED_ENTHALPY and not math.isfinite(self.enthalpy_limit):
            raise ConfigError(f"a fixed-enthalpy high limit needs a finite enthalpy limit, got {self.enthalpy_limit}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-able record (limits in °C and kJ/kg, None where not used)."""
        return {
            "type": self.kind,
            "climate_zone": self.climate_zone,
            "drybulb_limit_C": self.drybulb_limit if math.isfinite(self.drybulb_limit) else None,
            "enthalpy_limit_kJ_kg": self.enthalpy_limit / 1e3 if math.isfinite(self.enthalpy_limit) else None,
        }


def fixed_drybulb_setpoint(zone: str) -> float:
    """Table 6.5.1.1.3 fixed dry-bulb set point of a climate zone [°C] (module docstring)."""
    if zone in _HUMID:
        return fahrenheit_to_celsius(65.0)
    if zone in _COOL_HUMID:
        return fahrenheit_to_celsius(70.0)
    return fahrenheit_to_celsius(75.0)


def high_limit_for_climate(zone: str, setting: str = "auto") -> HighLimit:
    """The high limit of ``setting`` (``"auto"``: by the module table) in climate zone ``zone``.

    ``zone`` must be a canonical ASHRAE 169 zone (:func:`vavlab.weather.climate.parse_climate_zone`).

    Raises
    ------
    ConfigError
        ``setting`` is not one of :data:`HIGH_LIMIT_SETTINGS`.
    """
    if setting not in HIGH_LIMIT_SETTINGS:
        raise ConfigError(
            f"economizer high limit {setting!r} is not known. Fix: give one of {', '.join(HIGH_LIMIT_SETTINGS)}"
        )
    kind = setting
    if setting == "auto":
        kind = FIXED_ENTHALPY if zone in _HUMID else FIXED_DRY_BULB if zone in _COOL_HUMID else DIFFERENTIAL_DRY_BULB
    if kind == FIXED_ENTHALPY:
        return HighLimit(kind, fahrenheit_to_celsius(75.0), FIXED_ENTHALPY_LIMIT, zone)
    if kind == FIXED_DRY_BULB:
        return HighLimit(kind, fixed_drybulb_setpoint(zone), climate_zone=zone)
    return HighLimit(kind, climate_zone=zone)


class HighLimitSwitch:
    """Economizer enable by a :class:`HighLimit`, with hysteresis (True: economizer allowed).

    The dry-bulb margin (limit − T_OA, with the limit T_RA for differential) drives a
    ``Hysteresis(low, high)``: allowed once the margin exceeds ``high``, shut off once it falls
    below ``low``; a fixed enthalpy limit adds ``Hysteresis(0, enthalpy_band)`` on
    h_limit − h_OA and both must allow.

    Parameters
    ----------
    limit : HighLimit
    low, high : float
        Margin band [K] (0 and 1 K: off above the limit, on again 1 K below it).
    enthalpy_band : float
        [J/kg]
    allowed_at_start : bool
        State before the first update (inside the band it is kept).
    """

    def __init__(
        self,
        limit: HighLimit,
        low: float = 0.0,
        high: float = 1.0,
        enthalpy_band: float = 1000.0,
        allowed_at_start: bool = False,
    ) -> None:
        self.limit = limit
        self.differential = limit.kind == DIFFERENTIAL_DRY_BULB
        self.use_enthalpy = limit.kind == FIXED_ENTHALPY
        self._t_lim = float(limit.drybulb_limit)
        self._h_lim = float(limit.enthalpy_limit)
        self._t = Hysteresis(low, high, allowed_at_start)
        self._h = Hysteresis(0.0, enthalpy_band, allowed_at_start)
        self.allowed = allowed_at_start

    def reset(self) -> None:
        self._t.reset()
        self._h.reset()
        self.allowed = self._t.y

    def update(self, t_out: float, w_out: float, t_ret: float) -> bool:
        """Whether the economizer may run, from outdoor dry-bulb [°C], humidity ratio [kg/kg]
        and return-air temperature [°C]."""
        ref = t_ret if self.differential else self._t_lim
        ok = self._t.update(ref - t_out)
        if self.use_enthalpy:
            ok_h = self._h.update(self._h_lim - float(enthalpy(t_out, w_out)))
            ok = ok and ok_h
        self.allowed = ok
        return ok


def set_high_limit(controller: object, limit: HighLimit) -> bool:
    """Give ``limit`` to ``controller`` and the base controllers it wraps (``.base``), where they
    have an ``economizer_high_limit``; True if any took it. Call before ``reset``."""
    took = False
    seen: set[int] = set()
    obj: object | None = controller
    while obj is not None and id(obj) not in seen:
        seen.add(id(obj))
        if hasattr(obj, "economizer_high_limit"):
            obj.economizer_high_limit = limit  # type: ignore[attr-defined]
            took = True
        obj = getattr(obj, "base", None)
    return took
