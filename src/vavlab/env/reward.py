"""Reward of the DRL agent: the paper's Eq. 2, term by term.

R = −(E_fan + E_chiller + ZAT_violation + SAT_violation) over one control step (30 min), with

- E_fan, E_chiller: electric energy over the step [kWh]; the heating fuel E_heating [kWh] (the
  boiler's gas, 0 in the paper's cooling season) is added beside them, so that a supervisor
  trained in winter pays for the outdoor air it heats;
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

from vavlab.errors import ConfigError
from vavlab.kpi.cost import DEMAND_WINDOW_S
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


def reward(
    energy_fan_kwh: float, energy_chiller_kwh: float, zat_term: float, sat_term: float, energy_heating_kwh: float = 0.0
) -> float:
    """Eq. 2: R = −(E_fan + E_chiller + ZAT_violation + SAT_violation), with the heating fuel
    E_heating [kWh] (the boiler's gas) beside the electric energy: 0 in the paper's cooling
    season (the same reward, bit for bit), and what the OA damper and the SWT cost in winter."""
    return -(energy_fan_kwh + energy_chiller_kwh + energy_heating_kwh + zat_term + sat_term)


def operating_reward_terms(ts: pd.DataFrame, setpoint: float = 24.0) -> dict[str, float]:
    """Eq. 2 terms summed over the operating zone steps of a run's time series.

    The environment's episode sums, from the records of :func:`vavlab.env.loop.evaluate`
    (energy from the zone-step mean powers x ``dt_s``; ZAT at the end of each zone step; SAT
    of its last HVAC step), for the zone steps whose ``operating`` flag is set.

    Returns
    -------
    dict
        ``energy_fan_kWh``, ``energy_chiller_kWh``, ``energy_heating_kWh``, ``zat_violation``,
        ``sat_violation``, ``reward`` (Eq. 2, the sum of the steps' rewards: every term is additive).
    """
    op = ts[ts["operating"].astype(bool)]
    fan = float((op["fan_power"] * op["dt_s"]).sum() / J_PER_KWH)
    chiller = float((op["chiller_power"] * op["dt_s"]).sum() / J_PER_KWH)
    heating = float((op["boiler_fuel_power"] * op["dt_s"]).sum() / J_PER_KWH) if "boiler_fuel_power" in op else 0.0
    zat = zat_violation_term(op[[c for c in op.columns if c.startswith("zat:")]].to_numpy(), setpoint)
    sat = sat_violation_term(op["supply_air_temperature"].to_numpy())
    return {
        "energy_fan_kWh": fan,
        "energy_chiller_kWh": chiller,
        "energy_heating_kWh": heating,
        "zat_violation": zat,
        "sat_violation": sat,
        "reward": reward(fan, chiller, zat, sat, heating),
    }


class MonthlyPeak:
    """Running peak of each calendar month's clock-aligned 15-min average electric demand [kW].

    The demand of the cost objective's peak penalty (:func:`cost_energy_term`). Samples are
    added in time order (:meth:`add`: start [s of the year], length [s], mean power [W],
    month); a sample counts in the window its start lies in (HVAC steps that divide 15 min,
    such as the default 60 s, fill windows exactly). A window's average is its energy over its
    recorded time, as in :func:`vavlab.kpi.cost.demand_15min_kw`; when a window is closed (a
    sample of a later window arrives, or :meth:`flush`) and its average exceeds the month's
    running peak, the peak rises and :meth:`add` / :meth:`flush` return the rise [kW]. The
    rises of a month add up to its peak, so demand charge × the rises of an episode is the
    demand charge of the windows it recorded.
    """

    def __init__(self, window_s: float = float(DEMAND_WINDOW_S)) -> None:
        self.window_s = float(window_s)
        self.peaks: dict[int, float] = {}
        self._window: int | None = None
        self._month = 0
        self._energy_j = 0.0
        self._time_s = 0.0

    def add(self, start_s: float, dt_s: float, power_w: float, month: int) -> float:
        """Add one sample; the rise of the month's peak [kW] of the window it closes (0: none)."""
        window = int(start_s // self.window_s)
        rise = self.flush() if window != self._window else 0.0
        if self._window is None:
            self._window, self._month = window, int(month)
        self._energy_j += float(power_w) * float(dt_s)
        self._time_s += float(dt_s)
        return rise

    def flush(self) -> float:
        """Close the open window (if any); the rise of its month's peak [kW]."""
        if self._window is None or self._time_s <= 0.0:
            self._window = None
            return 0.0
        demand_kw = self._energy_j / self._time_s / 1000.0
        old = self.peaks.get(self._month, 0.0)
        self._window, self._energy_j, self._time_s = None, 0.0, 0.0
        if demand_kw > old:
            self.peaks[self._month] = demand_kw
            return demand_kw - old
        return 0.0


def cost_energy_term(
    energy_cost_usd: float, peak_rise_kw: float, demand_charge_usd_per_kw: float, reference_price: float
) -> float:
    """The energy term of a reward under the cost objective [kWh-equivalent].

    (step's energy cost [$] + demand charge [$/kW] × the step's rise of the running monthly
    15-min peak [kW], :class:`MonthlyPeak`) / ``reference_price`` [$/kWh].

    Energy × the price of its hour replaces the step's energy; the demand charge, a charge on
    the month's peak rather than on any one step, is charged to the steps that raise the
    running peak, by the rise (so an episode's penalties add up to the month's demand charge,
    and a step that stays below the peak so far costs nothing more). Dividing by the reference
    price (:func:`vavlab.rl.wrappers.reference_price`: the mean price over the run's hours)
    keeps the term in kWh, so the comfort weights and reward scales tuned for the energy
    objective keep their meaning: with the constant price and no demand charge the term is the
    step's energy.
    """
    if not reference_price > 0:
        raise ConfigError(f"the reference price must be > 0 $/kWh, got {reference_price}")
    return (float(energy_cost_usd) + float(demand_charge_usd_per_kw) * float(peak_rise_kw)) / float(reference_price)
