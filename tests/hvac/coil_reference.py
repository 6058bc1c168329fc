"""An independent hand calculation of a chilled-water coil, for the coil tests.

Written from the textbooks, not from :mod:`vavlab.hvac.coil`, with psychrolib (ASHRAE
Handbook—Fundamentals 2017, ch. 1) for every psychrometric property:

- dry coil: sensible ε-NTU of a counterflow exchanger, ε = (1 − e^{−NTU(1−C_r)}) /
  (1 − C_r e^{−NTU(1−C_r)}), UA = (1/UA_a + 1/UA_w)^{-1} (ASHRAE HoF 2017 ch. 4, Table 6;
  Incropera & DeWitt, *Fundamentals of Heat and Mass Transfer*, §11.4);
- wet coil: Braun's enthalpy effectiveness (Braun, Klein & Mitchell, "Effectiveness models for
  cooling towers and cooling coils", ASHRAE Trans. 95(2), 1989): the same ε-NTU relation on
  enthalpy with the saturated-air specific heat c_s = Δh_sat/ΔT_w over the water's range,
  solved here to convergence (fixed point on the leaving water temperature, 1e-6 K);
- leaving air of a wet coil: the bypass-factor construction (ASHRAE Handbook—HVAC Systems and
  Equipment 2020, ch. 23 "Air-cooling and dehumidifying coils"; Carrier's apparatus dew
  point): the leaving state lies on the straight line (in h and T) from the entering state to
  the saturated effective surface (apparatus dew point) state, with bypass factor
  BF = e^{−NTU_a}, NTU_a = UA_a / (ṁ_a c_p,a);
- the coil runs wet when that gives the larger duty (Elmahdy & Mitalas 1977, as EnergyPlus's
  ``Coil:Cooling:Water`` "simple" model);
- a leaving state above saturation (fog) is saturated air of the same enthalpy (HoF ch. 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import psychrolib
from scipy.optimize import brentq

psychrolib.SetUnitSystem(psychrolib.SI)
CP_W = 4184.0  # chilled water [J/(kg K)]


@dataclass(frozen=True)
class HandCoil:
    total: float  # [W]
    t_out: float  # [°C]
    w_out: float  # [kg/kg]
    t_water_out: float  # [°C]
    wet: bool
    bypass_factor: float  # e^{-NTU_a} [-]
    apparatus_dew_point: float  # [°C] (wet coil; NaN when dry)


def _eps_counterflow(ntu: float, cr: float) -> float:
    if cr > 1.0 - 1e-9:
        return ntu / (1.0 + ntu)
    x = math.exp(-ntu * (1.0 - cr))
    return (1.0 - x) / (1.0 - cr * x)


def _cp_air(t: float, w: float) -> float:
    """Moist-air specific heat per kg dry air from psychrolib enthalpies (central difference)."""
    return psychrolib.GetMoistAirEnthalpy(t + 0.5, w) - psychrolib.GetMoistAirEnthalpy(t - 0.5, w)


def _t_sat_of_h(h: float, p: float) -> float:
    return brentq(lambda t: psychrolib.GetSatAirEnthalpy(t, p) - h, -20.0, 60.0, xtol=1e-9)


def hand_coil(
    t_in: float, w_in: float, m_a: float, t_w_in: float, m_w: float, ua_a: float, ua_w: float, p: float = 101325.0
) -> HandCoil:
    """Coil leaving state by hand (module docstring). Flows [kg/s], UA [W/K], T [°C], w [kg/kg]."""
    cpa = _cp_air(t_in, w_in)
    c_a, c_w = m_a * cpa, m_w * CP_W
    c_min, c_max = min(c_a, c_w), max(c_a, c_w)
    ua = 1.0 / (1.0 / ua_a + 1.0 / ua_w)
    q_dry = _eps_counterflow(ua / c_min, c_min / c_max) * c_min * (t_in - t_w_in)
    bf = math.exp(-ua_a / c_a)
    h_in = psychrolib.GetMoistAirEnthalpy(t_in, w_in)
    h_s_in = psychrolib.GetSatAirEnthalpy(t_w_in, p)
    q_wet = -math.inf
    if w_in > psychrolib.GetSatHumRatio(t_w_in, p):
        t_w_out = t_w_in + 3.0
        for _ in range(200):
            c_s = (psychrolib.GetSatAirEnthalpy(t_w_out, p) - h_s_in) / (t_w_out - t_w_in)
            ua_star = 1.0 / (c_s / ua_w + cpa / ua_a)  # [kg/s]
            m_w_star = c_w / c_s
            m_min, m_max = min(m_a, m_w_star), max(m_a, m_w_star)
            q_wet = _eps_counterflow(ua_star / m_min, m_min / m_max) * m_min * (h_in - h_s_in)
            new = t_w_in + max(q_wet, 1e-3) / c_w
            if abs(new - t_w_out) < 1e-6:
                break
            t_w_out = new
    if q_wet > q_dry:
        h_out = h_in - q_wet / m_a
        h_adp = h_in - (h_in - h_out) / (1.0 - bf)  # the line through the ADP, BF = e^{-NTU_a}
        adp = _t_sat_of_h(h_adp, p)
        t_out = adp + bf * (t_in - adp)
        w_out = psychrolib.GetHumRatioFromEnthalpyAndTDryBulb(h_out, t_out)
        return HandCoil(q_wet, t_out, w_out, t_w_in + q_wet / c_w, True, bf, adp)
    t_out, w_out = t_in - q_dry / c_a, w_in
    if w_out > psychrolib.GetSatHumRatio(t_out, p):  # fog: saturated at the same enthalpy
        t_out = _t_sat_of_h(h_in - q_dry / m_a, p)
        w_out = psychrolib.GetSatHumRatio(t_out, p)
    return HandCoil(q_dry, t_out, w_out, t_w_in + q_dry / c_w, False, bf, math.nan)
