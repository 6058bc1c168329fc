"""Hybrid supervisory controller: the damper floor is the design minimum-OA position."""

from __future__ import annotations

import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.hybrid import HybridController, SupervisoryAction
from vavlab.hvac.mixing import size_mixing_box
from vavlab.hvac.sizing import design_min_oa_position


def test_design_min_oa_position_passes_vot_at_nominal_flow(design):
    y = design_min_oa_position(design)
    v_nom = design.fan_nominal_mass_flow / 1.2
    box = size_mixing_box(v_nom)
    # independent check through the mixing-box split: OA flow at nominal supply = V_ot
    assert box.split(y, 1.0 - y)[0] * v_nom == pytest.approx(design.oa_design_total, rel=1e-6)
    # V_ot / V_nom = 0.264 / 1.3725 = 0.192; the exponential dampers with authority 0.25 need
    # the OA damper about a third open for that (the linear ratio 0.192 would pass only 7.5 %)
    assert 0.30 < y < 0.36
    assert box.split(0.192, 0.808)[0] < 0.08


def test_supervisor_damper_below_wound_up_min_oa_loop_is_honoured(design, make_obs, make_state):
    ctrl = HybridController(ASHRAE2006Controller())
    ctrl.reset(design, 60.0)
    # no outdoor air measured for 45 min (e.g. just after the morning start): A2006's
    # minimum-OA PI winds up to fully open
    state = make_state(oa_flow=0.0)
    for k in range(45):
        ctrl.predict(make_obs(hour=10.0 + k / 60.0, plant=state))
    assert ctrl.base.info()["y_min_oa"] == pytest.approx(1.0)
    y_design = design_min_oa_position(design)
    for wanted, applied in (
        (0.0, y_design),
        (0.5 * y_design, y_design),
        (y_design + 0.1, y_design + 0.1),
        (0.8, 0.8),
    ):
        ctrl.hold(SupervisoryAction(swt=10.0, damper=wanted, valve=0.5))
        cmd = ctrl.predict(make_obs(hour=10.8, plant=state))
        assert ctrl.base.info()["y_min_oa"] == pytest.approx(1.0)  # still wound up
        assert cmd.oa_damper == pytest.approx(applied, abs=1e-12)
        assert cmd.return_damper == pytest.approx(1.0 - applied, abs=1e-12)
    # A2006 alone keeps its library behaviour: the wound-up loop opens the damper fully
    base = ASHRAE2006Controller()
    base.reset(design, 60.0)
    for k in range(46):
        cmd = base.predict(make_obs(hour=10.0 + k / 60.0, plant=state))
    assert cmd.oa_damper == pytest.approx(1.0)
