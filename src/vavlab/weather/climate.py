"""ASHRAE Standard 169 climate zone of a weather file.

The climate zone (``0A`` … ``8``: a thermal number 0–8 and, for 0–6, a moisture regime A moist,
B dry, C marine) selects the economizer high limit of ASHRAE 90.1 (Table 6.5.1.1.3,
:mod:`vavlab.control.economizer`). :func:`climate_zone_for_weather` finds it in this order:

1. the ``.stat`` file beside the EPW (same stem), as EnergyPlus ships with its TMY3 files; its
   line ``Climate type "5A" (ASHRAE Standard 196-2006 Climate Zone)`` (the files misname
   Standard 169) gives the zone the Weather Converter derived from the source data;
2. otherwise computed from the EPW's hourly dry-bulb (:func:`climate_zone_from_epw`).

A zone given by the user (``RunSpec.climate_zone``, ``--climate-zone``) overrides both.

The computation follows the thermal criteria of ASHRAE 169-2013 (Table A-3, SI), on degree
days of the daily mean temperatures of the file (one year):

====  ===========================================
0     CDD10 > 6000
1     5000 < CDD10 ≤ 6000
2     3500 < CDD10 ≤ 5000
3     CDD10 ≤ 3500 and HDD18 ≤ 2000
4     CDD10 ≤ 3500 and 2000 < HDD18 ≤ 3000
5     3000 < HDD18 ≤ 4000
6     4000 < HDD18 ≤ 5000
7     5000 < HDD18 ≤ 7000
8     HDD18 > 7000
====  ===========================================

and the moisture regime as far as an EPW allows: marine (C) when the coldest month's mean is
between −3 and 18 °C, the warmest month's mean below 22 °C and at least four months have a
mean above 10 °C (Standard 169's marine temperature criteria; its summer-dry precipitation
criterion is not checked), else dry (B) when the file's precipitation is complete and the annual
precipitation P [cm] is below 2.0 (T + 7) with T the annual mean [°C], else moist (A). TMY3
files leave most of the precipitation field missing, so a computed zone of such a file is A
or C, never B: Golden, CO (published 5B) computes as 5C, its mild dry summer passing the
temperature criteria of marine. Both get the same high limit (differential dry-bulb), but the
``.stat`` line or the user's zone is the better source where the file has one.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vavlab.errors import InputError
from vavlab.spec import CLIMATE_ZONES, parse_climate_zone
from vavlab.weather.epw import Weather

_STAT_LINE = re.compile(r'Climate type\s+"([0-8][ABC]?)"\s+\(ASHRAE Standard', re.IGNORECASE)

__all__ = [
    "CLIMATE_ZONES",
    "ClimateZone",
    "climate_zone_for_weather",
    "climate_zone_from_epw",
    "climate_zone_from_stat",
    "parse_climate_zone",
    "stat_path",
    "thermal_zone",
]

#: EPW field index of the liquid precipitation depth [mm] (999: missing).
_EPW_PRECIPITATION = 33


@dataclass(frozen=True)
class ClimateZone:
    """A climate zone and where it came from.

    Attributes
    ----------
    zone : str
        ASHRAE 169 zone, e.g. ``"5A"``.
    source : str
        ``"user"``, ``"stat"`` (the ``.stat`` file beside the EPW) or ``"computed"``.
    detail : str
        The file it was read from, or the figures it was computed from.
    """

    zone: str
    source: str
    detail: str


def stat_path(epw: str | Path) -> Path:
    """The ``.stat`` file beside an EPW (same stem)."""
    return Path(epw).with_suffix(".stat")


def climate_zone_from_stat(path: str | Path) -> str | None:
    """The ASHRAE climate zone stated in an EnergyPlus ``.stat`` file (None: no such line)."""
    text = Path(path).read_text(encoding="latin-1")
    m = _STAT_LINE.search(text)
    return parse_climate_zone(m.group(1)) if m else None


def thermal_zone(hdd18: float, cdd10: float) -> int:
    """ASHRAE 169-2013 thermal climate zone number from HDD18 and CDD10 [K·d] (module table)."""
    if cdd10 > 6000:
        return 0
    if cdd10 > 5000:
        return 1
    if cdd10 > 3500:
        return 2
    if hdd18 <= 2000:
        return 3
    if hdd18 <= 3000:
        return 4
    for number, upper in ((5, 4000), (6, 5000), (7, 7000)):
        if hdd18 <= upper:
            return number
    return 8


def _precipitation_mm(path: Path) -> np.ndarray:
    with path.open(encoding="latin-1", newline="") as fh:
        rows = list(csv.reader(fh))[8:]
    return np.array([float(r[_EPW_PRECIPITATION]) for r in rows if len(r) > _EPW_PRECIPITATION])


def climate_zone_from_epw(weather: Weather) -> ClimateZone:
    """The climate zone computed from an EPW's hourly data (module docstring: what is approximated)."""
    d = weather.data
    if len(d) < 8760:
        raise InputError(
            f"weather file {weather.path.name} holds {len(d) // 24} days; the climate zone needs a whole "
            "year. Fix: give the zone (climate_zone / --climate-zone)"
        )
    daily = d.groupby(["month", "day"], sort=False)["drybulb"].mean()
    hdd18 = float(np.maximum(18.0 - daily.to_numpy(), 0.0).sum())
    cdd10 = float(np.maximum(daily.to_numpy() - 10.0, 0.0).sum())
    number = thermal_zone(hdd18, cdd10)
    detail = f"HDD18 {hdd18:.0f}, CDD10 {cdd10:.0f} from {weather.path.name}"
    if number >= 7:
        return ClimateZone(str(number), "computed", detail)
    monthly = d.groupby("month")["drybulb"].mean().to_numpy()
    marine = -3.0 < monthly.min() < 18.0 and monthly.max() < 22.0 and int((monthly > 10.0).sum()) >= 4
    regime = "A"
    if marine:
        regime = "C"
    else:
        precip = _precipitation_mm(weather.path)
        if precip.size and bool(np.all(precip < 999.0)):
            p_cm, t_mean = float(precip.sum()) / 10.0, float(d["drybulb"].mean())
            regime = "B" if p_cm < 2.0 * (t_mean + 7.0) else "A"
            detail += f", precipitation {p_cm:.0f} cm"
        else:
            detail += ", precipitation missing: moist (A) assumed"
    if number == 0 and regime == "C":
        regime = "A"
    return ClimateZone(f"{number}{regime}", "computed", detail)


def climate_zone_for_weather(weather: Weather, override: str | None = None) -> ClimateZone:
    """The run's climate zone: ``override``, else the ``.stat`` beside the EPW, else computed.

    Raises
    ------
    ConfigError
        ``override`` is not an ASHRAE 169 zone (:func:`vavlab.spec.parse_climate_zone`).
    """
    if override is not None:
        return ClimateZone(parse_climate_zone(override), "user", "given")
    stat = stat_path(weather.path)
    if stat.is_file():
        zone = climate_zone_from_stat(stat)
        if zone is not None:
            return ClimateZone(zone, "stat", stat.name)
    return climate_zone_from_epw(weather)
