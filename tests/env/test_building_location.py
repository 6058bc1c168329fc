"""The generated model is located by the run's weather file (issue 15, item 8)."""

from __future__ import annotations

import pytest

from vavlab.building.small_office import epw_location
from vavlab.energyplus.install import default_weather_path
from vavlab.env.run import prepare_building
from vavlab.spec import RunSpec


def _site_location(text: str) -> list[str]:
    start = text.index("Site:Location,")
    return [f.split("!")[0].strip().rstrip(",;") for f in text[start:].split(";")[0].splitlines()[1:]]


def test_generated_model_takes_its_site_location_from_the_weather_file(tmp_path):
    tampa = default_weather_path().parent / "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"
    if not tampa.is_file():
        pytest.skip(f"{tampa} not in this EnergyPlus install")
    model = prepare_building(RunSpec(weather=str(tampa), start="07-03", end="07-03"), tmp_path, epw=tampa)
    fields = _site_location(model.source.read_text())
    name, lat, lon, tz, elev = epw_location(tampa)
    assert fields[0] == name and "tampa" in name.lower()
    # the EPW header's latitude 27.96 N, longitude 82.53 W, UTC-5 (the file's LOCATION line)
    assert float(fields[1]) == pytest.approx(27.96, abs=0.01)
    assert float(fields[2]) == pytest.approx(-82.53, abs=0.01)
    assert float(fields[3]) == -5.0


def test_chicago_run_writes_the_same_model_as_before(tmp_path):
    """Passing the default weather file changes nothing: the golden July results stay bit-identical."""
    spec = RunSpec(start="07-03", end="07-03")
    with_epw = prepare_building(spec, tmp_path / "a", epw=default_weather_path()).source.read_text()
    default = prepare_building(spec, tmp_path / "b").source.read_text()
    assert with_epw == default
    assert "chicago" in _site_location(with_epw)[0].lower()
