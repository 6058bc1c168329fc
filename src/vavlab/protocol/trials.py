"""The trials of the evaluation protocol and what a worker process runs for one.

Five kinds of trial (:class:`ProtocolTrial`), each in its own folder ``trials/<trial_id>/``:

- ``train``: :func:`vavlab.rl.train.train` of one preset and seed on the training period
  (``train/``: its checkpoints ``checkpoints/ep_NNN/model.zip``, one per training episode,
  resumable);
- ``validation``: one checkpoint of a training trial deployed on the validation period;
- ``test``: the selected checkpoint deployed on one test period;
- ``rules``: the IF-THEN rules extracted (:func:`vavlab.extract.extract`, the defaults of
  ``vavlab extract``) from the selected checkpoint's *validation* deployment (never from a test
  deployment: the rules do not see the test period) into ``extract/``, then deployed on one test
  period (:func:`vavlab.extract.controller.deploy_rules`, ``sim/``);
- ``baseline``: a named controller (:func:`vavlab.controllers.make_controller` with its
  keyword arguments) on one period (the validation period or a test period).

Deployments go through :func:`vavlab.env.run.simulate` (``sim/``: ``timeseries.parquet``,
``kpis.json``, ...). :func:`execute_trial` is the job of a worker: the trial runner of
:mod:`vavlab.parallel.trials` around the run (``DONE.json`` written last, with the KPIs and the
daily energy in its summary), ``FAILED.json`` with the error and traceback when it raises, as
a sweep trial (:mod:`vavlab.sweep.trial`).

A trial's folder is named by readable fields and a hash of all its inputs (file contents of
the weather, building and any controller input file included; a deployment names its training
trial by id, whose hash holds every training setting of the preset; a rules trial its validation
trial by id), so a changed setting or a changed preset makes a new trial instead of reusing old
results.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vavlab.errors import ConfigError, InputFileError
from vavlab.io.layout import SIM_DIR, TRAIN_DIR, trial_name
from vavlab.io.stages import inputs_hash
from vavlab.parallel import trials as runner
from vavlab.spec import RunSpec

__all__ = [  # SIM_DIR, TRAIN_DIR: vavlab.io.layout's
    "EXTRACT_DIR",
    "KINDS",
    "SIM_DIR",
    "TRAIN_DIR",
    "ProtocolTrial",
    "checkpoint_episodes",
    "checkpoint_model",
    "completed",
    "crash_outcome",
    "execute_trial",
    "failure",
    "kwarg_digest_key",
    "run_trial",
]

KINDS = ("train", "validation", "test", "rules", "baseline")
#: Folder of a rules trial holding the extraction (``rules.json``, ``rules.md``, ..., ``tree_metrics.csv``).
EXTRACT_DIR = "extract"


@dataclass(frozen=True)
class ProtocolTrial:
    """One run of the protocol: everything its results depend on.

    Attributes
    ----------
    kind : str
        ``train``, ``validation``, ``test``, ``rules`` or ``baseline``.
    row : str
        The table row it belongs to: the preset name (learned), ``<preset row>/rules`` (rules) or
        the baseline's label.
    period : str
        ``train``, ``validation`` or the test period's name.
    spec : RunSpec
        Period, weather, building, steps (the training seed in ``spec.seed`` for ``train``).
    seed : int, optional
        Training seed (learned trials; None for baselines).
    controller : str
        ``drl`` (learned), ``rules`` (rules) or the baseline's controller name.
    controller_kwargs : mapping
        Keyword arguments of the baseline's controller (JSON-able).
    train : mapping
        ``train`` only: the full :meth:`vavlab.rl.config.TrainConfig.as_dict` (part of the identity).
    source : str, optional
        Deployments: the id of the training trial whose checkpoint is deployed; rules: the id of
        the validation trial of the selected checkpoint the rules are extracted from.
    checkpoint : int, optional
        Deployments and rules: the checkpoint's episode number.
    model : str, optional
        Deployments: absolute path of the checkpoint's ``model.zip`` (not part of the identity).
    source_dir : str, optional
        Rules: absolute path of the source validation trial's deployment folder (its ``sim/``:
        ``decisions.parquet``, ``metadata.json``; not part of the identity, ``source`` is).
    digests : mapping
        SHA-256 (16 hex) of the input files: ``weather``, ``building`` and, for a controller
        keyword argument naming a file, :func:`kwarg_digest_key` (its path is then left out of
        the identity, its content is in).
    """

    kind: str
    row: str
    period: str
    spec: RunSpec
    seed: int | None = None
    controller: str = "drl"
    controller_kwargs: Mapping[str, Any] = field(default_factory=dict)
    train: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = None
    checkpoint: int | None = None
    model: str | None = None
    digests: Mapping[str, str] = field(default_factory=dict)
    source_dir: str | None = None

    def inputs(self) -> dict[str, Any]:
        """JSON-able inputs: the trial's identity (absolute paths left out, file digests in)."""
        spec = self.spec.to_dict()
        spec.pop("weather")
        spec.pop("building")
        train = dict(self.train)
        if "run" in train:
            run = dict(train["run"])
            run.pop("weather", None)
            run.pop("building", None)
            train["run"] = run
        return {
            "kind": self.kind,
            "row": self.row,
            "period": self.period,
            "spec": spec,
            "seed": self.seed,
            "controller": self.controller,
            "controller_kwargs": {
                k: v for k, v in self.controller_kwargs.items() if kwarg_digest_key(k) not in self.digests
            },
            "train": train,
            "source": self.source,
            "checkpoint": self.checkpoint,
            "digests": dict(self.digests),
        }

    @property
    def trial_id(self) -> str:
        """Folder name: readable fields and a hash of all inputs."""
        parts = [self.kind, self.row, self.period]
        if self.seed is not None:
            parts.append(f"s{self.seed}")
        if self.checkpoint is not None:
            parts.append(f"ep{self.checkpoint:03d}")
        return trial_name(parts, inputs_hash(self.inputs()))


def kwarg_digest_key(name: str) -> str:
    """Key of ``digests`` for the file named by controller keyword argument ``name``."""
    return f"kwarg:{name}"


def _deploy(trial: ProtocolTrial, folder: Path) -> dict[str, Any]:
    from vavlab.controllers import make_controller
    from vavlab.env.run import simulate
    from vavlab.kpi.metrics import daily_energy_kwh

    if trial.kind == "baseline":
        ctrl = make_controller(trial.controller, **dict(trial.controller_kwargs))
        inputs = {k: v for k, v in trial.controller_kwargs.items() if kwarg_digest_key(k) in trial.digests}
    else:
        if trial.model is None or not Path(trial.model).is_file():
            raise InputFileError(
                f"checkpoint model {trial.model} of training trial {trial.source} is missing. "
                "Fix: rerun the protocol (the training trial is redone when its checkpoints are gone)"
            )
        from vavlab.rl.policy import drl_controller

        ctrl = drl_controller(trial.model, name=f"drl_{trial.row}")
        inputs = {"model": trial.model}
    res = simulate(ctrl, folder / SIM_DIR, spec=trial.spec, controller_inputs=inputs, progress=False, plots=False)
    daily = daily_energy_kwh(res.timeseries)
    return {
        "kpis": dict(res.kpis),
        "daily_energy_kWh": {str(k): float(v) for k, v in daily.items()},
        "simulation_wall_s": res.wall_time_s,
    }


def _rules(trial: ProtocolTrial, folder: Path) -> dict[str, Any]:
    """Extract the rules from the source validation deployment into ``extract/``, deploy them into ``sim/``."""
    from vavlab.extract import extract
    from vavlab.extract.controller import deploy_rules
    from vavlab.kpi.metrics import daily_energy_kwh

    source = Path(trial.source_dir) if trial.source_dir is not None else None
    if source is None or not (source / "decisions.parquet").is_file():
        raise InputFileError(
            f"the validation deployment {source} of trial {trial.source} (the selected checkpoint's, the rules' "
            "source) has no decisions.parquet. Fix: rerun the protocol (the validation trial is redone when its "
            "results are gone)"
        )
    extracted = extract(source, folder / EXTRACT_DIR, refine=0)  # the defaults of `vavlab extract`
    res, never = deploy_rules(folder / EXTRACT_DIR / "rules.json", folder / SIM_DIR, trial.spec, plots=False)
    daily = daily_energy_kwh(res.timeseries)
    return {
        "kpis": dict(res.kpis),
        "daily_energy_kWh": {str(k): float(v) for k, v in daily.items()},
        "simulation_wall_s": res.wall_time_s,
        "n_rules": {str(k): int(v) for k, v in extracted.rules.n_rules.items()},
        "never_fired": never,
    }


def checkpoint_episodes(train_dir: str | Path) -> list[int]:
    """Episode numbers of the checkpoints with a model under ``train_dir/checkpoints``."""
    root = Path(train_dir) / "checkpoints"
    found = []
    for folder in root.glob("ep_*"):
        if folder.is_dir() and (folder / "model.zip").is_file() and folder.name[3:].isdigit():
            found.append(int(folder.name[3:]))
    return sorted(found)


def checkpoint_model(train_dir: str | Path, episode: int) -> Path:
    """Path of the model zip of checkpoint ``episode`` under ``train_dir``."""
    return Path(train_dir) / "checkpoints" / f"ep_{int(episode):03d}" / "model.zip"


def _train(trial: ProtocolTrial, folder: Path) -> dict[str, Any]:
    from vavlab.rl.config import TrainConfig
    from vavlab.rl.train import train

    config = TrainConfig.from_dict(trial.train)
    result = train(config, folder / TRAIN_DIR, resume=True, progress=False)
    eps = result.episodes
    learning = eps[eps["kind"] == "train"]
    return {
        "checkpoints": checkpoint_episodes(folder / TRAIN_DIR),
        "kpis": dict(result.deployment_kpis),  # the final model on the training period
        "episodes": int(config.episodes),
        "train_episode_wall_s": [float(v) for v in learning["wall_s"]],
        "train_wall_s": float(eps["wall_s"].sum()),
    }


def run_trial(trial: ProtocolTrial, folder: str | Path) -> dict[str, Any]:
    """Run one trial into ``folder`` (no failure handling); its JSON-able summary."""
    if trial.kind not in KINDS:
        raise ConfigError(f"unknown trial kind {trial.kind!r}; one of {', '.join(KINDS)}")
    folder = Path(folder)
    if trial.kind == "train":
        return _train(trial, folder)
    return _rules(trial, folder) if trial.kind == "rules" else _deploy(trial, folder)


def execute_trial(trial: ProtocolTrial, folder: str | Path) -> dict[str, Any]:
    """What a worker runs for one trial: :func:`vavlab.parallel.trials.execute` around :func:`run_trial`.

    Never raises for a failing trial (KeyboardInterrupt passes). Returns ``{"trial_id", "status":
    "done" | "failed", ...}``: the summary (``kpis``, ...) or the ``error``; the same facts are in
    ``folder/DONE.json`` or ``folder/FAILED.json``.
    """
    return runner.execute(
        folder,
        trial_id=trial.trial_id,
        stage=trial.kind,
        inputs=trial.inputs(),
        record={
            "trial_id": trial.trial_id,
            **trial.inputs(),
            "model": trial.model,
            **({"source_dir": trial.source_dir} if trial.source_dir is not None else {}),
        },
        run=lambda f: run_trial(trial, f),
        pools_on_failure=False,
    )


def crash_outcome(trial: ProtocolTrial, folder: Path, exc: BaseException, what: str) -> dict[str, Any]:
    """Record a trial that brought back no outcome (its worker died, or it could not start) as failed."""
    return runner.crash_record(folder, trial.trial_id, exc, what, with_pid=False)


def completed(trial: ProtocolTrial, folder: str | Path) -> dict[str, Any] | None:
    """The ``DONE.json`` marker of ``folder`` when it holds this trial's complete results, else None."""
    return runner.completed(folder, trial.kind, trial.inputs())


def failure(folder: str | Path) -> dict[str, Any] | None:
    """The ``FAILED.json`` record of ``folder``, or None."""
    return runner.failure(folder)
