import numpy as np
import psychrolib
import pytest

from vavlab.hvac.coil import CP_WATER, coil_performance, size_coil

psychrolib.SetUnitSystem(psychrolib.SI)
M_AIR = 1.6466893  # fan nominal [kg/s]
M_W = 1.5441255  # design water [kg/s]
DUTY = 1.3 * M_AIR * 1006.0 * 18.0  # 38.76 kW


@pytest.fixture(scope="module")
def coil():
    return size_coil(DUTY, M_AIR, M_W, 6.0)


def _air_side(t_in, w_in, m, r):
    return m * (psychrolib.GetMoistAirEnthalpy(t_in, w_in)
                - psychrolib.GetMoistAirEnthalpy(r.air_temperature_out, r.air_humidity_ratio_out))


def test_design_duty_and_leaving_conditions(coil):
    w_in = psychrolib.GetHumRatioFromRelHum(30.0, 0.40, 101325.0)
    r = coil.solve(30.0, w_in, M_AIR, 6.0, M_W)
    assert r.total == pytest.approx(38.8e3, rel=0.10)  # brief: ±10 %
    assert r.wet and r.latent > 0
    # Buildings sizing intent: air 30 -> ~12 °C, water 6 -> ~12 °C (±1 K)
    assert r.air_temperature_out == pytest.approx(12.0, abs=1.0)
    assert r.water_temperature_out == pytest.approx(12.0, abs=1.0)
    assert r.air_humidity_ratio_out <= psychrolib.GetSatHumRatio(r.air_temperature_out, 101325.0)


def test_dry_coil_when_surface_above_dew_point(coil):
    # inlet dew point 3.2 °C (w = 0.0047) below the 6 °C water: no condensation anywhere
    r = coil.solve(26.0, 0.0047, 1.2, 6.0, 1.0)
    assert not r.wet and r.latent == 0.0 and r.total > 0
    assert r.air_humidity_ratio_out == 0.0047
    assert r.sensible == pytest.approx(r.total)


@pytest.mark.parametrize("t_in,w_in", [(30.0, 0.0106), (26.0, 0.0047), (24.0, 0.012),
                                       (35.0, 0.018)])
def test_energy_balance_and_monotonicity(coil, t_in, w_in):
    duties = []
    for m_w in (0.1, 0.4, 0.8, 1.54):
        r = coil.solve(t_in, w_in, 1.3, 7.0, m_w)
        water = m_w * CP_WATER * (r.water_temperature_out - 7.0)
        assert _air_side(t_in, w_in, 1.3, r) == pytest.approx(water, rel=1e-3)  # 0.1 %
        assert r.sensible + r.latent == pytest.approx(r.total, rel=1e-12)
        assert r.air_humidity_ratio_out <= psychrolib.GetSatHumRatio(
            r.air_temperature_out, 101325.0) + 1e-12
        assert r.air_humidity_ratio_out <= w_in
        duties.append(r.total)
    assert np.all(np.diff(duties) > 0)  # more water, more duty
    by_t = [coil.solve(t_in, w_in, 1.3, t_w, 1.0).total for t_w in (4.0, 6.0, 9.0, 12.0)]
    assert np.all(np.diff(by_t) < 0)  # colder water, more duty


def test_no_flow_no_duty(coil):
    r = coil.solve(28.0, 0.01, 1.0, 6.0, 0.0)
    assert r.total == 0.0 and r.air_temperature_out == 28.0
    r = coil_performance(28.0, 0.01, 0.0, 6.0, 1.0, 1000.0, 1000.0)
    assert r.total == 0.0


def test_unreachable_design_duty():
    with pytest.raises(ValueError, match="not reachable"):
        size_coil(200e3, M_AIR, M_W, 6.0)
