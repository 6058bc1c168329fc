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
from vavlab.building.design_loads import zone_design_cooling
from vavlab.building.trace import traced_error
from vavlab.control.base import Controller
from vavlab.control.hybrid import HybridController
from vavlab.energyplus.errors import EnergyPlusRunError
from vavlab.env.loop import SimulationResult, evaluate
from vavlab.env.observation import decision_table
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


def prepare_building(spec: RunSpec, model_dir: str | Path, *, epw: str | Path | None = None) -> StudyModel:
    """Prepare ``spec.building`` (default: the generated small office) for the run period of ``spec``.

    The generated small office takes its ``Site:Location`` from ``epw`` (the run's weather
    file; None: the Chicago O'Hare default of :func:`write_small_office`). EnergyPlus reports
    hourly only: vavlab records its own time series at every zone step.
    """
    model_dir = Path(model_dir)
    source = (
        Path(spec.building)
        if spec.building is not None
        else write_small_office(model_dir / "small_office.idf", epw=epw)
    )
    prepared = prepare_model(
        source,
        model_dir / "model.idf",
        run_period=(spec.start, spec.end),
        timesteps_per_hour=spec.timesteps_per_hour,
        output_frequency="Hourly",
    )
    return StudyModel(source, prepared)


@dataclass(frozen=True)
class PlantSizing:
    """How the run's plant was sized: the :class:`SystemConfig` fields and the record of it.

    Attributes
    ----------
    method : {"loads", "ach"}
    ach : float, optional
        Air changes per hour of every zone (``"ach"``; None: the documented 4/6 ACH rule).
    zone_design_mass_flow : tuple of float, optional
        Zone design flows from the building's loads [kg/s] (``"loads"``), in zone order.
    fan_flow_fraction : float
        Fan nominal flow / Σ zone design flows [-]: 0.7 with ``"ach"`` (system.md §5), the
        design day's coincident fraction with ``"loads"``.
    peak_sensible_load_W : tuple of float, optional
        Zone peak sensible cooling loads [W] (``"loads"``).
    design_days : tuple of str
        Cooling design days used (``"loads"``).
    """

    method: str
    ach: float | None = None
    zone_design_mass_flow: tuple[float, ...] | None = None
    fan_flow_fraction: float = 0.7
    peak_sensible_load_W: tuple[float, ...] | None = None
    design_days: tuple[str, ...] = ()

    def system_config(self, hvac_step_s: float) -> SystemConfig:
        """The closed loop's settings for this sizing."""
        return SystemConfig(
            hvac_step_s=hvac_step_s,
            ach=self.ach,
            zone_design_mass_flow=self.zone_design_mass_flow,
            fan_flow_fraction=self.fan_flow_fraction,
        )


def size_from_spec(spec: RunSpec, model: StudyModel, weather: str | Path, work_dir: str | Path) -> PlantSizing:
    """Size the plant as ``spec.sizing`` says (resolved by :attr:`RunSpec.sizing_method`).

    ``"loads"`` runs EnergyPlus zone sizing on the summer design day in ``work_dir``
    (:func:`vavlab.building.design_loads.zone_design_cooling`: design zone 24 °C, SAT 12 °C,
    sizing factor 1.2) for the zones of ``model``; the fan is sized from the coincident
    fraction of the zone design flows. ``"ach"`` uses ``spec.ach`` (None: 4/6 ACH).
    """
    if spec.sizing_method == "ach":
        return PlantSizing("ach", ach=spec.ach)
    zones = model.prepared.zones
    design = zone_design_cooling(model.source, weather, work_dir, zones=zones)
    flows = dict(zip(design.zones, design.design_mass_flow_kg_s))
    loads = dict(zip(design.zones, design.peak_sensible_load_W))
    bad = [z for z in zones if not flows.get(z, 0.0) > 0.0]
    if bad:
        raise ConfigError(
            f"the building's design-day cooling load is zero for zone(s) {', '.join(bad)}, so no "
            "air flow can be sized from loads. Fix: check those zones' gains and envelope, or use "
            "--sizing ach"
        )
    return PlantSizing(
        "loads",
        zone_design_mass_flow=tuple(flows[z] for z in zones),
        fan_flow_fraction=design.coincident_fraction,
        peak_sensible_load_W=tuple(loads[z] for z in zones),
        design_days=design.design_days,
    )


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
        model = prepare_building(spec, out / "model", epw=wx.path)
        source, prepared = model.source, model.prepared
        try:
            sizing = size_from_spec(spec, model, wx.path, out / "sizing")
        except EnergyPlusRunError as exc:  # the design-day sizing run of a user's model
            raise traced_error(exc.messages, str(exc), out / "sizing" / "model.idf", source) from None
        try:
            system = HVACSystem(
                prepared.idf_path,
                wx.path,
                out / "eplus",
                prepared.zones,
                forecast=OutdoorForecast(wx, noise_std=spec.forecast_noise_std, seed=spec.seed),
                schedule=ctrl.schedule,
                config=sizing.system_config(spec.hvac_step_s),
            )
            result = evaluate(ctrl, system, year=prepared.year, progress=progress, description=f"simulate {ctrl.name}")
        except EnergyPlusRunError as exc:
            raise traced_error(exc.messages, str(exc), prepared.idf_path, source) from None
        write_parquet_atomic(out / "timeseries.parquet", result.timeseries)
        if isinstance(ctrl, HybridController) and ctrl.decisions:
            # decision instants of a supervisory policy: Table 3 observation + action
            table = decision_table(ctrl, result.design)
            write_parquet_atomic(out / "decisions.parquet", table)
        # the plant-capacity figures and the undersized flag go with every run's KPIs
        write_json_atomic(
            out / "kpis.json", {"controller": ctrl.name, **result.kpis, "capacity": result.extra["capacity"]}
        )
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
        meta["sizing"] = asdict(sizing)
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
