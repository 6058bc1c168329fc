"""simulate(): bad input gives clear errors; another number of zones works with both baselines."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vavlab.cli import main
from vavlab.controllers import make_controller
from vavlab.energyplus.install import default_weather_path
from vavlab.env.run import simulate
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec

BOX = Path(__file__).parents[1] / "energyplus" / "data" / "two_zone_box.idf"


def test_unknown_controller(tmp_path):
    with pytest.raises(ConfigError, match="unknown controller 'pid'. Fix: choose one of a2006, g36"):
        make_controller("pid")
    with pytest.raises(ConfigError, match="simulate\\(\\) needs a Controller object, got str 'a2006'"):
        simulate("a2006", tmp_path)


def test_end_before_start(tmp_path):
    with pytest.raises(ValueError, match="end date 07-02 is before start date 07-05"):
        simulate(make_controller("a2006"), tmp_path, spec=RunSpec(start="07-05", end="07-02"))


def test_malformed_date(tmp_path):
    with pytest.raises(ValueError, match="start date '7/1' is not in MM-DD form"):
        simulate(make_controller("a2006"), tmp_path, spec=RunSpec(start="7/1"))


def test_dates_outside_weather_file(tmp_path):
    # a valid EPW with only the first week of January
    lines = default_weather_path().read_text(encoding="latin-1").splitlines()
    short = tmp_path / "one_week.epw"
    short.write_text("\n".join(lines[: 8 + 7 * 24]) + "\n", encoding="latin-1")
    with pytest.raises(ValueError, match="date 07-01 is outside the weather file one_week.epw"):
        simulate(make_controller("a2006"), tmp_path / "out", spec=RunSpec(weather=short))


def test_building_without_conditioned_zones(tmp_path):
    text = BOX.read_text()
    # the fixture's zones are conditioned through their ideal loads; name them like plenums
    # and drop the HVAC so that nothing is conditioned
    bare = tmp_path / "bare.idf"
    from vavlab.building import parse_idf

    idf = parse_idf(text)
    idf.remove_classes(
        "ZoneHVAC:IdealLoadsAirSystem", "ZoneHVAC:EquipmentList", "ZoneHVAC:EquipmentConnections", "NodeList"
    )
    for zone in idf.by_class("Zone"):
        zone.set(0, f"{zone.name}_Plenum")
    bare.write_text(idf.to_text())
    with pytest.raises(ValueError, match="no conditioned zones"):
        simulate(make_controller("a2006"), tmp_path / "out", spec=RunSpec(building=bare))


def test_cli_reports_errors_with_exit_code(tmp_path, capsys):
    assert main(["simulate", "--controller", "pid", "--out", str(tmp_path)]) == 2
    assert "unknown controller 'pid'" in capsys.readouterr().err


def test_cli_building_writes_a_model(tmp_path):
    out = tmp_path / "so.idf"
    assert main(["building", "--out", str(out)]) == 0
    assert "Perimeter_ZN_1" in out.read_text()


@pytest.mark.parametrize("name", ["a2006", "g36"])
def test_two_zone_building_sizes_and_runs(tmp_path, name):
    result = simulate(
        make_controller(name),
        tmp_path,
        spec=RunSpec(building=BOX, start="07-10", end="07-11", sizing="ach"),
        plots=False,
    )
    design = result.design
    assert len(design.zones) == 2
    # 4 ACH of each zone's volume at 1.2 kg/m³ (hand calculation from EnergyPlus's volumes)
    np.testing.assert_allclose(design.zone_design_mass_flow, 4 * design.volume / 3600 * 1.2, rtol=1e-9)
    assert design.fan_nominal_mass_flow == pytest.approx(0.7 * design.zone_design_mass_flow.sum())
    k = result.kpis
    assert np.isfinite(k["energy_total_kWh"]) and k["energy_total_kWh"] > 0
    assert k["occupied_hours"] == pytest.approx(2 * 11.0)  # 10–11 July 2017 are Mon/Tue, 08–19 h


def test_a_user_building_is_sized_from_its_design_day_loads_by_default(tmp_path):
    import json

    spec = RunSpec(building=BOX, start="07-10", end="07-10")
    result = simulate(make_controller("a2006"), tmp_path, spec=spec, plots=False)
    sizing = json.loads((tmp_path / "metadata.json").read_text())["sizing"]
    assert sizing["method"] == "loads" and sizing["ach"] is None
    design = result.design
    # hand: ṁ = 1.2 (sizing factor) · Q_peak / (c_p (24 − 12 K)), EnergyPlus's moist-air c_p and
    # density at the supply state differ from 1006 J/(kg K), 1.2 kg/m³ by a few % (5 % covers it)
    hand = 1.2 * np.asarray(sizing["peak_sensible_load_W"]) / (1006.0 * 12.0)
    np.testing.assert_allclose(design.zone_design_mass_flow, hand, rtol=0.05)
    assert 0.0 < sizing["fan_flow_fraction"] <= 1.0
    assert design.fan_nominal_mass_flow == pytest.approx(sizing["fan_flow_fraction"] * hand.sum(), rel=0.05)
    kpis = json.loads((tmp_path / "kpis.json").read_text())
    assert set(kpis["capacity"]["box_starved_share"]) == set(design.zones)
