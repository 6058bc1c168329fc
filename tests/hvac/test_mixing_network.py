import math
import re

import numpy as np
import psychrolib
import pytest

from vavlab.hvac.mixing import mix_air, parallel_paths, size_mixing_box
from vavlab.hvac.network import illinois, size_network

psychrolib.SetUnitSystem(psychrolib.SI)
V_NOM = 1.6466893 / 1.2
# small office zone design flows [m³/s] (system.md §5 / 1.2 kg/m³)
V_ZONE = [0.60861 / 1.2, 0.46136 / 1.2, 0.41054 / 1.2, 0.46136 / 1.2, 0.41054 / 1.2]


def test_mixing_balances():
    t, w = mix_air(0.3, 32.0, 0.015, 0.9, 24.0, 0.009)
    assert w == pytest.approx((0.3 * 0.015 + 0.9 * 0.009) / 1.2, rel=1e-12)
    h = (0.3 * psychrolib.GetMoistAirEnthalpy(32.0, 0.015) + 0.9 * psychrolib.GetMoistAirEnthalpy(24.0, 0.009)) / 1.2
    assert psychrolib.GetMoistAirEnthalpy(t, w) == pytest.approx(h, rel=1e-12)
    assert 24.0 < t < 32.0


def test_parallel_paths_hand_values():
    frac, r_eq = parallel_paths(100.0, 100.0)
    assert frac == pytest.approx(0.5) and r_eq == pytest.approx(25.0)
    frac, _ = parallel_paths(100.0, 400.0)  # c = 0.1 and 0.05 -> 2/3
    assert frac == pytest.approx(2.0 / 3.0)


def test_mixing_box_oa_flow_smooth_and_reaches_minimum_oa():
    box = size_mixing_box(V_NOM)
    # one path fully open (other closed) takes 40 Pa at nominal flow, within leakage
    frac, r = box.split(1.0, 0.0)
    assert frac == pytest.approx(1.0, abs=1e-3)
    assert r * V_NOM**2 == pytest.approx(40.0, rel=1e-3)
    # both fully open: 40 / 4 = 10 Pa
    assert box.split(1.0, 1.0)[1] * V_NOM**2 == pytest.approx(10.0, rel=1e-9)
    y = np.linspace(0.0, 1.0, 1001)
    f = np.array([box.split(v, 1.0 - v)[0] for v in y])
    assert f[0] < 1e-3 and f[-1] > 0.999
    assert np.all(np.diff(f) > 0)  # strictly increasing in the OA position (A2006 coupling)
    assert np.max(np.diff(f)) < 0.01  # no jumps: <1 % OA fraction per 0.001 of position
    # design minimum OA 0.264 m³/s at nominal flow: fraction 0.192 is inside the range
    assert f.min() < 0.264 / V_NOM < f.max()


def test_illinois_root():
    x = illinois(lambda v: v**3 - 2.0, 0.0, -2.0, 2.0, 6.0, xtol=1e-12)
    assert x == pytest.approx(2 ** (1 / 3), rel=1e-10)
    with pytest.raises(ValueError, match=re.escape("root not bracketed: f(1.0)=1.0, f(2.0)=2.0")):
        illinois(lambda v: v, 1.0, 1.0, 2.0, 2.0)


@pytest.fixture(scope="module")
def net():
    return size_network(V_ZONE, V_NOM, 802.0, 0.1, 410.0)


def test_network_sizing_design_point(net):
    # fan: 802 Pa at nominal flow and full speed
    assert net.fan.pressure_rise(V_NOM, 1.0) == pytest.approx(802.0)
    # upstream (filter + coils) 352 Pa at nominal; + 40 Pa mixing box = 802 − 410
    assert net.r_upstream * V_NOM**2 == pytest.approx(352.0)
    # each branch passes its design flow at 410 Pa fully open
    flows = net.branch_flows(410.0, [10.0] * 5)
    assert np.allclose(flows, V_ZONE, rtol=1e-12)
    # whole network at the design condition: 410 Pa, full speed, nominal flow through the fan
    r_mix = 40.0 / V_NOM**2
    v_set = [v * V_NOM / sum(V_ZONE) for v in V_ZONE]
    sol = net.solve(410.0, v_set, r_mix)
    assert sol.duct_static_pressure == pytest.approx(410.0)
    assert sol.fan_speed == pytest.approx(1.0, rel=1e-9)
    assert sol.total_flow == pytest.approx(V_NOM)
    assert sol.fan_shaft_power == pytest.approx(V_NOM * 802.0 / 0.68, rel=1e-9)
    # electric: shaft / (0.865 x MotorPartLoad(1) = 0.99366) / VFDPartLoad(1) = 0.96636 (hand
    # evaluation of the EnergyPlus example curves)
    assert sol.fan_power == pytest.approx(V_NOM * 802.0 / 0.68 / (0.865 * 0.99366 * 0.96636), rel=1e-4)
    assert sol.fan_efficiency == pytest.approx(V_NOM * 802.0 / sol.fan_power, rel=1e-9)


def _consistent(net, sol, r_mix):
    # fan curve minus upstream drop equals the discharge pressure; branch equations hold
    assert net.fan.pressure_rise(sol.total_flow, sol.fan_speed) - (
        r_mix + net.r_upstream
    ) * sol.total_flow**2 == pytest.approx(sol.duct_static_pressure, abs=1e-3)
    assert sum(sol.branch_flow) == pytest.approx(sol.total_flow, rel=1e-12)
    for v, y, dam, rd in zip(sol.branch_flow, sol.damper_position, net.dampers, net.r_duct):
        assert (dam.resistance(y) + rd) * v * v == pytest.approx(sol.duct_static_pressure, rel=1e-6)


def test_lower_static_pressure_opens_dampers_and_saves_fan_power(net):
    r_mix = 40.0 / V_NOM**2
    v_set = [0.5 * v for v in V_ZONE]
    lo = net.solve(150.0, v_set, r_mix)
    hi = net.solve(400.0, v_set, r_mix)
    for sol, p in ((lo, 150.0), (hi, 400.0)):
        assert sol.duct_static_pressure == pytest.approx(p)
        assert np.allclose(sol.branch_flow, v_set, rtol=1e-12)  # same flows delivered
        _consistent(net, sol, r_mix)
    assert all(a > b for a, b in zip(lo.damper_position, hi.damper_position))
    assert lo.fan_power < 0.7 * hi.fan_power  # 538 W vs 918 W here
    assert lo.fan_speed < hi.fan_speed


def test_fan_saturates_at_full_speed(net):
    r_mix = 40.0 / V_NOM**2
    sol = net.solve(410.0, list(V_ZONE), r_mix)  # all zones at design: more than the fan
    assert sol.fan_speed == 1.0
    assert sol.duct_static_pressure < 410.0
    assert all(y == 1.0 for y in sol.damper_position)  # dampers saturate open
    assert all(v < vs for v, vs in zip(sol.branch_flow, V_ZONE))
    _consistent(net, sol, r_mix)


def test_fan_at_minimum_speed_throttles_dampers(net):
    r_mix = 40.0 / V_NOM**2
    v_set = [0.05 * v for v in V_ZONE]
    sol = net.solve(2.0, v_set, r_mix)  # setpoint below what 10 % speed gives
    assert sol.fan_speed == pytest.approx(0.1)
    assert sol.duct_static_pressure > 2.0
    assert np.allclose(sol.branch_flow, v_set, rtol=1e-9)
    _consistent(net, sol, r_mix)
    # a damper that saturates open passes less than its setpoint; the others still track
    v_set2 = [0.9 * V_ZONE[0]] + [0.2 * v for v in V_ZONE[1:]]
    sol2 = net.solve(150.0, v_set2, r_mix)
    assert sol2.damper_position[0] == 1.0
    assert sol2.branch_flow[0] == pytest.approx(V_ZONE[0] * math.sqrt(150.0 / 410.0))
    assert np.allclose(sol2.branch_flow[1:], v_set2[1:], rtol=1e-12)
    _consistent(net, sol2, r_mix)
    # zero setpoints: leakage only, dampers closed
    sol3 = net.solve(300.0, [0.0] * 5, r_mix)
    assert all(y == 0.0 for y in sol3.damper_position)
    assert sol3.total_flow < 1e-3


def test_network_rejects_bad_sizing():
    with pytest.raises(
        ValueError,
        match=re.escape(
            "design static pressure 700.0 Pa leaves 102.0 Pa upstream of the fan, "
            "less than mixing box + filter 165.0 Pa"
        ),
    ):
        size_network(V_ZONE, V_NOM, 802.0, 0.1, 700.0)
    with pytest.raises(ValueError, match="zone design flows"):
        size_network([0.1, 0.0], V_NOM)
