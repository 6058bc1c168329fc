"""Preparing building models for ideal-loads co-simulation."""

from __future__ import annotations

import re
from datetime import date

import pytest
from building_testutils import run_plain_energyplus

from vavlab.building.idf import Idf, parse_idf
from vavlab.building.prepare import BuildingModelError, prepare_model
from vavlab.building.small_office import small_office_idf
from vavlab.errors import InputFileError

DOE_ORDER = ("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN")

#: A bare two-zone envelope (no HVAC, no thermostat) for the error and detection tests.
BARE = """Version,9.6;
Zone,Office,0,0,0,0,1,1,,,autocalculate,,,Yes;
Zone,Roof Plenum,0,0,0,0,1,1,,,autocalculate,,,Yes;
Zone,Store,0,0,0,0,1,1,,,autocalculate,,,No;
"""


def _hvac_left(idf: Idf) -> list[str]:
    prefixes = (
        "airloophvac",
        "coil:",
        "fan:",
        "zonecontrol:",
        "thermostatsetpoint:",
        "sizing",
        "plantloop",
        "branch",
        "setpointmanager:",
        "availabilitymanager",
        "controller:",
        "utilitycost:",
        "runperiodcontrol:",
    )
    return [o.cls for o in idf if o.key.startswith(prefixes)]


def test_reference_model_is_prepared_and_runs(reference_idf, tmp_path):
    prepared = prepare_model(reference_idf, tmp_path / "ref.idf", run_period=("07-03", "07-05"), timesteps_per_hour=4)
    assert prepared.zones == DOE_ORDER
    idf = Idf.read(prepared.idf_path)
    assert _hvac_left(idf) == []
    assert prepared.removed["ZoneControl:Thermostat"] == 5
    assert prepared.removed["Coil:Cooling:DX:SingleSpeed"] == 5
    assert prepared.removed["RunPeriodControl:DaylightSavingTime"] == 1
    assert prepared.removed["RunPeriodControl:SpecialDays"] == 10
    assert idf.by_class("Version")[0].fields == ["25.2"]
    # 9.6 -> 25.2: FuelFactors lost two fields; the source energy factor is now field 2.
    fuel = {o.name: o.fields for o in idf.by_class("FuelFactors")}
    assert fuel["Electricity"][1] == "3.546" and fuel["NaturalGas"][1] == "1.092"
    assert {p.get(12) for p in idf.by_class("People")} == {"EnclosureAveraged"}
    loads = [o.name for o in idf.by_class("ZoneHVAC:IdealLoadsAirSystem")]
    assert loads == [f"{z} Ideal Loads" for z in DOE_ORDER]
    run = idf.by_class("RunPeriod")
    assert len(run) == 1 and run[0].fields[1:8] == ["7", "3", "2017", "7", "5", "2017", ""]
    assert run[0].fields[8:10] == ["No", "No"]  # no weather-file holidays, no DST period
    assert date(2017, 7, 3).isoweekday() == 1  # Monday: the explicit year fixes the weekdays
    rc, err = run_plain_energyplus(prepared.idf_path, tmp_path / "out")
    assert rc == 0, err
    assert re.search(r"Completed Successfully-- \d+ Warning; 0 Severe Errors", err), err


def test_holidays_can_be_kept(reference_idf, tmp_path):
    prepared = prepare_model(reference_idf, tmp_path / "ref.idf", keep_holidays=True)
    idf = Idf.read(prepared.idf_path)
    days = idf.by_class("RunPeriodControl:SpecialDays")
    assert "Independence Day" in {d.name for d in days} and len(days) == 10
    assert idf.by_class("RunPeriod")[0].get(8) == "Yes"
    assert not idf.by_class("RunPeriodControl:DaylightSavingTime")


def test_generated_model_is_a_fixed_point(tmp_path):
    text = small_office_idf(run_period=("07-01", "07-02"), timesteps_per_hour=6)
    first = prepare_model(text, tmp_path / "a.idf", run_period=("07-01", "07-02"), timesteps_per_hour=6)
    second = prepare_model(first.idf_path, tmp_path / "b.idf", run_period=("07-01", "07-02"), timesteps_per_hour=6)
    assert first.zones == second.zones == DOE_ORDER

    def objects(idf: Idf):
        return sorted((o.key, o.fields) for o in idf)

    source = parse_idf(text)
    assert objects(Idf.read(first.idf_path)) == objects(source)
    assert objects(Idf.read(second.idf_path)) == objects(source)
    assert Idf.read(second.idf_path).header == source.header  # parameters survive


def test_zones_detected_from_a_bare_envelope_and_overridden(tmp_path):
    prepared = prepare_model(BARE, tmp_path / "m.idf")
    assert prepared.zones == ("Office",)  # plenum by name, Store not part of the floor area
    chosen = prepare_model(BARE, tmp_path / "n.idf", zones=["store", "Office"])
    assert chosen.zones == ("Store", "Office")  # model spelling, caller's order
    names = [o.name for o in Idf.read(chosen.idf_path).by_class("ZoneHVAC:IdealLoadsAirSystem")]
    assert names == ["Store Ideal Loads", "Office Ideal Loads"]


def test_error_no_conditioned_zones(tmp_path):
    text = "Version,9.6;\nZone,Attic;\nZone,Ceiling Plenum;\n"
    with pytest.raises(BuildingModelError) as err:
        prepare_model(text, tmp_path / "m.idf")
    assert str(err.value) == (
        "building model (IDF text) has no conditioned zones: no thermostat or zone HVAC "
        "equipment, and every zone looks unconditioned (attic/plenum name, not part of the "
        "floor area, or multiplier < 1): Attic, Ceiling Plenum (fix: pass zones=[...] naming "
        "the zones to condition)"
    )


def test_error_unknown_zone(tmp_path):
    with pytest.raises(BuildingModelError) as err:
        prepare_model(BARE, tmp_path / "m.idf", zones=["Office", "Lobby"])
    assert str(err.value) == (
        "zone(s) 'Lobby' not in building model (IDF text); its zones are: Office, Roof Plenum, "
        "Store (fix: pass zones= from that list)"
    )


def test_error_missing_file(tmp_path):
    missing = tmp_path / "nowhere.idf"
    with pytest.raises(InputFileError) as err:
        prepare_model(missing, tmp_path / "m.idf")
    assert str(err.value) == (
        f"building model file not found: {missing} (fix: check the path, or generate the DOE "
        "small office with `vavlab building --out FILE`)"
    )


def test_error_malformed_file(tmp_path):
    bad = tmp_path / "bad.idf"
    bad.write_text("Version,9.6;\nZone,\n  Core_ZN,\n")
    with pytest.raises(BuildingModelError) as err:
        prepare_model(bad, tmp_path / "m.idf")
    assert str(err.value) == (
        f"building model {bad} is not valid EnergyPlus input: IDF object starting at line 2 "
        "('Zone,  Core_ZN,') has no terminating ';' (fix: end every object with ';')"
    )


def test_error_unreadable_file(tmp_path):
    with pytest.raises(
        BuildingModelError,
        match=r"cannot read building model .*: Is a directory "
        r"\(fix: give the path of a readable \.idf file\)",
    ):
        prepare_model(tmp_path, tmp_path / "m.idf")


def test_error_no_zones_and_old_version(tmp_path):
    with pytest.raises(BuildingModelError, match=r"has no Zone objects \(fix: give a building"):
        prepare_model("Version,9.6;\nTimestep,4;\n", tmp_path / "m.idf")
    with pytest.raises(
        BuildingModelError,
        match=r"is EnergyPlus 8\.9; vavlab reads 9\.6 and newer "
        r"\(fix: convert it with EnergyPlus's IDFVersionUpdater",
    ):
        prepare_model(BARE.replace("9.6", "8.9"), tmp_path / "m.idf")
    with pytest.raises(BuildingModelError, match=r"is EnergyPlus 26\.1, newer than the EnergyPlus 25\.2"):
        prepare_model(BARE.replace("9.6", "26.1"), tmp_path / "m.idf")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"run_period": ("7-1", "06-30")}, r"run_period ends \(06-30\) before it begins \(7-1\)"),
        ({"run_period": ("July", "07-31")}, r"run_period date 'July' is not in MM-DD form"),
        ({"run_period": ("7/1", "07-31")}, r"run_period date '7/1' is not in MM-DD form"),
        ({"timesteps_per_hour": 7}, r"timesteps_per_hour must be one of \(1, 2, 3, 4, 5, 6, 10"),
        ({"year": 17}, r"year must be an integer in \[1900, 2200\], got 17"),
    ],
)
def test_bad_run_settings(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        prepare_model(BARE, tmp_path / "m.idf", **kwargs)
