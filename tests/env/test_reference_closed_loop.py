"""The ``reference`` controller in closed loop (two July weekdays): inside the action space, comfort held.

Its July KPIs (``vavlab simulate --controller reference``) are in CHANGELOG.md; here a short
period checks what must hold on any day: every decision inside the DRL action space (SWT
4–15 °C, damper at the min-OA bound, valve 1.0), the first decision of each day SWT 12 °C, and
occupied comfort held (measured 0.0 °C·h occupied ZAT violation and tdis 0.00 K·h/zone on
3–4 July; bounds 0.1 °C·h and 0.01 K·h/zone).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from env_testutils import simulate_day

from vavlab.control.hybrid import SupervisoryActionSpace
from vavlab.controllers import make_controller


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    ctrl = make_controller("reference")
    result = simulate_day(ctrl, out, start="07-03", end="07-04")
    return ctrl, result, out


def test_decisions_inside_the_action_space(run):
    ctrl, _, out = run
    space = SupervisoryActionSpace.for_design(ctrl.design)
    dec = pd.read_parquet(out / "decisions.parquet")
    assert len(dec) == 52  # 2 days x 26 half hours (06:00-19:00)
    assert dec["swt"].between(space.swt_low, space.swt_high).all()
    np.testing.assert_allclose(dec["damper"], space.min_oa_damper)
    assert (dec["valve"] == 1.0).all()
    first = dec.groupby("day").head(1)
    assert (first["swt"] == 12.0).all() and (first["hour"].round(6) == 6.0).all()
    assert dec["swt"].nunique() > 5  # the SAT loop moves the setpoint


def test_comfort_held(run):
    _, _, out = run
    kpis = json.loads((out / "kpis.json").read_text())
    assert kpis["zat_violation_degC"] <= 0.1
    assert kpis["tdis_Kh_per_zone"] <= 0.01
    ts = pd.read_parquet(out / "timeseries.parquet")
    occ = ts[ts["occupied"].astype(bool)]
    # the SAT loop keeps the occupied supply air between the reward's 12-18 °C limits
    assert occ["supply_air_temperature"].between(11.0, 19.0).mean() > 0.95
