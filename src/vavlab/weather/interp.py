"""Linear interpolation on the hourly weather grid, value by value (a compiled module).

:func:`hourly_interp` is the arithmetic of ``numpy.interp`` on knots ``0, 1, 2, ... h`` for a
handful of instants, without the cost of small-array calls: the perfect forecast of every zone
step (:class:`vavlab.weather.forecast.OutdoorForecast`). Bit-identical to ``np.interp``
(``tests/weather/test_epw.py``).
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np

from vavlab.errors import InputError

#: Days before the first of each month in a non-leap year.
_DAYS_BEFORE_MONTH: Final = (0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334, 365)


#: What :func:`perfect_forecast` needs besides the instant: the memo, the hourly values, the
#: period [h], the horizons [h] and the memo's size (:meth:`OutdoorForecast.memo_tables`).
MemoTables = tuple[dict[tuple[int, float, float], Any], list[float], float, list[float], int]


def hour_of_year(month: int, day: float, hour: float) -> float:
    """Time since 1 January 00:00 of a non-leap year [h] (``month`` 1–12, ``day`` of the month,
    ``hour`` of the day [h]); :func:`vavlab.weather.forecast.hour_of_year` checks and calls it."""
    if not 1 <= month <= 12:
        raise InputError(f"month must be 1..12, got {month}")
    return (_DAYS_BEFORE_MONTH[month - 1] + day - 1.0) * 24.0 + hour


def perfect_forecast(
    memo: dict[tuple[int, float, float], Any],
    values: list[float],
    period: float,
    offsets: list[float],
    month: int,
    day: float,
    hour: float,
    max_size: int,
) -> Any:
    """A perfect forecast at the instant (month, day, hour): ``offsets`` ahead [h], as a new
    array [same unit as ``values``].

    Computed once per instant (:func:`hourly_interp` from :func:`hour_of_year`) and kept in
    ``memo`` (emptied when it holds ``max_size`` instants); every call returns its own copy.
    :meth:`vavlab.weather.forecast.OutdoorForecast.__call__` calls it, and the compiled loop
    directly (:meth:`~vavlab.weather.forecast.OutdoorForecast.memo_tables`).
    """
    key = (month, day, hour)
    known = memo.get(key)
    if known is None:
        known = np.array(hourly_interp(values, period, hour_of_year(month, day, hour), offsets))
        if len(memo) >= max_size:
            memo.clear()
        memo[key] = known
    return known.copy()


def hourly_interp(values: list[float], period: float, t0: float, offsets: list[float]) -> list[float]:
    """``np.interp((t0 + offsets) % period, range(len(values)), values)`` as a list [same unit as ``values``].

    Parameters
    ----------
    values : list of float
        Value at knot ``j`` h, ``j = 0 .. len(values) - 1``; ``len(values) > period``.
    period : float
        Wrap-around period [h] (> 0): instants are taken modulo it, as ``np.mod`` does.
    t0 : float
        Base instant [h].
    offsets : list of float
        Offsets from ``t0`` [h] (the forecast horizons).
    """
    out: list[float] = []
    for h in offsets:
        t = (t0 + h) % period
        j = int(t)
        xj = float(j)
        if t == xj:  # on a knot: its own value
            out.append(values[j])
            continue
        slope = (values[j + 1] - values[j]) / (float(j + 1) - xj)
        v = slope * (t - xj) + values[j]
        if v != v:  # NaN one way: np.interp tries from the right knot
            v = slope * (t - float(j + 1)) + values[j + 1]
            if v != v and values[j] == values[j + 1]:
                v = values[j]
        out.append(v)
    return out
