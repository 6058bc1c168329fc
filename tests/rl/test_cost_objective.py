"""The cost objective of the learning reward: one step's cost at a time-of-use hour, the
running 15-min peak penalty and the settings, each checked by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vavlab.env.gym_env import hourly_price_array, second_of_year
from vavlab.env.reward import MonthlyPeak, cost_energy_term
from vavlab.errors import ConfigError
from vavlab.kpi.cost import demand_15min_kw, monthly_peaks_kw
from vavlab.rl.config import TrainConfig
from vavlab.rl.wrappers import learning_reward, reference_price
from vavlab.spec import CostSettings, RunSpec

# BOPTEST "dynamic" (ComEd time of use), summer: the constant 0.094 $/kWh with its retail
# charge 0.05158 replaced by 0.12727 (super peak 14-19 h), 0.02868 (peak 6-14, 19-22 h),
# 0.01584 (off-peak 22-6 h) $/kWh
SUPER_PEAK = 0.094 - 0.05158 + 0.12727
PEAK = 0.094 - 0.05158 + 0.02868
OFF_PEAK = 0.094 - 0.05158 + 0.01584
JULY_MEAN = (5 * SUPER_PEAK + 11 * PEAK + 8 * OFF_PEAK) / 24  # every July day alike


def _config(price: str = "dynamic", demand_charge: float = 0.0, **kw) -> TrainConfig:
    run = RunSpec(cost=CostSettings(price=price, demand_charge_usd_per_kw=demand_charge))
    return TrainConfig.from_preset("vavlab", run=run, objective="cost", **kw)


def test_the_step_price_is_that_of_its_time_of_use_hour():
    prices = hourly_price_array(RunSpec(cost=CostSettings(price="dynamic")))
    # 3 July 15:30 is in the summer super peak, 10:00 in the peak, 23:00 off-peak
    for hour, want in ((15.5, SUPER_PEAK), (10.0, PEAK), (23.0, OFF_PEAK), (13.999, PEAK)):
        assert prices[int(second_of_year(7, 3, hour) // 3600)] == pytest.approx(want, abs=1e-12)
    assert second_of_year(7, 3, 15.5) == ((181 + 2) * 24 + 15.5) * 3600  # 1 July is day 181 (0-based)


def test_cost_reward_of_one_step_by_hand():
    cfg = _config(comfort_weight=10.0)
    assert reference_price(cfg.run) == pytest.approx(JULY_MEAN, rel=1e-12)
    # a super-peak step: 2.0 kWh (1.5 fan + 0.5 chiller) at 0.16969 $/kWh, 0.5 K·h discomfort
    step = {
        "energy_fan_kWh": 1.5,
        "energy_chiller_kWh": 0.5,
        "energy_cost_usd": 2.0 * SUPER_PEAK,
        "peak_rise_kW": 0.0,
        "comfort_Kh": 0.5,
        "zat_violation": 3.0,
        "sat_violation": 0.25,
        "reward": -5.25,
    }
    want = -(2.0 * SUPER_PEAK) / JULY_MEAN - 10.0 * 0.5
    assert learning_reward(step, cfg) == pytest.approx(want, rel=1e-12)
    # the same energy off-peak is worth less than a kWh-equivalent, at super peak more
    assert (2.0 * SUPER_PEAK) / JULY_MEAN > 2.0 > (2.0 * OFF_PEAK) / JULY_MEAN
    # Eq. 2 as the learning reward: its energy term replaced, ZAT and SAT terms the same
    eq2 = TrainConfig(run=cfg.run, objective="cost")
    assert learning_reward(step, eq2) == pytest.approx(-(2.0 * SUPER_PEAK) / JULY_MEAN - 3.0 - 0.25, rel=1e-12)
    # the energy objective is untouched: -energy - weight x comfort, and Eq. 2 as recorded
    energy = TrainConfig.from_preset("vavlab", run=cfg.run, comfort_weight=10.0)
    assert learning_reward(step, energy) == pytest.approx(-2.0 - 5.0)
    assert learning_reward(step, TrainConfig(run=cfg.run)) == -5.25
    # the constant price and no demand charge: the cost objective is the energy objective
    const = _config("constant", comfort_weight=10.0)
    flat = {**step, "energy_cost_usd": 2.0 * 0.094}
    assert learning_reward(flat, const) == pytest.approx(learning_reward(flat, energy), rel=1e-12)


def test_demand_charge_penalty_on_the_running_monthly_peak_by_hand():
    # 60-s samples, clock-aligned 15-min windows: 31 July 23:00-23:15 at 10 kW, 23:15-23:30 at
    # 8 kW, 23:30-23:45 five minutes at 12 kW and ten at 15 kW (mean 14 kW), 23:45-24:00 at 6 kW,
    # then 1 August 00:00-00:15 at 5 kW
    t0 = second_of_year(7, 31, 23.0)
    powers = [10e3] * 15 + [8e3] * 15 + [12e3] * 5 + [15e3] * 10 + [6e3] * 15
    peak = MonthlyPeak()
    rises = [peak.add(t0 + 60.0 * k, 60.0, p, 7) for k, p in enumerate(powers)]
    # a window's rise comes when the next window starts: 10 kW (from 0), 0 (8 < 10), 14 - 10 = 4
    assert rises[15] == pytest.approx(10.0) and rises[30] == 0.0 and rises[45] == pytest.approx(4.0)
    assert sum(rises) == pytest.approx(14.0)  # the rises of a month add up to its peak
    aug = [peak.add(second_of_year(8, 1, 0.0) + 60.0 * k, 60.0, 5e3, 8) for k in range(15)]
    assert aug == [0.0] * 15  # closing July's 6 kW window raises nothing
    assert peak.flush() == pytest.approx(5.0)  # August's own first peak, from 0
    assert peak.peaks == pytest.approx({7: 14.0, 8: 5.0})
    assert peak.flush() == 0.0  # nothing open
    # the same monthly peaks as the KPIs compute them (vavlab.kpi.cost, from a time series)
    ends = pd.Timestamp("2017-07-31 23:01") + pd.to_timedelta(np.arange(75), unit="min")
    ts = pd.DataFrame(
        {"fan_power": powers + [5e3] * 15, "chiller_power": 0.0, "dt_s": 60.0}, index=pd.DatetimeIndex(ends)
    )
    kpi_peaks = monthly_peaks_kw(demand_15min_kw(ts))
    assert kpi_peaks.to_numpy() == pytest.approx([peak.peaks[7], peak.peaks[8]])
    # the penalty: demand charge x rise / reference price, on top of the step's energy cost
    assert cost_energy_term(0.0, 4.0, 15.0, 0.1) == pytest.approx(600.0)
    assert cost_energy_term(0.5, 4.0, 15.0, 0.1) == pytest.approx(605.0)
    cfg = _config(demand_charge=15.0, comfort_weight=10.0)
    step = {"energy_cost_usd": 0.3, "peak_rise_kW": 4.0, "comfort_Kh": 0.0, "energy_fan_kWh": 1.0}
    step["energy_chiller_kWh"] = 1.0
    assert learning_reward(step, cfg) == pytest.approx(-(0.3 + 15.0 * 4.0) / JULY_MEAN, rel=1e-12)
    with pytest.raises(ConfigError, match="reference price must be > 0"):
        cost_energy_term(1.0, 0.0, 0.0, 0.0)


def test_objective_setting_recorded_only_when_not_energy():
    assert "objective" not in TrainConfig().as_dict()  # checkpoints and stages keep their identity
    assert TrainConfig(objective="cost").as_dict()["objective"] == "cost"
    with pytest.raises(ConfigError, match="objective must be one of energy, cost, got 'price'"):
        TrainConfig(objective="price")


def test_non_residual_extended_runs_record_the_symmetric_offset_bounds():
    # the agent's [-1, 1] action maps onto -1..+1 K now: such runs get a new identity, residual
    # runs (offset = prior ± scale, inside both the old and the new bounds) keep theirs
    ext = TrainConfig(actions="extended")
    assert ext.as_dict()["zone_offset_range"] == [-1.0, 1.0]
    assert TrainConfig.from_dict(ext.as_dict()).as_dict() == ext.as_dict()
    assert "zone_offset_range" not in TrainConfig.from_preset("vavlab", actions="extended").as_dict()
    assert "zone_offset_range" not in TrainConfig().as_dict()
    old = {**ext.as_dict(), "zone_offset_range": [0.0, 1.0]}
    with pytest.raises(ConfigError, match=r"zone offset bounds \[0.0, 1.0\].*Fix: train again"):
        TrainConfig.from_dict(old)
