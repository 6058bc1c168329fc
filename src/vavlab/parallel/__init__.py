"""Independent jobs and trials on the engines of vavlab (this process, a spawn process pool, Ray).

:mod:`~vavlab.parallel.engine` runs jobs (``fn(*args)``) on an engine, one BLAS/OpenMP thread per
worker, and checks the engine settings; :mod:`~vavlab.parallel.trials` runs trials, each into its
own folder, resumable, with failure records and a progress bar. The trials of
:mod:`vavlab.sweep` and :mod:`vavlab.protocol`, the per-seed stages of
:func:`vavlab.study.reproduce` and the candidates of :func:`vavlab.tuning.tune_search` go through
them.
"""

from vavlab.parallel.engine import (
    ENGINES,
    SINGLE_THREAD_ENV,
    OnCrash,
    OnDone,
    OnStart,
    available_cpus,
    check_engine,
    check_jobs,
    run_jobs,
    run_local,
    run_ray,
    run_serial,
    single_thread_environment,
    single_thread_pools,
    thread_pools,
)
from vavlab.parallel.trials import TrialProgress, run_trials

__all__ = [
    "ENGINES",
    "SINGLE_THREAD_ENV",
    "OnCrash",
    "OnDone",
    "OnStart",
    "TrialProgress",
    "available_cpus",
    "check_engine",
    "check_jobs",
    "run_jobs",
    "run_local",
    "run_ray",
    "run_serial",
    "run_trials",
    "single_thread_environment",
    "single_thread_pools",
    "thread_pools",
]
