"""Study schedule: HVAC availability, occupancy, occupancy fraction (system.md §2, sequences.md §5).

HVAC is available 06:00–19:00 on weekdays (the Buildings library's daily {6, 19} h schedule with
weekends removed); the building is occupied 08:00–19:00 on weekdays; holidays count as weekend
days unless ``holidays_off`` is False. Times are the hour of day at the start of the step in
standard time and the EnergyPlus day of week (1 = Sunday ... 7 = Saturday).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vavlab.control import weekly
from vavlab.errors import ConfigError, InputError

#: Weekday occupancy fraction of the study (system.md §2): (start hour, end hour, fraction).
WEEKDAY_OCCUPANCY: tuple[tuple[float, float, float], ...] = (
    (0.0, 6.0, 0.0),
    (6.0, 7.0, 0.1),
    (7.0, 8.0, 0.2),
    (8.0, 12.0, 0.95),
    (12.0, 13.0, 0.5),
    (13.0, 17.0, 0.95),
    (17.0, 18.0, 0.3),
    (18.0, 20.0, 0.1),
    (20.0, 24.0, 0.05),
)

# Hour tolerance [h] (3.6 ms): step start times summed from fractions of an hour may land
# a hair before a schedule boundary (5.9999999 h must count as 06:00).
_EPS_H = weekly.EPS_H

#: EnergyPlus day-of-week numbers of Monday ... Friday.
WEEKDAYS: tuple[int, ...] = (2, 3, 4, 5, 6)


def _check_hour(hour: float, day_of_week: int) -> float:
    """Validate; return the hour with round-off just outside [0, 24) pulled back inside."""
    if not -_EPS_H < hour < 24.0 + _EPS_H:
        raise InputError(f"hour must be in [0, 24), got {hour!r}")
    if day_of_week not in (1, 2, 3, 4, 5, 6, 7):
        raise InputError(f"day_of_week must be 1 (Sunday) ... 7 (Saturday), got {day_of_week!r}")
    return 0.0 if hour < 0.0 else (24.0 - _EPS_H if hour >= 24.0 else hour)


@dataclass(frozen=True)
class StudySchedule:
    """Weekly HVAC and occupancy schedule.

    Parameters
    ----------
    hvac_start, hvac_stop : float
        HVAC availability window on working days [h] (6, 19).
    occupied_start, occupied_stop : float
        Occupied window on working days [h] (8, 19).
    working_days : tuple of int
        EnergyPlus day-of-week numbers of working days (Monday ... Friday).
    holidays_off : bool
        Treat holidays as non-working days.
    occupancy_profile : tuple of (start h, end h, fraction)
        Occupancy fraction on working days; 0 on other days.
    """

    hvac_start: float = 6.0
    hvac_stop: float = 19.0
    occupied_start: float = 8.0
    occupied_stop: float = 19.0
    working_days: tuple[int, ...] = WEEKDAYS
    holidays_off: bool = True
    occupancy_profile: tuple[tuple[float, float, float], ...] = field(default=WEEKDAY_OCCUPANCY)

    def __post_init__(self) -> None:
        for a, b, name in (
            (self.hvac_start, self.hvac_stop, "hvac"),
            (self.occupied_start, self.occupied_stop, "occupied"),
        ):
            if not 0.0 <= a < b <= 24.0:
                raise ConfigError(f"{name} window needs 0 <= start < stop <= 24 h, got {a}, {b}")
        if not self.working_days:
            raise ConfigError("working_days is empty: the HVAC would never start")
        t = 0.0
        for a, b, f in self.occupancy_profile:
            if a != t or not b > a or not 0.0 <= f <= 1.0:
                raise ConfigError(
                    "occupancy_profile must be contiguous (start, end, fraction 0-1) "
                    f"rows from 0 to 24 h; bad row {(a, b, f)}"
                )
            t = b
        if t != 24.0:
            raise ConfigError(f"occupancy_profile must end at 24 h, ends at {t}")

    def is_working_day(self, day_of_week: int, holiday: bool = False) -> bool:
        """True on a working day (not a holiday when ``holidays_off``)."""
        return weekly.is_working_day(self.working_days, bool(self.holidays_off), day_of_week, bool(holiday))

    def hvac_available(self, hour: float, day_of_week: int, holiday: bool = False) -> bool:
        """HVAC schedule on (the 'occupied' input of both sequences)."""
        hour = _check_hour(hour, day_of_week)
        return weekly.in_window(self.hvac_start, self.hvac_stop, self.is_working_day(day_of_week, holiday), hour)

    def occupied(self, hour: float, day_of_week: int, holiday: bool = False) -> bool:
        """Building occupied (drives internal gains only)."""
        hour = _check_hour(hour, day_of_week)
        return weekly.in_window(
            self.occupied_start, self.occupied_stop, self.is_working_day(day_of_week, holiday), hour
        )

    def occupancy_fraction(self, hour: float, day_of_week: int, holiday: bool = False) -> float:
        """Occupancy fraction of the people schedule [-]."""
        hour = _check_hour(hour, day_of_week)
        return weekly.occupancy_fraction(self.occupancy_profile, self.is_working_day(day_of_week, holiday), hour)

    def hvac_status(self, hour: float, day_of_week: int, holiday: bool = False) -> tuple[bool, float]:
        """(``hvac_available``, ``time_to_next_hvac_start``) in one call, for the controllers."""
        hour = _check_hour(hour, day_of_week)
        return weekly.hvac_status(
            self.hvac_start,
            self.hvac_stop,
            self.working_days,
            bool(self.holidays_off),
            hour,
            int(day_of_week),
            bool(holiday),
        )

    def time_to_next_hvac_start(self, hour: float, day_of_week: int, holiday: bool = False) -> float:
        """Time until the next HVAC start [s] (``tNexOcc``), strictly after ``hour``.

        While the HVAC is available this is the time to the next day's start, as in the
        library's ``OccupancySchedule``. Future days are assumed not to be holidays.
        """
        hour = _check_hour(hour, day_of_week)
        return weekly.time_to_next_start(
            self.hvac_start, self.working_days, bool(self.holidays_off), hour, int(day_of_week), bool(holiday)
        )
