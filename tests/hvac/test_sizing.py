import re

import numpy as np
import pytest

from vavlab.energyplus.types import ZoneGeometry
from vavlab.hvac.sizing import size_plant, size_plant_from_geometry

from .conftest import AREA, VOLUME, ZONES


def test_small_office_design_values(design):
    # system.md §5 and sequences.md §1 (±0.5 %)
    rel = 5e-3
    assert design.zones == ZONES
    assert design.zone_design_mass_flow == pytest.approx([0.609, 0.461, 0.411, 0.461, 0.411], rel=rel)
    assert design.zone_design_mass_flow.sum() == pytest.approx(2.352, rel=rel)
    assert design.fan_nominal_mass_flow == pytest.approx(1.647, rel=rel)
    assert design.fan_nominal_mass_flow / 1.2 == pytest.approx(1.372, rel=rel)
    assert design.oa_uncorrected == pytest.approx(0.198, rel=rel)
    assert design.oa_design_total == pytest.approx(0.264, rel=rel)
    assert design.zone_min_oa == pytest.approx([0.0795, 0.0603, 0.0358, 0.0603, 0.0358], rel=rel)
    assert design.coil_design_duty == pytest.approx(38.8e3, rel=rel)
    assert design.coil_design_water_flow == pytest.approx(1.54, rel=rel)
    assert design.coil_design_water_inlet == 6.0
    assert design.chiller_capacity == pytest.approx(design.coil_design_duty)
    assert design.fan_design_pressure == 802.0 and design.fan_min_speed == 0.1
    assert (design.duct_pressure_min, design.duct_pressure_max) == (50.0, 410.0)
    # sequences.md §1 table: V_cool,max per zone in m³/s
    assert design.zone_design_mass_flow / 1.2 == pytest.approx([0.5072, 0.3845, 0.3421, 0.3845, 0.3421], rel=rel)


@pytest.mark.parametrize("n", [3, 8])
def test_other_buildings(n):
    rng = np.random.default_rng(n)
    area = rng.uniform(20, 300, n)
    d = size_plant([f"Z{i}" for i in range(n)], area, area * 3.0)
    assert d.n_zones == n
    # 4 ACH everywhere: m = 1.2 * 4 * V / 3600
    assert d.zone_design_mass_flow == pytest.approx(1.2 * 4 * area * 3.0 / 3600)
    assert d.oa_uncorrected == pytest.approx(3.875e-4 * area.sum())


def test_ach_overrides_and_geometry():
    d = size_plant(ZONES, AREA, VOLUME, ach=5.0)
    assert d.zone_design_mass_flow == pytest.approx(1.2 * 5 * np.array(VOLUME) / 3600)
    d = size_plant(ZONES, AREA, VOLUME, ach={"Core_ZN": 8.0})
    assert d.zone_design_mass_flow[0] == pytest.approx(1.2 * 8 * VOLUME[0] / 3600)
    assert d.zone_design_mass_flow[2] == pytest.approx(1.2 * 6 * VOLUME[2] / 3600)
    g = [ZoneGeometry(z, a, v) for z, a, v in zip(ZONES, AREA, VOLUME)]
    assert size_plant_from_geometry(g).fan_nominal_mass_flow == pytest.approx(1.647, rel=5e-3)


def test_bad_input():
    with pytest.raises(ValueError, match="at least one zone"):
        size_plant([], [], [])
    with pytest.raises(ValueError, match="one floor area and one volume per zone"):
        size_plant(["a", "b"], [10.0], [30.0, 30.0])
    with pytest.raises(ValueError, match="floor_area must be finite and > 0.*b=-1"):
        size_plant(["a", "b"], [10.0, -1.0], [30.0, 30.0])
    with pytest.raises(ValueError, match=re.escape("volume must be finite and > 0 for every zone; bad values: a=0.0")):
        size_plant(["a"], [10.0], [0.0])
    with pytest.raises(ValueError, match=re.escape("zone names must be unique, got ['a', 'a']")):
        size_plant(["a", "a"], [10.0, 10.0], [30.0, 30.0])
    with pytest.raises(ValueError, match="unknown zones"):
        size_plant(["a"], [10.0], [30.0], ach={"b": 3.0})
    with pytest.raises(ValueError, match="air changes"):
        size_plant(["a"], [10.0], [30.0], ach=-2.0)


def test_zone_flows_from_loads_replace_air_changes():
    flows = [0.40, 0.35, 0.30, 0.35, 0.30]  # kg/s, as a load-based design pass gives
    d = size_plant(ZONES, AREA, VOLUME, zone_design_mass_flow=flows)
    assert d.zone_design_mass_flow == pytest.approx(flows)
    # Downstream rules unchanged (module docstring): fan 0.7 Σ, coil 1.3 · ṁ_fan · 1006 · 18 K.
    assert d.fan_nominal_mass_flow == pytest.approx(0.7 * 1.70)
    assert d.coil_design_duty == pytest.approx(1.3 * 0.7 * 1.70 * 1006.0 * 18.0)
    with pytest.raises(ValueError, match="give either ach or zone_design_mass_flow, not both"):
        size_plant(ZONES, AREA, VOLUME, ach=4.0, zone_design_mass_flow=flows)
    with pytest.raises(ValueError, match=r"zone_design_mass_flow must hold 5 finite flows > 0 kg/s"):
        size_plant(ZONES, AREA, VOLUME, zone_design_mass_flow=flows[:4])
