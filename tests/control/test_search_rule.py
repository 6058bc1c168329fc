"""The ``search`` supervisory rule (issue 14): its decisions by hand, on constructed observations.

Hand calculations with settings target_early 16 °C, target_day 13 °C, day_start_hour 9 h,
gain 0.5 K/K, cold_offset 1.5 K, first_swt 10 °C, valve 0.8, economizer_limit 18 °C:
SWT ← SWT − 0.5·(SAT − target), clipped to 4–15 °C; the damper opens fully only while the
outdoor dry-bulb is below both 18 °C and the return air, else it sits at the min-OA bound.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from vavlab.control.hybrid import SupervisoryActionSpace, min_oa_damper_position
from vavlab.control.search import (
    PARAMETERS,
    SearchController,
    SearchRule,
    SearchRuleSettings,
    load_search_settings,
)
from vavlab.controllers import make_controller
from vavlab.errors import ConfigError

HAND = SearchRuleSettings(
    target_early=16.0,
    target_day=13.0,
    day_start_hour=9.0,
    gain=0.5,
    cold_offset=1.5,
    first_swt=10.0,
    valve=0.8,
    economizer_limit=18.0,
)


def test_decisions_by_hand(design, make_obs, make_state):
    rule = SearchRule(HAND)
    rule.reset(design)
    bound = min_oa_damper_position(design)
    # first decision of the day: first_swt whatever the SAT; 25 °C outside: no economizer
    a = rule(make_obs(hour=6.0, t_out=25.0, plant=make_state(sat=25.0)))
    assert (a.swt, a.damper, a.valve) == (10.0, pytest.approx(bound), pytest.approx(0.8))
    # 06:30, SAT 18, early target 16: 10 - 0.5 * (18 - 16) = 9
    assert rule(make_obs(hour=6.5, t_out=25.0, plant=make_state(sat=18.0))).swt == pytest.approx(9.0)
    # 09:00 (day target 13 from 9 h), SAT 12: 9 - 0.5 * (12 - 13) = 9.5
    assert rule(make_obs(hour=9.0, t_out=25.0, plant=make_state(sat=12.0))).swt == pytest.approx(9.5)
    # a zone at 23.0 < 23.3: target 13 + 1.5 = 14.5; SAT 12: 9.5 + 0.5 * 2.5 = 10.75
    cold = make_obs(hour=9.5, t_zone=[24.0, 23.0, 24.0, 24.0, 24.0], t_out=25.0, plant=make_state(sat=12.0))
    assert rule(cold).swt == pytest.approx(10.75)
    # economizer: 15 °C outside, return air 24 °C: damper fully open
    assert rule(make_obs(hour=10.0, t_out=15.0, plant=make_state(sat=13.0, t_ret=24.0))).damper == 1.0
    # 15 °C outside but return air 14 °C (outdoor air not cooler): min-OA bound
    assert rule(make_obs(hour=10.5, t_out=15.0, plant=make_state(sat=13.0, t_ret=14.0))).damper == pytest.approx(bound)
    # 19 °C outside, above the 18 °C high limit: min-OA bound
    assert rule(make_obs(hour=11.0, t_out=19.0, plant=make_state(sat=13.0, t_ret=24.0))).damper == pytest.approx(bound)
    # SWT after the three SAT-13 steps at target 13: unchanged 10.75; a hot SAT 40 clips at 4 °C
    assert rule(make_obs(hour=11.5, t_out=25.0, plant=make_state(sat=40.0))).swt == pytest.approx(4.0)
    # a new day starts at first_swt again
    nxt = make_obs(hour=6.0, t_out=25.0, plant=make_state(sat=14.0))
    nxt.day += 1
    assert rule(nxt).swt == 10.0


def test_defaults_are_the_reference_rules_settings():
    from vavlab.control.reference import ReferenceRuleSettings

    ref, s = ReferenceRuleSettings(), SearchRuleSettings()
    for name in ("target_early", "target_day", "day_start_hour", "gain", "cold_offset", "first_swt", "valve"):
        assert getattr(s, name) == getattr(ref, name)
    assert s.economizer_limit == 10.0  # the economizer's lower bound: off on summer operating hours


def test_unit_cube_maps_onto_the_bounds():
    lows = SearchRuleSettings.from_unit(np.zeros(8))
    highs = SearchRuleSettings.from_unit(np.ones(8))
    assert [getattr(lows, p.name) for p in PARAMETERS] == [p.low for p in PARAMETERS]
    assert [getattr(highs, p.name) for p in PARAMETERS] == [p.high for p in PARAMETERS]
    mid = SearchRuleSettings.from_unit(np.full(8, 0.5))
    # by hand: midpoints of 12-19, 11-18, 6-12, 0.1-2, 0-4, 4-15, 0.2-1, 10-24
    assert list(mid.to_dict().values()) == pytest.approx([15.5, 14.5, 9.0, 1.05, 2.0, 9.5, 0.6, 17.0])
    np.testing.assert_allclose(HAND.to_unit(), [4 / 7, 2 / 7, 0.5, 0.4 / 1.9, 0.375, 6 / 11, 0.75, 8 / 14])
    back = SearchRuleSettings.from_unit(HAND.to_unit()).to_dict()
    assert back == pytest.approx(HAND.to_dict())
    assert SearchRuleSettings.from_unit(np.full(8, 7.0)) == highs  # clipped to the cube
    with pytest.raises(ValueError, match="expected 8"):
        SearchRuleSettings.from_unit([0.5])


def test_every_decision_inside_the_action_space(design, make_obs, make_state):
    rng = np.random.default_rng(3)
    space = SupervisoryActionSpace.for_design(design)
    for _ in range(20):
        rule = SearchRule(SearchRuleSettings.from_unit(rng.random(8)))
        rule.reset(design)
        for hour in np.arange(6.0, 19.0, 0.5):
            obs = make_obs(
                hour=float(hour),
                t_zone=rng.uniform(20, 28, 5),
                t_out=float(rng.uniform(5, 35)),
                plant=make_state(sat=float(rng.uniform(8, 30)), t_ret=float(rng.uniform(20, 28))),
            )
            a = rule(obs)
            assert space.swt_low <= a.swt <= space.swt_high
            assert space.min_oa_damper - 1e-12 <= a.damper <= 1.0
            assert a.valve == pytest.approx(round(a.valve * 10) / 10) and 0.0 <= a.valve <= 1.0


def test_out_of_bounds_settings_are_refused():
    with pytest.raises(ConfigError, match="gain = 5.0 K/K is outside its bounds 0.1–2.0 K/K"):
        SearchRuleSettings(gain=5.0)
    with pytest.raises(ConfigError, match="valve must be a finite number"):
        SearchRuleSettings(valve=float("nan"))


def test_params_file_errors(tmp_path):
    fix = "run `vavlab search --out DIR` first"
    with pytest.raises(ConfigError, match="does not exist.*" + fix.replace("`", ".")):
        load_search_settings(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ConfigError, match="not readable JSON"):
        make_controller("search", params=bad)
    bad.write_text(json.dumps({"parameters": {"gain": 1.0}}))
    with pytest.raises(ConfigError, match="no 'parameters' entry with exactly"):
        make_controller("search", params=bad)
    bad.write_text(json.dumps({"parameters": {**HAND.to_dict(), "valve": 3.0}}))
    with pytest.raises(ConfigError, match="bad.json: search rule parameter valve = 3.0"):
        make_controller("search", params=bad)
    with pytest.raises(ConfigError, match="controller 'search' needs its tuned parameters.*vavlab search"):
        make_controller("search")
    with pytest.raises(ConfigError, match="not both"):
        SearchController(HAND, params=bad)


def test_params_file_is_read(tmp_path, design):
    path = tmp_path / "search.json"
    path.write_text(json.dumps({"controller": "search", "parameters": HAND.to_dict()}))
    ctrl = make_controller("search", params=path)
    assert isinstance(ctrl, SearchController) and ctrl.name == "search"
    assert ctrl.rule.settings == HAND
