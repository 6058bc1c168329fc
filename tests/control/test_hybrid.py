"""Hybrid supervisory controller: the damper floor passes V_ot at the measured supply flow."""

from __future__ import annotations

import numpy as np
import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.hybrid import HybridController, SupervisoryAction, VentilationFloor, min_oa_damper_position
from vavlab.hvac.mixing import size_mixing_box
from vavlab.hvac.sizing import design_min_oa_position
from vavlab.kpi.ventilation import breathing_zone_oa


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


def test_supervisor_damper_below_min_oa_loop_is_honoured(design, make_obs, make_state):
    ctrl = HybridController(ASHRAE2006Controller())
    ctrl.reset(design, 60.0)
    # no outdoor air measured for 45 min: A2006's minimum-OA trim goes to its bound (+0.2 over the
    # feed-forward), it no longer winds the damper up to fully open
    state = make_state(oa_flow=0.0)
    for k in range(45):
        ctrl.predict(make_obs(hour=10.0 + k / 60.0, plant=state))
    floor = VentilationFloor(design)
    y_ff = floor(1.0)  # supply flow 5 x 0.2 = 1.0 m³/s: passes V_ot = 0.264 m³/s there
    box = size_mixing_box(design.fan_nominal_mass_flow / 1.2)
    assert box.split(y_ff, 1.0 - y_ff)[0] * 1.0 == pytest.approx(design.oa_design_total, rel=1e-3)
    assert ctrl.base.info()["y_min_oa"] == pytest.approx(y_ff + 0.2, abs=1e-4)
    # the supervisor's floor: V_ot(t) of the observed box flows (0.2 m³/s each, cool supply)
    obs = make_obs(hour=10.8, plant=state)
    v_bz = breathing_zone_oa(design.floor_area)
    z_max = float(np.max(v_bz / 0.2))
    v_ot_t = min(design.oa_uncorrected / (1.0 + design.oa_uncorrected / 1.0 - z_max), design.oa_design_total)
    assert floor.requirement(obs, np.full(5, 0.2)) == pytest.approx(v_ot_t, rel=1e-12)
    y_floor = floor(1.0, v_ot_t)
    assert box.split(y_floor, 1.0 - y_floor)[0] * 1.0 == pytest.approx(v_ot_t, rel=1e-3)
    # applied: the floor at the larger requirement of the observed and the commanded box flows,
    # at the smaller of the measured supply flow and the commanded sum (a flow drop ahead)
    obs = make_obs(hour=10.8, t_out=20.0, plant=state)

    def applied_floor(cmd):
        v_cmd = np.asarray(cmd.zone_flow_setpoint)
        z_cmd = float(np.max(v_bz / v_cmd))
        v_cmd_ot = min(
            design.oa_uncorrected / (1.0 + design.oa_uncorrected / v_cmd.sum() - z_cmd), design.oa_design_total
        )
        v_sup = min(1.0, float(v_cmd.sum()))
        y_min = floor(v_sup, max(v_ot_t, v_cmd_ot))
        assert box.split(y_min, 1.0 - y_min)[0] * v_sup == pytest.approx(max(v_ot_t, v_cmd_ot), rel=1e-3)
        return y_min

    for wanted in (0.0, 0.3, 0.6, 0.8):
        ctrl.hold(SupervisoryAction(swt=10.0, damper=wanted, valve=0.5))
        cmd = ctrl.predict(obs)
        assert ctrl.base.economizer_allowed  # outdoor air 4 K below the 24 °C return
        y_min = applied_floor(cmd)
        assert cmd.oa_damper == pytest.approx(max(wanted, y_min), abs=1e-12)
        assert cmd.return_damper == pytest.approx(1.0 - cmd.oa_damper, abs=1e-12)
    # outdoor air above the return (25 °C, differential dry-bulb): the high limit holds the
    # damper at the action's minimum-OA bound (or the floor, whichever is higher)
    bound = min_oa_damper_position(design)
    ctrl.hold(SupervisoryAction(swt=10.0, damper=0.8, valve=0.5))
    cmd = ctrl.predict(make_obs(hour=10.9, t_out=25.0, plant=state))
    assert not ctrl.base.economizer_allowed
    assert cmd.oa_damper == pytest.approx(max(bound, applied_floor(cmd)), abs=1e-12) and cmd.oa_damper < 0.8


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
