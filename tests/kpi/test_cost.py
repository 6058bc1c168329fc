"""Cost, peak-demand and emission KPIs (vavlab.kpi.cost) against hand calculations and BOPTEST's tariffs."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest

from vavlab.errors import ConfigError, InputError, InputFileError
from vavlab.kpi.cost import cost_kpis, demand_15min_kw, load_tariff, scenario_prices
from vavlab.spec import CostSettings, RunSpec


def series(start: str, powers_w: list[float], step_min: int = 5) -> pd.DataFrame:
    """Records of ``step_min`` minutes from ``start``, stamped at their end; all power on the fan."""
    end = pd.date_range(
        pd.Timestamp(start) + pd.Timedelta(minutes=step_min), periods=len(powers_w), freq=f"{step_min}min"
    )
    return pd.DataFrame(
        {"dt_s": 60.0 * step_min, "fan_power": np.asarray(powers_w, float), "chiller_power": 0.0}, index=end
    )


@pytest.fixture
def two_hours() -> pd.DataFrame:
    # Monday 2017-07-03, 13:00-15:00, 24 five-minute records: fan 1000 W throughout, chiller
    # 2000 W except 14:10-14:20 (the records ending 14:15 and 14:20) at 9000 W. Total power:
    # 3000 W, and 10000 W in those two records.
    ts = series("2017-07-03 13:00", [1000.0] * 24)
    ts["chiller_power"] = 2000.0
    ts.loc[["2017-07-03 14:15", "2017-07-03 14:20"], "chiller_power"] = 9000.0
    return ts


def test_hand_calculation_constant(two_hours):
    # Energy: 22 x 3000 W x 300 s + 2 x 10000 W x 300 s = 19.8e6 + 6.0e6 = 25.8e6 J = 7.1666667 kWh.
    # Constant price 0.094 $/kWh: 7.1666667 x 0.094 = 0.67366667 $.
    # 15-min windows (clock-aligned): 14:00-14:15 holds 3000, 3000, 10000 W -> 5333.33 W;
    # 14:15-14:30 holds 10000, 3000, 3000 W -> 5333.33 W; every other window 3000 W.
    # Peak 5.3333333 kW; demand charge 10 $/kW in July: 53.333333 $.
    # Emissions: 7.1666667 kWh x 0.341 kgCO2/kWh = 2.4438333 kgCO2.
    k = cost_kpis(two_hours, CostSettings(demand_charge_usd_per_kw=10.0))
    assert k["cost_energy"] == pytest.approx(7.1666667 * 0.094, rel=1e-7)
    assert k["peak_demand_kW"] == pytest.approx(16000.0 / 3 / 1000.0, rel=1e-12)
    assert k["cost_demand"] == pytest.approx(10.0 * 16.0 / 3, rel=1e-12)
    assert k["cost_total"] == pytest.approx(k["cost_energy"] + 160.0 / 3, rel=1e-12)
    assert k["emissions_kgCO2"] == pytest.approx(25.8e6 / 3.6e6 * 0.341, rel=1e-12)


def test_hand_calculation_dynamic(two_hours):
    # July is summer. Hour 13 (peak period): 0.094 - 0.05158 + 0.02868 = 0.0711 $/kWh,
    # energy 12 x 3000 W x 300 s = 10.8e6 J = 3 kWh -> 0.2133 $.
    # Hour 14 (super peak): 0.094 - 0.05158 + 0.12727 = 0.16969 $/kWh,
    # energy 10 x 3000 x 300 + 2 x 10000 x 300 = 15e6 J = 4.1666667 kWh -> 0.70704167 $.
    # Total 0.92034167 $; the default demand charge is 0: cost_total = cost_energy.
    k = cost_kpis(two_hours, CostSettings(price="dynamic"))
    assert k["cost_energy"] == pytest.approx(3 * 0.0711 + 15e6 / 3.6e6 * 0.16969, rel=1e-12)
    assert k["cost_demand"] == 0.0
    assert k["cost_total"] == k["cost_energy"]


def test_demand_windows_are_clock_aligned_15min(two_hours):
    # A 15-min window sliding by record (14:05-14:20: 3000, 10000, 10000 W) would give 7.667 kW,
    # hourly averages 4.1667 kW (hour 14): both differ from the aligned 5.3333 kW.
    demand = demand_15min_kw(two_hours)
    assert len(demand) == 8
    assert demand.index[0] == pd.Timestamp("2017-07-03 13:00")
    np.testing.assert_allclose(demand.to_numpy(), [3.0, 3.0, 3.0, 3.0, 16 / 3, 16 / 3, 3.0, 3.0], rtol=1e-12)


def test_demand_charge_per_calendar_month():
    # 06-30 23:45-24:00 at 2000 W (June's window), 07-01 00:00-00:15 at 6000 W (July's).
    # Charge 10 $/kW: 10 x (2 + 6) = 80 $ (the run's peak alone would give 60 $).
    ts = series("2017-06-30 23:45", [2000.0] * 3 + [6000.0] * 3)
    k = cost_kpis(ts, CostSettings(demand_charge_usd_per_kw=10.0))
    assert k["cost_demand"] == pytest.approx(80.0, rel=1e-12)
    assert k["peak_demand_kW"] == pytest.approx(6.0, rel=1e-12)


def test_records_longer_than_a_window():
    # 20-min zone steps: 00:00-00:20 at 3000 W, 00:20-00:40 at 6000 W. Windows: 00:00-00:15
    # 3000 W; 00:15-00:30 (5 min x 3000 + 10 min x 6000) / 15 min = 5000 W; 00:30-00:45 has only
    # 10 recorded minutes, all at 6000 W -> 6000 W.
    ts = series("2017-07-03 00:00", [3000.0, 6000.0], step_min=20)
    np.testing.assert_allclose(demand_15min_kw(ts).to_numpy(), [3.0, 5.0, 6.0], rtol=1e-12)


def test_scenario_prices_against_boptest_tariff():
    # BOPTEST multizone_office_simple_air documentation ("Energy Pricing") and price files:
    # constant 0.094; dynamic = 0.094 - 0.05158 + retail charge of the period; highly dynamic:
    # the file's values at t = 0 s, 3600 s and 16380000 s (hour 4550, 9 July 14:00).
    assert (scenario_prices("constant") == 0.094).all()
    dyn = scenario_prices("dynamic")
    hour = lambda m, d, h: int((pd.Timestamp(2017, m, d, h) - pd.Timestamp(2017, 1, 1)) / pd.Timedelta(hours=1))  # noqa: E731
    assert dyn[hour(1, 1, 0)] == pytest.approx(0.05871, abs=1e-12)  # winter off-peak (BOPTEST file, t=0)
    assert dyn[hour(1, 1, 15)] == pytest.approx(0.1599, abs=1e-12)  # winter super peak
    assert dyn[hour(1, 1, 6)] == pytest.approx(0.06906, abs=1e-12)  # winter peak
    assert dyn[hour(7, 15, 15)] == pytest.approx(0.16969, abs=1e-12)  # summer super peak
    assert dyn[hour(7, 15, 21)] == pytest.approx(0.0711, abs=1e-12)  # summer peak 19-22
    assert dyn[hour(7, 15, 22)] == pytest.approx(0.05826, abs=1e-12)  # summer off-peak
    assert dyn[hour(10, 1, 15)] == pytest.approx(0.1599, abs=1e-12)  # October is winter
    hd = scenario_prices("highly_dynamic")
    assert len(hd) == 8760 and list(hd.index) == list(range(8760))
    assert hd[0] == 0.05807 and hd[1] == 0.05795 and hd[4550] == 0.07711


def test_load_tariff_hours_and_timestamps(tmp_path, two_hours):
    by_hour = tmp_path / "hour.csv"
    by_hour.write_text("# my tariff\nhour,price_usd_per_kwh\n4405,0.1\n4406,0.3\n")
    # 2017-07-03 13:00 is hour (31+28+31+30+31+30+2) x 24 + 13 = 183 x 24 + 13 = 4405.
    prices = load_tariff(by_hour)
    assert prices.to_dict() == {4405: 0.1, 4406: 0.3}
    # 3 kWh x 0.1 + 4.1666667 kWh x 0.3 = 1.55 $
    assert cost_kpis(two_hours, CostSettings(price=str(by_hour)))["cost_energy"] == pytest.approx(1.55, rel=1e-12)
    stamped = tmp_path / "ts.csv"
    stamped.write_text("timestamp,price\n2019-07-03 13:00,0.1\n2019-07-03 14:00,0.3\n")
    assert load_tariff(stamped).to_dict() == {4405: 0.1, 4406: 0.3}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time,price\n0,0.1\n", "not two of hour/timestamp"),
        ("hour,price,extra\n0,0.1,1\n", "not two of hour/timestamp"),
        ("hour,price\n0,abc\n", "data row 1 ('abc') is not a finite number"),
        ("hour,price\n0,0.1\n8760,0.1\n", "hour 8760 in data row 2 is not a whole hour"),
        ("hour,price\n0,0.1\n0,0.2\n", "hour of year 0 is given twice"),
        ("timestamp,price\n2017-07-03 13:30,0.1\n", "not the start of an hour"),
        ("hour,price\n", "has no prices"),
    ],
)
def test_load_tariff_errors(tmp_path, text, message):
    path = tmp_path / "t.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=re.escape(message)):
        load_tariff(path)


def test_tariff_missing_hours_and_file(tmp_path, two_hours):
    path = tmp_path / "t.csv"
    path.write_text("hour,price\n4405,0.1\n")
    with pytest.raises(InputError, match=r"no price for hour of year 4406 \(07-03 14:00\)"):
        cost_kpis(two_hours, CostSettings(price=str(path)))
    with pytest.raises(InputFileError, match="does not exist"):
        load_tariff(tmp_path / "none.csv")


def test_cost_settings_validation_and_runspec_serialisation():
    with pytest.raises(ConfigError, match="demand_charge_usd_per_kw must be a number >= 0"):
        CostSettings(demand_charge_usd_per_kw=-1.0)
    with pytest.raises(ConfigError, match="emission_factor_kg_per_kwh"):
        CostSettings(emission_factor_kg_per_kwh="0.3")  # type: ignore[arg-type]
    # the default serialises as before the field existed (same run_spec, same hashes)
    d = RunSpec().to_dict()
    assert list(d) == [
        "start", "end", "weather", "building", "hvac_step_s", "timesteps_per_hour",
        "forecast_noise_std", "seed", "sizing", "ach",
    ]  # fmt: skip
    assert RunSpec.from_dict(d) == RunSpec()
    spec = RunSpec(cost=CostSettings(price="dynamic", demand_charge_usd_per_kw=12.5))
    back = RunSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert back == spec and back.cost.demand_charge_usd_per_kw == 12.5
