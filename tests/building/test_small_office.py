"""Generated DOE small office: geometry, envelope, gains, parameters, and an EnergyPlus run."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from building_testutils import polygon_area, polygon_normal, run_plain_energyplus, surface_vertices

from vavlab.building.idf import parse_idf
from vavlab.building.small_office import (
    SmallOfficeParameters,
    read_parameters,
    small_office_idf,
    write_small_office,
)

#: system.md §2, Table 1: floor area [m²] and volume [m³] per zone.
ZONES = {
    "Core_ZN": (149.66, 456.46),
    "Perimeter_ZN_1": (113.45, 346.02),
    "Perimeter_ZN_2": (67.30, 205.27),
    "Perimeter_ZN_3": (113.45, 346.02),
    "Perimeter_ZN_4": (67.30, 205.27),
}


@pytest.fixture(scope="module")
def model():
    return parse_idf(small_office_idf())


def _surfaces(idf, zone=None):
    return [s for s in idf.by_class("BuildingSurface:Detailed") if zone is None or s.get(3) == zone]


def zone_volume(idf, zone: str) -> float:
    """Volume enclosed by a zone's surfaces (divergence theorem, outward normals) [m³]."""
    total = 0.0
    for s in _surfaces(idf, zone):
        pts = surface_vertices(s.fields, 10)
        total += float(np.dot(pts.mean(axis=0), polygon_normal(pts))) / 2.0 / 3.0
    return total


def test_zones_floor_areas_and_volumes(model):
    names = [z.name for z in model.by_class("Zone")]
    assert sorted(names) == sorted([*ZONES, "Attic"])
    for zone, (area, volume) in ZONES.items():
        floor = [s for s in _surfaces(model, zone) if s.get(1) == "Floor"]
        got = sum(polygon_area(surface_vertices(s.fields, 10)) for s in floor)
        assert got == pytest.approx(area, rel=0.01), zone  # §2 to within 1 %
        assert zone_volume(model, zone) == pytest.approx(volume, rel=0.01), zone
    attic = model.find("Zone", "Attic")
    assert attic.get(12) == "No"  # not part of the conditioned floor area
    assert zone_volume(model, "Attic") > 0


def test_surfaces_face_outwards_and_interzone_pairs_match(model):
    center = np.array([27.69 / 2, 18.46 / 2, 1.5])
    by_name = {s.name: s for s in _surfaces(model)}
    for s in by_name.values():
        pts = surface_vertices(s.fields, 10)
        n = polygon_normal(pts)
        kind, boundary = s.get(1), s.get(5)
        if kind == "Floor":
            assert n[2] < 0, s.name
        elif kind in ("Ceiling", "Roof"):
            assert n[2] > 0, s.name
        if kind == "Wall" and boundary == "Outdoors":
            assert np.dot(n, pts.mean(axis=0) - center) > 0, s.name
        if boundary == "Surface":
            other = by_name[s.get(6)]
            assert other.get(6) == s.name
            other_pts = surface_vertices(other.fields, 10)
            assert polygon_area(other_pts) == pytest.approx(polygon_area(pts))
            assert np.allclose(polygon_normal(other_pts), -n)


def _glazing_and_walls(idf):
    walls = {
        s.name: polygon_area(surface_vertices(s.fields, 10))
        for s in _surfaces(idf)
        if s.get(1) == "Wall" and s.get(5) == "Outdoors"
    }
    glazing = sum(
        polygon_area(surface_vertices(f.fields, 8))
        for f in idf.by_class("FenestrationSurface:Detailed")
        if f.get(3) in walls
    )
    return glazing, sum(walls.values())


def test_window_to_wall_ratio_default_matches_section_2(model):
    glazing, gross = _glazing_and_walls(model)
    assert gross == pytest.approx(2 * (27.69 + 18.46) * 3.05, rel=1e-6)
    assert glazing / gross == pytest.approx(0.212, rel=0.01)
    assert glazing == pytest.approx(59.7, rel=0.01)  # §2: 59.7 m² glazing
    assert gross - glazing == pytest.approx(221.8, rel=0.01)  # §2: 221.8 m² opaque


@pytest.mark.parametrize("wwr", [0.05, 0.3, 0.4])
def test_window_to_wall_ratio_is_a_parameter(wwr):
    idf = parse_idf(small_office_idf(SmallOfficeParameters(window_to_wall_ratio=wwr)))
    glazing, gross = _glazing_and_walls(idf)
    assert glazing / gross == pytest.approx(wwr, rel=0.01)
    spans: dict[str, list[tuple[float, float]]] = {}
    for f in idf.by_class("FenestrationSurface:Detailed"):  # every window inside its wall
        pts = surface_vertices(f.fields, 8)
        assert pts[:, 2].min() >= 0.0 and pts[:, 2].max() <= 3.05
        horizontal = pts[:, 0] if np.ptp(pts[:, 0]) > 0 else pts[:, 1]
        spans.setdefault(f.get(3), []).append((horizontal.min(), horizontal.max()))
    for wall, intervals in spans.items():  # no window overlaps another or the door
        intervals.sort()
        assert all(a[1] < b[0] for a, b in zip(intervals, intervals[1:])), wall
        assert intervals[0][0] > -1e-9


def _u_from_layers(idf, construction: str) -> float:
    """U-value without films from the layers' thickness / conductivity (or no-mass R)."""
    cons = idf.find("Construction", construction)
    r = 0.0
    for layer in cons.fields[1:]:
        mat = idf.find("Material", layer)
        if mat is not None:
            r += float(mat.get(2)) / float(mat.get(3))
        else:
            r += float(idf.find("Material:NoMass", layer).get(2))
    return 1.0 / r


def _construction_of(idf, kind, boundary):
    names = {s.get(2) for s in _surfaces(idf) if s.get(1) == kind and s.get(5) == boundary}
    assert len(names) == 1
    return names.pop()


@pytest.mark.parametrize(
    "params", [SmallOfficeParameters(), SmallOfficeParameters(wall_u=0.35, roof_u=0.12, window_u=1.8, window_shgc=0.25)]
)
def test_u_values_from_the_constructions(params):
    idf = parse_idf(small_office_idf(params))
    wall = _construction_of(idf, "Wall", "Outdoors")
    ceiling = _construction_of(idf, "Ceiling", "Surface")
    assert _u_from_layers(idf, wall) == pytest.approx(params.wall_u, rel=0.02)
    assert _u_from_layers(idf, ceiling) == pytest.approx(params.roof_u, rel=0.02)
    glass = idf.by_class("WindowMaterial:SimpleGlazingSystem")
    assert len(glass) == 1
    assert float(glass[0].get(1)) == pytest.approx(params.window_u, rel=0.02)
    assert float(glass[0].get(2)) == pytest.approx(params.window_shgc, rel=1e-9)
    slab = _construction_of(idf, "Floor", "Ground")
    # 102 mm heavyweight concrete (k = 1.311) + carpet pad R 0.2165: U = 1/(0.0775+0.2165)
    assert _u_from_layers(idf, slab) == pytest.approx(1 / (0.1016 / 1.311 + 0.2165), rel=1e-3)
    assert idf.by_class("Site:GroundTemperature:BuildingSurface")


def test_gains_schedules_and_orientation():
    params = SmallOfficeParameters(
        north_axis=30.0, floor_area_per_person=20.0, lighting_power_density=8.0, plug_power_density=6.5
    )
    idf = parse_idf(small_office_idf(params))
    assert float(idf.by_class("Building")[0].get(1)) == 30.0
    people = idf.by_class("People")
    assert len(people) == 5 and {float(p.get(6)) for p in people} == {20.0}
    assert {float(lt.get(5)) for lt in idf.by_class("Lights")} == {8.0}
    assert {float(e.get(5)) for e in idf.by_class("ElectricEquipment")} == {6.5}
    occ = _day_profiles(idf.find("Schedule:Compact", people[0].get(2)))
    # §2 weekday occupancy profile, hour by hour; weekends and holidays unoccupied.
    assert occ["Weekdays"] == [
        (6, 0.0),
        (7, 0.1),
        (8, 0.2),
        (12, 0.95),
        (13, 0.5),
        (17, 0.95),
        (18, 0.3),
        (20, 0.1),
        (24, 0.05),
    ]
    assert occ["AllOtherDays"] == [(24, 0.0)]
    # Summer design day (zone sizing only): the DOE prototypes' full-gain profile.
    assert occ["SummerDesignDay"] == [(6, 0.0), (22, 1.0), (24, 0.05)]
    activity = idf.find("Schedule:Compact", people[0].get(9))
    assert float(activity.fields[-1]) == 120.0
    # Infiltration follows the study's HVAC hours (06-19 weekdays), not the DOE 06-22.
    infil = {i.get(2) for i in idf.by_class("ZoneInfiltration:DesignFlowRate") if i.get(1) != "Attic"}
    infil_days = _day_profiles(idf.find("Schedule:Compact", infil.pop()))
    assert infil_days["Weekdays"] == [(6, 1.0), (19, 0.25), (24, 1.0)]
    assert infil_days["AllOtherDays"] == [(24, 1.0)]


def _day_profiles(schedule) -> dict[str, list[tuple[int, float]]]:
    """{'For:' day types: [(until hour, value), ...]} of a Schedule:Compact."""
    days: dict[str, list[tuple[int, float]]] = {}
    current = None
    items = iter(schedule.fields[2:])
    for item in items:
        if item.startswith("For:"):
            current = days.setdefault(item[4:].strip(), [])
        elif item.startswith("Until:"):
            current.append((int(item[6:].strip()[:2]), float(next(items))))
    return days


def test_ideal_loads_and_no_thermostat(model):
    loads = model.by_class("ZoneHVAC:IdealLoadsAirSystem")
    assert sorted(o.name for o in loads) == sorted(f"{z} Ideal Loads" for z in ZONES)
    assert not [o for o in model if o.key.startswith(("zonecontrol:", "thermostatsetpoint:"))]
    sim = model.by_class("SimulationControl")[0]
    assert sim.fields[:5] == ["No", "No", "No", "No", "Yes"]
    run = model.by_class("RunPeriod")[0]
    assert run.fields[1:7] == ["7", "1", "2017", "7", "31", "2017"]
    assert model.by_class("Timestep")[0].fields == ["12"]


def test_site_location_comes_from_the_weather_file(model):
    site = model.by_class("Site:Location")[0]
    # Chicago O'Hare TMY3 EPW header: 41.98 N, -87.92 E, UTC-6, 201 m
    assert [float(v) for v in site.fields[1:5]] == [41.98, -87.92, -6.0, 201.0]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"wall_u": 5.0}, "SmallOfficeParameters.wall_u = 5.0 is outside the allowed range [0.1, 3.0] W/m²K"),
        (
            {"window_to_wall_ratio": 0.6},
            "SmallOfficeParameters.window_to_wall_ratio = 0.6 is outside the allowed range [0.05, 0.4] -",
        ),
        (
            {"north_axis": 360.0},
            "SmallOfficeParameters.north_axis = 360.0 is outside the allowed range [0.0, 360.0) deg",
        ),
        (
            {"cooling_setpoint": float("nan")},
            "SmallOfficeParameters.cooling_setpoint = nan is outside the allowed range [18.0, 30.0] °C",
        ),
        ({"window_shgc": "0.4"}, "SmallOfficeParameters.window_shgc must be a number [-], got '0.4'"),
        ({"ground_temperatures": (20.0,) * 11}, "SmallOfficeParameters.ground_temperatures = "),
    ],
)
def test_parameter_validation(kwargs, message):
    with pytest.raises(ValueError) as err:
        SmallOfficeParameters(**kwargs)
    assert str(err.value).startswith(message)


def test_parameters_are_recorded_in_the_model():
    params = SmallOfficeParameters(cooling_setpoint=25.5, wall_u=0.5)
    assert read_parameters(small_office_idf(params)) == params


def test_written_model_runs_in_plain_energyplus(tmp_path):
    path = write_small_office(tmp_path / "office.idf", run_period=("07-10", "07-11"), timesteps_per_hour=4)
    assert path.is_file() and not list(tmp_path.glob("*.tmp"))
    rc, err = run_plain_energyplus(path, tmp_path / "out")
    assert rc == 0, err
    assert re.search(r"Completed Successfully-- \d+ Warning; 0 Severe Errors", err), err
    # EnergyPlus's own zone areas and volumes (eplusout.eio "Zone Information").
    eio = (tmp_path / "out" / "eplusout.eio").read_text()
    for zone, (area, volume) in ZONES.items():
        line = next(x for x in eio.splitlines() if x.startswith(f" Zone Information, {zone.upper()},"))
        fields = [v.strip() for v in line.split(",")]
        assert math.isclose(float(fields[22]), area, rel_tol=0.01), line
        assert math.isclose(float(fields[19]), volume, rel_tol=0.01), line
