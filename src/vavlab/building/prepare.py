"""Prepare an EnergyPlus building model for co-simulation with ideal-loads supply.

The supervisory-control study (system.md §2, §4) lets EnergyPlus compute the envelope and
the loads while the HVAC plant is modelled in Python. A model is therefore reduced to its
building physics: HVAC systems, plant, thermostats, sizing and design days are removed,
and each conditioned zone gets one ``ZoneHVAC:IdealLoadsAirSystem`` (no thermostat) whose
supply mass flow, temperature and humidity ratio are set through the EnergyPlus API
actuators ``Ideal Loads Air System`` / ``Air Mass Flow Rate``, ``Air Temperature``,
``Air Humidity Ratio`` (EnergyPlus Application Guide for EMS, "Ideal Loads Air System").
Without actuators the ideal loads supply nothing: the zones float freely.

Time handling, chosen so that every prepared model runs on the same calendar:

* **Year.** The run period gets an explicit year (default 2017), so the day of the week
  never depends on EnergyPlus's guess. 2017 is the year EnergyPlus picks for a blank-year
  run period starting on a Saturday 1 July, and its 1 January is a Sunday, as the DOE
  reference run period states, so the DOE file keeps its own weekday calendar.
* **Daylight saving time.** ``RunPeriodControl:DaylightSavingTime`` is removed and the
  weather file's daylight saving period is not used: schedules run on standard time,
  which is the time the EnergyPlus API's ``hour()`` reports.
* **Holidays.** ``RunPeriodControl:SpecialDays`` are dropped by default (``keep_holidays``):
  e.g. 4 July is then an ordinary weekday, as in the study's schedule (HVAC on all
  weekdays). With ``keep_holidays=True`` they are kept and the weather file's holidays
  are used as well.

It also fixes what EnergyPlus 25.2 rejects in version 9.6 files: the two ``FuelFactors``
fields removed in the new IDD, the ``People`` mean radiant temperature type
``ZoneAveraged`` (now ``EnclosureAveraged``); ``Coil:Cooling:DX:SingleSpeed`` (which gained
a field) is removed with the rest of the HVAC. ``UtilityCost:*`` objects are removed too:
their meters (e.g. gas for heating) disappear with the HVAC. Other version transitions are
out of scope: files older than 9.6 must first go through EnergyPlus's IDFVersionUpdater.
"""

from __future__ import annotations

import os
import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import date
from pathlib import Path

from vavlab.building.idf import Idf, IdfObject, IdfSyntaxError, parse_idf
from vavlab.building.orphans import RemovedReference, remove_orphans
from vavlab.energyplus.cosim import ideal_loads_name
from vavlab.energyplus.install import ENERGYPLUS_VERSION
from vavlab.errors import ConfigError, InputError, InputFileError
from vavlab.io.results import write_text_atomic
from vavlab.spec import MODEL_YEAR, VALID_TIMESTEPS, RunSpec
from vavlab.spec import parse_month_day as _parse_month_day

#: Year of the run period (see the module docstring).
DEFAULT_YEAR = MODEL_YEAR

#: Default run period: the study's cooling month.
DEFAULT_RUN_PERIOD = (RunSpec.start, RunSpec.end)

#: DOE small-office zone names, in the order the project uses for arrays.
DOE_ZONE_ORDER = ("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN")

#: Class-name prefixes of HVAC, plant, control and sizing objects that are removed.
REMOVED_PREFIXES = (
    "AirLoopHVAC",
    "AirTerminal:",
    "ZoneHVAC:",
    "ZoneTerminalUnitList",
    "Coil:",
    "CoilSystem:",
    "CoilPerformance:",
    "Fan:",
    "FanPerformance:",
    "Branch",
    "Connector:",
    "ConnectorList",
    "Pipe:",
    "Duct",
    "Pump:",
    "HeaderedPumps:",
    "PlantLoop",
    "PlantEquipment",
    "PlantComponent:",
    "CondenserLoop",
    "CondenserEquipment",
    "Sizing:",
    "SizingPeriod:",
    "DesignSpecification:",
    "SetpointManager:",
    "AvailabilityManager",
    "Controller:",
    "ZoneControl:",
    "ThermostatSetpoint:",
    "NodeList",
    "OutdoorAir:Node",
    "OutdoorAir:Mixer",
    "Chiller:",
    "ChillerHeater:",
    "Boiler:",
    "WaterHeater:",
    "WaterUse:",
    "CoolingTower:",
    "FluidCooler:",
    "EvaporativeFluidCooler:",
    "HeatExchanger:",
    "Humidifier:",
    "Dehumidifier:",
    "EvaporativeCooler:",
    "HeatPump:",
    "AirConditioner:",
    "DistrictCooling",
    "DistrictHeating",
    "ThermalStorage:",
    "GroundHeatExchanger:",
    "HVACTemplate:",
    "UtilityCost:",
    "Refrigeration:",
    "SolarCollector:",
    "TemperingValve",
    "LoadProfile:Plant",
    "AirflowNetwork:Distribution:",
    "Output:Table:TimeBins",
)

#: Simulation-control objects replaced by :func:`set_run_control`.
RUN_CONTROL_CLASSES = (
    "SimulationControl",
    "RunPeriod",
    "RunPeriodControl:DaylightSavingTime",
    "Timestep",
)

#: Variables reported by every prepared model (key ``*``).
OUTPUT_VARIABLES = (
    "Zone Mean Air Temperature",
    "Zone Air Humidity Ratio",
    "Zone Ideal Loads Supply Air Mass Flow Rate",
    "Zone Ideal Loads Supply Air Temperature",
    "Zone Ideal Loads Supply Air Sensible Cooling Rate",
    "Zone Ideal Loads Supply Air Total Cooling Rate",
    "Zone Ideal Loads Supply Air Sensible Cooling Energy",
    "Zone Ideal Loads Supply Air Latent Cooling Energy",
    "Zone Ideal Loads Supply Air Total Cooling Energy",
    "Zone Ideal Loads Supply Air Sensible Heating Energy",
    "Site Outdoor Air Drybulb Temperature",
    "Site Outdoor Air Humidity Ratio",
    "Site Outdoor Air Barometric Pressure",
)

_UNCONDITIONED_NAME = re.compile(r"attic|plenum|crawl|unconditioned|shaft", re.IGNORECASE)


class BuildingModelError(InputError):
    """A building model cannot be prepared; the message names the problem and the fix."""


@dataclass(frozen=True)
class PreparedModel:
    """A model ready for co-simulation.

    Attributes
    ----------
    idf_path : Path
        The written EnergyPlus 25.2 input file.
    zones : tuple of str
        Conditioned zones, each with one ideal-loads object named ``f"{zone} Ideal Loads"``.
    removed : dict of str to int
        Number of objects removed per class (HVAC, controls, sizing, run control...).
    year : int
        Calendar year of the run period.
    run_period : tuple of str
        First and last day, ``("MM-DD", "MM-DD")``.
    timesteps_per_hour : int
        Zone time steps per hour.
    keep_holidays : bool
        Whether the model's special days (holidays) were kept.
    orphans : tuple of RemovedReference
        EMS objects and output requests removed because they referred to the removed
        HVAC (:mod:`vavlab.building.orphans`); also listed, with the HVAC objects, in
        ``removed_objects.csv`` beside the prepared model.
    """

    idf_path: Path
    zones: tuple[str, ...]
    removed: dict[str, int] = field(default_factory=dict)
    year: int = DEFAULT_YEAR
    run_period: tuple[str, str] = DEFAULT_RUN_PERIOD
    timesteps_per_hour: int = 12
    keep_holidays: bool = False
    orphans: tuple[RemovedReference, ...] = ()


#: File written beside the prepared model: every object preparation removed, with why.
REMOVED_OBJECTS_FILE = "removed_objects.csv"


def _removed_csv(hvac: Sequence[IdfObject], orphans: Sequence[RemovedReference]) -> str:
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["class", "name", "reason"])
    for obj in hvac:
        writer.writerow([obj.cls, obj.name, "HVAC, plant, control, sizing or run-control object"])
    for ref in orphans:
        writer.writerow([ref.cls, ref.name, ref.reason])
    return buf.getvalue()


def parse_month_day(text: str, year: int) -> date:
    """Parse ``"MM-DD"`` into a date of ``year`` (:func:`vavlab.spec.parse_month_day`)."""
    return _parse_month_day(text, "run_period", year=year)


def _check_run_settings(run_period: Sequence[str], year: int, timesteps_per_hour: int) -> tuple[date, date]:
    if isinstance(year, bool) or not isinstance(year, int) or not 1900 <= year <= 2200:
        raise ConfigError(f"year must be an integer in [1900, 2200], got {year!r}")
    if timesteps_per_hour not in VALID_TIMESTEPS:
        raise ConfigError(
            f"timesteps_per_hour must be one of {VALID_TIMESTEPS} (divisors of 60), got {timesteps_per_hour!r}"
        )
    if isinstance(run_period, str) or len(run_period) != 2:
        raise ConfigError(f"run_period must be a pair ('MM-DD', 'MM-DD'), got {run_period!r}")
    begin, end = (parse_month_day(d, year) for d in run_period)
    if end < begin:
        raise ConfigError(f"run_period ends ({run_period[1]}) before it begins ({run_period[0]})")
    return begin, end


#: Field names of ``SimulationControl`` (EnergyPlus 25.2 IDD), written as notes.
SIMULATION_CONTROL_FIELDS = (
    "Do Zone Sizing Calculation",
    "Do System Sizing Calculation",
    "Do Plant Sizing Calculation",
    "Run Simulation for Sizing Periods",
    "Run Simulation for Weather File Run Periods",
    "Do HVAC Sizing Simulation for Sizing Periods",
    "Maximum Number of HVAC Sizing Simulation Passes",
)


def add_simulation_control(idf: Idf, *, zone_sizing: bool = False, weather_file_run: bool = True) -> IdfObject:
    """Add ``SimulationControl``: no system/plant sizing; zone sizing on the sizing periods when
    ``zone_sizing`` (the design-day pass of :mod:`vavlab.building.design_loads`), the weather-file
    run period when ``weather_file_run`` (every co-simulation)."""

    def yes(flag: bool) -> str:
        return "Yes" if flag else "No"

    return idf.add(
        "SimulationControl",
        yes(zone_sizing),
        "No",
        "No",
        yes(zone_sizing),
        yes(weather_file_run),
        "No",
        1,
        notes=SIMULATION_CONTROL_FIELDS,
    )


def set_run_control(
    idf: Idf,
    *,
    run_period: Sequence[str] = DEFAULT_RUN_PERIOD,
    year: int = DEFAULT_YEAR,
    timesteps_per_hour: int = 12,
    keep_holidays: bool = False,
) -> list[IdfObject]:
    """Replace simulation control, run period, time step, daylight saving and holidays.

    Returns the removed objects. See the module docstring for the calendar choices.
    """
    begin, end = _check_run_settings(run_period, year, timesteps_per_hour)
    removed = idf.remove_classes(*RUN_CONTROL_CLASSES)
    if not keep_holidays:
        removed += idf.remove_classes("RunPeriodControl:SpecialDays")
    add_simulation_control(idf)
    idf.add("Timestep", timesteps_per_hour, notes=("Number of Timesteps per Hour",))
    idf.add(
        "RunPeriod",
        f"vavlab {begin:%m-%d} to {end:%m-%d}",
        begin.month,
        begin.day,
        year,
        end.month,
        end.day,
        year,
        "",
        "Yes" if keep_holidays else "No",
        "No",
        "No",
        "Yes",
        "Yes",
        "No",
        notes=(
            "Name",
            "Begin Month",
            "Begin Day of Month",
            "Begin Year",
            "End Month",
            "End Day of Month",
            "End Year",
            "Day of Week for Start Day (from the year)",
            "Use Weather File Holidays and Special Days",
            "Use Weather File Daylight Saving Period",
            "Apply Weekend Holiday Rule",
            "Use Weather File Rain Indicators",
            "Use Weather File Snow Indicators",
            "Treat Weather as Actual",
        ),
    )
    return removed


def add_ideal_loads(idf: Idf, zones: Sequence[str]) -> None:
    """Add one ideal-loads air system, its equipment list and connections per zone.

    Supply limits are wide (5–60 °C, no flow or capacity limit) so that the values set
    through the API actuators are delivered as they are; humidity control is left to the
    ``Air Humidity Ratio`` actuator.
    """
    for zone in zones:
        name = ideal_loads_name(zone)
        supply = f"{zone} Ideal Loads Supply Node"
        idf.add(
            "ZoneHVAC:IdealLoadsAirSystem",
            name,
            "",
            supply,
            "",
            "",
            60.0,
            5.0,
            0.025,
            0.002,
            "NoLimit",
            "",
            "",
            "NoLimit",
            "",
            "",
            "",
            "",
            "None",
            "",
            "None",
            notes=(
                "Name",
                "Availability Schedule Name",
                "Zone Supply Air Node Name",
                "Zone Exhaust Air Node Name",
                "System Inlet Air Node Name",
                "Maximum Heating Supply Air Temperature {C}",
                "Minimum Cooling Supply Air Temperature {C}",
                "Maximum Heating Supply Air Humidity Ratio {kg/kg}",
                "Minimum Cooling Supply Air Humidity Ratio {kg/kg}",
                "Heating Limit",
                "Maximum Heating Air Flow Rate",
                "Maximum Sensible Heating Capacity",
                "Cooling Limit",
                "Maximum Cooling Air Flow Rate",
                "Maximum Total Cooling Capacity",
                "Heating Availability Schedule Name",
                "Cooling Availability Schedule Name",
                "Dehumidification Control Type",
                "Cooling Sensible Heat Ratio",
                "Humidification Control Type",
            ),
        )
        idf.add(
            "ZoneHVAC:EquipmentList",
            f"{zone} Equipment",
            "SequentialLoad",
            "ZoneHVAC:IdealLoadsAirSystem",
            name,
            1,
            1,
            "",
            "",
            notes=(
                "Name",
                "Load Distribution Scheme",
                "Zone Equipment 1 Object Type",
                "Zone Equipment 1 Name",
                "Zone Equipment 1 Cooling Sequence",
                "Zone Equipment 1 Heating or No-Load Sequence",
                "Zone Equipment 1 Sequential Cooling Fraction Schedule Name",
                "Zone Equipment 1 Sequential Heating Fraction Schedule Name",
            ),
        )
        idf.add(
            "ZoneHVAC:EquipmentConnections",
            zone,
            f"{zone} Equipment",
            supply,
            "",
            f"{zone} Air Node",
            f"{zone} Return Node",
            notes=(
                "Zone Name",
                "Zone Conditioning Equipment List Name",
                "Zone Air Inlet Node or NodeList Name",
                "Zone Air Exhaust Node or NodeList Name",
                "Zone Air Node Name",
                "Zone Return Air Node or NodeList Name",
            ),
        )


def add_outputs(idf: Idf, frequency: str = "Timestep") -> None:
    """Report the zone, ideal-loads and site variables (replacing duplicates) and SQLite."""
    if frequency.lower() not in ("timestep", "hourly"):
        raise ConfigError(f"output frequency must be 'Timestep' or 'Hourly', got {frequency!r}")
    wanted = {v.lower() for v in OUTPUT_VARIABLES}
    idf.remove_where(lambda o: o.key == "output:variable" and o.get(1).lower() in wanted)
    for var in OUTPUT_VARIABLES:
        idf.add("Output:Variable", "*", var, frequency, notes=("Key Value", "Variable Name", "Reporting Frequency"))
    if not idf.by_class("Output:SQLite"):
        idf.add("Output:SQLite", "SimpleAndTabular", notes=("Option Type",))


def _version(idf: Idf) -> tuple[int, int]:
    objs = idf.by_class("Version")
    if not objs:
        return (0, 0)
    match = re.match(r"\s*(\d+)\.(\d+)", objs[0].get(0))
    return (int(match.group(1)), int(match.group(2))) if match else (0, 0)


def fix_version(idf: Idf, source: str) -> None:
    """Bring a 9.6 model to what EnergyPlus 25.2 accepts and set ``Version`` to 25.2."""
    version = _version(idf)
    if version == (0, 0):
        raise BuildingModelError(
            f"building model {source} has no (readable) Version object "
            "(fix: add 'Version,9.6;' or the version the file was written for)"
        )
    if version < (9, 6):
        raise BuildingModelError(
            f"building model {source} is EnergyPlus {version[0]}.{version[1]}; vavlab reads 9.6 "
            "and newer (fix: convert it with EnergyPlus's IDFVersionUpdater first)"
        )
    newest = tuple(int(x) for x in ENERGYPLUS_VERSION.split("."))
    if version > newest:
        raise BuildingModelError(
            f"building model {source} is EnergyPlus {version[0]}.{version[1]}, newer than the "
            f"EnergyPlus {ENERGYPLUS_VERSION} vavlab runs (fix: save it as version "
            f"{ENERGYPLUS_VERSION} or older)"
        )
    if version < (22, 0):
        # 9.6 -> 22.1 transition: 'Units of Measure' and 'Energy per Unit Factor' went away.
        for obj in idf.by_class("FuelFactors"):
            del obj.fields[1:3]
    for obj in idf.by_class("People"):
        obj.fields = ["EnclosureAveraged" if f.lower() == "zoneaveraged" else f for f in obj.fields]
    idf.remove_classes("Version")
    idf.objects.insert(0, IdfObject("Version", [ENERGYPLUS_VERSION]))


def _zone_names(idf: Idf) -> list[str]:
    return [z.name for z in idf.by_class("Zone")]


def _expand(idf: Idf, name: str) -> list[str]:
    """Zone names behind a zone or zone-list name."""
    zl = idf.find("ZoneList", name)
    return zl.fields[1:] if zl is not None else [name]


def find_conditioned_zones(idf: Idf) -> list[str]:
    """Zones the model conditions, in model order.

    A zone is conditioned when it has a thermostat (``ZoneControl:Thermostat*``) or zone
    HVAC equipment (``ZoneHVAC:EquipmentConnections``, ``HVACTemplate:Zone:*``). A model
    with neither (a bare envelope) gets every zone except those named like an attic,
    plenum, crawl space or shaft and those excluded from the floor area
    ("Part of Total Floor Area" = No) or with a zone multiplier below 1.
    """
    zones = _zone_names(idf)
    by_lower = {z.lower(): z for z in zones}
    marked: set[str] = set()
    for obj in idf.objects:
        if obj.key.startswith("zonecontrol:thermostat") or obj.key.startswith("hvactemplate:zone:"):
            target = obj.get(1) if obj.key.startswith("zonecontrol") else obj.get(0)
            marked.update(z.lower() for z in _expand(idf, target))
        elif obj.key == "zonehvac:equipmentconnections":
            marked.add(obj.get(0).lower())
    if marked:
        return [z for z in zones if z.lower() in marked and z.lower() in by_lower]
    result = []
    for obj in idf.by_class("Zone"):
        multiplier = obj.get(6) or "1"
        try:
            mult_ok = float(multiplier) >= 1
        except ValueError:
            mult_ok = True
        part_of_area = obj.get(12).lower() != "no"
        if not _UNCONDITIONED_NAME.search(obj.name) and part_of_area and mult_ok:
            result.append(obj.name)
    return result


def order_zones(zones: Sequence[str]) -> tuple[str, ...]:
    """DOE small-office names first in :data:`DOE_ZONE_ORDER`, then the rest in model order."""
    lower = {z.lower(): z for z in zones}
    doe = [lower[d.lower()] for d in DOE_ZONE_ORDER if d.lower() in lower]
    return tuple(doe + [z for z in zones if z not in doe])


def load_model(src: str | os.PathLike[str]) -> tuple[Idf, str]:
    """Parse a model from a path or from IDF text; return it with a label for messages.

    A ``str`` containing a newline or ``;`` is taken as IDF text, anything else as a path.
    """
    if isinstance(src, str) and ("\n" in src or ";" in src):
        label = "(IDF text)"
        try:
            return parse_idf(src), label
        except IdfSyntaxError as exc:
            raise BuildingModelError(f"building model {label} is not valid EnergyPlus input: {exc}") from exc
    path = Path(src)
    if not path.exists():
        raise InputFileError(
            f"building model file not found: {path} (fix: check the path, or generate the "
            "DOE small office with `vavlab building --out FILE`)"
        )
    try:
        idf = Idf.read(path)
    except IdfSyntaxError as exc:
        raise BuildingModelError(f"building model {path} is not valid EnergyPlus input: {exc}") from exc
    except OSError as exc:
        raise BuildingModelError(
            f"cannot read building model {path}: {exc.strerror or exc} (fix: give the path of a readable .idf file)"
        ) from exc
    return idf, str(path)


def prepare_model(
    src: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    run_period: Sequence[str] = DEFAULT_RUN_PERIOD,
    year: int = DEFAULT_YEAR,
    timesteps_per_hour: int = 12,
    zones: Sequence[str] | None = None,
    keep_holidays: bool = False,
    output_frequency: str = "Timestep",
) -> PreparedModel:
    """Reduce a building model to envelope and loads with one ideal-loads system per zone.

    Idempotent: preparing a prepared (or generated) model gives the same model. EMS code
    and output requests that refer to the removed HVAC are removed too
    (:func:`vavlab.building.orphans.remove_orphans`); every removed object is listed, with
    the reason, in ``removed_objects.csv`` beside ``out_path``.

    Parameters
    ----------
    src : path or str
        An ``.idf`` file, or IDF text (a string containing a newline or ``;``).
    out_path : path
        Where to write the prepared model (atomically).
    run_period : (str, str)
        First and last day ``"MM-DD"``, inclusive.
    year : int
        Calendar year of the run period (fixes the day of the week; default 2017).
    timesteps_per_hour : int
        Zone time steps per hour, a divisor of 60.
    zones : sequence of str, optional
        Zones to condition, overriding the detection of :func:`find_conditioned_zones`;
        kept in the given order.
    keep_holidays : bool
        Keep ``RunPeriodControl:SpecialDays`` (default: drop them, see module docstring).
    output_frequency : {"Timestep", "Hourly"}
        Reporting frequency of the output variables.

    Returns
    -------
    PreparedModel

    Raises
    ------
    FileNotFoundError
        ``src`` is a path that does not exist.
    BuildingModelError
        The file is unreadable or malformed, has no zones, no conditioned zones, or
        ``zones`` names a zone the model lacks.
    """
    _check_run_settings(run_period, year, timesteps_per_hour)
    idf, label = load_model(src)
    all_zones = _zone_names(idf)
    if not all_zones:
        raise BuildingModelError(
            f"building model {label} has no Zone objects (fix: give a building model with "
            "at least one zone and its surfaces)"
        )
    if zones is not None:
        if isinstance(zones, str):
            zones = [zones]
        by_lower = {z.lower(): z for z in all_zones}
        unknown = [z for z in zones if z.lower() not in by_lower]
        if unknown:
            raise BuildingModelError(
                f"zone(s) {', '.join(map(repr, unknown))} not in building model {label}; "
                f"its zones are: {', '.join(all_zones)} (fix: pass zones= from that list)"
            )
        if not zones:
            raise BuildingModelError(
                f"zones= is empty for building model {label} (fix: name at least one of: "
                f"{', '.join(all_zones)}, or pass zones=None to detect them)"
            )
        chosen = tuple(dict.fromkeys(by_lower[z.lower()] for z in zones))
    else:
        detected = find_conditioned_zones(idf)
        if not detected:
            raise BuildingModelError(
                f"building model {label} has no conditioned zones: no thermostat or zone HVAC "
                f"equipment, and every zone looks unconditioned (attic/plenum name, not part "
                f"of the floor area, or multiplier < 1): {', '.join(all_zones)} "
                "(fix: pass zones=[...] naming the zones to condition)"
            )
        chosen = order_zones(detected)
    fix_version(idf, label)
    prefixes = tuple(p.lower() for p in REMOVED_PREFIXES)
    removed = idf.remove_where(lambda o: o.key.startswith(prefixes))
    orphans = remove_orphans(idf, removed)
    removed += set_run_control(
        idf,
        run_period=run_period,
        year=year,
        timesteps_per_hour=timesteps_per_hour,
        keep_holidays=keep_holidays,
    )
    add_ideal_loads(idf, chosen)
    add_outputs(idf, output_frequency)
    out = write_text_atomic(out_path, idf.to_text())
    write_text_atomic(out.with_name(REMOVED_OBJECTS_FILE), _removed_csv(removed, orphans))
    counts = Counter(o.cls for o in removed)
    return PreparedModel(
        idf_path=out,
        zones=chosen,
        removed=dict(sorted(counts.items())),
        year=year,
        run_period=(str(run_period[0]), str(run_period[1])),
        timesteps_per_hour=timesteps_per_hour,
        keep_holidays=keep_holidays,
        orphans=tuple(orphans),
    )
