"""The DRL observation vector (paper Table 3): names, units, order, and the values it carries.

Two checks, both fast:

1. On a real plant state (one :class:`vavlab.hvac.plant.Plant` step, distinct values in every
   zone), every entry equals the plant or zone quantity its name says, found by name through
   the table :data:`SOURCE` written here from Table 3 (not from the code under test).
2. In a one-day closed loop of a supervisory controller, every logged decision
   (``decisions.parquet``: the vector the policy saw) equals the recorded time series
   (``timeseries.parquet``) at that instant: the plant state and zone temperatures of the
   zone step just ended, the weather, hour, occupancy and forecasts of the zone step beginning.

Tolerance: float32 storage of the vector, rtol 1e-6 (atol 1e-6 for zero flows).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from env_testutils import constant_teacher_controller, simulate_day

from vavlab.control.base import ControlObservation
from vavlab.env.observation import observation_names, observation_vector
from vavlab.hvac.plant import Plant
from vavlab.hvac.sizing import size_plant
from vavlab.hvac.types import PlantCommands, PlantInputs

ZONES = ("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN")
AREA = (113.45, 67.30, 113.45, 67.30, 149.66)
VOLUME = (346.02, 205.27, 346.02, 205.27, 456.46)

#: Table 3, in order: name [unit] -> (where the value lives, field). "plant": the PlantState the
#: observation carries; "obs": the ControlObservation (zone and weather state, clock).
SOURCE: list[tuple[str, str, str]] = (
    [
        ("sat [°C]", "plant", "supply_air_temperature_measured"),
        ("supply_air_flow [m3/s]", "plant", "supply_air_volume_flow"),
        ("outdoor_air_flow [m3/s]", "plant", "outdoor_air_volume_flow"),
    ]
    + [(f"zat:{z} [°C]", "obs", f"zone_temperature[{i}]") for i, z in enumerate(ZONES)]
    + [("outdoor_drybulb [°C]", "obs", "outdoor_drybulb")]
    + [(f"vav_damper:{z} [-]", "plant", f"vav_damper[{i}]") for i, z in enumerate(ZONES)]
    + [
        ("fan_speed [-]", "plant", "fan_speed"),
        ("mixed_air_temperature [°C]", "plant", "mixed_air_temperature"),
        ("chw_flow [m3/s]", "plant", "chw_volume_flow"),
        ("swt [°C]", "plant", "chw_supply_temperature"),
        ("rwt [°C]", "plant", "chw_return_temperature"),
        ("hour [h]", "obs", "hour"),
        ("occupancy [-]", "obs", "occupancy"),
    ]
    + [(f"outdoor_forecast_{k}h [°C]", "obs", f"outdoor_forecast[{k - 1}]") for k in (1, 2, 3, 4)]
)


def _get(obj, field: str) -> float:
    if field.endswith("]"):
        name, index = field[:-1].split("[")
        return float(getattr(obj, name)[int(index)])
    return float(getattr(obj, field))


@pytest.fixture(scope="module")
def design():
    return size_plant(ZONES, AREA, VOLUME)


def test_names_units_and_order(design):
    names = observation_names(design)
    assert len(names) == 15 + 2 * 5 == 25
    assert names == [name for name, _, _ in SOURCE]


def test_each_entry_is_the_quantity_it_names(design):
    plant = Plant(design, dt=60.0)
    tz = np.array([24.1, 24.7, 23.9, 25.2, 23.4])
    inputs = PlantInputs(31.0, 0.0125, 99800.0, tz, np.array([0.0101, 0.0103, 0.0099, 0.0104, 0.0100]))
    cmd = PlantCommands(
        True, 250.0, design.zone_design_mass_flow / 1.2 * np.array([0.9, 0.7, 0.5, 0.35, 0.6]), 0.4, 0.6, 0.65, 7.5
    )
    plant.step(inputs, cmd)
    state = plant.step(inputs, cmd)  # second step: the SAT sensor has a history
    obs = ControlObservation(
        time_s=0.0,
        month=7,
        day=3,
        hour=14.25,
        day_of_week=2,
        holiday=False,
        warmup=False,
        dt=60.0,
        outdoor_drybulb=31.0,
        outdoor_humidity_ratio=0.0125,
        zone_temperature=tz,
        zone_humidity_ratio=inputs.zone_humidity_ratio,
        occupancy=0.95,
        outdoor_forecast=np.array([31.6, 32.3, 32.0, 30.8]),
        plant=state,
    )
    vec = observation_vector(obs, design)
    assert vec.dtype == np.float32 and vec.shape == (25,)
    expected = np.array([_get(state if where == "plant" else obs, f) for _, where, f in SOURCE])
    # distinct values, so an exchange of two entries cannot go unnoticed
    assert len(np.unique(np.round(expected, 6))) == 25
    for (name, _, _), got, want in zip(SOURCE, vec, expected):
        assert got == pytest.approx(want, rel=1e-6, abs=1e-6), name


@pytest.fixture(scope="module")
def supervised_day(tmp_path_factory):
    out = tmp_path_factory.mktemp("observation_day")
    result = simulate_day(constant_teacher_controller(), out)
    return pd.read_parquet(out / "decisions.parquet"), result.timeseries


def test_logged_observations_equal_the_time_series(supervised_day, design):
    decisions, ts = supervised_day
    names = observation_names(design)
    assert len(decisions) == 26  # 06:00-19:00 every 30 min
    # column -> time-series column; "ended": the record of the zone step just ended (its plant state,
    # its end zone temperatures), "begun": the zone step the decision starts (weather, clock, schedule)
    ended = {
        "sat [°C]": "supply_air_temperature_measured",
        "supply_air_flow [m3/s]": "supply_air_volume_flow",
        "outdoor_air_flow [m3/s]": "outdoor_air_volume_flow",
        "fan_speed [-]": "fan_speed",
        "mixed_air_temperature [°C]": "mixed_air_temperature",
        "chw_flow [m3/s]": "chw_volume_flow",
        "swt [°C]": "chw_supply_temperature",
        "rwt [°C]": "chw_return_temperature",
    }
    ended |= {f"zat:{z} [°C]": f"zat:{z}" for z in ZONES} | {f"vav_damper:{z} [-]": f"vav_damper:{z}" for z in ZONES}
    begun = {"outdoor_drybulb [°C]": "outdoor_drybulb", "occupancy [-]": "occupancy"}
    begun |= {f"outdoor_forecast_{k}h [°C]": f"outdoor_forecast_{k}h" for k in (1, 2, 3, 4)}
    assert set(ended) | set(begun) | {"hour [h]"} == set(names)
    year = ts.index[0].year
    index = {t: k for k, t in enumerate(ts.index)}
    checked = 0
    for _, d in decisions.iterrows():
        t = pd.Timestamp(year=year, month=int(d["month"]), day=int(d["day"])) + pd.Timedelta(
            seconds=round(float(d["hour"]) * 3600.0)
        )
        k = index[t]  # the record that ends at the decision instant
        prev, nxt = ts.iloc[k], ts.iloc[k + 1]
        for name, col in ended.items():
            assert d[name] == pytest.approx(prev[col], rel=1e-6, abs=1e-6), (t, name)
        for name, col in begun.items():
            assert d[name] == pytest.approx(nxt[col], rel=1e-6, abs=1e-6), (t, name)
        assert d["hour [h]"] == pytest.approx(nxt["hour"] - nxt["dt_s"] / 3600.0, abs=1e-5)
        checked += 1
    assert checked == 26
    # the supervised part of the day runs the plant: the checks above saw real flows
    assert decisions["supply_air_flow [m3/s]"].iloc[1:].min() > 0.1
