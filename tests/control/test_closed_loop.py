"""Closed-loop sanity checks of both baselines on a first-order toy plant (tests only).

The toy plant is deliberately crude: quasi-steady box flows at their setpoints (limited by a
square-root damper/duct authority), a first-order coil, well-mixed zones with internal gains
and an envelope conductance. It catches sign and sequencing errors, not physics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.g36 import Guideline36Controller

CP, RHO = 1005.0, 1.2


class ToyPlant:
    def __init__(self, design, make_state):
        self.d, self.make_state = design, make_state
        self.v_nom = design.zone_design_mass_flow / RHO
        self.cap = RHO * CP * design.volume * 8.0  # air plus some furniture [J/K]
        self.ua = 2.0 * design.floor_area  # envelope [W/K]
        self.tz = np.full(5, 27.0)
        self.t_sup = 27.0

    def step(self, cmd, t_out, occupied, dt):
        gains = (25.0 if occupied else 3.0) * self.d.floor_area
        if cmd.fan_on:
            p = max(cmd.duct_static_pressure_setpoint, 1.0)
            v_cap = self.v_nom * math.sqrt(p / 250.0)  # flow at a fully open damper
            flow = np.minimum(cmd.zone_flow_setpoint, v_cap)
            damper = np.clip(cmd.zone_flow_setpoint / v_cap, 0.0, 1.0)
            v = flow.sum()
            t_ret = float((flow * self.tz).sum() / v) if v > 0 else float(self.tz.mean())
            t_mix = cmd.oa_damper * t_out + (1.0 - cmd.oa_damper) * t_ret
            target = t_mix - cmd.cooling_valve * 0.85 * (t_mix - cmd.chw_supply_setpoint)
            self.t_sup += (target + 0.5 - self.t_sup) * (1.0 - math.exp(-dt / 120.0))
            fan = min(max(v / 1.372, 0.1), 1.0)
        else:
            flow, damper, v, fan = np.zeros(5), np.zeros(5), 0.0, 0.0
            t_ret = t_mix = float(self.tz.mean())
        self.tz = self.tz + dt / self.cap * (
            gains + self.ua * (t_out - self.tz) + RHO * CP * flow * (self.t_sup - self.tz)
        )
        return self.make_state(
            sat=self.t_sup,
            fan_speed=fan,
            oa_flow=cmd.oa_damper * v,
            t_mix=t_mix,
            t_ret=t_ret,
            damper=damper,
            zone_flow=flow,
        )


@pytest.mark.parametrize("controller", [ASHRAE2006Controller, Guideline36Controller])
def test_closed_loop_day_holds_zones(controller, design, make_obs, make_state, clock_factory):
    dt = 60.0
    c = controller()
    c.reset(design, dt)
    plant = ToyPlant(design, make_state)
    clk = clock_factory(2, 0.0, dt)
    state = None
    tz_occ, sat_occ, p_occ = [], [], []
    for _ in range(int(86400 / dt)):
        t_out = 24.0 + 6.0 * math.sin(2 * math.pi * (clk.hour - 9.0) / 24.0)  # 18-30 °C
        obs = make_obs(hour=clk.hour, day_of_week=clk.dow, t_zone=plant.tz.copy(), t_out=t_out, plant=state, dt=dt)
        cmd = c.predict(obs)
        info = c.info()
        state = plant.step(cmd, t_out, 8.0 <= clk.hour < 19.0, dt)
        if 10.0 <= clk.hour < 18.0:
            tz_occ.append(plant.tz.copy())
            sat_occ.append((plant.t_sup, info["sat_setpoint"]))
            p_occ.append(cmd.duct_static_pressure_setpoint)
        clk.advance()
    tz_occ = np.array(tz_occ)
    # the cooling loops hold the 24 °C setpoint within the comfort band 23-25 °C
    assert tz_occ.min() > 23.0 and tz_occ.max() < 25.0
    sat = np.array(sat_occ)
    assert np.abs(sat[:, 0] - sat[:, 1]).mean() < 1.0  # SAT tracks its setpoint
    # the static pressure setpoint is reset below its maximum at part load
    assert min(p_occ) < 410.0


@pytest.mark.parametrize("controller", [ASHRAE2006Controller, Guideline36Controller])
def test_reset_gives_identical_runs(controller, design, make_obs, make_state, clock_factory):
    c = controller()

    def one_run():
        c.reset(design, 60.0)
        plant = ToyPlant(design, make_state)
        clk = clock_factory(2, 4.0, 60.0)
        state, out = None, []
        for _ in range(600):
            t_out = 24.0 + 6.0 * math.sin(2 * math.pi * (clk.hour - 9.0) / 24.0)
            cmd = c.predict(
                make_obs(hour=clk.hour, day_of_week=clk.dow, t_zone=plant.tz.copy(), t_out=t_out, plant=state)
            )
            state = plant.step(cmd, t_out, 8.0 <= clk.hour < 19.0, 60.0)
            out.append(
                (
                    cmd.duct_static_pressure_setpoint,
                    cmd.oa_damper,
                    cmd.cooling_valve,
                    cmd.chw_supply_setpoint,
                    *cmd.zone_flow_setpoint.tolist(),
                )
            )
            clk.advance()
        return np.array(out)

    np.testing.assert_array_equal(one_run(), one_run())
