"""The zone cooling-setpoint offset (issue 17) in closed loop with EnergyPlus.

- A +0.5 K offset raises the mean occupied zone temperature by about 0.5 K (0.4–0.6 K) for
  A2006 and G36 with a fixed offset and for the hybrid controller holding the action, over two
  weekdays (07-05, 07-06).
- The environment's ``"extended"`` action set: a 4-value action, the applied offset in
  ``info``, and the reward's ZAT term measured from the fixed 24 °C setpoint (hand-computed
  from the zone-step samples), not from the moved one.
"""

from __future__ import annotations

import numpy as np
import pytest

import vavlab.env.gym_env as gym_env_module
from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.hybrid import HybridController, SupervisoryAction
from vavlab.controllers import make_controller
from vavlab.env.gym_env import AHUSupervisoryEnv
from vavlab.env.run import simulate
from vavlab.spec import RunSpec

TWO_DAYS = RunSpec(start="07-05", end="07-06")  # Wednesday and Thursday


def _mean_occupied_zat(result) -> float:
    ts = result.timeseries
    occ = ts[ts["occupied"].astype(bool)]
    return float(occ[[c for c in ts.columns if c.startswith("zat:")]].to_numpy().mean())


def _constant_hybrid(offset: float) -> HybridController:
    act = SupervisoryAction(swt=7.0, damper=0.5, valve=1.0, zone_offset=offset)
    return HybridController(ASHRAE2006Controller(), policy=lambda c, o: act, actions="extended", name="constant")


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["a2006", "g36", "hybrid"])
def test_half_kelvin_offset_raises_occupied_zat_by_about_half_a_kelvin(kind, tmp_path):
    if kind == "hybrid":
        nominal, moved = _constant_hybrid(0.0), _constant_hybrid(0.5)
    else:
        nominal, moved = make_controller(kind), make_controller(kind, zone_offset=0.5)
    r0 = simulate(nominal, tmp_path / "nominal", spec=TWO_DAYS, plots=False)
    r1 = simulate(moved, tmp_path / "moved", spec=TWO_DAYS, plots=False)
    rise = _mean_occupied_zat(r1) - _mean_occupied_zat(r0)
    # the VAV cooling loops track the moved setpoint: +0.5 K within ±0.1 K (zones that float
    # below the setpoint at minimum flow rise less)
    assert 0.4 <= rise <= 0.6, f"{kind}: occupied ZAT rose {rise:.3f} K for +0.5 K"
    # comfort stays measured against the fixed 23–25 °C band; less cooling saves energy
    assert r1.kpis["energy_total_kWh"] < r0.kpis["energy_total_kWh"]
    if kind == "hybrid":
        assert set(r1.timeseries["ctrl:applied_zone_offset"][r1.timeseries["operating"].astype(bool)]) == {0.5}


def _hand_zat_term(samples: np.ndarray, setpoint: float = 24.0) -> float:
    """Eq. 2's ZAT term by hand from ``setpoint``: |d| below −1 K, d² above +1 K."""
    total = 0.0
    for t in np.asarray(samples, dtype=float).ravel():
        d = t - setpoint
        if d < -1.0:
            total += -d
        elif d > 1.0:
            total += d * d
    return total


def test_extended_env_reward_measures_comfort_from_the_fixed_setpoint(monkeypatch):
    calls: list[tuple[np.ndarray, float]] = []
    real = gym_env_module.zat_violation_term

    def recording(samples, setpoint=24.0, band=1.0):
        calls.append((np.array(samples, dtype=float), float(setpoint)))
        return real(samples, setpoint, band)

    monkeypatch.setattr(gym_env_module, "zat_violation_term", recording)
    env = AHUSupervisoryEnv(RunSpec(start="07-03", end="07-03"), actions="extended")
    try:
        assert env.action_space.shape == (4,)
        np.testing.assert_allclose(env.action_space.high[3], 1.0)
        np.testing.assert_allclose(env.action_space.low[3], -1.0)
        env.reset(seed=0)
        with pytest.raises(ValueError, match=r"4 values \(SWT \[°C\], damper \[-\], valve \[-\], zone offset \[K\]"):
            env.step(np.array([7.0, 0.5, 1.0]))
        infos, terms = [], []
        done = False
        while not done:
            calls.clear()
            _, _, terminated, truncated, info = env.step(np.array([7.0, 0.5, 1.0, 1.0]))
            infos.append(info)
            terms.append(calls[-1])
            done = terminated or truncated
    finally:
        env.close()
    assert len(infos) == 26  # 06:00-19:00
    # the offset was applied over every operating step, and held as asked
    np.testing.assert_allclose([i["applied_zone_offset"] for i in infos], 1.0)
    np.testing.assert_allclose(infos[0]["held_action"], [7.0, 0.5, 1.0, 1.0])
    assert {setpoint for _, setpoint in terms} == {24.0}
    hand = [_hand_zat_term(samples) for samples, _ in terms]
    np.testing.assert_allclose([i["zat_violation"] for i in infos], hand, rtol=1e-12, atol=1e-12)
    # the same samples measured from the moved 25 °C setpoint would be charged differently
    # (zones between 23 and 24 °C count below 25 - 1 K): the term is not that one
    moved = sum(_hand_zat_term(samples, 25.0) for samples, _ in terms)
    assert abs(moved - sum(hand)) > 1.0


def test_paper_env_keeps_three_actions_and_reports_no_offset():
    env = AHUSupervisoryEnv(RunSpec(start="07-03", end="07-03"))
    try:
        assert env.action_space.shape == (3,)
        env.reset(seed=0)
        with pytest.raises(ValueError, match=r"action must have 3 values \(SWT \[°C\], damper \[-\], valve \[-\]"):
            env.step(np.array([7.0, 0.5, 1.0, 0.5]))
        _, _, _, _, info = env.step(np.array([7.0, 0.5, 1.0]))
    finally:
        env.close()
    assert info["applied_zone_offset"] == 0.0
    assert info["held_action"].shape == (3,) and info["applied_action"].shape == (3,)
