"""The protocol's statistics on hand-made numbers, checked by hand (no simulation)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from vavlab.kpi.comfort import ComfortBounds
from vavlab.kpi.metrics import daily_energy_kwh
from vavlab.protocol.stats import (
    bootstrap_ci,
    gap_captured,
    iqm,
    paired_daily_difference,
    seed_statistics,
)


def test_iqm_of_five_seeds_by_hand():
    # 25 % cut at each end of 5 values: int(0.25 * 5) = 1 dropped each side -> mean(2, 3, 4) = 3
    assert iqm([10.0, 2.0, 4.0, 1.0, 3.0]) == pytest.approx(3.0, abs=1e-12)
    # 8 values: 2 dropped each side -> mean(3, 4, 5, 6) = 4.5 (the outlier 100 has no weight)
    assert iqm([1, 2, 3, 4, 5, 6, 7, 100]) == pytest.approx(4.5, abs=1e-12)
    # a failed seed (NaN) takes no part: the IQM of the 4 others, mean(2, 3) = 2.5
    assert iqm([1.0, 2.0, float("nan"), 3.0, 4.0]) == pytest.approx(2.5, abs=1e-12)


def test_seed_statistics_five_values():
    s = seed_statistics([1480.0, 1390.0, 1400.0, 1410.0, 1385.0])
    assert s["n"] == 5
    assert s["median"] == pytest.approx(1400.0)
    assert s["iqm"] == pytest.approx((1390.0 + 1400.0 + 1410.0) / 3)
    assert (s["min"], s["max"]) == (1385.0, 1480.0)
    # a bootstrap interval of the median of 5 values lies between resampled order statistics:
    # inside [min, max] and around the median
    for stat in ("median", "iqm"):
        lo, hi = s[f"{stat}_ci_low"], s[f"{stat}_ci_high"]
        assert 1385.0 <= lo <= s[stat] <= hi <= 1480.0
    # the same values give the same interval (fixed seed)
    assert seed_statistics([1480.0, 1390.0, 1400.0, 1410.0, 1385.0]) == s


def test_no_interval_below_five_seeds():
    s = seed_statistics([1.0, 2.0, 3.0, 4.0])
    assert s["median"] == pytest.approx(2.5) and math.isnan(s["median_ci_low"]) and math.isnan(s["iqm_ci_high"])


def test_bootstrap_ci_of_a_mean_matches_the_normal_approximation():
    # 40 values: the percentile-bootstrap CI of the mean is close to mean ± 1.96 s/sqrt(n)
    # (s with ddof=0, the plug-in estimate the bootstrap uses); 10 % tolerance on the half width.
    x = np.linspace(-3.0, 5.0, 40) ** 2 / 4.0
    lo, hi = bootstrap_ci(x, np.mean, n_resamples=20000)
    half = 1.96 * x.std(ddof=0) / math.sqrt(x.size)
    assert (hi - lo) / 2 == pytest.approx(half, rel=0.10)
    assert (lo + hi) / 2 == pytest.approx(x.mean(), abs=0.15 * half)


def _days(n: int) -> list[str]:
    return [f"2017-07-{d:02d}" for d in range(1, n + 1)]


def test_paired_daily_difference_uses_the_pairs():
    # Daily energies swing by ±20 kWh with the weather; the learned controller uses 1 kWh less
    # every day, ± 0.1 kWh. Paired: the mean difference is -1.0 (by hand: the offsets sum to 0)
    # and its CI is tight and excludes 0. Unpaired (difference of the two means over resampled
    # days) the weather swing would hide it: the CI of either mean alone is ±7 kWh wide.
    days = _days(20)
    weather = 50.0 + 20.0 * np.sin(np.arange(20))
    offsets = 0.1 * np.array([1, -1] * 10)
    g36 = pd.Series(weather, index=days)
    learned = pd.Series(weather - 1.0 + offsets, index=days)
    d = paired_daily_difference(learned, g36)
    assert d["n_days"] == 20 and d["n_seeds"] == 1
    assert d["mean"] == pytest.approx(-1.0, abs=1e-12)
    assert d["ci_low"] < -1.0 < d["ci_high"] < 0.0
    assert d["ci_high"] - d["ci_low"] < 0.12  # the ±0.1 kWh spread only
    lo, hi = bootstrap_ci(g36.to_numpy(), np.mean)
    assert hi - lo > 10.0  # what an unpaired comparison would have to beat


def test_paired_difference_of_several_seeds_is_their_mean_per_day():
    days = _days(5)
    g36 = {d: 10.0 for d in days}
    seeds = [{d: 9.0 for d in days}, {d: 12.0 for d in days}]  # -1 and +2 every day: mean +0.5
    d = paired_daily_difference(seeds, g36)
    assert d["mean"] == pytest.approx(0.5) and d["n_seeds"] == 2
    assert (d["ci_low"], d["ci_high"]) == (pytest.approx(0.5), pytest.approx(0.5))  # no spread over days


def test_paired_difference_refuses_other_days():
    with pytest.raises(ValueError, match="same period"):
        paired_daily_difference({"2017-07-01": 1.0}, {"2017-08-01": 1.0})


def test_gap_captured_by_hand():
    # G36 1400, search 1300: a learned median of 1325 captures (1400 - 1325) / 100 = 75 %
    assert gap_captured(1400.0, 1325.0, 1300.0) == pytest.approx(0.75)
    assert gap_captured(1400.0, 1450.0, 1300.0) == pytest.approx(-0.5)
    assert math.isnan(gap_captured(1400.0, 1325.0, 1400.0))  # no gap to capture
    assert math.isnan(gap_captured(1400.0, 1325.0, float("nan")))  # no search row


def test_comfort_bounds():
    c = ComfortBounds()
    assert c.met(0.5, 0.1) and not c.met(0.51, 0.0) and not c.met(0.0, 0.11) and not c.met(float("nan"), 0.0)
    assert c.excess(1.0, 0.05) == pytest.approx(2.0) and c.excess(0.25, 0.3) == pytest.approx(3.0)


def test_daily_energy_by_hand():
    # 5-min records stamped at their end, 2 July 23:50 .. 3 July 00:10: the one ending at 00:00
    # is 2 July's. Fan 1000 W + chiller 2000 W for 300 s = 0.25 kWh per record.
    index = pd.date_range("2017-07-02 23:50", periods=5, freq="5min")
    ts = pd.DataFrame({"dt_s": 300.0, "fan_power": 1000.0, "chiller_power": 2000.0}, index=index)
    daily = daily_energy_kwh(ts)
    assert daily.to_dict() == {"2017-07-02": pytest.approx(0.75), "2017-07-03": pytest.approx(0.5)}
    assert daily.sum() == pytest.approx(5 * 3000.0 * 300.0 / 3.6e6)
