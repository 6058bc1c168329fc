"""The Python entry points: :func:`run` (one closed loop in memory), :func:`train` (train and
deploy the SAC agent) and :func:`extract_rules` (rules from a DRL deployment).

``import vavlab`` makes them reachable as ``vavlab.run``, ``vavlab.train`` and
``vavlab.extract_rules`` without importing them (lazy module attributes); they take the
defaults of ``vavlab simulate``, ``vavlab train`` and ``vavlab extract``.

:func:`run` names controllers as the command line does (through
:func:`vavlab.controllers.make_controller`) and writes nothing: the :class:`~vavlab.env.run.Result`
holds the time series, KPIs, plant design and metadata, and ``result.save(DIR)`` writes the
files of ``vavlab simulate --out DIR``. :func:`train` writes its checkpoints and model into
its folder (training resumes from them); :func:`extract_rules` keeps its files only where
asked to.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vavlab.control.base import Controller
from vavlab.controllers import make_controller
from vavlab.env.run import Result, run_closed_loop
from vavlab.errors import ConfigError, InputError, InputTypeError
from vavlab.io.results import write_json_atomic, write_parquet_atomic
from vavlab.spec import Period, RunSpec

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd

    from vavlab.control.hybrid import HybridController
    from vavlab.extract.pipeline import ExtractResult
    from vavlab.rl.config import TrainConfig
    from vavlab.rl.train import TrainResult

__all__ = ["Period", "Result", "RunSpec", "extract_rules", "run", "train"]

#: The training preset of :func:`train` without a ``config`` (the default of ``vavlab train --preset``).
DEFAULT_PRESET = "vavlab"


def run(controller: str | Controller, spec: RunSpec | None = None, *, progress: bool = False, **options: Any) -> Result:
    """Run one controller in closed loop over ``spec``'s period, in memory.

    EnergyPlus works in a temporary folder, removed at the end; nothing else is written until
    :meth:`Result.save <vavlab.env.run.Result.save>`.

    Parameters
    ----------
    controller : str or Controller
        A name as ``vavlab simulate --controller`` takes it (``"a2006"``, ``"g36"``,
        ``"reference"``, ``"g36+0.5K"``, ``"drl"``, ``"rules"``, ``"search"``), or a
        :class:`~vavlab.control.base.Controller` object.
    spec : RunSpec, optional
        Period, weather, building, steps, forecast error, seed and sizing (default:
        ``RunSpec()``, the defaults of ``vavlab simulate``: July in Chicago, the generated
        small office).
    progress : bool
        Show a progress bar.
    **options
        The controller's keyword arguments for :func:`~vavlab.controllers.make_controller`
        (``model=PATH`` for ``"drl"``, ``rules=PATH`` for ``"rules"``, ``params=PATH`` for
        ``"search"``, ``zone_offset=`` ...); recorded in ``metadata["inputs"]["controller_inputs"]``.
        Only with a name.

    Returns
    -------
    Result
        ``timeseries``, ``kpis`` (what ``kpis.json`` holds), ``design``, ``metadata`` and
        ``save(dir)``.

    Raises
    ------
    InputTypeError
        ``controller`` is neither a name nor a Controller, or ``spec`` is not a RunSpec.
    ConfigError
        An unknown controller name, options given with a Controller object, or settings the
        run cannot use (dates outside the weather file ...).
    """
    if spec is not None and not isinstance(spec, RunSpec):
        raise InputTypeError(
            f"spec must be a vavlab.spec.RunSpec, got {type(spec).__name__} {spec!r}. "
            'Fix: e.g. RunSpec(start="07-03", end="07-03")'
        )
    spec = RunSpec() if spec is None else spec
    if isinstance(controller, Controller):
        if options:
            raise ConfigError(
                f"options {sorted(options)} are the keyword arguments of a controller made by name, "
                f"but a Controller object ({controller.name}) was given. Fix: pass the name instead "
                "(e.g. run('drl', model=PATH)), or make the object with these arguments yourself"
            )
        return run_closed_loop(controller, spec, progress=progress)
    if not isinstance(controller, str):
        raise InputTypeError(
            f"controller must be a name or a Controller, got {type(controller).__name__} {controller!r}. "
            'Fix: e.g. vavlab.run("g36") or vavlab.run(make_controller("g36"))'
        )
    ctrl = make_controller(controller, **options)
    return run_closed_loop(ctrl, spec, controller_inputs=options, progress=progress)


def train(
    config: TrainConfig | None = None,
    *,
    out_dir: str | Path,
    preset: str = DEFAULT_PRESET,
    resume: bool = True,
    progress: bool = False,
    **overrides: Any,
) -> TrainResult:
    """Train the SAC supervisory agent, then deploy it once: ``vavlab train`` in Python.

    Training writes by nature: ``out_dir`` receives the checkpoints (``checkpoints/``, for
    resuming), TensorBoard logs (``tb/``), ``episodes.csv``, ``summary.json``, the final
    ``model.zip`` and the deployment's ``simulate`` files (``deployment/``), as
    :func:`vavlab.rl.train.train` lists them; it is used as every command uses ``--out``
    (locked, marked ``INCOMPLETE`` until done).

    Parameters
    ----------
    config : TrainConfig, optional
        The settings whole (:class:`vavlab.rl.config.TrainConfig`). Default: the ``preset``'s
        settings with ``overrides`` on top.
    out_dir : path
        Output folder (required, as ``--out``).
    preset : str
        Training preset without ``config`` (:data:`vavlab.rl.presets.PRESETS`): ``"vavlab"``
        (the default, as ``vavlab train``) or ``"paper"`` (Table 2 of the paper).
    resume : bool
        Continue from the last complete checkpoint in ``out_dir`` (default, as ``vavlab
        train``; its settings must equal these), or False: start afresh.
    progress : bool
        Show a progress bar over the episodes.
    **overrides
        :class:`~vavlab.rl.config.TrainConfig` fields set on top of the preset, e.g.
        ``episodes=6``, ``run=RunSpec(start="07-03", end="07-09", seed=1)``,
        ``actions="extended"``. Only without ``config``. ``search_params=PATH`` (a
        ``search.json`` of ``vavlab search``) also sets ``residual_prior="search"`` unless
        given, as ``--search-params`` does.

    Returns
    -------
    TrainResult
        ``model_path`` (``out_dir/model.zip``), ``episodes`` (the frame of ``episodes.csv``),
        ``deployment_kpis``, ``out_dir``, ``wall_time_s`` and ``extra`` (``summary.json``).

    Raises
    ------
    InputTypeError
        ``config`` is not a TrainConfig.
    ConfigError
        Overrides given with a ``config``, an unknown preset or field, settings out of range,
        or a checkpoint in ``out_dir`` made with other settings (``resume=True``).
    """
    from vavlab.rl.config import TrainConfig
    from vavlab.rl.train import train as train_sac

    if config is None:
        config = _preset_config(preset, overrides)
    elif not isinstance(config, TrainConfig):
        raise InputTypeError(
            f"config must be a vavlab.rl.config.TrainConfig, got {type(config).__name__}. "
            'Fix: e.g. TrainConfig.from_preset("vavlab", episodes=6), or pass the settings as keywords'
        )
    elif overrides or preset != DEFAULT_PRESET:
        given = sorted(overrides) + (["preset"] if preset != DEFAULT_PRESET else [])
        raise ConfigError(
            f"settings {given} were given with a whole config. Fix: pass either config= or the "
            "preset and settings (e.g. vavlab.train(out_dir=DIR, episodes=6)), or "
            "TrainConfig.from_preset(preset, **settings) as config"
        )
    return train_sac(config, out_dir, resume=resume, progress=progress)


def _preset_config(preset: str, overrides: dict[str, Any]) -> TrainConfig:
    """The TrainConfig of ``preset`` with ``overrides`` (unknown fields: ConfigError naming them)."""
    from dataclasses import fields

    from vavlab.rl.config import TrainConfig

    names = {f.name for f in fields(TrainConfig)} - {"preset"}
    unknown = sorted(set(overrides) - names)
    if unknown:
        raise ConfigError(
            f"unknown training setting(s) {unknown}. Fix: use TrainConfig fields: {', '.join(sorted(names))}"
        )
    if overrides.get("search_params") is not None and "residual_prior" not in overrides:
        overrides = {**overrides, "residual_prior": "search"}  # as --search-params: the tuned rule is the prior
    return TrainConfig.from_preset(preset, **overrides)


def extract_rules(
    source: str | Path | Result | pd.DataFrame,
    *,
    out_dir: str | Path | None = None,
    refine: int = 0,
    teacher: Callable[[np.ndarray], np.ndarray] | HybridController | None = None,
    weather: str | Path | None = None,
    start: str | None = None,
    end: str | None = None,
    seed: int = 0,
    max_leaves: int | None = None,
    deploy: bool = False,
    exclude_own_measurement: bool | None = None,
    spec: RunSpec | None = None,
    period: Period | str | tuple[str, str] | None = None,
) -> ExtractResult:
    """Extract IF-THEN rules from a DRL deployment: ``vavlab extract`` in Python.

    The extraction (:func:`vavlab.extract.extract`) writes its exports as it goes; without
    ``out_dir`` it works in a temporary folder, removed at the end, so nothing is kept and
    the rules are in memory only (``result.paths`` is then empty). To write the rule set
    afterwards: :func:`vavlab.extract.save_rules` (``rules.json``), or
    :func:`vavlab.extract.to_markdown`, ``to_python``, ``to_structured_text``,
    :func:`vavlab.extract.write_bas_exports`. With ``out_dir`` every file of ``vavlab extract
    --out DIR`` is written there (rules.json, rules.md, rules.py, rules.st, the BAS exports,
    tree_metrics.csv, tree_tradeoff.csv, the tree figures; refine/ and rule usage as asked).

    Parameters
    ----------
    source : path, Result or DataFrame
        A DRL deployment folder (``decisions.parquet``, ``kpis.json``, ``metadata.json``;
        ``model.zip`` or the model its metadata names for ``refine``), or the ``--out`` folder
        of ``vavlab train`` (its ``deployment/`` is read); or the :class:`Result` of
        ``vavlab.run("drl", model=...)``; or a decisions frame alone (``Result.decisions``,
        ``decisions.parquet``: the observation and action columns of the decision instants).
        A frame carries no plant design: the observation is read from its columns and the
        damper's lower bound is 0 instead of the plant's minimum-OA position, so its rules can
        differ from those of the folder or Result it came from; pass those for the extraction
        of ``vavlab extract``.
    out_dir : path, optional
        Folder for the exports (used as every command uses ``--out``). None: none kept.
    refine : int
        Closed-loop (DAgger) refinement iterations (default 0, as ``vavlab extract``).
    teacher : callable or HybridController, optional
        The DRL policy that labels the states of the refinement. Default, as ``vavlab
        extract``: the model of a folder or Result source
        (:func:`vavlab.controllers.deployment_teacher`); a frame source needs it for ``refine``.
    weather, start, end : optional
        Weather and period of the refinement and ``deploy`` runs (default: the deployment's).
    period : Period, str or (start, end), optional
        The same period in one argument (anything :meth:`vavlab.spec.Period.of` reads, e.g.
        ``"07-10..07-12"``); not with ``start``/``end``.
    seed : int
        CV fold shuffle and simulation seed (default 0).
    max_leaves : int, optional
        Upper bound on the rules per action (default: up to 32).
    deploy : bool
        Deploy the rules once and report their usage.
    exclude_own_measurement : bool, optional
        Leave each action's own measured value out of its tree (default: kept for
        paper-action models, left out for extended-action models; docs/rules.md).
    spec : RunSpec, optional
        A frame source only: the run the decisions came from, whose weather, period and seed
        the ``refine``/``deploy`` runs start from (default ``RunSpec()``).

    Returns
    -------
    ExtractResult
        ``rules`` (the :class:`~vavlab.extract.RuleBook`), ``fits`` (the trees), ``metrics``
        (``tree_metrics.csv``), ``tradeoff``, ``refinement``, ``usage``, ``never_fired`` and
        ``paths`` (the files written under ``out_dir``).

    Raises
    ------
    InputTypeError
        ``source`` is none of the above, or ``spec`` is given with a folder or Result.
    InputError
        A Result without decisions (a baseline run).
    InputFileError
        A folder without ``decisions.parquet``.
    ConfigError
        ``refine > 0`` without a teacher (no model found), settings out of range, ``period``
        together with ``start``/``end``.
    """
    import pandas as pd

    if period is not None:
        if start is not None or end is not None:
            raise ConfigError(
                f"period {period!r} is given together with start={start!r}/end={end!r}. "
                "Fix: give either period or start and end"
            )
        start, end = Period.of(period).as_tuple()

    from vavlab.controllers import deployment_teacher
    from vavlab.extract import extract

    if spec is not None and not isinstance(source, pd.DataFrame):
        raise InputTypeError(
            "spec is only used with a decisions frame as the source: a folder or Result records its run. "
            "Fix: leave out spec (weather=, start=, end= change the refinement period)"
        )
    with tempfile.TemporaryDirectory(prefix="vavlab-extract-") as tmp:
        folder = _deployment_folder(source, Path(tmp) / "deployment", spec)
        if teacher is None and refine > 0 and not isinstance(source, pd.DataFrame):
            teacher = deployment_teacher(folder)
        result = extract(
            folder,
            Path(tmp) / "rules" if out_dir is None else out_dir,
            teacher=teacher,
            refine=refine,
            weather=weather,
            start=start,
            end=end,
            seed=seed,
            max_leaves=max_leaves,
            deploy=deploy,
            exclude_own_measurement=exclude_own_measurement,
        )
    if out_dir is None:
        result.paths = {}  # removed with the temporary folder
    return result


def _deployment_folder(source: Any, tmp: Path, spec: RunSpec | None) -> Path:
    """The deployment folder of ``source``: itself, or ``tmp`` holding the Result's or frame's files."""
    import pandas as pd

    if isinstance(source, (str, Path)):
        return Path(source)
    if isinstance(source, Result):
        if source.decisions is None:
            raise InputError(
                f"the Result of controller '{source.controller}' has no decisions (a baseline). "
                'Fix: extract from the Result of a DRL run, e.g. vavlab.run("drl", model=PATH)'
            )
        tmp.mkdir(parents=True)
        source.write(tmp, plots=False)  # the files of Result.save, read as a deployment folder
        return tmp
    if not isinstance(source, pd.DataFrame):
        raise InputTypeError(
            f"source must be a deployment folder, a vavlab Result or a decisions frame, got "
            f'{type(source).__name__}. Fix: e.g. vavlab.extract_rules("results/train")'
        )
    if spec is not None and not isinstance(spec, RunSpec):
        raise InputTypeError(f"spec must be a vavlab.spec.RunSpec, got {type(spec).__name__} {spec!r}")
    tmp.mkdir(parents=True)
    write_parquet_atomic(tmp / "decisions.parquet", source)
    write_json_atomic(tmp / "kpis.json", {})
    write_json_atomic(tmp / "metadata.json", {"run_spec": (spec or RunSpec()).to_dict()})
    return tmp
