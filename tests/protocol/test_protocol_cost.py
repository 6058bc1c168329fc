"""The protocol's pricing and objective: every trial priced alike, the cost objective carried
to training and selection, and the default trials unchanged."""

from __future__ import annotations

import pytest

from vavlab.cli import main
from vavlab.errors import ConfigError
from vavlab.protocol.run import baseline_trials, plan, train_trials
from vavlab.spec import CostSettings

TOU = CostSettings(price="dynamic", demand_charge_usd_per_kw=12.5)


def test_cost_settings_reach_every_trial_and_the_objective_the_training():
    p = plan(seeds=(0,), baselines=("g36",), cost=TOU, objective="cost")
    assert p.objective == "cost" and p.as_dict()["objective"] == "cost"
    for spec in (p.train_spec, p.validation, *p.tests.values()):
        assert spec.cost == TOU
    (train,) = train_trials(p)
    assert train.spec.cost == TOU and train.train["objective"] == "cost"
    assert train.train["run"]["cost"] == TOU.to_dict()
    assert all(t.spec.cost == TOU for t in baseline_trials(p))
    # the cost objective with the default pricing is still another training (another id)
    plain = plan(seeds=(0,), baselines=("g36",))
    costed = plan(seeds=(0,), baselines=("g36",), objective="cost")
    assert train_trials(costed)[0].trial_id != train_trials(plain)[0].trial_id
    # the baselines do not learn: priced alike, they are the same trials under either objective
    assert [t.trial_id for t in baseline_trials(costed)] == [t.trial_id for t in baseline_trials(plain)]


def test_default_pricing_and_objective_keep_the_trials_of_earlier_versions():
    plain = plan(seeds=(0, 1), baselines=("g36", "a2006"))
    same = plan(seeds=(0, 1), baselines=("g36", "a2006"), cost=CostSettings(), objective="energy")
    ids = [t.trial_id for t in train_trials(plain) + baseline_trials(plain)]
    assert ids == [t.trial_id for t in train_trials(same) + baseline_trials(same)]
    for t in train_trials(plain) + baseline_trials(plain):
        inputs = t.inputs()
        assert "cost" not in inputs["spec"]
        assert "objective" not in (t.train or {})
        assert (t.train or {}).get("run", {}).get("cost", CostSettings().to_dict()) == CostSettings().to_dict()
    priced = plan(seeds=(0, 1), baselines=("g36", "a2006"), cost=TOU)
    assert not set(ids) & {t.trial_id for t in train_trials(priced) + baseline_trials(priced)}


def test_bad_objective_and_cost_name_the_fix(tmp_path, capsys):
    with pytest.raises(ConfigError, match="objective 'money' is not one of energy, cost.*Fix"):
        plan(baselines=("g36",), objective="money")
    with pytest.raises(ConfigError, match="cost must be a vavlab.spec.CostSettings"):
        plan(baselines=("g36",), cost={"price": "dynamic"})  # type: ignore[arg-type]
    assert main(["protocol", "--out", str(tmp_path / "p"), "--price", "nosuch.csv", "--quick"]) == 2
    assert "--price 'nosuch.csv' is neither one of constant, dynamic, highly_dynamic" in capsys.readouterr().err
