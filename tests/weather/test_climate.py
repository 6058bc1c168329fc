"""Climate zone of the shipped TMY3 files: the .stat line, the computed fallback, the override.

Published zones (ASHRAE 169 / DOE climate zone map, the cities of the DOE prototype set):
Chicago 5A, Tampa 2A, San Francisco 3C, Golden/Denver 5B, Sterling (Washington Dulles) 4A.
"""

from __future__ import annotations

import shutil

import pytest

from vavlab.energyplus.install import weather_dir
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec, parse_climate_zone
from vavlab.weather import read_epw
from vavlab.weather.climate import climate_zone_for_weather, climate_zone_from_epw, climate_zone_from_stat, thermal_zone

PUBLISHED = {"Chicago": "5A", "Tampa": "2A", "San.Francisco": "3C", "Golden": "5B", "Sterling": "4A"}


def _epw(city):
    found = sorted(weather_dir().glob(f"*{city}*.epw"))
    if not found:
        pytest.skip(f"no {city} weather file in the EnergyPlus install")
    return found[0]


@pytest.mark.parametrize("city", sorted(PUBLISHED))
def test_stat_zone_is_the_published_zone(city):
    epw = _epw(city)
    text = epw.with_suffix(".stat").read_text(encoding="latin-1")
    assert f'Climate type "{PUBLISHED[city]}" (ASHRAE Standard 196-2006 Climate Zone)' in text
    assert climate_zone_from_stat(epw.with_suffix(".stat")) == PUBLISHED[city]
    cz = climate_zone_for_weather(read_epw(epw))
    assert (cz.zone, cz.source) == (PUBLISHED[city], "stat")


def test_computed_fallback_without_stat(tmp_path):
    src = _epw("Chicago")
    epw = tmp_path / src.name
    shutil.copy(src, epw)  # no .stat beside it
    cz = climate_zone_for_weather(read_epw(epw))
    assert (cz.zone, cz.source) == ("5A", "computed")
    # the .stat file's own degree days for O'Hare TMY3: HDD18 ~3400, CDD10 ~1700 (3000 < HDD18 <= 4000)
    assert "HDD18 3430" in cz.detail and "CDD10 1743" in cz.detail
    for city, zone in (("Tampa", "2A"), ("Sterling", "4A"), ("San.Francisco", "3C")):
        assert climate_zone_from_epw(read_epw(_epw(city))).zone == zone


def test_thermal_criteria_break_points():
    assert thermal_zone(0, 6001) == 0 and thermal_zone(0, 6000) == 1
    assert thermal_zone(0, 5000) == 2 and thermal_zone(0, 3500) == 3
    assert thermal_zone(2000, 3000) == 3 and thermal_zone(2001, 3000) == 4
    assert thermal_zone(3000, 100) == 4 and thermal_zone(3001, 100) == 5
    assert thermal_zone(4001, 100) == 6 and thermal_zone(5001, 100) == 7 and thermal_zone(7001, 0) == 8


def test_user_zone_overrides_and_bad_zones_fail():
    cz = climate_zone_for_weather(read_epw(_epw("Chicago")), "2a")
    assert (cz.zone, cz.source) == ("2A", "user")
    assert parse_climate_zone("7A") == "7"
    for bad in ("9A", "0C", "5D", ""):
        with pytest.raises(ConfigError, match="not an ASHRAE 169 zone"):
            parse_climate_zone(bad)
    with pytest.raises(ConfigError, match="not an ASHRAE 169 zone"):
        RunSpec(climate_zone="5X")
    with pytest.raises(ConfigError, match="economizer_high_limit must be one of"):
        RunSpec(economizer_high_limit="enthalpy")
    spec = RunSpec(climate_zone="5a", economizer_high_limit="fixed-enthalpy")
    assert RunSpec.from_dict(spec.to_dict()) == spec and spec.climate_zone == "5A"
    assert "climate_zone" not in RunSpec().to_dict()  # default specs hash as before
