"""Reward of the DRL agent: the paper's Eq. 2, term by term.

R = −(E_fan + E_chiller + ZAT_violation + SAT_violation) over one control step (30 min), with

- E_fan, E_chiller: electric energy over the step [kWh];
- ZAT_violation = Σ_zones Σ_t  |T − T_set|        where T − T_set < −1,
                               (T − T_set)²      where T − T_set > 1, else 0
  (the paper's wording: note that the penalty is measured from the setpoint, not from the
  edge of the ±1 K band, so it jumps from 0 to 1 K or 1 K² at the band edge);
- SAT_violation = Σ_t min(T_sat − 12, 18 − T_sat)² where T_sat < 12 or T_sat > 18 °C
  (the square of the distance outside 12–18 °C).

"Simulation steps" t are the EnergyPlus zone steps inside the control step (the zone
temperatures change at that rate); T_sat is sampled at the same instants. The terms are added
unweighted, as in the paper.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vavlab.kpi.metrics import J_PER_KWH

#: SAT limits of the reward's SAT violation term (Eq. 2) [°C].
SAT_LIMITS = (12.0, 18.0)


def zat_violation_term(zone_temperature: np.ndarray, setpoint: float = 24.0, band: float = 1.0) -> float:
    """ZAT term of Eq. 2 summed over all given samples and zones [K or K²].

    Parameters
    ----------
    zone_temperature : array_like
        Zone temperatures [°C], any shape (samples x zones).
    setpoint : float
        Cooling setpoint T_set [°C].
    band : float
        Half width of the comfort band [K].
    """
    d = np.asarray(zone_temperature, dtype=float) - setpoint
    below = np.where(d < -band, np.abs(d), 0.0)
    above = np.where(d > band, d * d, 0.0)
    return float(below.sum() + above.sum())


def sat_violation_term(supply_air_temperature: np.ndarray, limits: tuple[float, float] = SAT_LIMITS) -> float:
    """SAT term of Eq. 2 summed over samples [K²]."""
    t = np.asarray(supply_air_temperature, dtype=float)
    low, high = limits
    dist = np.where(t < low, low - t, np.where(t > high, t - high, 0.0))
    return float(np.sum(dist * dist))


def reward(energy_fan_kwh: float, energy_chiller_kwh: float, zat_term: float, sat_term: float) -> float:
    """Eq. 2: R = −(E_fan + E_chiller + ZAT_violation + SAT_violation)."""
    return -(energy_fan_kwh + energy_chiller_kwh + zat_term + sat_term)


def operating_reward_terms(ts: pd.DataFrame, setpoint: float = 24.0) -> dict[str, float]:
    """Eq. 2 terms summed over the operating zone steps of a run's time series.

    The environment's episode sums, from the records of :func:`vavlab.env.loop.evaluate`
    (energy from the zone-step mean powers x ``dt_s``; ZAT at the end of each zone step; SAT
    of its last HVAC step), for the zone steps whose ``operating`` flag is set.

    Returns
    -------
    dict
        ``energy_fan_kWh``, ``energy_chiller_kWh``, ``zat_violation``, ``sat_violation``,
        ``reward`` (Eq. 2, the sum of the steps' rewards: every term is additive).
    """
    op = ts[ts["operating"].astype(bool)]
    fan = float((op["fan_power"] * op["dt_s"]).sum() / J_PER_KWH)
    chiller = float((op["chiller_power"] * op["dt_s"]).sum() / J_PER_KWH)
    zat = zat_violation_term(op[[c for c in op.columns if c.startswith("zat:")]].to_numpy(), setpoint)
    sat = sat_violation_term(op["supply_air_temperature"].to_numpy())
    return {
        "energy_fan_kWh": fan,
        "energy_chiller_kWh": chiller,
        "zat_violation": zat,
        "sat_violation": sat,
        "reward": reward(fan, chiller, zat, sat),
    }
