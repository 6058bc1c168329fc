"""EnergyPlus weather (EPW) files: reading with validation.

The EPW format (EnergyPlus "Auxiliary Programs", chapter "Weather Converter Program") has
eight header lines (``LOCATION``, ``DESIGN CONDITIONS``, ``TYPICAL/EXTREME PERIODS``,
``GROUND TEMPERATURES``, ``HOLIDAYS/DAYLIGHT SAVINGS``, ``COMMENTS 1``, ``COMMENTS 2``,
``DATA PERIODS``) followed by one line per hour with at least 35 comma-separated fields.
The value on the line with hour ``h`` (1–24) is the value at the *end* of that hour.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vavlab.energyplus.install import default_weather_path
from vavlab.errors import InputError, InputFileError

_HEADER_KEYS = (
    "LOCATION",
    "DESIGN CONDITIONS",
    "TYPICAL/EXTREME PERIODS",
    "GROUND TEMPERATURES",
    "HOLIDAYS/DAYLIGHT SAVINGS",
    "COMMENTS 1",
    "COMMENTS 2",
    "DATA PERIODS",
)

#: Data columns used by vavlab: (EPW field index, name, unit, plausible range).
_COLUMNS = (
    (1, "month", "-", (1, 12)),
    (2, "day", "-", (1, 31)),
    (3, "hour", "h", (1, 24)),
    (6, "drybulb", "°C", (-70.0, 70.0)),
    (7, "dewpoint", "°C", (-90.0, 70.0)),
    (8, "relative_humidity", "%", (0.0, 110.0)),
    (9, "pressure", "Pa", (31000.0, 120000.0)),
    (13, "global_horizontal_radiation", "Wh/m²", (0.0, 2000.0)),
    (21, "wind_speed", "m/s", (0.0, 40.0)),
)

_N_FIELDS = 35


class WeatherFileError(InputError):
    """An EPW file that cannot be used, with the reason and the fix."""


@dataclass(frozen=True)
class Location:
    """Site of a weather file.

    Attributes
    ----------
    city, state, country, source : str
    wmo : str
        WMO station number.
    latitude, longitude : float
        [deg], north and east positive.
    time_zone : float
        Hours from GMT.
    elevation : float
        [m]
    """

    city: str
    state: str
    country: str
    source: str
    wmo: str
    latitude: float
    longitude: float
    time_zone: float
    elevation: float


@dataclass(frozen=True)
class Weather:
    """A validated EPW file.

    Attributes
    ----------
    path : Path
    location : Location
    data : pandas.DataFrame
        One row per hour of the year, columns ``month, day, hour, drybulb [°C], dewpoint
        [°C], relative_humidity [%], pressure [Pa], global_horizontal_radiation [Wh/m²],
        wind_speed [m/s]``.
    """

    path: Path
    location: Location
    data: pd.DataFrame

    def has_date(self, month: int, day: int) -> bool:
        """True when the file has data for the given calendar date."""
        d = self.data
        return bool(((d["month"] == month) & (d["day"] == day)).any())


def _fail(
    path: Path, problem: str, fix: str = "use a complete EPW file (EnergyPlus weather format)"
) -> WeatherFileError:
    return WeatherFileError(f"weather file {path}: {problem}. Fix: {fix}.")


def read_epw(path: str | Path | None = None) -> Weather:
    """Read and validate an EPW weather file.

    Parameters
    ----------
    path : str or Path, optional
        EPW file. Default: Chicago O'Hare TMY3 shipped with EnergyPlus.

    Returns
    -------
    Weather

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    WeatherFileError
        The file is not a valid EPW (header, field count, non-numeric or out-of-range values,
        not a whole number of days).
    """
    path = Path(path) if path is not None else default_weather_path()
    if not path.is_file():
        raise InputFileError(
            f"weather file not found: {path}. Fix: give the path of an existing .epw file, "
            f"or omit --weather to use the default ({default_weather_path().name})."
        )
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as exc:
        raise _fail(path, f"cannot be read ({exc})", "check the file permissions") from exc
    lines = text.splitlines()
    if len(lines) < len(_HEADER_KEYS) + 24:
        raise _fail(path, f"only {len(lines)} lines, expected 8 header lines and hourly data")
    for i, key in enumerate(_HEADER_KEYS):
        if not lines[i].upper().startswith(key):
            raise _fail(path, f"header line {i + 1} should start with '{key}', found '{lines[i][:40]}'")
    loc = lines[0].split(",")
    if len(loc) < 10:
        raise _fail(path, f"LOCATION line has {len(loc)} fields, expected 10")
    try:
        location = Location(
            city=loc[1].strip(),
            state=loc[2].strip(),
            country=loc[3].strip(),
            source=loc[4].strip(),
            wmo=loc[5].strip(),
            latitude=float(loc[6]),
            longitude=float(loc[7]),
            time_zone=float(loc[8]),
            elevation=float(loc[9]),
        )
    except ValueError as exc:
        raise _fail(path, f"LOCATION line has a non-numeric latitude/longitude/time zone/elevation ({exc})") from exc
    if not (-90 <= location.latitude <= 90 and -180 <= location.longitude <= 180 and -12 <= location.time_zone <= 14):
        raise _fail(path, "LOCATION latitude/longitude/time zone out of range")

    rows = [ln for ln in lines[len(_HEADER_KEYS) :] if ln.strip()]
    if len(rows) % 24:
        raise _fail(path, f"{len(rows)} data lines is not a whole number of days (expected 8760 or 8784)")
    n_fields = np.fromiter((ln.count(",") + 1 for ln in rows), dtype=int, count=len(rows))
    short = np.flatnonzero(n_fields < _N_FIELDS)
    if short.size:
        r = int(short[0])
        raise _fail(path, f"data line {r + 9} has {n_fields[r]} fields, expected at least {_N_FIELDS}")
    table = pd.read_csv(io.StringIO("\n".join(rows)), header=None, usecols=[c[0] for c in _COLUMNS], dtype=str)
    values = np.empty((len(rows), len(_COLUMNS)))
    for c, (idx, name, _unit, _rng) in enumerate(_COLUMNS):
        col = pd.to_numeric(table[idx].str.strip(), errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(np.isnan(col))
        if bad.size:
            r = int(bad[0])
            raise _fail(path, f"data line {r + 9}: {name} is not a number ('{table[idx].iat[r]}')")
        values[:, c] = col
    data = pd.DataFrame(values, columns=[c[1] for c in _COLUMNS])
    for _idx, name, unit, (lo, hi) in _COLUMNS:
        col = data[name].to_numpy()
        bad = np.flatnonzero((col < lo) | (col > hi))
        if bad.size:
            r = int(bad[0])
            raise _fail(
                path,
                f"data line {r + 9}: {name} = {col[r]:g} {unit} outside the plausible range [{lo:g}, {hi:g}]"
                f" ({bad.size} such lines)",
            )
    for name in ("month", "day", "hour"):
        data[name] = data[name].astype(int)
    expected_hours = np.tile(np.arange(1, 25), len(rows) // 24)
    if not np.array_equal(data["hour"].to_numpy(), expected_hours):
        r = int(np.flatnonzero(data["hour"].to_numpy() != expected_hours)[0])
        raise _fail(path, f"data line {r + 9}: hour {data['hour'].iat[r]} breaks the 1..24 hourly sequence")
    return Weather(path=path, location=location, data=data)
