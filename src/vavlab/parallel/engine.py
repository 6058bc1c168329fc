"""Independent jobs in this process, on the standard library's process pool, or on Ray.

The one engine implementation of vavlab: the trials of :mod:`vavlab.sweep` and
:mod:`vavlab.protocol` (through :mod:`vavlab.parallel.trials`), the per-seed stages of
:func:`vavlab.study.reproduce` and the candidates of :func:`vavlab.tuning.tune_search` run
through :func:`run_jobs`; :func:`check_engine` and :func:`check_jobs` check their settings. A *job* is one
call ``fn(*args)`` of a module-level (picklable) function whose result is JSON-able; the
engines call ``on_start(i)`` and ``on_done(i, result)`` in the driver, ``i`` the job's index.
A job that brings back no result (its worker died, or it could not start) is handed to
``on_crash(i, exc, what)``, whose return value stands for its result.

- ``serial``: one after the other in the calling process (tests, debugging, ``--jobs 1``);
- ``local``: :class:`concurrent.futures.ProcessPoolExecutor` with the *spawn* start method and
  ``max_tasks_per_child=1``: each job gets a fresh worker process (EnergyPlus keeps about
  0.7 MB per state in a process; a fresh process also frees a job's torch and plant memory),
  started with :data:`SINGLE_THREAD_ENV`;
- ``ray``: a Ray task per job with ``max_calls=1`` (a fresh worker process per job), one CPU
  each, ``runtime_env`` with the same single-thread environment; ``address`` connects to an
  existing cluster, without it a local one starts with ``jobs`` CPUs.

Threads would not help: about 70 % of a closed-loop run's CPU time is Python holding the GIL.
Workers are not pinned to a CPU (:class:`vavlab.env.system.HVACSystem` runs the co-simulation
with ``pin_cpu=False``), so the OS spreads them over the cores.

Worker processes run one BLAS/OpenMP thread: the thread pools read their size once, when the
library loads, so the engines set :data:`SINGLE_THREAD_ENV` in the environment a worker
*starts* with (the spawn start method execs a fresh interpreter with it; Ray takes it as the
task's ``runtime_env``), not inside the worker where numpy may already be loaded. In this
process, :func:`single_thread_pools` limits the loaded pools for a block (threadpoolctl), so a
serial run matches the workers bit for bit.

On KeyboardInterrupt (Ctrl-C, SIGINT) the engines cancel the jobs not started, stop the
running workers and re-raise.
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

from vavlab.errors import ConfigError, VavlabError

#: Engine names (``--engine``).
ENGINES = ("local", "ray", "serial")

#: Environment of a worker process: one thread in every BLAS/OpenMP pool (bit-reproducible
#: results, and N workers on N cores do not oversubscribe them).
SINGLE_THREAD_ENV = {
    name: "1"
    for name in (
        "OMP_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "MKL_NUM_THREADS",
        "BLIS_NUM_THREADS",
        "VECLIB_MAXIMUM_THREADS",
        "NUMEXPR_NUM_THREADS",
    )
}

OnStart = Callable[[int], None]
OnDone = Callable[[int, Any], None]
OnCrash = Callable[[int, BaseException, str], Any]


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


@contextlib.contextmanager
def single_thread_pools() -> Iterator[None]:
    """Limit every BLAS/OpenMP pool loaded in this process to one thread for the block (threadpoolctl)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        yield


def thread_pools() -> list[dict[str, Any]]:
    """The BLAS/OpenMP thread pools loaded in this process and their thread counts (threadpoolctl)."""
    from threadpoolctl import threadpool_info

    return [
        {
            "api": i.get("internal_api"),
            "library": Path(i.get("filepath", "")).name,
            "num_threads": int(i.get("num_threads", 0)),
        }
        for i in threadpool_info()
    ]


def check_jobs(jobs: int) -> int:
    """``jobs`` as an int; ConfigError unless it is an integer >= 1."""
    try:
        whole = not isinstance(jobs, bool) and int(jobs) == jobs
    except (TypeError, ValueError):
        whole = False
    if not whole or jobs < 1:
        raise ConfigError(f"--jobs must be an integer >= 1, got {jobs!r}. Fix: e.g. --jobs 2")
    return int(jobs)


def check_engine(engine: str, address: str | None = None) -> str:
    """``engine`` when it is one of :data:`ENGINES` and ``address`` goes with it; ConfigError otherwise."""
    if engine not in ENGINES:
        raise ConfigError(
            f"engine '{engine}' is not one of {', '.join(ENGINES)}. "
            "Fix: --engine local (a process pool), serial (this process) or ray"
        )
    if address is not None and engine != "ray":
        raise ConfigError("--address is for --engine ray (a Ray cluster). Fix: add --engine ray or drop --address")
    return engine


def run_serial(fn: Callable[..., Any], calls: Sequence[tuple[Any, ...]], *, on_start: OnStart, on_done: OnDone) -> None:
    """Run the jobs one after another in this process (an exception of a job propagates)."""
    for i, args in enumerate(calls):
        on_start(i)
        on_done(i, fn(*args))


def _stop_workers(executor: ProcessPoolExecutor) -> None:
    """Terminate running workers, cancel queued jobs (Python 3.14 has terminate_workers())."""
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
    fn: Callable[..., Any],
    calls: Sequence[tuple[Any, ...]],
    *,
    jobs: int,
    on_start: OnStart,
    on_done: OnDone,
    on_crash: OnCrash,
) -> None:
    """Run the jobs on a spawn process pool of ``jobs`` workers, one fresh process per job."""
    jobs = check_jobs(jobs)
    if not calls:
        return
    workers = min(jobs, len(calls))
    with single_thread_environment():
        executor = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"), max_tasks_per_child=1
        )
        pending: dict[Future, int] = {}
        try:
            for i, args in enumerate(calls):
                pending[executor.submit(fn, *args)] = i
            started: set[Future] = set()
            while pending:
                # a future is "running" once queued to a worker (up to workers + 1): count at most `workers`
                for fut, i in pending.items():
                    if len(started & pending.keys()) >= workers:
                        break
                    if fut not in started and (fut.running() or fut.done()):
                        started.add(fut)
                        on_start(i)
                done, _ = wait(list(pending), timeout=1.0, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = pending.pop(fut)
                    if fut not in started:
                        on_start(i)
                    try:
                        result = fut.result()
                    except BrokenProcessPool as exc:  # a worker died (e.g. a crash in native code)
                        result = on_crash(i, exc, "worker process died")
                    except Exception as exc:  # noqa: BLE001 - raised outside the job's own error handling
                        result = on_crash(i, exc, "job could not run")
                    on_done(i, result)
        except BaseException:
            _stop_workers(executor)
            raise
        executor.shutdown(wait=True)


def run_ray(
    fn: Callable[..., Any],
    calls: Sequence[tuple[Any, ...]],
    *,
    jobs: int,
    address: str | None,
    on_start: OnStart,
    on_done: OnDone,
    on_crash: OnCrash,
) -> None:
    """Run the jobs as Ray tasks (one CPU and one fresh worker process each).

    Uses the Ray session of the caller when one is initialised; otherwise connects to
    ``address`` (an existing cluster: the output folders must be on a file system every node
    sees, with vavlab installed on every node) or starts a local cluster with ``jobs`` CPUs,
    shut down at the end.
    """
    try:
        import ray
    except ImportError:
        raise ConfigError('--engine ray needs Ray. Fix: pip install "vavlab[ray]"') from None
    if not calls:
        return
    own = not ray.is_initialized()
    if own:
        if address is None:
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1, max_calls=1, max_retries=0, runtime_env={"env_vars": dict(SINGLE_THREAD_ENV)})(fn)
        pending = {task.remote(*args): i for i, args in enumerate(calls)}
        slots = max(1, int(ray.cluster_resources().get("CPU", jobs)))
        next_start = finished = 0
        try:
            while pending:
                # Ray does not tell when a queued task starts: count as started what the free CPUs take
                while next_start - finished < slots and next_start < len(calls):
                    on_start(next_start)
                    next_start += 1
                done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
                for ref in done:
                    i = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayError as exc:  # the worker died
                        result = on_crash(i, exc, "worker process died")
                    finished += 1
                    on_done(i, result)
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if own:
            ray.shutdown()


def run_jobs(
    fn: Callable[..., Any],
    calls: Sequence[tuple[Any, ...]],
    *,
    engine: str = "local",
    jobs: int = 1,
    address: str | None = None,
    on_start: OnStart | None = None,
    on_done: OnDone | None = None,
    on_crash: OnCrash | None = None,
) -> list[Any]:
    """Run ``fn(*args)`` for every ``args`` of ``calls`` on ``engine``; returns the results in order.

    Parameters
    ----------
    fn : callable
        A module-level function (pickled to the workers).
    calls : sequence of tuples
        The arguments of each job.
    engine : str
        ``local`` (spawn process pool), ``ray`` or ``serial`` (this process).
    jobs : int
        Jobs at once (``local``; ``ray`` without a running session: the local cluster's CPUs).
    address : str, optional
        Ray cluster address (``ray`` only).
    on_start, on_done : callable, optional
        ``on_start(i)`` when job ``i`` starts, ``on_done(i, result)`` when it ends.
    on_crash : callable, optional
        ``on_crash(i, exc, what)`` for a job that brought back no result; its return value is
        the job's result. Default: re-raise a RuntimeError naming the job.
    """
    check_engine(engine, address)
    jobs = check_jobs(jobs)
    results: list[Any] = [None] * len(calls)

    def start(i: int) -> None:
        if on_start is not None:
            on_start(i)

    def done(i: int, result: Any) -> None:
        results[i] = result
        if on_done is not None:
            on_done(i, result)

    def crash(i: int, exc: BaseException, what: str) -> Any:
        if on_crash is not None:
            return on_crash(i, exc, what)
        if isinstance(exc, VavlabError):
            raise exc  # the job's own error (bad settings or input), as in a serial run
        raise RuntimeError(f"job {i}: {what}: {type(exc).__name__}: {exc}") from exc

    if engine == "serial":
        run_serial(fn, calls, on_start=start, on_done=done)
    elif engine == "local":
        run_local(fn, calls, jobs=jobs, on_start=start, on_done=done, on_crash=crash)
    else:
        run_ray(fn, calls, jobs=jobs, address=address, on_start=start, on_done=done, on_crash=crash)
    return results
