"""``vavlab simulate --price/--demand-charge``: every run's kpis.json carries the cost KPIs,
consistent with its own energy and time series."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from vavlab.cli import main
from vavlab.kpi.cost import COST_KPIS
from vavlab.spec import RunSpec


def test_one_day_simulate_cost_kpis(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["simulate", "--start", "07-03", "--end", "07-03", "--price", "dynamic", "--demand-charge", "15"]
    assert main([*args, "--quiet", "--out", str(out)]) == 0
    kpis = json.loads((out / "kpis.json").read_text())
    assert set(COST_KPIS) <= set(kpis)
    # emissions = energy_total_kWh x BOPTEST's 0.341 kgCO2/kWh
    assert kpis["emissions_kgCO2"] == pytest.approx(kpis["energy_total_kWh"] * 0.341, abs=1e-9)
    # one month (July) charged: 15 $/kW x the day's peak 15-min demand
    assert kpis["cost_demand"] == pytest.approx(15.0 * kpis["peak_demand_kW"], rel=1e-12)
    assert kpis["cost_total"] == pytest.approx(kpis["cost_energy"] + kpis["cost_demand"], rel=1e-12)
    # independent check from the written time series: 5-min records, three to a 15-min window;
    # each hour priced by BOPTEST's summer time of use (0.04242 $/kWh + the retail charge).
    ts = pd.read_parquet(out / "timeseries.parquet")
    power = ts["fan_power"] + ts["chiller_power"]
    start = ts.index - pd.to_timedelta(ts["dt_s"].to_numpy(), unit="s")
    peak = power.groupby(start.floor("15min")).mean().max() / 1000.0
    assert kpis["peak_demand_kW"] == pytest.approx(peak, rel=1e-9)
    retail = [0.12727 if 14 <= h < 19 else 0.02868 if 6 <= h < 22 else 0.01584 for h in start.hour]
    energy_kwh = power * ts["dt_s"] / 3.6e6
    assert kpis["cost_energy"] == pytest.approx(
        float((energy_kwh * (0.04242 + pd.Series(retail, index=ts.index))).sum()), rel=1e-9
    )
    assert kpis["energy_total_kWh"] > 0 and kpis["peak_demand_kW"] > 0
    meta = json.loads((out / "metadata.json").read_text())
    assert RunSpec.from_dict(meta["run_spec"]).cost.demand_charge_usd_per_kw == 15.0


def test_price_not_a_scenario_or_file(tmp_path, capsys):
    assert main(["simulate", "--price", "cheap", "--quiet", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--price 'cheap' is neither one of constant, dynamic, highly_dynamic nor an existing CSV file" in err


def test_bad_tariff_fails_before_the_run(tmp_path, capsys):
    bad = tmp_path / "tariff.csv"
    bad.write_text("hour,price\n0,abc\n")
    args = ["simulate", "--start", "07-03", "--end", "07-03", "--price", str(bad), "--quiet"]
    assert main([*args, "--out", str(tmp_path / "o")]) == 2
    assert "is not a finite number" in capsys.readouterr().err
    assert not (tmp_path / "o" / "eplus").exists()
