"""Electricity cost, peak-demand and emission KPIs of a run (BOPTEST's conventions).

Pure functions of a run's time series (:mod:`vavlab.env.loop`: ``fan_power`` and
``chiller_power`` [W] averaged over each zone step, ``dt_s`` [s], index = end of each zone step)
and a :class:`vavlab.spec.CostSettings`. The KPIs (:func:`cost_kpis`, in every ``kpis.json``):

``cost_energy`` [$]
    Σ over records of the record's electric energy [kWh] × the price [$/kWh] of the clock hour
    the record lies in (zone steps divide the hour, so a record lies in one hour). BOPTEST's
    ``cost`` KPI (its KPI calculator, ``get_cost``) integrates price × power in time the same
    way; BOPTEST divides by the floor area ($/m²), vavlab reports the total [$].
``cost_demand`` [$]
    Σ over the calendar months the run touches of demand charge [$/kW] × that month's peak
    15-min average electric demand [kW]. A month is charged in full even where the run covers
    part of it (a bill's demand charge is not prorated). BOPTEST defines no demand charge.
``cost_total`` [$]
    ``cost_energy`` + ``cost_demand``.
``peak_demand_kW`` [kW]
    The run's peak 15-min average electric demand (fan + chiller): BOPTEST's ``pele`` KPI
    ("peak 15-minute electricity demand"; BOPTEST divides it by the floor area, kW/m²).
``emissions_kgCO2`` [kgCO2]
    Electric energy [kWh] × the emission factor [kgCO2/kWh]: BOPTEST's ``emis`` KPI (total,
    not per m²), with its constant factor 0.341 kgCO2/kWh by default.

15-min averages: the windows are aligned to the clock (:00, :15, :30, :45). The recorded power
is constant over each record (its average), so a window's average is the energy of the window
divided by the recorded time in it. With 5-min zone steps the records ending at :05, :10 and :15
make up the window :00–:15 and its average is their mean; with zone steps longer than 15 min a
record's power fills each window it spans.

Price scenarios (BOPTEST's names and values; BOPTEST test-case documentation, e.g.
``testcases/multizone_office_simple_air/doc/index.html`` of ``ibpsa/project1-boptest``,
"Energy Pricing", and the price files in its ``models/Resources``), all for ComEd, the utility
of the Chicago area:

``constant``
    0.094 $/kWh: the Basic Electricity Service rate (PJM services 0.01211, retail purchased
    electricity 0.05158, distribution facilities 0.01935, distribution tax 0.00121, riders ECR
    0.00031, EEPP 0.0026, REA 0.00189, TAX 0.003, ZEA 0.00195 $/kWh).
``dynamic``
    Time of use (Residential Time of Use Pricing Pilot): the constant price with its retail
    purchased electricity charge replaced by 0.12727 / 0.02868 / 0.01584 $/kWh (summer,
    June–September) or 0.11748 / 0.02664 / 0.01629 $/kWh (other months) in the super peak
    (14:00–19:00), peak (06:00–14:00, 19:00–22:00) and off-peak (22:00–06:00) hours, every day.
``highly_dynamic``
    Hourly (Basic Electric Service Hourly Pricing): ComEd's 2019 wholesale day-ahead prices
    plus the other charges, PJM services 0.00836 $/kWh; the hourly values of BOPTEST's price
    file, shipped as ``vavlab/kpi/tariffs/highly_dynamic.csv`` (with BOPTEST's notice).

Hours are hours of the year (hour 0 = 1 January 00:00–01:00, local standard time as in
EnergyPlus); a tariff of another year is read by its month, day and hour (BOPTEST's are of
2019, vavlab's model year is 2017: the dates agree, the weekdays do not, which the scenarios,
having no weekday rules, do not see). A user tariff is a CSV read by :func:`load_tariff`.
"""

from __future__ import annotations

from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from vavlab.errors import ConfigError, InputError, InputFileError
from vavlab.spec import PRICE_SCENARIOS, CostSettings

J_PER_KWH = 3.6e6
#: Hours of the (non-leap) year [h].
HOURS_PER_YEAR = 8760
#: Length of a demand window [s] (BOPTEST ``pele``: 15 min).
DEMAND_WINDOW_S = 900

#: Constant scenario [$/kWh] (BOPTEST, ComEd Basic Electricity Service).
CONSTANT_PRICE = 0.094
#: Retail purchased electricity charge of the constant scenario [$/kWh].
BES_RETAIL_CHARGE = 0.05158
#: Months of the summer rates of the dynamic scenario (June–September).
SUMMER_MONTHS = (6, 7, 8, 9)
#: Retail purchased electricity charge of the dynamic scenario [$/kWh] by (summer?, period).
TOU_RETAIL_CHARGE = {
    (True, "super_peak"): 0.12727,
    (True, "peak"): 0.02868,
    (True, "off_peak"): 0.01584,
    (False, "super_peak"): 0.11748,
    (False, "peak"): 0.02664,
    (False, "off_peak"): 0.01629,
}
#: KPIs of :func:`cost_kpis`, as they appear in ``kpis.json``.
COST_KPIS = ("cost_total", "cost_energy", "cost_demand", "peak_demand_kW", "emissions_kgCO2")


def tou_period(hour_of_day: int) -> str:
    """Time-of-use period of a clock hour 0–23 (BOPTEST ``dynamic``): ``"super_peak"``
    (14:00–19:00), ``"peak"`` (06:00–14:00, 19:00–22:00) or ``"off_peak"`` (22:00–06:00)."""
    if 14 <= hour_of_day < 19:
        return "super_peak"
    if 6 <= hour_of_day < 22:
        return "peak"
    return "off_peak"


def _hour_dates(hours: np.ndarray) -> pd.DatetimeIndex:
    return pd.Timestamp("2017-01-01") + pd.to_timedelta(hours, unit="h")


def scenario_prices(scenario: str) -> pd.Series:
    """Price of a built-in scenario for every hour of the year [$/kWh], indexed by hour 0–8759.

    Sources: see the module docstring (BOPTEST's ComEd tariffs).

    Raises
    ------
    ConfigError
        ``scenario`` is not one of :data:`vavlab.spec.PRICE_SCENARIOS`.
    """
    hours = np.arange(HOURS_PER_YEAR)
    if scenario == "constant":
        values = np.full(HOURS_PER_YEAR, CONSTANT_PRICE)
    elif scenario == "dynamic":
        when = _hour_dates(hours)
        summer = np.isin(when.month, SUMMER_MONTHS)
        retail = [TOU_RETAIL_CHARGE[(bool(s), tou_period(int(h)))] for s, h in zip(summer, when.hour)]
        values = CONSTANT_PRICE - BES_RETAIL_CHARGE + np.asarray(retail)
    elif scenario == "highly_dynamic":
        ref = resources.files("vavlab.kpi").joinpath("tariffs", "highly_dynamic.csv")
        with resources.as_file(ref) as path:
            return load_tariff(path)
    else:
        raise ConfigError(f"price scenario {scenario!r} is not one of {PRICE_SCENARIOS}")
    return pd.Series(values, index=pd.Index(hours, name="hour"), name="price_usd_per_kwh")


def load_tariff(path: str | Path) -> pd.Series:
    """Read a CSV of hourly electricity prices [$/kWh]; returns them indexed by hour of year 0–8759.

    The file has a header row and two columns: ``hour`` (hour of the year, 0 = 1 January
    00:00–01:00, up to 8759) or ``timestamp`` (the start of the hour, e.g. ``2017-07-01 14:00``;
    its month, day and hour are used, the year is not), then the price [$/kWh] (any name).
    Lines starting with ``#`` are comments. Hours may be left out; a run needing one fails
    (:func:`record_prices`).

    Raises
    ------
    InputFileError
        No such file.
    InputError
        Another layout, a price that is not a finite number, an hour outside 0–8759, a
        timestamp not on the hour or on 29 February, an hour given twice.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"tariff file {p} does not exist. Fix: give the path of a CSV of hourly prices")
    fix = "Fix: write a header 'hour,price_usd_per_kwh' (hour of year 0-8759) or 'timestamp,price_usd_per_kwh'"
    try:
        table = pd.read_csv(p, comment="#", skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"tariff file {p} is not a readable CSV ({exc}). {fix}") from None
    if table.shape[1] != 2 or table.columns[0].strip().lower() not in ("hour", "timestamp"):
        raise InputError(
            f"tariff file {p} has the columns {list(table.columns)}, not two of hour/timestamp and price. {fix}"
        )
    if table.empty:
        raise InputError(f"tariff file {p} has no prices. {fix}")
    key, price_col = table.columns
    price = pd.to_numeric(table[price_col], errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(price))
    if bad.size:
        raise InputError(
            f"tariff file {p}: the price in data row {bad[0] + 1} ({str(table[price_col].iloc[bad[0]])!r}) is not a "
            "finite number. Fix: give every price in $/kWh"
        )
    if key.strip().lower() == "hour":
        raw = pd.to_numeric(table[key], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~(np.isfinite(raw) & (raw == np.round(raw)) & (raw >= 0) & (raw < HOURS_PER_YEAR)))
        if bad.size:
            raise InputError(
                f"tariff file {p}: hour {table[key].iloc[bad[0]]} in data row {bad[0] + 1} is not a whole hour "
                f"of the year 0-{HOURS_PER_YEAR - 1}. {fix}"
            )
        hours = raw.astype(int)
    else:
        when = pd.to_datetime(table[key], errors="coerce")
        bad = np.flatnonzero(
            when.isna().to_numpy()
            | (when.dt.minute != 0).to_numpy()
            | (when.dt.second != 0).to_numpy()
            | ((when.dt.month == 2) & (when.dt.day == 29)).to_numpy()
        )
        if bad.size:
            raise InputError(
                f"tariff file {p}: timestamp {str(table[key].iloc[bad[0]])!r} in data row {bad[0] + 1} is not "
                "the start of an hour of a non-leap year (e.g. 2017-07-01 14:00). Fix: one row per hour, "
                "29 February left out"
            )
        start = pd.to_datetime({"year": 2017, "month": when.dt.month, "day": when.dt.day})
        hours = ((start - pd.Timestamp("2017-01-01")).dt.days * 24 + when.dt.hour).to_numpy(dtype=int)
    dup = pd.Index(hours).duplicated()
    if dup.any():
        raise InputError(f"tariff file {p}: hour of year {hours[dup][0]} is given twice. Fix: one price per hour")
    return pd.Series(price, index=pd.Index(hours, name="hour"), name="price_usd_per_kwh").sort_index()


def hourly_prices(price: str | Path) -> pd.Series:
    """Hourly prices [$/kWh] of a scenario name (:func:`scenario_prices`) or a CSV path (:func:`load_tariff`)."""
    if isinstance(price, str) and price in PRICE_SCENARIOS:
        return scenario_prices(price)
    return load_tariff(price)


def _record_starts(ts: pd.DataFrame) -> pd.DatetimeIndex:
    """Start of each record (index = end, ``dt_s`` = length); records must follow each other."""
    if not isinstance(ts.index, pd.DatetimeIndex):
        raise InputError("the time series needs a DatetimeIndex (the end of each record)")
    dt = ts["dt_s"].to_numpy(dtype=float)
    if not (dt > 0).all():
        raise InputError("every record length dt_s must be > 0 s")
    starts = ts.index - pd.to_timedelta(dt, unit="s")
    if len(ts) > 1 and not (starts[1:] == ts.index[:-1]).all():
        raise InputError("the records are not contiguous (a record starts where the one before it did not end)")
    return starts


def record_hours(ts: pd.DataFrame) -> np.ndarray:
    """Hour of the year 0–8759 [h] of each record's start (index = record end, ``dt_s`` its length)."""
    start = _record_starts(ts)
    day0 = pd.to_datetime({"year": start.year, "month": 1, "day": 1})
    return ((start - pd.DatetimeIndex(day0)).total_seconds() // 3600).to_numpy(dtype=int)


def record_prices(ts: pd.DataFrame, prices: pd.Series) -> np.ndarray:
    """Price [$/kWh] of each record: that of the clock hour it starts in.

    Raises
    ------
    InputError
        ``prices`` lacks an hour the run needs (a partial tariff).
    """
    hours = record_hours(ts)
    missing = np.setdiff1d(hours, prices.index.to_numpy())
    if missing.size:
        when = pd.Timestamp("2017-01-01") + pd.Timedelta(hours=int(missing[0]))
        raise InputError(
            f"the tariff has no price for hour of year {missing[0]} ({when:%m-%d %H:00}), which the run needs "
            f"({missing.size} such hours). Fix: give prices for every hour of the run period"
        )
    return prices.reindex(hours).to_numpy(dtype=float)


def electric_power_w(ts: pd.DataFrame, columns: Sequence[str] = ("fan_power", "chiller_power")) -> np.ndarray:
    """Electric power of each record [W]: the sum of ``columns`` (record averages)."""
    return ts[list(columns)].to_numpy(dtype=float).sum(axis=1)


def demand_15min_kw(ts: pd.DataFrame, columns: Sequence[str] = ("fan_power", "chiller_power")) -> pd.Series:
    """Average electric demand of each clock-aligned 15-min window [kW], indexed by the window start.

    Exact for power constant over each record: window energy / recorded time in the window
    (from the cumulative energy and time at the record boundaries). Windows without recorded
    time are left out.
    """
    if ts.empty:
        return pd.Series(dtype=float, name="demand_kW")
    starts = _record_starts(ts)
    epoch = pd.Timestamp("1970-01-01")
    ends = (ts.index - epoch).total_seconds().to_numpy(dtype=float)
    edges = np.concatenate([[(starts[0] - epoch).total_seconds()], ends])  # [s]
    dt = np.diff(edges)
    energy = np.concatenate([[0.0], np.cumsum(electric_power_w(ts, columns) * dt)])  # [J]
    covered = np.concatenate([[0.0], np.cumsum(dt)])  # [s]
    w = float(DEMAND_WINDOW_S)
    bounds = np.arange(np.floor(edges[0] / w) * w, np.ceil(edges[-1] / w) * w + w / 2, w)
    e = np.diff(np.interp(bounds, edges, energy))
    c = np.diff(np.interp(bounds, edges, covered))
    keep = c > 0
    index = pd.to_datetime(bounds[:-1][keep], unit="s")
    return pd.Series(e[keep] / c[keep] / 1000.0, index=index, name="demand_kW")


def monthly_peaks_kw(demand: pd.Series) -> pd.Series:
    """Peak of the 15-min demand [kW] of each calendar month (a window counts in the month it starts)."""
    return demand.groupby(demand.index.to_period("M")).max()


def cost_kpis(
    ts: pd.DataFrame,
    settings: CostSettings | None = None,
    columns: Sequence[str] = ("fan_power", "chiller_power"),
    *,
    prices: pd.Series | None = None,
) -> dict[str, float]:
    """The cost, peak-demand and emission KPIs of :data:`COST_KPIS` (see the module docstring).

    Parameters
    ----------
    ts : pandas.DataFrame
        ``dt_s`` [s] and the power ``columns`` [W] (record averages); index = end of each record.
    settings : CostSettings, optional
        Price, demand charge [$/kW] and emission factor [kgCO2/kWh] (default ``CostSettings()``).
    columns : sequence of str
        Electric power columns [W] (default fan + chiller).
    prices : pandas.Series, optional
        Hourly prices [$/kWh] by hour of year, in place of ``settings.price`` (e.g. read once).
    """
    settings = settings or CostSettings()
    if prices is None:
        prices = hourly_prices(settings.price)
    energy = electric_power_w(ts, columns) * ts["dt_s"].to_numpy(dtype=float) / J_PER_KWH  # [kWh]
    cost_energy = float(np.sum(energy * record_prices(ts, prices))) if len(ts) else 0.0
    demand = demand_15min_kw(ts, columns)
    peaks = monthly_peaks_kw(demand)
    cost_demand = float(settings.demand_charge_usd_per_kw * peaks.sum())
    return {
        "cost_total": cost_energy + cost_demand,
        "cost_energy": cost_energy,
        "cost_demand": cost_demand,
        "peak_demand_kW": float(demand.max()) if len(demand) else float("nan"),
        "emissions_kgCO2": float(np.sum(energy)) * settings.emission_factor_kg_per_kwh,
    }
