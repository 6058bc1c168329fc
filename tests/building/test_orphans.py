"""EMS code and output requests that refer to removed HVAC are removed; the rest is kept."""

from __future__ import annotations

import csv

import pytest

from shared_testutils import SHARED, require_file
from vavlab.building import prepare_model
from vavlab.building.idf import parse_idf
from vavlab.building.orphans import dangling_names, remove_orphans
from vavlab.energyplus.install import default_weather_path
from vavlab.energyplus.runner import run_energyplus

#: A zone with lights, a boiler on its node, and EMS code reading both.
MODEL = """
Zone, Office;
Lights, Office Lights, Office, Always On, Watts/Area, , 10;
Schedule:Constant, Always On, , 1;
Boiler:HotWater, Boiler 1, NaturalGas, 10000, 0.8, , , , , , , Boiler 1 Inlet, Boiler 1 Outlet;
EnergyManagementSystem:Sensor, BoilerPLR, Boiler 1, Boiler Part Load Ratio;
EnergyManagementSystem:Sensor, BoilerOut, Boiler 1 Outlet, System Node Temperature;
EnergyManagementSystem:Sensor, OfficeLights, Office, Zone Lights Electricity Rate;
EnergyManagementSystem:Sensor, OAT, Environment, Site Outdoor Air Drybulb Temperature;
EnergyManagementSystem:Actuator, LightAct, Office Lights, Lights, Electricity Rate;
EnergyManagementSystem:InternalVariable, OfficeArea, Office, Zone Floor Area;
EnergyManagementSystem:GlobalVariable, Curve;
EnergyManagementSystem:Subroutine, BoilerSub, SET Curve = BoilerPLR * 2;
EnergyManagementSystem:Program, BoilerProg, IF OAT > 10, RUN BoilerSub, ENDIF;
EnergyManagementSystem:Program, LightProg, SET LightAct = OfficeLights / OfficeArea;
EnergyManagementSystem:Program, MixedProg, SET Curve = BoilerOut + OAT;
EnergyManagementSystem:ProgramCallingManager, Both, BeginTimestepBeforePredictor, LightProg, BoilerProg;
EnergyManagementSystem:ProgramCallingManager, BoilerOnly, BeginTimestepBeforePredictor, MixedProg;
EnergyManagementSystem:OutputVariable, CurveOut, Curve, Averaged, ZoneTimestep, BoilerSub, ;
EnergyManagementSystem:OutputVariable, LightsOut, OfficeLights, Averaged, ZoneTimestep, , W;
Output:Variable, Boiler 1, Boiler Part Load Ratio, Hourly;
Output:Variable, Office, Zone Mean Air Temperature, Hourly;
Output:Variable, *, Boiler Gas Rate, Hourly;
"""


def test_dangling_names_are_only_in_removed_objects():
    idf = parse_idf(MODEL)
    removed = idf.remove_classes("Boiler:HotWater")
    names = dangling_names(removed, idf.objects)
    # The boiler and its two nodes; NaturalGas and the numbers appear in no kept object
    # either, and harm nothing. The zone and the schedule remain, so they are not dangling.
    assert {"boiler 1", "boiler 1 inlet", "boiler 1 outlet"} <= names
    assert "office" not in names and "always on" not in names


def test_remove_orphans_follows_references_to_a_fixed_point():
    idf = parse_idf(MODEL)
    removed = idf.remove_classes("Boiler:HotWater")
    gone = remove_orphans(idf, removed)
    got = {(r.cls.split(":")[-1], r.name) for r in gone}
    # Worked by hand: the two sensors keyed on the boiler and its node; the output request
    # keyed on the boiler; the subroutine reading BoilerPLR, the program that RUNs it and the
    # program reading BoilerOut; the EMS output of the removed subroutine; the manager left
    # with no program.
    assert got == {
        ("Sensor", "BoilerPLR"),
        ("Sensor", "BoilerOut"),
        ("Variable", "Boiler 1"),
        ("Subroutine", "BoilerSub"),
        ("Program", "BoilerProg"),
        ("Program", "MixedProg"),
        ("OutputVariable", "CurveOut"),
        ("ProgramCallingManager", "BoilerOnly"),
    }
    kept = {(o.cls.split(":")[-1], o.name) for o in idf.objects}
    for item in [
        ("Sensor", "OfficeLights"),
        ("Sensor", "OAT"),
        ("Actuator", "LightAct"),
        ("InternalVariable", "OfficeArea"),
        ("Program", "LightProg"),
        ("OutputVariable", "LightsOut"),
        ("Variable", "Office"),
        ("Variable", "*"),
    ]:
        assert item in kept, item
    both = idf.find("EnergyManagementSystem:ProgramCallingManager", "Both")
    assert both is not None and both.fields[2:] == ["LightProg"]


def test_nothing_removed_when_nothing_refers_to_removed_hvac():
    idf = parse_idf(MODEL)
    before = [o.cls for o in idf.objects]
    assert remove_orphans(idf, []) == []
    assert [o.cls for o in idf.objects] == before


PROTOTYPES = ("ASHRAE901_SchoolPrimary_STD2019_Denver.idf", "ASHRAE901_OfficeMedium_STD2019_Denver.idf")


@pytest.mark.slow
@pytest.mark.parametrize("name", PROTOTYPES)
def test_prototypes_with_ems_on_removed_hvac_prepare_and_run(name, tmp_path):
    """Before orphan removal EnergyPlus rejected both (Severe: invalid Output:Variable names)."""
    src = require_file(SHARED / "buildings" / name, "public test building")
    prepared = prepare_model(
        src, tmp_path / "model" / "model.idf", run_period=("07-03", "07-03"), output_frequency="Hourly"
    )
    run_energyplus(prepared.idf_path, default_weather_path(), tmp_path / "eplus")
    with open(tmp_path / "model" / "removed_objects.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    ems = [r for r in rows if r["class"].startswith("EnergyManagementSystem:")]
    assert ems, "expected EMS objects on the removed air loops to be listed"
    assert all(r["reason"] for r in rows)
    assert any(r["class"] == "AirLoopHVAC" for r in rows)
