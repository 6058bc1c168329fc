"""Fixed observation scaling inside the SAC networks (an optional training setting).

The Table 3 vector mixes magnitudes (flows of ~0.001–1 m³/s, temperatures of ~10–35 °C, the
hour 0–24). :class:`StandardizedObservation` subtracts a fixed centre and divides by a fixed
scale as the first layer of the policy and critics. Training uses the documented physical
ranges of :func:`vavlab.env.observation.observation_scaling` (:func:`physical_scaling_kwargs`),
not the statistics of an episode: the A2006 episode's standard deviations (SWT 0.74 K; the
chilled-water flow at the 1e-3 floor) put actions the agent must explore far outside the
range the networks saw (SWT 12 °C at z = +7.4). Being part of the
model's state, the scaling travels in ``model.zip``: a deployed model needs no separate
statistics file.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from vavlab.errors import ConfigError


class StandardizedObservation(BaseFeaturesExtractor):
    """Features ``(obs - mean) / scale`` of a flat Box observation.

    Parameters
    ----------
    observation_space : gymnasium.spaces.Box
    mean, scale : sequence of float
        Per-entry offset and (positive) scale, same length as the observation.
    """

    def __init__(self, observation_space: spaces.Box, mean: Sequence[float], scale: Sequence[float]) -> None:
        n = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=n)
        mean_a, scale_a = np.asarray(mean, dtype=np.float32), np.asarray(scale, dtype=np.float32)
        if mean_a.shape != (n,) or scale_a.shape != (n,):
            raise ConfigError(f"mean and scale need {n} values each, got {mean_a.shape} and {scale_a.shape}")
        if not np.all(scale_a > 0):
            raise ConfigError("every scale must be > 0")
        self.register_buffer("mean", torch.as_tensor(mean_a))
        self.register_buffer("scale", torch.as_tensor(scale_a))

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return (observations.flatten(1) - self.mean) / self.scale


def physical_scaling_kwargs(observation_space: spaces.Box, variant: str) -> dict:
    """SB3 ``policy_kwargs`` entries for the fixed physical scaling of an observation ``variant``.

    The plant design's flows are recovered from the space's bounds (twice the nominal values,
    :func:`vavlab.env.observation.observation_bounds`), so the scaling depends on the space
    alone.
    """
    from vavlab.env.observation import physical_scaling_for_space

    centre, half = physical_scaling_for_space(observation_space, variant)
    return {
        "features_extractor_class": StandardizedObservation,
        "features_extractor_kwargs": {"mean": centre.tolist(), "scale": half.tolist()},
    }
