"""One entry point: from a DRL deployment folder to rules, exports, figures (``vavlab extract``).

:func:`extract` reads ``from_dir/decisions.parquet`` (and ``kpis.json``, ``metadata.json``)
written by :func:`vavlab.env.run.simulate` for a hybrid (DRL) controller, fits one tree per action
(:mod:`vavlab.extract.trees`), builds the rules (:mod:`vavlab.extract.rules`), optionally
refines them in closed loop (:mod:`vavlab.extract.refine`) and writes, atomically, to ``out_dir``:

- ``rules.json`` (schema ``vavlab.rules/1``), ``rules.md``, ``rules.py``, ``rules.st`` (one
  rule set per action of the model's action set: ``swt``, ``damper``, ``valve`` (and
  ``zone_offset``), or the ``"g36"`` set's ``sat_offset``, ``chw_offset``, ``zone_offset``);
- for a building automation system (:mod:`vavlab.extract.bas`): ``rules_testvectors.csv``,
  ``rules.cxf.jsonld``, ``VavlabRules.mo``, ``points_ede.csv``, ``points.ttl``;
- ``tree_metrics.csv`` (Table 4: MAE/MSE/RMSE on the fitting data, out of fold, and on the
  teacher's own deployment decisions), ``tree_tradeoff.csv`` (CV error per tree size),
  ``tree_<action>.png`` (Fig. 10: ``tree_swt.png``, ``tree_damper.png``, ``tree_valve.png``);
- with ``refine > 0``: ``refine/refinement.csv`` (also copied to ``refinement.csv``), ``refine/iter_<k>/``
  (paper- and extended-action rule books alike);
- with a deployment of the kept rules (``refine > 0`` or ``deploy=True``):
  ``rule_usage_<action>.png`` (Fig. 11), ``rule_usage.csv``, ``rules_never_fired.json``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.control.hybrid import HybridController, SupervisoryActionSpace
from vavlab.env.building_record import building_record, read_model_record
from vavlab.env.observation import PORTABLE_NAMES, TIME_FEATURE_NAMES, observation_names, variant_of_names
from vavlab.errors import ConfigError, InputFileError
from vavlab.extract.bas import write_bas_exports
from vavlab.extract.controller import (
    rule_usage_report,
    rules_controller,
    rules_never_fired,
    teacher_controller,
    write_rule_usage,
)
from vavlab.extract.export import to_markdown, to_python, to_structured_text
from vavlab.extract.features import action_features, tree_features
from vavlab.extract.refine import DEFAULT_COMFORT, RefineResult, refine_rules
from vavlab.extract.rules import RuleBook, action_set_of, action_specs, build_rulebook, save_rules
from vavlab.extract.trees import (
    LEAF_COUNTS,
    TreeFit,
    fit_trees,
    metrics_table,
    operating_decisions,
    plot_trees,
    tradeoff_table,
)
from vavlab.hvac.types import PlantDesign
from vavlab.io.results import write_csv_atomic, write_text_atomic
from vavlab.io.runfolder import run_folder
from vavlab.kpi.comfort import ComfortBounds
from vavlab.spec import RunSpec


@dataclass
class ExtractResult:
    """Outcome of :func:`extract`.

    Attributes
    ----------
    rules : RuleBook
        The kept rule set (refined when ``refine > 0``).
    fits : dict
        Its trees.
    metrics, tradeoff : DataFrame
        ``tree_metrics.csv`` and ``tree_tradeoff.csv``.
    refinement : RefineResult or None
    usage : DataFrame or None
        Rule usage of the kept rules' deployment.
    never_fired : dict or None
    paths : dict
        Written files by role.
    """

    rules: RuleBook
    fits: dict[str, TreeFit]
    metrics: pd.DataFrame
    tradeoff: pd.DataFrame
    refinement: RefineResult | None = None
    usage: pd.DataFrame | None = None
    never_fired: dict[str, list[int]] | None = None
    paths: dict[str, Path] = field(default_factory=dict)


def deployment_dir(from_dir: str | Path) -> Path:
    """The deployment folder of ``from_dir``: itself, or its ``deployment/`` (a `vavlab train` folder)."""
    d = Path(from_dir)
    if not (d / "decisions.parquet").is_file() and (d / "deployment" / "decisions.parquet").is_file():
        return d / "deployment"
    return d


def deployment_model(from_dir: str | Path) -> Path | None:
    """The SAC ``model.zip`` behind a deployment (or `vavlab train`) folder, None when there is none.

    Looked for in the deployment folder, then the model file its ``metadata.json`` names
    (the training folder's ``model.zip`` for the deployment `vavlab train` writes).
    """
    d = deployment_dir(from_dir)
    if (d / "model.zip").is_file():
        return d / "model.zip"
    try:
        meta = json.loads((d / "metadata.json").read_text(encoding="utf-8"))
        recorded = Path(meta["inputs"]["controller_inputs"]["model"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return recorded if recorded.is_file() else None


def read_deployment(from_dir: str | Path) -> tuple[pd.DataFrame, dict[str, Any], dict[str, Any]]:
    """``(decisions, kpis, metadata)`` of a deployment folder (kpis/metadata may be empty).

    ``from_dir`` may also be the folder `vavlab train` wrote (its ``deployment/`` is read).

    Raises
    ------
    FileNotFoundError
        The folder or its ``decisions.parquet`` is missing.
    """
    d = deployment_dir(from_dir)
    if not d.is_dir():
        raise InputFileError(
            f"deployment folder {d} does not exist. Fix: give the --out folder of "
            "`vavlab simulate` run with the DRL controller"
        )
    path = d / "decisions.parquet"
    if not path.is_file():
        raise InputFileError(
            f"{d} has no decisions.parquet (the policy's decisions). Fix: give the output folder of a DRL "
            "deployment (`vavlab simulate` with a hybrid/DRL controller writes decisions.parquet); "
            "baseline runs (a2006, g36) have no decisions"
        )
    decisions = pd.read_parquet(path)
    kpis = json.loads((d / "kpis.json").read_text()) if (d / "kpis.json").is_file() else {}
    meta = json.loads((d / "metadata.json").read_text()) if (d / "metadata.json").is_file() else {}
    return decisions, kpis, meta


def design_from_metadata(meta: dict[str, Any]) -> PlantDesign | None:
    """The plant design stored in ``metadata.json`` (None when absent or incomplete)."""
    raw = meta.get("design")
    if not isinstance(raw, dict):
        return None
    try:
        kw: dict[str, Any] = {}
        for f in fields(PlantDesign):
            v = raw[f.name]
            kw[f.name] = tuple(v) if f.name == "zones" else (np.asarray(v, dtype=float) if isinstance(v, list) else v)
        return PlantDesign(**kw)
    except (KeyError, TypeError, ValueError):
        return None


def run_spec_from_metadata(meta: dict[str, Any]) -> RunSpec:
    """The :class:`~vavlab.spec.RunSpec` a run wrote whole into its ``metadata.json``.

    Raises
    ------
    ConfigError
        The metadata has no (complete) ``run_spec``: not written by this vavlab version.
    """
    raw = meta.get("run_spec")
    if raw is None:
        raise ConfigError(
            "the deployment's metadata.json has no run_spec (period, weather, steps, seed). Fix: "
            "simulate the deployment again with this vavlab version"
        )
    return RunSpec.from_dict(raw)


def _variant_of_columns(decisions: pd.DataFrame) -> str:
    """The variant whose names the decision columns hold: ``"portable"`` when they have all of
    :data:`PORTABLE_NAMES`, else ``"vavlab"`` with the calendar features, else ``"paper"``."""
    if all(n in decisions.columns for n in PORTABLE_NAMES):
        return "portable"
    return "vavlab" if all(n in decisions.columns for n in TIME_FEATURE_NAMES) else "paper"


def observation_of_deployment(
    decisions: pd.DataFrame, design: PlantDesign | None, model_record: dict[str, Any] | None, *, source: str = ""
) -> tuple[str, list[str]]:
    """``(variant, names)`` of the observation the deployed policy acted on, checked against the decisions.

    The variant is the model's (its building record's observation names, :mod:`vavlab.env.building_record`)
    where the deployment has a model; otherwise the one whose names the decision columns hold
    (``"vavlab"`` when they have the calendar features). The policy inside is not looked at: a
    residual or any other policy deployed through :func:`vavlab.rl.policy.drl_controller` logs
    the vector it acted on.

    Raises
    ------
    ConfigError
        The decisions lack observation columns of the model's variant (e.g. a deployment written
        by an older vavlab that dropped the calendar features), or the model's record fits no
        variant of this building.
    """
    here = f" of {source}" if source else ""
    if design is None:
        variant = _variant_of_columns(decisions)
        return variant, [c for c in decisions.columns if c in set(tree_features(decisions.columns))]
    recorded = model_record.get("observation") if isinstance(model_record, dict) else None
    if isinstance(recorded, list) and recorded:
        try:
            variant = variant_of_names(design, [str(x) for x in recorded])
        except ValueError as exc:
            raise ConfigError(
                f"the DRL model{here} records {len(recorded)} observation names, which fit no observation variant "
                f"of this building ({exc}). Fix: extract from a deployment of a model trained on this building"
            ) from None
    else:
        variant = _variant_of_columns(decisions)
    names = observation_names(design, variant)
    missing = [n for n in names if n not in decisions.columns]
    if missing:
        model = f"the DRL model was trained on the '{variant}' observation ({len(names)} values)"
        raise ConfigError(
            f"decisions.parquet{here} lacks the observation columns {missing}: {model}. This happens with a "
            "deployment written by a vavlab that named only the 25 Table 3 values, or before the 'vavlab' "
            "observation's heating features. Fix: deploy the model "
            "again with this vavlab (`vavlab simulate --controller drl --model MODEL.zip --out DIR`) and "
            "extract from DIR"
        )
    return variant, names


def _teacher(teacher: Any, variant: str, actions: str = "paper") -> HybridController | None:
    if teacher is None or isinstance(teacher, HybridController):
        return teacher
    if callable(teacher):
        return teacher_controller(teacher, variant=variant, actions=actions)
    raise ConfigError(f"teacher must be a callable obs -> action or a HybridController, got {type(teacher).__name__}")


def extract(
    from_dir: str | Path,
    out_dir: str | Path,
    *,
    teacher: Callable[[np.ndarray], np.ndarray] | HybridController | None = None,
    refine: int = 0,
    weather: str | Path | None = None,
    start: str | None = None,
    end: str | None = None,
    seed: int = 0,
    deploy: bool = False,
    n_splits: int = 5,
    max_leaves: int | None = None,
    margin_abs: float = 1.0,
    margin_rel: float = 0.05,
    figures: bool = True,
    exclude_own_measurement: bool | None = None,
    comfort: ComfortBounds | None = DEFAULT_COMFORT,
) -> ExtractResult:
    """Extract rules from a DRL deployment (module docstring lists the outputs).

    Parameters
    ----------
    from_dir : path
        Output folder of the DRL deployment (decisions.parquet, kpis.json, metadata.json,
        optionally model.zip).
    out_dir : path
        Output folder (created).
    teacher : callable or HybridController, optional
        The DRL policy for refinement: ``teacher(observation_vector) -> [swt, damper, valve]``
        or a hybrid controller with a policy (for a DRL deployment folder:
        :func:`vavlab.controllers.deployment_teacher`). Needed for ``refine > 0``. For an
        extended-action deployment (a ``zone_offset`` column) a callable returns the four values
        ``[swt, damper, valve, zone_offset]`` and a controller decides the offset too; for a
        deployment of the ``"g36"`` action set (``sat_offset``, ``chw_offset``, ``zone_offset``
        columns) a callable returns those three offsets [K] and a controller is G36-based.
    refine : int
        DAgger iterations (0 = the paper's one-shot extraction); for an extended-action model
        the refits cover the four actions.
    weather, start, end : optional
        Weather and period of refinement (and ``deploy``), replacing those of the DRL
        deployment's :class:`~vavlab.spec.RunSpec` (read back whole from its metadata.json;
        a recorded weather file missing on this machine falls back to the default).
    seed : int
        CV fold shuffle and simulation seed (replaces the deployment's).
    deploy : bool
        Deploy the kept rules once (usage figures) even without refinement.
    n_splits : int
        CV folds (whole days).
    max_leaves : int, optional
        Cap on the rules per action (tree leaves) for the size search; default: the full
        grid (up to 32).
    margin_abs, margin_rel : float
        ZAT violation margin of the refinement's selection.
    comfort : ComfortBounds or None
        Comfort bounds of the refinement's selection (:func:`vavlab.extract.refine.select_iteration`):
        when the teacher meets them (default the protocol's, ZAT violation <= 0.5 °C·h, tdis
        <= 0.1 K·h/zone), the kept rule set must meet them too; None: the margin alone.
    figures : bool
        Write the PNG figures.
    exclude_own_measurement : bool, optional
        Leave each action's own measured value out of its tree
        (:data:`vavlab.extract.features.OWN_MEASUREMENTS`: the measured SWT from the SWT tree,
        the chilled-water flow from the valve tree, the zone air temperatures from the zone
        offset's tree). None (the default): False for paper-action models, the paper's
        extraction (on the two models compared, ``docs/results.md`` "Rule extraction", leaving
        them out never brought the rules' closed-loop energy closer to the DRL's); True for
        extended-action models (on 5 seeds, 3 rule sets within 2 % of their DRL at the comfort
        bounds instead of 2, and no 34–69 °C·h overheating); True for ``"g36"`` models too (the
        measured SAT from the SAT offset's tree, the measured SWT from the chilled-water
        offset's, the zone temperatures and the inputs computed from them alone from the zone
        offset's, :data:`vavlab.extract.features.G36_OWN_MEASUREMENTS`): each offset moves a
        set point that a G36 loop holds within the 30-min step, so that input reads back the
        previous decision as the extended set's zone temperatures do (``docs/rules.md``).
    """
    src = deployment_dir(from_dir)
    with run_folder(out_dir, command="extract", inputs=[src / "decisions.parquet"]) as out:
        setup = _setup(
            src,
            refine=refine,
            weather=weather,
            start=start,
            end=end,
            seed=seed,
            n_splits=n_splits,
            max_leaves=max_leaves,
            exclude_own_measurement=exclude_own_measurement,
        )
        paths: dict[str, Path] = {}
        refinement = None
        if refine > 0:
            refinement = _refine(
                setup, out, teacher, refine, margin_abs=margin_abs, margin_rel=margin_rel, comfort=comfort
            )
            k = refinement.selected
            book, fits = refinement.books[k], refinement.fits[k]
            paths["refinement"] = write_csv_atomic(out / "refinement.csv", refinement.table, index=False)
            deployed = refinement.decisions[k]
        else:
            book, fits = _one_shot(setup)
            deployed = _deploy(book, out, setup.run) if deploy else None
        metrics = _table4(book, fits, setup)
        tradeoff = tradeoff_table(fits)
        book = RuleBook(
            book.features,
            book.identifiers,
            book.rulesets,
            {**book.metadata, "metrics": metrics.set_index("action").to_dict(orient="index")},
        )
        paths.update(_write_rules(book, fits, metrics, tradeoff, setup, out, figures=figures))
        usage = never = None
        if deployed is not None and len(deployed):
            usage = rule_usage_report(book, deployed)
            never = rules_never_fired(book, deployed)
            paths.update(
                write_rule_usage(
                    book, deployed, out, figures=figures, start=setup.run.start, end=setup.run.end, training=setup.data
                )
            )
        return ExtractResult(book, fits, metrics, tradeoff, refinement, usage, never, paths)


@dataclass
class _Setup:
    """What an extraction works from, read and checked once.

    ``data``: the operating decisions the trees are fitted to; ``features``: the observation's
    tree features; ``specs``: the action specs; ``fit_kw``: the tree fits' settings (folds,
    features per action, leaf counts); ``run``: the period of refinement and deployment;
    ``same_period``: whether it is the deployment's own (then its KPIs are the teacher's);
    ``base_meta``: the rule books' metadata.
    """

    decisions: pd.DataFrame
    kpis: dict[str, Any]
    variant: str
    action_set: str
    features: list[str]
    specs: dict[str, Any]
    data: pd.DataFrame
    fit_kw: dict[str, Any]
    run: RunSpec
    same_period: bool
    base_meta: dict[str, Any]
    seed: int


def _setup(
    src: Path,
    *,
    refine: int,
    weather: str | Path | None,
    start: str | None,
    end: str | None,
    seed: int,
    n_splits: int,
    max_leaves: int | None,
    exclude_own_measurement: bool | None,
) -> _Setup:
    """Read the deployment, check the settings, and derive the observation, actions, data and period.

    Raises ConfigError for a negative ``refine``, ``max_leaves < 2``, or decisions that do not
    fit the model's observation (:func:`observation_of_deployment`).
    """
    decisions, kpis, meta = read_deployment(src)
    if refine < 0:
        raise ConfigError(f"refine must be >= 0, got {refine}")
    design = design_from_metadata(meta)
    model_path = deployment_model(src)
    record = read_model_record(model_path) if model_path is not None else None
    variant, obs_names = observation_of_deployment(decisions, design, record, source=str(src))
    features = tree_features(obs_names)
    # the model's action set: its decisions carry a zone_offset column when it had four actions,
    # the g36 set's offsets (sat_offset, chw_offset, zone_offset) when it supervised G36
    action_set = action_set_of(decisions.columns)
    exclude = (action_set != "paper") if exclude_own_measurement is None else bool(exclude_own_measurement)
    specs = action_specs(SupervisoryActionSpace.for_design(design).min_oa_damper, actions=action_set)
    per_action = action_features(features, tuple(specs), exclude_own_measurement=exclude, action_set=action_set)
    data = operating_decisions(decisions, features)
    fit_kw: dict[str, Any] = {"n_splits": n_splits, "action_features": per_action}
    if max_leaves is not None:
        if max_leaves < 2:
            raise ConfigError(f"max_leaves must be >= 2, got {max_leaves}")
        fit_kw["leaf_counts"] = [n for n in LEAF_COUNTS if n < max_leaves] + [max_leaves]
    recorded = run_spec_from_metadata(meta)
    run = (recorded.weather_available() if weather is None else recorded).replace(
        weather=None if weather is None else str(weather), start=start, end=end, seed=seed
    )
    same_period = (run.start, run.end) == (recorded.start, recorded.end) and (
        weather is None or str(weather) == str(recorded.weather)
    )
    raw_inputs = meta.get("inputs")
    inputs: dict[str, Any] = raw_inputs if isinstance(raw_inputs, dict) else {}
    base_meta = {
        "source": str(src),
        "building": None
        if design is None
        else building_record(design, building=inputs.get("building"), observation=variant),
        "observation_variant": variant,
        "exclude_own_measurement": exclude,
        "tree_features": per_action,
        "seed": seed,
        **({"min_oa_damper": specs["damper"].low} if "damper" in specs else {}),
        "teacher_kpis": {
            k: kpis[k] for k in ("energy_total_kWh", "zat_violation_degC", "tdis_Kh_per_zone") if k in kpis
        },
        "actions": action_set,
    }
    return _Setup(
        decisions, kpis, variant, action_set, features, specs, data, fit_kw, run, same_period, base_meta, seed
    )


def _refine(
    setup: _Setup,
    out: Path,
    teacher: Any,
    refine: int,
    *,
    margin_abs: float,
    margin_rel: float,
    comfort: ComfortBounds | None,
) -> RefineResult:
    """The closed-loop (DAgger) refinement of ``refine`` iterations into ``out/refine`` (needs the teacher)."""
    tctrl = _teacher(teacher, setup.variant, setup.action_set)
    if tctrl is None:
        raise ConfigError(
            "refine > 0 needs the teacher (DRL) policy to label the visited states. Fix: pass "
            "teacher=... (vavlab.controllers.deployment_teacher(from_dir) for a folder with the "
            "policy's model.zip; the CLI does this)"
        )
    kpis = setup.kpis
    return refine_rules(
        setup.data,
        tctrl,
        specs=setup.specs,
        features=setup.features,
        iterations=refine,
        out_dir=out / "refine",
        spec=setup.run,
        teacher_kpis=kpis if (setup.same_period and "energy_total_kWh" in kpis) else None,
        margin_abs=margin_abs,
        margin_rel=margin_rel,
        comfort=comfort,
        metadata=setup.base_meta,
        fit_kwargs=setup.fit_kw,
    )


def _one_shot(setup: _Setup) -> tuple[RuleBook, dict[str, TreeFit]]:
    """The paper's one-shot extraction: one tree per action on the deployment's decisions, and its rules."""
    fits = fit_trees(setup.data, setup.specs, features=setup.features, seed=setup.seed, **setup.fit_kw)
    book = build_rulebook(
        {a: f.tree for a, f in fits.items()},
        setup.features,
        setup.specs,
        {**setup.base_meta, "n_samples": int(len(setup.data)), "iteration": 0},
        tree_features={a: f.features for a, f in fits.items()},
    )
    return book, fits


def _deploy(book: RuleBook, out: Path, run: RunSpec) -> pd.DataFrame:
    """Simulate the rules once in ``out/deploy`` (no plots); their decision table."""
    from vavlab.env.observation import decision_table
    from vavlab.env.run import simulate

    ctrl = rules_controller(book)
    res = simulate(ctrl, out / "deploy", spec=run, plots=False)
    return decision_table(ctrl, res.design)


def _table4(book: RuleBook, fits: dict[str, TreeFit], setup: _Setup) -> pd.DataFrame:
    """The trees' metrics (Table 4), with the rules' errors on the teacher's own deployment decisions
    (``teacher_data_*``; they differ from ``fit_*`` after refinement)."""
    metrics = metrics_table(fits)
    data, features, specs = setup.data, setup.features, setup.specs
    x = data[features]
    pred = book.predict({f: x[f].to_numpy(np.float32).astype(float) for f in features})
    for i, a in enumerate(book.rulesets):
        err = pred[a] - specs[a].clamp(data[a].to_numpy(float))
        mse = float(np.mean(err**2))
        metrics.loc[i, ["teacher_data_mae", "teacher_data_mse", "teacher_data_rmse"]] = (
            float(np.mean(np.abs(err))),
            mse,
            float(np.sqrt(mse)),
        )
    return metrics


def _write_rules(
    book: RuleBook,
    fits: dict[str, TreeFit],
    metrics: pd.DataFrame,
    tradeoff: pd.DataFrame,
    setup: _Setup,
    out: Path,
    *,
    figures: bool,
) -> dict[str, Path]:
    """The rule book and its exports, the tree tables and (``figures``) the tree figures; paths by role."""
    x = setup.data[setup.features]
    paths: dict[str, Path] = {}
    paths["rules_json"] = save_rules(book, out / "rules.json")
    paths["rules_md"] = write_text_atomic(out / "rules.md", to_markdown(book))
    paths["rules_py"] = write_text_atomic(out / "rules.py", to_python(book))
    paths["rules_st"] = write_text_atomic(out / "rules.st", to_structured_text(book))
    ranges = {f: (float(x[f].min()), float(x[f].max())) for f in setup.features}
    paths.update(write_bas_exports(book, out, ranges=ranges))
    paths["tree_metrics"] = write_csv_atomic(out / "tree_metrics.csv", metrics, index=False)
    paths["tree_tradeoff"] = write_csv_atomic(out / "tree_tradeoff.csv", tradeoff, index=False)
    if figures:
        for a, p in zip(fits, plot_trees(fits, out)):
            paths[f"tree_{a}"] = p
    return paths
