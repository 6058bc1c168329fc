"""Helpers of the RL tests: a toy environment with the study's spaces and the project's SAC.

Model construction lives here only, so an API change is adapted in one place.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from vavlab.control.hybrid import SWT_RANGE
from vavlab.env.observation import observation_bounds, observation_space
from vavlab.hvac.sizing import size_plant
from vavlab.rl.imitation import ExpertEpisode
from vavlab.rl.spaces import rescaled, scale_action

ZONES = ("Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4", "Core_ZN")
AREA = (113.45, 67.30, 113.45, 67.30, 149.66)
VOLUME = (346.02, 205.27, 346.02, 205.27, 456.46)


class BestActionBandit(gym.Env):
    """One-step episodes with the Table 3 observation space and the physical action space.

    The observation is random (plausible operating values); the reward is
    −‖scaled(a) − a*‖², so the optimal policy is the known action ``best`` whatever the
    observation, and the optimal Q is the reward itself (every step terminates).
    """

    def __init__(self, best=(9.0, 0.8, 0.3), seed: int = 0) -> None:
        self.design = size_plant(ZONES, AREA, VOLUME)
        self.observation_space = observation_space(self.design)
        self.action_space = spaces.Box(
            low=np.array([SWT_RANGE[0], 0.2, 0.0], dtype=np.float32),
            high=np.array([SWT_RANGE[1], 1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )
        self.best = np.asarray(best, dtype=np.float64)
        self.best_scaled = scale_action(self.best, self.action_space.low, self.action_space.high)
        self._rng = np.random.default_rng(seed)
        self._low, self._high = observation_bounds(self.design)

    def sample_observation(self) -> np.ndarray:
        """A plausible Table 3 vector: temperatures near 24 °C, flows and positions mid-range."""
        n = self.design.n_zones
        r = self._rng
        vec = np.concatenate(
            [
                [r.uniform(11, 16), r.uniform(0.3, 1.2), r.uniform(0.1, 0.5)],
                r.uniform(22.5, 25.5, n),
                [r.uniform(18, 33)],
                r.uniform(0.2, 1.0, n),
                [
                    r.uniform(0.2, 1.0),
                    r.uniform(18, 30),
                    r.uniform(0.0, 1.5e-3),
                    r.uniform(5, 12),
                    r.uniform(9, 16),
                    r.uniform(6, 19),
                    r.uniform(0, 1),
                ],
                r.uniform(18, 33, 4),
            ]
        )
        return np.clip(vec, self._low, self._high).astype(np.float32)

    def reward(self, action) -> float:
        a = scale_action(action, self.action_space.low, self.action_space.high)
        return -float(np.sum((a - self.best_scaled) ** 2))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.sample_observation(), {}

    def step(self, action):
        return self.sample_observation(), self.reward(action), True, False, {}

    def fixed_episode(self, n: int) -> ExpertEpisode:
        """``n`` transitions with uniformly random actions (a fixed replay buffer)."""
        obs = np.array([self.sample_observation() for _ in range(n)])
        low, high = self.action_space.low, self.action_space.high
        actions = self._rng.uniform(low, high, size=(n, 3))
        rewards = np.array([self.reward(a) for a in actions])
        return ExpertEpisode(
            obs,
            actions,
            rewards,
            np.array([self.sample_observation() for _ in range(n)]),
            np.ones(n, dtype=bool),
            np.zeros(n, dtype=bool),
        )


def project_sac(base: gym.Env, expert: ExpertEpisode, **config):
    """The SAC model ``vavlab.rl.train`` builds (its settings, ``TrainConfig(**config)``) on ``base``."""
    from vavlab.rl.config import TrainConfig
    from vavlab.rl.train import _make_model
    from vavlab.spec import RunSpec

    seed = config.pop("seed", 0)
    return _make_model(rescaled(base), TrainConfig(run=RunSpec(seed=seed), **config))
