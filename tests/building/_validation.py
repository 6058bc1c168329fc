"""Helpers of the validation test: the ideal-loads schedule and SQL output readers."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import psychrolib

from vavlab.energyplus.types import ZoneStepState, ZoneSupply

psychrolib.SetUnitSystem(psychrolib.SI)

#: Validation supply: 0.3 kg/s per zone at 13 °C, 06:00-19:00 on weekdays.
SUPPLY_FLOW, SUPPLY_T, SUPPLY_HOURS = 0.3, 13.0, (6.0, 19.0)


def scheduled_supply(state: ZoneStepState) -> list[ZoneSupply] | None:
    """The validation schedule; humidity ratio min(zone w, w_sat(13 °C))."""
    weekday = 2 <= state.day_of_week <= 6 and not state.holiday
    start = state.hour - state.timestep_s / 3600.0  # the step covers (start, hour]
    if not (weekday and start >= SUPPLY_HOURS[0] - 1e-9 and state.hour <= SUPPLY_HOURS[1] + 1e-9):
        return None
    w_sat = psychrolib.GetSatHumRatio(SUPPLY_T, state.outdoor_pressure)
    return [ZoneSupply(SUPPLY_FLOW, SUPPLY_T, min(float(w), w_sat))
            for w in state.zone_humidity_ratio]


def read_series(sql: Path, variable: str) -> dict[str, dict[str, np.ndarray]]:
    """Run-period values of ``variable`` per key (upper case) with their time stamps."""
    query = """
        SELECT d.KeyValue, t.Month, t.Day, t.Hour, t.Minute, t.DayType, r.Value
        FROM ReportData r
        JOIN ReportDataDictionary d ON r.ReportDataDictionaryIndex = d.ReportDataDictionaryIndex
        JOIN Time t ON r.TimeIndex = t.TimeIndex
        WHERE d.Name = ? AND (t.WarmupFlag IS NULL OR t.WarmupFlag = 0)
          AND t.EnvironmentPeriodIndex = (SELECT MAX(EnvironmentPeriodIndex) FROM Time)
        ORDER BY r.TimeIndex"""
    with sqlite3.connect(sql) as con:
        rows = con.execute(query, (variable,)).fetchall()
    out: dict[str, dict[str, list]] = {}
    for key, month, day, hour, minute, day_type, value in rows:
        s = out.setdefault(key.upper(), {"hour": [], "weekday": [], "value": []})
        # EnergyPlus stamps a step by its end, hour + minute / 60 (00:05 is 0, 5; 01:00 is 1, 0).
        s["hour"].append(hour + minute / 60.0)
        s["weekday"].append(day_type not in ("Saturday", "Sunday", "Holiday"))
        s["value"].append(value)
    return {k: {n: np.asarray(v) for n, v in s.items()} for k, s in out.items()}
