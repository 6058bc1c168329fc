"""Handles of a running EnergyPlus model: the zones to couple, their actuators and variables.

Resolved once, when the API data is ready (:meth:`vavlab.energyplus.episode.Episode._resolve`);
every lookup that fails raises an :class:`~vavlab.energyplus.errors.UnknownNameError` listing
the closest names the model has.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any

from vavlab.energyplus.errors import UnknownActuatorError, UnknownVariableError, UnknownZoneError
from vavlab.energyplus.types import ZoneGeometry

#: EMS component type of ``ZoneHVAC:IdealLoadsAirSystem`` actuators.
IDEAL_LOADS_COMPONENT = "Ideal Loads Air System"
#: Its control types, in the order of one zone's actuator triple: [kg/s], [°C], [kg/kg].
IDEAL_LOADS_CONTROLS = ("Air Mass Flow Rate", "Air Temperature", "Air Humidity Ratio")

#: Outdoor conditions read at every zone step: [°C], [kg/kg], [Pa].
OUTDOOR_VARIABLES = (
    ("Site Outdoor Air Drybulb Temperature", "Environment"),
    ("Site Outdoor Air Humidity Ratio", "Environment"),
    ("Site Outdoor Air Barometric Pressure", "Environment"),
)
#: Zone conditions read at every zone step: [°C], [kg/kg].
ZONE_VARIABLES = ("Zone Mean Air Temperature", "Zone Air Humidity Ratio")


def _ideal_loads(zone: str, ideal_loads: Mapping[str, str], naming: Callable[[str], str]) -> str:
    """Name of the zone's ideal loads object: the explicit mapping (upper-case keys), else ``naming``."""
    return ideal_loads.get(zone.upper(), naming(zone))


def select_zones(
    st: Any,
    data: Sequence[Any],
    ideal_loads: Mapping[str, str],
    naming: Callable[[str], str],
    requested: Sequence[str] | None,
    idf: str | PathLike[str],
) -> tuple[str, ...]:
    """The zones to couple, spelled as the model spells them.

    ``requested`` None: every zone with ideal-loads actuators (or mapped in ``ideal_loads``).

    Raises
    ------
    UnknownZoneError, UnknownActuatorError
    """
    model_zones = st.object_names("Zone")
    by_upper = {z.upper(): z for z in model_zones}
    il_keys = {e.key.upper() for e in data if e.what == "Actuator" and e.name == IDEAL_LOADS_COMPONENT}
    for z in ideal_loads:
        if z not in by_upper:
            raise UnknownZoneError(z, model_zones, hint="(a key of ideal_loads)")
    if requested is not None:
        zones = []
        for z in requested:
            if z.upper() not in by_upper:
                raise UnknownZoneError(z, model_zones, hint=f"model: {idf}")
            zones.append(by_upper[z.upper()])
        return tuple(zones)
    # zones mapped explicitly are always included (and their actuators checked)
    found = tuple(
        z for z in model_zones if z.upper() in ideal_loads or _ideal_loads(z, ideal_loads, naming).upper() in il_keys
    )
    if not found:
        raise UnknownActuatorError(
            f"{IDEAL_LOADS_COMPONENT} for any of the zones {tuple(model_zones)}",
            sorted(il_keys),
            hint="each conditioned zone needs a ZoneHVAC:IdealLoadsAirSystem named "
            "'<zone> Ideal Loads' (cosim.ideal_loads_name) (vavlab.building prepares models this way), "
            "or pass ideal_loads={zone: name} or zones=[...]",
        )
    return found


def actuator_handles(
    st: Any, data: Sequence[Any], zones: Sequence[str], ideal_loads: Mapping[str, str], naming: Callable[[str], str]
) -> list[int]:
    """The ideal-loads actuator handles, one triple (:data:`IDEAL_LOADS_CONTROLS`) per zone in order."""
    handles = []
    for z in zones:
        name = _ideal_loads(z, ideal_loads, naming)
        for ctrl in IDEAL_LOADS_CONTROLS:
            h = st.actuator_handle(IDEAL_LOADS_COMPONENT, ctrl, name)
            if h < 0:
                raise UnknownActuatorError(
                    f"{IDEAL_LOADS_COMPONENT} / {ctrl} / {name}",
                    [
                        f"{e.name} / {e.type} / {e.key}"
                        for e in data
                        if e.what == "Actuator" and e.name == IDEAL_LOADS_COMPONENT
                    ],
                    hint=f"zone {z!r} needs a ZoneHVAC:IdealLoadsAirSystem named {name!r}, "
                    "or pass ideal_loads={zone: name}",
                )
            handles.append(h)
    return handles


def variable_handle(st: Any, out_vars: Sequence[tuple[str, str]], name: str, key: str) -> int:
    """Handle of output variable ``name`` for ``key``; ``out_vars`` are the (name, key) pairs the model lists."""
    h = st.variable_handle(name, key)
    if h >= 0:
        return h
    names = {n for n, _ in out_vars}
    if name.upper() in {n.upper() for n in names}:
        raise UnknownVariableError(f"{name} [{key}]", [f"{n} [{k}]" for n, k in out_vars if n.upper() == name.upper()])
    raise UnknownVariableError(
        name,
        names,
        hint="EnergyPlus only lists variables the model reports or that were "
        "requested; Output:VariableDictionary writes them all to eplusout.rdd",
    )


def zone_geometry(st: Any, zones: Sequence[str]) -> tuple[ZoneGeometry, ...]:
    """Floor area [m²] and air volume [m³] of each zone (EnergyPlus internal variables)."""
    geometry = []
    for z in zones:
        vals = []
        for name in ("Zone Floor Area", "Zone Air Volume"):
            h = st.internal_variable_handle(name, z)
            if h < 0:
                raise UnknownVariableError(f"{name} [{z}]", [])
            vals.append(st.internal_variable_value(h))
        geometry.append(ZoneGeometry(z, vals[0], vals[1]))
    return tuple(geometry)
