"""Training changes the policy: SAC, built with the project's settings, learns a toy case.

No EnergyPlus: :class:`rl_testutils.BestActionBandit` has the study's Table 3 observation
space and physical action space, one-step episodes and the reward −‖a − a*‖² (actions scaled
to [-1, 1]), so the optimal action a* is known and the optimal Q is the reward. A fixed
replay buffer of 256 random-action transitions is filled by the warm-start routine
(:func:`vavlab.rl.imitation.prefill_replay_buffer`), then 200 gradient steps of the model
:mod:`vavlab.rl.train` builds (``TrainConfig`` defaults: lr 1e-4, batch 128, 2 × 64, automatic
entropy) must

- change the actor's weights,
- lower the critics' squared Bellman error on that buffer (target: the reward) below half of
  its initial value (measured: 19.9 → 1.4),
- bring the deterministic policy closer to a* (mean distance below 0.85 × its initial value;
  measured 1.16 → 0.62).

A learner that does nothing (zero learning rate, no gradient steps, a frozen actor) fails.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from rl_testutils import BestActionBandit, project_sac

from vavlab.rl.imitation import prefill_replay_buffer
from vavlab.rl.spaces import scale_action

STEPS = 200


def _actor_weights(model) -> torch.Tensor:
    return torch.cat([p.detach().flatten() for p in model.actor.parameters()]).clone()


@pytest.fixture(scope="module")
def learned():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        env = BestActionBandit(seed=0)
        episode = env.fixed_episode(256)
        model = project_sac(env, episode, seed=0)
        assert prefill_replay_buffer(model.replay_buffer, episode, env.action_space) == 256
        obs = torch.as_tensor(episode.observations)
        act = torch.as_tensor(scale_action(episode.actions, env.action_space.low, env.action_space.high))
        target = torch.as_tensor(episode.rewards, dtype=torch.float32)[:, None]

        def critic_loss() -> float:
            with torch.no_grad():
                return float(sum(torch.mean((q - target) ** 2) for q in model.critic(obs, act)))

        def distance() -> float:
            a = model.predict(episode.observations, deterministic=True)[0]
            return float(np.mean(np.linalg.norm(a - env.best_scaled, axis=1)))

        before = {"weights": _actor_weights(model), "critic": critic_loss(), "distance": distance()}
        from stable_baselines3.common.logger import configure

        model.set_logger(configure(None, [""]))
        model.train(gradient_steps=STEPS, batch_size=model.batch_size)
        assert model.replay_buffer.pos == 256  # the buffer stayed fixed
        after = {"weights": _actor_weights(model), "critic": critic_loss(), "distance": distance()}
    finally:
        torch.set_num_threads(threads)
    print(
        f"critic loss {before['critic']:.2f} -> {after['critic']:.2f}; "
        f"distance to a* {before['distance']:.3f} -> {after['distance']:.3f}"
    )
    return before, after


def test_gradient_steps_change_the_actor(learned):
    before, after = learned
    assert float((after["weights"] - before["weights"]).norm()) > 1e-2


def test_critic_loss_falls_on_the_fixed_buffer(learned):
    before, after = learned
    assert after["critic"] < 0.5 * before["critic"]


def test_policy_moves_towards_the_better_action(learned):
    before, after = learned
    assert after["distance"] < 0.85 * before["distance"]
