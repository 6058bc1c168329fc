"""The held-out cost table and the one-day cost figure, from a hand-made protocol folder.

The protocol's table has no cost columns (as `vavlab protocol` writes it): the costs come from
each trial's ``sim/kpis.json``. Expected values are computed by hand from the numbers below.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.kpi.comfort import ComfortBounds
from vavlab.protocol.summary import add_paired, summary_table
from vavlab.report import build
from vavlab.report.figures import peak_demand_day
from vavlab.report.heldout import cost_day_trials, cost_table, load_heldout

#: cost_total [$] per learned seed on "august"; median 205 (seed 2), range 200–210.
SEED_COST = {0: 210.0, 1: 200.0, 2: 205.0}
BASE_COST = {"g36": 250.0, "search": 208.0, "a2006": 260.0}
DAYS = 2


def _series(peak_kw: float, peak_day: int) -> pd.DataFrame:
    """Two days of 15-min records: 3 kW from 06:00 to 19:00, ``peak_kw`` at 14:00–14:15 of ``peak_day``
    (1 or 2); 24 °C zones."""
    index = pd.date_range("2017-08-01 00:15", periods=DAYS * 96, freq="15min")
    start = index - pd.Timedelta(minutes=15)
    hours = start.hour + start.minute / 60.0
    power = np.where((hours >= 6) & (hours < 19), 3000.0, 0.0)
    power[(start.day == peak_day) & (hours == 14.0)] = peak_kw * 1000.0
    return pd.DataFrame(
        {
            "dt_s": 900.0,
            "fan_power": 0.1 * power,
            "chiller_power": 0.9 * power,
            "zat:A": 24.0,
            "zat:B": 24.5,
        },
        index=index,
    )


def _protocol(folder):
    rows, daily = [], {}

    def add(tid, kind, row, seed, cost):
        rows.append(
            {
                "trial_id": tid,
                "kind": kind,
                "row": row,
                "period": "august",
                "seed": seed,
                "checkpoint": 3 if kind == "test" else None,
                "selected": False,
                "status": "done",
                "error": None,
                "energy_total_kWh": 4.0 * cost,
                "energy_fan_kWh": 0.4 * cost,
                "energy_chiller_kWh": 3.6 * cost,
                "zat_violation_degC": 0.6 if seed == 0 else 0.0,  # seed 0 outside the 0.5 °C·h bound
                "zat_violation_operating_degC": 0.0,
                "tdis_Kh_per_zone": 0.0,
                "ventilation_deficit_share": 0.0,
            }
        )
        daily[tid] = {f"08-{d:02d}": 4.0 * cost / DAYS for d in range(1, DAYS + 1)}
        sim = folder / "trials" / tid / "sim"
        sim.mkdir(parents=True)
        kpis = {
            "cost_total": cost,
            "cost_energy": 0.6 * cost,
            "cost_demand": 0.4 * cost,
            "peak_demand_kW": cost / 20.0,
            "emissions_kgCO2": 1.0,
        }
        (sim / "kpis.json").write_text(json.dumps(kpis))
        cost_spec = {"price": "dynamic", "demand_charge_usd_per_kw": 10.0, "emission_factor_kg_per_kwh": 0.341}
        meta = {"run_spec": {"start": "08-01", "end": "08-02", "cost": cost_spec}}
        (sim / "metadata.json").write_text(json.dumps(meta))
        # G36's peak lies on the second day; the others' on the first
        _series(cost / 20.0, 2 if row == "g36" else 1).to_parquet(sim / "timeseries.parquet")

    for s, c in SEED_COST.items():
        add(f"test-august-{s}", "test", "vavlab", s, c)
    for name, c in BASE_COST.items():
        add(f"base-august-{name}", "baseline", name, None, c)
    table = pd.DataFrame(rows)
    for c in ("seed", "checkpoint"):
        table[c] = table[c].astype("Int64")
    table = add_paired(table, daily, "g36")
    summary = summary_table(
        table, daily, presets=["vavlab"], baselines=list(BASE_COST), periods=["august"], comfort=ComfortBounds()
    )
    table.to_parquet(folder / "protocol.parquet")
    summary.to_parquet(folder / "summary.parquet")
    return folder


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    return load_heldout(_protocol(tmp_path_factory.mktemp("proto")), required=True)


def test_cost_table_medians_and_changes_by_hand(held):
    t = cost_table(held).set_index("controller")
    learned = t.loc["DRL vavlab preset"]
    assert learned["seeds"] == 3
    assert learned["cost median [min–max] [$]"] == "205.00 [200.00–210.00]"
    assert learned["energy / demand [$]"] == "123.00 / 82.00"  # 0.6 and 0.4 of the median 205
    assert learned["peak [kW]"] == "10.25"  # median of 210/20, 200/20, 205/20
    assert learned["vs G36 [%]"] == "-18.0"  # (205 - 250) / 250
    assert learned["vs search [%]"] == "-1.4"  # (205 - 208) / 208 = -1.44 %
    assert learned["in bounds"] == "2/3"  # seed 0 has 0.6 °C·h
    assert t.loc["A2006", "vs G36 [%]"] == "+4.0"  # (260 - 250) / 250
    assert t.loc["G36", "vs G36 [%]"] == "–"
    assert t.loc["G36", "vs search [%]"] == "+20.2"  # (250 - 208) / 208 = 20.19 %


def test_cost_table_absent_without_prices(tmp_path):
    folder = _protocol(tmp_path / "p")
    for kpis in folder.glob("trials/*/sim/kpis.json"):
        kpis.write_text("{}")
    assert cost_table(load_heldout(folder, required=True)) is None


def test_cost_day_runs_and_peak_day(held, tmp_path):
    runs = cost_day_trials(held, "august")
    assert list(runs) == ["G36", "Search (CMA-ES rule)", "DRL vavlab preset (seed 2, median cost)"]
    assert runs["DRL vavlab preset (seed 2, median cost)"].parent.name == "test-august-2"
    g36 = pd.read_parquet(runs["G36"] / "timeseries.parquet")
    assert peak_demand_day(g36) == pd.Timestamp("2017-08-02")
    figs = build._cost_day_figures(held, tmp_path)
    assert list(figs) == ["cost_day:august"]
    assert figs["cost_day:august"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
