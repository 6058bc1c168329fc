"""Names of the fixed-offset baselines: ``"g36+0.5K"`` is G36 with its occupied zone cooling setpoint
moved by +0.5 K; one pattern for every layer that writes or reads such a name.

:func:`offset_name` writes the name, :func:`parse_offset_name` reads it (the composition root
:mod:`vavlab.controllers` builds the controller, :mod:`vavlab.report.heldout` pairs a protocol's
offset rows with their baseline), :func:`check_zone_offset` checks the offset (±1 K,
:data:`vavlab.control.hybrid.ZONE_OFFSET_LIMIT`: the 24 °C setpoint stays inside 23–25 °C).
"""

from __future__ import annotations

import re

from vavlab.control.hybrid import ZONE_OFFSET_LIMIT
from vavlab.errors import ConfigError

#: Baselines that take a fixed zone cooling-setpoint offset (``zone_offset=`` or ``NAME+XK``;
#: ``reference``: its A2006 base's occupied setpoint, the prior of the extended residual recipe).
OFFSET_BASELINES = ("a2006", "g36", "reference")

#: ``NAME+XK`` / ``NAME-XK`` of an offset baseline (case and spaces ignored, the ``K`` optional).
OFFSET_NAME = re.compile(
    rf"^({'|'.join(OFFSET_BASELINES)})\s*([+-]\s*\d+(?:\.\d+)?)\s*k?$",
    re.IGNORECASE,
)


def offset_name(base: str, zone_offset: float) -> str:
    """The name of baseline ``base`` with a fixed offset ``zone_offset`` [K], e.g. ``"g36+0.5K"``
    (``base`` itself for 0)."""
    return base if zone_offset == 0.0 else f"{base}{zone_offset:+g}K"


def parse_offset_name(name: str) -> tuple[str, float] | None:
    """``(baseline, offset [K])`` of a fixed-offset name such as ``"g36+0.5K"``; None when
    ``name`` is not one (case and spaces ignored).

    Raises
    ------
    ConfigError
        An offset outside ±1 K (the setpoint would leave the 23–25 °C band).
    """
    m = OFFSET_NAME.match(str(name).strip())
    if m is None:
        return None
    offset = float(m.group(2).replace(" ", ""))
    check_zone_offset(offset, what=f"controller '{name}'")
    return m.group(1).lower(), offset


def check_zone_offset(zone_offset: float, *, what: str = "zone_offset") -> float:
    """``zone_offset`` [K] as a float; ConfigError unless finite and within ±1 K."""
    try:
        value = float(zone_offset)
    except (TypeError, ValueError):
        raise ConfigError(f"{what}: the zone offset must be a number of kelvin, got {zone_offset!r}") from None
    if not -ZONE_OFFSET_LIMIT <= value <= ZONE_OFFSET_LIMIT:
        raise ConfigError(
            f"{what}: zone cooling-setpoint offset {value:g} K is outside ±{ZONE_OFFSET_LIMIT:g} K, which would"
            " move the 24 °C setpoint out of the 23–25 °C comfort band. Fix: choose an offset in -1…+1 K,"
            " e.g. 0.5 (g36+0.5K)"
        )
    return value
