"""Where trials run: in this process, on the standard library's process pool, or on Ray.

Every engine runs :func:`vavlab.sweep.trial.execute_trial` once per trial and calls
``on_start(trial)`` / ``on_done(trial, outcome)`` in the driver; ``outcome`` is the dict
execute_trial returns (status ``done`` or ``failed``).

- ``serial``: one after the other in the calling process (tests, debugging);
- ``local``: :class:`concurrent.futures.ProcessPoolExecutor` with the *spawn* start method and
  ``max_tasks_per_child=1``: each trial gets a fresh worker process (EnergyPlus keeps about
  0.7 MB per state in a process; a fresh process also frees a trial's torch and plant memory),
  started with :data:`~vavlab.sweep.trial.SINGLE_THREAD_ENV`;
- ``ray``: a Ray task per trial with ``max_calls=1`` (a fresh worker process per trial), one CPU
  each, ``runtime_env`` with the same single-thread environment; ``address`` connects to an
  existing cluster, without it a local one starts with ``jobs`` CPUs.

Threads would not help: about 70 % of a closed-loop run's CPU time is Python holding the GIL.
Workers are not pinned to a CPU (:class:`vavlab.env.system.HVACSystem` runs the co-simulation
with ``pin_cpu=False``), so the OS spreads them over the cores.

On KeyboardInterrupt (Ctrl-C, SIGINT) the engines cancel the trials not started, stop the
running workers and re-raise: a trial without its ``DONE.json`` is simply run again next time.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from vavlab.sweep.spec import Trial
from vavlab.sweep.trial import FAILED, SINGLE_THREAD_ENV, execute_trial

ENGINES = ("local", "ray", "serial")

OnStart = Callable[[Trial], None]
OnDone = Callable[[Trial, dict[str, Any]], None]


def available_cpus() -> int:
    """CPUs this process may run on (its affinity mask), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def single_thread_environment() -> Iterator[None]:
    """Set :data:`SINGLE_THREAD_ENV` in ``os.environ`` for the block (spawned workers inherit it).

    The driver's own, already loaded thread pools keep their size; only processes started
    inside the block see the variables. The previous values are restored afterwards.
    """
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
    os.environ.update(SINGLE_THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _crash_outcome(trial: Trial, folder: Path, exc: BaseException, what: str = "worker process died") -> dict[str, Any]:
    """Record a trial that brought back no outcome (its worker died, or it could not start) as failed."""
    from vavlab.io.results import write_json_atomic

    outcome = {
        "trial_id": trial.trial_id,
        "status": "failed",
        "error": f"{what}: {type(exc).__name__}: {exc}",
        "pid": None,
    }
    write_json_atomic(folder / FAILED, outcome)
    return outcome


def run_serial(trials: Sequence[Trial], folders: Sequence[Path], *, on_start: OnStart, on_done: OnDone) -> None:
    """Run the trials one after another in this process."""
    for trial, folder in zip(trials, folders):
        on_start(trial)
        on_done(trial, execute_trial(trial, folder))


def _stop_workers(executor: ProcessPoolExecutor) -> None:
    """Terminate running workers, cancel queued trials (Python 3.14 has terminate_workers())."""
    terminate = getattr(executor, "terminate_workers", None)
    if terminate is not None:  # pragma: no cover - Python >= 3.14
        terminate()
        return
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=10)
    executor.shutdown(wait=True, cancel_futures=True)


def run_local(
    trials: Sequence[Trial], folders: Sequence[Path], *, jobs: int, on_start: OnStart, on_done: OnDone
) -> None:
    """Run the trials on a spawn process pool of ``jobs`` workers, one fresh process per trial."""
    if jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {jobs}")
    if not trials:
        return
    with single_thread_environment():
        executor = ProcessPoolExecutor(
            max_workers=min(jobs, len(trials)), mp_context=multiprocessing.get_context("spawn"), max_tasks_per_child=1
        )
        pending: dict[Future, tuple[Trial, Path]] = {}
        try:
            for trial, folder in zip(trials, folders):
                pending[executor.submit(execute_trial, trial, folder)] = (trial, folder)
            workers = min(jobs, len(trials))
            started: set[Future] = set()
            while pending:
                # a future is "running" once queued to a worker (up to workers + 1): count at most `workers`
                for fut, (trial, _) in pending.items():
                    if len(started & pending.keys()) >= workers:
                        break
                    if fut not in started and (fut.running() or fut.done()):
                        started.add(fut)
                        on_start(trial)
                done, _ = wait(list(pending), timeout=1.0, return_when=FIRST_COMPLETED)
                for fut in done:
                    trial, folder = pending.pop(fut)
                    if fut not in started:
                        on_start(trial)
                    try:
                        outcome = fut.result()
                    except BrokenProcessPool as exc:  # a worker died (e.g. a crash in native code)
                        outcome = _crash_outcome(trial, folder, exc)
                    except Exception as exc:  # noqa: BLE001 - raised outside the trial's own error recording
                        outcome = _crash_outcome(trial, folder, exc, what="trial could not run")
                    on_done(trial, outcome)
        except BaseException:
            _stop_workers(executor)
            raise
        executor.shutdown(wait=True)


def run_ray(
    trials: Sequence[Trial],
    folders: Sequence[Path],
    *,
    jobs: int,
    address: str | None,
    on_start: OnStart,
    on_done: OnDone,
) -> None:
    """Run the trials as Ray tasks (one CPU and one fresh worker process each).

    Uses the Ray session of the caller when one is initialised; otherwise connects to
    ``address`` (an existing cluster: the sweep folder must be on a file system every node
    sees, with vavlab installed on every node) or starts a local cluster with ``jobs`` CPUs,
    shut down at the end.
    """
    try:
        import ray
    except ImportError:
        raise RuntimeError('--engine ray needs Ray. Fix: pip install "vavlab[ray]"') from None
    if not trials:
        return
    own = not ray.is_initialized()
    if own:
        if address is None:
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1, max_calls=1, max_retries=0, runtime_env={"env_vars": dict(SINGLE_THREAD_ENV)})(
            execute_trial
        )
        pending = {task.remote(trial, str(folder)): (trial, folder) for trial, folder in zip(trials, folders)}
        slots = max(1, int(ray.cluster_resources().get("CPU", jobs)))
        next_start = finished = 0
        try:
            while pending:
                # Ray does not tell when a queued task starts: count as started what the free CPUs take
                while next_start - finished < slots and next_start < len(trials):
                    on_start(trials[next_start])
                    next_start += 1
                done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
                for ref in done:
                    trial, folder = pending.pop(ref)
                    try:
                        outcome = ray.get(ref)
                    except ray.exceptions.RayError as exc:  # the worker died
                        outcome = _crash_outcome(trial, folder, exc)
                    finished += 1
                    on_done(trial, outcome)
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if own:
            ray.shutdown()
