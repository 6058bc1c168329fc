import re

import numpy as np
import pytest

from vavlab.hvac.fan import (
    DEFAULT_CURVE,
    Fan,
    FanCurve,
    FanDrive,
    drive_power,
    fan_efficiency,
    fan_heat_temperature_rise,
    fan_power,
    fan_pressure_rise,
    fan_speed_for_pressure,
)

V_NOM = 1.372
DP_D = 802.0


def test_design_point_and_curve_shape():
    assert fan_pressure_rise(V_NOM, 1.0, V_NOM, DP_D) == pytest.approx(802.0, rel=1e-12)
    # shut-off head 1.4 x design, falling monotonically and steeper beyond nominal
    assert fan_pressure_rise(0.0, 1.0, V_NOM, DP_D) == pytest.approx(1.4 * 802.0)
    v = np.linspace(0, 2 * V_NOM, 50)
    slope = np.diff(fan_pressure_rise(v, 1.0, V_NOM, DP_D))
    assert np.all(slope < 0) and np.all(np.diff(slope) < 0)
    # peak efficiency at the best-efficiency point (nominal flow at full speed)
    assert fan_efficiency(V_NOM, 1.0, V_NOM) == pytest.approx(DEFAULT_CURVE.eta_max)
    assert fan_efficiency(0.5 * V_NOM, 1.0, V_NOM) < DEFAULT_CURVE.eta_max
    # design power by hand: 1.372 * 802 / 0.68 = 1618.2 W
    assert fan_power(V_NOM, 1.0, V_NOM, DP_D) == pytest.approx(1.372 * 802 / 0.68, rel=1e-12)


def test_power_equals_flow_times_pressure_over_efficiency():
    for v, n in [(0.3, 0.5), (1.0, 0.9), (1.6, 1.0)]:
        p = fan_power(v, n, V_NOM, DP_D)
        assert p == pytest.approx(v * fan_pressure_rise(v, n, V_NOM, DP_D) / fan_efficiency(v, n, V_NOM), rel=1e-12)
    # finite at shut-off: N V_nom dp0 / (2 eta_max)
    assert fan_power(0.0, 1.0, V_NOM, DP_D) == pytest.approx(V_NOM * 1.4 * 802 / (2 * 0.68))


@pytest.mark.parametrize("r_sys", [100.0, 300.0, 900.0])
def test_affinity_laws_on_a_system_curve(r_sys):
    # Operating point on dp = R V²: (R − c2) V² − c1 N V − c0 N² = 0, solved independently.
    fan = Fan(V_NOM, DP_D)

    def point(n):
        a, b, c = r_sys - fan.c2, -fan.c1 * n, -fan.c0 * n * n
        v = (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)
        dp = fan.pressure_rise(v, n)
        return v, dp, fan.efficiency_power(v, n)[1]

    v1, dp1, p1 = point(1.0)
    assert dp1 == pytest.approx(r_sys * v1 * v1, rel=1e-12)
    for n in (0.3, 0.55, 0.8):
        v, dp, p = point(n)
        assert v / v1 == pytest.approx(n, rel=1e-9)
        assert dp / dp1 == pytest.approx(n**2, rel=1e-9)
        assert p / p1 == pytest.approx(n**3, rel=1e-9)


def test_speed_inverse_and_heat():
    n = fan_speed_for_pressure(0.8, 500.0, V_NOM, DP_D)
    assert fan_pressure_rise(0.8, n, V_NOM, DP_D) == pytest.approx(500.0, rel=1e-12)
    fan = Fan(V_NOM, DP_D)
    assert fan.speed_for(0.8, 500.0) == pytest.approx(n, rel=1e-12)
    # 1618 W into 1.647 kg/s of air at cp 1025 J/kgK: 0.959 K
    assert fan_heat_temperature_rise(1618.2, 1.647, 1025.0) == pytest.approx(0.9586, rel=1e-3)


def test_bad_curves_and_fans_rejected():
    with pytest.raises(ValueError, match="design point"):
        FanCurve(s0=1.5, s1=-0.1, s2=-0.3)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "fan curve must fall monotonically with flow: need s0 > 0, s1 <= 0, s2 < 0; got s0=0.9, s1=0.2, s2=-0.1"
        ),
    ):
        FanCurve(s0=0.9, s1=0.2, s2=-0.1)
    with pytest.raises(ValueError, match=re.escape("fan min_speed must be in (0, 1], got 0.0")):
        Fan(V_NOM, DP_D, min_speed=0.0)


# Shaft-load fraction -> (normalised motor efficiency, VFD efficiency), evaluated by hand from the
# EnergyPlus I/O Reference Curve:RectangularHyperbola2 examples MotorPartLoad and VFDPartLoad
# (y = c1 x/(c2 + x) + c3 x); the VFD input x is the motor input / (motor rated / 0.865).
PUBLISHED_PART_LOAD = {
    1.0: (0.99366, 0.96636),
    0.5: (0.98881, 0.95497),
    0.25: (0.92464, 0.93215),
    0.1: (0.74803, 0.88381),
}


@pytest.mark.parametrize("fraction", sorted(PUBLISHED_PART_LOAD))
def test_electric_power_follows_published_part_load_curves(fraction):
    rated = 1618.437
    motor, vfd = PUBLISHED_PART_LOAD[fraction]
    shaft = fraction * rated
    elec, to_air = drive_power(shaft, rated)
    assert elec == pytest.approx(shaft / (0.865 * motor * vfd), rel=2e-5)
    # motor in the air stream (default): shaft + motor losses heat the air, VFD losses do not
    assert to_air == pytest.approx(shaft / (0.865 * motor), rel=2e-5)
    assert shaft < to_air < elec
    # motor outside the air stream: only the shaft power reaches the air
    assert drive_power(shaft, rated, FanDrive(motor_in_airstream_fraction=0.0))[1] == pytest.approx(shaft, rel=1e-12)


def test_part_load_chain_loses_more_at_low_load():
    fan = Fan(V_NOM, DP_D)
    # design: impeller 0.68 x motor 0.865 x 0.99366 x VFD 0.96636
    eta_d, _, shaft_d, _ = fan.electric_power(V_NOM, 1.0)
    assert shaft_d == pytest.approx(V_NOM * DP_D / 0.68, rel=1e-9)
    assert eta_d == pytest.approx(0.68 * 0.865 * 0.99366 * 0.96636, rel=1e-4)
    # 30 % flow at 30 % speed: shaft power 2.7 % of design, electric / shaft > 2
    eta, p, shaft, _ = fan.electric_power(0.3 * V_NOM, 0.3)
    assert shaft == pytest.approx(0.027 * shaft_d, rel=1e-9)
    assert p / shaft > 2.0 and eta < 0.5 * eta_d
    assert drive_power(0.0, 1000.0) == (0.0, 0.0)
    with pytest.raises(ValueError, match="motor_max_efficiency"):
        FanDrive(motor_max_efficiency=1.2)
