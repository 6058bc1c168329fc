"""Statistics of the evaluation protocol: per-seed values, median, IQM, bootstrap CIs, paired daily differences.

Definitions (Agarwal et al. 2021, *Deep RL at the edge of the statistical precipice*, NeurIPS,
the definitions of the ``rliable`` library):

- **IQM** (interquartile mean): the mean of the middle 50 % of the values,
  ``scipy.stats.trim_mean(values, 0.25)`` (25 % cut at each end; with 5 seeds the lowest and
  highest value are dropped, ``int(0.25 * 5) = 1``), exactly ``rliable.metrics.aggregate_iqm``;
- **stratified bootstrap CI**: rliable resamples the runs (seeds) with replacement within each
  task and takes the percentile interval of the statistic. Each cell of the protocol (one
  controller row on one test period) is one task, so the stratified bootstrap is the IID
  percentile bootstrap over its seeds: :func:`scipy.stats.bootstrap` (``method="percentile"``,
  9 999 resamples, a fixed seed, so the same values give the same interval), as
  :func:`vavlab.kpi.spread.median_ci` does. rliable itself is not used: its 1.2.0 release pins
  ``arch < 8``, and arch 7.x fails on import with pandas 3 (``deprecate_kwarg``), while arch 8
  rejects rliable's ``random_state`` keyword;
- **paired daily difference**: per day of the test period, the learned row's daily electric
  energy minus G36's on the same day (same weather, same building), the mean over days and a
  percentile-bootstrap CI over the days (the days are the resampled pairs).

Intervals need at least :data:`MIN_VALUES_FOR_CI` values (as :mod:`vavlab.kpi.spread`); below
that they are NaN.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from vavlab.errors import InputError
from vavlab.kpi.spread import CONFIDENCE, MIN_SEEDS_FOR_CI, N_RESAMPLES

#: Fewest values a bootstrap interval is computed from (the sweep's and the report's rule).
MIN_VALUES_FOR_CI = MIN_SEEDS_FOR_CI

_NAN = float("nan")


def iqm(values: Sequence[float] | np.ndarray) -> float:
    """Interquartile mean of the finite ``values`` (NaN when none); see the module docstring."""
    from scipy.stats import trim_mean

    arr = _finite(values)
    return float(trim_mean(arr, 0.25)) if arr.size else _NAN


def _finite(values: Sequence[float] | np.ndarray) -> np.ndarray:
    arr = np.asarray(values, dtype=float).reshape(-1)
    return arr[np.isfinite(arr)]


def bootstrap_ci(
    values: Sequence[float] | np.ndarray,
    statistic: Callable[..., Any],
    *,
    confidence: float = CONFIDENCE,
    n_resamples: int = N_RESAMPLES,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile-bootstrap CI of ``statistic`` over the finite ``values`` (NaN below MIN_VALUES_FOR_CI).

    ``statistic(sample, axis=-1)`` must reduce along ``axis`` (as ``np.median``, ``np.mean``).
    """
    arr = _finite(values)
    if arr.size < MIN_VALUES_FOR_CI:
        return _NAN, _NAN
    if np.all(arr == arr[0]):  # no spread: the bootstrap distribution is one point
        return float(arr[0]), float(arr[0])
    from scipy.stats import bootstrap

    res = bootstrap(
        (arr,),
        statistic,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def _iqm_axis(sample: np.ndarray, axis: int = -1) -> np.ndarray:
    from scipy.stats import trim_mean

    return trim_mean(sample, 0.25, axis=axis)


def seed_statistics(values: Sequence[float] | np.ndarray) -> dict[str, float]:
    """``n``, ``median``, ``iqm``, ``min``, ``max`` and the bootstrap CIs of the median and the IQM.

    Keys: ``median_ci_low``, ``median_ci_high``, ``iqm_ci_low``, ``iqm_ci_high`` (NaN below
    :data:`MIN_VALUES_FOR_CI` values). NaN values (failed seeds) are left out.
    """
    arr = _finite(values)
    med_lo, med_hi = bootstrap_ci(arr, np.median)
    iqm_lo, iqm_hi = bootstrap_ci(arr, _iqm_axis)
    return {
        "n": int(arr.size),
        "median": float(np.median(arr)) if arr.size else _NAN,
        "iqm": iqm(arr),
        "min": float(arr.min()) if arr.size else _NAN,
        "max": float(arr.max()) if arr.size else _NAN,
        "median_ci_low": med_lo,
        "median_ci_high": med_hi,
        "iqm_ci_low": iqm_lo,
        "iqm_ci_high": iqm_hi,
    }


def paired_daily_difference(
    learned: Mapping[str, float] | pd.Series | Sequence[Mapping[str, float] | pd.Series],
    reference: Mapping[str, float] | pd.Series,
) -> dict[str, float]:
    """Mean over days of (learned − reference) daily energy [kWh/day] and its bootstrap CI.

    Parameters
    ----------
    learned : mapping or Series (day -> kWh), or a sequence of them (one per seed)
        Daily energy of the learned controller; with several seeds, the seeds' mean per day.
    reference : mapping or Series (day -> kWh)
        Daily energy of the reference (G36) on the same days.

    Returns
    -------
    dict
        ``mean``, ``ci_low``, ``ci_high`` (percentile bootstrap over the days' paired
        differences, NaN below :data:`MIN_VALUES_FOR_CI` days), ``n_days``, ``n_seeds``.

    Raises
    ------
    ValueError
        The runs do not cover the same days.
    """
    runs = [learned] if isinstance(learned, (Mapping, pd.Series)) else list(learned)
    if not runs:
        return {"mean": _NAN, "ci_low": _NAN, "ci_high": _NAN, "n_days": 0, "n_seeds": 0}
    ref = pd.Series(reference, dtype=float).sort_index()
    frames = [pd.Series(r, dtype=float).sort_index() for r in runs]
    for s in frames:
        if list(s.index) != list(ref.index):
            raise InputError(
                f"paired daily difference: the runs cover other days ({list(s.index)[:3]}... vs "
                f"{list(ref.index)[:3]}...); pair runs of the same period"
            )
    diff = pd.concat(frames, axis=1).mean(axis=1) - ref
    lo, hi = bootstrap_ci(diff.to_numpy(), np.mean)
    return {
        "mean": float(diff.mean()),
        "ci_low": lo,
        "ci_high": hi,
        "n_days": int(diff.size),
        "n_seeds": len(frames),
    }


def gap_captured(reference_kwh: float, learned_kwh: float, best_kwh: float) -> float:
    """Share of the energy gap between the reference (G36) and the best controller (``search``) captured [-].

    ``(E_ref − E_learned) / (E_ref − E_best)``: 1 = as low as the best, 0 = as G36, < 0 = above
    G36. NaN when the gap is not positive (the best is not below the reference) or a value is NaN.
    """
    gap = reference_kwh - best_kwh
    if not (np.isfinite(gap) and gap > 0 and np.isfinite(learned_kwh)):
        return _NAN
    return float((reference_kwh - learned_kwh) / gap)
