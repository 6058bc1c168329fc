"""One evaluation loop for every controller.

:func:`evaluate` runs a :class:`~vavlab.control.base.Controller` on an
:class:`~vavlab.env.system.HVACSystem` over the model's run period and returns the time series
(one record per EnergyPlus zone step, warm-up excluded) and the KPIs.

Record conventions: the index is the *end* of each zone step; powers and loads are averages
over the zone step's HVAC steps; plant states are those of the last HVAC step of the zone
step; zone temperatures (``zat:<zone>``) are EnergyPlus's at the end of the zone step.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
import pandas as pd

from vavlab.control.base import Controller, ControlObservation
from vavlab.control.schedule import StudySchedule
from vavlab.energyplus.types import ZoneStepState
from vavlab.env.system import HVACSystem
from vavlab.hvac.types import PlantCommands, PlantDesign, PlantState
from vavlab.kpi import compute_kpis
from vavlab.kpi.capacity import capacity_shares

#: PlantState fields averaged over a zone step (powers and loads); the others are sampled.
AVERAGED = (
    "fan_power",
    "chiller_power",
    "chiller_load",
    "coil_sensible_load",
    "coil_latent_load",
    "coil_total_load",
    "coil_water_side_load",
)


@dataclass
class SimulationResult:
    """Outcome of :func:`evaluate`.

    Attributes
    ----------
    timeseries : pandas.DataFrame
    kpis : dict
    design : PlantDesign
    controller : str
    wall_time_s : float
    extra : dict
        ``"capacity"``: fan/box saturation shares, the undersized flag and the zone-hours
        outside the plant's temperature range (:func:`vavlab.kpi.capacity.capacity_shares`).
    """

    timeseries: pd.DataFrame
    kpis: dict[str, float]
    design: PlantDesign
    controller: str
    wall_time_s: float
    extra: dict[str, Any] = field(default_factory=dict)


def _time_index(year: int, keys: list[tuple[int, int, int]]) -> pd.DatetimeIndex:
    """The ``time`` index of the records: ``(month, day, seconds since midnight)`` per record.

    The date at midnight plus whole seconds (hour 24 is the next midnight), as
    ``pd.Timestamp(year, month, day) + pd.Timedelta(seconds=s)`` would give, built in one
    vectorised call instead of one Timestamp per record.
    """
    if not keys:
        return pd.DatetimeIndex([], dtype="datetime64[us]", name="time")
    arr = np.array(keys, dtype=np.int64)
    months = (np.int64(year - 1970) * 12 + arr[:, 0] - 1).astype("datetime64[M]")
    days = months.astype("datetime64[D]") + (arr[:, 1] - 1).astype("timedelta64[D]")
    return pd.DatetimeIndex(days.astype("datetime64[us]") + arr[:, 2].astype("timedelta64[s]"), name="time")


class _Recorder:
    """Collects one record per zone step with little per-step overhead."""

    def __init__(self, zones: tuple[str, ...]) -> None:
        self.zones = zones
        self.rows: list[dict[str, Any]] = []
        #: ``(month, day, seconds)`` of each record's time stamp (:func:`_time_index`).
        self.times: list[tuple[int, int, int]] = []
        self.scalar_fields = [f.name for f in fields(PlantState) if f.name not in AVERAGED]
        self._array_fields: dict[str, list[str]] = {}
        self._sums = [0.0] * len(AVERAGED)
        self._n = 0

    def add_step(self, state: PlantState) -> None:
        s = self._sums
        s[0] += state.fan_power
        s[1] += state.chiller_power
        s[2] += state.chiller_load
        s[3] += state.coil_sensible_load
        s[4] += state.coil_latent_load
        s[5] += state.coil_total_load
        s[6] += state.coil_water_side_load
        self._n += 1

    def close_zone_step(self, row: dict[str, Any], state: PlantState | None) -> None:
        if state is not None:
            values = vars(state)
            for name in self.scalar_fields:
                value = values[name]
                if isinstance(value, np.ndarray):
                    cols = self._array_fields.get(name)
                    if cols is None:
                        cols = self._array_fields[name] = [f"{name}:{zone}" for zone in self.zones]
                    for col, v in zip(cols, value.tolist()):
                        row[col] = float(v)
                else:
                    row[name] = float(value)
        n = self._n
        for k, name in enumerate(AVERAGED):
            row[name] = self._sums[k] / n if n else 0.0
            self._sums[k] = 0.0
        self._n = 0
        self.rows.append(row)

    def frame(self, year: int) -> pd.DataFrame:
        """All records, indexed by ``time``."""
        ts = pd.DataFrame.from_records(self.rows)
        ts.index = _time_index(year, self.times)
        return ts


@functools.lru_cache(maxsize=64)
def _zone_columns(prefix: str, zones: tuple[str, ...]) -> tuple[str, ...]:
    """``("<prefix>:<zone>", ...)``, built once per prefix and zone tuple, not per record."""
    return tuple(f"{prefix}:{zone}" for zone in zones)


def _commands_row(row: dict[str, Any], cmd: PlantCommands, zones: tuple[str, ...]) -> None:
    row["cmd_fan_on"] = bool(cmd.fan_on)
    row["cmd_duct_sp"] = float(cmd.duct_static_pressure_setpoint)
    row["cmd_oa_damper"] = float(cmd.oa_damper)
    row["cmd_return_damper"] = float(cmd.return_damper)
    row["cmd_cooling_valve"] = float(cmd.cooling_valve)
    row["cmd_chw_setpoint"] = float(cmd.chw_supply_setpoint)
    for col, v in zip(_zone_columns("cmd_zone_flow", zones), cmd.zone_flow_setpoint):
        row[col] = float(v)


def _forecast_keys(n: int) -> tuple[str, ...]:
    return tuple(f"outdoor_forecast_{k + 1}h" for k in range(n))


_FORECAST_KEYS = _forecast_keys(24)


def _zone_step_row(
    z: ZoneStepState,
    o: ControlObservation,
    cmd: PlantCommands,
    schedule: StudySchedule,
    year: int,
    zones: tuple[str, ...],
) -> dict[str, Any]:
    """The record of a zone step that ends now: time, calendar, outdoor state, schedule flags, commands.

    The ``occupied`` / ``operating`` flags are those of the zone step's start, from the one
    schedule the controller also follows.
    """
    start_hour = z.hour - z.timestep_s / 3600.0
    row: dict[str, Any] = {
        "dt_s": z.timestep_s,
        "month": z.month,
        "day": z.day,
        "hour": z.hour,
        "day_of_week": z.day_of_week,
        "holiday": z.holiday,
        "hvac_on": bool(cmd.fan_on),
        "outdoor_drybulb": z.outdoor_drybulb,
        "outdoor_humidity_ratio": z.outdoor_humidity_ratio,
        "outdoor_pressure": z.outdoor_pressure,
        "occupied": schedule.occupied(start_hour, z.day_of_week, z.holiday),
        "operating": schedule.hvac_available(start_hour, z.day_of_week, z.holiday),
        "occupancy": o.occupancy,
    }
    forecast = o.outdoor_forecast.tolist()
    keys = _FORECAST_KEYS if len(forecast) <= len(_FORECAST_KEYS) else _forecast_keys(len(forecast))
    for key, v in zip(keys, forecast):
        row[key] = float(v)
    _commands_row(row, cmd, zones)
    return row


def evaluate(
    controller: Controller,
    system: HVACSystem,
    *,
    year: int,
    progress: bool = False,
    description: str | None = None,
) -> SimulationResult:
    """Run ``controller`` in closed loop over the whole run period.

    Parameters
    ----------
    controller : Controller
    system : HVACSystem
        Not yet reset; it is reset here and closed at the end (also on error).
    year : int
        Calendar year of the model's run period (for the time stamps).
    progress : bool
        Show a progress bar (simulated days).
    description : str, optional
        Progress bar label.
    """
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    zones = system.zones
    bar = None
    recorder = _Recorder(zones)
    pending: list[dict[str, Any]] = []  # the closed zone step waiting for its end temperatures
    try:
        system.reset()
        assert system.design is not None
        design = system.design
        controller.reset(design, system.dt)
        n_sub = system.steps_per_zone_step
        bar = tqdm(desc=description or controller.name, unit="day", disable=not progress, leave=False)
        last_day: list[tuple[int, int] | None] = [None]

        zat_keys = [(f"zat:{zone}", f"zone_w:{zone}") for zone in zones]
        ctrl_cols: dict[str, str] = {}  # info() key -> column name, built once per key

        def finish_pending(temps: np.ndarray, w: np.ndarray) -> None:
            row = pending.pop()
            for i, (k_t, k_w) in enumerate(zat_keys):
                row[k_t] = float(temps[i])
                row[k_w] = float(w[i])

        def on_hvac_step(o: ControlObservation, cmd: PlantCommands, state: PlantState) -> None:
            if o.warmup:
                return
            sub = system.substep
            if sub == 0 and pending:
                # the zone step just begun starts with the previous one's end temperatures
                finish_pending(o.zone_temperature, o.zone_humidity_ratio)
            recorder.add_step(state)
            if sub != n_sub - 1:
                return
            z = system.zone_state
            row = _zone_step_row(z, o, cmd, system.schedule, year, zones)
            recorder.times.append((z.month, z.day, round(z.hour * 3600.0)))
            for key, value in controller.info().items():
                col = ctrl_cols.get(key)
                if col is None:
                    col = ctrl_cols[key] = f"ctrl:{key}"
                row[col] = value
            recorder.close_zone_step(row, state)
            pending.append(row)
            if (z.month, z.day) != last_day[0]:
                if last_day[0] is not None:
                    bar.update(1)
                last_day[0] = (z.month, z.day)

        system.advance(controller, on_hvac_step=on_hvac_step)
        if pending:  # EnergyPlus reports no state after the last step: keep its start values
            z = system.last_zone_state
            assert z is not None
            finish_pending(z.zone_temperature, z.zone_humidity_ratio)
        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        system.close()
    ts = recorder.frame(year)
    kpis = compute_kpis(ts, zones, float(np.sum(design.floor_area)), oa_requirement_m3s=float(design.oa_design_total))
    return SimulationResult(
        timeseries=ts,
        kpis=kpis,
        design=design,
        controller=controller.name,
        wall_time_s=time.perf_counter() - t0,
        extra={"capacity": capacity_shares(ts, zones, duct_pressure_max=design.duct_pressure_max)},
    )
