"""The loop's vectorised time index gives what pandas builds record by record."""

from __future__ import annotations

import pandas as pd

from vavlab.env.loop import _time_index


def test_time_index_matches_timestamp_arithmetic():
    # reference: one pandas Timestamp per record (the loop's former per-step construction)
    keys = [(7, 1, 300), (7, 1, 86400), (7, 31, 86400), (2, 28, 3600), (12, 31, 86400), (1, 1, 0)]
    ref = [pd.Timestamp(year=2006, month=m, day=d) + pd.Timedelta(seconds=s) for m, d, s in keys]
    idx = _time_index(2006, keys)
    assert list(idx) == ref
    assert idx.name == "time"
    assert idx.dtype == pd.DatetimeIndex(ref).dtype
    assert str(idx[2]) == "2006-08-01 00:00:00"  # hour 24 of 31 July is 1 August, midnight
    assert len(_time_index(2006, [])) == 0
