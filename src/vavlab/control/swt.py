"""Chilled-water supply temperature (SWT) reset shared by both baselines (sequences.md §4, A).

The paper regulates the SWT "according to the same strategies for both A2006 and G36" with a
weather-compensated curve. The curve here is the sequences.md proposal: 6 °C at OAT >= 27 °C,
10 °C at OAT <= 16 °C, linear in between, evaluated every 300 s with a rate limit of 0.5 K per
evaluation, and held at 6 °C for the first 30 min after the AHU starts (pull-down).
"""

from __future__ import annotations

import numpy as np

from vavlab.control.blocks import OnTimeSampler
from vavlab.errors import ConfigError


def chw_setpoint_curve(
    outdoor_drybulb, t_chws_low: float = 6.0, t_chws_high: float = 10.0, oat_high: float = 27.0, oat_low: float = 16.0
):
    """Weather-compensated chilled-water supply setpoint.

    Parameters
    ----------
    outdoor_drybulb : float or array_like
        Outdoor dry-bulb temperature [°C].
    t_chws_low : float
        Setpoint at and above ``oat_high`` [°C].
    t_chws_high : float
        Setpoint at and below ``oat_low`` [°C].
    oat_high, oat_low : float
        Ends of the linear part of the curve [°C], ``oat_low < oat_high``.

    Returns
    -------
    float or numpy.ndarray
        Chilled-water supply temperature setpoint [°C].
    """
    if not oat_low < oat_high:
        raise ConfigError(f"oat_low must be below oat_high, got {oat_low} and {oat_high}")
    frac = np.clip((np.asarray(outdoor_drybulb, dtype=float) - oat_low) / (oat_high - oat_low), 0.0, 1.0)
    out = t_chws_high + frac * (t_chws_low - t_chws_high)
    return float(out) if out.ndim == 0 else out


class ChilledWaterReset:
    """Stateful SWT setpoint: curve, 300 s evaluation, rate limit and start-up forcing.

    Parameters
    ----------
    t_chws_low, t_chws_high, oat_high, oat_low : float
        Curve parameters of :func:`chw_setpoint_curve` [°C].
    period : float
        Evaluation period [s]; the clock starts when the AHU starts.
    max_step : float
        Largest change per evaluation [K].
    start_duration : float
        Time after AHU start during which the setpoint is forced [s].
    t_start : float
        Forced setpoint after start and while the AHU is off [°C].
    """

    __slots__ = (
        "t_chws_low",
        "t_chws_high",
        "oat_high",
        "oat_low",
        "period",
        "max_step",
        "start_duration",
        "t_start",
        "_clock",
        "y",
    )

    def __init__(
        self,
        t_chws_low: float = 6.0,
        t_chws_high: float = 10.0,
        oat_high: float = 27.0,
        oat_low: float = 16.0,
        period: float = 300.0,
        max_step: float = 0.5,
        start_duration: float = 1800.0,
        t_start: float = 6.0,
    ) -> None:
        if not oat_low < oat_high:
            raise ConfigError(f"oat_low must be below oat_high, got {oat_low} and {oat_high}")
        if not period > 0 or not max_step > 0 or start_duration < 0:
            raise ConfigError(
                f"period and max_step must be > 0 and start_duration >= 0, got {period}, {max_step}, {start_duration}"
            )
        self.t_chws_low, self.t_chws_high = float(t_chws_low), float(t_chws_high)
        self.oat_high, self.oat_low = float(oat_high), float(oat_low)
        self.period, self.max_step = float(period), float(max_step)
        self.start_duration, self.t_start = float(start_duration), float(t_start)
        self.reset()

    def reset(self) -> None:
        self._clock = OnTimeSampler(self.start_duration, self.period)
        self.y = self.t_start

    def target(self, outdoor_drybulb: float) -> float:
        """Curve value at ``outdoor_drybulb`` [°C] (scalar, no numpy)."""
        f = (outdoor_drybulb - self.oat_low) / (self.oat_high - self.oat_low)
        f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
        return self.t_chws_high + f * (self.t_chws_low - self.t_chws_high)

    def update(self, outdoor_drybulb: float, ahu_on: bool, dt: float) -> float:
        """Advance one step; return the SWT setpoint [°C]."""
        tick = self._clock.update(ahu_on, dt)
        if not ahu_on or self._clock.started:
            self.y = self.t_start
        if tick:
            d = self.target(outdoor_drybulb) - self.y
            m = self.max_step
            self.y += m if d > m else (-m if d < -m else d)
        return self.y
