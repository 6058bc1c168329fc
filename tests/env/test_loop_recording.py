"""The loop's column-wise recording gives what pandas builds record by record."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from vavlab.env.loop import _frame, _time_index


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


def test_frame_matches_from_records():
    rows = [
        {"a": 1.5, "n": 3, "flag": True, "mixed": 1.0, "obj": "x", "nan": math.nan},
        {"a": 2.0, "n": 4, "flag": False, "mixed": True, "obj": "y", "nan": 0.25},
        {"a": -0.0, "n": 5, "flag": True, "mixed": 2.0, "obj": "z", "nan": 1.0, "late": 7.0},
    ]
    ref = pd.DataFrame.from_records(rows)
    got = _frame(rows)
    pd.testing.assert_frame_equal(got, ref, check_exact=True)
    assert list(got.columns) == ["a", "n", "flag", "mixed", "obj", "nan", "late"]
    assert got.dtypes["n"] == np.int64 and got.dtypes["flag"] == np.bool_
    assert math.isnan(got["late"].iloc[0])
