"""Memos of a schedule's HVAC status and occupancy for the compiled loop (a compiled module).

A :class:`~vavlab.control.schedule.StudySchedule` is a frozen value: its ``hvac_status(hour,
day_of_week, holiday)`` and ``occupancy_fraction(...)`` are pure functions of the three
arguments. The HVAC steps of every day start at the same hours, so a month asks about 1 440
distinct (hour, day) pairs tens of thousands of times; :class:`HVACStatusMemo` (the
controllers, every HVAC step) and :class:`OccupancyMemo` (the observation, every zone step)
answer the repeats from a dictionary instead of calling the schedule again (≈ 0.1 µs instead
of ≈ 3 µs).
"""

from __future__ import annotations

from typing import Any, Final

from vavlab.control import weekly
from vavlab.control.schedule import StudySchedule

#: Entries kept (a year of 60 s steps on 7 day types is 10 080 per holiday flag); beyond, the memo restarts.
MEMO_SIZE: Final = 100_000


class HVACStatusMemo:
    """``schedule.hvac_status(hour, day_of_week, holiday)``, memoised per schedule object."""

    def __init__(self) -> None:
        self._schedule: StudySchedule | None = None
        # one memo per (day of week, holiday), at index day_of_week + 8 * holiday, keyed by
        # the hour: a float key hashes faster than an (hour, day, holiday) tuple, and stays exact
        self._days: list[dict[float, tuple[bool, float]]] = [{} for _ in range(16)]
        self._size = 0
        self._fields: tuple[float, float, Any, bool] = (0.0, 0.0, (), False)  # the schedule's, read once

    def status(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> tuple[bool, float]:
        """(HVAC available, time to the next HVAC start [s]) as ``schedule.hvac_status`` gives them."""
        if schedule is not self._schedule:
            self._schedule = schedule
            self._clear()
            self._fields = (schedule.hvac_start, schedule.hvac_stop, schedule.working_days, schedule.holidays_off)
        if not (1 <= day_of_week <= 7 and 0.0 <= hour < 24.0):
            return schedule.hvac_status(hour, day_of_week, holiday)  # raises, or pulls round-off in
        memo = self._days[day_of_week + (8 if holiday else 0)]
        hit = memo.get(hour)
        if hit is None:
            # the schedule's own arithmetic (StudySchedule.hvac_status calls the same function
            # after checking the inputs, which are in range here)
            start, stop, days, off = self._fields
            hit = weekly.hvac_status(start, stop, days, off, hour, day_of_week, holiday)
            if self._size >= MEMO_SIZE:
                self._clear()
            memo[hour] = hit
            self._size += 1
        return hit

    def _clear(self) -> None:
        for memo in self._days:
            memo.clear()
        self._size = 0


class OccupancyMemo:
    """``schedule.occupancy_fraction(hour, day_of_week, holiday)``, memoised per schedule object."""

    def __init__(self) -> None:
        self._schedule: StudySchedule | None = None
        self._days: list[dict[float, float]] = [{} for _ in range(16)]  # as HVACStatusMemo's
        self._size = 0
        self._fields: tuple[Any, Any, bool] = ((), (), False)  # the schedule's, read once

    def fraction(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> float:
        """Occupancy fraction [-] as ``schedule.occupancy_fraction`` gives it."""
        if schedule is not self._schedule:
            self._schedule = schedule
            self._clear()
            self._fields = (schedule.occupancy_profile, schedule.working_days, schedule.holidays_off)
        if not (1 <= day_of_week <= 7 and 0.0 <= hour < 24.0):
            return float(schedule.occupancy_fraction(hour, day_of_week, holiday))  # raises, or pulls round-off in
        memo = self._days[day_of_week + (8 if holiday else 0)]
        hit = memo.get(hour)
        if hit is None:
            profile, days, off = self._fields  # as StudySchedule.occupancy_fraction computes it
            hit = weekly.occupancy_fraction(profile, weekly.is_working_day(days, off, day_of_week, holiday), hour)
            if self._size >= MEMO_SIZE:
                self._clear()
            memo[hour] = hit
            self._size += 1
        return hit

    def _clear(self) -> None:
        for memo in self._days:
            memo.clear()
        self._size = 0
