"""Sweeps with the zone cooling-setpoint offset (issue 17): fixed-offset baselines by name and
the DRL action set as an axis."""

from __future__ import annotations

import pytest

from vavlab.sweep import SweepSpecError, parse_spec


def test_offset_baselines_and_action_sets_expand_into_distinct_groups():
    spec = parse_spec(
        {
            "axes": {"controller": ["g36", "g36+0.5K", "a2006+1k", "drl"], "actions": ["paper", "extended"]},
            "fixed": {"period": "07-03..07-04"},
        }
    )
    trials = spec.trials()
    # baselines ignore the action set (once each); drl once per set
    assert [(t.controller, t.preset) for t in trials] == [
        ("g36", None),
        ("g36+0.5K", None),
        ("a2006+1K", None),  # the one spelling of the name
        ("drl", "paper"),
        ("drl", "paper+extended"),
    ]
    drl_paper, drl_ext = trials[3], trials[4]
    assert dict(drl_paper.train) == {} and dict(drl_ext.train) == {"actions": "extended"}
    assert drl_paper.group() != drl_ext.group()
    # the paper set is the default: the same trial (and folder) as a spec without the axis
    (plain,) = parse_spec({"axes": {"controller": ["drl"]}, "fixed": {"period": "07-03..07-04"}}).trials()
    assert plain.trial_id == drl_paper.trial_id


def test_actions_in_a_preset_or_fixed():
    spec = parse_spec(
        {
            "axes": {"controller": ["drl"], "preset": ["ext"]},
            "presets": {"ext": {"episodes": 2, "actions": "extended"}},
        }
    )
    (trial,) = spec.trials()
    assert trial.preset == "ext+extended" and trial.train["actions"] == "extended"
    (fixed,) = parse_spec({"axes": {"controller": ["drl"]}, "fixed": {"actions": "extended"}}).trials()
    assert fixed.train["actions"] == "extended"


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"axes": {"controller": ["g36+2K"]}}, r"2 K is outside ±1 K.*Fix"),
        ({"axes": {"controller": ["g37"]}}, r"not one a sweep runs.*g36\+0.5K"),
        ({"axes": {"controller": ["drl"], "actions": ["four"]}}, r"not an action set.*paper, extended"),
        ({"axes": {"controller": ["drl"]}, "presets": {"x": {"actions": "four"}}}, r"preset 'x'.*unknown action set"),
    ],
)
def test_bad_offsets_and_action_sets_are_refused(data, match):
    with pytest.raises(SweepSpecError, match=match):
        parse_spec(data)
