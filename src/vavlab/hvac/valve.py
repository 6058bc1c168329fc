"""Two-way equal-percentage control valve with leakage and authority.

Inherent characteristic (ASHRAE Handbook—HVAC Systems and Equipment 2020 ch. 47 "Valves";
the same construction as the Modelica Buildings library's ``EqualPercentage`` valve):

- φ(y) = R^(y − 1) for y >= δ0, rangeability R = 50;
- below δ0 = 0.01 a straight line from the leakage φ(0) = l = 1e-4 to φ(δ0), so the valve
  closes tight up to its leakage and φ stays continuous and increasing.

Installed characteristic with authority a = Δp_valve / (Δp_valve + Δp_rest) at full flow,
for a circuit with a constant total pressure difference:

    V / V_max = φ / √(a + (1 − a) φ²)

Design choice: valve Δp 6 kPa (as the Buildings small-office AHU) against 3 kPa for the coil
and its piping at design flow, a = 6 / (6 + 3) = 2/3. The design water flow passes at y = 1.
"""

from __future__ import annotations

import math

import numpy as np

from vavlab.errors import ConfigError

#: Rangeability R [-].
RANGEABILITY = 50.0
#: Leakage: φ at y = 0 [-].
LEAKAGE = 1e-4
#: Start of the equal-percentage range [-].
DELTA0 = 0.01
#: Default authority a = 6 kPa / (6 + 3) kPa [-].
DEFAULT_AUTHORITY = 6.0 / 9.0


def equal_percentage(y, rangeability=RANGEABILITY, leakage=LEAKAGE, delta0=DELTA0):
    """Inherent flow characteristic φ(y) of an equal-percentage valve.

    Parameters
    ----------
    y : float or array
        Valve position [0–1]; values outside are clipped.
    rangeability : float
        R [-], > 1.
    leakage : float
        φ(0) [-].
    delta0 : float
        Position below which φ is linear to the leakage value [-].

    Returns
    -------
    float or array
        φ [-], 1 at y = 1.
    """
    y = np.clip(y, 0.0, 1.0)
    phi_d = rangeability ** (delta0 - 1.0)
    lin = leakage + (phi_d - leakage) * y / delta0
    return np.where(y >= delta0, rangeability ** (y - 1.0), lin)


def installed_flow_fraction(phi, authority=DEFAULT_AUTHORITY):
    """Installed flow fraction V/V_max = φ / √(a + (1 − a) φ²).

    Parameters
    ----------
    phi : float or array
        Inherent characteristic value [-].
    authority : float
        a [-], 0 < a <= 1.

    Returns
    -------
    float or array
        [-], 1 at φ = 1.
    """
    return phi / np.sqrt(authority + (1.0 - authority) * phi * phi)


class Valve:
    """Equal-percentage valve with authority; ``flow_fraction(y)`` is the installed V/V_max."""

    def __init__(
        self,
        authority: float = DEFAULT_AUTHORITY,
        rangeability: float = RANGEABILITY,
        leakage: float = LEAKAGE,
        delta0: float = DELTA0,
    ) -> None:
        if not (0.0 < authority <= 1.0):
            raise ConfigError(f"valve authority must be in (0, 1], got {authority}")
        if not (rangeability > 1.0 and 0.0 < leakage < rangeability ** (delta0 - 1.0)):
            raise ConfigError("valve needs rangeability > 1 and 0 < leakage < R^(delta0-1)")
        self.authority = authority
        self.ln_r = math.log(rangeability)
        self.leakage = leakage
        self.delta0 = delta0
        self.phi_d = rangeability ** (delta0 - 1.0)

    def flow_fraction(self, y: float) -> float:
        """Installed flow fraction [-] at position ``y`` [0–1]."""
        if y >= self.delta0:
            phi = math.exp(self.ln_r * (min(y, 1.0) - 1.0))
        else:
            phi = self.leakage + (self.phi_d - self.leakage) * max(y, 0.0) / self.delta0
        a = self.authority
        return phi / math.sqrt(a + (1.0 - a) * phi * phi)
