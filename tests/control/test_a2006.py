"""ASHRAE 2006 controller: modes, SAT loop direction, static pressure reset (sequences.md §2)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from control_testutils import run

from vavlab.control.a2006 import A2006Mode, ASHRAE2006Controller
from vavlab.errors import CallOrderError
from vavlab.hvac.mixing import size_mixing_box
from vavlab.hvac.sizing import design_min_oa_position

MON, FRI, SAT, SUN = 2, 6, 7, 1


@pytest.mark.parametrize("dt", [60.0, 30.0])
def test_modes_weekday_off_occupied_off(design, make_obs, make_state, clock_factory, dt):
    c = ASHRAE2006Controller()
    c.reset(design, dt)
    clk = clock_factory(MON, 5.0, dt)
    per_h = int(3600 / dt)
    modes, cmds, _ = run(c, clk, make_obs, 15 * per_h, t_zone=27.0, t_out=24.0, plant=make_state())
    # 05:00-05:59 off, 06:00 occupied (same step), 19:00 off (tNexOcc = 11 h > 1800 s)
    assert set(modes[:per_h]) == {A2006Mode.UNOCCUPIED_OFF}
    assert modes[per_h] == A2006Mode.OCCUPIED and cmds[per_h].fan_on
    assert not cmds[per_h - 1].fan_on
    assert set(modes[per_h : 14 * per_h]) == {A2006Mode.OCCUPIED}
    assert modes[14 * per_h] == A2006Mode.UNOCCUPIED_OFF and not cmds[14 * per_h].fan_on
    assert cmds[14 * per_h].oa_damper == 0.0 and cmds[14 * per_h].cooling_valve == 0.0


def test_off_all_weekend(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    clk = clock_factory(SAT, 0.0, 60.0)
    # hot weekend: no set-up mode in A2006; pre-cool needs TOut < 13 °C
    modes, cmds, _ = run(c, clk, make_obs, 2 * 24 * 60, t_zone=31.0, t_out=30.0, plant=make_state(fan_speed=0.0))
    assert set(modes) == {A2006Mode.UNOCCUPIED_OFF}
    assert not any(cmd.fan_on for cmd in cmds)
    # Monday 06:00 starts
    assert run(c, clk, make_obs, 6 * 60 + 1, t_zone=31.0, t_out=30.0, plant=make_state())[0][-1] == A2006Mode.OCCUPIED


def test_sat_loop_oa_first_then_valve(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 6.0, 60.0)
    # SAT 16 °C > 12 °C setpoint; TRet 24 > TOut 18 °C (economizer allowed); OA flow above V_ot
    st = make_state(sat=16.0, t_ret=24.0, oa_flow=0.4, t_mix=20.0)
    _, cmds, infos = run(c, clk, make_obs, 150, t_zone=24.0, t_out=18.0, plant=st)
    u = np.array([i["u_sat"] for i in infos])
    # reset to -0.5 at the enable edge, then 0.01/120 * 4 K * 60 s = 0.02 per step
    assert u[0] == pytest.approx(-0.5)
    assert u[30] == pytest.approx(0.1, abs=1e-9)
    assert infos[30]["y_oa_temperature"] == pytest.approx(0.2, abs=1e-9)
    oa = np.array([cmd.oa_damper for cmd in cmds])
    valve = np.array([cmd.cooling_valve for cmd in cmds])
    first_oa = np.argmax(oa > 0.5)
    first_valve = np.argmax(valve > 0.0)
    assert 0 < first_oa < first_valve
    assert valve[first_oa] == 0.0 and oa[first_valve] == 1.0  # integrated economizer
    assert np.all(np.diff(u) >= 0)
    assert cmds[-1].cooling_valve == pytest.approx(1.0) and cmds[-1].return_damper == 0.0


def test_sat_loop_economizer_locked_out_when_outdoor_warmer(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 6.0, 60.0)
    st = make_state(sat=16.0, t_ret=24.0, oa_flow=0.4, t_mix=26.0)
    _, cmds, infos = run(c, clk, make_obs, 150, t_zone=24.0, t_out=30.0, plant=st)
    assert max(i["y_oa_temperature"] for i in infos) == 0.0
    # minimum OA: the feed-forward passes V_ot = 0.264 m³/s at the measured supply flow; the
    # measured 0.4 m³/s (more than V_ot, for ever) drives the trim to its bound −0.2, no lower
    y = cmds[-1].oa_damper
    box = size_mixing_box(design.fan_nominal_mass_flow / 1.2)
    v_sup = float(st.supply_air_volume_flow)
    assert box.split(y + 0.2, 0.8 - y)[0] * v_sup == pytest.approx(design.oa_design_total, rel=1e-3)
    assert cmds[-1].cooling_valve > 0.9


def test_min_oa_no_flooding_at_start_up(design, make_obs, make_state, clock_factory):
    """Overnight (fan off, no OA flow) the minimum-OA loop must not wind up: at the morning start
    the damper sits at the position that passes V_ot at the nominal flow (the library's loop
    stood at 1 and brought 100 % outdoor air)."""
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    off = make_state(oa_flow=0.0, fan_speed=0.0, zone_flow=0.0)
    for k in range(120):  # two hours before the 06:00 start, no plant flow
        c.predict(make_obs(hour=4.0 + k / 60.0, plant=off, t_out=30.0))
    cmd = c.predict(make_obs(hour=6.0, plant=off, t_out=30.0))
    assert cmd.fan_on
    assert cmd.oa_damper == pytest.approx(design_min_oa_position(design), abs=1e-4)


def test_static_pressure_reset_between_bounds(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 6.0, 60.0)
    _, cmds, _ = run(c, clk, make_obs, 200, plant=make_state(damper=1.0))
    p = np.array([cmd.duct_static_pressure_setpoint for cmd in cmds])
    # e = 1.0 - 0.9: integrates 0.1/60*0.1*60 = 0.01 per step -> 410 Pa within ~100 steps
    assert p[0] == pytest.approx(50.0 + 0.02 * 360.0)
    assert np.all(np.diff(p) >= 0) and p[-1] == pytest.approx(410.0)
    _, cmds, _ = run(c, clk, make_obs, 100, plant=make_state(damper=np.array([0.5, 0.4, 0.5, 0.3, 0.5])))
    p = np.array([cmd.duct_static_pressure_setpoint for cmd in cmds])
    assert np.all(np.diff(p) <= 0) and p[-1] == pytest.approx(50.0)


def test_zone_flow_setpoints(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    # sequences.md §1 table: A2006 min ratios 0.235 / 0.157 / 0.235 / 0.157 / 0.235
    np.testing.assert_allclose(c.ratio_min, [0.235, 0.157, 0.235, 0.157, 0.235], atol=5e-4)
    clk = clock_factory(MON, 6.0, 60.0)
    _, cmds, _ = run(c, clk, make_obs, 3, t_zone=23.0, plant=make_state())
    v_nom = design.zone_design_mass_flow / 1.2
    np.testing.assert_allclose(cmds[-1].zone_flow_setpoint, np.array(c.ratio_min) * v_nom)
    _, cmds, _ = run(c, clk, make_obs, 300, t_zone=27.0, plant=make_state())
    np.testing.assert_allclose(cmds[-1].zone_flow_setpoint, v_nom)  # loop saturated


def test_user_cooling_setpoint(design, make_obs, make_state, clock_factory):
    c = ASHRAE2006Controller(cooling_setpoint_occupied=25.0)
    c.reset(design, 60.0)
    clk = clock_factory(MON, 7.0, 60.0)
    run(c, clk, make_obs, 2, plant=make_state())
    assert c.info()["cooling_setpoint"] == 25.0
    c.cooling_setpoint_occupied = 23.0
    run(c, clk, make_obs, 1, plant=make_state())
    assert c.info()["cooling_setpoint"] == 23.0


def test_first_step_without_plant_state(design, make_obs):
    c = ASHRAE2006Controller()
    c.reset(design, 60.0)
    cmd = c.predict(make_obs(hour=10.0, day_of_week=MON, plant=None))
    assert cmd.fan_on and cmd.zone_flow_setpoint.shape == (5,)
    assert 50.0 <= cmd.duct_static_pressure_setpoint <= 410.0


def test_bad_inputs(design, make_obs):
    c = ASHRAE2006Controller()
    with pytest.raises(CallOrderError, match=re.escape("call reset(design, dt) before predict()")):
        c.predict(make_obs())
    with pytest.raises(ValueError, match="0.5 K"):
        ASHRAE2006Controller(cooling_setpoint_occupied=20.2)
    c.reset(design, 60.0)
    obs = make_obs()
    obs.zone_temperature = np.array([24.0, 24.0])
    with pytest.raises(ValueError, match=re.escape("zone_temperature has 2 values, design has 5 zones")):
        c.predict(obs)
