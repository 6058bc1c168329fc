"""Discrete-time equivalents of the CDL blocks used by the ASHRAE 2006 and Guideline 36 sequences.

Every block is a small class with explicit parameters, ``reset()`` and ``update(...)``. The
controllers call ``update`` once per HVAC step (``dt`` [s], typically 30 or 60 s) with the
inputs sampled at the start of the step. Time-based blocks measure elapsed time as the sum of
the ``dt`` passed since the event, so an input first seen true at step ``t0`` counts as having
been true for ``t - t0`` at step ``t`` (the step grid is the sampling grid).

References
----------
Wetter, M. et al., Control Description Language (CDL), Modelica Buildings Library,
``Buildings.Controls.OBC.CDL`` (PID, Hysteresis, GreaterThreshold, TrueDelay, TrueHold,
TrueFalseHold, Discrete.Sampler, Discrete.FirstOrderHold).
ASHRAE Guideline 36-2021, High-Performance Sequences of Operation for HVAC Systems,
§5.1.14 (trim & respond) and §5.1.20 (time-based suppression).
"""

from __future__ import annotations

import math
from typing import Final

from vavlab.errors import ConfigError

# Tolerance on elapsed-time comparisons: sums of float dt must reach e.g. 120 s exactly.
_EPS_T: Final = 1e-6


def _check_positive(name: str, value: float, allow_zero: bool = False) -> None:
    if not (value > 0 or (allow_zero and value == 0)) or math.isnan(value):
        bound = ">= 0" if allow_zero else "> 0"
        raise ConfigError(f"{name} must be {bound}, got {value!r}")


def _check_dt(dt: float) -> None:
    if not dt > 0:
        raise ConfigError(f"dt must be > 0 s, got {dt!r}")


class PI:
    """PI controller with limits, normalisation and back-calculation anti-windup (CDL ``PID``).

    ``y = clamp(k*e + I, y_min, y_max)`` with ``e = (u_s - u_m)/r`` when reverse acting and
    ``e = (u_m - u_s)/r`` when direct acting, ``dI/dt = (k/Ti)*e + (y - v)/(Ti*Ni)`` where
    ``v`` is the unclamped output. On a rising edge of ``trigger`` the integrator is set so
    that the output equals ``y_reset`` (CDL ``PIDWithReset``).

    Discretisation: the integral term is advanced with the current error before the output
    is formed (backward rectangle) and the anti-windup correction is applied exactly over the
    step, ``I += (1 - exp(-dt/(Ti*Ni)))*(y - v)``, so it stays stable for dt > Ti*Ni.

    Parameters
    ----------
    k : float
        Proportional gain [1/unit of e].
    Ti : float
        Integral time [s].
    y_min, y_max : float
        Output limits.
    reverse_acting : bool
        True: output rises when the measurement is below the setpoint (heating-like).
        False (direct acting): output rises when the measurement is above the setpoint.
    r : float
        Normalisation of the control error (same unit as the setpoint).
    Ni : float
        Anti-windup gain ratio (CDL default 0.9).
    y_reset : float
        Output value after a reset.
    y_start : float
        Initial integrator value.
    """

    __slots__ = (
        "k",
        "Ti",
        "y_min",
        "y_max",
        "reverse_acting",
        "r",
        "Ni",
        "y_reset",
        "y_start",
        "_i",
        "_trig",
        "_dt",
        "_aw",
        "y",
    )

    def __init__(
        self,
        k: float,
        Ti: float,
        y_min: float = 0.0,
        y_max: float = 1.0,
        reverse_acting: bool = True,
        r: float = 1.0,
        Ni: float = 0.9,
        y_reset: float = 0.0,
        y_start: float = 0.0,
    ) -> None:
        _check_positive("k", k)
        _check_positive("Ti", Ti)
        _check_positive("r", r)
        _check_positive("Ni", Ni)
        if not y_min < y_max:
            raise ConfigError(f"PI limits need y_min < y_max, got y_min={y_min}, y_max={y_max}")
        self.k, self.Ti, self.y_min, self.y_max = float(k), float(Ti), float(y_min), float(y_max)
        self.reverse_acting, self.r, self.Ni = bool(reverse_acting), float(r), float(Ni)
        self.y_reset, self.y_start = float(y_reset), float(y_start)
        self._dt = -1.0
        self._aw = 0.0
        self.reset()

    def reset(self, y: float | None = None) -> None:
        """Clear the trigger memory; set the integrator to ``y`` (default ``y_start``)."""
        self._i = self.y_start if y is None else float(y)
        self._trig = False
        self.y = min(max(self._i, self.y_min), self.y_max)

    def update(self, u_s: float, u_m: float, dt: float, trigger: bool = False) -> float:
        """Advance one step with setpoint ``u_s`` and measurement ``u_m``; return the output."""
        if dt != self._dt:
            _check_dt(dt)
            self._dt = dt
            self._aw = 1.0 - math.exp(-dt / (self.Ti * self.Ni))
        e = (u_s - u_m) / self.r if self.reverse_acting else (u_m - u_s) / self.r
        p = self.k * e
        if trigger and not self._trig:
            self._i = self.y_reset - p
        else:
            self._i += self.k / self.Ti * e * dt
        self._trig = trigger
        v = p + self._i
        y = self.y_min if v < self.y_min else (self.y_max if v > self.y_max else v)
        if y != v:
            self._i += self._aw * (y - v)
        self.y = y
        return y


class OnTimeSampler:
    """Sample instants counted from the moment a device turns on.

    The first instant is ``first`` seconds after the rising edge of ``device_on``, the next
    ones every ``period`` seconds; the clock stops and restarts with the device. Shared by
    trim & respond (first = Td + T) and the SWT reset (first = end of the start-up forcing).
    """

    __slots__ = ("first", "period", "on", "started", "_t_on", "_next")

    def __init__(self, first: float, period: float) -> None:
        self.first, self.period = float(first), float(period)
        self.reset()

    def reset(self) -> None:
        self.on = False
        self.started = False
        self._t_on = 0.0
        self._next = self.first

    def update(self, device_on: bool, dt: float) -> bool:
        """Advance one step; True at a sample instant. ``started``: the device turned on now."""
        if not device_on:
            self.on = self.started = False
            return False
        if self.on:
            self._t_on += dt
            self.started = False
        else:
            self.on = self.started = True
            self._t_on = 0.0
            self._next = self.first
        if self._t_on >= self._next - _EPS_T:
            self._next += self.period
            return True
        return False


class TrimAndRespond:
    """Trim & respond setpoint reset (G36 §5.1.14; CDL ``G36.Generic.TrimAndRespond``).

    While the device is off the output is ``sp0``. Once on, the output stays ``sp0`` until
    the device has been on for ``delay + period``; from then on, every ``period`` the
    request count R is sampled and ``SP += trim`` plus, if R > ``n_ignore``,
    ``sign(respond)*min(|respond|*(R - n_ignore), |max_respond|)``, clamped to
    [``sp_min``, ``sp_max``]. Trim and respond are both applied in a responding interval.
    The sample clock starts when the device turns on.

    Parameters
    ----------
    sp0, sp_min, sp_max : float
        Initial, minimum and maximum setpoint.
    delay : float
        Td [s].
    period : float
        T [s].
    n_ignore : int
        I, number of ignored requests.
    trim : float
        SPtrim, sign opposite to ``respond``.
    respond : float
        SPres.
    max_respond : float
        SPres,max, same sign as ``respond``.
    """

    __slots__ = (
        "sp0",
        "sp_min",
        "sp_max",
        "delay",
        "period",
        "n_ignore",
        "trim",
        "respond",
        "max_respond",
        "_clock",
        "y",
    )

    def __init__(
        self,
        sp0: float,
        sp_min: float,
        sp_max: float,
        delay: float,
        period: float,
        n_ignore: int,
        trim: float,
        respond: float,
        max_respond: float,
    ) -> None:
        if not sp_min <= sp0 <= sp_max:
            raise ConfigError(f"T&R needs sp_min <= sp0 <= sp_max, got {sp_min}, {sp0}, {sp_max}")
        _check_positive("delay", delay, allow_zero=True)
        _check_positive("period", period)
        if n_ignore < 0:
            raise ConfigError(f"n_ignore must be >= 0, got {n_ignore}")
        if respond == 0 or trim * respond >= 0:
            raise ConfigError(
                f"T&R trim and respond must have opposite signs and be non-zero, got trim={trim}, respond={respond}"
            )
        if max_respond * respond <= 0:
            raise ConfigError(f"max_respond must have the sign of respond, got {max_respond} with respond={respond}")
        self.sp0, self.sp_min, self.sp_max = float(sp0), float(sp_min), float(sp_max)
        self.delay, self.period, self.n_ignore = float(delay), float(period), int(n_ignore)
        self.trim, self.respond, self.max_respond = float(trim), float(respond), float(max_respond)
        self.reset()

    def reset(self) -> None:
        self._clock = OnTimeSampler(self.delay + self.period, self.period)
        self.y = self.sp0

    def update(self, n_requests: int, device_on: bool, dt: float) -> float:
        """Advance one step; ``n_requests`` is the current request count R."""
        tick = self._clock.update(device_on, dt)
        if not device_on or self._clock.started:
            self.y = self.sp0
        if tick:
            d = self.trim
            if n_requests > self.n_ignore:
                res = abs(self.respond) * (n_requests - self.n_ignore)
                lim = abs(self.max_respond)
                d += math.copysign(res if res < lim else lim, self.respond)
            sp = self.y + d
            self.y = self.sp_min if sp < self.sp_min else (self.sp_max if sp > self.sp_max else sp)
        return self.y


class Hysteresis:
    """True when ``u > u_high``, false when ``u < u_low``, else unchanged (CDL ``Hysteresis``)."""

    __slots__ = ("u_low", "u_high", "y0", "y")

    def __init__(self, u_low: float, u_high: float, y0: bool = False) -> None:
        if not u_low < u_high:
            raise ConfigError(f"Hysteresis needs u_low < u_high, got {u_low}, {u_high}")
        self.u_low, self.u_high, self.y0 = float(u_low), float(u_high), bool(y0)
        self.y = self.y0

    def reset(self) -> None:
        self.y = self.y0

    def update(self, u: float) -> bool:
        if u > self.u_high:
            self.y = True
        elif u < self.u_low:
            self.y = False
        return self.y


class GreaterThreshold:
    """True when ``u > t``; stays true until ``u <= t - h`` (CDL ``GreaterThreshold``)."""

    __slots__ = ("t", "h", "y0", "y")

    def __init__(self, t: float, h: float = 0.0, y0: bool = False) -> None:
        _check_positive("h", h, allow_zero=True)
        self.t, self.h, self.y0 = float(t), float(h), bool(y0)
        self.y = self.y0

    def reset(self) -> None:
        self.y = self.y0

    def update(self, u: float) -> bool:
        if self.y:
            self.y = u > self.t - self.h
        else:
            self.y = u > self.t
        return self.y


class TrueDelay:
    """True once the input has been true without a break for ``delay`` [s] (CDL ``TrueDelay``)."""

    __slots__ = ("delay", "_t", "_u", "y")

    def __init__(self, delay: float) -> None:
        _check_positive("delay", delay, allow_zero=True)
        self.delay = float(delay)
        self.reset()

    def reset(self) -> None:
        self._t = 0.0
        self._u = False
        self.y = False

    def update(self, u: bool, dt: float) -> bool:
        if not u:
            self._u = False
            self.y = False
            return False
        if self._u:
            self._t += dt
        else:
            self._u = True
            self._t = 0.0
        self.y = self._t >= self.delay - _EPS_T
        return self.y


class TrueHold:
    """Output true for at least ``duration`` [s] after each rising edge, then follows the input
    (CDL ``TrueHold``: minimum on time)."""

    __slots__ = ("duration", "_t", "y")

    def __init__(self, duration: float) -> None:
        _check_positive("duration", duration, allow_zero=True)
        self.duration = float(duration)
        self.reset()

    def reset(self) -> None:
        self._t = 0.0
        self.y = False

    def update(self, u: bool, dt: float) -> bool:
        if self.y:
            self._t += dt
            if not u and self._t >= self.duration - _EPS_T:
                self.y = False
        elif u:
            self.y = True
            self._t = 0.0
        return self.y


class TrueFalseHold:
    """Output follows the input but holds each new value for at least the true/false hold time
    (CDL ``TrueFalseHold``). The first call initialises the output to the input."""

    __slots__ = ("true_hold", "false_hold", "_t", "_init", "y")

    def __init__(self, true_hold: float, false_hold: float) -> None:
        _check_positive("true_hold", true_hold, allow_zero=True)
        _check_positive("false_hold", false_hold, allow_zero=True)
        self.true_hold, self.false_hold = float(true_hold), float(false_hold)
        self.reset()

    def reset(self) -> None:
        self._t = 0.0
        self._init = False
        self.y = False

    def update(self, u: bool, dt: float) -> bool:
        if not self._init:
            self._init = True
            self.y = bool(u)
            self._t = 0.0
            return self.y
        self._t += dt
        if u != self.y:
            hold = self.true_hold if self.y else self.false_hold
            if self._t >= hold - _EPS_T:
                self.y = bool(u)
                self._t = 0.0
        return self.y


class RateLimiter:
    """Limit the rate of change of a signal: ``-falling <= dy/dt <= raising`` [unit/s].

    The first call passes the input through (the output starts at the input).
    """

    __slots__ = ("raising", "falling", "_init", "y")

    def __init__(self, raising: float, falling: float | None = None) -> None:
        falling = raising if falling is None else falling
        _check_positive("raising", raising)
        _check_positive("falling", falling)
        self.raising, self.falling = float(raising), float(falling)
        self.reset()

    def reset(self, y: float | None = None) -> None:
        self._init = y is not None
        self.y = 0.0 if y is None else float(y)

    def update(self, u: float, dt: float) -> float:
        if not self._init:
            self._init = True
            self.y = u
            return u
        d = u - self.y
        up, dn = self.raising * dt, self.falling * dt
        self.y += up if d > up else (-dn if d < -dn else d)
        return self.y


class ZeroOrderHold:
    """Sample the input every ``period`` [s] and hold it (CDL ``Discrete.Sampler``).

    The first call samples; the clock starts at the first call (or at ``reset``).
    """

    __slots__ = ("period", "_t", "_next", "_init", "y")

    def __init__(self, period: float) -> None:
        _check_positive("period", period)
        self.period = float(period)
        self.reset()

    def reset(self) -> None:
        self._t = 0.0
        self._next = 0.0
        self._init = False
        self.y = 0.0

    def tick(self, dt: float) -> bool:
        """Advance the clock by one step; True when a sample is due at this step."""
        if self._init:
            self._t += dt
        else:
            self._init = True
        if self._t >= self._next - _EPS_T:
            self._next += self.period
            return True
        return False

    def update(self, u: float, dt: float) -> float:
        if self.tick(dt):
            self.y = u
        return self.y


class FirstOrderHold:
    """Sample every ``period`` [s] and extrapolate linearly through the last two samples
    (CDL ``Discrete.FirstOrderHold``): ``y = u_k + (t - t_k)*(u_k - u_{k-1})/period``."""

    __slots__ = ("period", "_zoh", "_u_k", "_u_km1", "_t_since", "y")

    def __init__(self, period: float) -> None:
        _check_positive("period", period)
        self.period = float(period)
        self._zoh = ZeroOrderHold(period)
        self.reset()

    def reset(self) -> None:
        self._zoh.reset()
        self._u_k = self._u_km1 = 0.0
        self._t_since = 0.0
        self.y = 0.0

    def update(self, u: float, dt: float) -> float:
        first = not self._zoh._init
        if self._zoh.tick(dt):
            self._u_km1 = u if first else self._u_k
            self._u_k = u
            self._t_since = 0.0
        else:
            self._t_since += dt
        self.y = self._u_k + self._t_since * (self._u_k - self._u_km1) / self.period
        return self.y


class TimeSuppression:
    """Time-based suppression after a setpoint change (G36 §5.1.20, ``Generic.TimeSuppression``).

    The setpoint is sampled every ``period`` [s]; a change larger than ``dT_hys`` between two
    samples starts a suppression of ``min(rate*|TZon - TSet_new|, max_time)`` seconds.
    ``update`` returns True when there is no suppression in progress (``yAftSup``).

    Parameters
    ----------
    rate : float
        Suppression time per kelvin of difference [s/K] (540 for zone requests).
    max_time : float
        Maximum suppression time [s] (1800 for zone requests).
    period : float
        Setpoint sample period [s].
    dT_hys : float
        Setpoint change below which there is no change [K].
    """

    __slots__ = ("rate", "max_time", "period", "dT_hys", "_zoh", "_prev", "_t", "_dur", "y", "duration")

    def __init__(
        self, rate: float = 540.0, max_time: float = 1800.0, period: float = 120.0, dT_hys: float = 0.25
    ) -> None:
        _check_positive("rate", rate)
        _check_positive("max_time", max_time, allow_zero=True)
        _check_positive("dT_hys", dT_hys)
        self.rate, self.max_time, self.dT_hys = float(rate), float(max_time), float(dT_hys)
        self.period = float(period)
        self._zoh = ZeroOrderHold(period)
        self.reset()

    def reset(self) -> None:
        self._zoh.reset()
        self._prev = math.nan
        self._t = 0.0
        self._dur = 0.0
        self.duration = 0.0
        self.y = True

    def update(self, setpoint: float, zone_temperature: float, dt: float) -> bool:
        self._t += dt
        if self._zoh.tick(dt):
            if self._prev == self._prev and abs(setpoint - self._prev) > self.dT_hys:
                d = self.rate * abs(zone_temperature - setpoint)
                self._dur = d if d < self.max_time else self.max_time
                self.duration = self._dur
                self._t = 0.0
            self._prev = setpoint
        self.y = self._t >= self._dur - _EPS_T
        return self.y


class SystemHysteresis:
    """Valve/pump enable wrapper of the Buildings VAVReheat examples (``Ctl/SystemHysteresis``).

    Pump enable = (u > ``on_threshold``, released at u <= ``on_threshold - hysteresis``),
    delayed by ``delay`` [s] and held at least ``min_on`` [s]. Valve = u while the enable is
    held and the system is on, else 0.

    Parameters
    ----------
    on_threshold, hysteresis : float
        Enable threshold and its hysteresis (library 0.1 and 0.09) [-].
    delay : float
        True delay of the enable [s] (30 s).
    min_on : float
        Minimum on time of the enable [s] (14 400 s).
    """

    __slots__ = ("_gt", "_delay", "_hold", "pump_on", "y")

    def __init__(
        self, on_threshold: float = 0.1, hysteresis: float = 0.09, delay: float = 30.0, min_on: float = 14400.0
    ) -> None:
        self._gt = GreaterThreshold(on_threshold, hysteresis)
        self._delay = TrueDelay(delay)
        self._hold = TrueHold(min_on)
        self.reset()

    def reset(self) -> None:
        self._gt.reset()
        self._delay.reset()
        self._hold.reset()
        self.pump_on = False
        self.y = 0.0

    def update(self, u: float, system_on: bool, dt: float) -> float:
        ena = self._hold.update(self._delay.update(self._gt.update(u), dt), dt)
        self.pump_on = ena and system_on
        self.y = u if self.pump_on else 0.0
        return self.y


def linear_map(u: float, u0: float, u1: float, y0: float, y1: float) -> float:
    """Linear map from [u0, u1] to [y0, y1], clamped outside (CDL ``Line`` with limits)."""
    if u <= u0:
        return y0
    if u >= u1:
        return y1
    return y0 + (u - u0) * (y1 - y0) / (u1 - u0)
