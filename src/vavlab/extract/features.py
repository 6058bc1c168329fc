"""Tree inputs: which Table 3 observations the rules may use, their units and identifiers.

The paper (§3.1.2) fits the trees on "a subset of DRL observations reported in Table 3,
including supply air conditions from AHU, supply water conditions from the chiller, air
temperatures of zones, current and predicted values of outdoor air temperature, and the
positions of valves and dampers of VAV boxes". vavlab reads that as exactly these Table 3
entries (names of :func:`vavlab.env.observation.observation_names`):

- supply air: ``sat [°C]``, ``supply_air_flow [m3/s]``;
- supply water: ``swt [°C]``, ``rwt [°C]``, ``chw_flow [m3/s]``;
- zones: ``zat:<zone> [°C]`` for every zone;
- outdoor: ``outdoor_drybulb [°C]``, ``outdoor_forecast_{1,2,3,4}h [°C]``;
- VAV boxes: ``vav_damper:<zone> [-]`` for every zone (the boxes have no reheat valves here).

- calendar (only in vectors of the ``"vavlab"`` observation variant, :data:`CALENDAR_FEATURES`):
  ``day_of_week [-]``, ``hours_since_start [h]``, ``off_hours_before_start [h]`` — the inputs
  the policy itself had (:func:`vavlab.env.observation.time_features`); a BAS computes them from
  its clock and the HVAC schedule (definitions in :data:`CALENDAR_DEFINITIONS`, also in the
  points list). A Table 3 (``"paper"``) vector has none of them, so the paper's extraction is
  unchanged.

- portable (vectors of the ``"portable"`` observation variant, :data:`PORTABLE_FEATURES`): the
  zone aggregates (warmest, mean and coldest zone less the set point, share of zones calling
  for cooling, largest and mean damper, SAT and pressure request counts), ``sat [°C]``,
  ``supply_air_flow_fraction [-]``, ``return_air_temperature [°C]``, ``swt [°C]``,
  ``rwt [°C]``, the outdoor temperature and its forecasts, and the calendar features. Rules on
  them name no zone and run on any building.

Left out: the outdoor air flow, the fan speed and the mixed air temperature (direct
consequences of the damper action being predicted, through the mixing box and the A2006 fan
loop), and the hour of day and occupancy (not in the paper's list; with them the trees learn
a clock schedule instead of a response to the plant state).

*Own measurement* (:func:`own_measurements`, ``exclude_own_measurement`` of
:func:`vavlab.extract.extract`): the measured value an action sets itself. A decision's
observation is taken after 30 min of the previous action, so that value mostly reads back the
previous action; a tree splitting on it learns "keep what you did" and locks into one rule.
Per action:

- ``swt``: ``swt [°C]``, the measured chilled-water supply temperature (it follows the SWT
  setpoint, within the chiller's capacity);
- ``valve``: ``chw_flow [m3/s]``, the chilled-water flow through the coil (the valve position is
  not measured; at the pump's head the flow is set by the position);
- ``damper``: nothing among the tree inputs: its own measurement, the outdoor air flow, is not
  an input at all (above);
- ``zone_offset`` (extended actions): every zone air temperature ``zat:<zone> [°C]``. The
  offset moves the cooling setpoint the VAV boxes hold the zones at, so a zone temperature
  reads back the offset applied: a tree splitting on it learns "a warm zone gets a higher
  offset" (the offset made it warm), which feeds back on itself in closed loop and drifts the
  zones to the band's edge.

For a model of the ``"g36"`` action set (offsets of Guideline 36's set points,
:data:`G36_OWN_MEASUREMENTS`):

- ``sat_offset``: ``sat [°C]``, the measured supply air temperature (G36's cooling-coil loop
  holds it at the moved SAT setpoint within the step);
- ``chw_offset``: ``swt [°C]``, the measured chilled-water supply temperature (the chiller
  holds it at the moved setpoint, as for ``swt``);
- ``zone_offset``: the zone air temperatures, as for the extended set, and in a
  ``"portable"`` vector the inputs computed from them alone (the zone temperatures less the
  fixed 24 °C set point, ``zat_minus_setpoint_{max,mean,min} [K]``, the share of zones above it,
  ``cooling_zone_share [-]``, and the SAT requests of the zones' temperatures,
  ``sat_requests [-]``): each reads back the offset the same way. (The extended set's entry is
  kept to the per-zone temperatures, so its extractions are unchanged.)

Identifiers: each feature also gets an upper-case identifier valid in Python and in IEC 61131-3
Structured Text (``zat:Core_ZN [°C]`` -> ``ZAT_CORE_ZN``), used by the code exports and kept
in the JSON rules file.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from vavlab.env.observation import PORTABLE_NAMES, TIME_FEATURE_NAMES
from vavlab.errors import ConfigError, InputError

#: Fixed (zone-independent) feature names, in Table 3 order.
FIXED_FEATURES = (
    "sat [°C]",
    "supply_air_flow [m3/s]",
    "outdoor_drybulb [°C]",
    "chw_flow [m3/s]",
    "swt [°C]",
    "rwt [°C]",
    "outdoor_forecast_1h [°C]",
    "outdoor_forecast_2h [°C]",
    "outdoor_forecast_3h [°C]",
    "outdoor_forecast_4h [°C]",
)
#: Tree inputs of a ``"portable"`` vector: its names less the mixed air temperature, the hour
#: and the occupancy (left out as in Table 3, module docstring).
PORTABLE_FEATURES: tuple[str, ...] = tuple(
    n for n in PORTABLE_NAMES if n not in ("mixed_air_temperature [°C]", "hour [h]", "occupancy [-]")
)
#: Calendar features of the ``"vavlab"`` observation variant, used when the decisions have them.
CALENDAR_FEATURES: tuple[str, ...] = tuple(TIME_FEATURE_NAMES)

#: How a building automation system computes each calendar feature (points list, rules.md).
CALENDAR_DEFINITIONS = {
    "day_of_week [-]": "day of the week from the BAS clock, 1 = Sunday, 2 = Monday ... 7 = Saturday",
    "hours_since_start [h]": (
        "hours since today's scheduled HVAC start (06:00 in the study schedule): clock hour minus start "
        "hour while the HVAC schedule is on, 0 while it is off"
    ),
    "off_hours_before_start [h]": (
        "length of the off period before today's scheduled start: 24 h per non-working day between "
        "the previous working day and today, plus (24 - stop hour) + start hour; 11 h after an "
        "ordinary weekday night (19:00-06:00), 59 h on a Monday after a weekend; holidays are not counted"
    ),
}

#: Per action, the tree inputs that measure the action's own effect (module docstring).
#: A name ending in ``:`` stands for every per-zone input with that prefix.
OWN_MEASUREMENTS: dict[str, tuple[str, ...]] = {
    "swt": ("swt [°C]",),
    "damper": (),
    "valve": ("chw_flow [m3/s]",),
    "zone_offset": ("zat:",),
}
#: The own measurements of the ``"g36"`` action set's offsets (module docstring).
G36_OWN_MEASUREMENTS: dict[str, tuple[str, ...]] = {
    "sat_offset": ("sat [°C]",),
    "chw_offset": ("swt [°C]",),
    "zone_offset": (
        "zat:",
        "zat_minus_setpoint_max [K]",
        "zat_minus_setpoint_mean [K]",
        "zat_minus_setpoint_min [K]",
        "cooling_zone_share [-]",
        "sat_requests [-]",
    ),
}

#: Per-zone feature name patterns.
ZONE_PREFIXES = ("zat:", "vav_damper:")

#: Every Table 3 name vavlab knows (regular expression), for validating rules files.
TABLE3_NAME = re.compile(
    r"^(sat \[°C\]|supply_air_flow \[m3/s\]|outdoor_air_flow \[m3/s\]|outdoor_drybulb \[°C\]"
    r"|fan_speed \[-\]|mixed_air_temperature \[°C\]|chw_flow \[m3/s\]|swt \[°C\]|rwt \[°C\]"
    r"|hour \[h\]|occupancy \[-\]|outdoor_forecast_[1-4]h \[°C\]"
    r"|day_of_week \[-\]|hours_since_start \[h\]|off_hours_before_start \[h\]"
    r"|supply_air_flow_fraction \[-\]|return_air_temperature \[°C\]|zat_minus_setpoint_(max|mean|min) \[K\]"
    r"|cooling_zone_share \[-\]|vav_damper_(max|mean) \[-\]|sat_requests \[-\]|pressure_requests \[-\]"
    r"|zat:[^\[\]]+ \[°C\]|vav_damper:[^\[\]]+ \[-\])$"
)

_UNIT = re.compile(r"^(?P<base>.*?)\s*\[(?P<unit>[^\]]*)\]$")

# Reserved words of IEC 61131-3 ST (and Python) that an identifier must not equal.
_RESERVED = {
    "AND",
    "OR",
    "XOR",
    "NOT",
    "MOD",
    "IF",
    "THEN",
    "ELSIF",
    "ELSE",
    "END_IF",
    "CASE",
    "OF",
    "FOR",
    "TO",
    "BY",
    "DO",
    "WHILE",
    "REPEAT",
    "UNTIL",
    "RETURN",
    "EXIT",
    "TRUE",
    "FALSE",
    "REAL",
    "INT",
    "BOOL",
    "VAR",
    "VAR_INPUT",
    "VAR_OUTPUT",
    "END_VAR",
    "FUNCTION_BLOCK",
    "END_FUNCTION_BLOCK",
    "NONE",
    "IS",
    "IN",
    "DEF",
    "CLASS",
    "LAMBDA",
    "PASS",
    "TIME",
    "DATE",
}


def split_unit(name: str) -> tuple[str, str]:
    """``"zat:Core_ZN [°C]"`` -> ``("zat:Core_ZN", "°C")``; no bracket -> unit ``""``."""
    m = _UNIT.match(name.strip())
    if not m:
        return name.strip(), ""
    return m.group("base"), m.group("unit")


def identifier(name: str) -> str:
    """Upper-case identifier of a feature name, valid in Python and Structured Text.

    Non-alphanumeric runs become one underscore; the unit is dropped; a leading digit gets an
    ``F_`` prefix; reserved words get an ``_IN`` suffix.

    Examples
    --------
    >>> identifier("zat:Core_ZN [°C]")
    'ZAT_CORE_ZN'
    >>> identifier("outdoor_forecast_2h [°C]")
    'OUTDOOR_FORECAST_2H'
    """
    base, _ = split_unit(name)
    ident = re.sub(r"[^0-9A-Za-z]+", "_", base).strip("_").upper()
    if not ident:
        raise InputError(f"feature name '{name}' has no letters or digits to build an identifier from")
    if ident[0].isdigit():
        ident = "F_" + ident
    if ident in _RESERVED:
        ident += "_IN"
    return ident


def identifiers(names: Sequence[str]) -> dict[str, str]:
    """Identifier of every name; raises ValueError when two names collide."""
    out: dict[str, str] = {}
    seen: dict[str, str] = {}
    for name in names:
        ident = identifier(name)
        if ident in seen:
            raise InputError(
                f"features '{seen[ident]}' and '{name}' map to the same identifier {ident}. "
                "Fix: rename one of them (zone names must differ in more than case/punctuation)"
            )
        seen[ident] = name
        out[name] = ident
    return out


def display_name(name: str) -> str:
    """Short label for rule text: ``"sat [°C]"`` -> ``"SAT"``, ``"zat:Core_ZN [°C]"`` -> ``"zat:Core_ZN"``."""
    base, _ = split_unit(name)
    return base.upper() if base in ("sat", "swt", "rwt") else base


def tree_features(observation_names: Sequence[str]) -> list[str]:
    """The tree inputs (module docstring) among ``observation_names``, in vector order
    (Table 3, then the calendar features where the vector has them; :data:`PORTABLE_FEATURES`
    of a ``"portable"`` vector).

    Raises
    ------
    ValueError
        A fixed feature is missing from ``observation_names`` (not a Table 3 vector).
    """
    names = list(observation_names)
    if all(f in names for f in PORTABLE_FEATURES) and not any(n.startswith(ZONE_PREFIXES) for n in names):
        return [n for n in names if n in PORTABLE_FEATURES]  # a "portable" vector
    missing = [f for f in FIXED_FEATURES if f not in names]
    if missing:
        raise InputError(
            f"observation names lack {missing}. Fix: use the Table 3 names of "
            "vavlab.env.observation.observation_names(design) (decisions.parquet columns)"
        )
    keep = set(FIXED_FEATURES) | set(CALENDAR_FEATURES)
    return [n for n in names if n in keep or n.startswith(ZONE_PREFIXES)]


def own_measurements(action: str, action_set: str | None = None) -> tuple[str, ...]:
    """The inputs that measure ``action``'s own effect: :data:`G36_OWN_MEASUREMENTS` for the
    ``"g36"`` action set (default: the set whose action ``sat_offset`` is, when ``action`` is
    one only it has), :data:`OWN_MEASUREMENTS` otherwise."""
    g36 = action_set == "g36" or (action_set is None and action in ("sat_offset", "chw_offset"))
    table = G36_OWN_MEASUREMENTS if g36 else OWN_MEASUREMENTS
    try:
        return table[action]
    except KeyError:
        raise ConfigError(f"unknown action '{action}'. Fix: one of {', '.join(table)}") from None


def action_features(
    features: Sequence[str],
    actions: Sequence[str],
    *,
    exclude_own_measurement: bool = False,
    action_set: str | None = None,
) -> dict[str, list[str]]:
    """The inputs of each action's tree: ``features``, less the action's own measurement when
    ``exclude_own_measurement`` (module docstring; ``action_set`` as :func:`own_measurements`,
    default the ``"g36"`` set's when ``actions`` has ``sat_offset``)."""
    if action_set is None and "sat_offset" in actions:
        action_set = "g36"
    out = {}
    for a in actions:
        own = own_measurements(a, action_set) if exclude_own_measurement else ()
        names = {n for n in own if not n.endswith(":")}
        prefixes = tuple(n for n in own if n.endswith(":"))
        out[a] = [f for f in features if f not in names and not (prefixes and f.startswith(prefixes))]
    return out
