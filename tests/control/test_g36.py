"""Guideline 36 controller: requests, modes, SAT reset, economizer (sequences.md §3)."""

from __future__ import annotations

import numpy as np
import pytest
from control_testutils import run

from vavlab.control.g36 import G36Mode, Guideline36Controller
from vavlab.control.g36_zone import G36Zone
from vavlab.control.optimal_start import OptimalStart

MON, TUE, SAT = 2, 3, 7


def south_zone() -> G36Zone:
    # sequences.md §1 table, South: VCooMax 0.3845, VMin 0.0904 m³/s; A = 113.45 m²
    return G36Zone(0.3845, 0.0904, 0.3e-3 * 113.45, 0.125e-3 * 113.45)


# ---------------------------------------------------------------- B.5 requests
@pytest.mark.parametrize("d_t, u_cool, expected", [(3.5, 1.0, 3), (2.5, 1.0, 2), (0.0, 0.97, 1), (0.0, 0.0, 0)])
def test_zone_sat_request_levels_after_persistence(d_t, u_cool, expected):
    z = south_zone()
    first, second = (z.requests(24.0 + d_t, 24.0, u_cool, 0.2, 0.2, 0.5, 120.0)[0] for _ in range(2))
    # temperature levels need 120 s (one sample period); the loop level is immediate
    assert second == expected
    assert first == (expected if expected < 2 else 1)


def test_zone_sat_requests_suppressed_after_setpoint_change():
    z = south_zone()
    for _ in range(2):  # unoccupied setpoint 30 °C, zone at 28 °C
        z.suppression(30.0, 28.0, 60.0)
    ok = [z.suppression(24.0, 28.0, 60.0) for _ in range(31)]
    assert ok[:30] == [False] * 30 and ok[30]  # 1800 s
    z2 = south_zone()
    z2._sup.update(30.0, 28.0, 120.0)
    z2._sup.update(24.0, 28.0, 120.0)
    assert [z2.requests(28.0, 24.0, 1.0, 0.2, 0.2, 0.5, 120.0)[0] for _ in range(3)] == [1, 1, 1]


@pytest.mark.parametrize("v_dis, damper, expected", [(0.09, 0.99, 3), (0.13, 0.99, 2), (0.19, 0.99, 1), (0.19, 0.9, 0)])
def test_zone_pressure_requests(v_dis, damper, expected):
    z = south_zone()
    # VSet 0.2 m³/s: 3 if VDis < 0.1, 2 if VDis < 0.14, 1 if the damper > 0.95
    out = [z.requests(24.0, 24.0, 0.5, 0.2, v_dis, damper, 120.0)[1] for _ in range(2)]
    assert out[1] == expected
    assert out[0] == min(expected, 1)  # the 2/3 levels need the damper open for 60 s


def test_zone_airflow_setpoint_by_mode():
    z = south_zone()
    for _ in range(3):
        z.cooling_loop(25.0, 24.0, 60.0)
    u = z.u_cool
    assert u > 0.01
    v_occ = z.airflow_setpoint(1, 13.0, 25.0, 60.0)
    assert v_occ == pytest.approx(0.0904 + u * (0.3845 - 0.0904))
    assert z.airflow_setpoint(2, 13.0, 25.0, 60.0) == pytest.approx(u * 0.3845)  # cool-down
    assert z.airflow_setpoint(7, 13.0, 25.0, 60.0) == 0.0  # unoccupied: closed
    # supply warmer than the zone by > 0.25 K: minimum
    assert z.airflow_setpoint(1, 26.0, 25.0, 60.0) == pytest.approx(0.0904)


def test_zone_cooling_loop_enable_and_reset():
    z = south_zone()
    assert z.cooling_loop(23.9, 24.0, 60.0) == 0.0
    # enabled: output reset to 0 at the edge, then 0.1/120 * 0.5 K * 60 s = 0.025 per step
    assert z.cooling_loop(24.5, 24.0, 60.0) == pytest.approx(0.0, abs=1e-12)
    assert z.cooling_loop(24.5, 24.0, 60.0) == pytest.approx(0.025)
    # disabled below 23.75 °C and forced to 0 once below 0.01 for 30 s
    outs = [z.cooling_loop(23.0, 24.0, 60.0) for _ in range(3)]
    assert outs[-1] == 0.0


def test_controller_min_flows_match_design_table(design):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    np.testing.assert_allclose([z.v_min for z in c.zones], [0.0904, 0.0536, 0.0904, 0.0536, 0.1193], atol=2e-4)


# ---------------------------------------------------------------- B.2 modes
def test_optimal_start_learns_slope():
    o = OptimalStart(1)
    # day 1: sample 3 h before occupancy with no history -> default 3600 s
    assert o.update([27.0], 24.0, 10800.0, False, False, 60.0) == 3600.0
    o.update([27.0], 24.0, 3600.0, False, True, 60.0)  # system starts, 3 K above
    for _ in range(29):
        o.update([26.0], 24.0, 1800.0, False, True, 60.0)
    o.update([24.0], 24.0, 0.0, True, True, 60.0)  # reached after 30 steps = 1800 s
    assert o.mean_slope(0) == pytest.approx(3.0 / 1800.0)
    o.update([24.0], 24.0, 60000.0, False, False, 60.0)
    # day 2: 2 K above -> 2 / (3/1800) = 1200 s
    assert o.update([26.0], 24.0, 10800.0, False, False, 60.0) == pytest.approx(1200.0)
    # within u_high = 0.5 K: no optimal start
    o2 = OptimalStart(1)
    assert o2.update([24.4], 24.0, 10000.0, False, False, 60.0) == 0.0


def test_cool_down_then_occupied(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 2.0, 60.0)
    modes, cmds, infos = run(c, clk, make_obs, 5 * 60, t_zone=27.0, plant=make_state())
    # default optimal start 3600 s: cool-down from 05:01 (tOpt - tNexOcc > 0), occupied 06:00
    assert set(modes[: 3 * 60]) == {G36Mode.UNOCCUPIED}
    assert modes[3 * 60 - 2] == G36Mode.UNOCCUPIED and modes[3 * 60 + 2] == G36Mode.COOL_DOWN
    assert set(modes[3 * 60 + 2 : 4 * 60]) == {G36Mode.COOL_DOWN}
    assert modes[4 * 60] == G36Mode.OCCUPIED
    cd = 3 * 60 + 10
    assert cmds[cd].fan_on and infos[cd]["cooling_setpoint"] == 24.0
    assert infos[cd]["sat_setpoint"] == 12.0  # G36 intent: cool-down at Min_ClgSAT
    assert cmds[cd].oa_damper == 0.0  # no OA outside occupied mode
    assert not cmds[3 * 60 - 2].fan_on


def test_cool_down_sat_library_variant(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller(sat_guideline_modes=False)
    c.reset(design, 60.0)
    clk = clock_factory(MON, 5.0, 60.0)
    _, _, infos = run(c, clk, make_obs, 10, t_zone=27.0, t_out=16.0, plant=make_state())
    assert c.mode == G36Mode.COOL_DOWN
    assert infos[-1]["sat_setpoint"] == pytest.approx(18.0)  # OAT reset at T-max (SP0)


def test_set_up_at_night(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(TUE, 22.0, 60.0)
    modes, cmds, infos = run(c, clk, make_obs, 3, t_zone=30.5, plant=make_state())
    assert modes[-1] == G36Mode.SET_UP and cmds[-1].fan_on
    assert infos[-1]["cooling_setpoint"] == 30.0
    # still above 30 - 1 K: stays in set-up
    modes, _, _ = run(c, clk, make_obs, 3, t_zone=29.5, plant=make_state())
    assert modes[-1] == G36Mode.SET_UP
    modes, cmds, _ = run(c, clk, make_obs, 1, t_zone=28.9, plant=make_state())
    assert modes[-1] == G36Mode.UNOCCUPIED and not cmds[-1].fan_on
    # one warm zone is not enough (all 5 needed), nor is an average below 30 °C
    modes, _, _ = run(c, clk, make_obs, 3, t_zone=[31.0, 29.0, 29.0, 29.0, 29.0], plant=make_state())
    assert modes[-1] == G36Mode.UNOCCUPIED


def test_weekend_unoccupied(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(SAT, 0.0, 60.0)
    modes, cmds, _ = run(c, clk, make_obs, 24 * 60, t_zone=27.0, plant=make_state())
    assert set(modes) == {G36Mode.UNOCCUPIED} and not any(x.fan_on for x in cmds)


# ---------------------------------------------------------------- B.7 SAT reset
@pytest.mark.parametrize("t_out, expected", [(25.0, 12.0), (21.0, 12.0), (18.5, 15.0), (16.0, 18.0), (10.0, 18.0)])
def test_sat_reset_against_oat(design, make_obs, make_state, clock_factory, t_out, expected):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 8.0, 60.0)
    _, _, infos = run(c, clk, make_obs, 5, t_out=t_out, plant=make_state())
    # T-max = SP0 = 18 °C before Td + T; linear 18 -> 12 °C over OAT 16 -> 21 °C
    assert infos[-1]["sat_setpoint"] == pytest.approx(expected)


def test_sat_t_max_falls_with_requests(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 8.0, 60.0)
    # all zones 3.5 K above setpoint: 5 x 3 = 15 requests -> -0.6 + 0.1 = -0.5 K per 120 s
    _, _, infos = run(c, clk, make_obs, 15, t_zone=27.5, t_out=10.0, plant=make_state())
    assert infos[-1]["sat_requests"] == 15
    assert infos[12]["sat_t_max"] == pytest.approx(17.5)  # first T&R tick at 720 s
    assert infos[14]["sat_t_max"] == pytest.approx(17.0)


# ---------------------------------------------------------------- B.9 economizer
def test_economizer_high_limit_with_hold(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 8.0, 60.0)
    st = make_state(sat=16.0, oa_flow=0.3)  # SAT above setpoint: uTSup > 0, OA damper to max

    def econ(n, t_out):
        _, cmds, infos = run(c, clk, make_obs, n, t_out=t_out, plant=st)
        return [i["economizer_enabled"] for i in infos], cmds, infos

    en, cmds, _ = econ(30, 20.0)
    assert en[-1] == 1.0 and cmds[-1].oa_damper == pytest.approx(1.0)
    # above TCut = 21 °C (climate 5A): disabled at once, the enable was held > 600 s
    en, cmds, infos = econ(4, 21.5)
    assert en == [0.0] * 4
    # return damper fully open for 180 s; OA limited to its minimum after 15 s
    assert [x.return_damper for x in cmds[:3]] == [1.0] * 3
    assert cmds[1].oa_damper == pytest.approx(infos[1]["oa_damper_min"])
    assert cmds[3].oa_damper == pytest.approx(infos[3]["oa_damper_min"])
    # back below TCut - 1 K: the disabled state is held 600 s (10 steps from its start)
    en, _, _ = econ(8, 19.5)
    assert en == [0.0] * 6 + [1.0] * 2
    # enabled state held 600 s too
    en, _, _ = econ(12, 21.5)
    assert en == [1.0] * 8 + [0.0] * 4
    # between TCut - 1 K and TCut: stays disabled (hysteresis), long after the hold
    en, _, _ = econ(20, 20.5)
    assert set(en) == {0.0}


def test_min_oa_setpoint_for_this_building(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 8.0, 60.0)
    # zone flows 0.2 m³/s, SAT below zones (Ez = 1): Vou = min(V_ou, sum(Vpop + Vare)) = V_ou
    _, _, infos = run(c, clk, make_obs, 3, plant=make_state(zone_flow=0.2))
    v_ou = design.oa_uncorrected
    voz = (0.3e-3 + 0.125e-3) * design.floor_area
    ev = 1.0 + v_ou / 1.0 - voz.max() / 0.2
    assert infos[-1]["min_oa_setpoint"] == pytest.approx(min(v_ou / ev, design.oa_design_total))


def test_duct_pressure_tr_respects_design_max(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 8.0, 60.0)
    # every box starved: 15 requests -> +20 Pa per 120 s, capped at the 410 Pa duct maximum
    st = make_state(damper=1.0, zone_flow=0.01)
    _, cmds, infos = run(c, clk, make_obs, 120, t_zone=26.0, plant=st)
    p = np.array([x.duct_static_pressure_setpoint for x in cmds])
    assert p[0] == 120.0 and p[11] == 120.0
    assert infos[-1]["pressure_requests"] == 15
    assert p.max() == pytest.approx(410.0) and np.all(np.diff(p) >= -1e-9)


@pytest.mark.parametrize("dt", [30.0, 60.0])
def test_runs_a_day_at_both_steps(design, make_obs, make_state, clock_factory, dt):
    c = Guideline36Controller()
    c.reset(design, dt)
    clk = clock_factory(MON, 0.0, dt)
    modes, cmds, _ = run(c, clk, make_obs, int(86400 / dt), t_zone=25.0, plant=make_state())
    assert G36Mode.OCCUPIED in modes and modes[-1] == G36Mode.UNOCCUPIED
    for x in cmds:
        assert 0.0 <= x.oa_damper <= 1.0 and 0.0 <= x.return_damper <= 1.0
        assert 0.0 <= x.cooling_valve <= 1.0 and 25.0 <= x.duct_static_pressure_setpoint <= 410.0


def test_requests_suppressed_after_cool_down_setpoint_change(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    clk = clock_factory(MON, 4.9, 60.0)
    # zones 28 °C: cool-down from ~05:01 changes TCooSet 30 -> 24 °C, 4 K x 540 s/K > 1800 s
    modes, _, infos = run(c, clk, make_obs, 60, t_zone=28.0, plant=make_state())
    start = modes.index(G36Mode.COOL_DOWN)
    req = [i["sat_requests"] for i in infos]
    # during suppression only the loop level (1 per zone) can be sent
    assert max(req[start : start + 29]) <= 5
    assert req[start + 34] == 15  # 3 per zone once 1800 s have passed


def test_zone_cooling_loop_is_not_reset_while_it_runs():
    """G36 §5.3.4: the loop is disabled only when TZon is below the setpoint AND its output has
    been ~0 for 30 s; crossing the setpoint upwards while the loop still runs must not reset it
    (the reset threw the zone from its balancing airflow to the minimum: the limit cycle)."""
    from vavlab.control.g36_zone import G36Zone

    z = G36Zone(0.3, 0.05, 0.02, 0.01)
    for _ in range(20):  # 20 min 0.5 K above the 24 °C setpoint: the loop winds up
        u_hot = z.cooling_loop(24.5, 24.0, 60.0)
    # PI by hand, k = 0.1 /K, Ti = 120 s; the enabling step resets the output to 0 (I = -0.05),
    # the 19 later steps integrate 0.1 x 0.5 x 60/120 each: I = 0.425, u = I + 0.1 x 0.5 = 0.475
    assert u_hot == pytest.approx(0.475, rel=1e-9)
    for _ in range(3):  # 3 min 0.3 K below: past the 0.25 K hysteresis, output still > 0.01
        u_cold = z.cooling_loop(23.7, 24.0, 60.0)
    # I = 0.425 - 0.1 x 0.3 x 3 x 60/120 = 0.38, u = 0.38 - 0.03
    assert u_cold == pytest.approx(0.35, rel=1e-9)
    u_back = z.cooling_loop(24.05, 24.0, 60.0)  # the setpoint is crossed upwards again
    # not reset: I = 0.38 + 0.1 x 0.05 x 0.5 = 0.3825, u = 0.3825 + 0.005
    assert u_back == pytest.approx(0.3875, rel=1e-9)
    # a loop that really was disabled (output ~0 for 30 s, zone below the setpoint) restarts at 0
    for _ in range(30):
        z.cooling_loop(23.0, 24.0, 60.0)
    assert z.u_cool == 0.0
    assert z.cooling_loop(24.2, 24.0, 60.0) == 0.0  # reset: output = y_reset = 0
    assert z.cooling_loop(24.2, 24.0, 60.0) == pytest.approx(0.1 * 0.2 * 60 / 120, rel=1e-9)


def test_min_oa_limits_feed_forward_passes_the_setpoint(design, make_obs, make_state, clock_factory):
    """The damper limit signal is the mixing-box inverse along the OA-min / return-max sequence:
    at the limits the box passes the setpoint at the supply flow (the smaller of the measured
    one and the commanded box sum); the trim starts at 0 and, with the measured OA flow 0.1 m³/s
    short for ever, adds at most +0.2 [V_ot,design] of flow."""
    from vavlab.hvac.mixing import sequenced_dampers, size_mixing_box

    box = size_mixing_box(design.fan_nominal_mass_flow / 1.2)
    for oa_flow, steps, extra in ((None, 1, 0.0), (0.1, 200, 0.2 * design.oa_design_total)):
        c = Guideline36Controller()
        c.reset(design, 60.0)
        clk = clock_factory(MON, 9.0, 60.0)
        kw = {} if oa_flow is None else {"oa_flow": oa_flow}
        _, cmds, infos = run(c, clk, make_obs, steps, plant=make_state(zone_flow=0.2, **kw), t_out=30.0)
        info = infos[-1]
        v_sup = min(1.0, float(np.sum(cmds[-1].zone_flow_setpoint)))
        y_oa, y_ret = sequenced_dampers(info["y_min_oa"])
        assert info["oa_damper_min"] == pytest.approx(y_oa, abs=1e-12)
        passed = box.split(y_oa, y_ret)[0] * v_sup
        assert passed == pytest.approx(info["min_oa_setpoint"] + extra, rel=2e-3)
