"""Closed-loop refinement of extracted rules (DAgger-style; beyond the paper).

The paper's trees are fitted on the DRL deployment's own states, and its RE controller then
visits other states (its SWT rule 7 never fired, §4.2). Following DAgger (Ross, Gordon and
Bagnell, "A reduction of imitation learning and structured prediction to no-regret online
learning", AISTATS 2011), each iteration

1. deploys the current rules (:func:`vavlab.env.run.simulate`, the given weather and period)
   with the teacher run alongside as a shadow, which labels every visited state with the
   teacher's action (:class:`~vavlab.extract.controller.RulesController`);
2. adds those (state, teacher action) pairs to the data and refits one tree per action of the
   rule book with the same size selection (:func:`vavlab.extract.trees.fit_trees`): the paper's
   three, and the zone cooling-setpoint offset for a rule book of an extended-action model
   (the shadow then labels all four actions, the rules apply the offset as a one-shot
   rule book does, :class:`~vavlab.extract.controller.RulesController`).

Iteration 0 is the rule set fitted on the teacher's deployment only; ``iterations`` = N gives
N refits and N + 1 deployed rule sets. The teacher is also deployed once over the same period
for reference KPIs (unless given).

Selection (:func:`select_iteration`): a rule set is *feasible* when

- its ZAT violation is at most the teacher's plus a margin, ``max(margin_abs, margin_rel ×
  teacher)`` [°C·h] (the teacher's comfort margin), and
- when the teacher itself meets the comfort bounds (:class:`vavlab.kpi.comfort.ComfortBounds`,
  the protocol's: ZAT violation <= 0.5 °C·h and tdis <= 0.1 K·h/zone), it meets them too: a
  rule set is not "as comfortable as its teacher" with 0.9 °C·h when the teacher had none.

The feasible set with the lowest ``energy_total_kWh`` is kept. When none is feasible: with a
teacher within the bounds, the set with the smallest comfort excess
(:meth:`~vavlab.kpi.comfort.ComfortBounds.excess`), then the lower energy; otherwise the one
with the lowest ZAT violation. A teacher outside the bounds (or ``comfort=None``) leaves the
margin alone, the rule of earlier versions.

Per iteration (``refinement.csv``): data size, rule counts, rules never fired, fidelity on the
visited states (MAE of the rules' action vs. the teacher's on the same state, per action),
energy, ZAT violation, tdis and their gaps to the teacher's deployment, whether the comfort
bounds are met, feasibility, selection.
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
from vavlab.errors import ConfigError
from vavlab.extract.controller import rules_controller, rules_never_fired
from vavlab.extract.rules import ActionSpec, RuleBook, build_rulebook, save_rules
from vavlab.extract.trees import TreeFit, fit_trees
from vavlab.io.results import write_csv_atomic
from vavlab.kpi.comfort import ComfortBounds
from vavlab.spec import RunSpec

#: The comfort bounds of the selection by default: the evaluation protocol's.
DEFAULT_COMFORT = ComfortBounds()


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
    table: pd.DataFrame,
    teacher_violation: float,
    *,
    teacher_tdis: float = float("nan"),
    margin_abs: float = 1.0,
    margin_rel: float = 0.05,
    comfort: ComfortBounds | None = DEFAULT_COMFORT,
) -> tuple[int, np.ndarray]:
    """Index of the kept iteration and the feasibility mask (module docstring).

    Parameters
    ----------
    table : DataFrame
        One row per iteration with ``energy_total_kWh`` [kWh], ``zat_violation_degC`` [°C·h]
        and (for the comfort bounds) ``tdis_Kh_per_zone`` [K·h/zone].
    teacher_violation, teacher_tdis : float
        The teacher's ZAT violation [°C·h] and tdis [K·h/zone] over the same period (a NaN tdis
        never meets the bounds, so they do not apply).
    margin_abs, margin_rel : float
        The teacher's comfort margin [°C·h], [-].
    comfort : ComfortBounds or None
        Bounds a rule set must meet when its teacher meets them (None: the margin alone).
    """
    margin = max(margin_abs, margin_rel * abs(teacher_violation))
    zat = table["zat_violation_degC"].to_numpy(float)
    energy = table["energy_total_kWh"].to_numpy(float)
    feasible = zat <= teacher_violation + margin
    # the bounds apply only when the teacher itself meets them
    bounds = comfort if comfort is not None and comfort.met(teacher_violation, teacher_tdis) else None
    if bounds is not None:
        tdis = table["tdis_Kh_per_zone"].to_numpy(float)
        feasible &= np.array([bounds.met(z, t) for z, t in zip(zat, tdis)], dtype=bool)
    if feasible.any():
        return int(np.argmin(np.where(feasible, energy, np.inf))), feasible
    if bounds is not None:
        excess = np.array([bounds.excess(z, t) for z, t in zip(zat, tdis)])
        return int(np.lexsort((energy, excess))[0]), feasible
    return int(np.argmin(zat)), feasible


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
    t_tdis: float,
    comfort: ComfortBounds | None,
) -> dict[str, Any]:
    """One row of ``refinement.csv``: rule counts, never-fired rules, MAE to the teacher (per
    action of ``specs``), KPIs and gaps."""
    actions = tuple(specs)
    row: dict[str, Any] = {"iteration": k, "n_samples": int(n_samples), "n_visited": int(len(dec))}
    never = rules_never_fired(book, dec) if len(dec) else {a: [] for a in actions}
    for a in actions:
        row[f"n_rules_{a}"] = len(book.rulesets[a].rules)
    row["n_rules"] = sum(row[f"n_rules_{a}"] for a in actions)
    for a in actions:
        row[f"never_fired_{a}"] = " ".join(map(str, never[a]))
    row["n_never_fired"] = sum(len(v) for v in never.values())
    for a in actions:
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
        tdis_gap_Kh_per_zone=kp["tdis_Kh_per_zone"] - t_tdis,
        within_comfort_bounds=None
        if comfort is None
        else comfort.met(kp["zat_violation_degC"], kp["tdis_Kh_per_zone"]),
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
    comfort: ComfortBounds | None = DEFAULT_COMFORT,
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
        It must decide every action of ``specs`` (an extended-action rule book needs a teacher
        with the zone offset).
    specs, features :
        Action ranges (one tree per action, in this order) and tree inputs.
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
    comfort : ComfortBounds or None
        Comfort bounds of the selection (default the protocol's); None: the margin alone.

    Raises
    ------
    ConfigError
        A teacher that does not decide every action of ``specs``.
    """
    from vavlab.env.run import simulate

    if iterations < 0:
        raise ConfigError(f"iterations must be >= 0, got {iterations}")
    if teacher.policy is None:
        raise ConfigError("the teacher controller has no policy. Fix: pass a HybridController with a policy")
    actions = tuple(specs)
    lacking = [a for a in actions if a not in teacher.action_names]
    if lacking:
        raise ConfigError(
            f"the teacher decides {list(teacher.action_names)} but the rules need labels for {lacking}. Fix: "
            "refine with the teacher the rules were extracted from (the DRL model of the deployment, "
            "vavlab.controllers.deployment_teacher)"
        )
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
    t_tdis = float(teacher_kpis.get("tdis_Kh_per_zone", float("nan")))
    cols = ["month", "day", *features, *actions]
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
        rows.append(_iteration_row(k, len(agg), book, dec, specs, result.kpis, t_energy, t_viol, t_tdis, comfort))
        if k < iterations and len(dec):
            visited = dec[["month", "day", *features]].copy()
            for a in actions:
                visited[a] = dec[f"teacher_{a}"].to_numpy(float)
            agg = pd.concat([agg, visited], ignore_index=True)
            book, fits = _fit(agg, specs, features, seed, {**meta, "iteration": k + 1}, fit_kw)
    table = pd.DataFrame(rows)
    selected, feasible = select_iteration(
        table, t_viol, teacher_tdis=t_tdis, margin_abs=margin_abs, margin_rel=margin_rel, comfort=comfort
    )
    table["feasible"] = feasible
    table["selected"] = table["iteration"] == selected
    table["teacher_energy_total_kWh"] = t_energy
    table["teacher_zat_violation_degC"] = t_viol
    table["teacher_tdis_Kh_per_zone"] = t_tdis
    write_csv_atomic(out / "refinement.csv", table, index=False)
    return RefineResult(table, books, all_fits, selected, dict(teacher_kpis), tables)
