"""Training on several environments at once (``TrainConfig.n_envs``): settings, the warm start
in a vectorised replay buffer, and (slow) the same seed giving the same model."""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.buffers import ReplayBuffer

from vavlab.errors import ConfigError
from vavlab.rl.config import TrainConfig
from vavlab.rl.imitation import ExpertEpisode, prefill_replay_buffer
from vavlab.rl.wrappers import EpisodeLog, episode_seed
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03", seed=3)


def test_n_envs_left_out_of_the_identity_at_one():
    assert "n_envs" not in TrainConfig().as_dict()
    assert TrainConfig(episodes=3, n_envs=2).as_dict()["n_envs"] == 2
    assert TrainConfig.from_dict(TrainConfig(episodes=3, n_envs=2).as_dict()).n_envs == 2


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_envs": 0}, "n_envs must be >= 1, got 0"),
        ({"n_envs": 2, "episodes": 4}, "the 3 training episodes (episodes - 1) must be a multiple of n_envs"),
        ({"n_envs": 2, "episodes": 3, "n_steps": 3}, "n_steps=3 (n-step returns) is not supported with n_envs=2"),
    ],
)
def test_unsupported_n_envs_settings_are_refused(kwargs, message):
    with pytest.raises(ConfigError) as err:
        TrainConfig(**kwargs)
    assert message in str(err.value) and "Fix:" in str(err.value)


def test_worker_reset_seeds_are_distinct_training_episodes():
    class Seeds(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))

        def __init__(self):
            self.seeds = []

        def reset(self, *, seed=None, options=None):
            self.seeds.append(seed)
            return np.zeros(1, dtype=np.float32), {}

    envs = [Seeds() for _ in range(3)]
    logs = [EpisodeLog(e, 7, offset=j, stride=3) for j, e in enumerate(envs)]
    for _ in range(2):
        for log in logs:
            log.reset()
    got = sorted(s for e in envs for s in e.seeds)
    assert got == [7 * 1000 + 1 + i for i in range(6)]  # episodes 0..5, each once
    single = Seeds()
    EpisodeLog(single, 7).reset()
    assert single.seeds == [episode_seed(7, 0)]


def test_warm_start_fills_every_environment_slot():
    n, low, high = 5, np.array([4.0, 0.2, 0.0]), np.array([15.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(n + 1, 2)).astype(np.float32)
    actions = np.column_stack([rng.uniform(4, 15, n), rng.uniform(0.2, 1, n), rng.uniform(0, 1, n)])
    truncated = np.zeros(n, dtype=bool)
    truncated[-1] = True
    episode = ExpertEpisode(obs[:-1], actions, np.arange(n, dtype=float), obs[1:], np.zeros(n, dtype=bool), truncated)
    box = gym.spaces.Box(low.astype(np.float32), high.astype(np.float32))
    buffer = ReplayBuffer(20, gym.spaces.Box(-10, 10, (2,)), gym.spaces.Box(-1, 1, (3,)), device="cpu", n_envs=2)
    assert prefill_replay_buffer(buffer, episode, box, reward_scale=0.5) == n
    assert buffer.pos == n
    expected = 2 * (actions - low) / (high - low) - 1  # the affine map onto [-1, 1]
    for slot in range(2):
        np.testing.assert_allclose(buffer.observations[:n, slot], obs[:-1])
        np.testing.assert_allclose(buffer.next_observations[:n, slot], obs[1:])
        np.testing.assert_allclose(buffer.actions[:n, slot], expected, atol=1e-6)
        np.testing.assert_allclose(buffer.rewards[:n, slot], 0.5 * np.arange(n))
        assert buffer.dones[:n, slot].tolist() == [0, 0, 0, 0, 1]
        assert buffer.timeouts[:n, slot].tolist() == [0, 0, 0, 0, 1]  # a time limit, bootstrapped


def _parameters(path):
    from stable_baselines3 import SAC

    return {k: v.numpy() for k, v in SAC.load(path, device="cpu").policy.state_dict().items()}


@pytest.mark.slow  # two trainings of 2 parallel one-day episodes each: ~40 s apiece on 2 cores
def test_same_seed_same_model_with_two_environments(tmp_path):
    from vavlab.rl.train import train

    config = TrainConfig(episodes=3, run=DAY, n_envs=2)
    runs = [train(config, tmp_path / f"run{i}", resume=False, progress=False) for i in range(2)]
    a, b = (_parameters(r.model_path) for r in runs)
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    cols = ["episode", "kind", "steps", "energy_total_kWh", "zat_violation", "sat_violation", "reward"]
    ep = runs[0].episodes
    assert ep[cols].equals(runs[1].episodes[cols])
    assert ep["kind"].tolist() == ["expert_a2006", "train", "train", "deployment"]
    assert (ep["steps"] == 26).all()
    # the two workers ran different episodes (their own reset seeds), not one twice
    assert ep.loc[1, "reward"] != ep.loc[2, "reward"]
    folder = runs[0].out_dir / "checkpoints" / "ep_002"
    state = json.loads((folder / "state.json").read_text(encoding="utf-8"))
    assert state["num_timesteps"] == 2 * 26 and state["env_resets"] == [2, 2]
    with open(folder / "replay_buffer.pkl", "rb") as f:
        buffer = pickle.load(f)
    assert buffer.n_envs == 2 and buffer.pos == 26 + 26  # the warm start in each slot, then one episode each
    np.testing.assert_array_equal(buffer.observations[:26, 0], buffer.observations[:26, 1])
    assert not np.array_equal(buffer.observations[26:52, 0], buffer.observations[26:52, 1])
    with pytest.raises(ConfigError, match="cannot be resumed"):
        train(config, runs[0].out_dir, resume=True, progress=False)


def test_cli_n_envs_reaches_the_settings(tmp_path, capsys):
    from vavlab.cli import main

    out = tmp_path / "o"
    args = ["train", "--n-envs", "2", "--episodes", "4", "--start", "07-03", "--end", "07-03", "--quiet"]
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "with n_envs=2 the 3 training episodes (episodes - 1) must be a multiple of n_envs" in err
    assert "Fix: episodes = 2 k + 1, e.g. 3" in err
