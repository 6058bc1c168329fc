"""Points list of the rules: BACnet EDE (``points_ede.csv``) and Brick (``points.ttl``).

The rules read one BAS point per input feature and write one per action. Two machine-readable
lists of those points:

- :func:`to_ede`: the BACnet *Engineering Data Exchange* CSV of the B.I.G.-EU (layout 2.3,
  ``;``-separated, header block then one row per object): an ``analog-input`` (object type 0)
  per sensed input, an ``analog-value`` (2) per computed input (the outdoor temperature
  forecasts; the calendar features of the ``"vavlab"`` observation, each with its definition
  in the description, :data:`vavlab.extract.features.CALENDAR_DEFINITIONS`), an
  ``analog-value`` for the SWT setpoint (written to the chiller plant) and for the ``"g36"``
  set's set-point offsets (written to the Guideline 36 sequence), an ``analog-output``
  (1) for the economizer damper, the cooling valve and the zone offset, and a read-only
  ``analog-value`` per action with the fired rule number. BACnet engineering units (ASHRAE
  135 ``BACnetEngineeringUnits``): degrees-celsius 62, cubic-meters-per-second 85, no-units 95,
  hours 71.
  Ranges: outputs the action range; inputs the range of the training data when given (outside
  it the rules extrapolate). A sensor in fault (``Status_Flags`` FAULT, ``Reliability`` not
  no-fault-detected) is the "missing input" of the rules (rule 0; CDL ``<IDENT>_AVA`` false).
- :func:`brick_graph`: the same points in Brick (an ``AHU`` with its sensors, the chiller, VAV
  boxes and zones (``rec:HVACZone``, Brick 1.4+), the economizer damper and chilled-water
  valve with their commands; Brick 1.3+ names: leaving/entering chilled water), each
  with a QUDT unit and the EDE key as its label, as an :class:`rdflib.Graph` (Turtle through
  :func:`to_brick_turtle`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from vavlab.errors import ConfigError, InputError
from vavlab.extract.export import ST_OUTPUTS, ST_RULE_OUTPUTS
from vavlab.extract.features import CALENDAR_DEFINITIONS, CALENDAR_FEATURES, split_unit
from vavlab.extract.rules import ACTION_LABELS, ACTION_UNITS, RuleBook

BRICK_NS = "https://brickschema.org/schema/Brick#"
QUDT_UNIT_NS = "http://qudt.org/vocab/unit/"
#: Namespace of the building entities and points of the exported Brick model.
BUILDING_NS = "urn:vavlab:building#"
REC_NS = "https://w3id.org/rec#"
QUDT_SCHEMA_NS = "http://qudt.org/schema/qudt/"

#: BACnet object types (ASHRAE 135 ``BACnetObjectType``) used here.
OBJECT_TYPES = {"analog-input": 0, "analog-output": 1, "analog-value": 2}
#: vavlab unit -> BACnet engineering unit code (ASHRAE 135 ``BACnetEngineeringUnits``).
BACNET_UNITS = {"°C": 62, "m3/s": 85, "-": 95, "K": 121, "h": 71}  # K: delta-degrees-kelvin (a difference)
#: vavlab unit -> QUDT unit local name.
QUDT_UNITS = {"°C": "DEG_C", "m3/s": "M3-PER-SEC", "-": "UNITLESS", "K": "K", "h": "HR"}

EDE_HEADER = (
    "keyname",
    "device obj.-instance",
    "object-name",
    "object-type",
    "object-instance",
    "description",
    "present-value-default",
    "min-present-value",
    "max-present-value",
    "settable",
    "supports COV",
    "hi-limit",
    "low-limit",
    "state-text-reference",
    "unit-code",
    "vendor-specific-address",
)
EDE_LAYOUT_VERSION = "2.3"

#: Point names of the action outputs (the Structured Text / CDL output names).
ACTION_POINTS = ST_OUTPUTS


@dataclass(frozen=True)
class Point:
    """One BAS point of the rules."""

    key: str
    name: str
    object_type: str
    instance: int
    description: str
    unit: str
    settable: bool
    default: float | None = None
    low: float | None = None
    high: float | None = None
    feature: str | None = None
    action: str | None = None
    rule_number: bool = False


def _is_computed(feature: str) -> bool:
    """Written by a BAS program, not sensed: the forecasts and the calendar features."""
    return feature.startswith("outdoor_forecast_") or feature in CALENDAR_FEATURES


def _description(feature: str) -> str:
    """The point's description: the feature, and for a calendar feature how the BAS computes it."""
    definition = CALENDAR_DEFINITIONS.get(feature)
    return f"rule input {feature}" + (f": {definition}" if definition else "")


def rule_points(book: RuleBook, ranges: Mapping[str, tuple[float, float]] | None = None) -> list[Point]:
    """The points of ``book``: its input features, then per action the setpoint and the fired rule.

    Parameters
    ----------
    ranges : mapping, optional
        Feature name -> (min, max) of the training data [feature unit]; empty cells when absent.
    """
    ranges = dict(ranges or {})
    counters = {t: 0 for t in OBJECT_TYPES}
    points: list[Point] = []

    def nxt(kind: str) -> int:
        counters[kind] += 1
        return counters[kind]

    for f in book.features:
        unit = split_unit(f)[1]
        if unit not in BACNET_UNITS:
            raise InputError(
                f"feature '{f}' has unit '{unit}' with no BACnet unit. Fix: use one of {sorted(BACNET_UNITS)}"
            )
        kind = "analog-value" if _is_computed(f) else "analog-input"
        lo, hi = ranges.get(f, (None, None))
        ident = book.identifiers[f]
        points.append(
            Point(
                f"VAVLAB_{ident}",
                ident,
                kind,
                nxt(kind),
                _description(f),
                unit,
                settable=kind == "analog-value",
                low=lo,
                high=hi,
                feature=f,
            )
        )
    for action, rs in book.rulesets.items():
        unit = ACTION_UNITS[action]
        # set points (and set-point offsets) written to a sequence are values, positions outputs
        kind = "analog-value" if action in ("swt", "sat_offset", "chw_offset") else "analog-output"
        name = ACTION_POINTS[action]
        points.append(
            Point(
                f"VAVLAB_{name}",
                name,
                kind,
                nxt(kind),
                f"{ACTION_LABELS[action]} from the rules",
                unit,
                settable=True,
                default=rs.default,
                low=rs.spec.low,
                high=rs.spec.high,
                action=action,
            )
        )
        rname = ST_RULE_OUTPUTS[action]
        points.append(
            Point(
                f"VAVLAB_{rname}",
                rname,
                "analog-value",
                nxt("analog-value"),
                f"fired {ACTION_LABELS[action]} rule (0 = input missing)",
                "-",
                settable=False,
                default=0.0,
                low=0.0,
                high=float(len(rs.rules)),
                action=action,
                rule_number=True,
            )
        )
    return points


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        if not math.isfinite(value):
            return ""
        return repr(value)
    return str(value).replace(";", ",").replace("\n", " ")


def to_ede(
    book: RuleBook,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    *,
    device_instance: int = 1001,
    project: str = "vavlab supervisory rules",
    timestamp: str = "",
) -> str:
    """``points_ede.csv``: the EDE file (layout 2.3) of the rules' points on BACnet device ``device_instance``.

    ``timestamp`` fills ``TIMESTAMP_OF_LAST_CHANGE`` (empty by default so that the same rules give
    the same file).
    """
    if not 0 <= device_instance < 4194303:
        raise ConfigError(f"device_instance must be in [0, 4194302], got {device_instance}")
    lines = [
        "#Engineering-Data-Exchange - B.I.G.-EU",
        f"PROJECT_NAME;{_cell(project)}",
        "VERSION_OF_REFERENCEFILE;1",
        f"TIMESTAMP_OF_LAST_CHANGE;{_cell(timestamp)}",
        "AUTHOR_OF_LAST_CHANGE;vavlab",
        f"VERSION_OF_LAYOUT;{EDE_LAYOUT_VERSION}",
        "#" + ";".join(["mandatory"] * 5 + ["optional"] * (len(EDE_HEADER) - 5)),
        "# " + ";".join(EDE_HEADER),
    ]
    for p in rule_points(book, ranges):
        row = [
            p.key,
            device_instance,
            p.name,
            OBJECT_TYPES[p.object_type],
            p.instance,
            p.description,
            p.default,
            p.low,
            p.high,
            "Y" if p.settable else "N",
            "Y",
            None,
            None,
            None,
            BACNET_UNITS[p.unit],
            None,
        ]
        lines.append(";".join(_cell(v) for v in row))
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# Brick
# ---------------------------------------------------------------------------------------------

#: Fixed features -> (Brick point class, equipment key).
_BRICK_FIXED = {
    "sat": ("Supply_Air_Temperature_Sensor", "ahu"),
    "supply_air_flow": ("Supply_Air_Flow_Sensor", "ahu"),
    "outdoor_air_flow": ("Outside_Air_Flow_Sensor", "ahu"),
    "outdoor_drybulb": ("Outside_Air_Temperature_Sensor", "ahu"),
    "mixed_air_temperature": ("Mixed_Air_Temperature_Sensor", "ahu"),
    "fan_speed": ("Speed_Sensor", "ahu"),
    "chw_flow": ("Chilled_Water_Flow_Sensor", "chiller"),
    "swt": ("Leaving_Chilled_Water_Temperature_Sensor", "chiller"),
    "rwt": ("Entering_Chilled_Water_Temperature_Sensor", "chiller"),
    "occupancy": ("Occupancy_Sensor", "ahu"),
}
_BRICK_ACTIONS = {
    "swt": ("Leaving_Chilled_Water_Temperature_Setpoint", "chiller"),
    "damper": ("Damper_Position_Command", "economizer"),
    "valve": ("Valve_Position_Command", "valve"),
    # the common offset on the zones' cooling setpoints, a temperature difference set at the AHU level
    "zone_offset": ("Differential_Air_Temperature_Setpoint", "ahu"),
    # the "g36" set's offsets, temperature differences added to Guideline 36's SAT setpoint (AHU)
    # and to its chilled-water supply setpoint (chiller)
    "sat_offset": ("Differential_Air_Temperature_Setpoint", "ahu"),
    "chw_offset": ("Differential_Temperature_Setpoint", "chiller"),
}


def _safe(text: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in text)


def brick_graph(book: RuleBook, ranges: Mapping[str, tuple[float, float]] | None = None):
    """The rules' points as a Brick model (:class:`rdflib.Graph`; module docstring)."""
    from rdflib import RDF, RDFS, Graph, Literal, Namespace

    brick = Namespace(BRICK_NS)
    unit_ns = Namespace(QUDT_UNIT_NS)
    bldg = Namespace(BUILDING_NS)
    rec = Namespace(REC_NS)
    qudt = Namespace(QUDT_SCHEMA_NS)
    g = Graph()
    g.bind("brick", brick)
    g.bind("unit", unit_ns)
    g.bind("bldg", bldg)
    g.bind("rec", rec)
    g.bind("qudt", qudt)
    equip = {
        "ahu": (bldg.AHU_1, brick.AHU, "AHU"),
        "chiller": (bldg.Chiller_1, brick.Chiller, "chiller"),
        "economizer": (bldg.Economizer_Damper_1, brick.Economizer_Damper, "economizer damper"),
        "valve": (bldg.CHW_Valve_1, brick.Chilled_Water_Valve, "cooling coil chilled-water valve"),
        "weather": (bldg.Weather_Station_1, brick.Weather_Station, "outdoor temperature forecast source"),
    }
    used: set[str] = set()

    def entity(key: str):
        node, cls, label = equip[key]
        if key not in used:
            used.add(key)
            g.add((node, RDF.type, cls))
            g.add((node, RDFS.label, Literal(label)))
            if key in ("economizer", "valve"):
                g.add((node, brick.isPartOf, bldg.AHU_1))
                entity("ahu")
            if key == "chiller":
                g.add((node, brick.feeds, bldg.AHU_1))
                entity("ahu")
        return node

    def zone_equipment(zone: str):
        vav, z = bldg[f"VAV_{_safe(zone)}"], bldg[f"Zone_{_safe(zone)}"]
        if vav not in used:
            used.add(vav)
            g.add((vav, RDF.type, brick.VAV))
            g.add((vav, RDFS.label, Literal(f"VAV box {zone}")))
            g.add((z, RDF.type, rec.HVACZone))
            g.add((z, RDFS.label, Literal(zone)))
            g.add((entity("ahu"), brick.feeds, vav))
            g.add((vav, brick.feeds, z))
        return vav, z

    for p in rule_points(book, ranges):
        node = bldg[p.key]
        if p.rule_number:
            continue  # a diagnostic of the rules, not a building point (EDE only)
        if p.feature is not None:
            base, _ = split_unit(p.feature)
            if base.startswith("zat:"):
                cls, owner = brick.Zone_Air_Temperature_Sensor, zone_equipment(base[4:])[1]
            elif base.startswith("vav_damper:"):
                cls, owner = brick.Damper_Position_Sensor, zone_equipment(base[11:])[0]
            elif base.startswith("outdoor_forecast_"):
                cls, owner = brick.Temperature_Parameter, entity("weather")
            elif p.feature in CALENDAR_FEATURES:
                # computed by the BAS from its clock and the AHU's HVAC schedule (CALENDAR_DEFINITIONS)
                cls = brick.Time_Parameter if p.unit == "h" else brick.Parameter
                owner = entity("ahu")
            elif base in _BRICK_FIXED:
                c, key = _BRICK_FIXED[base]
                cls, owner = brick[c], entity(key)
            else:
                cls, owner = brick.Point, entity("ahu")
        else:
            c, key = _BRICK_ACTIONS[str(p.action)]
            cls, owner = brick[c], entity(key)
        g.add((node, RDF.type, cls))
        g.add((node, RDFS.label, Literal(p.key)))
        g.add((node, RDFS.comment, Literal(p.description)))
        g.add((node, brick.isPointOf, owner))
        g.add((node, brick.hasUnit, unit_ns[QUDT_UNITS[p.unit]]))
    # the QUDT class of the units used (QUDT states it too; repeated so the file validates offline)
    for u in sorted({QUDT_UNITS[p.unit] for p in rule_points(book, ranges)}):
        g.add((unit_ns[u], RDF.type, qudt.Unit))
    return g


def to_brick_turtle(book: RuleBook, ranges: Mapping[str, tuple[float, float]] | None = None) -> str:
    """``points.ttl``: :func:`brick_graph` as Turtle."""
    return brick_graph(book, ranges).serialize(format="turtle")
