"""CDL-equivalent blocks against hand-computed values (sequences.md §0, B.1, B.5, §1)."""

from __future__ import annotations

import math
import re

import pytest

from vavlab.control.blocks import (
    PI,
    FirstOrderHold,
    GreaterThreshold,
    Hysteresis,
    RateLimiter,
    SystemHysteresis,
    TimeSuppression,
    TrimAndRespond,
    TrueDelay,
    TrueFalseHold,
    TrueHold,
    ZeroOrderHold,
    linear_map,
)

TOL = 1e-9  # exact arithmetic up to float round-off


# ---------------------------------------------------------------- PI
def test_pi_reverse_and_direct_acting_hand_values():
    # k = 0.5, Ti = 100 s, dt = 10 s, e = 1: y1 = 0.5 + 0.05, y2 = 0.5 + 0.10
    rev = PI(0.5, 100.0, reverse_acting=True)
    assert rev.update(1.0, 0.0, 10.0) == pytest.approx(0.55, abs=TOL)
    assert rev.update(1.0, 0.0, 10.0) == pytest.approx(0.60, abs=TOL)
    direct = PI(0.5, 100.0, reverse_acting=False)
    assert direct.update(0.0, 1.0, 10.0) == pytest.approx(0.55, abs=TOL)
    # reverse-acting with the measurement above the setpoint goes to the lower limit
    assert PI(0.5, 100.0).update(0.0, 1.0, 10.0) == 0.0


def test_pi_normalisation():
    # r = 2: e = (1 - 0)/2 = 0.5 -> y = 0.5*0.5 + 0.5/100*0.5*10 = 0.275
    assert PI(0.5, 100.0, r=2.0).update(1.0, 0.0, 10.0) == pytest.approx(0.275, abs=TOL)


def test_pi_back_calculation_bounds_the_integrator():
    # k = 1, Ti = 10, Ni = 0.9, dt = 1, e = 2 held, y_max = 1. Per step: I' = I + 0.2,
    # v = 2 + I', I = I' + a*(1 - v) with a = 1 - exp(-1/9). Fixed point I* = 0.2(1-a)/a - 1.
    a = 1.0 - math.exp(-1.0 / 9.0)
    i_star = 0.2 * (1.0 - a) / a - 1.0
    pi = PI(1.0, 10.0, y_min=-1.0, y_max=1.0, reverse_acting=True)
    for _ in range(2000):
        assert pi.update(2.0, 0.0, 1.0) == 1.0
    # error reverses to -0.5: I = I* - 0.05, y = -0.5 + I (without anti-windup I would be ~400)
    assert pi.update(-0.5, 0.0, 1.0) == pytest.approx(-0.5 + i_star - 0.05, abs=1e-6)


def test_pi_reset_on_rising_trigger_edge():
    # A2006 SAT loop: k = 0.01/K, Ti = 120 s, direct acting, reset to -0.5; TSup 14 vs 12 °C
    pi = PI(0.01, 120.0, y_min=-1.0, y_max=1.0, reverse_acting=False, y_reset=-0.5)
    assert pi.update(12.0, 14.0, 60.0, trigger=True) == pytest.approx(-0.5, abs=TOL)
    # then integrates 0.01/120*2*60 = 0.01 per step
    assert pi.update(12.0, 14.0, 60.0, trigger=True) == pytest.approx(-0.49, abs=TOL)
    assert pi.update(12.0, 14.0, 60.0, trigger=False) == pytest.approx(-0.48, abs=TOL)
    assert pi.update(12.0, 14.0, 60.0, trigger=True) == pytest.approx(-0.5, abs=TOL)


def test_pi_rejects_bad_parameters():
    with pytest.raises(ValueError, match=re.escape("Ti must be > 0, got 0.0")):
        PI(0.1, 0.0)
    with pytest.raises(ValueError, match="y_min < y_max"):
        PI(0.1, 10.0, y_min=1.0, y_max=0.0)


# ---------------------------------------------------------------- T&R
def pressure_tr() -> TrimAndRespond:
    # B.6 duct static pressure values, max 410 Pa
    return TrimAndRespond(120.0, 25.0, 410.0, 600.0, 120.0, 2, -12.0, 15.0, 32.0)


@pytest.mark.parametrize("dt", [60.0, 30.0])
def test_tr_no_change_before_td_plus_t_then_trim_and_respond(dt):
    tr = pressure_tr()
    n_before = int(round(720.0 / dt))  # steps at t = 0 ... 720 - dt
    for _ in range(n_before):
        assert tr.update(3, True, dt) == 120.0
    # t = 720 s = Td + T: one excess request (R - I = 1) -> -12 + 15 = +3 Pa
    assert tr.update(3, True, dt) == pytest.approx(123.0)
    for _ in range(n_before // 6 - 1):  # held until the next tick at 840 s
        assert tr.update(3, True, dt) == pytest.approx(123.0)
    assert tr.update(3, True, dt) == pytest.approx(126.0)


def test_tr_response_capped_and_trim_only_and_clamp():
    tr = pressure_tr()
    for _ in range(12):
        tr.update(0, True, 60.0)
    # R - I = 3: 3*15 = 45 capped at 32 -> -12 + 32 = +20
    assert tr.update(5, True, 60.0) == pytest.approx(140.0)
    tr.update(5, True, 60.0)
    # R = I: trim only
    assert tr.update(2, True, 60.0) == pytest.approx(128.0)
    for _ in range(40):
        y = tr.update(0, True, 60.0)
    assert y == 25.0  # clamped at the minimum


def test_tr_back_to_sp0_when_device_off_and_restart_delay():
    tr = pressure_tr()
    for _ in range(30):
        tr.update(10, True, 60.0)
    assert tr.y > 120.0
    assert tr.update(10, False, 60.0) == 120.0
    for _ in range(12):  # delay restarts with the device
        assert tr.update(10, True, 60.0) == 120.0
    assert tr.update(10, True, 60.0) == pytest.approx(140.0)


def test_tr_sat_signs():
    # B.7 T-max: trim +0.1, respond -0.2, max -0.6; R = 4 -> +0.1 - 0.4 = -0.3 K
    tr = TrimAndRespond(18.0, 12.0, 18.0, 600.0, 120.0, 2, 0.1, -0.2, -0.6)
    for _ in range(12):
        tr.update(4, True, 60.0)
    assert tr.update(4, True, 60.0) == pytest.approx(17.7)
    with pytest.raises(ValueError, match="opposite signs"):
        TrimAndRespond(18.0, 12.0, 18.0, 600.0, 120.0, 2, -0.1, -0.2, -0.6)


# ---------------------------------------------------------------- logic blocks
def test_hysteresis_and_greater_threshold():
    h = Hysteresis(0.0, 1.0)
    assert [h.update(u) for u in (0.5, 1.1, 0.5, 0.0, -0.1, 0.5)] == [False, True, True, True, False, False]
    g = GreaterThreshold(0.1, 0.09)  # SystemHysteresis enable: on > 0.1, off <= 0.01
    assert [g.update(u) for u in (0.1, 0.11, 0.02, 0.01, 0.05)] == [False, True, True, False, False]


def test_true_delay_must_persist():
    d = TrueDelay(30.0)
    assert d.update(True, 60.0) is False  # elapsed 0 s
    assert d.update(True, 60.0) is True  # elapsed 60 s >= 30 s
    assert d.update(False, 60.0) is False
    assert d.update(True, 60.0) is False  # restarts after an interruption
    d120 = TrueDelay(120.0)
    assert [d120.update(True, 30.0) for _ in range(5)] == [False, False, False, False, True]


def test_true_hold_min_on_time():
    h = TrueHold(14400.0)
    assert h.update(True, 60.0)
    states = [h.update(False, 60.0) for _ in range(240)]
    assert all(states[:239]) and not states[239]  # false after 240 steps = 14 400 s


def test_true_false_hold():
    h = TrueFalseHold(600.0, 600.0)
    assert h.update(True, 60.0)
    out = [h.update(False, 60.0) for _ in range(10)]
    assert out == [True] * 9 + [False]  # the true value is held 600 s
    out = [h.update(True, 60.0) for _ in range(10)]
    assert out == [False] * 9 + [True]


def test_rate_limiter():
    r = RateLimiter(0.01)
    assert r.update(5.0, 60.0) == 5.0
    assert r.update(10.0, 60.0) == pytest.approx(5.6)
    assert r.update(0.0, 60.0) == pytest.approx(5.0)


def test_zero_and_first_order_hold():
    z = ZeroOrderHold(120.0)
    assert [z.update(float(k), 60.0) for k in range(5)] == [0.0, 0.0, 2.0, 2.0, 4.0]
    f = FirstOrderHold(120.0)
    # ramp u = t sampled at 0 and 120 s; extrapolation reproduces the ramp from the 2nd sample
    ys = [f.update(60.0 * k, 60.0) for k in range(5)]
    assert ys == pytest.approx([0.0, 0.0, 120.0, 180.0, 240.0])


def test_time_suppression_example():
    # sequences.md B.5: setpoint 30 -> 24 °C with TZon = 28 °C: min(4*540, 1800) = 1800 s
    s = TimeSuppression()
    for _ in range(4):
        assert s.update(30.0, 28.0, 60.0)
    out = [s.update(24.0, 28.0, 60.0) for _ in range(32)]
    # detected at the sample of t = 240 s (4th step); suppressed until 240 + 1800 s
    assert s.duration == pytest.approx(1800.0)
    assert out[:30] == [False] * 30 and out[30] and out[31]
    # TZon 25 °C: 1 K * 540 s/K = 540 s
    s2 = TimeSuppression()
    s2.update(30.0, 25.0, 60.0)
    s2.update(30.0, 25.0, 60.0)
    s2.update(24.0, 25.0, 60.0)
    assert s2.duration == pytest.approx(540.0)
    # a change below dT_hys = 0.25 K is no change
    s3 = TimeSuppression()
    s3.update(24.0, 28.0, 60.0)
    s3.update(24.0, 28.0, 60.0)
    assert s3.update(24.2, 28.0, 60.0)


def test_system_hysteresis():
    v = SystemHysteresis()
    assert v.update(0.5, True, 60.0) == 0.0  # 30 s true delay not yet passed
    assert v.update(0.5, True, 60.0) == 0.5
    assert v.update(0.0, True, 60.0) == 0.0 and v.pump_on  # held on 4 h
    assert v.update(0.3, False, 60.0) == 0.0 and not v.pump_on  # valve 0 with the fan off
    assert v.update(0.3, True, 60.0) == 0.3


def test_linear_map_clamps():
    assert linear_map(-1.0, 0.0, 0.5, 0.0, 1.0) == 0.0
    assert linear_map(0.25, 0.0, 0.5, 0.0, 1.0) == 0.5
    assert linear_map(0.75, 0.5, 1.0, 1.0, 0.0) == 0.5
    assert linear_map(2.0, 0.5, 1.0, 1.0, 0.0) == 0.0
