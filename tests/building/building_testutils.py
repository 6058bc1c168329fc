"""Helpers of the building tests (EnergyPlus runs, geometry, validation schedule, SQL)."""

from __future__ import annotations

import sqlite3
import subprocess
from pathlib import Path

import numpy as np
import psychrolib

from shared_testutils import SHARED
from vavlab.energyplus.install import binary_path, default_weather_path
from vavlab.energyplus.types import ZoneStepState, ZoneSupply

psychrolib.SetUnitSystem(psychrolib.SI)

REFERENCE_IDF = SHARED / "reference" / "RefBldgSmallOfficeNew2004_Chicago.idf"


def run_plain_energyplus(idf: Path, out_dir: Path) -> tuple[int, str]:
    """Run the plain ``energyplus`` program; return its exit code and ``eplusout.err``."""
    proc = subprocess.run(
        [str(binary_path()), "-w", str(default_weather_path()), "-d", str(out_dir), str(idf)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    err = out_dir / "eplusout.err"
    return proc.returncode, err.read_text() if err.exists() else proc.stdout + proc.stderr


def polygon_area(points: np.ndarray) -> float:
    """Area of a planar 3-D polygon (Newell's method, the 3-D shoelace formula) [m²]."""
    return 0.5 * float(np.linalg.norm(polygon_normal(points)))


def polygon_normal(points: np.ndarray) -> np.ndarray:
    """Newell normal of a polygon, length 2 × area, direction by the right-hand rule."""
    p = np.asarray(points, dtype=float)
    return np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)


def surface_vertices(fields: list[str], first: int) -> np.ndarray:
    """Vertices of a surface object whose vertex count is at field ``first``."""
    n = int(fields[first])
    values = [float(v) for v in fields[first + 1 : first + 1 + 3 * n]]
    return np.array(values).reshape(n, 3)


#: Validation supply: 0.3 kg/s per zone at 13 °C, 06:00-19:00 on weekdays.
SUPPLY_FLOW, SUPPLY_T, SUPPLY_HOURS = 0.3, 13.0, (6.0, 19.0)


def scheduled_supply(state: ZoneStepState) -> list[ZoneSupply] | None:
    """The validation schedule; humidity ratio min(zone w, w_sat(13 °C))."""
    weekday = 2 <= state.day_of_week <= 6 and not state.holiday
    start = state.hour - state.timestep_s / 3600.0  # the step covers (start, hour]
    if not (weekday and start >= SUPPLY_HOURS[0] - 1e-9 and state.hour <= SUPPLY_HOURS[1] + 1e-9):
        return None
    w_sat = psychrolib.GetSatHumRatio(SUPPLY_T, state.outdoor_pressure)
    return [ZoneSupply(SUPPLY_FLOW, SUPPLY_T, min(float(w), w_sat)) for w in state.zone_humidity_ratio]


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
    for key, _month, _day, hour, minute, day_type, value in rows:
        s = out.setdefault(key.upper(), {"hour": [], "weekday": [], "value": []})
        # EnergyPlus stamps a step by its end, hour + minute / 60 (00:05 is 0, 5; 01:00 is 1, 0).
        s["hour"].append(hour + minute / 60.0)
        s["weekday"].append(day_type not in ("Saturday", "Sunday", "Holiday"))
        s["value"].append(value)
    return {k: {n: np.asarray(v) for n, v in s.items()} for k, s in out.items()}
