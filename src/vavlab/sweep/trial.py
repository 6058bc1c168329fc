"""One trial of a sweep: the only place where the sweep calls the simulation side of vavlab.

:func:`run_trial` runs a :class:`~vavlab.sweep.spec.Trial` into its folder and returns its
KPIs; :func:`check_preset`, :func:`check_period_text` and :func:`weather_search_dir` serve the
spec with the same code the runs use. (Besides this module, the sweep uses only the result
helpers and the layout of :mod:`vavlab.io`, the hashes of :mod:`vavlab.io.stages` and the trial
runner of :mod:`vavlab.parallel.trials`.) :func:`execute_trial` is what a worker process runs:
the trial runner's resumable stage around :func:`run_trial` (``DONE.json`` written last), a
``FAILED.json`` with the error and traceback when it raises, and facts about the worker
(process id, the thread count of every BLAS/OpenMP pool loaded, via threadpoolctl).

Worker processes run one BLAS/OpenMP thread: :data:`vavlab.parallel.SINGLE_THREAD_ENV` (set
by the engines of :mod:`vavlab.parallel` in the environment a worker starts with).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vavlab.errors import ConfigError
from vavlab.io.layout import FAILED, TRAIN_DIR, TRIAL_FILE
from vavlab.parallel import trials
from vavlab.sweep.spec import Trial

__all__ = [  # FAILED, TRIAL_FILE: vavlab.io.layout's
    "FAILED",
    "TRIAL_FILE",
    "TRIAL_STAGE",
    "check_period_text",
    "check_preset",
    "completed",
    "execute_trial",
    "failure",
    "run_trial",
    "weather_search_dir",
]

#: Stage name of a sweep trial (in its DONE.json).
TRIAL_STAGE = "trial"

#: Fields of a preset that come from the sweep's axes, not from the preset.
_FROM_AXES = ("start", "end", "weather", "building", "seed", "hvac_step_s", "timesteps_per_hour", "forecast_noise_std")


def weather_search_dir() -> Path:
    """Folder where a bare weather file name of a spec is looked up: EnergyPlus's WeatherData."""
    from vavlab.energyplus.install import weather_dir

    return weather_dir()


def check_period_text(start: str, end: str) -> None:
    """Raise ConfigError unless ``start``/``end`` are a :class:`vavlab.spec.Period` (calendar days, end >= start)."""
    from vavlab.spec import Period

    Period(start, end)


def check_preset(overrides: dict[str, Any]) -> None:
    """Raise TypeError/ValueError unless ``overrides`` are valid TrainConfig fields."""
    if not overrides:
        return
    from dataclasses import fields

    from vavlab.rl.config import TrainConfig

    names = {f.name for f in fields(TrainConfig)} - set(_FROM_AXES) - {"run"}
    bad = sorted(set(overrides) - names)
    if bad:
        taken = sorted(set(bad) & set(_FROM_AXES))
        hint = f" ({', '.join(taken)} come from the sweep's axes/fixed settings)" if taken else ""
        raise ConfigError(
            f"unknown training setting(s) {bad}{hint}. Fix: use TrainConfig fields: {', '.join(sorted(names))}"
        )
    TrainConfig(**overrides)  # its own checks


def run_trial(trial: Trial, out_dir: str | Path) -> dict[str, Any]:
    """Run one trial into ``out_dir``; returns ``{"kpis": {...}, ...}`` (JSON-able).

    Baselines: :func:`vavlab.env.run.simulate`. ``drl``: :func:`vavlab.rl.train.train` with the
    preset's settings on the trial's period, weather, building and seed (it resumes from its
    checkpoints when an interrupted trial is rerun), KPIs of its deterministic deployment.
    """
    from vavlab.spec import CostSettings, RunSpec

    out = Path(out_dir)
    spec = RunSpec(
        start=trial.start,
        end=trial.end,
        weather=trial.weather,
        building=trial.building,
        hvac_step_s=trial.hvac_step_s,
        timesteps_per_hour=trial.timesteps_per_hour,
        forecast_noise_std=trial.forecast_noise_std,
        seed=trial.seed,
        sizing=trial.sizing,
        ach=trial.ach,
        cost=CostSettings.from_dict(dict(trial.cost)),
    )
    if trial.controller == "drl":
        from vavlab.rl.config import TrainConfig
        from vavlab.rl.train import train

        trained = train(TrainConfig(run=spec, **dict(trial.train)), out / TRAIN_DIR, resume=True, progress=False)
        return {"kpis": dict(trained.deployment_kpis), "episodes": len(trained.episodes)}
    from vavlab.controllers import make_controller
    from vavlab.env.run import simulate

    res = simulate(make_controller(trial.controller), out, spec=spec, progress=False, plots=False)
    return {"kpis": dict(res.kpis), "simulation_wall_s": res.wall_time_s}


def execute_trial(trial: Trial, folder: str | Path) -> dict[str, Any]:
    """What a worker runs for one trial: :func:`vavlab.parallel.trials.execute` around :func:`run_trial`.

    Never raises for a failing trial (KeyboardInterrupt passes). Returns ``{"trial_id", "status":
    "done" | "failed", "kpis" | "error", "pid", "thread_pools", "wall_time_s"}``; the same facts
    are in ``folder/DONE.json`` (summary) or ``folder/FAILED.json``.
    """
    return trials.execute(
        folder,
        trial_id=trial.trial_id,
        stage=TRIAL_STAGE,
        inputs=trial.inputs(),
        record={
            "trial_id": trial.trial_id,
            **trial.inputs(),
            "weather_path": trial.weather,
            "building_path": trial.building,
        },
        run=lambda f: run_trial(trial, f),
    )


def completed(trial: Trial, folder: str | Path) -> dict[str, Any] | None:
    """The ``DONE.json`` marker of a trial folder when it holds this trial's complete results, else None."""
    return trials.completed(folder, TRIAL_STAGE, trial.inputs())


def failure(folder: str | Path) -> dict[str, Any] | None:
    """The ``FAILED.json`` record of a trial folder, or None."""
    return trials.failure(folder)
