"""``vavlab sweep``: expand a spec into trials, run those not done, write the summary.

Layout of ``out_dir``:

- ``sweep.json``: the spec's name and the trials (their inputs and folder names);
- ``trials/<trial_id>/``: one folder per trial: ``trial.json``, the run's own outputs
  (``simulate`` files, or ``train/`` for drl), ``STARTED.json``, then ``DONE.json`` (written last:
  the trial is complete) or ``FAILED.json`` (error and traceback);
- ``trials.parquet``, ``summary.parquet``, ``summary.md`` (:mod:`vavlab.sweep.summary`).

Resume: a rerun skips every trial whose ``DONE.json`` matches its inputs; failed, interrupted
and new trials run. A trial folder is named by a hash of the trial's inputs (file contents
included), so changing a setting makes a new trial instead of reusing old results.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from vavlab.io import layout
from vavlab.io.results import write_json_atomic
from vavlab.parallel import TrialProgress, available_cpus, check_engine, check_jobs
from vavlab.parallel.trials import pending
from vavlab.sweep.engines import run_trials
from vavlab.sweep.spec import SweepSpec, Trial, load_spec
from vavlab.sweep.summary import write_summary
from vavlab.sweep.trial import completed


@dataclass
class SweepResult:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    out_dir : Path
    trials : list of Trial
    skipped : list of str
        Trial ids found complete and not rerun.
    outcomes : dict
        Trial id -> outcome of the trials run now (see :func:`vavlab.sweep.trial.execute_trial`).
    table, stats : DataFrame
        trials.parquet and summary.parquet.
    wall_time_s : float
    """

    out_dir: Path
    trials: list[Trial]
    skipped: list[str]
    outcomes: dict[str, dict[str, Any]]
    table: pd.DataFrame
    stats: pd.DataFrame
    wall_time_s: float
    failed: list[str] = field(default_factory=list)

    @property
    def summary_md(self) -> Path:
        return self.out_dir / layout.SUMMARY_MD


def run_sweep(
    spec: SweepSpec | str | Path,
    out_dir: str | Path,
    *,
    jobs: int | None = None,
    engine: str = "local",
    address: str | None = None,
    progress: bool = True,
) -> SweepResult:
    """Run (or resume) a sweep into ``out_dir``; see the module docstring.

    Parameters
    ----------
    spec : SweepSpec or path
        The spec or its TOML file (:func:`vavlab.sweep.spec.load_spec`).
    out_dir : path
        Sweep folder (created).
    jobs : int, optional
        Trials at once (default: the CPUs this process may use). Ray with ``address``: the
        cluster's CPUs decide.
    engine : str
        ``local`` (process pool, default), ``ray`` or ``serial`` (in this process).
    address : str, optional
        Ray cluster address (``--engine ray`` only).
    progress : bool
        Progress bar over trials.
    """
    t0 = time.perf_counter()
    check_engine(engine, address)
    jobs = available_cpus() if jobs is None else check_jobs(jobs)
    spec = spec if isinstance(spec, SweepSpec) else load_spec(spec)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    trials = spec.trials()
    folders = [layout.trial_dir(out, t.trial_id) for t in trials]
    write_json_atomic(
        out / layout.SWEEP_FILE,
        {
            "name": spec.name,
            "n_trials": len(trials),
            "trials": [{"trial_id": t.trial_id, **t.inputs()} for t in trials],
        },
    )
    todo_at, skipped = pending(trials, folders, completed)
    todo = [(trials[i], folders[i]) for i in todo_at]
    outcomes: dict[str, dict[str, Any]] = {}
    bar = TrialProgress(len(trials), desc="vavlab sweep", enabled=progress, skipped=len(skipped))

    def on_done(trial: Trial, outcome: dict[str, Any]) -> None:
        outcomes[trial.trial_id] = outcome
        bar.done(trial, outcome)

    try:
        run_trials(
            [t for t, _ in todo],
            [f for _, f in todo],
            engine=engine,
            jobs=jobs,
            address=address,
            on_start=bar.start,
            on_done=on_done,
        )
    finally:
        bar.close()
    table, stats = write_summary(out, spec.name, trials, folders)
    failed = table.loc[table["status"] != "done", "trial_id"].tolist()
    return SweepResult(out, trials, skipped, outcomes, table, stats, time.perf_counter() - t0, failed)
