"""Exponential air damper with leakage: loss coefficient, flow and inverse.

Characteristic of ASHRAE research project 825-RP (Haves, Norford, DeSimone & Mei, "A standard
simulation testbed for the evaluation of control algorithms and strategies", ASHRAE 1998), as
used by the Modelica Buildings library's ``Buildings.Fluid.Actuators.Dampers.Exponential``,
whose default parameters (opposed-blade damper) are used:

- mid range yL <= y <= yU: ln k(y) = a + b (1 − y), with a = −1.51, b = 0.105·90 = 9.45
  (opposed-blade damper, 90° full stroke), yL = 15/90, yU = 55/90;
- y < yL: a quadratic in y for ln k with value and slope matched at yL and ln k(0) = ln k0;
- y > yU: a quadratic with value and slope matched at yU and ln k(1) = ln k1;
- k1 = 0.45 (fully open), k0 = k1 / l² with leakage l = 1e-4 (flow at y = 0 is l times the
  fully-open flow at the same pressure difference; k0 = 4.5e7, tighter than the 1e6 that
  825-RP lists as typical, as in the Buildings library).

k is the ASHRAE dimensionless loss coefficient, Δp = k ρ v² / 2. A damper is scaled by the
pressure drop it takes fully open at a given flow, ``dp_open`` at ``v_open``; then
Δp = R(y) V² with R(y) = (dp_open / v_open²) · k(y) / k1, independent of face area.

ln k(y) is strictly decreasing on [0, 1] for these parameters, so the inverse (position for a
required resistance) is closed-form: linear in the mid range, a quadratic root elsewhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vavlab.errors import ConfigError


@dataclass(frozen=True)
class DamperCharacteristic:
    """Exponential damper characteristic (Buildings ``Exponential`` defaults).

    Attributes
    ----------
    a, b : float
        ln k = a + b (1 − y) in the mid range [-].
    y_low, y_up : float
        Limits of the mid range [-].
    k1 : float
        Loss coefficient fully open [-].
    leakage : float
        Flow at y = 0 relative to fully open at the same Δp [-].
    """

    a: float = -1.51
    b: float = 0.105 * 90.0
    y_low: float = 15.0 / 90.0
    y_up: float = 55.0 / 90.0
    k1: float = 0.45
    leakage: float = 1e-4

    def __post_init__(self) -> None:
        if not (0.0 < self.y_low < self.y_up < 1.0):
            raise ConfigError(f"need 0 < y_low < y_up < 1, got {self.y_low}, {self.y_up}")
        if not (0.0 < self.leakage < 1.0 and self.k1 > 0 and self.b > 0):
            raise ConfigError("need 0 < leakage < 1, k1 > 0, b > 0")
        ln_kl = self.a + self.b * (1.0 - self.y_low)
        ln_ku = self.a + self.b * (1.0 - self.y_up)
        ln_k0 = math.log(self.k1) - 2.0 * math.log(self.leakage)
        ln_k1 = math.log(self.k1)
        # Quadratic curvature terms: ln k = ln k(y_j) − b (y − y_j) + c_j (y − y_j)².
        c_low = (ln_k0 - ln_kl - self.b * self.y_low) / self.y_low**2
        c_up = (ln_k1 - ln_ku + self.b * (1.0 - self.y_up)) / (1.0 - self.y_up) ** 2
        # Monotone decreasing: slope −b + 2 c (y − y_j) < 0 at the far ends.
        if -self.b - 2.0 * c_low * self.y_low >= 0 or -self.b + 2.0 * c_up * (1 - self.y_up) >= 0:
            raise ConfigError("damper parameters give a non-monotone characteristic")
        object.__setattr__(self, "_ln", (ln_k0, ln_kl, ln_ku, ln_k1, c_low, c_up))


DEFAULT_DAMPER = DamperCharacteristic()


def _ln_k(y: float, ch: DamperCharacteristic) -> float:
    ln_k0, ln_kl, ln_ku, ln_k1, c_low, c_up = ch._ln
    if y <= 0.0:
        return ln_k0
    if y >= 1.0:
        return ln_k1
    if y < ch.y_low:
        u = y - ch.y_low
        return ln_kl - ch.b * u + c_low * u * u
    if y > ch.y_up:
        u = y - ch.y_up
        return ln_ku - ch.b * u + c_up * u * u
    return ch.a + ch.b * (1.0 - y)


def _position_from_ln_k(ln_k: float, ch: DamperCharacteristic) -> float:
    ln_k0, ln_kl, ln_ku, ln_k1, c_low, c_up = ch._ln
    if ln_k >= ln_k0:
        return 0.0
    if ln_k <= ln_k1:
        return 1.0
    b = ch.b
    if ln_k > ln_kl:  # low segment, u = y − y_low < 0: c u² − b u + (ln_kl − ln_k) = 0
        u = (b - math.sqrt(b * b + 4.0 * c_low * (ln_k - ln_kl))) / (2.0 * c_low)
        return min(max(ch.y_low + u, 0.0), 1.0)
    if ln_k < ln_ku:  # high segment, u = y − y_up > 0, first root
        disc = max(b * b - 4.0 * c_up * (ln_ku - ln_k), 0.0)
        u = (b - math.sqrt(disc)) / (2.0 * c_up)
        return min(max(ch.y_up + u, 0.0), 1.0)
    return 1.0 - (ln_k - ch.a) / b


def damper_loss_coefficient(y, characteristic: DamperCharacteristic = DEFAULT_DAMPER):
    """Loss coefficient k(y) of an exponential damper.

    Parameters
    ----------
    y : float or array
        Position [0–1] (0 closed); values outside are treated as the nearest end.
    characteristic : DamperCharacteristic

    Returns
    -------
    float or array
        k [-], Δp = k ρ v²/2.
    """
    if np.ndim(y) == 0:
        return math.exp(_ln_k(float(y), characteristic))
    return np.exp(np.vectorize(lambda v: _ln_k(v, characteristic), otypes=[float])(y))


def damper_position(k, characteristic: DamperCharacteristic = DEFAULT_DAMPER):
    """Position giving loss coefficient ``k`` (inverse of :func:`damper_loss_coefficient`).

    Parameters
    ----------
    k : float or array
        Loss coefficient [-], > 0; clipped to [k1, k0].
    characteristic : DamperCharacteristic

    Returns
    -------
    float or array
        y [0–1].
    """
    if np.ndim(k) == 0:
        return _position_from_ln_k(math.log(k), characteristic)
    f = np.vectorize(lambda v: _position_from_ln_k(math.log(v), characteristic), otypes=[float])
    return f(k)


def damper_flow(dp, y, dp_open, v_open, characteristic: DamperCharacteristic = DEFAULT_DAMPER):
    """Volume flow through a damper at pressure difference ``dp``.

    Parameters
    ----------
    dp : float or array
        Pressure difference [Pa], >= 0.
    y : float or array
        Position [0–1].
    dp_open : float
        Pressure drop fully open at ``v_open`` [Pa].
    v_open : float
        Reference flow [m³/s].
    characteristic : DamperCharacteristic

    Returns
    -------
    float or array
        V [m³/s] = v_open √(dp k1 / (dp_open k(y))).
    """
    k = damper_loss_coefficient(y, characteristic)
    return v_open * np.sqrt(dp * characteristic.k1 / (dp_open * k))


class Damper:
    """A damper scaled by its fully-open pressure drop ``dp_open`` [Pa] at flow ``v_open`` [m³/s].

    ``resistance(y)`` returns R [Pa/(m³/s)²] with Δp = R V².
    """

    def __init__(self, dp_open: float, v_open: float, characteristic: DamperCharacteristic = DEFAULT_DAMPER) -> None:
        if not (dp_open > 0 and v_open > 0):
            raise ConfigError(f"damper needs dp_open > 0 and v_open > 0, got {dp_open}, {v_open}")
        self.characteristic = characteristic
        self.r_open = dp_open / v_open**2
        self._scale = self.r_open / characteristic.k1
        self.r_closed = self._scale * math.exp(characteristic._ln[0])
        self._ln_kl = characteristic._ln[1]
        self._ln_ku = characteristic._ln[2]

    def resistance(self, y: float) -> float:
        """R(y) [Pa/(m³/s)²]."""
        return self._scale * math.exp(_ln_k(y, self.characteristic))

    def position_for_resistance(self, r: float) -> float:
        """Position [0–1] giving resistance ``r`` [Pa/(m³/s)²], clamped to [0, 1]."""
        if r <= self.r_open:
            return 1.0
        if r >= self.r_closed:
            return 0.0
        ln_k = math.log(r / self._scale)
        ch = self.characteristic
        if self._ln_ku <= ln_k <= self._ln_kl:  # mid range, the common case: closed form
            return 1.0 - (ln_k - ch.a) / ch.b
        return _position_from_ln_k(ln_k, ch)
