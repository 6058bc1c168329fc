"""Chilled-water cooling coil: effectiveness–NTU, dry and wet (latent) operation.

Method: the "simple" coil approach of EnergyPlus ``Coil:Cooling:Water`` (EnergyPlus
Engineering Reference, "Cooling Coil: Coil:Cooling:Water", after Elmahdy & Mitalas 1977):
compute a completely dry and a completely wet analysis and keep the larger duty. The wet
analysis is Braun's enthalpy-based effectiveness model (Braun, Klein & Mitchell, "Effectiveness
models for cooling towers and cooling coils", ASHRAE Trans. 95(2), 1989): the air-side driving
potential is the moist-air enthalpy, the water is represented by the enthalpy of saturated air
at its temperature, linearised with the slope

    c_s = (h_sat(T_w,out) − h_sat(T_w,in)) / (T_w,out − T_w,in)    (iterated on T_w,out)

and UA* = 1 / (c_s / UA_w + c_p,a / UA_a) [kg/s], C*_a = ṁ_a, C*_w = ṁ_w c_p,w / c_s,
Q_wet = ε(NTU*, C*_r) · C*_min · (h_a,in − h_sat(T_w,in)). The leaving air follows the
effective-surface construction of Braun et al.: h_s,e = h_a,in − (h_a,in − h_a,out)/(1 − e^−NTU_a),
T_a,out = T_s,e + (T_a,in − T_s,e) e^−NTU_a, NTU_a = UA_a/(ṁ_a c_p,a); w_a,out from h and T.
The coil is taken as dry whenever the inlet dew point is at or below the water inlet
temperature (no surface can then be below it). Heat exchanger: counterflow (multi-row coil).

Conductances vary with flow as UA_a ∝ ṁ_a^0.8 and UA_w ∝ ṁ_w^0.85 (the exponents of the
Buildings library's ``HADryCoil``), with UA_a/UA_w = 2/3 at design (the Buildings default
``r_nominal``, "ratio between air-side and water-side convective heat transfer at nominal
condition"); fin and wall resistances are lumped into these two.

Energy closes exactly: the leaving air enthalpy is h_in − Q/ṁ_a and the leaving water
temperature T_w,in + Q/(ṁ_w c_p,w) for the same Q; a supersaturated leaving state (fog) is
replaced by saturated air of the same enthalpy. Sensible duty ṁ_a c_p(w_out) (T_in − T_out),
latent = total − sensible.

Design point (:func:`size_coil`, design choice): air at the fan nominal flow entering at
30 °C / 40 % RH (w ≈ 0.0106 kg/kg, dew point ≈ 15 °C: a hot, moderately humid mixed-air
condition), water at 6 °C and the design water flow; UA is sized so that the total duty is
the design duty (1.3 × ṁ × 1006 × 18 K ≈ 38.8 kW, as in the Buildings small office).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from vavlab.errors import ConfigError
from vavlab.hvac.psychro import (
    CP_DRY_AIR,
    CP_VAPOUR,
    H_FG0,
    P_ATM,
    _humidity_ratio_from_rh,
    _sat_hum_ratio,
    _sat_temperature_from_enthalpy,
)

#: Specific heat of chilled water [J/(kg K)] (as the Buildings library's water medium).
CP_WATER = 4184.0
#: Design air inlet of the coil sizing: dry bulb [°C] and relative humidity [-].
DESIGN_AIR_INLET = (30.0, 0.40)


def effectiveness_counterflow(ntu, cr):
    """Counterflow heat-exchanger effectiveness (ASHRAE HoF 2017 ch. 4, Table 6).

    Parameters
    ----------
    ntu : float
        Number of transfer units UA/C_min [-], >= 0.
    cr : float
        Capacity ratio C_min/C_max [0–1].

    Returns
    -------
    float
        ε [-].
    """
    if abs(1.0 - cr) < 1e-6:
        return ntu / (1.0 + ntu)
    e = math.exp(-ntu * (1.0 - cr))
    return (1.0 - e) / (1.0 - cr * e)


@dataclass(slots=True)
class CoilResult:
    """Coil operating point.

    Attributes
    ----------
    total, sensible, latent : float
        Air-side duties [W], positive = cooling.
    air_temperature_out : float
        [°C]
    air_humidity_ratio_out : float
        [kg/kg]
    water_temperature_out : float
        [°C]
    wet : bool
        True when the wet analysis gave the larger duty.
    """

    total: float
    sensible: float
    latent: float
    air_temperature_out: float
    air_humidity_ratio_out: float
    water_temperature_out: float
    wet: bool


def _h_sat(t: float, p: float) -> tuple[float, float]:
    ws = _sat_hum_ratio(t, p)
    return CP_DRY_AIR * t + ws * (H_FG0 + CP_VAPOUR * t), ws


def coil_performance(
    t_air_in: float,
    w_air_in: float,
    m_air: float,
    t_water_in: float,
    m_water: float,
    ua_air: float,
    ua_water: float,
    pressure: float = P_ATM,
) -> CoilResult:
    """Dry / wet chilled-water coil (see module docstring).

    Parameters
    ----------
    t_air_in : float
        Entering air dry bulb [°C].
    w_air_in : float
        Entering humidity ratio [kg/kg].
    m_air : float
        Dry-air mass flow [kg/s].
    t_water_in : float
        Entering chilled water [°C].
    m_water : float
        Water mass flow [kg/s].
    ua_air, ua_water : float
        Air- and water-side conductances at these flows [W/K].
    pressure : float
        Barometric pressure [Pa].

    Returns
    -------
    CoilResult
    """
    if m_air <= 0.0 or m_water <= 0.0 or ua_air <= 0.0 or ua_water <= 0.0:
        return CoilResult(0.0, 0.0, 0.0, t_air_in, w_air_in, t_water_in, False)
    cpa = CP_DRY_AIR + CP_VAPOUR * w_air_in
    ca = m_air * cpa
    cw = m_water * CP_WATER
    # Completely dry analysis (may be negative: air warmed by warmer water).
    ua = 1.0 / (1.0 / ua_air + 1.0 / ua_water)
    cmin, cmax = (ca, cw) if ca < cw else (cw, ca)
    q = effectiveness_counterflow(ua / cmin, cmin / cmax) * cmin * (t_air_in - t_water_in)
    wet = False
    h_in = CP_DRY_AIR * t_air_in + w_air_in * (H_FG0 + CP_VAPOUR * t_air_in)
    h_swi, ws_wi = _h_sat(t_water_in, pressure)
    if w_air_in > ws_wi and h_in > h_swi:
        # Completely wet analysis (Braun et al. 1989), c_s iterated on the leaving water.
        t_wo = t_water_in + max(q, 0.0) / cw + 0.5
        q_wet = 0.0
        for _ in range(4):
            h_swo, _ = _h_sat(t_wo, pressure)
            cs = (h_swo - h_swi) / (t_wo - t_water_in)
            ua_s = 1.0 / (cs / ua_water + cpa / ua_air)
            cw_s = cw / cs
            cmin_s, cmax_s = (m_air, cw_s) if m_air < cw_s else (cw_s, m_air)
            q_wet = effectiveness_counterflow(ua_s / cmin_s, cmin_s / cmax_s) * cmin_s * (h_in - h_swi)
            t_new = t_water_in + max(q_wet / cw, 0.01)
            if abs(t_new - t_wo) < 0.01:
                break
            t_wo = t_new
        if q_wet > q:
            q = q_wet
            wet = True
    h_out = h_in - q / m_air
    if wet:
        ntu_a = ua_air / ca
        ex = math.exp(-ntu_a)
        h_se = h_in - (h_in - h_out) / (1.0 - ex)
        t_se = _sat_temperature_from_enthalpy(h_se, pressure)
        t_out = t_se + (t_air_in - t_se) * ex
        w_out = (h_out - CP_DRY_AIR * t_out) / (H_FG0 + CP_VAPOUR * t_out)
        if w_out > w_air_in:  # no humidification in a cooling coil: keep h, fix w
            w_out = w_air_in
            t_out = (h_out - H_FG0 * w_out) / (CP_DRY_AIR + CP_VAPOUR * w_out)
    else:
        w_out = w_air_in
        t_out = t_air_in - q / ca
    if w_out > _sat_hum_ratio(t_out, pressure):  # fog: saturated air of the same enthalpy
        t_out = _sat_temperature_from_enthalpy(h_out, pressure)
        w_out = _sat_hum_ratio(t_out, pressure)
        # restore h exactly (the saturation inverse is converged to ~1e-5 K)
        t_out = (h_out - H_FG0 * w_out) / (CP_DRY_AIR + CP_VAPOUR * w_out)
    if w_out == w_air_in:  # no condensation: all sensible (exactly, no round-off latent)
        return CoilResult(q, q, 0.0, t_out, w_out, t_water_in + q / cw, wet)
    sensible = m_air * (CP_DRY_AIR + CP_VAPOUR * w_out) * (t_air_in - t_out)
    return CoilResult(q, sensible, q - sensible, t_out, w_out, t_water_in + q / cw, wet)


class CoolingCoil:
    """Chilled-water coil with flow-dependent conductances (see module docstring).

    Parameters
    ----------
    ua_air_design, ua_water_design : float
        Conductances at the design flows [W/K].
    m_air_design, m_water_design : float
        Design flows [kg/s].
    n_air, n_water : float
        Flow exponents of the conductances [-].
    """

    def __init__(
        self,
        ua_air_design: float,
        ua_water_design: float,
        m_air_design: float,
        m_water_design: float,
        n_air: float = 0.8,
        n_water: float = 0.85,
    ) -> None:
        if min(ua_air_design, ua_water_design, m_air_design, m_water_design) <= 0:
            raise ConfigError("coil conductances and design flows must be > 0")
        self.ua_air_design = ua_air_design
        self.ua_water_design = ua_water_design
        self.m_air_design = m_air_design
        self.m_water_design = m_water_design
        self.n_air = n_air
        self.n_water = n_water

    def conductances(self, m_air: float, m_water: float) -> tuple[float, float]:
        """(UA_a, UA_w) [W/K] at flows [kg/s]."""
        return (
            self.ua_air_design * (m_air / self.m_air_design) ** self.n_air,
            self.ua_water_design * (m_water / self.m_water_design) ** self.n_water,
        )

    def solve(
        self, t_air_in: float, w_air_in: float, m_air: float, t_water_in: float, m_water: float, pressure: float = P_ATM
    ) -> CoilResult:
        """Operating point (see :func:`coil_performance`)."""
        if m_air <= 0.0 or m_water <= 0.0:
            return CoilResult(0.0, 0.0, 0.0, t_air_in, w_air_in, t_water_in, False)
        ua_a = self.ua_air_design * (m_air / self.m_air_design) ** self.n_air
        ua_w = self.ua_water_design * (m_water / self.m_water_design) ** self.n_water
        return coil_performance(t_air_in, w_air_in, m_air, t_water_in, m_water, ua_a, ua_w, pressure)


def size_coil(
    duty: float,
    m_air: float,
    m_water: float,
    t_water_in: float,
    t_air_in: float = DESIGN_AIR_INLET[0],
    rh_air_in: float = DESIGN_AIR_INLET[1],
    ua_ratio: float = 2.0 / 3.0,
    pressure: float = P_ATM,
) -> CoolingCoil:
    """Size the coil conductances so that it delivers ``duty`` at the design point.

    Parameters
    ----------
    duty : float
        Design total duty [W].
    m_air, m_water : float
        Design air and water mass flows [kg/s].
    t_water_in : float
        Design entering water [°C].
    t_air_in, rh_air_in : float
        Design entering air dry bulb [°C] and relative humidity [-].
    ua_ratio : float
        UA_a / UA_w at design [-].
    pressure : float
        [Pa]
    """
    w_in = _humidity_ratio_from_rh(t_air_in, rh_air_in, pressure)

    def gap(ln_uaw: float) -> float:
        uaw = math.exp(ln_uaw)
        return coil_performance(t_air_in, w_in, m_air, t_water_in, m_water, ua_ratio * uaw, uaw, pressure).total - duty

    if not gap(math.log(1e7)) > 0:
        raise ConfigError(
            f"coil design duty {duty:.0f} W is not reachable with air {m_air} kg/s at "
            f"{t_air_in} °C/{rh_air_in:.0%} RH and water {m_water} kg/s at {t_water_in} °C"
        )
    uaw = math.exp(brentq(gap, math.log(1.0), math.log(1e7), xtol=1e-12))
    return CoolingCoil(ua_ratio * uaw, uaw, m_air, m_water)
