"""The ``reference`` supervisory rule (issue 14): its update law by hand, on synthetic observations.

Hand calculations (gain 1 K/K): SWT ← SWT − (SAT − target), target 17 °C before 08:00 and
14.5 °C after, +2 K while a zone is below 23.3 °C, clipped to 4–15 °C; the first decision of a
day is SWT 12 °C; damper at the design minimum-OA bound, valve 1.0.
"""

from __future__ import annotations

import pytest

from vavlab.control.hybrid import min_oa_damper_position
from vavlab.control.reference import ReferenceRule, ReferenceRuleSettings


def test_update_law_by_hand(design, make_obs, make_state):
    rule = ReferenceRule()
    rule.reset(design)
    bound = min_oa_damper_position(design)
    # first decision of the day: 12 °C whatever the SAT
    a = rule(make_obs(hour=6.0, plant=make_state(sat=25.0)))
    assert (a.swt, a.damper, a.valve) == (12.0, pytest.approx(bound), 1.0)
    # 06:30, SAT 18 °C, target 17: 12 - (18 - 17) = 11
    assert rule(make_obs(hour=6.5, plant=make_state(sat=18.0))).swt == pytest.approx(11.0)
    # 09:00, SAT 13.5 °C, target 14.5: 11 - (13.5 - 14.5) = 12
    assert rule(make_obs(hour=9.0, plant=make_state(sat=13.5))).swt == pytest.approx(12.0)
    # a cold zone (23.0 < 23.3): target 16.5; SAT 13.5: 12 + 3 = 15
    a = rule(make_obs(hour=9.5, t_zone=[24.0, 23.0, 24.0, 24.0, 24.0], plant=make_state(sat=13.5)))
    assert a.swt == pytest.approx(15.0)
    # clipped at the action bounds: 15 + 3 -> 15; then a hot SAT 30: 15 - 15.5 -> 4
    assert rule(make_obs(hour=10.0, t_zone=23.0, plant=make_state(sat=13.5))).swt == pytest.approx(15.0)
    assert rule(make_obs(hour=10.5, plant=make_state(sat=30.0))).swt == pytest.approx(4.0)
    # a new day starts at 12 °C again
    nxt = make_obs(hour=6.0, plant=make_state(sat=14.0))
    nxt.day += 1
    assert rule(nxt).swt == 12.0


def test_settings_change_the_law(design, make_obs, make_state):
    rule = ReferenceRule(ReferenceRuleSettings(gain=0.5, target_day=15.0, valve=0.74))
    rule.reset(design)
    rule(make_obs(hour=6.0, plant=make_state(sat=20.0)))
    a = rule(make_obs(hour=9.0, plant=make_state(sat=17.0)))
    assert a.swt == pytest.approx(12.0 - 0.5 * (17.0 - 15.0))
    assert a.valve == pytest.approx(0.7)  # applied in 0.1 steps
