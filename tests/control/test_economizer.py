"""Economizer high limit by climate zone (ASHRAE 90.1 Table 6.5.1.1.3), values by hand."""

from __future__ import annotations

import math

import pytest

from vavlab.control.economizer import (
    FIXED_ENTHALPY_LIMIT,
    HighLimit,
    HighLimitSwitch,
    high_limit_for_climate,
)
from vavlab.errors import ConfigError
from vavlab.hvac.psychro import enthalpy


def test_table_choice_per_zone():
    assert high_limit_for_climate("2A").kind == "fixed-enthalpy"
    assert high_limit_for_climate("4A").kind == "fixed-enthalpy"
    chicago = high_limit_for_climate("5A")
    assert chicago.kind == "fixed-dry-bulb" and chicago.drybulb_limit == pytest.approx(21.111, abs=1e-3)
    for zone in ("3C", "5B", "4C", "7", "8", "2B"):
        assert high_limit_for_climate(zone).kind == "differential-dry-bulb"
    # a fixed dry-bulb chosen by the user takes the table's set point: 75 / 70 / 65 °F
    assert high_limit_for_climate("3C", "fixed-dry-bulb").drybulb_limit == pytest.approx(23.889, abs=1e-3)
    assert high_limit_for_climate("2A", "fixed-dry-bulb").drybulb_limit == pytest.approx(18.333, abs=1e-3)
    with pytest.raises(ConfigError, match="not known"):
        high_limit_for_climate("5A", "enthalpy")


def test_enthalpy_limit_is_28_btu_per_lb_on_the_si_datum():
    # 80 °F (26.67 °C) at W = 0.00801 kg/kg: 0.240*80 + W*(1061 + 0.444*80) = 28.0 Btu/lb
    w = 0.00801
    assert 0.240 * 80 + w * (1061 + 0.444 * 80) == pytest.approx(28.0, abs=0.05)
    assert float(enthalpy((80 - 32) / 1.8, w)) == pytest.approx(FIXED_ENTHALPY_LIMIT, abs=150)
    assert FIXED_ENTHALPY_LIMIT == pytest.approx(47_244, abs=1)


def test_differential_dry_bulb_break_points_and_hysteresis():
    s = HighLimitSwitch(HighLimit("differential-dry-bulb"))
    assert not s.update(20.0, 0.008, 20.5)  # inside the band at start: off (library default)
    assert s.update(20.0, 0.008, 21.01)  # 1.01 K below the return: on
    assert s.update(20.9, 0.008, 21.0)  # 0.1 K below: stays on
    assert s.update(21.0, 0.008, 21.0)  # equal: stays on
    assert not s.update(21.01, 0.008, 21.0)  # above the return: off
    assert not s.update(20.5, 0.008, 21.0)  # 0.5 K below: stays off
    assert s.update(19.9, 0.008, 21.0)


def test_fixed_dry_bulb_break_points_and_hysteresis():
    s = HighLimitSwitch(high_limit_for_climate("5A"), 0.0, 1.0, allowed_at_start=True)
    t = (70 - 32) / 1.8
    assert s.update(t - 0.5, 0.008, 30.0)  # inside the band at start: on (G36)
    assert not s.update(t + 0.01, 0.008, 30.0)
    assert not s.update(t - 0.99, 0.008, 30.0)
    assert s.update(t - 1.01, 0.008, 30.0)
    # the return temperature plays no part
    assert s.update(t - 1.5, 0.008, 0.0)


def test_fixed_enthalpy_break_points_and_hysteresis():
    s = HighLimitSwitch(high_limit_for_climate("2A"), allowed_at_start=True)
    t = 22.0
    w_at = (FIXED_ENTHALPY_LIMIT - 1006 * t) / (2_501_000 + 1860 * t)  # h(t, w_at) = the limit
    assert s.update(t, w_at - 1e-5, 30.0)  # just below the enthalpy limit
    assert not s.update(t, w_at + 1e-5, 30.0)  # just above: off although dry-bulb is fine
    dw = 1000.0 / (2_501_000 + 1860 * t)  # 1 kJ/kg in humidity ratio
    assert not s.update(t, w_at - 0.9 * dw, 30.0)  # within 1 kJ/kg: stays off
    assert s.update(t, w_at - 1.1 * dw, 30.0)
    # dry air above 75 °F: off by the dry-bulb part
    t_db = (75 - 32) / 1.8
    assert not s.update(t_db + 0.01, 0.002, 30.0)
    assert math.isclose(high_limit_for_climate("2A").drybulb_limit, t_db)


def test_high_limit_validates():
    with pytest.raises(ConfigError, match="finite dry-bulb"):
        HighLimit("fixed-dry-bulb")
    with pytest.raises(ConfigError, match="must be one of"):
        HighLimit("wet-bulb", 20.0)


def test_sizing_raises_a_box_to_its_ventilation_minimum():
    from vavlab.control.a2006 import ASHRAE2006Controller
    from vavlab.control.g36 import Guideline36Controller
    from vavlab.hvac.sizing import size_plant

    # zone b: 100 m², loads need 0.02 kg/s; V_oz = (2.5e-3*0.05 + 0.3e-3)*100/0.8 = 0.053125 m³/s
    d = size_plant(["a", "b"], [50.0, 100.0], [150.0, 300.0], zone_design_mass_flow=[0.5, 0.02])
    assert d.zone_min_oa[1] == pytest.approx(0.053125)
    assert d.zone_design_mass_flow[0] == 0.5  # above its minimum: unchanged
    assert d.zone_design_mass_flow[1] == pytest.approx(1.2 * 0.053125)  # 0.06375 kg/s
    assert d.fan_nominal_mass_flow == pytest.approx(0.7 * (0.5 + 0.06375))
    c = ASHRAE2006Controller()
    c.reset(d, 60.0)  # 1.5 V_oz / V_nom = 1.5: the box minimum is held at its design flow
    assert c.ratio_min[1] == 1.0
    assert c.ratio_min[0] == pytest.approx(max(1.5 * 0.0265625 / (0.5 / 1.2), 0.15))
    g = Guideline36Controller()
    g.reset(d, 60.0)
    assert g.zones[1].v_min == pytest.approx(0.053125)
