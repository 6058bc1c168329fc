"""Tree size selection (day-blocked CV, one-SE rule), metrics, fold construction, input checks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vavlab.extract.rules import ActionSpec, action_specs
from vavlab.extract.trees import day_folds, fit_tree, fit_trees, metrics_table, operating_decisions, tradeoff_table


def test_day_folds_hold_out_whole_days():
    days = np.repeat(np.arange(10), 26)
    folds = day_folds(days, 5, seed=3)
    assert len(folds) == 5
    tested = np.concatenate([test for _, test in folds])
    assert sorted(tested) == list(range(len(days)))  # every row tested exactly once
    for train, test in folds:
        assert not set(days[train]) & set(days[test])
    again = day_folds(days, 5, seed=3)
    assert all(np.array_equal(a[1], b[1]) for a, b in zip(folds, again))  # seeded


def test_one_se_rule_picks_the_true_three_step_tree():
    # Target: three plateaus in x0 (SWT 6 / 9 / 12 °C) plus small noise, 20 days of 26 decisions; x1 is noise.
    rng = np.random.default_rng(0)
    n = 520
    x = np.column_stack([rng.uniform(15, 35, n), rng.uniform(0, 1, n)]).astype(np.float32)
    y = np.select([x[:, 0] <= 22, x[:, 0] <= 28], [12.0, 9.0], 6.0) + rng.normal(0, 0.2, n)
    days = np.repeat(np.arange(20), 26)
    fit = fit_tree(x, y, days, action="swt", spec=ActionSpec(4, 15), features=["a", "b"], seed=0)
    assert fit.metrics["n_leaves"] == 3
    thr = sorted(fit.tree.tree_.threshold[fit.tree.tree_.feature >= 0])
    assert thr == pytest.approx([22.0, 28.0], abs=0.3)  # within the sample spacing (20 K / 520 ≈ 0.04 K) + noise
    # a deeper candidate has a lower CV error, but within one SE: the small tree wins
    table = fit.cv_table
    best = table.loc[table["cv_mse"].idxmin()]
    chosen = table[table["selected"]].iloc[0]
    assert chosen["cv_mse"] <= best["cv_mse"] + best["cv_mse_se"]
    assert (table.loc[table["n_leaves"] < 3, "cv_mse"] > best["cv_mse"] + best["cv_mse_se"]).all()
    # noise std 0.2 °C: CV RMSE close to it (±50 %)
    assert 0.1 < fit.metrics["cv_rmse"] < 0.3


def test_metrics_are_the_clamped_tree_errors(synthetic):
    specs = action_specs(0.2)
    fits = fit_trees(synthetic, specs, seed=0, depths=(2, 3), leaf_counts=(2, 4, 8))
    m = metrics_table(fits).set_index("action")
    for a, f in fits.items():
        x = synthetic[f.features].to_numpy(np.float32)
        y = specs[a].clamp(synthetic[a].to_numpy())
        err = specs[a].clamp(f.tree.predict(x)) - y
        assert m.loc[a, "fit_mae"] == pytest.approx(np.mean(np.abs(err)), rel=1e-12)
        assert m.loc[a, "fit_rmse"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
        assert m.loc[a, "cv_mse"] >= m.loc[a, "fit_mse"] * 0.5  # out-of-fold is not much better than in-sample
    trade = tradeoff_table(fits)
    assert trade.groupby("action")["selected"].sum().eq(1).all()
    assert (trade.groupby("action")["n_leaves"].apply(lambda s: s.is_monotonic_increasing)).all()


def test_operating_decisions_errors(synthetic):
    with pytest.raises(ValueError, match=r"decisions table lacks columns \['swt'\]\. Fix: use the decisions"):
        operating_decisions(synthetic.drop(columns=["swt"]))
    bad = synthetic.copy()
    bad["sat [°C]"] = np.nan
    with pytest.raises(ValueError, match="no operating-hour row with a complete observation"):
        operating_decisions(bad)
    with pytest.raises(ValueError, match=r"observation names lack \['sat \[°C\]'\]"):
        operating_decisions(synthetic.drop(columns=["sat [°C]"]))
    flagged = synthetic.assign(fan_on=np.arange(len(synthetic)) % 2 == 0)
    assert len(operating_decisions(flagged)) == (len(synthetic) + 1) // 2
    assert isinstance(operating_decisions(synthetic), pd.DataFrame)
