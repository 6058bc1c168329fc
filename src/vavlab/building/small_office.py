"""The DOE small office (system.md §2), generated from its published facts.

The model follows the DOE Commercial Reference Building "Small Office, new construction
90.1-2004" (Deru et al. 2011, NREL/TP-5500-46861) for Chicago: one storey, 27.69 m ×
18.46 m (aspect ratio 1.5), ceiling 3.05 m, four perimeter zones 5 m deep around a core
zone, an unconditioned hip-roof attic with 0.6 m eaves, punched windows with a glass door
on the south facade, mass walls, an insulated attic floor, an uninsulated roof deck and a
slab on grade. Every conditioned zone gets one ideal-loads air system and no thermostat
(see :mod:`vavlab.building.prepare`).

Materials are the ASHRAE Handbook of Fundamentals layers the DOE models use; insulation
thicknesses are computed so that the layer resistances (no air films) give the U-values
of :class:`SmallOfficeParameters`.

Infiltration follows DOE practice (0.4 cfm/ft² of exterior wall at 75 Pa, scaled to 4 Pa:
0.000302 m³/s·m² on the perimeter zones, 0.36 ACH in the core, 1 ACH in the vented
attic), reduced to 25 % while the air handler runs because the building is then
pressurised. The DOE file times that reduction with its packaged units (06–22 weekdays,
06–18 Saturdays); here it follows the study's HVAC schedule instead: 06:00–19:00 on
weekdays (:data:`HVAC_HOURS`), full infiltration otherwise.

Weekend and holiday days are unoccupied (the study's schedule): occupancy 0, lights and
plug loads at the DOE night/weekend base levels (0.05 and 0.30).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path

from vavlab.building.idf import Idf
from vavlab.building.prepare import (
    DEFAULT_RUN_PERIOD,
    DEFAULT_YEAR,
    DOE_ZONE_ORDER,
    add_ideal_loads,
    add_outputs,
    set_run_control,
)
from vavlab.energyplus.install import ENERGYPLUS_VERSION, default_weather_path
from vavlab.errors import ConfigError, InputError, InputFileError, InputTypeError
from vavlab.io.results import write_text_atomic

#: Footprint length (east-west, along x) and width (north-south, along y) [m].
LENGTH, WIDTH = 27.69, 18.46
#: Floor-to-ceiling height [m] and perimeter zone depth [m].
CEILING_HEIGHT, PERIMETER_DEPTH = 3.05, 5.0
#: Attic eaves overhang [m] and ridge height above the eaves [m] (hip roof, ≈18.4° pitch).
EAVES_OVERHANG, RIDGE_RISE = 0.6, 3.28
#: DOE window: 1.83 m × 1.524 m, sill 0.90 m; one per 4.615 m bay of facade.
WINDOW_WIDTH, WINDOW_HEIGHT, WINDOW_SILL, BAY_WIDTH = 1.83, 1.524, 0.90, 4.615
#: Glass entrance door in the middle of the south facade, 1.83 m × 2.134 m.
DOOR_WIDTH, DOOR_HEIGHT = 1.83, 2.134
#: Internal mass (furniture, 15 cm wood) area per floor area, DOE practice.
INTERNAL_MASS_PER_FLOOR = 2.0
#: Study HVAC hours on weekdays [h] (system.md §2).
HVAC_HOURS = (6, 19)

#: Monthly ground temperatures under the slab, DOE Chicago model [°C].
CHICAGO_GROUND_TEMPERATURES = (
    19.527,
    19.502,
    19.536,
    19.598,
    20.002,
    21.640,
    22.225,
    22.375,
    21.449,
    20.121,
    19.802,
    19.633,
)

#: Weekday occupancy fractions, (until hour, value) (system.md §2).
OCCUPANCY_WEEKDAY = ((6, 0.0), (7, 0.1), (8, 0.2), (12, 0.95), (13, 0.5), (17, 0.95), (18, 0.3), (20, 0.1), (24, 0.05))
#: Weekday lighting fractions (DOE small office).
LIGHTS_WEEKDAY = ((5, 0.05), (7, 0.1), (8, 0.3), (17, 0.9), (18, 0.5), (20, 0.3), (22, 0.2), (23, 0.1), (24, 0.05))
#: Weekday plug-load fractions (DOE small office).
PLUGS_WEEKDAY = ((8, 0.40), (12, 0.90), (13, 0.80), (17, 0.90), (18, 0.50), (24, 0.40))
#: Weekend/holiday base fractions of lights and plug loads (DOE unoccupied level).
LIGHTS_OFF, PLUGS_OFF = 0.05, 0.30

#: Materials: thickness [m], conductivity [W/m·K], density [kg/m³], specific heat
#: [J/kg·K], roughness, thermal/solar/visible absorptance (ASHRAE HOF, DOE reference).
_MATERIALS = {
    "Stucco 25mm": (0.0253, 0.6918, 1858.0, 837.0, "Smooth", 0.9, 0.92, 0.92),
    "Heavyweight Concrete 203mm": (0.2032, 1.311, 2240.0, 836.8, "Rough", 0.9, 0.7, 0.7),
    "Gypsum 13mm": (0.0127, 0.16, 784.9, 830.0, "Smooth", 0.9, 0.92, 0.92),
    "Roof Membrane 10mm": (0.0095, 0.16, 1121.29, 1460.0, "VeryRough", 0.9, 0.7, 0.7),
    "Metal Deck 1.5mm": (0.0015, 45.006, 7680.0, 418.4, "MediumSmooth", 0.9, 0.7, 0.3),
    "Heavyweight Concrete 102mm": (0.1016, 1.311, 2240.0, 836.8, "Rough", 0.9, 0.7, 0.7),
    "Wood 150mm": (0.15, 0.12, 540.0, 1210.0, "MediumSmooth", 0.9, 0.7, 0.7),
}
#: Board insulation (k, rho, cp) for the wall and attic floor [W/m·K, kg/m³, J/kg·K].
_INSULATION = (0.049, 265.0, 836.8)
#: Carpet and pad on the slab, no-mass resistance [m²K/W].
CARPET_RESISTANCE = 0.2165

WALL_LAYERS = ("Stucco 25mm", "Heavyweight Concrete 203mm", "Wall Insulation", "Gypsum 13mm")
ATTIC_FLOOR_LAYERS = ("Gypsum 13mm", "Attic Floor Insulation", "Gypsum 13mm")

#: Allowed ranges of the parameters: (low, high, unit); high excluded for north_axis.
_RANGES = {
    "wall_u": (0.1, 3.0, "W/m²K"),
    "roof_u": (0.05, 5.0, "W/m²K"),
    "window_u": (0.5, 5.8, "W/m²K"),
    "window_shgc": (0.1, 0.9, "-"),
    "window_to_wall_ratio": (0.05, 0.40, "-"),
    "north_axis": (0.0, 360.0, "deg"),
    "floor_area_per_person": (2.0, 100.0, "m²/person"),
    "activity_level": (70.0, 400.0, "W/person"),
    "lighting_power_density": (0.0, 50.0, "W/m²"),
    "plug_power_density": (0.0, 100.0, "W/m²"),
    "cooling_setpoint": (18.0, 30.0, "°C"),
    "infiltration_rate": (0.0, 0.005, "m³/s per m² of exterior wall"),
    "core_infiltration_ach": (0.0, 5.0, "1/h"),
    "infiltration_hvac_on_fraction": (0.0, 1.0, "-"),
}


@dataclass(frozen=True)
class SmallOfficeParameters:
    """User parameters of the generated small office (defaults: system.md §2, DOE).

    Attributes
    ----------
    wall_u : float
        Exterior wall U-value without air films [W/m²K].
    roof_u : float
        U-value of the roof insulation without films [W/m²K]; as in the DOE attic roof it
        lies in the attic floor (the ceiling of the occupied zones).
    window_u : float
        Window assembly U-factor [W/m²K] (simple glazing system).
    window_shgc : float
        Window solar heat gain coefficient [-].
    window_to_wall_ratio : float
        Glazed area (windows and the glass door) over gross exterior wall area [-].
    north_axis : float
        Building rotation, degrees clockwise from true north [deg], in [0, 360).
    floor_area_per_person : float
        Floor area per occupant at full occupancy [m²/person].
    activity_level : float
        Metabolic heat per occupant [W/person].
    lighting_power_density, plug_power_density : float
        Installed lighting and plug-load power per floor area [W/m²].
    cooling_setpoint : float
        Zone cooling setpoint used by the controllers [°C] (metadata; the model has no
        thermostat).
    infiltration_rate : float
        Perimeter infiltration at full rate [m³/s per m² of exterior wall].
    core_infiltration_ach : float
        Core-zone infiltration at full rate [1/h].
    infiltration_hvac_on_fraction : float
        Fraction of the infiltration rate while the HVAC runs (06–19 weekdays) [-].
    ground_temperatures : tuple of 12 float
        Monthly ground temperatures under the slab [°C].
    """

    wall_u: float = 0.78
    roof_u: float = 0.20
    window_u: float = 3.24
    window_shgc: float = 0.39
    window_to_wall_ratio: float = 0.212
    north_axis: float = 0.0
    floor_area_per_person: float = 18.58
    activity_level: float = 120.0
    lighting_power_density: float = 10.76
    plug_power_density: float = 10.76
    cooling_setpoint: float = 24.0
    infiltration_rate: float = 0.000302
    core_infiltration_ach: float = 0.36
    infiltration_hvac_on_fraction: float = 0.25
    ground_temperatures: tuple[float, ...] = CHICAGO_GROUND_TEMPERATURES

    def __post_init__(self) -> None:
        for name, (low, high, unit) in _RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"SmallOfficeParameters.{name} must be a number [{unit}], got {value!r}")
            upper_ok = value < high if name == "north_axis" else value <= high
            if not (math.isfinite(value) and value >= low and upper_ok):
                close = ")" if name == "north_axis" else "]"
                raise ConfigError(
                    f"SmallOfficeParameters.{name} = {value!r} is outside the allowed range "
                    f"[{low}, {high}{close} {unit}"
                )
        temps = self.ground_temperatures
        if len(temps) != 12 or any(
            isinstance(t, bool) or not isinstance(t, (int, float)) or not -30.0 <= t <= 40.0 for t in temps
        ):
            raise ConfigError(
                f"SmallOfficeParameters.ground_temperatures = {temps!r} must be 12 monthly values in [-30, 40] °C"
            )


# --- geometry -----------------------------------------------------------------------------

Point2 = tuple[float, float]


def zone_footprints() -> dict[str, list[Point2]]:
    """Plan polygons of the five zones, counter-clockwise seen from above [m]."""
    L, W, d = LENGTH, WIDTH, PERIMETER_DEPTH
    return {
        "Perimeter_ZN_1": [(0.0, 0.0), (L, 0.0), (L - d, d), (d, d)],
        "Perimeter_ZN_2": [(L, 0.0), (L, W), (L - d, W - d), (L - d, d)],
        "Perimeter_ZN_3": [(L, W), (0.0, W), (d, W - d), (L - d, W - d)],
        "Perimeter_ZN_4": [(0.0, W), (0.0, 0.0), (d, d), (d, W - d)],
        "Core_ZN": [(d, d), (L - d, d), (L - d, W - d), (d, W - d)],
    }


def _compass(dx: float, dy: float) -> str:
    """Compass name of the outward normal of a wall running along (dx, dy) in plan."""
    angle = math.degrees(math.atan2(dy, -dx)) % 360.0  # normal (dy, -dx), from +x
    names = ("east", "northeast", "north", "northwest", "west", "southwest", "south", "southeast")
    return names[int(((angle + 22.5) % 360.0) // 45.0)]


def _vertices(points: Sequence[Point3]) -> list[float]:
    return [round(c, 4) for p in points for c in p]


Point3 = tuple[float, float, float]


def _surface(
    idf: Idf,
    name: str,
    kind: str,
    construction: str,
    zone: str,
    boundary: str,
    boundary_obj: str,
    points: Sequence[Point3],
) -> None:
    outdoors = boundary == "Outdoors"
    sun = "SunExposed" if outdoors and kind in ("Wall", "Roof") else "NoSun"
    wind = "WindExposed" if outdoors else "NoWind"
    idf.add(
        "BuildingSurface:Detailed",
        name,
        kind,
        construction,
        zone,
        "",
        boundary,
        boundary_obj,
        sun,
        wind,
        "AutoCalculate",
        len(points),
        *_vertices(points),
    )


def _window(
    idf: Idf, name: str, kind: str, wall: str, p: Point2, q: Point2, s0: float, s1: float, z0: float, z1: float
) -> None:
    """A rectangle on the wall p->q from s0 to s1 along it and z0 to z1 in height."""
    length = math.dist(p, q)
    ux, uy = (q[0] - p[0]) / length, (q[1] - p[1]) / length

    def at(s: float, z: float) -> Point3:
        return (p[0] + s * ux, p[1] + s * uy, z)

    pts = [at(s0, z1), at(s0, z0), at(s1, z0), at(s1, z1)]
    idf.add("FenestrationSurface:Detailed", name, kind, "Window", wall, "", "AutoCalculate", "", 1, 4, *_vertices(pts))


def window_scale(window_to_wall_ratio: float) -> float:
    """Linear scale of the DOE window that gives the requested ratio (door area fixed)."""
    gross = 2.0 * (LENGTH + WIDTH) * CEILING_HEIGHT
    n_windows = 2 * round(LENGTH / BAY_WIDTH) + 2 * round(WIDTH / BAY_WIDTH)
    window_area = window_to_wall_ratio * gross - DOOR_WIDTH * DOOR_HEIGHT
    return math.sqrt(window_area / (n_windows * WINDOW_WIDTH * WINDOW_HEIGHT))


def _add_geometry(idf: Idf, params: SmallOfficeParameters) -> None:
    H, o = CEILING_HEIGHT, EAVES_OVERHANG
    plans = zone_footprints()
    edge_owner = {(a, b): zone for zone, pts in plans.items() for a, b in zip(pts, pts[1:] + pts[:1])}
    scale = window_scale(params.window_to_wall_ratio)
    w, h = WINDOW_WIDTH * scale, WINDOW_HEIGHT * scale
    z_mid = WINDOW_SILL + WINDOW_HEIGHT / 2.0
    for zone in DOE_ZONE_ORDER:
        idf.add("Zone", zone, 0, 0, 0, 0, 1, 1, "", "", "autocalculate", "", "", "Yes")
    idf.add("Zone", "Attic", 0, 0, 0, 0, 1, 1, "", "", "autocalculate", "", "", "No")
    for zone in DOE_ZONE_ORDER:
        pts = plans[zone]
        ring = list(zip(pts, pts[1:] + pts[:1]))
        _surface(
            idf, f"{zone}_floor", "Floor", "Slab on Grade", zone, "Ground", "", [(x, y, 0.0) for x, y in reversed(pts)]
        )
        _surface(
            idf,
            f"{zone}_ceiling",
            "Ceiling",
            "Attic Floor",
            zone,
            "Surface",
            f"Attic_floor_{zone}",
            [(x, y, H) for x, y in pts],
        )
        _surface(
            idf,
            f"Attic_floor_{zone}",
            "Floor",
            "Attic Floor",
            "Attic",
            "Surface",
            f"{zone}_ceiling",
            [(x, y, H) for x, y in reversed(pts)],
        )
        for p, q in ring:
            wall_pts = [(p[0], p[1], H), (p[0], p[1], 0.0), (q[0], q[1], 0.0), (q[0], q[1], H)]
            partner = edge_owner.get((q, p))
            if partner is not None:
                _surface(
                    idf,
                    f"{zone}_wall_{partner}",
                    "Wall",
                    "Interior Wall",
                    zone,
                    "Surface",
                    f"{partner}_wall_{zone}",
                    wall_pts,
                )
                continue
            wall = f"{zone}_wall_{_compass(q[0] - p[0], q[1] - p[1])}"
            _surface(idf, wall, "Wall", "Exterior Wall", zone, "Outdoors", "", wall_pts)
            length = math.dist(p, q)
            n = max(1, round(length / BAY_WIDTH))
            bay = length / n
            for i in range(n):
                c = (i + 0.5) * bay
                _window(
                    idf,
                    f"{wall}_window_{i + 1}",
                    "Window",
                    wall,
                    p,
                    q,
                    c - w / 2,
                    c + w / 2,
                    z_mid - h / 2,
                    z_mid + h / 2,
                )
            if zone == "Perimeter_ZN_1":
                c = length / 2.0
                _window(
                    idf,
                    f"{wall}_door",
                    "GlassDoor",
                    wall,
                    p,
                    q,
                    c - DOOR_WIDTH / 2,
                    c + DOOR_WIDTH / 2,
                    0.0,
                    DOOR_HEIGHT,
                )
    # Hip roof over eaves that overhang the walls by `o`; equal slopes on all four sides.
    L, W = LENGTH, WIDTH
    zr = H + RIDGE_RISE
    e = [(-o, -o), (L + o, -o), (L + o, W + o), (-o, W + o)]
    r_w, r_e = (W / 2, W / 2), (L - W / 2, W / 2)
    roofs = {
        "south": [(*e[0], H), (*e[1], H), (*r_e, zr), (*r_w, zr)],
        "east": [(*e[1], H), (*e[2], H), (*r_e, zr)],
        "north": [(*e[2], H), (*e[3], H), (*r_w, zr), (*r_e, zr)],
        "west": [(*e[3], H), (*e[0], H), (*r_w, zr)],
    }
    for side, pts3 in roofs.items():
        _surface(idf, f"Attic_roof_{side}", "Roof", "Attic Roof", "Attic", "Outdoors", "", pts3)
    corners = [(0.0, 0.0), (L, 0.0), (L, W), (0.0, W)]
    for i, side in enumerate(("south", "east", "north", "west")):
        a, b = corners[i], corners[(i + 1) % 4]
        ea, eb = e[i], e[(i + 1) % 4]
        ring = [ea, eb, b, a]  # counter-clockwise from above; a floor faces down
        _surface(
            idf,
            f"Attic_soffit_{side}",
            "Floor",
            "Attic Floor",
            "Attic",
            "Outdoors",
            "",
            [(x, y, H) for x, y in reversed(ring)],
        )


# --- constructions --------------------------------------------------------------------------


def insulation_thickness(u_value: float, other_layers: Sequence[str]) -> float:
    """Insulation thickness [m] giving ``u_value`` [W/m²K] with the other layers, no films."""
    r_other = sum(_MATERIALS[m][0] / _MATERIALS[m][1] for m in other_layers)
    r_insulation = 1.0 / u_value - r_other
    if r_insulation <= 0:
        raise ConfigError(
            f"U-value {u_value} W/m²K is above {1.0 / r_other:.3g}, the U of the construction "
            "without insulation (fix: choose a lower U-value)"
        )
    return r_insulation * _INSULATION[0]


def _add_constructions(idf: Idf, params: SmallOfficeParameters) -> None:
    for name, (t, k, rho, cp, rough, a_th, a_sol, a_vis) in _MATERIALS.items():
        idf.add("Material", name, rough, t, k, rho, cp, a_th, a_sol, a_vis)
    for name, u, layers in (
        ("Wall Insulation", params.wall_u, WALL_LAYERS),
        ("Attic Floor Insulation", params.roof_u, ATTIC_FLOOR_LAYERS),
    ):
        others = [m for m in layers if m in _MATERIALS]
        idf.add("Material", name, "MediumRough", round(insulation_thickness(u, others), 6), *_INSULATION, 0.9, 0.7, 0.7)
    idf.add("Material:NoMass", "Carpet Pad", "VeryRough", CARPET_RESISTANCE, 0.9, 0.7, 0.8)
    idf.add("WindowMaterial:SimpleGlazingSystem", "Simple Glazing", params.window_u, params.window_shgc, "")
    idf.add("Construction", "Exterior Wall", *WALL_LAYERS)
    idf.add("Construction", "Attic Floor", *ATTIC_FLOOR_LAYERS)
    idf.add("Construction", "Attic Roof", "Roof Membrane 10mm", "Metal Deck 1.5mm")
    idf.add("Construction", "Slab on Grade", "Heavyweight Concrete 102mm", "Carpet Pad")
    idf.add("Construction", "Interior Wall", "Gypsum 13mm", "Gypsum 13mm")
    idf.add("Construction", "Window", "Simple Glazing")
    idf.add("Construction", "Furnishings", "Wood 150mm")


# --- schedules and gains ----------------------------------------------------------------------


#: Summer design-day profiles (zone sizing only; no effect on weather-file runs), the DOE
#: prototypes' convention: occupancy 1.0 from 06:00 to 22:00, lights and plug loads at 1.0
#: all day (``BLDG_OCC_SCH``, ``BLDG_LIGHT_SCH``, ``BLDG_EQUIP_SCH`` of the DOE small office).
OCCUPANCY_DESIGN_DAY = ((6, 0.0), (22, 1.0), (24, 0.05))
FULL_DESIGN_DAY = ((24, 1.0),)


def _compact(
    idf: Idf,
    name: str,
    limits: str,
    weekday: Sequence[tuple[int, float]],
    other: Sequence[tuple[int, float]],
    design_day: Sequence[tuple[int, float]] | None = None,
) -> None:
    """A yearly compact schedule: weekdays, all other days, and the summer design day.

    ``design_day`` defaults to the weekday profile.
    """
    fields_: list[object] = [name, limits, "Through: 12/31", "For: SummerDesignDay"]
    for until, value in weekday if design_day is None else design_day:
        fields_ += [f"Until: {until:02d}:00", value]
    fields_ += ["For: Weekdays"]
    for until, value in weekday:
        fields_ += [f"Until: {until:02d}:00", value]
    fields_ += ["For: AllOtherDays"]
    for until, value in other:
        fields_ += [f"Until: {until:02d}:00", value]
    idf.add("Schedule:Compact", *fields_)


def _add_schedules(idf: Idf, params: SmallOfficeParameters) -> None:
    idf.add("ScheduleTypeLimits", "Fraction", 0.0, 1.0, "Continuous")
    idf.add("ScheduleTypeLimits", "Any Number")
    _compact(idf, "Always On", "Fraction", [(24, 1.0)], [(24, 1.0)])
    _compact(idf, "Occupancy", "Fraction", OCCUPANCY_WEEKDAY, [(24, 0.0)], OCCUPANCY_DESIGN_DAY)
    _compact(idf, "Lights", "Fraction", LIGHTS_WEEKDAY, [(24, LIGHTS_OFF)], FULL_DESIGN_DAY)
    _compact(idf, "Plug Loads", "Fraction", PLUGS_WEEKDAY, [(24, PLUGS_OFF)], FULL_DESIGN_DAY)
    _compact(idf, "Activity", "Any Number", [(24, params.activity_level)], [(24, params.activity_level)])
    start, stop = HVAC_HOURS
    f_on = params.infiltration_hvac_on_fraction
    _compact(idf, "Infiltration", "Fraction", [(start, 1.0), (stop, f_on), (24, 1.0)], [(24, 1.0)])


def _add_gains(idf: Idf, params: SmallOfficeParameters) -> None:
    plans = zone_footprints()
    for zone in DOE_ZONE_ORDER:
        idf.add(
            "People",
            f"{zone} People",
            zone,
            "Occupancy",
            "Area/Person",
            "",
            "",
            params.floor_area_per_person,
            0.3,
            "AutoCalculate",
            "Activity",
            "",
            "No",
            "EnclosureAveraged",
        )
        idf.add(
            "Lights",
            f"{zone} Lights",
            zone,
            "Lights",
            "Watts/Area",
            "",
            params.lighting_power_density,
            "",
            0.0,
            0.7,
            0.2,
            1.0,
            "General",
        )
        idf.add(
            "ElectricEquipment",
            f"{zone} Plug Loads",
            zone,
            "Plug Loads",
            "Watts/Area",
            "",
            params.plug_power_density,
            "",
            0.0,
            0.5,
            0.0,
            "MiscPlug",
        )
        area = _plan_area(plans[zone])
        idf.add(
            "InternalMass", f"{zone} Furnishings", "Furnishings", zone, "", round(INTERNAL_MASS_PER_FLOOR * area, 3)
        )
        if zone == "Core_ZN":
            idf.add(
                "ZoneInfiltration:DesignFlowRate",
                f"{zone} Infiltration",
                zone,
                "Infiltration",
                "AirChanges/Hour",
                "",
                "",
                "",
                params.core_infiltration_ach,
                1,
                0,
                0,
                0,
            )
        else:
            idf.add(
                "ZoneInfiltration:DesignFlowRate",
                f"{zone} Infiltration",
                zone,
                "Infiltration",
                "Flow/ExteriorArea",
                "",
                "",
                params.infiltration_rate,
                "",
                1,
                0,
                0,
                0,
            )
    idf.add(
        "ZoneInfiltration:DesignFlowRate",
        "Attic Ventilation",
        "Attic",
        "Always On",
        "AirChanges/Hour",
        "",
        "",
        "",
        1.0,
        1,
        0,
        0,
        0,
    )


def _plan_area(pts: Sequence[Point2]) -> float:
    return 0.5 * abs(sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1])))


# --- site and assembly ----------------------------------------------------------------------


def epw_location(epw: str | os.PathLike[str]) -> tuple[str, float, float, float, float]:
    """Name, latitude [deg], longitude [deg], time zone [h], elevation [m] of an EPW file."""
    path = Path(epw)
    try:
        first = path.read_text(encoding="latin-1").split("\n", 1)[0]
    except OSError as exc:
        raise InputFileError(
            f"weather file {path} cannot be read: {exc.strerror or exc} (fix: give the path of an .epw file)"
        ) from exc
    parts = [p.strip() for p in first.split(",")]
    if len(parts) < 10 or parts[0].upper() != "LOCATION":
        raise InputError(
            f"weather file {path} has no EPW LOCATION header line (fix: give an EnergyPlus .epw weather file)"
        )
    name = re.sub(r"[,;!]", " ", " ".join(p for p in parts[1:4] if p))
    lat, lon, tz, elev = (float(x) for x in parts[6:10])
    return name, lat, lon, tz, elev


def small_office_idf(
    params: SmallOfficeParameters = SmallOfficeParameters(),
    *,
    run_period: Sequence[str] = DEFAULT_RUN_PERIOD,
    timesteps_per_hour: int = 12,
    year: int = DEFAULT_YEAR,
    epw: str | os.PathLike[str] | None = None,
    output_frequency: str = "Timestep",
) -> str:
    """EnergyPlus 25.2 input text of the DOE small office with ideal-loads supply.

    Parameters
    ----------
    params : SmallOfficeParameters
    run_period : (str, str)
        First and last day ``"MM-DD"``.
    timesteps_per_hour : int
        Zone time steps per hour (divisor of 60).
    year : int
        Run-period year (day of week; see :mod:`vavlab.building.prepare`).
    epw : path, optional
        Weather file whose location is written as ``Site:Location`` (default: Chicago
        O'Hare TMY3).
    output_frequency : {"Timestep", "Hourly"}

    Returns
    -------
    str
        IDF text; its header comments record the parameters (:func:`read_parameters`).
    """
    if not isinstance(params, SmallOfficeParameters):
        raise InputTypeError(f"params must be SmallOfficeParameters, got {type(params).__name__}")
    header = [
        "! DOE small office (Commercial Reference Building, 90.1-2004, 5 zones + attic),",
        "! generated by vavlab.building.small_office from its published facts.",
        "! HVAC: one ZoneHVAC:IdealLoadsAirSystem per conditioned zone, driven from Python.",
    ] + [f"! vavlab-parameter: {f.name} = {getattr(params, f.name)!r}" for f in fields(params)]
    idf = Idf(header=header)
    idf.add("Version", ENERGYPLUS_VERSION)
    idf.add("Building", "DOE Small Office", params.north_axis, "City", 0.04, 0.2, "FullInteriorAndExterior", 25, 6)
    idf.add("GlobalGeometryRules", "UpperLeftCorner", "Counterclockwise", "Relative", "Relative")
    idf.add("ShadowCalculation", "PolygonClipping", "Periodic", 7, 15000)
    idf.add("SurfaceConvectionAlgorithm:Inside", "TARP")
    idf.add("SurfaceConvectionAlgorithm:Outside", "DOE-2")
    idf.add("HeatBalanceAlgorithm", "ConductionTransferFunction", 200)
    idf.add("ZoneAirHeatBalanceAlgorithm", "AnalyticalSolution")
    name, lat, lon, tz, elev = epw_location(epw if epw is not None else default_weather_path())
    idf.add("Site:Location", name, lat, lon, tz, elev)
    idf.add("Site:GroundTemperature:BuildingSurface", *params.ground_temperatures)
    _add_constructions(idf, params)
    _add_schedules(idf, params)
    _add_geometry(idf, params)
    _add_gains(idf, params)
    set_run_control(idf, run_period=run_period, year=year, timesteps_per_hour=timesteps_per_hour)
    add_ideal_loads(idf, DOE_ZONE_ORDER)
    add_outputs(idf, output_frequency)
    return idf.to_text()


def write_small_office(
    path: str | os.PathLike[str],
    params: SmallOfficeParameters = SmallOfficeParameters(),
    **kwargs,
) -> Path:
    """Write :func:`small_office_idf` to ``path`` atomically and return the path.

    Keyword arguments are those of :func:`small_office_idf`.
    """
    return write_text_atomic(path, small_office_idf(params, **kwargs))


def read_parameters(text: str) -> SmallOfficeParameters:
    """The :class:`SmallOfficeParameters` recorded in a generated model's header."""
    known = {f.name for f in fields(SmallOfficeParameters)}
    values: dict[str, object] = {}
    for match in re.finditer(r"^! vavlab-parameter: (\w+) = (.+)$", text, re.M):
        key, raw = match.group(1), match.group(2).strip()
        if key in known:
            values[key] = (
                tuple(float(v) for v in re.findall(r"-?[\d.]+(?:e-?\d+)?", raw)) if raw.startswith("(") else float(raw)
            )
    if not values:
        raise InputError(
            "the model has no vavlab-parameter header lines "
            "(fix: give a model written by vavlab.building.write_small_office)"
        )
    return SmallOfficeParameters(**values)
