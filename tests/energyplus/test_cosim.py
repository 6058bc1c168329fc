"""Co-simulation driver on the two-zone test box (10-12 July 2017, 12 steps/h, Chicago)."""

from __future__ import annotations

import dataclasses
import os
import re
import threading
import traceback
from pathlib import Path

import numpy as np
import pytest

from vavlab.energyplus import (
    CoSimulation,
    EnergyPlusRunError,
    UnknownActuatorError,
    UnknownVariableError,
    UnknownZoneError,
    ZoneSupply,
    ideal_loads_name,
)
from vavlab.energyplus.install import default_weather_path
from vavlab.energyplus.types import ZoneStepState
from vavlab.errors import CallOrderError

MODEL = Path(__file__).parent / "data" / "two_zone_box.idf"
EPW = default_weather_path()
COOL = "Zone Ideal Loads Supply Air Sensible Cooling Rate"
STEPS_PER_DAY = 288
RUN_DAYS = 3  # 10-12 July


def cp_air(w):
    """Moist-air specific heat as EnergyPlus's PsyCpAirFnW [J/kg-K] (Engineering Reference)."""
    return 1.00484e3 + 1.85895e3 * w


def proportional(state):
    """Cooling that depends on the state: flow grows with zone temperature above 22 °C."""
    out = []
    for t, w in zip(state.zone_temperature, state.zone_humidity_ratio):
        m = float(np.clip(0.05 * (t - 22.0), 0.0, 0.2))
        out.append(ZoneSupply(m, 14.0, min(w, 0.0095)) if m > 0 else None)
    return out


def record(states):
    return np.array([[s.hour, s.day, *s.zone_temperature, *s.zone_humidity_ratio] for s in states])


def step_all(cosim, controller):
    s = cosim.reset()
    seen = []
    while s is not None:
        seen.append(s)
        s = cosim.step(controller(s))
    return seen


def run_all(cosim, controller):
    seen = []

    def ctl(s):
        seen.append(s)
        return controller(s)

    cosim.run(ctl)
    return seen


@pytest.fixture(scope="module")
def cosim(tmp_path_factory):
    c = CoSimulation(MODEL, EPW, tmp_path_factory.mktemp("cosim"))
    yield c
    c.close()


@pytest.fixture(scope="module")
def reference(cosim):
    """Step-by-step trajectory with the proportional controller."""
    return record(step_all(cosim, proportional))


def test_ideal_loads_naming_convention():
    assert ideal_loads_name("Core_ZN") == "Core_ZN Ideal Loads"


def test_model_facts_after_reset(cosim):
    with pytest.raises(CallOrderError, match="reset"):
        _ = CoSimulation(MODEL, EPW, cosim._setup.out_dir).zones
    first = cosim.reset()
    # default zones: every zone with a '<zone> Ideal Loads' system, in EnergyPlus's order
    assert set(cosim.zones) == {"West Zone", "East Zone"}
    assert first.zones == cosim.zones
    # hand calculation: 5 m x 5 m x 3 m boxes
    for g in cosim.geometry:
        assert g.floor_area == pytest.approx(25.0, rel=1e-9)
        assert g.volume == pytest.approx(75.0, rel=1e-9)
    assert cosim.timestep_s == 300.0
    # first step of the first warm-up day: Monday 10 July 2017, step ending 00:05
    assert first.warmup and (first.month, first.day) == (7, 10)
    assert first.day_of_week == 2 and not first.holiday
    assert first.hour == pytest.approx(1 / 12)
    assert first.timestep_s == 300.0
    assert 0.0 < first.outdoor_humidity_ratio < 0.03
    assert 95_000 < first.outdoor_pressure < 102_000  # O'Hare, 201 m
    # the state built positionally holds what the keyword call gives, field by field
    values = {f.name: getattr(first, f.name) for f in dataclasses.fields(ZoneStepState)}
    assert ZoneStepState(**values) == first  # the same array objects: == compares them by identity
    assert first.zone_temperature.shape == (2,) and first.zone_humidity_ratio.shape == (2,)
    assert first.extra == {} and type(first.hour) is float
    assert not cosim.done
    cosim.close()
    assert cosim.done


def test_calendar_over_the_run(reference, cosim):
    # reference rows: hour, day, ...; the last 3 days are the run period (warm-up before)
    run = reference[-RUN_DAYS * STEPS_PER_DAY :]
    assert run[0, 0] == pytest.approx(1 / 12) and run[0, 1] == 10
    assert run[-1, 0] == pytest.approx(24.0) and run[-1, 1] == 12
    # hours advance by exactly one step within each day
    d = np.diff(run[:, 0])
    assert np.allclose(d[d > 0], 1 / 12)
    assert cosim.done


def test_warmup_steps_are_exposed(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    flags = [s.warmup for s in run_all(c, lambda s: None)]
    n_warm = sum(flags)
    assert n_warm > 0 and n_warm % STEPS_PER_DAY == 0  # whole warm-up days (3 minimum)
    assert n_warm >= 3 * STEPS_PER_DAY
    assert len(flags) - n_warm == RUN_DAYS * STEPS_PER_DAY
    assert all(flags[:n_warm]) and not any(flags[n_warm:])


def test_supply_matches_reported_sensible_cooling(tmp_path):
    keys = [(COOL, "West Zone Ideal Loads"), (COOL, "East Zone Ideal Loads")]
    c = CoSimulation(MODEL, EPW, tmp_path, zones=["West Zone", "East Zone"], extra_variables=keys)
    s = c.reset()
    assert c.zones == ("West Zone", "East Zone")
    flows, temps = np.array([0.1, 0.05]), np.array([14.0, 16.0])
    errs = []
    for _ in range(400):
        supply = [ZoneSupply(m, t, 0.008) for m, t in zip(flows, temps)]
        n = c.step(supply)
        # Q = m cp (T_zone - T_supply), T_zone at the start of the step (the zone state the
        # ideal loads mixes with), cp at the zone humidity ratio
        q = flows * cp_air(s.zone_humidity_ratio) * (s.zone_temperature - temps)
        reported = np.array([n.extra[k] for k in keys])
        errs.append(np.abs(reported - q) / np.abs(q))
        s = n
    c.close()
    # The first steps after switching the supply on are a fast transient in which the
    # HVAC step is subdivided and the zone temperature changes within the zone step, so
    # start-of-step values no longer apply; from the second hour on the zone changes slowly.
    # 2 % tolerance (measured below 0.1 %).
    assert np.max(errs[12:]) < 0.02
    assert np.max(errs[:12]) > np.max(errs[12:])  # the transient is really there


def test_supply_moves_zone_temperature(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    free = record(run_all(c, lambda s: None))

    def cool(s):
        return [ZoneSupply(0.1, 13.0, 0.008)] * 2

    def heat(s):
        return [ZoneSupply(0.1, 35.0, 0.008)] * 2

    cooled = record(run_all(c, cool))
    heated = record(run_all(c, heat))
    run = slice(-RUN_DAYS * STEPS_PER_DAY, None)
    t_free, t_cool, t_heat = (x[run, 2:4] for x in (free, cooled, heated))
    # 0.1 kg/s at 13 °C removes ~1 kW per zone: clearly cooler than free floating
    assert np.all(t_cool.mean(axis=0) < t_free.mean(axis=0) - 3.0)
    assert np.all(t_heat.mean(axis=0) > t_free.mean(axis=0) + 3.0)
    # steady state: supply at 13 °C keeps the zone above 13 °C (no overshoot)
    assert t_cool.min() > 13.0
    # the supply humidity ratio is applied: no infiltration, so the zone tends to 0.008
    w_free, w_cool = free[run, 4:6], cooled[run, 4:6]
    assert np.all(w_free.mean(axis=0) > 0.011)
    assert np.all(np.abs(w_cool[-1] - 0.008) < 0.0005)


def test_run_step_and_advance_give_identical_trajectories(tmp_path, reference):
    c = CoSimulation(MODEL, EPW, tmp_path)
    by_run = record(run_all(c, proportional))
    np.testing.assert_array_equal(by_run, reference)

    # advance(): the controller runs in EnergyPlus's thread, 7 steps per hand-off
    seen = []

    def recording(st):
        if not seen or st is not seen[-1]:
            seen.append(st)
        return proportional(st)

    s = c.reset()
    while s is not None:
        seen.append(s)
        s = c.advance(recording, steps=7)
    np.testing.assert_array_equal(record(seen), reference)

    # reset() then run(): continues the step-by-step run in the worker thread
    first = c.reset()
    rest = run_all(c, proportional)
    assert rest[0] is first
    np.testing.assert_array_equal(record(rest), reference)
    assert c.done


def test_advance_until_returns_before_supplying(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    s = c.reset()
    given = []

    def ctl(st):
        given.append(st)
        return None

    s = c.advance(ctl, until=lambda st: not st.warmup)
    assert not s.warmup and s.day == 10 and s.hour == pytest.approx(1 / 12)
    assert all(g.warmup for g in given)  # the first run-period state was not supplied yet
    assert len(given) % STEPS_PER_DAY == 0  # whole warm-up days
    s = c.advance(ctl, steps=3)
    assert s.hour == pytest.approx(4 / 12)
    with pytest.raises(ValueError, match=re.escape("steps = 0; expected an integer >= 1 (or None)")):
        c.advance(ctl, steps=0)
    c.close()


def test_three_resets_identical(cosim, reference):
    for _ in range(3):
        np.testing.assert_array_equal(record(step_all(cosim, proportional)), reference)


class Boom(Exception):
    pass


def failing_at(n):
    count = [0]

    def ctl(s):
        count[0] += 1
        if count[0] == n:
            raise Boom(f"controller failed at call {n}")
        return None

    return ctl


def test_controller_exception_in_run_propagates(tmp_path, reference):
    threads = threading.active_count()
    c = CoSimulation(MODEL, EPW, tmp_path)
    with pytest.raises(Boom, match="call 50") as info:
        c.run(failing_at(50))
    assert "in ctl" in "".join(traceback.format_tb(info.value.__traceback__))
    assert c.done and threading.active_count() == threads
    # the same driver runs again normally
    np.testing.assert_array_equal(record(step_all(c, proportional)), reference)


def test_controller_exception_in_worker_thread_propagates(tmp_path):
    threads = threading.active_count()
    c = CoSimulation(MODEL, EPW, tmp_path)
    c.reset()
    with pytest.raises(Boom) as info:
        c.advance(failing_at(10))
    # the traceback comes from EnergyPlus's thread, where the controller ran
    assert "in ctl" in "".join(traceback.format_tb(info.value.__traceback__))
    assert c.done and threading.active_count() == threads
    c.reset()
    with pytest.raises(Boom):
        c.run(failing_at(3))
    assert c.done and threading.active_count() == threads


def test_close_mid_run_then_reset(tmp_path, reference):
    threads = threading.active_count()
    c = CoSimulation(MODEL, EPW, tmp_path)
    c.reset()
    for _ in range(100):
        c.step(None)
    assert threading.active_count() == threads + 1
    c.close()
    c.close()  # idempotent
    assert c.done and threading.active_count() == threads
    with pytest.raises(CallOrderError, match="reset"):
        c.step(None)
    np.testing.assert_array_equal(record(step_all(c, proportional)), reference)
    assert threading.active_count() == threads


def test_context_manager_and_garbage_collection(tmp_path):
    threads = threading.active_count()
    with CoSimulation(MODEL, EPW, tmp_path) as c:
        c.reset()
        c.step(None)
    assert threading.active_count() == threads
    c = CoSimulation(MODEL, EPW, tmp_path)
    c.reset()
    del c  # __del__ stops the worker
    import gc

    gc.collect()
    for t in threading.enumerate():
        if t.name == "vavlab-energyplus":
            t.join(timeout=30)
    assert threading.active_count() == threads


def test_invalid_supply_raises_and_run_continues(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    s = c.reset()
    z0 = c.zones[0]
    with pytest.raises(ValueError, match=rf"{z0}.*temperature = nan"):
        c.step([ZoneSupply(0.1, float("nan"), 0.008), None])
    with pytest.raises(ValueError, match=r"mass_flow = -0.1 kg/s is negative"):
        c.step([None, ZoneSupply(-0.1, 14.0, 0.008)])
    with pytest.raises(ValueError, match=r"mass_flow = inf"):
        c.step([ZoneSupply(float("inf"), 14.0, 0.008), None])
    with pytest.raises(ValueError, match="expected 2"):
        c.step([None])
    nxt = c.step([None, None])  # the run was left at the same step
    assert nxt.hour == pytest.approx(s.hour + 1 / 12)
    c.close()


def test_invalid_supply_from_run_controller(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    with pytest.raises(ValueError, match="humidity_ratio = nan"):
        c.run(lambda s: [ZoneSupply(0.1, 14.0, float("nan"))] * 2)


def test_unknown_zone_lists_model_zones(tmp_path):
    threads = threading.active_count()
    c = CoSimulation(MODEL, EPW, tmp_path, zones=["West Zone", "Wast Zone 2"])
    with pytest.raises(UnknownZoneError) as info:
        c.reset()
    assert info.value.requested == "Wast Zone 2"
    assert set(info.value.available) == {"West Zone", "East Zone"}
    assert "'West Zone'" in str(info.value)
    assert threading.active_count() == threads


def test_zone_names_are_case_insensitive(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path, zones=["east zone"])
    s = c.reset()
    assert c.zones == ("East Zone",) and s.zone_temperature.shape == (1,)
    c.close()


def test_missing_actuator(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path, ideal_loads={"West Zone": "West Ideal"})
    with pytest.raises(UnknownActuatorError) as info:
        c.reset()
    assert "West Ideal" in info.value.requested
    assert any("WEST ZONE IDEAL LOADS" in a for a in info.value.suggestions)


def test_unknown_extra_variable(tmp_path):
    c = CoSimulation(
        MODEL, EPW, tmp_path, extra_variables=[("Zone Ideal Loads Suply Air Temperature", "West Zone Ideal Loads")]
    )
    with pytest.raises(UnknownVariableError) as info:
        c.reset()
    assert "Zone Ideal Loads Supply Air Temperature" in info.value.suggestions


def test_model_without_ideal_loads(tmp_path):
    bare = tmp_path / "bare.idf"
    text = MODEL.read_text()
    bare.write_text(text[: text.index("! ---- Ideal loads per zone")])
    c = CoSimulation(bare, EPW, tmp_path / "out")
    with pytest.raises(UnknownActuatorError, match="Ideal Loads"):
        c.reset()


def test_run_error_from_cosimulation(tmp_path):
    bad = tmp_path / "bad.idf"
    bad.write_text(
        MODEL.read_text().replace(
            "Lights,\n  West Zone Lights,        !- Name\n  West Zone,",
            "Lights,\n  West Zone Lights,        !- Name\n  Nowhere Zone,",
        )
    )
    c = CoSimulation(bad, EPW, tmp_path / "out")
    with pytest.raises(EnergyPlusRunError, match="NOWHERE ZONE") as info:
        c.reset()
    assert info.value.err_path == (tmp_path / "out" / "eplusout.err").resolve()
    with pytest.raises(EnergyPlusRunError):
        c.run(lambda s: None)


def test_sizing_periods_run_free_floating_and_are_not_exposed(tmp_path, reference):
    """A model with a weather-file sizing period before the run period (kindOfSim 2)."""
    model = tmp_path / "sizing.idf"
    text = MODEL.read_text().replace(
        "  No,                      !- Run Simulation for Sizing Periods",
        "  Yes,                     !- Run Simulation for Sizing Periods",
    )
    text += "\nSizingPeriod:WeatherFileDays, Early July, 7, 3, 7, 4, Monday, No, Yes;\n"
    model.write_text(text)
    c = CoSimulation(model, EPW, tmp_path / "out")
    states = step_all(c, proportional)
    eio = (tmp_path / "out" / "eplusout.eio").read_text()
    assert "EARLY JULY,User Selected WeatherFile RunPeriod (Design)" in eio  # it did run
    assert (states[0].month, states[0].day) == (7, 10)  # nothing from 3-4 July
    assert {(s.month, s.day) for s in states} == {(7, 10), (7, 11), (7, 12)}
    # the run period itself is simulated as without the sizing period
    run = slice(-RUN_DAYS * STEPS_PER_DAY, None)
    got, ref = record(states)[run], reference[run]
    n = (got.shape[1] - 2) // 2  # columns: hour, day, n zone temperatures, n humidity ratios
    # per quantity (measured max differences 6e-11 K and 6e-15 kg/kg: the same simulation)
    np.testing.assert_allclose(got[:, :2], ref[:, :2], atol=1e-9)  # same clock
    np.testing.assert_allclose(got[:, 2 : 2 + n], ref[:, 2 : 2 + n], atol=1e-3)  # [°C]
    np.testing.assert_allclose(got[:, 2 + n :], ref[:, 2 + n :], atol=1e-6)  # [kg/kg], 0.01 % of ~0.01


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="Linux CPU affinity")
def test_pin_cpu_same_results_and_affinity_restored(tmp_path, reference):
    before = os.sched_getaffinity(0)
    c = CoSimulation(MODEL, EPW, tmp_path, pin_cpu=True)
    s = c.reset()
    assert len(os.sched_getaffinity(0)) == 1
    c.close()
    assert os.sched_getaffinity(0) == before
    np.testing.assert_array_equal(record(step_all(c, proportional)), reference)
    assert os.sched_getaffinity(0) == before and s is not None


def test_close_from_inside_run(tmp_path):
    c = CoSimulation(MODEL, EPW, tmp_path)
    n = [0]

    def ctl(s):
        n[0] += 1
        if n[0] == 20:
            c.close()
        return None

    c.run(ctl)
    assert n[0] == 20 and c.done


def test_missing_weather_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.epw"):
        CoSimulation(MODEL, tmp_path / "nowhere.epw", tmp_path)
