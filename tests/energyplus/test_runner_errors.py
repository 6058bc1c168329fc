"""Plain EnergyPlus runs through the C API and the errors they raise."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from vavlab.energyplus import (
    EnergyPlusError,
    EnergyPlusRunError,
    MissingInputFileError,
    run_energyplus,
)
from vavlab.energyplus.api import State
from vavlab.energyplus.errors import UnknownZoneError, closest_names, read_err_messages
from vavlab.energyplus.install import default_weather_path
from vavlab.errors import CallOrderError

MODEL = Path(__file__).parent / "data" / "two_zone_box.idf"


def test_plain_run_writes_outputs(tmp_path):
    out = run_energyplus(MODEL, default_weather_path(), tmp_path / "out")
    assert out == (tmp_path / "out").resolve()
    err = (out / "eplusout.err").read_text()
    assert "EnergyPlus Completed Successfully" in err
    assert "0 Severe Errors" in err
    # the test model prints its zone temperatures at every time step
    assert (out / "eplusout.eso").stat().st_size > 0


def test_malformed_idf_quotes_severe_and_fatal_lines(tmp_path):
    bad = tmp_path / "bad.idf"
    bad.write_text(
        MODEL.read_text().replace(
            "West Zone Roof, Roof, Roof, West Zone", "West Zone Roof, Roof, No Such Construction, West Zone"
        )
    )
    with pytest.raises(EnergyPlusRunError) as info:
        run_energyplus(bad, default_weather_path(), tmp_path / "out")
    err = info.value
    assert err.exit_code != 0
    assert err.err_path == (tmp_path / "out" / "eplusout.err").resolve()
    text = str(err)
    assert 'invalid Construction Name="NO SUCH CONSTRUCTION"' in text
    assert "**  Fatal  ** GetSurfaceData: Errors discovered" in text
    assert str(err.err_path) in text
    assert isinstance(err, EnergyPlusError)


def test_missing_epw_names_path_and_fix(tmp_path):
    missing = tmp_path / "nowhere.epw"
    with pytest.raises(MissingInputFileError) as info:
        run_energyplus(MODEL, missing, tmp_path / "out")
    assert isinstance(info.value, FileNotFoundError)
    assert str(missing) in str(info.value)
    assert "default_weather_path()" in str(info.value)


def test_missing_idf(tmp_path):
    with pytest.raises(FileNotFoundError, match="IDF file not found"):
        run_energyplus(tmp_path / "none.idf", default_weather_path(), tmp_path / "out")


def test_read_err_messages_groups_continuation_lines(tmp_path):
    err = tmp_path / "eplusout.err"
    err.write_text(
        "Program Version,EnergyPlus, Version 25.2.0\n"
        "   ** Warning ** something harmless\n"
        "   **   ~~~   ** warning detail\n"
        "   ** Severe  ** first severe\n"
        "   **   ~~~   ** detail 1\n"
        "   **   ~~~   ** detail 2\n"
        "   **  Fatal  ** the end\n"
        "   ...Summary of Errors that led to program termination:\n"
    )
    assert read_err_messages(err) == [
        "** Severe  ** first severe\n**   ~~~   ** detail 1\n**   ~~~   ** detail 2",
        "**  Fatal  ** the end",
    ]
    assert read_err_messages(tmp_path / "absent.err") == []


def test_unknown_name_error_lists_closest():
    e = UnknownZoneError("west zone 2", ["West Zone", "East Zone", "Attic"])
    assert e.suggestions[0] == "West Zone"
    assert "closest available: 'West Zone'" in str(e)
    assert isinstance(e, LookupError)
    assert closest_names("CORE_ZN", ["Core_ZN", "Perimeter_ZN_1"]) == ["Core_ZN"]


def test_state_life_cycle_is_idempotent():
    s = State()
    s.delete()
    s.delete()
    with pytest.raises(CallOrderError, match=re.escape("this EnergyPlus state has been deleted; create a new State")):
        s.hour()


def test_binding_callbacks_clock_and_inventory(tmp_path):
    """Raw binding: calling points fire, the clock is consistent, the inventory lists actuators."""
    s = State()
    s.set_console_output(False)
    s.request_variable("Zone Mean Air Temperature", "West Zone")
    seen = {"zone": 0, "hvac": 0, "after": 0, "csv": "", "data": [], "hours": set()}

    def zone_step(_p):
        if not s.api_data_fully_ready():
            return
        seen["zone"] += 1
        assert s.num_time_steps_in_hour() == 12
        assert 1 <= s.zone_time_step_num() <= 12 and 0 <= s.hour() <= 23
        assert s.zone_time_step() == pytest.approx(1 / 12)
        seen["hours"].add(s.hour())
        if seen["zone"] == 1:
            seen["csv"] = s.list_all_api_data_csv()
            seen["data"] = s.api_data()
            seen["zones"] = s.object_names("Zone")
            h = s.internal_variable_handle("Zone Floor Area", "West Zone")
            seen["area"] = s.internal_variable_value(h)
            seen["kind"] = s.kind_of_sim()
            seen["t_handle"] = s.variable_handle("Zone Mean Air Temperature", "West Zone")
            seen["bad_handle"] = s.variable_handle("No Such Variable", "West Zone")
            a = s.actuator_handle("Ideal Loads Air System", "Air Mass Flow Rate", "West Zone Ideal Loads")
            seen["actuator"] = a
            s.set_actuator(a, 0.0)
            s.reset_actuator(a)
        if seen["zone"] == 300:
            s.stop()

    s.on_begin_zone_timestep_after_init_heat_balance(zone_step)
    s.on_begin_timestep_before_predictor(lambda _p: seen.__setitem__("hvac", seen["hvac"] + 1))
    s.on_after_predictor_after_hvac_managers(lambda _p: seen.__setitem__("after", seen["after"] + 1))
    code = s.run(["-w", default_weather_path(), "-d", tmp_path, MODEL])
    s.delete()
    assert code == 0
    assert 300 <= seen["zone"] <= 302  # stopSimulation ends the run within a step or so
    assert seen["hvac"] >= seen["zone"] and seen["after"] >= seen["zone"]
    assert seen["hours"] == set(range(24))  # 300 steps > one day
    assert "Actuator,Ideal Loads Air System,Air Mass Flow Rate,WEST ZONE IDEAL LOADS" in seen["csv"]
    assert any(e.what == "InternalVariable" and e.name == "Zone Air Volume" for e in seen["data"])
    assert sorted(seen["zones"]) == ["East Zone", "West Zone"]
    assert seen["area"] == pytest.approx(25.0)
    assert seen["kind"] == 3  # weather-file run period (sizing off)
    assert seen["t_handle"] >= 0 and seen["bad_handle"] == -1 and seen["actuator"] >= 0
