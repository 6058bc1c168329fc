"""Closed-loop refinement of extracted rules (DAgger-style; beyond the paper).

The paper's trees are fitted on the DRL deployment's own states, and its RE controller then
visits other states (its SWT rule 7 never fired, §4.2). Following DAgger (Ross, Gordon and
Bagnell, "A reduction of imitation learning and structured prediction to no-regret online
learning", AISTATS 2011), each iteration

1. deploys the current rules (:func:`vavlab.env.run.simulate`, the given weather and period)
   with the teacher run alongside as a shadow, which labels every visited state with the
   teacher's action (:class:`~vavlab.extract.controller.RulesController`);
2. adds those (state, teacher action) pairs to the data and refits the three trees with the
   same size selection (:func:`vavlab.extract.trees.fit_trees`).

Iteration 0 is the rule set fitted on the teacher's deployment only; ``iterations`` = N gives
N refits and N + 1 deployed rule sets. The teacher is also deployed once over the same period
for reference KPIs (unless given).

Selection: a rule set is *feasible* when its ZAT violation is at most the teacher's plus a
margin, ``max(margin_abs, margin_rel × teacher)`` [°C·h]; the feasible set with the lowest
``energy_total_kWh`` is kept; when none is feasible, the one with the lowest ZAT violation.

Per iteration (``refinement.csv``): data size, rule counts, rules never fired, fidelity on the
visited states (MAE of the rules' action vs. the teacher's on the same state, per action),
energy, ZAT violation and their gaps to the teacher's deployment, feasibility, selection.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.control.hybrid import HybridController
from vavlab.env.observation import decision_table
from vavlab.extract.controller import rules_controller, rules_never_fired
from vavlab.extract.rules import ACTIONS, ActionSpec, RuleBook, build_rulebook, save_rules
from vavlab.extract.trees import TreeFit, fit_trees
from vavlab.io.results import write_csv_atomic
from vavlab.spec import RunSpec


@dataclass
class RefineResult:
    """Outcome of :func:`refine_rules`.

    Attributes
    ----------
    table : DataFrame
        One row per iteration (``refinement.csv``).
    books, fits : list
        Rule book and tree fits of every iteration.
    selected : int
        Iteration kept (see the module docstring).
    teacher_kpis : dict
    decisions : list of DataFrame
        Decision table of each iteration's deployment (with fired rules and teacher labels).
    """

    table: pd.DataFrame
    books: list[RuleBook]
    fits: list[dict[str, TreeFit]]
    selected: int
    teacher_kpis: dict[str, float]
    decisions: list[pd.DataFrame] = field(default_factory=list)


def select_iteration(
    table: pd.DataFrame, teacher_violation: float, *, margin_abs: float = 1.0, margin_rel: float = 0.05
) -> tuple[int, np.ndarray]:
    """Index of the kept iteration and the feasibility mask (module docstring)."""
    margin = max(margin_abs, margin_rel * abs(teacher_violation))
    feasible = (table["zat_violation_degC"] <= teacher_violation + margin).to_numpy()
    if feasible.any():
        energy = np.where(feasible, table["energy_total_kWh"].to_numpy(), np.inf)
        return int(np.argmin(energy)), feasible
    return int(np.argmin(table["zat_violation_degC"].to_numpy())), feasible


def _fit(
    data: pd.DataFrame,
    specs: Mapping[str, ActionSpec],
    features: Sequence[str],
    seed: int,
    metadata: Mapping[str, Any],
    fit_kwargs: Mapping[str, Any],
) -> tuple[RuleBook, dict[str, TreeFit]]:
    fits = fit_trees(data, specs, features=features, seed=seed, **fit_kwargs)
    book = build_rulebook(
        {a: f.tree for a, f in fits.items()},
        features,
        specs,
        {
            **metadata,
            "n_samples": int(len(data)),
            "trees": {
                a: {k: f.metrics[k] for k in ("depth", "n_leaves", "cv_rmse", "fit_rmse")} for a, f in fits.items()
            },
        },
        tree_features={a: f.features for a, f in fits.items()},
    )
    return book, fits


def _iteration_row(
    k: int,
    n_samples: int,
    book: RuleBook,
    dec: pd.DataFrame,
    specs: Mapping[str, ActionSpec],
    kp: Mapping[str, float],
    t_energy: float,
    t_viol: float,
) -> dict[str, Any]:
    """One row of ``refinement.csv``: rule counts, never-fired rules, MAE to the teacher, KPIs and gaps."""
    row: dict[str, Any] = {"iteration": k, "n_samples": int(n_samples), "n_visited": int(len(dec))}
    never = rules_never_fired(book, dec) if len(dec) else {a: [] for a in ACTIONS}
    for a in ACTIONS:
        row[f"n_rules_{a}"] = len(book.rulesets[a].rules)
    row["n_rules"] = sum(row[f"n_rules_{a}"] for a in ACTIONS)
    for a in ACTIONS:
        row[f"never_fired_{a}"] = " ".join(map(str, never[a]))
    row["n_never_fired"] = sum(len(v) for v in never.values())
    for a in ACTIONS:
        if len(dec):
            err = specs[a].clamp(dec[a].to_numpy(float)) - specs[a].clamp(dec[f"teacher_{a}"].to_numpy(float))
            row[f"mae_{a}"] = float(np.mean(np.abs(err)))
        else:
            row[f"mae_{a}"] = float("nan")
    row.update(
        energy_total_kWh=kp["energy_total_kWh"],
        energy_fan_kWh=kp["energy_fan_kWh"],
        energy_chiller_kWh=kp["energy_chiller_kWh"],
        zat_violation_degC=kp["zat_violation_degC"],
        tdis_Kh_per_zone=kp["tdis_Kh_per_zone"],
        energy_gap_kWh=kp["energy_total_kWh"] - t_energy,
        energy_gap_pct=100.0 * (kp["energy_total_kWh"] - t_energy) / t_energy if t_energy else float("nan"),
        violation_gap_degC=kp["zat_violation_degC"] - t_viol,
    )
    return row


def refine_rules(
    data: pd.DataFrame,
    teacher: HybridController,
    *,
    specs: Mapping[str, ActionSpec],
    features: Sequence[str],
    iterations: int,
    out_dir: str | Path,
    spec: RunSpec | None = None,
    teacher_kpis: Mapping[str, float] | None = None,
    margin_abs: float = 1.0,
    margin_rel: float = 0.05,
    metadata: Mapping[str, Any] | None = None,
    fit_kwargs: Mapping[str, Any] | None = None,
) -> RefineResult:
    """DAgger refinement of the rules fitted on ``data`` (see the module docstring).

    Parameters
    ----------
    data : DataFrame
        The teacher's deployment decisions (operating hours): month, day, the features, the actions.
    teacher : HybridController
        The teacher with a policy (e.g. :func:`vavlab.extract.controller.teacher_controller`
        or the DRL controller); used as the labelling shadow and deployed once for reference.
    specs, features :
        Action ranges and tree inputs.
    iterations : int
        Number of refits N (>= 0).
    out_dir : path
        ``refinement.csv`` and ``iter_<k>/`` (rules.json and the deployment's result files),
        ``teacher/`` (its deployment) go here.
    spec : RunSpec, optional
        Weather, period, steps and seed of every deployment (default ``RunSpec()``); its
        seed also seeds the tree fits' fold shuffle.
    teacher_kpis : dict, optional
        The teacher's KPIs over the same weather and period (skips its deployment).
    margin_abs, margin_rel : float
        ZAT violation margin of the selection [°C·h], [-].
    """
    from vavlab.env.run import simulate

    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations}")
    if teacher.policy is None:
        raise ValueError("the teacher controller has no policy. Fix: pass a HybridController with a policy")
    out = Path(out_dir)
    spec = spec or RunSpec()
    seed = spec.seed
    sim_kw: dict[str, Any] = dict(spec=spec, plots=False)
    fit_kw = dict(fit_kwargs or {})
    meta = dict(metadata or {})
    if teacher_kpis is None:
        teacher_kpis = simulate(teacher, out / "teacher", **sim_kw).kpis
    t_energy = float(teacher_kpis["energy_total_kWh"])
    t_viol = float(teacher_kpis["zat_violation_degC"])
    cols = ["month", "day", *features, *ACTIONS]
    agg = data[cols].copy()
    book, fits = _fit(agg, specs, features, seed, {**meta, "iteration": 0}, fit_kw)
    books, all_fits, rows, tables = [], [], [], []
    for k in range(iterations + 1):
        books.append(book)
        all_fits.append(fits)
        run_dir = out / f"iter_{k}"
        save_rules(book, run_dir / "rules.json")
        ctrl = rules_controller(book, name=f"rules_iter{k}", shadow=teacher)
        result = simulate(ctrl, run_dir, **sim_kw)
        dec = decision_table(ctrl, result.design)
        tables.append(dec)
        rows.append(_iteration_row(k, len(agg), book, dec, specs, result.kpis, t_energy, t_viol))
        if k < iterations and len(dec):
            visited = dec[["month", "day", *features]].copy()
            for a in ACTIONS:
                visited[a] = dec[f"teacher_{a}"].to_numpy(float)
            agg = pd.concat([agg, visited], ignore_index=True)
            book, fits = _fit(agg, specs, features, seed, {**meta, "iteration": k + 1}, fit_kw)
    table = pd.DataFrame(rows)
    selected, feasible = select_iteration(table, t_viol, margin_abs=margin_abs, margin_rel=margin_rel)
    table["feasible"] = feasible
    table["selected"] = table["iteration"] == selected
    table["teacher_energy_total_kWh"] = t_energy
    table["teacher_zat_violation_degC"] = t_viol
    write_csv_atomic(out / "refinement.csv", table, index=False)
    return RefineResult(table, books, all_fits, selected, dict(teacher_kpis), tables)
