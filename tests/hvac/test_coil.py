import numpy as np
import psychrolib
import pytest

from vavlab.hvac.coil import coil_performance, size_coil

from .coil_reference import hand_coil

psychrolib.SetUnitSystem(psychrolib.SI)
M_AIR = 1.6466893  # fan nominal [kg/s]
M_W = 1.5441255  # design water [kg/s]
DUTY = 1.3 * M_AIR * 1006.0 * 18.0  # 38.76 kW


@pytest.fixture(scope="module")
def coil():
    return size_coil(DUTY, M_AIR, M_W, 6.0)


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


#: Operating points (T_air,in °C, w_in kg/kg, ṁ_air kg/s, T_water,in °C, ṁ_water kg/s): the design
#: point, part-load air and water flows, hot-humid and mild-dry air, warm water, a dry coil
#: and one whose dry leaving state would be fog.
POINTS = [
    (30.0, 0.0106, M_AIR, 6.0, M_W),  # design, wet
    (26.0, 0.0047, 1.2, 6.0, 1.0),  # dew point 3 °C: dry
    (27.0, 0.0120, 0.9, 7.0, 0.6),  # humid, part load: wet
    (24.0, 0.0095, 0.5, 8.0, 0.3),  # low flows: wet
    (33.0, 0.0160, 1.4, 5.0, 1.2),  # hot and humid: wet
    (22.0, 0.0080, 0.35, 10.0, 0.15),  # minimum flows, warm water: dry
    (28.0, 0.0070, 1.0, 6.0, 0.4),  # dry at part water flow
    (25.0, 0.0105, 1.6, 12.0, 1.5),  # dry analysis wins, its leaving state is fog
]


@pytest.mark.parametrize("t_in,w_in,m_a,t_w,m_w", POINTS)
def test_leaving_state_against_a_hand_calculation(coil, t_in, w_in, m_a, t_w, m_w):
    """The coil against an independent ε-NTU / bypass-factor calculation (tests/hvac/coil_reference.py).

    Conductances by hand: UA ∝ ṁ^0.8 (air) and ṁ^0.85 (water) from the sized design values.
    Tolerances: duty 0.1 %, leaving air 0.02 K and 2e-5 kg/kg, leaving water 0.02 K (measured:
    5e-5, 3e-4 K, 1e-7, 1e-3 K).
    """
    ua_a = coil.ua_air_design * (m_a / M_AIR) ** 0.8
    ua_w = coil.ua_water_design * (m_w / M_W) ** 0.85
    ref = hand_coil(t_in, w_in, m_a, t_w, m_w, ua_a, ua_w)
    r = coil.solve(t_in, w_in, m_a, t_w, m_w)
    assert r.wet == ref.wet
    assert r.total == pytest.approx(ref.total, rel=1e-3)
    assert r.air_temperature_out == pytest.approx(ref.t_out, abs=0.02)
    assert r.air_humidity_ratio_out == pytest.approx(ref.w_out, abs=2e-5)
    assert r.water_temperature_out == pytest.approx(ref.t_water_out, abs=0.02)
    if ref.wet:
        # bypass-factor line: the leaving state between entering air and apparatus dew point
        assert ref.apparatus_dew_point < r.air_temperature_out < t_in
        assert (r.air_temperature_out - ref.apparatus_dew_point) / (t_in - ref.apparatus_dew_point) == pytest.approx(
            ref.bypass_factor, abs=2e-3
        )
        assert r.latent > 0.0


@pytest.mark.parametrize("t_in,w_in", [(30.0, 0.0106), (26.0, 0.0047), (24.0, 0.012), (35.0, 0.018)])
def test_monotonicity_and_no_humidification(coil, t_in, w_in):
    duties = []
    for m_w in (0.1, 0.4, 0.8, 1.54):
        r = coil.solve(t_in, w_in, 1.3, 7.0, m_w)
        assert r.air_humidity_ratio_out <= psychrolib.GetSatHumRatio(r.air_temperature_out, 101325.0) + 1e-12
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
