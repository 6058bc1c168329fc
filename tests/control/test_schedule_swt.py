"""Study schedule (system.md §2) and the SWT reset curve (sequences.md §4 Strategy A)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vavlab.control.schedule import StudySchedule
from vavlab.control.swt import ChilledWaterReset, chw_setpoint_curve

MON, FRI, SAT, SUN = 2, 6, 7, 1


@pytest.mark.parametrize(
    "hour, dow, holiday, expected",
    [
        (5.99, MON, False, False),
        (6.0, MON, False, True),
        (18.99, FRI, False, True),
        (19.0, MON, False, False),
        (10.0, SAT, False, False),
        (10.0, SUN, False, False),
        (10.0, MON, True, False),
    ],
)
def test_hvac_available(hour, dow, holiday, expected):
    assert StudySchedule().hvac_available(hour, dow, holiday) is expected


def test_holidays_configurable_and_occupied_window():
    assert StudySchedule(holidays_off=False).hvac_available(10.0, MON, True)
    s = StudySchedule()
    assert not s.occupied(7.5, MON) and s.occupied(8.0, MON) and not s.occupied(19.0, MON)


@pytest.mark.parametrize(
    "hour, frac",
    [
        (3.0, 0.0),
        (6.5, 0.1),
        (7.5, 0.2),
        (10.0, 0.95),
        (12.5, 0.5),
        (15.0, 0.95),
        (17.5, 0.3),
        (19.0, 0.1),
        (22.0, 0.05),
    ],
)
def test_occupancy_fraction_weekday(hour, frac):
    s = StudySchedule()
    assert s.occupancy_fraction(hour, MON) == frac
    assert s.occupancy_fraction(hour, SAT) == 0.0


@pytest.mark.parametrize(
    "hour, dow, holiday, hours_to_start",
    [
        (5.0, MON, False, 1.0),  # same morning
        (6.0, MON, False, 24.0),  # during operation: the next day's start
        (19.0, FRI, False, 59.0),  # Friday evening -> Monday 06:00
        (10.0, SAT, False, 44.0),
        (5.0, MON, True, 25.0),  # holiday Monday -> Tuesday
    ],
)
def test_time_to_next_start(hour, dow, holiday, hours_to_start):
    t = StudySchedule().time_to_next_hvac_start(hour, dow, holiday)
    assert t == pytest.approx(hours_to_start * 3600.0)


def test_schedule_rejects_bad_input():
    with pytest.raises(ValueError, match=re.escape("day_of_week must be 1 (Sunday) ... 7 (Saturday), got 0")):
        StudySchedule().hvac_available(10.0, 0)
    with pytest.raises(ValueError, match="hvac window"):
        StudySchedule(hvac_start=19.0, hvac_stop=6.0)


def test_swt_curve_points():
    # 6 °C at OAT >= 27, 10 °C at OAT <= 16, linear: 21.5 °C is the midpoint -> 8 °C
    assert chw_setpoint_curve(30.0) == 6.0
    assert chw_setpoint_curve(12.0) == 10.0
    assert chw_setpoint_curve(21.5) == pytest.approx(8.0)
    np.testing.assert_allclose(chw_setpoint_curve(np.array([16.0, 27.0])), [10.0, 6.0])


def test_swt_forcing_period_and_rate_limit():
    r = ChilledWaterReset()
    ys = [r.update(12.0, True, 60.0) for _ in range(70)]  # target 10 °C
    # forced to 6 °C for t < 1800 s; from t = 1800 s every 300 s +0.5 K
    assert ys[:30] == [6.0] * 30
    assert ys[30] == pytest.approx(6.5) and ys[34] == pytest.approx(6.5)
    assert ys[35] == pytest.approx(7.0)
    assert ys[30 + 5 * 7] == pytest.approx(10.0)  # 8 evaluations of 0.5 K
    assert ys[-1] == pytest.approx(10.0)
    # AHU off then on: back to 6 °C and forced again
    assert r.update(12.0, False, 60.0) == 6.0
    assert [r.update(12.0, True, 60.0) for _ in range(30)] == [6.0] * 30


def test_swt_works_at_30s():
    r = ChilledWaterReset()
    ys = [r.update(21.5, True, 30.0) for _ in range(121)]
    assert ys[59] == 6.0 and ys[60] == pytest.approx(6.5)  # t = 1800 s
    assert ys[80] == pytest.approx(7.5)  # t = 2400 s: third evaluation
    assert ys[120] == pytest.approx(8.0)  # the curve value, reached at the 4th (t = 2700 s)


def test_hour_round_off_tolerated():
    s = StudySchedule()
    assert s.hvac_available(5.9999999999, MON)  # sums of step fractions
    assert s.occupancy_fraction(-1e-12, MON) == 0.0
    with pytest.raises(ValueError, match=re.escape("hour must be in [0, 24), got 24.5")):
        s.hvac_available(24.5, MON)


def test_hvac_status_matches_separate_calls():
    s = StudySchedule()
    for dow in range(1, 8):
        for hour in np.arange(0.0, 24.0, 0.25):
            for hol in (False, True):
                assert s.hvac_status(hour, dow, hol) == (
                    s.hvac_available(hour, dow, hol),
                    s.time_to_next_hvac_start(hour, dow, hol),
                )


def test_status_memo_answers_as_the_schedule_and_follows_a_new_one():
    """The controllers' memo of ``hvac_status`` gives the schedule's own answers (every 60 s
    step of a week, both holiday flags), and a different schedule object gets its own."""
    from vavlab.control.memo import HVACStatusMemo

    memo = HVACStatusMemo()
    default = StudySchedule()
    late = StudySchedule(hvac_start=7.0, hvac_stop=20.0)
    for sched in (default, late, default):  # switching back and forth: no stale answers
        for dow in range(1, 8):
            for holiday in (False, True):
                for k in range(1440):
                    hour = k / 60.0
                    assert memo.status(sched, hour, dow, holiday) == sched.hvac_status(hour, dow, holiday)
    # by hand: Monday 06:30 is available under the default window, not under 7-20 h; at 06:30
    # the late schedule starts in 30 min
    assert memo.status(default, 6.5, 2, False) == (True, default.time_to_next_hvac_start(6.5, 2))
    assert memo.status(late, 6.5, 2, False) == (False, 1800.0)
    # round-off just outside [0, 24) is pulled inside by the schedule, whose answer the memo gives
    for hour in (-5e-7, 24.0 - 1e-7, 24.0 + 5e-7):
        for dow in (1, 2, 6, 7):
            assert memo.status(late, hour, dow, False) == late.hvac_status(hour, dow, False)
    with pytest.raises(ValueError, match="hour"):
        memo.status(default, 24.5, 2, False)


def test_occupancy_memo_answers_as_the_schedule_and_follows_a_new_one():
    """The loop's memo of ``occupancy_fraction`` gives the schedule's own fraction at every 5-min
    zone-step start of a week (both holiday flags), per schedule object, and passes a bad day
    of week to the schedule, which raises its own error."""
    from vavlab.control.memo import OccupancyMemo

    memo = OccupancyMemo()
    default = StudySchedule()
    other = StudySchedule(occupancy_profile=((0.0, 12.0, 0.25), (12.0, 24.0, 0.75)))
    for sched in (default, other, default):  # switching back and forth: no stale answers
        for dow in range(1, 8):
            for holiday in (False, True):
                for k in range(288):
                    hour = k / 12.0
                    got = memo.fraction(sched, hour, dow, holiday)
                    assert type(got) is float and got == sched.occupancy_fraction(hour, dow, holiday)
    # by hand: Monday 13:00 under the second profile is 0.75; Sunday (1) is not a working day
    assert memo.fraction(other, 13.0, 2, False) == 0.75 and memo.fraction(other, 13.0, 1, False) == 0.0
    with pytest.raises(ValueError):
        memo.fraction(default, 10.0, 9, False)
