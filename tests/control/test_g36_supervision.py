"""Guideline 36 as the supervisor's prior: G36's set-point adjustments and the ``"g36"`` action set.

Hand values from the B.7 reset (12–18 °C over OAT 21–16 °C, T-max = 18 °C before the first T&R
tick) and the SWT reset (6 °C for 30 min after the AHU start); a zero adjustment must be plain
G36's commands, bit for bit.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from control_testutils import run

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.g36 import G36Mode, Guideline36Controller
from vavlab.control.hybrid import (
    ACTION_SETS,
    G36Adjustment,
    HybridController,
    SupervisoryActionSpace,
    actions_of_length,
)
from vavlab.errors import ConfigError

MON = 2


def _same_commands(a, b) -> None:
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
        elif isinstance(x, float) and x != x:
            assert y != y, f.name  # NaN (coil off) on both
        else:
            assert x == y, f.name


def _day(make_obs, make_state, clock, n):
    """Observations of a morning: cold zones before occupancy, then occupied, OAT and zones varying."""
    out = []
    for k in range(n):
        t_zone = [26.0 + 0.8 * np.sin(k / 37.0 + i) for i in range(5)]
        out.append(
            make_obs(
                hour=clock.hour,
                day_of_week=clock.dow,
                dt=clock.dt,
                t_zone=t_zone,
                t_out=17.0 + 6.0 * np.sin(k / 90.0),
                plant=make_state(sat=13.0 + np.sin(k / 20.0), oa_flow=0.3),
            )
        )
        clock.advance()
    return out


def test_zero_adjustment_is_plain_g36_bit_for_bit(design, make_obs, make_state, clock_factory):
    """The g36 hybrid holding the zero action (and the offsets written as 0 each step) gives plain
    G36's commands over 400 steps of cool-down and occupied operation."""
    obs = _day(make_obs, make_state, clock_factory(MON, 2.5, 60.0), 400)
    plain = Guideline36Controller()
    plain.reset(design, 60.0)
    hyb = HybridController(actions="g36")
    hyb.reset(design, 60.0)
    hyb.hold(G36Adjustment(0.0, 0.0, 0.0))
    modes = set()
    for o in obs:
        _same_commands(hyb.predict(o), plain.predict(o))
        modes.add(plain.mode)
        assert hyb.applied == (0.0, 0.0, 0.0)
    assert {G36Mode.COOL_DOWN, G36Mode.OCCUPIED} <= modes


@pytest.mark.parametrize(
    "t_out, offset, expected, applied",
    [(18.5, 1.0, 16.0, 1.0), (18.5, -2.0, 13.0, -2.0), (10.0, 1.0, 18.0, 0.0), (25.0, -1.0, 12.0, 0.0)],
)
def test_sat_offset_moves_the_reset_and_is_clamped(
    design, make_obs, make_state, clock_factory, t_out, offset, expected, applied
):
    # the reset: 18 -> 12 °C over OAT 16 -> 21 °C (18.5 °C: 15 °C); clamped to [12, 18] °C
    c = Guideline36Controller()
    c.report_offsets = True
    c.reset(design, 60.0)
    c.sat_offset = offset
    _, _, infos = run(c, clock_factory(MON, 8.0, 60.0), make_obs, 5, t_out=t_out, plant=make_state())
    assert infos[-1]["sat_setpoint"] == pytest.approx(expected, abs=1e-12)
    assert infos[-1]["applied_sat_offset"] == pytest.approx(applied, abs=1e-12)


def test_sat_offset_leaves_cool_down_and_warm_up_alone(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.report_offsets = True
    c.reset(design, 60.0)
    c.sat_offset = 1.5
    # cool-down (05:10, warm zones): G36 intent Min_ClgSAT = 12 °C, untouched
    _, _, infos = run(c, clock_factory(MON, 5.1, 60.0), make_obs, 10, t_zone=27.0, plant=make_state())
    assert c.mode == G36Mode.COOL_DOWN and infos[-1]["sat_setpoint"] == 12.0
    assert infos[-1]["applied_sat_offset"] == 0.0
    # warm-up (05:10, cold zones): the heating setpoint 35 °C, untouched
    w = Guideline36Controller()
    w.reset(design, 60.0)
    w.sat_offset = 1.5
    _, _, infos = run(w, clock_factory(MON, 5.1, 60.0), make_obs, 10, t_zone=16.0, plant=make_state())
    assert w.mode == G36Mode.WARM_UP and infos[-1]["sat_setpoint"] == 35.0


@pytest.mark.parametrize("offset, expected", [(1.0, 7.0), (2.5, 8.5), (-3.0, 4.0)])
def test_chw_offset_moves_the_swt_and_is_clamped(design, make_obs, make_state, clock_factory, offset, expected):
    # the first 30 min after the AHU start the SWT reset holds 6 °C; the chiller's 4–15 °C clamp
    c = Guideline36Controller()
    c.reset(design, 60.0)
    c.chw_offset = offset
    _, cmds, infos = run(c, clock_factory(MON, 8.0, 60.0), make_obs, 5, t_out=30.0, plant=make_state())
    assert cmds[-1].chw_supply_setpoint == pytest.approx(expected, abs=1e-12)
    assert c.applied_chw_offset == pytest.approx(expected - 6.0, abs=1e-12)
    assert c.swt.y == 6.0  # the reset's own (rate-limited) state is not moved


def _run_hybrid(ctrl, clock, make_obs, n, **obs_kw):
    cmds, infos = [], []
    for _ in range(n):
        cmds.append(ctrl.predict(make_obs(hour=clock.hour, day_of_week=clock.dow, dt=clock.dt, **obs_kw)))
        infos.append(ctrl.info())
        clock.advance()
    return None, cmds, infos


def test_g36_hybrid_applies_offsets_at_operating_instants_only(design, make_obs, make_state, clock_factory):
    hyb = HybridController(actions="g36")
    hyb.reset(design, 60.0)
    hyb.hold(G36Adjustment(sat_offset=1.0, chw_offset=1.0, zone_offset=0.5))
    _, cmds, infos = _run_hybrid(hyb, clock_factory(MON, 8.0, 60.0), make_obs, 5, t_out=18.5, plant=make_state())
    assert infos[-1]["g36_sat_setpoint"] == pytest.approx(16.0)
    assert infos[-1]["g36_cooling_setpoint"] == pytest.approx(24.5)
    assert cmds[-1].chw_supply_setpoint == pytest.approx(7.0)
    assert hyb.applied == pytest.approx((1.0, 1.0, 0.5))
    # 22:00, zones warm (set-up: G36 runs the fan on its reset), outside operating hours: plain G36
    _, cmds, infos = _run_hybrid(hyb, clock_factory(MON, 22.0, 60.0), make_obs, 3, t_zone=30.5, plant=make_state())
    assert hyb.base.mode == G36Mode.SET_UP
    assert hyb.applied == (0.0, 0.0, 0.0) and infos[-1]["g36_cooling_setpoint"] == 30.0
    assert hyb.base.sat_offset == 0.0 and hyb.base.chw_offset == 0.0


def test_g36_action_set_space_and_errors(design):
    space = SupervisoryActionSpace.for_design(design, actions="g36")
    assert space.names == ACTION_SETS["g36"] == ("sat_offset", "chw_offset", "zone_offset")
    np.testing.assert_array_equal(space.low, [-2.0, -3.0, -1.0])
    np.testing.assert_array_equal(space.high, [2.0, 3.0, 1.0])
    assert np.all((space.low + space.high) / 2 == 0.0)  # the zero action, G36, is the Box's centre
    assert space.from_array(np.array([0.5, -1.0, 0.25])) == G36Adjustment(0.5, -1.0, 0.25)
    # a model of 3 actions whose record does not name its set is still the paper's
    assert actions_of_length(3) == "paper" and actions_of_length(4) == "extended"
    with pytest.raises(ConfigError, match="Guideline36Controller"):
        HybridController(ASHRAE2006Controller(), actions="g36")
    with pytest.raises(ConfigError, match="ASHRAE2006Controller"):
        HybridController(Guideline36Controller(), actions="paper")


def test_plain_g36_info_keeps_its_keys(design, make_obs, make_state, clock_factory):
    c = Guideline36Controller()
    c.reset(design, 60.0)
    _, _, infos = run(c, clock_factory(MON, 8.0, 60.0), make_obs, 2, plant=make_state())
    assert not {"sat_offset", "chw_offset", "applied_sat_offset", "applied_chw_offset"} & set(infos[-1])
