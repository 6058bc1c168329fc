"""Zone design cooling loads and flows from EnergyPlus zone sizing on a design day."""

from __future__ import annotations

import shutil

import pytest
from building_testutils import REFERENCE_IDF

from shared_testutils import require_file
from vavlab.building import write_small_office
from vavlab.building.design_loads import DesignLoadError, zone_design_cooling
from vavlab.energyplus.install import default_weather_path

CP_AIR = 1006.0  # J/(kg K), dry air (ASHRAE Handbook—Fundamentals ch. 1)


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("design")
    src = write_small_office(tmp / "small_office.idf")
    return zone_design_cooling(src, default_weather_path(), tmp / "sizing")


def test_design_flow_is_the_peak_load_over_the_design_temperature_difference(generated):
    r = generated
    assert r.design_days == ("Chicago Ohare Intl Ap Ann Clg .4% Condns DB=>MWB",)
    dt = r.zone_temperature - r.supply_air_temperature
    for zone, q, v in zip(r.zones, r.peak_sensible_load_W, r.design_volume_flow_m3_s):
        # Hand: V = F · Q / (ρ c_p ΔT); EnergyPlus uses the moist-air density and c_p at the
        # design supply state (ρ ≈ 1.17–1.22 kg/m³ at 12 °C, 98–101 kPa): 5 % covers it.
        hand = r.sizing_factor * q / (1.2 * CP_AIR * dt)
        assert v == pytest.approx(hand, rel=0.05), zone
        assert 1000.0 < q < 10000.0, zone  # W; ~150 m² zones of ~25-35 W/m² at peak


def test_generated_office_loads_match_the_doe_reference_on_the_same_design_day(generated, tmp_path):
    """The generated model against the DOE model, both sized by EnergyPlus on one design day."""
    reference = require_file(REFERENCE_IDF, "DOE small office reference model")
    ref = zone_design_cooling(reference, default_weather_path(), tmp_path / "ref", design_days="weather")
    assert ref.zones == generated.zones
    for zone, q_gen, q_ref in zip(ref.zones, generated.peak_sensible_load_W, ref.peak_sensible_load_W):
        assert q_gen == pytest.approx(q_ref, rel=0.05), zone  # measured: 0.0 % perimeter, +4.0 % core
    assert sum(generated.peak_sensible_load_W) == pytest.approx(sum(ref.peak_sensible_load_W), rel=0.02)  # +0.8 %


def test_no_design_day_anywhere_is_a_clear_error(tmp_path):
    epw = tmp_path / "weather.epw"  # an EPW without its .ddy beside it
    shutil.copy(default_weather_path(), epw)
    src = write_small_office(tmp_path / "small_office.idf")
    with pytest.raises(
        DesignLoadError,
        match=r"no cooling design day: the model has no SummerDesignDay "
        r"and there is no design-day file .*weather\.ddy",
    ):
        zone_design_cooling(src, epw, tmp_path / "sizing")


def test_bad_design_conditions_are_refused(tmp_path):
    with pytest.raises(DesignLoadError, match=r"design supply air temperature 25.0 °C must be below"):
        zone_design_cooling("unused.idf", default_weather_path(), tmp_path, supply_air_temperature=25.0)


def test_coincident_fraction_by_hand(tmp_path):
    """max_t Σ zone flows / Σ zone peaks, per design day, the largest; peak rows ignored."""
    from vavlab.building.design_loads import coincident_fraction

    csv = tmp_path / "epluszsz.csv"
    head = [
        "Time",
        "EAST:DAY A:Des Cool Mass Flow [kg/s]",
        "EAST::Des Heat Mass Flow [kg/s]",
        "WEST:DAY A:Des Cool Mass Flow [kg/s]",
        "EAST:DAY B:Des Cool Mass Flow [kg/s]",
        "WEST:DAY B:Des Cool Mass Flow [kg/s]",
    ]
    rows = [
        ["10:00:00", 1.0, 9.0, 0.2, 0.5, 0.5],
        ["15:00:00", 0.4, 9.0, 1.0, 0.6, 0.7],
        ["Peak", 1.0, 9.0, 1.0, 0.6, 0.7],
    ]
    csv.write_text("\n".join(",".join(map(str, r)) for r in [head, *rows]) + "\n")
    # zone peaks over both days: EAST 1.0, WEST 1.0 -> 2.0; block: day A max(1.2, 1.4) = 1.4,
    # day B max(1.0, 1.3) = 1.3 -> 1.4 / 2.0 = 0.7
    assert coincident_fraction(csv, ("East", "West")) == pytest.approx(0.7)
    with pytest.raises(DesignLoadError, match="has no cooling flow for North"):
        coincident_fraction(csv, ("East", "North"))
