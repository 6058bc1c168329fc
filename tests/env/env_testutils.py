"""Helpers of the env tests: build and run a closed loop, read EnergyPlus's own SQL output.

Construction of controllers and systems lives here only, so an API change (e.g. controllers
made by a composition root, run settings in one object) is adapted in one place.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vavlab.control.base import Controller, ControlObservation
from vavlab.controllers import make_controller
from vavlab.env.loop import SimulationResult
from vavlab.env.run import prepare_building, simulate
from vavlab.env.system import HVACSystem, SystemConfig
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantState
from vavlab.spec import RunSpec
from vavlab.weather import OutdoorForecast, read_epw

#: The one weekday of the fast closed-loop tests: Monday 3 July 2017 (Chicago TMY3, warm).
DAY = ("07-03", "07-03")


def controller(name: str) -> Controller:
    """A baseline controller by name (``"a2006"`` or ``"g36"``)."""
    return make_controller(name)


def constant_teacher_controller(action=(8.0, 0.5, 0.7)) -> Controller:
    """A supervisory (hybrid) controller whose policy always asks for ``action`` [SWT °C, damper, valve].

    It logs its Table 3 observation at every decision (``decisions.parquet``).
    """
    from vavlab.extract import teacher_controller

    a = np.asarray(action, dtype=float)
    return teacher_controller(lambda vec: a, name="constant")


def simulate_day(ctrl: Controller, out_dir: Path, *, start: str = DAY[0], end: str = DAY[1]) -> SimulationResult:
    """``simulate`` one day (no plots): result files in ``out_dir``."""
    return simulate(ctrl, out_dir, spec=RunSpec(start=start, end=end), plots=False)


@dataclass
class LoopRun:
    """A finished closed loop: the plant design and EnergyPlus's output folder."""

    design: PlantDesign
    zones: tuple[str, ...]
    eplus_dir: Path


def run_closed_loop(
    ctrl: Controller,
    out_dir: Path,
    *,
    start: str = DAY[0],
    end: str = DAY[1],
    on_hvac_step: Callable[[HVACSystem, ControlObservation, PlantCommands, PlantState], None] | None = None,
) -> LoopRun:
    """Run ``ctrl`` on the generated small office (Chicago TMY3) and call ``on_hvac_step`` every step.

    ``on_hvac_step(system, obs, commands, state)`` sees every HVAC step, warm-up included.
    """
    wx = read_epw(None)
    model = prepare_building(RunSpec(start=start, end=end), out_dir / "model")
    system = HVACSystem(
        model.prepared.idf_path,
        wx.path,
        out_dir / "eplus",
        model.prepared.zones,
        forecast=OutdoorForecast(wx),
        config=SystemConfig(),
    )
    try:
        system.reset()
        ctrl.reset(system.design, system.dt)
        hook = None if on_hvac_step is None else (lambda o, c, s: on_hvac_step(system, o, c, s))
        system.advance(ctrl, on_hvac_step=hook)
    finally:
        system.close()
    return LoopRun(system.design, tuple(model.prepared.zones), out_dir / "eplus")


def ideal_loads_hourly(sql: Path, variable: str, zones: tuple[str, ...]) -> np.ndarray:
    """Hourly values [hours, zones] of a ``Zone Ideal Loads ...`` variable of the run period.

    Keys are ``"<ZONE> IDEAL LOADS"`` (upper case, as EnergyPlus writes them); warm-up days
    excluded.
    """
    query = """
        SELECT d.KeyValue, r.Value
        FROM ReportData r
        JOIN ReportDataDictionary d ON r.ReportDataDictionaryIndex = d.ReportDataDictionaryIndex
        JOIN Time t ON r.TimeIndex = t.TimeIndex
        WHERE d.Name = ? AND (t.WarmupFlag IS NULL OR t.WarmupFlag = 0)
          AND t.EnvironmentPeriodIndex = (SELECT MAX(EnvironmentPeriodIndex) FROM Time)
        ORDER BY r.TimeIndex"""
    with sqlite3.connect(sql) as con:
        rows = con.execute(query, (variable,)).fetchall()
    series: dict[str, list[float]] = {}
    for key, value in rows:
        series.setdefault(key.upper(), []).append(value)
    if not series:
        raise LookupError(f"no '{variable}' in {sql}")
    return np.column_stack([series[f"{z.upper()} IDEAL LOADS"] for z in zones])
