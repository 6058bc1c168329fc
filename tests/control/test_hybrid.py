"""Hybrid supervisory controller: the damper floor passes V_ot at the measured supply flow."""

from __future__ import annotations

import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.hybrid import HybridController, SupervisoryAction, VentilationFloor, min_oa_damper_position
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
    # supply flow 5 x 0.2 = 1.0 m³/s: the floor passes V_ot = 0.264 m³/s at that flow
    y_floor = VentilationFloor(design)(1.0)
    box = size_mixing_box(design.fan_nominal_mass_flow / 1.2)
    assert box.split(y_floor, 1.0 - y_floor)[0] * 1.0 == pytest.approx(design.oa_design_total, rel=1e-3)
    for wanted, applied in (
        (0.0, y_floor),
        (0.5 * y_floor, y_floor),
        (y_floor + 0.1, y_floor + 0.1),
        (0.8, 0.8),
    ):
        ctrl.hold(SupervisoryAction(swt=10.0, damper=wanted, valve=0.5))
        # outdoor air 4 K below the return (24 °C): the economizer high limit allows it
        cmd = ctrl.predict(make_obs(hour=10.8, t_out=20.0, plant=state))
        assert ctrl.base.economizer_allowed
        assert ctrl.base.info()["y_min_oa"] == pytest.approx(1.0)  # still wound up
        assert cmd.oa_damper == pytest.approx(applied, abs=1e-12)
        assert cmd.return_damper == pytest.approx(1.0 - applied, abs=1e-12)
    # outdoor air above the return (25 °C, differential dry-bulb): the high limit holds the
    # damper at the action's minimum-OA bound (or the floor, whichever is higher)
    bound = min_oa_damper_position(design)
    ctrl.hold(SupervisoryAction(swt=10.0, damper=0.8, valve=0.5))
    cmd = ctrl.predict(make_obs(hour=10.9, t_out=25.0, plant=state))
    assert not ctrl.base.economizer_allowed
    assert cmd.oa_damper == pytest.approx(max(bound, y_floor), abs=1e-12) and cmd.oa_damper < 0.8
    # A2006 alone keeps its library behaviour: the wound-up loop opens the damper fully
    base = ASHRAE2006Controller()
    base.reset(design, 60.0)
    for k in range(46):
        cmd = base.predict(make_obs(hour=10.0 + k / 60.0, plant=state))
    assert cmd.oa_damper == pytest.approx(1.0)


def test_ventilation_floor_passes_vot_at_part_flow(design):
    floor = VentilationFloor(design)
    v_nom = design.fan_nominal_mass_flow / 1.2
    box = size_mixing_box(v_nom)
    # at the fan nominal flow the floor is the design minimum-OA position
    assert floor(v_nom) == pytest.approx(design_min_oa_position(design), abs=1e-4)
    for share in (0.3, 0.5, 0.8):
        v = share * v_nom
        y = floor(v)
        # independent check through the box split: OA flow f(y)·V equals V_ot (0.1 %)
        assert box.split(y, 1.0 - y)[0] * v == pytest.approx(design.oa_design_total, rel=1e-3)
        assert y > design_min_oa_position(design)
    # below V_ot itself the whole supply is outdoor air: damper fully open
    assert floor(0.9 * design.oa_design_total) == pytest.approx(1.0, abs=1e-3)
    # fan off / starting (no flow yet): the design position, not a fully open damper
    assert floor(0.0) == pytest.approx(design_min_oa_position(design))
