"""Training on the ``"portable"`` observation: the setting, its refusal with residual learning,
and the learner's fixed input scaling of its space."""

from __future__ import annotations

import numpy as np
import pytest

from vavlab.env.observation import observation_scaling, observation_space, physical_scaling_for_space
from vavlab.errors import ConfigError
from vavlab.hvac.sizing import size_plant
from vavlab.rl.config import TrainConfig


def test_portable_is_a_training_observation():
    assert TrainConfig(observation="portable").observation == "portable"
    with pytest.raises(ConfigError, match="observation must be one of paper, vavlab, portable"):
        TrainConfig(observation="aggregate")


def test_portable_with_residual_is_refused():
    with pytest.raises(ConfigError, match="'portable' observation aggregates away"):
        TrainConfig(observation="portable", residual=True)


@pytest.mark.parametrize("n", [2, 5])
def test_scaling_from_the_space_equals_the_documented_ranges(n):
    design = size_plant([f"Z{i}" for i in range(n)], [100.0] * n, [300.0] * n)
    centre, half = observation_scaling(design, "portable")
    c2, h2 = physical_scaling_for_space(observation_space(design, "portable"), "portable")
    np.testing.assert_array_equal(centre, c2)
    np.testing.assert_array_equal(half, h2)
    # SAT requests 0-3N, pressure requests 0-N; zone temperatures less 24 °C: 15-35 °C -> -9..11 K
    assert (centre[10], half[10], centre[11], half[11]) == (1.5 * n, 1.5 * n, 0.5 * n, 0.5 * n)
    assert (centre[4], half[4]) == (1.0, 10.0)
