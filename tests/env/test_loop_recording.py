"""The loop's records: the vectorised time index and the column-wise recorder give what pandas
builds record by record."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from env_testutils import controller, run_closed_loop

from vavlab.control.base import Controller, ControlObservation
from vavlab.env.record import AVERAGED, ZoneStepRecorder, time_index
from vavlab.hvac.types import PlantState


def test_time_index_matches_timestamp_arithmetic():
    # reference: one pandas Timestamp per record (the loop's former per-step construction)
    keys = [(7, 1, 300), (7, 1, 86400), (7, 31, 86400), (2, 28, 3600), (12, 31, 86400), (1, 1, 0)]
    ref = [pd.Timestamp(year=2006, month=m, day=d) + pd.Timedelta(seconds=s) for m, d, s in keys]
    idx = time_index(2006, keys)
    assert list(idx) == ref
    assert idx.name == "time"
    assert idx.dtype == pd.DatetimeIndex(ref).dtype
    assert str(idx[2]) == "2006-08-01 00:00:00"  # hour 24 of 31 July is 1 August, midnight
    assert len(time_index(2006, [])) == 0


class _VaryingInfo(Controller):
    """A2006, whose ``info()`` gains a key in the afternoon and loses one at night, so that
    the recorder's padding of names missing from some records is exercised."""

    name = "a2006_varying_info"

    def __init__(self) -> None:
        self.inner = controller("a2006")
        self.hour = 0.0

    def reset(self, design, dt):
        self.inner.reset(design, dt)

    def predict(self, obs):
        self.hour = obs.hour
        return self.inner.predict(obs)

    def info(self):
        info = dict(self.inner.info())
        if self.hour >= 13.0:
            info["late"] = self.hour
        if self.hour < 5.0:
            info.pop(next(iter(info)))
        return info


def _reference_rows(system, ctrl, rows, state_of):
    """The record of each zone step as one dict, built the plain way (the reference)."""
    sched = system.schedule
    n_sub = system.steps_per_zone_step
    zones = system.zones

    def hook(_system, o, cmd, s):
        if o.warmup:
            return
        sub = system.substep
        if sub == 0 and state_of["pending"] is not None:
            row = state_of["pending"]
            for i, zone in enumerate(zones):
                row[f"zat:{zone}"] = float(o.zone_temperature[i])
                row[f"zone_w:{zone}"] = float(o.zone_humidity_ratio[i])
            state_of["pending"] = None
        state_of["sums"].append([getattr(s, name) for name in AVERAGED])
        if sub != n_sub - 1:
            return
        z = system.zone_state
        start = z.hour - z.timestep_s / 3600.0
        row = {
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
            "occupied": sched.occupied(start, z.day_of_week, z.holiday),
            "operating": sched.hvac_available(start, z.day_of_week, z.holiday),
            "occupancy": o.occupancy,
        }
        for k, v in enumerate(o.outdoor_forecast):
            row[f"outdoor_forecast_{k + 1}h"] = float(v)
        row["cmd_fan_on"] = bool(cmd.fan_on)
        row["cmd_duct_sp"] = float(cmd.duct_static_pressure_setpoint)
        row["cmd_oa_damper"] = float(cmd.oa_damper)
        row["cmd_return_damper"] = float(cmd.return_damper)
        row["cmd_cooling_valve"] = float(cmd.cooling_valve)
        row["cmd_chw_setpoint"] = float(cmd.chw_supply_setpoint)
        for zone, v in zip(zones, cmd.zone_flow_setpoint):
            row[f"cmd_zone_flow:{zone}"] = float(v)
        for key, value in ctrl.info().items():
            row[f"ctrl:{key}"] = value
        for f in dataclasses.fields(PlantState):
            if f.name in AVERAGED:
                continue
            value = getattr(s, f.name)
            if isinstance(value, np.ndarray):
                for zone, v in zip(zones, value):
                    row[f"{f.name}:{zone}"] = float(v)
            else:
                row[f.name] = float(value)
        sums = np.array(state_of["sums"])
        for k, name in enumerate(AVERAGED):
            row[name] = sum(sums[:, k].tolist()) / len(sums)
        state_of["sums"] = []
        rows.append(row)
        state_of["times"].append((z.month, z.day, round(z.hour * 3600.0)))
        state_of["pending"] = row

    return hook


def test_recorder_frame_equals_records_built_one_dict_each(tmp_path):
    """One real day of A2006 (info keys varying): the column-wise recorder gives exactly the
    frame ``DataFrame.from_records`` builds from one plain dict per zone step, dtypes included."""
    ctrl = _VaryingInfo()
    rows: list[dict] = []
    state_of: dict = {"pending": None, "sums": [], "times": []}
    made: dict = {}

    def hook(system, o, cmd, s):
        if "obs" not in made and s is not None and o.plant is not None:
            # the observation is built without the dataclass __init__: the same fields, in order
            made["obs"] = [f.name for f in dataclasses.fields(ControlObservation)]
            assert list(vars(o)) == made["obs"]
            again = ControlObservation(**vars(o))
            assert all(getattr(again, k) is getattr(o, k) for k in made["obs"])
            assert isinstance(o.hour, float) and o.dt == 60.0 and o.zone_temperature.shape == (5,)
        if "rec" not in made:
            made["rec"] = ZoneStepRecorder(system, ctrl)
            made["ref"] = _reference_rows(system, ctrl, rows, state_of)
            made["system"] = system
        made["ref"](system, o, cmd, s)
        made["rec"].on_hvac_step(o, cmd, s)

    run_closed_loop(ctrl, tmp_path, on_hvac_step=hook)
    system, rec = made["system"], made["rec"]
    last = system.last_zone_state
    rec.finish_record(last.zone_temperature, last.zone_humidity_ratio)
    for i, zone in enumerate(system.zones):
        rows[-1][f"zat:{zone}"] = float(last.zone_temperature[i])
        rows[-1][f"zone_w:{zone}"] = float(last.zone_humidity_ratio[i])
    ref = pd.DataFrame.from_records(rows)
    ref.index = time_index(2017, state_of["times"])
    got = rec.frame(2017)
    assert len(got) == 288 and rec.n_records == 288
    assert got["ctrl:late"].isna().sum() == 156  # 00:05-13:00: the key did not exist yet
    # NaN: the chiller's COP while it is off, and the two info keys where they were missing
    # (00:05-05:00 the first key is dropped: 60 records)
    assert list(got.columns[got.isna().any()]) == ["chiller_cop", "ctrl:mode", "ctrl:late"]
    assert got["ctrl:mode"].isna().sum() == 60
    pd.testing.assert_frame_equal(got, ref, check_exact=True)
