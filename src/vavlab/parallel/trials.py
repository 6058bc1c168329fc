"""Trials: jobs that each run into their own folder, resumable, with their failures recorded.

The one trial runner of vavlab: the trials of :mod:`vavlab.sweep` and of :mod:`vavlab.protocol`
go through it. A *trial* is a resumable stage (:func:`vavlab.io.stages.run_stage`) with a
``trial_id``, a stage name and JSON-able inputs, run into its folder (``trials/<trial_id>/``,
files named in :mod:`vavlab.io.layout`):

- :func:`execute` is what a worker runs: ``trial.json`` first, then the stage (``STARTED.json``,
  the outputs, ``DONE.json`` written last, its summary with the worker's process id and thread
  pools). A trial that raises writes ``FAILED.json`` (error, traceback, process id, wall time)
  and returns it: the other trials go on. KeyboardInterrupt passes.
- :func:`completed` is the resume check: the ``DONE.json`` of the same stage and inputs, so a
  rerun skips a complete trial; one without it (interrupted, half written, failed) is redone
  (:func:`pending`).
- :func:`run_trials` runs trials on an engine of :mod:`vavlab.parallel.engine`; a trial whose
  worker died, or that could not start, is recorded as failed (:func:`crash_record`).
- :class:`TrialProgress` is the progress bar over trials: done, running, failed.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Protocol

from vavlab.io.layout import FAILED, TRIAL_FILE
from vavlab.io.results import write_json_atomic
from vavlab.io.stages import inputs_hash, read_marker, run_stage
from vavlab.parallel.engine import run_jobs, thread_pools

__all__ = [
    "HasTrialId",
    "TrialProgress",
    "completed",
    "crash_record",
    "execute",
    "failure",
    "pending",
    "run_trials",
]


class HasTrialId(Protocol):
    """A trial: anything with a ``trial_id`` (its folder's name)."""

    @property
    def trial_id(self) -> str: ...


def execute(
    folder: str | Path,
    *,
    trial_id: str,
    stage: str,
    inputs: Mapping[str, Any],
    record: Mapping[str, Any],
    run: Callable[[Path], Mapping[str, Any]],
    pools_on_failure: bool = True,
) -> dict[str, Any]:
    """Run one trial into ``folder`` as a resumable stage; never raises for a failing trial.

    Parameters
    ----------
    folder : path
        The trial's folder (created).
    trial_id : str
    stage : str
        Stage name of its ``DONE.json`` (a marker of another stage never matches).
    inputs : mapping
        Everything its results depend on (its hash is in ``DONE.json``).
    record : mapping
        Written to ``trial.json`` before the run.
    run : callable
        ``run(folder)`` produces the outputs and returns a JSON-able summary.
    pools_on_failure : bool
        Whether ``FAILED.json`` lists the worker's thread pools (the sweep's records do, the
        protocol's do not).

    Returns
    -------
    dict
        ``{"trial_id", "status": "done", "wall_time_s", **summary}`` (the summary with ``pid``
        and ``thread_pools``) or the failure record ``{"trial_id", "status": "failed", "error",
        "traceback", "pid", ["thread_pools",] "wall_time_s", "failed_utc"}`` also in ``FAILED.json``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / FAILED).unlink(missing_ok=True)
    write_json_atomic(folder / TRIAL_FILE, dict(record))
    t0 = time.perf_counter()

    def body(f: Path) -> dict[str, Any]:
        return {**run(f), "pid": os.getpid(), "thread_pools": thread_pools()}

    try:
        rec = run_stage(stage, folder, inputs, body)
    except Exception as exc:  # noqa: BLE001 - a failing trial is recorded, the others go on
        failed: dict[str, Any] = {
            "trial_id": trial_id,
            "status": "failed",
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(),
            "pid": os.getpid(),
        }
        if pools_on_failure:
            failed["thread_pools"] = thread_pools()
        failed["wall_time_s"] = time.perf_counter() - t0
        failed["failed_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
        write_json_atomic(folder / FAILED, failed)
        return failed
    return {"trial_id": trial_id, "status": "done", "wall_time_s": rec.wall_time_s, **rec.summary}


def crash_record(
    folder: str | Path, trial_id: str, exc: BaseException, what: str, *, with_pid: bool = True
) -> dict[str, Any]:
    """Record a trial that brought back no outcome (its worker died, or it could not start) as failed.

    Writes and returns ``{"trial_id", "status": "failed", "error": "<what>: <type>: <message>"}``
    (with ``"pid": null`` when ``with_pid``: the sweep's records have it, the protocol's not).
    """
    outcome: dict[str, Any] = {
        "trial_id": trial_id,
        "status": "failed",
        "error": f"{what}: {type(exc).__name__}: {exc}",
    }
    if with_pid:
        outcome["pid"] = None
    write_json_atomic(Path(folder) / FAILED, outcome)
    return outcome


def completed(folder: str | Path, stage: str, inputs: Mapping[str, Any]) -> dict[str, Any] | None:
    """The ``DONE.json`` of ``folder`` when it holds the complete results of ``stage`` with ``inputs``, else None."""
    marker = read_marker(folder)
    if marker is None or marker.get("stage") != stage:
        return None
    return marker if marker.get("inputs_hash") == inputs_hash({"stage": stage, **dict(inputs)}) else None


def failure(folder: str | Path) -> dict[str, Any] | None:
    """The ``FAILED.json`` record of a trial folder, or None."""
    return read_marker(folder, FAILED)


def pending(
    trials: Sequence[HasTrialId], folders: Sequence[Path], is_complete: Callable[[Any, Path], Any]
) -> tuple[list[int], list[str]]:
    """(indices of the trials to run, ids of those found complete): ``is_complete(trial, folder)``
    not None means complete."""
    todo: list[int] = []
    skipped: list[str] = []
    for i, (trial, folder) in enumerate(zip(trials, folders, strict=True)):
        if is_complete(trial, folder) is None:
            todo.append(i)
        else:
            skipped.append(trial.trial_id)
    return todo, skipped


def run_trials(
    job: Callable[[Any, Any], dict[str, Any]],
    trials: Sequence[HasTrialId],
    folders: Sequence[Path],
    *,
    engine: str,
    jobs: int = 1,
    address: str | None = None,
    on_start: Callable[[int], None] | None = None,
    on_done: Callable[[int, dict[str, Any]], None] | None = None,
    crash_pid: bool = True,
) -> list[dict[str, Any]]:
    """Run ``job(trial, folder)`` for each trial on ``engine`` (:func:`vavlab.parallel.run_jobs`).

    ``job`` is a module-level function (it is pickled to the workers) around :func:`execute`.
    ``on_start(i)`` / ``on_done(i, outcome)`` are called in the driver with the trial's index. A
    trial that brings back no outcome gets a :func:`crash_record` (``with_pid=crash_pid``).
    Returns the outcomes in order.
    """
    if not trials:
        return []
    return run_jobs(
        job,
        [(t, str(f) if engine == "ray" else f) for t, f in zip(trials, folders, strict=True)],
        engine=engine,
        jobs=jobs,
        address=address,
        on_start=on_start,
        on_done=on_done,
        on_crash=lambda i, exc, what: crash_record(folders[i], trials[i].trial_id, exc, what, with_pid=crash_pid),
    )


class TrialProgress:
    """tqdm bar over trials: done, running and failed, and the current wave (if any).

    Attributes
    ----------
    bar : tqdm
    finished, running, failed, skipped : int
        Trials done or failed in this run (skipped ones included), running now, failed, found
        complete and not run.
    wave : str
        Shown before the counts (e.g. the protocol's ``validation``).
    """

    def __init__(self, total: int, *, desc: str, enabled: bool = True, skipped: int = 0) -> None:
        from tqdm.auto import tqdm

        self.bar = tqdm(total=total, initial=skipped, desc=desc, unit="trial", disable=not enabled)
        self.finished = self.skipped = skipped
        self.running = 0
        self.failed = 0
        self.wave = ""
        self._show()

    def _show(self) -> None:
        counts = f"running {self.running}, failed {self.failed}"
        self.bar.set_postfix_str(f"{self.wave}: {counts}" if self.wave else counts)

    def set_wave(self, wave: str) -> None:
        """Name the wave of trials that runs now."""
        self.wave = wave
        self._show()

    def skip(self, n: int) -> None:
        """Count ``n`` trials that do not run (complete already, or blocked)."""
        self.skipped += n
        self.finished += n
        self.bar.update(n)

    def start(self, trial: HasTrialId | None = None) -> None:
        """A trial started."""
        self.running += 1
        self._show()

    def done(self, trial: HasTrialId, outcome: Mapping[str, Any]) -> None:
        """A trial ended with ``outcome`` (a failure is counted and its error written above the bar)."""
        self.running = max(0, self.running - 1)
        if outcome.get("status") != "done":
            self.failed += 1
            self.bar.write(f"trial {trial.trial_id} failed: {outcome.get('error')}")
        self.finished += 1
        self.bar.update(1)
        self._show()

    def close(self) -> None:
        self.bar.close()
