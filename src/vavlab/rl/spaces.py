"""Action scaling between the environment's physical actions and the learner's [-1, 1] box.

The environment keeps physical actions (SWT [°C], OA damper [-], valve [-]); SAC learns on
``gymnasium.wrappers.RescaleAction(env, -1, 1)``, whose affine map is the one below (the
stable-baselines3 convention: ``-1`` is the lower bound, ``+1`` the upper bound).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleAction


def scale_action(action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Physical action -> [-1, 1] (clipped into [low, high] first)."""
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    a = np.clip(np.asarray(action, dtype=np.float64), low, high)
    return (2.0 * (a - low) / (high - low) - 1.0).astype(np.float32)


def unscale_action(scaled: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """[-1, 1] -> physical action in [low, high] (the scaled value clipped to [-1, 1] first)."""
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    s = np.clip(np.asarray(scaled, dtype=np.float64), -1.0, 1.0)
    return low + 0.5 * (s + 1.0) * (high - low)


def rescaled(env: gym.Env) -> gym.Env:
    """``env`` with its Box action space mapped to [-1, 1] (float32 bounds, no precision warning)."""
    return RescaleAction(env, np.float32(-1.0), np.float32(1.0))
