"""The rules as a CDL block graph (ASHRAE Standard 231P): CXF JSON-LD and Modelica source.

CDL (Control Description Language, ASHRAE 231P) describes a control sequence as a composite
block built only from the elementary blocks of ``Buildings.Controls.OBC.CDL``; CXF (Control
eXchange Format) is its JSON-LD exchange form, the one building automation tools import.
:func:`rules_blocks` turns each rule set of a :class:`~vavlab.extract.rules.RuleBook` into one
:class:`CompositeBlock` (one per action); :func:`to_cxf` and :func:`to_modelica` write the same
graph as CXF (``rules.cxf.jsonld``) and as Modelica source (``VavlabRules.mo``).

The graph of one action (``n`` rules, ``m`` distinct thresholds):

- a ``RealInput`` per feature the rule set reads and a ``BooleanInput`` ``<IDENT>_AVA`` per
  feature: ``true`` when the value is valid (CDL has no NaN; ``false`` plays the role of vavlab's
  missing input and leads to rule 0);
- per threshold a ``Reals.GreaterThreshold`` (hysteresis ``h = 0``); a ``<=`` condition is its
  ``Logical.Not``; every condition is ``Logical.And``-ed with the feature's availability;
- per rule a chain of ``Logical.And`` over its conditions (``Logical.Sources.Constant`` true for a
  rule without conditions);
- the first-match IF/ELSIF chain as two chains of ``Reals.Switch`` (value and rule number, from
  ``Reals.Sources.Constant``; the last ``u3`` is the default and rule 0);
- the result held by ``Discrete.ZeroOrderHold`` with the 30-min control step (``samplePeriod``
  = 1800 s), the rule number converted by ``Conversions.RealToInteger``.

Units follow the Buildings library: SI with display units (temperatures in ``K``, displayed in
``degC``; positions ``1``; flows ``m3/s``; the calendar features' hours in ``s``, displayed in
``h``, thresholds × 3600). Thresholds and setpoints in °C are the rule values
plus 273.15 K written as the shortest round-trip float64, so for any input given as a float32
°C value converted to kelvin in float64 the comparisons branch as vavlab's (float32 values
more than ~1e-13 K apart keep their order after the shift).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from vavlab.errors import ConfigError, InputError
from vavlab.extract.export import ST_OUTPUTS, ST_RULE_OUTPUTS
from vavlab.extract.features import split_unit
from vavlab.extract.rules import ACTION_LABELS, ACTION_UNITS, RuleBook, RuleSet

CDL = "Buildings.Controls.OBC.CDL"
S231 = "http://data.ashrae.org/S231#"
#: Namespace of the exported blocks' IRIs.
VAVLAB_NS = "urn:vavlab:rules#"
PACKAGE = "VavlabRules"
#: Modelica class name of each action's composite block.
BLOCK_NAMES = {"swt": "SupplyWaterTemperature", "damper": "EconomizerDamper", "valve": "CoolingValve"}
#: Block names of every action a rule book may have: the paper's three, the extended set's
#: zone cooling-setpoint offset and the ``"g36"`` set's offsets of Guideline 36's set points.
ACTION_BLOCK_NAMES = {
    **BLOCK_NAMES,
    "zone_offset": "ZoneCoolingSetpointOffset",
    "sat_offset": "SupplyAirTemperatureSetpointOffset",
    "chw_offset": "ChilledWaterSetpointOffset",
}
#: Output connector names (the Structured Text export's).
OUTPUTS = ST_OUTPUTS
RULE_OUTPUTS = ST_RULE_OUTPUTS
#: The control step [s] (paper §3.1: one supervisory decision every 30 min).
SAMPLE_PERIOD_S = 1800.0
AVAILABLE_SUFFIX = "_AVA"

#: Connectors of the CDL elementary blocks used here: type -> {connector: CXF connector class}
#: (``Buildings.Controls.OBC.CDL``, as in ``CXF-Core.jsonld``).
ELEMENTARY: dict[str, dict[str, str]] = {
    "Reals.GreaterThreshold": {"u": "RealInput", "y": "BooleanOutput"},
    "Logical.Not": {"u": "BooleanInput", "y": "BooleanOutput"},
    "Logical.And": {"u1": "BooleanInput", "u2": "BooleanInput", "y": "BooleanOutput"},
    "Logical.Sources.Constant": {"y": "BooleanOutput"},
    "Reals.Sources.Constant": {"y": "RealOutput"},
    "Reals.Switch": {"u1": "RealInput", "u2": "BooleanInput", "u3": "RealInput", "y": "RealOutput"},
    "Discrete.ZeroOrderHold": {"u": "RealInput", "y": "RealOutput"},
    "Conversions.RealToInteger": {"u": "RealInput", "y": "IntegerOutput"},
    "Reals.MultiplyByParameter": {"u": "RealInput", "y": "RealOutput"},
    "Reals.Min": {"u1": "RealInput", "u2": "RealInput", "y": "RealOutput"},
}

#: vavlab unit -> (SI unit, display unit or None, quantity, offset added to reach the SI unit).
SI_UNITS: dict[str, tuple[str, str | None, str, float]] = {
    "°C": ("K", "degC", "ThermodynamicTemperature", 273.15),
    # a temperature difference (the zone cooling-setpoint offset): Modelica's TemperatureDifference
    "K": ("K", None, "ThermodynamicTemperature", 0.0),
    "m3/s": ("m3/s", None, "VolumeFlowRate", 0.0),
    "-": ("1", None, "", 0.0),
    "h": ("s", "h", "Time", 0.0),
}
#: vavlab unit -> factor to its SI unit (applied before the offset): hours -> seconds. The product
#: of a float32 value and 3600 is exact in float64, so the blocks branch as the float32 rules.
SI_SCALE: dict[str, float] = {"h": 3600.0}
#: Modelica unit string -> QUDT unit (CXF's ``qudt:hasUnit``) and quantity kind.
_QUDT = {
    "K": "unit:K",
    "degC": "unit:DEG_C",
    "m3/s": "unit:M3-PER-SEC",
    "1": "unit:UNITLESS",
    "s": "unit:SEC",
    "h": "unit:HR",
}
#: Connector class prefix -> its 231P data type (``S231:isOfDataType``; the 231P SHACL shapes
#: require exactly one on every Real and Integer connector).
DATA_TYPES = {"Real": "S231:Real", "Boolean": "S231:Boolean", "Integer": "S231:Integer"}
#: The classes each data type used is declared with in the CXF document: those of the 231P
#: vocabulary, ``S231:DataType`` (the range of ``S231:isOfDataType``) and the class the 231P
#: connector shapes name (``S231:IntegerOutput`` asks for ``S231:IntegerDatatype``, a spelling
#: that the vocabulary's ``S231:Integer`` lacks), so that the document conforms to the shapes.
DATA_TYPE_CLASSES = {
    "S231:Real": ("S231:DataType", "S231:Datatype", "S231:RealDatatype"),
    "S231:Boolean": ("S231:BooleanDataType", "S231:DataType"),
    "S231:Integer": ("S231:DataType", "S231:IntegerDataType", "S231:IntegerDatatype"),
}
_QUANTITY = {
    "ThermodynamicTemperature": "q:ThermodynamicTemperature",
    "VolumeFlowRate": "q:VolumeFlowRate",
    "Time": "q:Time",
}


def si_unit(unit: str) -> tuple[str, str | None, str, float]:
    """(SI unit, display unit, quantity, offset) of a vavlab unit (``"°C"`` -> K, degC, +273.15)."""
    try:
        return SI_UNITS[unit]
    except KeyError:
        raise InputError(f"no SI unit known for '{unit}'. Fix: use one of {sorted(SI_UNITS)}") from None


def to_si(value: float, unit: str) -> float:
    """``value`` in vavlab ``unit`` expressed in the SI unit (°C -> K, h -> s)."""
    return float(value) * SI_SCALE.get(unit, 1.0) + si_unit(unit)[3]


@dataclass(frozen=True)
class Connector:
    """An input or output of a composite block (``kind``: RealInput, BooleanOutput, ...)."""

    name: str
    kind: str
    description: str = ""
    unit: str | None = None
    display_unit: str | None = None
    quantity: str | None = None


@dataclass(frozen=True)
class Parameter:
    """A Real parameter of a composite block (value in ``unit``)."""

    name: str
    value: float
    description: str = ""
    unit: str | None = None
    display_unit: str | None = None
    quantity: str | None = None


@dataclass(frozen=True)
class Block:
    """An instance of a CDL elementary block; ``parameters``: name -> literal or composite parameter name."""

    name: str
    type: str
    parameters: tuple[tuple[str, float | bool | str], ...] = ()
    description: str = ""

    @property
    def cdl_class(self) -> str:
        return f"{CDL}.{self.type}"


@dataclass(frozen=True)
class CompositeBlock:
    """A CDL composite block: connectors, parameters, elementary block instances and connections.

    ``connections`` are ``(source, destination)`` pairs of ``"connector"`` or ``"block.port"``
    names: an output (or composite input) to an input (or composite output).
    """

    name: str
    description: str
    inputs: tuple[Connector, ...]
    outputs: tuple[Connector, ...]
    parameters: tuple[Parameter, ...]
    blocks: tuple[Block, ...]
    connections: tuple[tuple[str, str], ...]


def _fmt_t(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}".strip() if unit not in ("-", "") else f"{value:.6g}"


def ruleset_block(book: RuleBook, rs: RuleSet, sample_period_s: float = SAMPLE_PERIOD_S) -> CompositeBlock:
    """The composite block of one rule set (module docstring)."""
    ids = book.identifiers
    action = rs.action
    used = [f for f in book.features if f in set(rs.features_used)]
    inputs: list[Connector] = []
    for f in used:
        unit = split_unit(f)[1]
        si, disp, qty, _ = si_unit(unit)
        inputs.append(Connector(ids[f], "RealInput", f"{f} (vavlab feature)", si, disp, qty or None))
        inputs.append(
            Connector(
                ids[f] + AVAILABLE_SUFFIX,
                "BooleanInput",
                f"true: {ids[f]} is valid; false gives rule 0 (missing input)",
            )
        )
    au = ACTION_UNITS[action]
    a_si, a_disp, a_qty, _ = si_unit(au)
    outputs = (
        Connector(OUTPUTS[action], "RealOutput", f"{ACTION_LABELS[action]} [{au}]", a_si, a_disp, a_qty or None),
        Connector(RULE_OUTPUTS[action], "IntegerOutput", "number of the rule that fired (0 = input missing)"),
    )
    params: list[Parameter] = [Parameter("samplePeriod", float(sample_period_s), "Control step", "s", None, "Time")]
    blocks: list[Block] = []
    conns: list[tuple[str, str]] = []

    # thresholds: one GreaterThreshold per (feature, threshold), numbered in order of first use
    gt: dict[tuple[str, float], str] = {}
    nots: dict[str, str] = {}
    cond_out: dict[tuple[str, str, float], str] = {}
    for r in rs.rules:
        for c in r.conditions:
            key = (c.feature, c.threshold)
            if key not in gt:
                k = len(gt) + 1
                pname = f"t{k}"
                unit = split_unit(c.feature)[1]
                si, disp, qty, _ = si_unit(unit)
                params.append(
                    Parameter(
                        pname,
                        to_si(c.threshold, unit),
                        f"Threshold on {ids[c.feature]} ({_fmt_t(c.threshold, unit)})",
                        si,
                        disp,
                        qty or None,
                    )
                )
                name = f"gre{k}"
                blocks.append(
                    Block(
                        name,
                        "Reals.GreaterThreshold",
                        (("t", pname), ("h", 0.0)),
                        f"{ids[c.feature]} > {_fmt_t(c.threshold, unit)}",
                    )
                )
                conns.append((ids[c.feature], f"{name}.u"))
                gt[key] = name
            ckey = (c.feature, c.op, c.threshold)
            if ckey in cond_out:
                continue
            src = f"{gt[key]}.y"
            if c.op == "<=":
                if gt[key] not in nots:
                    nname = "not" + gt[key][3:]
                    blocks.append(
                        Block(
                            nname,
                            "Logical.Not",
                            (),
                            f"{ids[c.feature]} <= {_fmt_t(c.threshold, split_unit(c.feature)[1])}",
                        )
                    )
                    conns.append((src, f"{nname}.u"))
                    nots[gt[key]] = nname
                src = f"{nots[gt[key]]}.y"
            cname = f"con{len(cond_out) + 1}"
            blocks.append(Block(cname, "Logical.And", (), f"condition {ids[c.feature]} {c.op} threshold, input valid"))
            conns += [(src, f"{cname}.u1"), (ids[c.feature] + AVAILABLE_SUFFIX, f"{cname}.u2")]
            cond_out[ckey] = f"{cname}.y"

    # rules: And chains of their conditions
    rule_out: list[str] = []
    for r in rs.rules:
        srcs = [cond_out[(c.feature, c.op, c.threshold)] for c in r.conditions]
        if not srcs:
            blocks.append(
                Block(f"rul{r.number}", "Logical.Sources.Constant", (("k", True),), f"rule {r.number} (no condition)")
            )
            rule_out.append(f"rul{r.number}.y")
            continue
        acc = srcs[0]
        for j, s in enumerate(srcs[1:], start=1):
            name = f"rul{r.number}_{j}"
            blocks.append(Block(name, "Logical.And", (), f"rule {r.number}, conditions 1..{j + 1}"))
            conns += [(acc, f"{name}.u1"), (s, f"{name}.u2")]
            acc = f"{name}.y"
        rule_out.append(acc)

    # first-match chains of switches, built from the default upwards
    val_tail, num_tail = "valDef.y", "num0.y"
    params.append(
        Parameter(
            "yDef",
            to_si(rs.default, au),
            f"Rule 0 (input missing): {_fmt_t(rs.default, au)}",
            a_si,
            a_disp,
            a_qty or None,
        )
    )
    blocks += [
        Block("valDef", "Reals.Sources.Constant", (("k", "yDef"),), "rule 0 value"),
        Block("num0", "Reals.Sources.Constant", (("k", 0.0),), "rule 0"),
    ]
    for r, fired in reversed(list(zip(rs.rules, rule_out))):
        n = r.number
        params.append(
            Parameter(f"y{n}", to_si(r.value, au), f"Rule {n}: {_fmt_t(r.value, au)}", a_si, a_disp, a_qty or None)
        )
        blocks += [
            Block(f"val{n}", "Reals.Sources.Constant", (("k", f"y{n}"),), f"rule {n} value"),
            Block(f"num{n}", "Reals.Sources.Constant", (("k", float(n)),), f"rule {n} number"),
            Block(f"swiVal{n}", "Reals.Switch", (), f"rule {n} fires: its value"),
            Block(f"swiNum{n}", "Reals.Switch", (), f"rule {n} fires: its number"),
        ]
        conns += [
            (f"val{n}.y", f"swiVal{n}.u1"),
            (fired, f"swiVal{n}.u2"),
            (val_tail, f"swiVal{n}.u3"),
            (f"num{n}.y", f"swiNum{n}.u1"),
            (fired, f"swiNum{n}.u2"),
            (num_tail, f"swiNum{n}.u3"),
        ]
        val_tail, num_tail = f"swiVal{n}.y", f"swiNum{n}.y"
    blocks += [
        Block("zohVal", "Discrete.ZeroOrderHold", (("samplePeriod", "samplePeriod"),), "held setpoint"),
        Block("zohNum", "Discrete.ZeroOrderHold", (("samplePeriod", "samplePeriod"),), "held rule number"),
        Block("reaToInt", "Conversions.RealToInteger", (), "rule number as Integer"),
    ]
    conns += [
        (val_tail, "zohVal.u"),
        ("zohVal.y", OUTPUTS[action]),
        (num_tail, "zohNum.u"),
        ("zohNum.y", "reaToInt.u"),
        ("reaToInt.y", RULE_OUTPUTS[action]),
    ]
    desc = (
        f"{ACTION_LABELS[action]}: {len(rs.rules)} IF-THEN rules extracted by vavlab; call every "
        f"{sample_period_s:g} s of HVAC operating time"
    )
    return CompositeBlock(
        ACTION_BLOCK_NAMES[action], desc, tuple(inputs), outputs, tuple(params), tuple(blocks), tuple(conns)
    )


def rules_blocks(book: RuleBook, sample_period_s: float = SAMPLE_PERIOD_S) -> dict[str, CompositeBlock]:
    """One composite block per action of ``book``."""
    if not sample_period_s > 0:
        raise ConfigError(f"sample_period_s must be > 0, got {sample_period_s}")
    for f in book.features:
        si_unit(split_unit(f)[1])
    return {a: ruleset_block(book, rs, sample_period_s) for a, rs in book.rulesets.items()}


# ---------------------------------------------------------------------------------------------
# CXF (JSON-LD)
# ---------------------------------------------------------------------------------------------


def _num(value: float | bool) -> float | int | bool:
    if isinstance(value, bool):
        return value
    v = float(value)
    return int(v) if v.is_integer() and abs(v) < 2**53 else v


def _unit_props(unit: str | None, display: str | None, quantity: str | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if unit:
        out["qudt:hasUnit"] = {"@id": _QUDT[unit]}
    if display:
        out["S231:hasDisplayUnit"] = {"@id": _QUDT[display]}
    if quantity:
        out["qudt:hasQuantityKind"] = {"@id": _QUANTITY[quantity]}
    return out


def _data_type(kind: str) -> str:
    """231P data type of a connector class (``RealInput`` -> ``S231:Real``)."""
    for prefix, data_type in DATA_TYPES.items():
        if kind in (prefix + "Input", prefix + "Output"):
            return data_type
    raise InputError(
        f"no 231P data type known for connector class '{kind}'. Fix: use one of "
        f"{sorted(p + s for p in DATA_TYPES for s in ('Input', 'Output'))}"
    )


def _one_or_list(items: list[dict[str, str]]) -> dict[str, str] | list[dict[str, str]]:
    return items[0] if len(items) == 1 else items


def _refs(key: str, ids: list[str]) -> dict[str, Any]:
    """``{key: one id or a list}``; nothing for no ids (a JSON-LD list of none is left out)."""
    return {key: _one_or_list([{"@id": i} for i in ids])} if ids else {}


def cxf_nodes(block: CompositeBlock, prefix: str) -> list[dict[str, Any]]:
    """JSON-LD nodes of one composite block (the shape modelica-json writes), ids ``<prefix>.<name>...``."""
    base = f"vl:{prefix}.{block.name}"
    nodes: list[dict[str, Any]] = []
    targets: dict[str, list[str]] = {}
    for src, dst in block.connections:
        targets.setdefault(src, []).append(dst)

    def links(src: str) -> dict[str, Any]:
        dsts = sorted(targets.get(src, []))
        return {"S231:isConnectedTo": _one_or_list([{"@id": f"{base}.{d}"} for d in dsts])} if dsts else {}

    nodes.append(
        {
            "@id": base,
            "@type": "S231:Block",
            "S231:label": block.name,
            "S231:description": block.description,
            "S231:containsBlock": [{"@id": f"{base}.{b.name}"} for b in block.blocks],
            **_refs("S231:hasInput", [f"{base}.{c.name}" for c in block.inputs]),
            **_refs("S231:hasOutput", [f"{base}.{c.name}" for c in block.outputs]),
            **_refs("S231:hasParameter", [f"{base}.{p.name}" for p in block.parameters]),
        }
    )
    for c in block.inputs + block.outputs:
        nodes.append(
            {
                "@id": f"{base}.{c.name}",
                "@type": f"S231:{c.kind}",
                "S231:accessSpecifier": "public",
                "S231:description": c.description,
                "S231:isOfDataType": {"@id": _data_type(c.kind)},
                "S231:label": c.name,
                **_unit_props(c.unit, c.display_unit, c.quantity),
                **links(c.name),
            }
        )
    for p in block.parameters:
        nodes.append(
            {
                "@id": f"{base}.{p.name}",
                "@type": "S231:Parameter",
                "S231:accessSpecifier": "public",
                "S231:description": p.description,
                "S231:isOfDataType": {"@id": "S231:Real"},
                "S231:label": p.name,
                "S231:value": _num(p.value),
                **_unit_props(p.unit, p.display_unit, p.quantity),
            }
        )
    for b in block.blocks:
        ports = ELEMENTARY[b.type]
        inst = [name for name, _ in b.parameters] + list(ports)
        nodes.append(
            {
                "@id": f"{base}.{b.name}",
                "@type": f"S231:{b.cdl_class}",
                "S231:accessSpecifier": "public",
                "S231:description": b.description,
                "S231:label": b.name,
                "S231:hasInstance": [{"@id": f"{base}.{b.name}.{i}"} for i in inst],
            }
        )
        for name, value in b.parameters:
            nodes.append(
                {
                    "@id": f"{base}.{b.name}.{name}",
                    "S231:isFinal": True,
                    "S231:value": value if isinstance(value, str) else _num(value),
                }
            )
        for port, kind in ports.items():
            if kind.endswith("Output") and targets.get(f"{b.name}.{port}"):
                nodes.append({"@id": f"{base}.{b.name}.{port}", **links(f"{b.name}.{port}")})
    return nodes


def to_cxf(
    blocks: Mapping[str, CompositeBlock], package: str = PACKAGE, metadata: Mapping[str, Any] | None = None
) -> str:
    """CXF JSON-LD text of the composite blocks (``rules.cxf.jsonld``).

    Elementary block instances are typed with the IRIs of ``CXF-Core.jsonld``
    (``S231:Buildings.Controls.OBC.CDL.Reals.GreaterThreshold``...). Every connector and
    parameter has its ``S231:isOfDataType``; the data types used are declared at the end
    (:data:`DATA_TYPE_CLASSES`), so the document conforms to the 231P SHACL shapes.
    """
    graph: list[dict[str, Any]] = []
    for block in blocks.values():
        graph += cxf_nodes(block, package)
    used = {n["S231:isOfDataType"]["@id"] for n in graph if "S231:isOfDataType" in n}
    graph += [{"@id": t, "@type": list(DATA_TYPE_CLASSES[t])} for t in sorted(used)]
    doc: dict[str, Any] = {
        "@context": {
            "S231": S231,
            "vl": VAVLAB_NS,
            "qudt": "http://qudt.org/schema/qudt/",
            "q": "http://qudt.org/vocab/quantitykind#",
            "unit": "http://qudt.org/vocab/unit#",
        },
        "@graph": graph,
    }
    if metadata:
        doc["vl:metadata"] = json.dumps(dict(metadata), sort_keys=True, default=str)
    return json.dumps(doc, indent=1, ensure_ascii=False) + "\n"


# ---------------------------------------------------------------------------------------------
# Modelica (CDL source)
# ---------------------------------------------------------------------------------------------


def mo_real(value: float) -> str:
    """A Modelica Real literal: shortest round-trip float64 (``286.195``, ``1800.0``)."""
    return repr(float(value))


def _mo_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _mo_units(unit: str | None, display: str | None, quantity: str | None) -> list[str]:
    mods = []
    if quantity:
        mods.append(f'final quantity="{quantity}"')
    if unit:
        mods.append(f'final unit="{unit}"')
    if display:
        mods.append(f'displayUnit="{display}"')
    return mods


def _mo_value(value: float | bool | str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    return mo_real(value)


def block_modelica(block: CompositeBlock, indent: str = "  ") -> list[str]:
    """Modelica source lines of one composite block."""
    i1, i2 = indent, indent * 2
    out = [f"{i1}block {block.name}", f"{i2}{_mo_string(block.description)}"]
    for p in block.parameters:
        mods = _mo_units(p.unit, p.display_unit, p.quantity)
        m = f"({', '.join(mods)})" if mods else ""
        out.append(f"{i2}parameter Real {p.name}{m} = {mo_real(p.value)} {_mo_string(p.description)};")
    for c in block.inputs + block.outputs:
        mods = _mo_units(c.unit, c.display_unit, c.quantity)
        m = f"({', '.join(mods)})" if mods else ""
        out.append(f"{i2}{CDL}.Interfaces.{c.kind} {c.name}{m} {_mo_string(c.description)};")
    for b in block.blocks:
        m = f"({', '.join(f'final {k}={_mo_value(v)}' for k, v in b.parameters)})" if b.parameters else ""
        out.append(f"{i2}{b.cdl_class} {b.name}{m} {_mo_string(b.description)};")
    out.append(f"{i1}equation")
    out += [f"{i2}connect({s}, {d});" for s, d in block.connections]
    out.append(f"{i1}end {block.name};")
    return out


def to_modelica(blocks: Mapping[str, CompositeBlock], package: str = PACKAGE) -> str:
    """``VavlabRules.mo``: a Modelica package with one CDL composite block per action."""
    out = [f"package {package} {_mo_string('Supervisory AHU rules extracted by vavlab (generated; do not edit)')}"]
    for block in blocks.values():
        out += block_modelica(block)
        out.append("")
    out.append(f"end {package};")
    return "\n".join(out) + "\n"
