"""Memo of a schedule's HVAC status for the compiled controllers (a compiled module).

A :class:`~vavlab.control.schedule.StudySchedule` is a frozen value: its ``hvac_status(hour,
day_of_week, holiday)`` is a pure function of the three arguments. The HVAC steps of every
day start at the same hours, so a month asks about 1 440 distinct (hour, day) pairs tens of
thousands of times; :class:`HVACStatusMemo` answers the repeats from a dictionary instead of
calling the schedule again (≈ 0.1 µs instead of ≈ 3 µs per HVAC step).
"""

from __future__ import annotations

from typing import Final

from vavlab.control.schedule import StudySchedule

#: Entries kept (a year of 60 s steps on 7 day types is 10 080 per holiday flag); beyond, the memo restarts.
MEMO_SIZE: Final = 100_000


class HVACStatusMemo:
    """``schedule.hvac_status(hour, day_of_week, holiday)``, memoised per schedule object."""

    def __init__(self) -> None:
        self._schedule: StudySchedule | None = None
        self._memo: dict[tuple[float, int, bool], tuple[bool, float]] = {}

    def status(self, schedule: StudySchedule, hour: float, day_of_week: int, holiday: bool) -> tuple[bool, float]:
        """(HVAC available, time to the next HVAC start [s]) as ``schedule.hvac_status`` gives them."""
        if schedule is not self._schedule:
            self._schedule = schedule
            self._memo = {}
        key = (hour, day_of_week, holiday)
        memo = self._memo
        hit = memo.get(key)
        if hit is None:
            hit = schedule.hvac_status(hour, day_of_week, holiday)
            if len(memo) >= MEMO_SIZE:
                memo.clear()
            memo[key] = hit
        return hit
