"""Economizer mixing box: outdoor and return dampers in parallel, barometric relief.

Flow paths (no return fan; the return plenum is held near ambient pressure by barometric
relief, as the Buildings G36 variant):

- outdoor path: ambient → intake louvre (fixed resistance) → OA damper → mixing plenum;
- return path: zones (≈ ambient) → return duct (fixed resistance) → return damper → plenum.

Both paths see the same pressure difference −p_mix. With c = 1/√R of each path
(Δp = R V², R = R_damper(y) + R_fixed) the flows are V_j = c_j √(−p_mix), so

    OA fraction = c_oa / (c_oa + c_ret),    Δp_mix = V² / (c_oa + c_ret)²

and the plenum drop acts upstream of the fan as one resistance 1/(c_oa + c_ret)². The
exponential damper characteristic (:mod:`vavlab.hvac.damper`) makes the OA flow a smooth,
strictly increasing function of the OA damper position, which the controllers' minimum-OA
PI loop needs.

Design choices (:func:`size_mixing_box`): each path alone, fully open, passes the fan
nominal flow with a 40 Pa drop, of which 10 Pa are the damper fully open and 30 Pa the
fixed louvre / return duct (damper authority 0.25). With both dampers fully open the drop at
nominal flow is 10 Pa.

Mixed-air state from steady mass and enthalpy balances of dry air and water (ASHRAE
HoF 2017 ch. 1, adiabatic mixing), with the ASHRAE moist-air enthalpy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from vavlab.errors import ConfigError, InputError
from vavlab.hvac.damper import DEFAULT_DAMPER, Damper, DamperCharacteristic
from vavlab.hvac.psychro import CP_DRY_AIR, CP_VAPOUR, H_FG0


def mix_air(m1, t1, w1, m2, t2, w2):
    """Adiabatic mixing of two moist-air streams.

    Parameters
    ----------
    m1, m2 : float or array
        Dry-air mass flows [kg/s], m1 + m2 > 0.
    t1, t2 : float or array
        Dry-bulb temperatures [°C].
    w1, w2 : float or array
        Humidity ratios [kg/kg].

    Returns
    -------
    (t, w) : tuple
        Mixed temperature [°C] and humidity ratio [kg/kg].
    """
    m = m1 + m2
    w = (m1 * w1 + m2 * w2) / m
    h = (
        m1 * (CP_DRY_AIR * t1 + w1 * (H_FG0 + CP_VAPOUR * t1)) + m2 * (CP_DRY_AIR * t2 + w2 * (H_FG0 + CP_VAPOUR * t2))
    ) / m
    t = (h - H_FG0 * w) / (CP_DRY_AIR + CP_VAPOUR * w)
    return t, w


def parallel_paths(r_oa, r_ret):
    """OA fraction and equivalent resistance of two parallel paths.

    Parameters
    ----------
    r_oa, r_ret : float or array
        Path resistances R [Pa/(m³/s)²], Δp = R V².

    Returns
    -------
    (fraction, r_eq) : tuple
        OA volume fraction [-] and equivalent resistance [Pa/(m³/s)²].
    """
    c_oa = 1.0 / r_oa**0.5
    c_ret = 1.0 / r_ret**0.5
    c = c_oa + c_ret
    return c_oa / c, 1.0 / (c * c)


@dataclass
class MixingBox:
    """OA and return paths, each a damper in series with a fixed resistance.

    Attributes
    ----------
    oa_damper, return_damper : Damper
    r_oa_fixed, r_ret_fixed : float
        Louvre and return-duct resistances [Pa/(m³/s)²].
    """

    oa_damper: Damper
    return_damper: Damper
    r_oa_fixed: float
    r_ret_fixed: float

    def split(self, y_oa: float, y_ret: float) -> tuple[float, float]:
        """(OA fraction [-], plenum resistance [Pa/(m³/s)²]) at damper positions [0–1]."""
        c_oa = 1.0 / math.sqrt(self.oa_damper.resistance(y_oa) + self.r_oa_fixed)
        c_ret = 1.0 / math.sqrt(self.return_damper.resistance(y_ret) + self.r_ret_fixed)
        c = c_oa + c_ret
        return c_oa / c, 1.0 / (c * c)


def size_mixing_box(
    nominal_flow: float,
    dp_damper_open: float = 10.0,
    dp_fixed: float = 30.0,
    characteristic: DamperCharacteristic = DEFAULT_DAMPER,
) -> MixingBox:
    """Mixing box whose paths each pass ``nominal_flow`` alone at ``dp_damper_open + dp_fixed``.

    Parameters
    ----------
    nominal_flow : float
        Fan nominal flow [m³/s].
    dp_damper_open : float
        Damper drop fully open at nominal flow [Pa].
    dp_fixed : float
        Louvre / return-duct drop at nominal flow [Pa].
    characteristic : DamperCharacteristic
    """
    if not (nominal_flow > 0 and dp_damper_open > 0 and dp_fixed >= 0):
        raise ConfigError(
            f"mixing box needs nominal_flow > 0, dp_damper_open > 0, dp_fixed >= 0; got "
            f"{nominal_flow}, {dp_damper_open}, {dp_fixed}"
        )
    r_fix = dp_fixed / nominal_flow**2
    return MixingBox(
        oa_damper=Damper(dp_damper_open, nominal_flow, characteristic),
        return_damper=Damper(dp_damper_open, nominal_flow, characteristic),
        r_oa_fixed=r_fix,
        r_ret_fixed=r_fix,
    )


def oa_position_for_fraction(box: MixingBox, oa_fraction: float) -> float:
    """OA damper position y (return damper at 1 − y, as A2006 and the supervisor couple them)
    at which the mixing box passes the OA fraction ``oa_fraction`` [-].

    The OA fraction c_oa / (c_oa + c_ret) of :meth:`MixingBox.split` depends on the positions
    only (not on the airflow) and rises strictly with y, so the root is unique.

    Parameters
    ----------
    box : MixingBox
    oa_fraction : float
        Wanted OA fraction [-], between the fractions at y = 0 and y = 1 (leakage bounds).

    Returns
    -------
    float
        y [0–1].
    """
    lo, hi = box.split(0.0, 1.0)[0], box.split(1.0, 0.0)[0]
    if not (lo <= oa_fraction <= hi):
        raise InputError(
            f"OA fraction {oa_fraction!r} is outside what the mixing box can pass "
            f"[{lo:.4g}, {hi:.4g}] with coupled dampers; check the outdoor-air and fan flows"
        )
    return float(brentq(lambda y: box.split(y, 1.0 - y)[0] - oa_fraction, 0.0, 1.0, xtol=1e-12))


def coupled_dampers(s: float) -> tuple[float, float]:
    """Damper positions (OA, return) = (s, 1 − s): the coupling of A2006 and the supervisor."""
    return s, 1.0 - s


def sequenced_dampers(s: float) -> tuple[float, float]:
    """Damper positions along Guideline 36's minimum-OA limit signal s [0–1]: the OA damper opens
    over the first half with the return damper open, the return damper closes over the second
    (OA minimum position and return maximum position of :mod:`vavlab.control.g36`)."""
    return min(2.0 * s, 1.0), min(1.0, 2.0 - 2.0 * s)


class OutdoorAirInverse:
    """Feed-forward of the minimum outdoor air: the damper signal at which the mixing box passes
    an outdoor airflow at a supply flow, along one damper path (:func:`coupled_dampers`,
    :func:`sequenced_dampers`).

    The box is the plant's (:func:`size_mixing_box` at the fan nominal flow). Its OA fraction
    f depends on the positions only, so the OA flow at supply flow V and signal s is f(s)·V,
    and the signal for a flow V_oa is f⁻¹(min(V_oa / V, f(1))). The inverse is tabulated once
    (f rises strictly with s; 2001 points, linear interpolation: signal error < 1e-4). Below
    5 % of the nominal flow (fan starting or off: no flow to measure yet) the supply flow is
    taken as the nominal flow.

    Parameters
    ----------
    nominal_flow : float
        Fan nominal flow [m³/s].
    path : callable
        Signal s [0–1] -> (OA damper, return damper) positions.
    """

    def __init__(self, nominal_flow: float, path: Callable[[float], tuple[float, float]] = coupled_dampers) -> None:
        box = size_mixing_box(nominal_flow)
        self.v_nominal = float(nominal_flow)
        self.signal = np.linspace(0.0, 1.0, 2001)
        self.fraction = np.array([box.split(*path(float(s)))[0] for s in self.signal])
        if not np.all(np.diff(self.fraction) > 0.0):
            raise ConfigError("the damper path must raise the mixing box's OA fraction strictly; check the path")
        self._f_max = float(self.fraction[-1])

    def __call__(self, outdoor_air_flow: float, supply_volume_flow: float) -> float:
        """Signal [0–1] that passes ``outdoor_air_flow`` [m³/s] at ``supply_volume_flow`` [m³/s]."""
        v = float(supply_volume_flow)
        if not v > 0.05 * self.v_nominal:
            v = self.v_nominal
        frac = min(float(outdoor_air_flow) / v, self._f_max)
        return float(np.interp(frac, self.fraction, self.signal))
