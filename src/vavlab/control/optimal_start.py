"""Self-tuning optimal start time (``Buildings.Controls.OBC.Utilities.OptimalStart``), n zones.

For each zone the block learns the temperature slope of past start-ups,
``slope = |T_set,occ - T_start| / Δt`` (Δt = time to reach the setpoint, capped at ``t_opt_max``),
keeps the mean of the last ``n_day`` slopes, and ``t_opt_max`` before occupancy samples the
zone temperature to predict ``t_opt = |T_set,occ - T_zone| / mean slope``. Before any slope has
been learned, ``t_opt_default`` (3600 s) is used. Zones within ``u_high`` of the setpoint at the
sample need no optimal start (``t_opt = 0``).

References
----------
Buildings library, ``Controls/OBC/Utilities/OptimalStart.mo`` and
``BaseClasses/OptimalStartCalculation.mo``; ASHRAE Guideline 36-2021 §5.1.9.
"""

from __future__ import annotations

from collections import deque

from vavlab.errors import ConfigError


class OptimalStart:
    """Optimal start time of n zones, cooling (default) or heating.

    Parameters
    ----------
    n_zones : int
        Number of zones.
    heating : bool
        False: the zone needs cooling when above the setpoint; True: heating, when below.
    t_opt_max : float
        Maximum optimal start time [s] (10 800 s).
    n_day : int
        Number of past start-ups averaged (3).
    u_low : float
        Setpoint considered reached when the zone is within ``u_low`` of it [K] (0).
    u_high : float
        No optimal start when the zone is within ``u_high`` of the setpoint at the sample [K] (0.5).
    t_opt_default : float
        Optimal start time before any slope is learned [s] (3600 s).
    """

    def __init__(
        self,
        n_zones: int,
        heating: bool = False,
        t_opt_max: float = 10800.0,
        n_day: int = 3,
        u_low: float = 0.0,
        u_high: float = 0.5,
        t_opt_default: float = 3600.0,
    ) -> None:
        if n_zones < 1 or n_day < 1:
            raise ConfigError(f"n_zones and n_day must be >= 1, got {n_zones}, {n_day}")
        if not 0.0 <= u_low < u_high:
            raise ConfigError(f"OptimalStart needs 0 <= u_low < u_high, got {u_low}, {u_high}")
        if not 0.0 < t_opt_default <= t_opt_max:
            raise ConfigError(f"need 0 < t_opt_default <= t_opt_max, got {t_opt_default}, {t_opt_max}")
        self.n, self.sign = int(n_zones), (-1.0 if heating else 1.0)
        self.t_opt_max, self.n_day = float(t_opt_max), int(n_day)
        self.u_low, self.u_high = float(u_low), float(u_high)
        self.t_opt_default = float(t_opt_default)
        self.reset()

    def reset(self) -> None:
        n = self.n
        self._slopes: list[deque[float]] = [deque(maxlen=self.n_day) for _ in range(n)]
        self._sampled = False
        self._meas = [False] * n
        self._t_meas = [0.0] * n
        self._d0 = [0.0] * n
        self._sys_on = False
        self.t_opt = [0.0] * n
        # kept with the lists they summarise, so that a step without an event reads two fields
        # instead of scanning the lists: True in self._meas, any(self.t_opt), max(self.t_opt)
        self._n_meas = 0
        self._t_any = False
        self._t_max = 0.0

    def mean_slope(self, i: int) -> float:
        """Mean learned slope of zone ``i`` [K/s] (nan before the first start-up)."""
        s = self._slopes[i]
        return sum(s) / len(s) if s else float("nan")

    def update(
        self,
        zone_temperature: list[float],
        setpoint_occupied: float,
        t_next: float,
        occupied: bool,
        system_on: bool,
        dt: float,
    ) -> float:
        """Advance one step; return the largest zone optimal start time [s].

        Parameters
        ----------
        zone_temperature : list of float
            Zone temperatures [°C].
        setpoint_occupied : float
            Occupied cooling (or heating) setpoint [°C].
        t_next : float
            Time to the next occupied (HVAC) start [s].
        occupied : bool
            Scheduled occupied now.
        system_on : bool
            AHU in cool-down (warm-up) or occupied mode; its rising edge starts the slope timer.
        """
        sg, n = self.sign, self.n
        # learning: time from the system start until each zone reaches its setpoint
        if system_on and not self._sys_on:
            k = 0
            for i in range(n):
                d = sg * (zone_temperature[i] - setpoint_occupied)
                m = d > self.u_low
                self._meas[i] = m
                if m:
                    k += 1
                self._t_meas[i] = 0.0
                self._d0[i] = d
            self._n_meas = k
        elif system_on:
            if self._n_meas > 0:
                for i in range(n):
                    if self._meas[i]:
                        self._t_meas[i] += dt
                        t = self._t_meas[i]
                        d = sg * (zone_temperature[i] - setpoint_occupied)
                        if d <= self.u_low or t >= self.t_opt_max:
                            self._slopes[i].append(self._d0[i] / min(t, self.t_opt_max))
                            self._meas[i] = False
                            self._n_meas -= 1
        elif self._n_meas > 0:
            self._meas = [False] * n
            self._n_meas = 0
        self._sys_on = system_on
        # prediction: one sample t_opt_max before occupancy, held until occupancy
        if occupied:
            self._sampled = False
            if self._t_any:
                self._set_t_opt([0.0] * n)
        elif not self._sampled and t_next <= self.t_opt_max:
            self._sampled = True
            t_opt = self.t_opt
            for i in range(n):
                d = sg * (zone_temperature[i] - setpoint_occupied)
                if d <= self.u_high:
                    t_opt[i] = 0.0
                elif self._slopes[i]:
                    t_opt[i] = min(d / self.mean_slope(i), self.t_opt_max)
                else:
                    t_opt[i] = self.t_opt_default
            self._set_t_opt(t_opt)
        return self._t_max

    def _set_t_opt(self, t_opt: list[float]) -> None:
        """Set the zones' optimal start times [s] and their summaries (any, max)."""
        self.t_opt = t_opt
        self._t_any = any(t_opt)
        self._t_max = max(t_opt)
