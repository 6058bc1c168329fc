"""Plain EnergyPlus runs through the C API and the errors they raise."""

from __future__ import annotations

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
    with pytest.raises(RuntimeError, match="deleted"):
        s.hour()
