"""Simulate one controller over a period: model, weather, closed loop, result files.

This is what ``vavlab simulate`` runs. Outputs in ``out_dir``:

- ``timeseries.parquet``: one record per zone step (see :mod:`vavlab.env.loop`),
- ``kpis.json``: the KPIs of :mod:`vavlab.kpi`,
- ``metadata.json``: versions, inputs, seed, wall time, plant design,
- ``zone_temperatures_week.png`` and ``cumulative_energy.png``,
- ``model/``: the prepared EnergyPlus model, ``eplus/``: EnergyPlus's own output.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from vavlab.building import PreparedModel, prepare_model, write_small_office
from vavlab.control.registry import make_controller
from vavlab.control.base import Controller
from vavlab.control.hybrid import HybridController
from vavlab.env.loop import SimulationResult, evaluate
from vavlab.env.observation import observation_names
from vavlab.env.system import HVACSystem, SystemConfig
from vavlab.io.results import run_metadata, write_json_atomic, write_parquet_atomic
from vavlab.report.plots import plot_cumulative_energy, plot_week_temperatures
from vavlab.weather import OutdoorForecast, Weather, read_epw

_DATE = re.compile(r"^(\d{2})-(\d{2})$")


def parse_date(text: str, what: str) -> tuple[int, int]:
    """Parse ``MM-DD`` into (month, day) with a clear error."""
    m = _DATE.match(text.strip())
    if not m:
        raise ValueError(f"{what} date '{text}' is not in MM-DD form. Fix: e.g. --{what} 07-01")
    month, day = int(m.group(1)), int(m.group(2))
    days = (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)
    if not (1 <= month <= 12 and 1 <= day <= days[month - 1]):
        raise ValueError(f"{what} date '{text}' is not a calendar date (month 1–12, day within the month)")
    return month, day


def check_period(weather: Weather, start: str, end: str) -> tuple[tuple[int, int], tuple[int, int]]:
    """Validate a run period against a weather file."""
    s, e = parse_date(start, "start"), parse_date(end, "end")
    if e < s:
        raise ValueError(f"end date {end} is before start date {start}. Fix: give --end on or after --start")
    for (month, day), label in ((s, start), (e, end)):
        if not weather.has_date(month, day):
            raise ValueError(
                f"date {label} is outside the weather file {weather.path.name}. "
                "Fix: choose dates the file covers, or another weather file"
            )
    return s, e


@dataclass(frozen=True)
class StudyModel:
    """A prepared EnergyPlus model and where it came from."""

    source: Path
    prepared: PreparedModel


def prepare_building(
    building: str | Path | None, model_dir: str | Path, start: str, end: str, timesteps_per_hour: int = 12
) -> StudyModel:
    """Prepare ``building`` (default: the generated small office) for a run from ``start`` to ``end``.

    EnergyPlus reports hourly only: vavlab records its own time series at every zone step.
    """
    model_dir = Path(model_dir)
    source = Path(building) if building is not None else write_small_office(model_dir / "small_office.idf")
    prepared = prepare_model(source, model_dir / "model.idf", run_period=(start, end),
                             timesteps_per_hour=timesteps_per_hour, output_frequency="Hourly")
    return StudyModel(source, prepared)


def simulate(
    controller: str | Controller = "a2006",
    out_dir: str | Path = "results/simulate",
    *,
    weather: str | Path | None = None,
    building: str | Path | None = None,
    start: str = "07-01",
    end: str = "07-31",
    hvac_step_s: float = 60.0,
    timesteps_per_hour: int = 12,
    forecast_noise_std: float = 0.0,
    seed: int = 0,
    controller_kwargs: dict[str, Any] | None = None,
    progress: bool = False,
    plots: bool = True,
) -> SimulationResult:
    """Simulate one controller and write its result files.

    Parameters
    ----------
    controller : str or Controller
        ``"a2006"``, ``"g36"`` (more with later layers) or a Controller instance.
    out_dir : path
        Output folder (created).
    weather : path, optional
        EPW file; default Chicago O'Hare TMY3.
    building : path, optional
        A user's EnergyPlus model (prepared by :func:`vavlab.building.prepare_model`);
        default: the generated DOE small office.
    start, end : str
        Run period ``MM-DD`` (inclusive).
    hvac_step_s : float
        Plant/controller step [s].
    timesteps_per_hour : int
        EnergyPlus zone steps per hour.
    forecast_noise_std : float
        Outdoor temperature forecast error at 1 h [K] (0 = perfect).
    seed : int
        Seed for every random generator of the run.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    wx = read_epw(weather)
    check_period(wx, start, end)
    ctrl = make_controller(controller, **(controller_kwargs or {})) if isinstance(controller, str) else controller
    model = prepare_building(building, out / "model", start, end, timesteps_per_hour)
    source, prepared = model.source, model.prepared
    system = HVACSystem(
        prepared.idf_path,
        wx.path,
        out / "eplus",
        prepared.zones,
        forecast=OutdoorForecast(wx, noise_std=forecast_noise_std, seed=seed),
        config=SystemConfig(hvac_step_s=hvac_step_s),
    )
    result = evaluate(ctrl, system, year=prepared.year, progress=progress, description=f"simulate {ctrl.name}")
    write_parquet_atomic(out / "timeseries.parquet", result.timeseries)
    if isinstance(ctrl, HybridController) and ctrl.decisions:
        # decision instants of a supervisory policy: Table 3 observation + action
        table = ctrl.decision_table(observation_names(result.design))
        write_parquet_atomic(out / "decisions.parquet", table)
    write_json_atomic(out / "kpis.json", {"controller": ctrl.name, **result.kpis})
    inputs = {
        "controller": ctrl.name,
        "weather": str(wx.path),
        "building": str(source),
        "start": start,
        "end": end,
        "hvac_step_s": hvac_step_s,
        "timesteps_per_hour": timesteps_per_hour,
        "forecast_noise_std": forecast_noise_std,
        "controller_kwargs": {k: str(v) for k, v in (controller_kwargs or {}).items()},  # e.g. the model file
    }
    meta = run_metadata(inputs, seed=seed)
    meta["wall_time_s"] = result.wall_time_s
    meta["design"] = asdict(result.design)
    write_json_atomic(out / "metadata.json", meta)
    if plots:
        plot_week_temperatures(result.timeseries, prepared.zones, out / "zone_temperatures_week.png",
                               title=f"{ctrl.name}: zone temperatures and SAT, one week")
        plot_cumulative_energy({ctrl.name: result.timeseries}, out / "cumulative_energy.png",
                               title=f"{ctrl.name}: cumulative electric energy")
    return result
