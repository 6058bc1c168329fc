"""Outdoor temperature forecasts from the weather file (perfect or with seeded noise).

The paper's DRL agent sees the outdoor dry-bulb temperature 1, 2, 3 and 4 h ahead, from a
perfect forecast. EnergyPlus interpolates hourly weather data linearly between the hourly
values (each EPW value belongs to the end of its hour); the forecast does the same, so a
perfect forecast equals what EnergyPlus will use at that time.
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from typing import Any

import numpy as np

from vavlab.errors import ConfigError
from vavlab.weather import interp
from vavlab.weather.epw import Weather

#: Perfect forecasts kept per :class:`OutdoorForecast` (one per distinct instant asked; a year at
#: 12 zone steps per hour is 105 120): beyond, the memo starts again.
_MEMO_SIZE = 200_000


def hour_of_year(month: int, day: int, hour: float) -> float:
    """Time since 1 January 00:00 of a non-leap year [h].

    Parameters
    ----------
    month, day : int
        Calendar date.
    hour : float
        Hour of day [h], 0–24.
    """
    return interp.hour_of_year(operator.index(month), float(day), float(hour))


class OutdoorForecast:
    """Outdoor dry-bulb forecasts at fixed horizons.

    Parameters
    ----------
    weather : Weather
        Source of the "true" future temperatures.
    horizons_h : sequence of float
        Forecast horizons [h]. Default (1, 2, 3, 4) as in the paper.
    noise_std : float
        Standard deviation of the forecast error at a 1 h horizon [K]; the error of horizon
        ``h`` has standard deviation ``noise_std * sqrt(h)`` (a random-walk error growth).
        0 gives a perfect forecast.
    seed : int or None
        Seed of the noise generator (same seed, same forecasts for the same calls).
    """

    def __init__(
        self,
        weather: Weather,
        horizons_h: Sequence[float] = (1.0, 2.0, 3.0, 4.0),
        noise_std: float = 0.0,
        seed: int | None = None,
    ) -> None:
        if noise_std < 0 or not np.isfinite(noise_std):
            raise ConfigError(f"noise_std must be a finite value >= 0 K, got {noise_std}")
        horizons = np.asarray(horizons_h, dtype=float)
        if horizons.ndim != 1 or horizons.size == 0 or np.any(horizons <= 0):
            raise ConfigError(f"horizons_h must be positive hours, got {list(horizons_h)}")
        self.weather = weather
        self.horizons_h = horizons
        self.noise_std = float(noise_std)
        self._rng = np.random.default_rng(seed)
        drybulb = weather.data["drybulb"].to_numpy(dtype=float)
        # Value k (0-based) belongs to hour-of-year k + 1; prepend the last value for t in [0, 1).
        self._t = np.arange(0, drybulb.size + 1, dtype=float)
        self._y = np.concatenate([[drybulb[-1]], drybulb])
        self._period = float(drybulb.size)
        self._memo: dict[tuple[int, float, float], Any] = {}
        self._y_list: list[float] = self._y.tolist()
        self._h_list: list[float] = horizons.tolist()

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise sequence (same seed, same forecasts)."""
        self._rng = np.random.default_rng(seed)

    def temperature_at(self, t_hours: np.ndarray | float) -> np.ndarray:
        """Outdoor dry-bulb at time ``t_hours`` since 1 January 00:00 [°C], wrapping at year end."""
        t = np.mod(np.asarray(t_hours, dtype=float), self._period)
        return np.interp(t, self._t, self._y)

    def __call__(self, month: int, day: int, hour: float) -> np.ndarray:
        """Forecast for the instant (month, day, hour) at every horizon [°C].

        A perfect forecast is a function of the instant: it is computed once per instant
        and then copied from a memo (warm-up days and later episodes ask for the same
        instants again). A noisy one draws its errors at every call.
        """
        if self.noise_std > 0:
            values = self.temperature_at(hour_of_year(month, day, hour) + self.horizons_h)
            return values + self._rng.normal(0.0, self.noise_std * np.sqrt(self.horizons_h))
        return interp.perfect_forecast(
            self._memo,
            self._y_list,
            self._period,
            self._h_list,
            operator.index(month),
            float(day),
            float(hour),
            _MEMO_SIZE,
        )

    def memo_tables(self) -> interp.MemoTables | None:
        """What :func:`vavlab.weather.interp.perfect_forecast` needs to answer as this forecast
        does (its memo, the hourly values, the period, the horizons, the memo size), or None for
        a noisy forecast or a subclass with its own ``__call__``. The compiled loop reads it at
        each reset and then calls the compiled function directly, not this object.
        """
        if self.noise_std > 0 or type(self).__call__ is not OutdoorForecast.__call__:
            return None
        return self._memo, self._y_list, self._period, self._h_list, _MEMO_SIZE
