"""The fourth supervisory action (issue 17): a common zone cooling-setpoint offset.

Bounds and errors of the action space, the offset applied to A2006's VAV cooling loops only at
operating instants, the paper's three-action path untouched, and the fixed-offset baselines of
the composition root. (Closed-loop effects: tests/env/test_zone_offset_closed_loop.py.)
"""

from __future__ import annotations

import numpy as np
import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.hybrid import (
    ACTION_NAMES,
    HybridController,
    SupervisoryAction,
    SupervisoryActionSpace,
    actions_of_length,
    check_actions,
)
from vavlab.controllers import canonical_name, make_controller
from vavlab.errors import ConfigError


def test_paper_space_is_the_three_actions_and_extended_adds_the_offset(design):
    paper = SupervisoryActionSpace.for_design(design)
    ext = SupervisoryActionSpace.for_design(design, actions="extended")
    assert paper.names == ACTION_NAMES == ("swt", "damper", "valve")
    assert ext.names == ("swt", "damper", "valve", "zone_offset")
    # the paper's bounds are unchanged: SWT 4-15 °C (chiller curves), damper from the design
    # min-OA position, valve 0-1
    np.testing.assert_array_equal(paper.low, np.array([4.0, paper.min_oa_damper, 0.0], dtype=np.float32))
    np.testing.assert_array_equal(paper.high, np.array([15.0, 1.0, 1.0], dtype=np.float32))
    # extended: the same three, then the offset -1 to +1 K, symmetric around 24 °C (23-25 °C,
    # the comfort band's edges)
    np.testing.assert_array_equal(ext.low, np.append(paper.low, np.float32(-1.0)))
    np.testing.assert_array_equal(ext.high, np.append(paper.high, np.float32(1.0)))
    assert list(ext.bounds()) == list(ext.names)
    assert ext.bounds()["zone_offset"] == (-1.0, 1.0, None)
    # a pre-cooling action at the lower bound is kept as it is
    assert ext.from_array(np.array([8.0, 0.5, 0.5, -1.0])).zone_offset == -1.0
    a = ext.from_array(np.array([8.0, 0.5, 0.73, 0.4]))
    assert (a.swt, a.damper, a.zone_offset) == (8.0, 0.5, 0.4)
    assert a.valve == pytest.approx(0.7, abs=1e-12)  # rounded to the 0.1 step
    np.testing.assert_allclose(ext.to_array(a), [8.0, 0.5, 0.7, 0.4])
    np.testing.assert_allclose(paper.to_array(a), [8.0, 0.5, 0.7])
    assert SupervisoryAction(8.0, 0.5, 0.7).zone_offset == 0.0
    assert actions_of_length(3) == "paper" and actions_of_length(4) == "extended"


@pytest.mark.parametrize("bounds", [(0.0, 1.5), (-1.2, 0.0), (0.5, 0.5), (0.8, 0.2)])
def test_offset_bounds_outside_the_comfort_band_are_refused(bounds):
    with pytest.raises(ConfigError, match=r"23–25 °C comfort band.*Fix"):
        SupervisoryActionSpace(actions="extended", zone_offset_low=bounds[0], zone_offset_high=bounds[1])


def test_unknown_action_set_names_the_choices():
    with pytest.raises(ConfigError, match="unknown action set 'four'.*paper, extended"):
        check_actions("four")
    with pytest.raises(ConfigError, match="no action set has 5 actions"):
        actions_of_length(5)
    with pytest.raises(ValueError, match=r"expected 4 action values"):
        SupervisoryActionSpace(actions="extended").from_array(np.zeros(3))


def _zone_flow_ratio(cmd, ctrl: HybridController) -> np.ndarray:
    return np.asarray(cmd.zone_flow_setpoint) / np.asarray(ctrl.base.v_nominal)


def test_held_offset_moves_the_vav_cooling_setpoint_only_while_operating(design, make_obs, make_state):
    ctrl = HybridController(ASHRAE2006Controller())
    ctrl.reset(design, 60.0)
    state = make_state()
    ctrl.hold(SupervisoryAction(swt=8.0, damper=0.5, valve=0.5, zone_offset=0.5))
    # zones at 24.3 °C: above the nominal 24 °C, below the moved 24.5 °C
    for k in range(10):
        cmd = ctrl.predict(make_obs(hour=10.0 + k / 60.0, t_zone=24.3, plant=state))
    assert ctrl.base.info()["cooling_setpoint"] == pytest.approx(24.5)
    assert ctrl.applied_offset == 0.5 and ctrl.info()["applied_zone_offset"] == 0.5
    # A.8 by hand: the cooling PI sees T - T_set = -0.2 K < 0 and stays at 0, so every box
    # asks for its minimum ratio max(1.5 V_oz / V_nom, 0.15)
    v_nom = design.zone_design_mass_flow / 1.2
    r_min = np.maximum(1.5 * design.zone_min_oa / v_nom, 0.15)
    np.testing.assert_allclose(_zone_flow_ratio(cmd, ctrl), r_min, rtol=1e-9)
    # the same zones with the nominal setpoint: the loops open (0.3 K above 24 °C)
    ref = HybridController(ASHRAE2006Controller())
    ref.reset(design, 60.0)
    ref.hold(SupervisoryAction(swt=8.0, damper=0.5, valve=0.5))
    for k in range(10):
        cmd0 = ref.predict(make_obs(hour=10.0 + k / 60.0, t_zone=24.3, plant=state))
    assert np.all(_zone_flow_ratio(cmd0, ref) > r_min + 0.01)
    # outside operating hours (22:00) nothing changes: the nominal setpoint is back
    ctrl.predict(make_obs(hour=22.0, t_zone=24.3, plant=state))
    assert ctrl.base.cooling_setpoint_occupied == 24.0 and ctrl.applied_offset == 0.0
    # a new run starts from the nominal setpoint even if the last one ended offset
    ctrl.predict(make_obs(hour=11.0, t_zone=24.3, plant=state))
    assert ctrl.base.cooling_setpoint_occupied == 24.5
    ctrl.reset(design, 60.0)
    assert ctrl.base.cooling_setpoint_occupied == 24.0 and ctrl.nominal_cooling_setpoint == 24.0


def test_extended_policy_offset_applies_at_its_own_decision_step(design, make_obs, make_state):
    act = SupervisoryAction(swt=8.0, damper=0.5, valve=0.5, zone_offset=0.7)
    ctrl = HybridController(ASHRAE2006Controller(), policy=lambda c, o: act, actions="extended")
    ctrl.reset(design, 60.0)
    ctrl.predict(make_obs(hour=10.0, plant=make_state()))
    # the decision is taken before the base runs this step: its loops already see 24.7 °C
    assert ctrl.base.info()["cooling_setpoint"] == pytest.approx(24.7)
    table = ctrl.decision_table()
    assert list(table.columns) == ["month", "day", "hour", "day_of_week", "swt", "damper", "valve", "zone_offset"]
    assert table["zone_offset"].iloc[0] == pytest.approx(0.7)


def test_paper_policy_logs_three_actions_and_never_touches_the_setpoint(design, make_obs, make_state):
    act = SupervisoryAction(swt=8.0, damper=0.5, valve=0.5)
    ctrl = HybridController(ASHRAE2006Controller(), policy=lambda c, o: act)
    ctrl.reset(design, 60.0)
    for k in range(40):
        ctrl.predict(make_obs(hour=10.0 + k / 60.0, plant=make_state()))
    assert ctrl.base.cooling_setpoint_occupied == 24.0
    assert list(ctrl.decision_table().columns) == ["month", "day", "hour", "day_of_week", "swt", "damper", "valve"]
    assert len(ctrl.decisions) == 2  # 40 min at one decision per 30 min
    assert "applied_zone_offset" not in ctrl.info()


@pytest.mark.parametrize(
    ("name", "canonical", "setpoint"),
    [("g36+0.5K", "g36+0.5K", 24.5), ("A2006 + 1k", "a2006+1K", 25.0), ("g36+0.50", "g36+0.5K", 24.5)],
)
def test_fixed_offset_baselines_by_name(name, canonical, setpoint):
    assert canonical_name(name) == canonical
    ctrl = make_controller(name)
    assert ctrl.name == canonical
    assert ctrl.cooling_setpoint_occupied == setpoint  # type: ignore[attr-defined]
    # the keyword form is the same controller
    base = canonical.split("+")[0]
    same = make_controller(base, zone_offset=setpoint - 24.0)
    assert same.name == canonical and same.cooling_setpoint_occupied == setpoint  # type: ignore[attr-defined]
    assert make_controller(base, zone_offset=0.0).name == base


def test_fixed_offset_errors_name_the_fix():
    with pytest.raises(ConfigError, match=r"1.5 K is outside ±1 K.*Fix"):
        make_controller("g36+1.5K")
    with pytest.raises(ConfigError, match=r"takes no zone_offset.*a2006, g36, reference"):
        make_controller("search", params="search.json", zone_offset=0.5)
    with pytest.raises(ConfigError, match=r"takes no zone_offset"):
        make_controller("drl", model="model.zip", zone_offset=0.5)
    with pytest.raises(ConfigError, match="already names its offset"):
        make_controller("g36+0.5K", zone_offset=0.5)
    with pytest.raises(ConfigError, match="unknown controller 'g37'.*g36\\+0.5K"):
        canonical_name("g37")


def test_a_held_offset_beyond_the_band_is_limited_to_one_kelvin(design, make_obs, make_state):
    ctrl = HybridController(ASHRAE2006Controller())
    ctrl.reset(design, 60.0)
    ctrl.hold(SupervisoryAction(swt=8.0, damper=0.5, valve=0.5, zone_offset=3.0))
    ctrl.predict(make_obs(hour=10.0, plant=make_state()))
    assert ctrl.base.info()["cooling_setpoint"] == pytest.approx(25.0)  # 24 + 1 K, the band's edge
    assert ctrl.applied_offset == 1.0


def test_a_held_minus_one_kelvin_offset_gives_a_23_degree_occupied_cooling_setpoint(design, make_obs, make_state):
    # pre-cooling: the lower bound of the symmetric offset moves A2006's 24 °C to 23 °C, the
    # comfort band's lower edge, while operating; outside operating hours 24 °C is back
    space = SupervisoryActionSpace.for_design(design, actions="extended")
    act = space.from_array(np.array([8.0, 0.5, 0.5, space.zone_offset_low]))
    ctrl = HybridController(ASHRAE2006Controller(), actions="extended")
    ctrl.reset(design, 60.0)
    ctrl.hold(act)
    ctrl.predict(make_obs(hour=10.0, t_zone=23.5, plant=make_state()))
    assert ctrl.base.info()["cooling_setpoint"] == pytest.approx(23.0)
    assert ctrl.base.cooling_setpoint_occupied == pytest.approx(23.0)
    assert ctrl.applied_offset == -1.0
    ctrl.predict(make_obs(hour=22.0, t_zone=23.5, plant=make_state()))
    assert ctrl.base.cooling_setpoint_occupied == 24.0 and ctrl.applied_offset == 0.0
