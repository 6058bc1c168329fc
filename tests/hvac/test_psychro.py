import numpy as np
import psychrolib
import pytest

from vavlab.hvac import psychro

psychrolib.SetUnitSystem(psychrolib.SI)


def test_saturation_humidity_ratio_matches_ashrae_table():
    # ASHRAE HoF 2017 ch. 1 Table 3: p_ws = 2.3392 kPa at 20 °C, 0.9353 kPa at 6 °C; ideal-gas
    # W_s = 0.621945 p_ws / (p − p_ws): 0.014698 and 0.0057945 kg/kg (table rounding: 1e-3).
    assert psychro.sat_humidity_ratio(20.0, 101325.0) == pytest.approx(0.014698, rel=1e-3)
    assert psychro.sat_humidity_ratio(6.0, 101325.0) == pytest.approx(0.0057945, rel=1e-3)


def test_enthalpy_and_inverses_match_psychrolib():
    for t, w in [(-5.0, 0.002), (12.0, 0.0085), (30.0, 0.0106), (45.0, 0.03)]:
        h = psychro.enthalpy(t, w)
        assert h == pytest.approx(psychrolib.GetMoistAirEnthalpy(t, w), rel=1e-12)
        assert psychro.temperature_from_enthalpy(h, w) == pytest.approx(t, abs=1e-10)
        assert psychro.humidity_ratio_from_enthalpy(h, t) == pytest.approx(w, abs=1e-12)
        # cp is dh/dt at constant w (finite difference, 1e-6 relative)
        dh = (psychro.enthalpy(t + 1e-3, w) - psychro.enthalpy(t - 1e-3, w)) / 2e-3
        assert psychro.cp_moist_air(w) == pytest.approx(dh, rel=1e-6)


def test_saturation_temperature_inverse():
    for t in np.linspace(-5.0, 45.0, 21):
        h = psychro.sat_air_enthalpy(t, 99000.0)
        assert h == pytest.approx(psychrolib.GetSatAirEnthalpy(t, 99000.0), rel=1e-12)
        assert psychro.sat_temperature_from_enthalpy(h, 99000.0) == pytest.approx(t, abs=1e-4)


def test_rh_dew_point_density_and_vectorisation():
    w = psychro.humidity_ratio_from_rh(30.0, 0.4, 101325.0)
    assert w == pytest.approx(psychrolib.GetHumRatioFromRelHum(30.0, 0.4, 101325.0))
    assert psychro.dew_point(30.0, w, 101325.0) == pytest.approx(psychrolib.GetTDewPointFromHumRatio(30.0, w, 101325.0))
    assert psychro.humidity_ratio_from_dew_point(15.0, 101325.0) == pytest.approx(
        psychro.sat_humidity_ratio(15.0, 101325.0), rel=1e-9
    )
    assert psychro.relative_humidity(30.0, w, 101325.0) == pytest.approx(0.4, rel=1e-9)
    # dry air at 20 °C and 101.325 kPa: ρ = p/(R T) = 1.204 kg/m³
    assert psychro.density(20.0, 0.0, 101325.0) == pytest.approx(1.2041, rel=1e-3)
    arr = psychro.sat_humidity_ratio(np.array([6.0, 20.0]), 101325.0)
    assert arr.shape == (2,) and arr[1] == pytest.approx(0.014698, rel=1e-3)
    assert psychro.enthalpy(np.array([10.0, 20.0]), np.array([0.005, 0.01])).shape == (2,)


def test_hot_path_saturation_is_bit_identical_to_psychrolib():
    # psychro._sat_hum_ratio re-writes psychrolib's SI expressions for the plant's hot path; it
    # must give exactly psychrolib.GetSatHumRatio (both branches of the triple point, the
    # MIN_HUM_RATIO floor near the range ends, and low / high pressures).
    import math

    temps = np.concatenate([np.linspace(-100.0, 200.0, 3001), [0.0, 0.01, 0.0100001, -0.01, 6.7, 12.345678]])
    for p in (50000.0, 99000.0, 101325.0, 120000.0):
        for t in temps.tolist():
            if psychrolib.GetSatVapPres(t) >= p:
                continue  # boiling: both give a negative or infinite ratio, not a plant state
            assert psychro._sat_hum_ratio(t, p) == psychrolib.GetSatHumRatio(t, p), (t, p)
    assert math.isnan(psychro._sat_hum_ratio(math.nan, 101325.0))
    assert math.isnan(psychrolib.GetSatHumRatio(math.nan, 101325.0))
    for bad in (-100.5, 200.5):
        with pytest.raises(ValueError, match="range"):
            psychro._sat_hum_ratio(bad, 101325.0)
