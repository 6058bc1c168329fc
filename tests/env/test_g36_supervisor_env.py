"""The ``"g36"`` action set in the environment: Guideline 36 runs the plant, the zero action is G36.

The zero action (and ``expert_step``) must reproduce ``vavlab simulate --controller g36`` (the same
controller, the climate's economizer high limit, the same plant): energy equal to float noise.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vavlab.control.g36 import Guideline36Controller
from vavlab.env.gym_env import AHUSupervisoryEnv
from vavlab.env.reward import operating_reward_terms
from vavlab.env.run import simulate
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03")
TERMS = ("energy_fan_kWh", "energy_chiller_kWh")


@pytest.fixture(scope="module")
def env():
    e = AHUSupervisoryEnv(DAY, actions="g36")
    yield e
    e.close()


@pytest.fixture(scope="module")
def g36_run(tmp_path_factory):
    return simulate(Guideline36Controller(), tmp_path_factory.mktemp("g36"), spec=DAY, plots=False)


def _episode(env, step):
    env.reset(seed=0)
    sums = dict.fromkeys(TERMS, 0.0)
    applied = []
    done = False
    while not done:
        _, _, terminated, truncated, info = step()
        done = terminated or truncated
        for k in TERMS:
            sums[k] += info[k]
        applied.append(info["applied_action"])
    return sums, np.array(applied)


def test_zero_action_and_expert_step_are_simulate_g36(env, g36_run):
    ref = operating_reward_terms(g36_run.timeseries)
    zero, applied = _episode(env, lambda: env.step(np.zeros(3, dtype=np.float32)))
    expert, _ = _episode(env, env.expert_step)
    for k in TERMS:
        # same controller and plant, two bookkeepings: equal to round-off
        assert zero[k] == pytest.approx(ref[k], rel=1e-9, abs=1e-9), k
        assert expert[k] == pytest.approx(ref[k], rel=1e-9, abs=1e-9), k
    assert applied.shape == (26, 3) and not applied.any()  # 06:00-19:00, offsets (sat, chw, zone) 0
    assert ref["energy_chiller_kWh"] > 1.0  # a real cooling day
    # an action moves G36: +2 K SAT, +3 K SWT, +1 K zone use less chiller energy on this day
    moved, applied = _episode(env, lambda: env.step(np.array([2.0, 3.0, 1.0], dtype=np.float32)))
    assert moved["energy_chiller_kWh"] < 0.95 * ref["energy_chiller_kWh"]
    assert np.all(applied[:, 2] == 1.0) and np.all(applied[:, 1] > 0.0)


def test_sb3_check_env_with_g36_actions(env):
    from stable_baselines3.common.env_checker import check_env

    from vavlab.rl.spaces import rescaled

    assert env.actions.names == ("sat_offset", "chw_offset", "zone_offset")
    assert isinstance(env.controller.base if env.controller else Guideline36Controller(), Guideline36Controller)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(env, warn=True)
        check_env(rescaled(env), warn=True)
