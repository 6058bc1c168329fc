"""Where trials run: the engines of :mod:`vavlab.parallel`, one job per trial.

Every engine runs :func:`vavlab.sweep.trial.execute_trial` once per trial and calls
``on_start(trial)`` / ``on_done(trial, outcome)`` in the driver; ``outcome`` is the dict
execute_trial returns (status ``done`` or ``failed``). A trial whose worker died (or that
could not start) is recorded as failed, with a ``FAILED.json`` in its folder. The trial
runner and the engines themselves (serial, spawn process pool, Ray; the single-thread worker
environment) are :mod:`vavlab.parallel`, which the protocol and :func:`vavlab.study.reproduce`
use too.

On KeyboardInterrupt (Ctrl-C, SIGINT) the engines cancel the trials not started, stop the
running workers and re-raise: a trial without its ``DONE.json`` is simply run again next time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vavlab import parallel
from vavlab.parallel import ENGINES, available_cpus
from vavlab.parallel import trials as runner
from vavlab.sweep.spec import Trial
from vavlab.sweep.trial import execute_trial

__all__ = ["ENGINES", "available_cpus", "run_local", "run_ray", "run_serial", "run_trials"]

OnStart = Callable[[Trial], None]
OnDone = Callable[[Trial, dict[str, Any]], None]


def run_trials(
    trials: Sequence[Trial],
    folders: Sequence[Path],
    *,
    engine: str,
    jobs: int = 1,
    address: str | None = None,
    on_start: OnStart,
    on_done: OnDone,
) -> None:
    """Run each trial into its folder on ``engine`` (:func:`vavlab.parallel.trials.run_trials`)."""
    runner.run_trials(
        execute_trial,
        trials,
        folders,
        engine=engine,
        jobs=jobs,
        address=address,
        on_start=lambda i: on_start(trials[i]),
        on_done=lambda i, outcome: on_done(trials[i], outcome),
    )


def run_serial(trials: Sequence[Trial], folders: Sequence[Path], *, on_start: OnStart, on_done: OnDone) -> None:
    """Run the trials one after another in this process."""
    run_trials(trials, folders, engine="serial", on_start=on_start, on_done=on_done)


def run_local(
    trials: Sequence[Trial], folders: Sequence[Path], *, jobs: int, on_start: OnStart, on_done: OnDone
) -> None:
    """Run the trials on a spawn process pool of ``jobs`` workers, one fresh process per trial."""
    parallel.check_jobs(jobs)
    run_trials(trials, folders, engine="local", jobs=jobs, on_start=on_start, on_done=on_done)


def run_ray(
    trials: Sequence[Trial],
    folders: Sequence[Path],
    *,
    jobs: int,
    address: str | None,
    on_start: OnStart,
    on_done: OnDone,
) -> None:
    """Run the trials as Ray tasks (one CPU and one fresh worker process each); see :func:`vavlab.parallel.run_ray`."""
    run_trials(trials, folders, engine="ray", jobs=jobs, address=address, on_start=on_start, on_done=on_done)
