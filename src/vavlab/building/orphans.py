"""Remove what a model's removed HVAC leaves dangling: EMS objects and output requests.

:func:`vavlab.building.prepare.prepare_model` removes every HVAC, plant, control and sizing
object. Building models often carry EnergyManagementSystem (EMS) code and output requests
that refer to those objects or to their nodes, e.g. the ASHRAE 90.1-2019 prototypes'
``EnergyManagementSystem:Sensor, BOILERPLR, <boiler>, Boiler Part Load Ratio`` or a sensor on
``Air System Outdoor Air Mass Flow Rate`` of the removed air loop. EnergyPlus rejects such
a model with a Severe error ("Invalid Output:Variable or Output:Meter Name",
"Unique Key Name not found"), so preparation has to remove them too.

The rule is by reference, not by name patterns, so that it holds for any model:

1. A *dangling name* is a value that appears in a field of a removed object and in no field
   of the objects that remain (other than EMS objects and output requests, which are the
   referrers being judged). Node names of removed coils, names of removed air loops,
   boilers and fans are dangling; a zone or schedule name is not (the ``Zone`` or
   ``Schedule:*`` object remains).
2. EMS sensors, actuators and internal variables whose key (the object they read or
   actuate) is a dangling name are removed, and so are ``Output:Variable`` requests keyed on
   a dangling name.
3. EMS programs and subroutines whose lines use a removed EMS name, or ``RUN`` a removed
   subroutine, are removed; calling managers drop the removed programs (and go when none
   is left); EMS output variables and trend variables on removed names or programs go.
   Step 3 repeats until nothing more is removed.

Everything else is kept (lighting and shading EMS code, for example). What was removed is
returned with the reason, and :func:`prepare_model` writes it beside the prepared model.

Reference: EnergyPlus Input Output Reference, "Group -- Energy Management System (EMS)"
(fields of ``EnergyManagementSystem:Sensor``, ``:Actuator``, ``:InternalVariable``,
``:Program``, ``:Subroutine``, ``:ProgramCallingManager``, ``:OutputVariable``,
``:MeteredOutputVariable``, ``:TrendVariable``), and the EMS Application Guide for the
Erl language (identifiers, ``RUN``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import partial

from vavlab.building.idf import Idf, IdfObject

_EMS = "energymanagementsystem:"

#: Referrer classes: judged here, so their own fields never make a name "kept".
_REFERRER_PREFIXES = (_EMS, "output:", "outputcontrol:", "meter:")

#: Keys that never name an HVAC object.
_NEUTRAL_KEYS = frozenset({"", "*", "environment", "whole building", "facility"})

#: EMS classes keyed on another object, and the index of that key field.
_KEYED = {
    _EMS + "sensor": 1,
    _EMS + "actuator": 1,
    _EMS + "internalvariable": 1,
}

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RUN = re.compile(r"^\s*RUN\s+([A-Za-z_][A-Za-z0-9_]*)", re.IGNORECASE)


@dataclass(frozen=True)
class RemovedReference:
    """One object removed because it referred to removed HVAC."""

    cls: str
    name: str
    reason: str


def _values(objects: Iterable[IdfObject]) -> set[str]:
    return {f.strip().lower() for o in objects for f in o.fields if f.strip()}


def dangling_names(removed: Sequence[IdfObject], kept: Sequence[IdfObject]) -> set[str]:
    """Lower-case values found in removed objects and in no remaining non-referrer object."""
    in_removed = _values(removed)
    in_kept = _values(o for o in kept if not o.key.startswith(_REFERRER_PREFIXES))
    return {v for v in in_removed - in_kept if v not in _NEUTRAL_KEYS}


def _program_lines(obj: IdfObject) -> list[str]:
    return obj.fields[1:]


def _identifiers(lines: Iterable[str]) -> set[str]:
    return {m.group(0).lower() for line in lines for m in _IDENT.finditer(line)}


def _uses_removed(o: IdfObject, *, names: frozenset[str]) -> bool:
    """An EMS program or subroutine that uses one of ``names`` (or RUNs it)."""
    if o.key not in (_EMS + "program", _EMS + "subroutine"):
        return False
    lines = _program_lines(o)
    if _identifiers(lines) & names:
        return True
    return any((m := _RUN.match(line)) and m.group(1).lower() in names for line in lines)


def _output_on_removed(o: IdfObject, *, names: frozenset[str], programs: frozenset[str]) -> bool:
    """An EMS output or trend variable of a removed EMS variable or program."""
    if o.key in (_EMS + "outputvariable", _EMS + "meteredoutputvariable"):
        program = o.get(4 if o.key == _EMS + "outputvariable" else 3)
        return o.get(1).strip().lower() in names or program.strip().lower() in programs
    if o.key == _EMS + "trendvariable":
        return o.get(1).strip().lower() in names
    return False


def remove_orphans(idf: Idf, removed: Sequence[IdfObject]) -> list[RemovedReference]:
    """Remove EMS objects and output requests left dangling by ``removed`` (see module doc).

    Parameters
    ----------
    idf : Idf
        The model after the HVAC objects were removed; edited in place.
    removed : sequence of IdfObject
        The objects that were removed from it.

    Returns
    -------
    list of RemovedReference
        Each object removed here, in removal order, with the reason.
    """
    dangling = dangling_names(removed, idf.objects)
    out: list[RemovedReference] = []

    def drop(pred, reason_of) -> list[IdfObject]:
        gone = idf.remove_where(pred)
        out.extend(RemovedReference(o.cls, o.name, reason_of(o)) for o in gone)
        return gone

    # Step 2: objects keyed on a dangling name.
    def keyed_on_dangling(o: IdfObject) -> bool:
        idx = _KEYED.get(o.key)
        if idx is not None:
            return o.get(idx).strip().lower() in dangling
        return o.key == "output:variable" and o.get(0).strip().lower() in dangling

    gone = drop(
        keyed_on_dangling,
        lambda o: f"refers to removed HVAC object or node {o.get(0 if o.key == 'output:variable' else 1)!r}",
    )
    removed_names = {o.name.strip().lower() for o in gone if o.key.startswith(_EMS)}

    # Step 3: code and outputs that use removed EMS names, to a fixed point.
    while True:
        code = drop(
            partial(_uses_removed, names=frozenset(removed_names)), lambda o: "uses an EMS name that was removed"
        )
        removed_programs = {o.name.strip().lower() for o in code}
        removed_names |= removed_programs
        outs = drop(
            partial(_output_on_removed, names=frozenset(removed_names), programs=frozenset(removed_programs)),
            lambda o: "reports an EMS variable or program that was removed",
        )
        removed_names |= {o.name.strip().lower() for o in outs}

        changed = bool(code or outs)
        for manager in idf.by_class(_EMS + "programcallingmanager"):
            programs = manager.fields[2:]
            keep = [p for p in programs if p.strip().lower() not in removed_programs]
            if len(keep) != len(programs):
                manager.fields = manager.fields[:2] + keep
        empty = drop(
            lambda o: o.key == _EMS + "programcallingmanager" and not any(p.strip() for p in o.fields[2:]),
            lambda o: "all its programs were removed",
        )
        if not (changed or empty):
            break
    return out
