"""Regression trees that mimic a supervisory policy: one per action (paper §3.1.2, Table 4).

Data: a decisions table (``decisions.parquet`` of :func:`vavlab.env.run.simulate`: one row
per 30-min policy decision, the Table 3 observation it acted on and the action). The hybrid
controller calls its policy only while the fan is on, outside warm-up, so every row is an
operating-hour decision; rows with missing observations are dropped. Inputs: the subset of
:mod:`vavlab.extract.features`. Targets: the actions clamped to the actuator ranges as the
plant applied them (valve in 0.1 steps).

Tree size: depth (``max_depth``) and leaf count (``max_leaf_nodes``) are chosen on a grid by
cross-validation, with folds made of **whole days** (seeded shuffle of the calendar days into
``n_splits`` groups). Decisions 30 min apart are strongly autocorrelated, so a row-wise
shuffled KFold would score a tree on near-copies of its training rows and favour deep trees;
leaving whole days out measures how the rules do on a day they have not seen, which is what
deployment asks. (``TimeSeriesSplit`` would also avoid the leak but trains its early folds on a
few days only.) Among the candidates the *smallest* tree (fewest leaves, then lowest depth)
whose CV mean squared error is within one standard error of the best is kept (the one-SE rule
of Breiman et al., *Classification and Regression Trees*, 1984, §3.4.3): simpler rules for a
loss the CV cannot distinguish from the best.

Metrics (Table 4): MAE, MSE, RMSE of the clamped tree output against the targets, on the
fitting data and out of fold.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.model_selection import KFold
from sklearn.tree import DecisionTreeRegressor

from vavlab.errors import ConfigError, InputError
from vavlab.extract.features import tree_features
from vavlab.extract.rules import ActionSpec, actions_of

DEPTHS = (1, 2, 3, 4, 5, 6, 8)
LEAF_COUNTS = (2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 14, 16, 20, 24, 32)


@dataclass
class TreeFit:
    """A fitted action tree with its selection and accuracy.

    Attributes
    ----------
    action : str
    tree : sklearn.tree.DecisionTreeRegressor
        Fitted on all rows with the selected size.
    features : list of str
    cv_table : pandas.DataFrame
        Every candidate: max_depth, max_leaf_nodes, n_leaves, depth (of the full-data tree),
        cv_mse, cv_mse_se, cv_mae, selected.
    metrics : dict
        n_samples, depth, n_leaves, max_depth, max_leaf_nodes, fit_mae/mse/rmse, cv_mae/mse/rmse.
    """

    action: str
    tree: DecisionTreeRegressor
    features: list[str]
    cv_table: pd.DataFrame
    metrics: dict[str, float]


def operating_decisions(decisions: pd.DataFrame, features: Sequence[str] | None = None) -> pd.DataFrame:
    """Rows of a decisions table usable for fitting (operating hours, complete observations).

    A ``fan_on`` or ``hvac_on`` column, when present, also selects rows with the fan on.

    Raises
    ------
    ValueError
        Action or date columns missing, or no usable row.
    """
    acts = list(actions_of(decisions.columns))
    need = ["month", "day", *acts]
    missing = [c for c in need if c not in decisions.columns]
    if missing:
        raise InputError(
            f"decisions table lacks columns {missing}. Fix: use the decisions.parquet "
            "written by vavlab simulate for a hybrid (DRL) controller"
        )
    feats = list(features) if features is not None else tree_features(decisions.columns)
    absent = [f for f in feats if f not in decisions.columns]
    if absent:
        raise InputError(
            f"decisions table lacks observation columns {absent}. Fix: the table must hold "
            "the Table 3 observation vector (HybridController.last_observation set by the policy)"
        )
    d = decisions
    for flag in ("fan_on", "hvac_on"):
        if flag in d.columns:
            d = d[d[flag].astype(bool)]
    d = d.dropna(subset=feats + acts)
    if d.empty:
        raise InputError(
            "decisions table has no operating-hour row with a complete observation. Fix: "
            "check that the policy stores controller.last_observation"
        )
    return d.reset_index(drop=True)


def day_folds(days: np.ndarray, n_splits: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(train, test) row indices with whole calendar days per fold, days shuffled by ``seed``.

    Parameters
    ----------
    days : array
        A day key per row (e.g. ``month * 100 + day``).
    n_splits : int
        Wanted folds; reduced to the number of days. With a single day, rows are split by a
        seeded shuffled KFold instead (no whole day to leave out).
    """
    unique = np.unique(days)
    if len(unique) >= 2:
        k = min(n_splits, len(unique))
        out = []
        for _, test_days in KFold(k, shuffle=True, random_state=seed).split(unique):
            test = np.isin(days, unique[test_days])
            out.append((np.flatnonzero(~test), np.flatnonzero(test)))
        return out
    k = max(2, min(n_splits, len(days)))
    return list(KFold(k, shuffle=True, random_state=seed).split(np.zeros(len(days))))


def _metrics(y: np.ndarray, pred: np.ndarray, prefix: str) -> dict[str, float]:
    err = pred - y
    mse = float(np.mean(err**2))
    return {f"{prefix}_mae": float(np.mean(np.abs(err))), f"{prefix}_mse": mse, f"{prefix}_rmse": float(np.sqrt(mse))}


def fit_tree(
    x: np.ndarray,
    y: np.ndarray,
    days: np.ndarray,
    *,
    action: str,
    spec: ActionSpec,
    features: Sequence[str],
    seed: int = 0,
    n_splits: int = 5,
    depths: Sequence[int] = DEPTHS,
    leaf_counts: Sequence[int] = LEAF_COUNTS,
    min_samples_leaf: int = 5,
) -> TreeFit:
    """Select a tree size by day-blocked CV with the one-SE rule and fit it on all rows.

    Parameters
    ----------
    x : array (n, p)
        Inputs (float32 values, as in the observation vector).
    y : array (n,)
        Targets, already clamped with ``spec``.
    days : array (n,)
        Day key per row (CV blocks).
    spec : ActionSpec
        Clamping of the tree output (what the rules apply), used for every error.
    min_samples_leaf : int
        Smallest leaf [decisions]; reduced for tiny data sets so that a split stays possible.
    """
    x = np.asarray(x, dtype=np.float32)
    y = np.asarray(y, dtype=float)
    n = len(y)
    if n < 2:
        raise InputError(f"{action}: {n} decision(s) cannot fit a tree. Fix: deploy the policy over a longer period")
    msl = max(1, min(min_samples_leaf, n // 4))
    folds = day_folds(np.asarray(days), n_splits, seed)
    rows = []
    for d in depths:
        saturated = False
        for leaves in leaf_counts:
            # more leaves than depth d or the data allow give the same full-data tree: skip them
            if leaves > 2**d or leaves > n // msl or saturated:
                continue
            params = dict(max_depth=d, max_leaf_nodes=leaves, min_samples_leaf=msl, random_state=seed)
            fold_mse, fold_mae, oof = [], [], np.empty(n)
            for train, test in folds:
                model = DecisionTreeRegressor(**params).fit(x[train], y[train])
                pred = spec.clamp(model.predict(x[test]))
                oof[test] = pred
                fold_mse.append(np.mean((pred - y[test]) ** 2))
                fold_mae.append(np.mean(np.abs(pred - y[test])))
            full = DecisionTreeRegressor(**params).fit(x, y)
            saturated = full.get_n_leaves() < leaves
            rows.append(
                {
                    "max_depth": d,
                    "max_leaf_nodes": leaves,
                    "depth": full.get_depth(),
                    "n_leaves": full.get_n_leaves(),
                    "cv_mse": float(np.mean(fold_mse)),
                    "cv_mse_se": float(np.std(fold_mse, ddof=1) / np.sqrt(len(folds))) if len(folds) > 1 else 0.0,
                    "cv_mae": float(np.mean(fold_mae)),
                    "_oof": oof,
                    "_model": full,
                }
            )
    table = pd.DataFrame(rows)
    best = table["cv_mse"].idxmin()
    limit = table.at[best, "cv_mse"] + table.at[best, "cv_mse_se"]
    ok = table[table["cv_mse"] <= limit + 1e-12]
    pick = ok.sort_values(["n_leaves", "depth", "cv_mse", "max_depth", "max_leaf_nodes"]).index[0]
    table["selected"] = False
    table.loc[pick, "selected"] = True
    tree = table.at[pick, "_model"]
    oof = table.at[pick, "_oof"]
    fit_pred = spec.clamp(tree.predict(x))
    metrics: dict[str, float] = {
        "n_samples": n,
        "n_days": int(len(np.unique(days))),
        "max_depth": int(table.at[pick, "max_depth"]),
        "max_leaf_nodes": int(table.at[pick, "max_leaf_nodes"]),
        "depth": int(tree.get_depth()),
        "n_leaves": int(tree.get_n_leaves()),
        **_metrics(y, fit_pred, "fit"),
        **_metrics(y, oof, "cv"),
    }
    return TreeFit(action, tree, list(features), table.drop(columns=["_oof", "_model"]), metrics)


def fit_trees(
    decisions: pd.DataFrame,
    specs: Mapping[str, ActionSpec],
    *,
    features: Sequence[str] | None = None,
    action_features: Mapping[str, Sequence[str]] | None = None,
    seed: int = 0,
    n_splits: int = 5,
    **kwargs,
) -> dict[str, TreeFit]:
    """One :class:`TreeFit` per action from a decisions table (see the module docstring).

    Parameters
    ----------
    features : sequence of str, optional
        The tree inputs (default :func:`~vavlab.extract.features.tree_features` of the columns).
    action_features : mapping, optional
        Action -> its tree's inputs, a subset of ``features`` (e.g.
        :func:`~vavlab.extract.features.action_features` without the action's own measurement);
        default ``features`` for every action.
    """
    d = operating_decisions(decisions, features)
    feats = list(features) if features is not None else tree_features(decisions.columns)
    acts = actions_of(d.columns)
    per_action = {a: list(action_features[a]) if action_features and a in action_features else feats for a in acts}
    for a, fa in per_action.items():
        extra = [f for f in fa if f not in feats]
        if extra or not fa:
            raise ConfigError(f"{a}: tree inputs {fa} must be a non-empty subset of the features {feats}")
    days = d["month"].to_numpy() * 100 + d["day"].to_numpy()
    lacking = [a for a in acts if a not in specs]
    if lacking:
        raise ConfigError(
            f"the decisions hold actions {lacking} with no range in specs. Fix: pass the specs of the"
            " model's action set (vavlab.extract.rules.action_specs(..., actions='extended'))"
        )
    return {
        a: fit_tree(
            d[per_action[a]].to_numpy(dtype=np.float32),
            specs[a].clamp(d[a].to_numpy(dtype=float)),
            days,
            action=a,
            spec=specs[a],
            features=per_action[a],
            seed=seed,
            n_splits=n_splits,
            **kwargs,
        )
        for a in acts
    }


def metrics_table(fits: Mapping[str, TreeFit]) -> pd.DataFrame:
    """Table 4 style metrics, one row per action (``tree_metrics.csv``)."""
    return pd.DataFrame([{"action": a, **f.metrics} for a, f in fits.items()])


def tradeoff_table(fits: Mapping[str, TreeFit]) -> pd.DataFrame:
    """Size–accuracy trade-off: per action and leaf count, the best CV candidate of that size."""
    parts = []
    for a, f in fits.items():
        t = f.cv_table.sort_values(["n_leaves", "cv_mse"]).groupby("n_leaves", as_index=False).first()
        chosen = int(f.metrics["n_leaves"])
        t["cv_rmse"] = np.sqrt(t["cv_mse"])
        t["selected"] = t["n_leaves"] == chosen
        t.insert(0, "action", a)
        parts.append(
            t[
                [
                    "action",
                    "n_leaves",
                    "depth",
                    "max_depth",
                    "max_leaf_nodes",
                    "cv_mae",
                    "cv_rmse",
                    "cv_mse",
                    "cv_mse_se",
                    "selected",
                ]
            ]
        )
    return pd.concat(parts, ignore_index=True)


def plot_trees(fits: Mapping[str, TreeFit], out_dir, *, labels: Mapping[str, str] | None = None) -> list:
    """One PNG per action with :func:`sklearn.tree.plot_tree` (paper Fig. 10); leaves show their rule number.

    Returns the written paths (``tree_<action>.png``).
    """
    import matplotlib

    matplotlib.use("Agg")
    from pathlib import Path

    import matplotlib.pyplot as plt
    from sklearn.tree import plot_tree

    from vavlab.extract.features import display_name
    from vavlab.extract.rules import ACTION_LABELS
    from vavlab.io.results import atomic_path

    paths = []
    for a, f in fits.items():
        n_leaves = f.tree.get_n_leaves()
        fig, ax = plt.subplots(figsize=(max(8.0, 2.4 * n_leaves), max(4.5, 1.9 * (f.tree.get_depth() + 1))))
        anns = plot_tree(
            f.tree,
            feature_names=[display_name(n) for n in f.features],
            filled=True,
            rounded=True,
            precision=2,
            impurity=False,
            ax=ax,
            fontsize=9,
        )
        # plot_tree draws the nodes in preorder; number the leaves as the rules are numbered
        t = f.tree.tree_
        order: list[int] = []
        stack = [0]
        while stack:
            node = stack.pop()
            order.append(node)
            if t.children_left[node] != t.children_right[node]:
                stack += [t.children_right[node], t.children_left[node]]
        rule = 0
        boxes = [ann for ann in anns if ann.get_bbox_patch() is not None]  # not the True/False labels
        for node, ann in zip(order, boxes):
            if t.children_left[node] == t.children_right[node]:
                rule += 1
                ann.set_text(f"Rule {rule}\n" + ann.get_text())
        title = (labels or {}).get(a, ACTION_LABELS[a])
        ax.set_title(
            f"{title} tree: depth {f.tree.get_depth()}, {n_leaves} leaves (CV RMSE {f.metrics['cv_rmse']:.3g})"
        )
        path = Path(out_dir) / f"tree_{a}.png"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
        plt.close(fig)
        paths.append(path)
    return paths
