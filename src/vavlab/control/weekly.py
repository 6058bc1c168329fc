"""The arithmetic of the weekly study schedule, on validated inputs (a compiled module).

:class:`~vavlab.control.schedule.StudySchedule` validates its arguments and calls these pure
functions; the compiled memos of :mod:`vavlab.control.memo` call them directly (with the
schedule's fields) when the inputs are already in range, so that a memo miss runs no
interpreted code. One implementation serves both, so they cannot drift apart.

Inputs: ``hour`` is the hour of day at the start of the step [h], ``0 <= hour < 24``;
``day_of_week`` the EnergyPlus day of week, 1 = Sunday ... 7 = Saturday; ``holiday`` whether the
day is a holiday in the building model.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

#: Hour tolerance [h] (3.6 ms): step start times summed from fractions of an hour may land a
#: hair before a schedule boundary (5.9999999 h must count as 06:00).
EPS_H: Final = 1e-6


def is_working_day(working_days: Sequence[int], holidays_off: bool, day_of_week: object, holiday: bool) -> bool:
    """A working day: in ``working_days`` and not a holiday when ``holidays_off`` (``day_of_week``
    as given: anything that compares with the ints of ``working_days``)."""
    return day_of_week in working_days and not (holiday and holidays_off)


def in_window(start: float, stop: float, working: bool, hour: float) -> bool:
    """``working`` and ``start <= hour + EPS_H < stop`` [h]."""
    h = hour + EPS_H
    return working and start <= h < stop


def occupancy_fraction(profile: Sequence[tuple[float, float, float]], working: bool, hour: float) -> float:
    """The fraction [-] of the ``(start h, end h, fraction)`` row holding ``hour + EPS_H``
    (the last row's past the end), 0 on a day that is not a working day."""
    if not working:
        return 0.0
    h = hour + EPS_H
    for a, b, f in profile:
        if a <= h < b:
            return f
    return profile[-1][2]


def time_to_next_start(
    hvac_start: float,
    working_days: Sequence[int],
    holidays_off: bool,
    hour: float,
    day_of_week: int,
    holiday: bool,
) -> float:
    """Time until the next HVAC start [s], strictly after ``hour`` (``tNexOcc``); future days
    are taken as no holidays. A week without a working day raises ``RuntimeError``."""
    for k in range(8):
        dow = (day_of_week - 1 + k) % 7 + 1
        if k == 0:
            working = is_working_day(working_days, holidays_off, dow, holiday)
        else:
            working = dow in working_days
        start = 24.0 * k + hvac_start
        if working and start > hour + EPS_H:
            return (start - hour) * 3600.0
    raise RuntimeError("no HVAC start within a week")


def hvac_status(
    hvac_start: float,
    hvac_stop: float,
    working_days: Sequence[int],
    holidays_off: bool,
    hour: float,
    day_of_week: int,
    holiday: bool,
) -> tuple[bool, float]:
    """(HVAC available, time to the next HVAC start [s]) in one call."""
    working = is_working_day(working_days, holidays_off, day_of_week, holiday)
    h = hour + EPS_H
    if h < hvac_start and working:
        return False, (hvac_start - hour) * 3600.0
    return (
        working and hvac_start <= h < hvac_stop,
        time_to_next_start(hvac_start, working_days, holidays_off, hour, day_of_week, holiday),
    )
