"""The spread of a KPI over seeds: median, min–max and a bootstrap confidence interval of the median.

One implementation for the sweep summary (:mod:`vavlab.sweep.summary`) and the study report
(:mod:`vavlab.report`): the 95 % percentile-bootstrap CI of the median
(:func:`scipy.stats.bootstrap`, 9 999 resamples, a fixed seed, so the same values give the same
interval) where there are at least :data:`MIN_SEEDS_FOR_CI` values; below that the interval
of so few runs says little and is left out (NaN).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

MIN_SEEDS_FOR_CI = 5
CONFIDENCE = 0.95
N_RESAMPLES = 9999


def median_ci(
    values: np.ndarray, *, confidence: float = CONFIDENCE, n_resamples: int = N_RESAMPLES, seed: int = 0
) -> tuple[float, float]:
    """Percentile-bootstrap confidence interval of the median (NaN, NaN below MIN_SEEDS_FOR_CI values)."""
    values = np.asarray(values, dtype=float)
    if values.size < MIN_SEEDS_FOR_CI:
        return float("nan"), float("nan")
    if np.all(values == values[0]):  # no spread: the bootstrap distribution is one point
        return float(values[0]), float(values[0])
    from scipy.stats import bootstrap

    res = bootstrap(
        (values,),
        np.median,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def spread(values: Iterable[float]) -> dict[str, float]:
    """``n``, ``median``, ``min``, ``max``, ``ci_low``, ``ci_high`` of the finite ``values`` (NaN when none)."""
    arr = np.asarray([float(v) for v in values], dtype=float)
    arr = arr[np.isfinite(arr)]
    lo, hi = median_ci(arr)
    nan = float("nan")
    return {
        "n": int(arr.size),
        "median": float(np.median(arr)) if arr.size else nan,
        "min": float(arr.min()) if arr.size else nan,
        "max": float(arr.max()) if arr.size else nan,
        "ci_low": lo,
        "ci_high": hi,
    }
