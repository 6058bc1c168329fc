"""Simulate one controller over a period: model, weather, closed loop, result files.

This is what ``vavlab simulate`` runs. Outputs in ``out_dir``:

- ``timeseries.parquet``: one record per zone step (see :mod:`vavlab.env.loop`),
- ``kpis.json``: the KPIs of :mod:`vavlab.kpi`,
- ``metadata.json``: versions, inputs, seed, wall time, plant design,
- ``zone_temperatures_week.png`` and ``cumulative_energy.png``,
- ``model/``: the prepared EnergyPlus model, ``eplus/``: EnergyPlus's own output.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from vavlab.building import PreparedModel, prepare_model, write_small_office
from vavlab.building.trace import traced_error
from vavlab.control.base import Controller
from vavlab.control.hybrid import HybridController
from vavlab.energyplus.errors import EnergyPlusRunError
from vavlab.env.loop import SimulationResult, evaluate
from vavlab.env.observation import observation_names
from vavlab.env.plots import plot_cumulative_energy, plot_week_temperatures
from vavlab.env.system import HVACSystem, SystemConfig
from vavlab.errors import ConfigError
from vavlab.io.results import run_metadata, write_json_atomic, write_parquet_atomic
from vavlab.io.runfolder import run_folder
from vavlab.spec import RunSpec
from vavlab.weather import OutdoorForecast, Weather, read_epw


def check_period(weather: Weather, spec: RunSpec) -> None:
    """Check that ``weather`` covers the run period of ``spec`` (dates already valid by construction).

    Raises
    ------
    ConfigError
        A day of the period is missing from the weather file.
    """
    for day, label in zip(spec.period, (spec.start, spec.end)):
        if not weather.has_date(day.month, day.day):
            raise ConfigError(
                f"date {label} is outside the weather file {weather.path.name}. "
                "Fix: choose dates the file covers, or another weather file"
            )


@dataclass(frozen=True)
class StudyModel:
    """A prepared EnergyPlus model and where it came from."""

    source: Path
    prepared: PreparedModel


def prepare_building(spec: RunSpec, model_dir: str | Path) -> StudyModel:
    """Prepare ``spec.building`` (default: the generated small office) for the run period of ``spec``.

    EnergyPlus reports hourly only: vavlab records its own time series at every zone step.
    """
    model_dir = Path(model_dir)
    source = Path(spec.building) if spec.building is not None else write_small_office(model_dir / "small_office.idf")
    prepared = prepare_model(
        source,
        model_dir / "model.idf",
        run_period=(spec.start, spec.end),
        timesteps_per_hour=spec.timesteps_per_hour,
        output_frequency="Hourly",
    )
    return StudyModel(source, prepared)


def simulate(
    controller: Controller,
    out_dir: str | Path = "results/simulate",
    *,
    spec: RunSpec | None = None,
    controller_inputs: dict[str, Any] | None = None,
    progress: bool = False,
    plots: bool = True,
) -> SimulationResult:
    """Simulate one controller and write its result files.

    Parameters
    ----------
    controller : Controller
        The controller object (by name: :func:`vavlab.controllers.make_controller`).
    out_dir : path
        Output folder (created).
    spec : RunSpec, optional
        Period, weather, building, steps, forecast error and seed (default: ``RunSpec()``,
        July in Chicago, the generated small office); written whole into ``metadata.json``.
    controller_inputs : dict, optional
        How the controller was made (e.g. its model file), recorded in ``metadata.json``.
    progress : bool
        Show a progress bar.
    plots : bool
        Write the two PNG figures.
    """
    if not isinstance(controller, Controller):
        raise ConfigError(
            f"simulate() needs a Controller object, got {type(controller).__name__} {controller!r}. "
            "Fix: make one by name with vavlab.controllers.make_controller(name)"
        )
    spec = spec or RunSpec()
    input_files = [
        spec.building,
        spec.weather,
        *(v for v in (controller_inputs or {}).values() if isinstance(v, (str, Path))),
    ]
    with run_folder(out_dir, command=f"simulate {controller.name}", inputs=input_files) as out:
        wx = read_epw(spec.weather)
        check_period(wx, spec)
        ctrl = controller
        model = prepare_building(spec, out / "model")
        source, prepared = model.source, model.prepared
        try:
            system = HVACSystem(
                prepared.idf_path,
                wx.path,
                out / "eplus",
                prepared.zones,
                forecast=OutdoorForecast(wx, noise_std=spec.forecast_noise_std, seed=spec.seed),
                schedule=ctrl.schedule,
                config=SystemConfig(hvac_step_s=spec.hvac_step_s),
            )
            result = evaluate(ctrl, system, year=prepared.year, progress=progress, description=f"simulate {ctrl.name}")
        except EnergyPlusRunError as exc:
            raise traced_error(exc.messages, str(exc), prepared.idf_path, source) from None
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
            "controller_inputs": {k: str(v) for k, v in (controller_inputs or {}).items()},  # e.g. the model file
        }
        meta = run_metadata(inputs, seed=spec.seed)
        meta["run_spec"] = spec.to_dict()
        meta["wall_time_s"] = result.wall_time_s
        meta["design"] = asdict(result.design)
        write_json_atomic(out / "metadata.json", meta)
        if plots:
            plot_week_temperatures(
                result.timeseries,
                prepared.zones,
                out / "zone_temperatures_week.png",
                title=f"{ctrl.name}: zone temperatures and SAT, one week",
            )
            plot_cumulative_energy(
                {ctrl.name: result.timeseries},
                out / "cumulative_energy.png",
                title=f"{ctrl.name}: cumulative electric energy",
            )
    return result
