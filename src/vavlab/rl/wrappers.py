"""The gymnasium wrappers between the environment and the SAC learner of :func:`vavlab.rl.train.train`.

:class:`EpisodeLog` seeds every reset by its episode index and sums each episode's reward
terms; :class:`LearningReward` replaces Eq. 2 by the learning reward of the settings
(:func:`learning_reward`); :func:`learning_env` stacks them with the action scaling (or the
residual action map, :mod:`vavlab.rl.residual`) and the reward scale.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from vavlab.rl.config import TrainConfig
from vavlab.rl.imitation import COMPONENTS, ExpertEpisode
from vavlab.rl.spaces import rescaled


class EpisodeLog(gym.Wrapper):
    """Seeds every reset by its index and sums the reward terms of each episode.

    Also times the simulation (``reset`` and ``step``) so learning time can be told apart.
    """

    def __init__(self, env: gym.Env, seed: int) -> None:
        super().__init__(env)
        self.base_seed = int(seed)
        self.resets = 0
        self.simulation_s = 0.0
        self.completed: list[dict[str, float]] = []
        self._sums = dict.fromkeys(COMPONENTS, 0.0)
        self._steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        # The incoming seed (SB3's) is ignored: the episode index fixes it, so a resumed run
        # resets exactly like an uninterrupted one.
        t0 = time.perf_counter()
        out = self.env.reset(seed=episode_seed(self.base_seed, self.resets), options=options)
        self.resets += 1
        self._sums = dict.fromkeys(COMPONENTS, 0.0)
        self._steps = 0
        self.simulation_s += time.perf_counter() - t0
        return out

    def step(self, action):
        t0 = time.perf_counter()
        obs, r, terminated, truncated, info = self.env.step(action)
        self.simulation_s += time.perf_counter() - t0
        for k in COMPONENTS:
            self._sums[k] += float(info[k])
        self._steps += 1
        if terminated or truncated:
            self.completed.append({"steps": self._steps, **self._sums})
        return obs, r, terminated, truncated, info


def episode_seed(seed: int, index: int) -> int:
    """Reset seed of the environment's ``index``-th learning episode."""
    return int(seed) * 1000 + 1 + int(index)


def learning_reward(components: Mapping[str, Any], config: TrainConfig) -> float:
    """The reward SAC learns from for one step's ``components`` (the environment's ``info``), unscaled."""
    if config.learning_reward == "kpi":
        energy = float(components["energy_fan_kWh"]) + float(components["energy_chiller_kWh"])
        weight = config.comfort_weight
        assert weight is not None  # resolved by TrainConfig.__post_init__
        return -energy - weight * float(components["comfort_Kh"])
    return float(components["reward"])


class LearningReward(gym.Wrapper):
    """Replaces the environment's reward (Eq. 2) by :func:`learning_reward`; the info keeps Eq. 2."""

    def __init__(self, env: gym.Env, config: TrainConfig) -> None:
        super().__init__(env)
        self.config = config

    def step(self, action):
        obs, _r, terminated, truncated, info = self.env.step(action)
        return obs, learning_reward(info, self.config), terminated, truncated, info


def learning_episode(episode: ExpertEpisode, config: TrainConfig) -> ExpertEpisode:
    """``episode`` with its rewards replaced by the learning reward of ``config``."""
    if config.learning_reward == "eq2":
        return episode
    comps = episode.components
    rewards = np.array(
        [learning_reward({k: comps[k][i] for k in comps}, config) for i in range(len(episode))], dtype=np.float64
    )
    return replace(episode, rewards=rewards)


def learning_env(base, config: TrainConfig) -> tuple[gym.Env, EpisodeLog]:
    """The environment SAC learns on (wrapping ``base``) and its :class:`EpisodeLog`."""
    log = EpisodeLog(base, config.seed)
    inner: gym.Env = LearningReward(log, config) if config.learning_reward != "eq2" else log
    spec = config.residual_spec()
    if spec is not None:
        from vavlab.rl.residual import ResidualAction

        env: gym.Env = ResidualAction(inner, spec)
    else:
        env = rescaled(inner)
    if config.reward_scale != 1.0:
        scale = float(config.reward_scale)
        env = gym.wrappers.TransformReward(env, lambda r: scale * r)  # type: ignore[operator]
    return env, log
