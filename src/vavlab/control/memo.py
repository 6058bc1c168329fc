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


class _DayMemo:
    """One schedule object's answers, one dictionary per (day of week, holiday) keyed by the hour.

    The dictionary of a day type sits at index ``day_of_week + 8 * holiday``; a float key
    hashes faster than an (hour, day, holiday) tuple, and stays exact. A new schedule object
    empties them all and is read once by :meth:`_read`.
    """

    def __init__(self) -> None:
        self._schedule: StudySchedule | None = None
        self._days: list[dict[float, Any]] = [{} for _ in range(16)]
        self._size = 0

    def _day(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> dict[float, Any] | None:
        """The dictionary of this day type for ``schedule``, or None when ``hour`` or
        ``day_of_week`` is outside its range (the caller then asks the schedule itself, which
        raises its error or pulls round-off inside)."""
        if schedule is not self._schedule:
            self._schedule = schedule
            self._clear()
            self._read(schedule)
        if not (1 <= day_of_week <= 7 and 0.0 <= hour < 24.0):
            return None
        return self._days[day_of_week + (8 if holiday else 0)]

    def _read(self, schedule: StudySchedule) -> None:
        """Keep what the answers need from a new ``schedule`` (its fields: it is frozen)."""

    def _keep(self, memo: dict[float, Any], hour: float, value: Any) -> None:
        if self._size >= MEMO_SIZE:
            self._clear()
        memo[hour] = value
        self._size += 1

    def _clear(self) -> None:
        for memo in self._days:
            memo.clear()
        self._size = 0


class HVACStatusMemo(_DayMemo):
    """``schedule.hvac_status(hour, day_of_week, holiday)``, memoised per schedule object."""

    def __init__(self) -> None:
        super().__init__()
        self._fields: tuple[float, float, Any, bool] = (0.0, 0.0, (), False)

    def _read(self, schedule: StudySchedule) -> None:
        self._fields = (schedule.hvac_start, schedule.hvac_stop, schedule.working_days, bool(schedule.holidays_off))

    def status(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> tuple[bool, float]:
        """(HVAC available, time to the next HVAC start [s]) as ``schedule.hvac_status`` gives them."""
        memo = self._day(schedule, hour, day_of_week, holiday)
        if memo is None:
            return schedule.hvac_status(hour, day_of_week, holiday)
        hit = memo.get(hour)
        if hit is None:
            # the schedule's own arithmetic (StudySchedule.hvac_status calls the same function
            # after checking the inputs, which are in range here)
            start, stop, days, off = self._fields
            hit = weekly.hvac_status(start, stop, days, off, hour, day_of_week, holiday)
            self._keep(memo, hour, hit)
        return hit


class OccupancyMemo(_DayMemo):
    """``schedule.occupancy_fraction(hour, day_of_week, holiday)``, memoised per schedule object."""

    def __init__(self) -> None:
        super().__init__()
        self._fields: tuple[Any, Any, bool] = ((), (), False)

    def _read(self, schedule: StudySchedule) -> None:
        self._fields = (schedule.occupancy_profile, schedule.working_days, bool(schedule.holidays_off))

    def fraction(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> float:
        """Occupancy fraction [-] as ``schedule.occupancy_fraction`` gives it."""
        memo = self._day(schedule, hour, day_of_week, holiday)
        if memo is None:
            return float(schedule.occupancy_fraction(hour, day_of_week, holiday))
        hit = memo.get(hour)
        if hit is None:
            profile, days, off = self._fields  # as StudySchedule.occupancy_fraction computes it
            hit = weekly.occupancy_fraction(profile, weekly.is_working_day(days, off, day_of_week, holiday), hour)
            self._keep(memo, hour, hit)
        return hit
