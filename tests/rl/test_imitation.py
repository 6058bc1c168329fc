"""Imitation warm start: the pre-filled replay buffer reproduces the A2006 trajectory."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import SAC

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.schedule import StudySchedule
from vavlab.env.gym_env import AHUSupervisoryEnv
from vavlab.env.reward import reward, sat_violation_term, zat_violation_term
from vavlab.env.run import simulate
from vavlab.rl.imitation import behavior_cloning, prefill_replay_buffer, record_expert_episode
from vavlab.rl.spaces import rescaled, scale_action, unscale_action
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03")


def test_scale_unscale_round_trip():
    low, high = np.array([4.0, 0.2, 0.0]), np.array([15.0, 1.0, 1.0])
    phys = np.array([[4.0, 0.2, 0.0], [15.0, 1.0, 1.0], [9.5, 0.6, 0.5]])
    s = scale_action(phys, low, high)
    np.testing.assert_allclose(s, [[-1, -1, -1], [1, 1, 1], [0, 0, 0]], atol=1e-6)  # affine ends and midpoint
    np.testing.assert_allclose(unscale_action(s, low, high), phys, atol=1e-5)
    # out of the box: clipped first
    np.testing.assert_allclose(scale_action([20.0, 0.0, 0.5], low, high), [1.0, -1.0, 0.0], atol=1e-6)


def _a2006_reward_sum(tmp_path) -> float:
    """Eq. 2 summed over the operating zone steps of a plain ``simulate(ASHRAE2006Controller())`` run."""
    ts = simulate(ASHRAE2006Controller(), tmp_path, spec=DAY, plots=False).timeseries
    sched = StudySchedule()
    start = ts["hour"] - ts["dt_s"] / 3600.0
    on = np.array(
        [sched.hvac_available(h, int(d), bool(hol)) for h, d, hol in zip(start, ts["day_of_week"], ts["holiday"])]
    )
    op = ts[on]
    zat = op[[c for c in op.columns if c.startswith("zat:")]].to_numpy()
    return reward(
        float((op["fan_power"] * op["dt_s"]).sum() / 3.6e6),
        float((op["chiller_power"] * op["dt_s"]).sum() / 3.6e6),
        zat_violation_term(zat, 24.0),
        sat_violation_term(op["supply_air_temperature"].to_numpy()),
    )


def test_prefilled_buffer_reproduces_a2006(tmp_path):
    env = AHUSupervisoryEnv(DAY)
    try:
        episode = record_expert_episode(env, seed=0)
        n = len(episode)
        # the end of the period is a time limit (issue 14, defect 4), never a terminal state
        assert n == 26 and episode.truncated[-1] and not episode.truncated[:-1].any()
        assert not episode.terminated.any()
        # transitions chain: each next observation is the following step's observation
        np.testing.assert_array_equal(episode.next_observations[:-1], episode.observations[1:])
        model = SAC("MlpPolicy", rescaled(env), buffer_size=1000, seed=0, device="cpu")
        added = prefill_replay_buffer(model.replay_buffer, episode, env.action_space)
        buf = model.replay_buffer
        assert added == n and buf.pos == n
        np.testing.assert_array_equal(buf.observations[:n, 0], episode.observations)
        np.testing.assert_array_equal(buf.next_observations[:n, 0], episode.next_observations)
        np.testing.assert_allclose(buf.rewards[:n, 0], episode.rewards, rtol=1e-6)  # float32 storage
        # stored as SB3 stores a time limit: done, flagged as a timeout, so that the sampled
        # done (dones x (1 - timeouts)) is 0 everywhere and the target bootstraps
        assert buf.dones[:n, 0].tolist() == episode.truncated.tolist()
        assert buf.timeouts[:n, 0].tolist() == episode.truncated.tolist()
        assert float(buf._get_samples(np.arange(n)).dones.sum()) == 0.0
        # actions: in [-1, 1], and they map back to the clipped physical A2006 actions
        a = buf.actions[:n, 0]
        assert np.all(np.abs(a) <= 1.0)
        clipped = np.clip(episode.actions, env.action_space.low, env.action_space.high)
        np.testing.assert_allclose(unscale_action(a, env.action_space.low, env.action_space.high), clipped, atol=1e-5)
        # what SB3 would store for these physical actions on the rescaled env
        np.testing.assert_allclose(
            a, model.policy.scale_action(scale_action(clipped, env.action_space.low, env.action_space.high)), atol=1e-6
        )
        # the expert episode is the A2006 closed loop: same reward sum as an independent run
        # (round-off only; float32 buffer storage: rel 1e-6)
        assert float(buf.rewards[:n, 0].sum()) == pytest.approx(_a2006_reward_sum(tmp_path), rel=1e-6)
        assert episode.totals()["reward"] == pytest.approx(float(episode.rewards.sum()), rel=1e-12)
        # optional behaviour cloning: the deterministic policy moves towards the expert's actions
        target = np.clip(scale_action(episode.actions, env.action_space.low, env.action_space.high), -0.99, 0.99)
        before = np.abs(model.predict(episode.observations, deterministic=True)[0] - target).mean()
        losses = behavior_cloning(model, episode, env.action_space, steps=600, seed=0)
        after = np.abs(model.predict(episode.observations, deterministic=True)[0] - target).mean()
        # measured after/before = 0.486 (300 steps, torch 2.13.0 CPU; 0.39 after 1000 steps): 0.7
        # leaves a 30 % margin for other builds and still fails a cloning that does not move the
        # policy (ratio 1)
        assert losses[-1] < losses[0] and after < 0.7 * before, (before, after)
        with pytest.raises(ValueError, match="do not fit"):
            prefill_replay_buffer(
                SAC("MlpPolicy", rescaled(env), buffer_size=10, device="cpu").replay_buffer, episode, env.action_space
            )
    finally:
        env.close()
