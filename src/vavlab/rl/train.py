"""Training of the SAC supervisory agent (paper §3.1.1), with checkpoints and resume.

:func:`train` follows the paper's recipe: stable-baselines3 SAC (MLP 2 x 64, batch 128,
learning rate 1e-4, ``learning_starts = 0``) on the environment with its actions rescaled to
[-1, 1]; the replay buffer pre-filled with one A2006 episode (:mod:`vavlab.rl.imitation`);
100 gradient steps once before the first environment step, then 1 per step; ``episodes``
episodes of the period, the last one a deterministic deployment of the learned policy with
no learning.

Outputs in ``out_dir``:

- ``episodes.csv``: per episode the sums of the reward terms (``energy_fan_kWh``,
  ``energy_chiller_kWh``, ``zat_violation``, ``sat_violation``, ``reward``) and the wall time
  split into simulation and learning (the data of the paper's Fig. 9). Episode 0 is the A2006
  warm-start episode, the last one the deployment;
- ``checkpoints/ep_NNN/``: model zip (with the building record), replay buffer and
  ``state.json`` (episodes done, RNG states) after the warm start (``ep_000``) and after every
  training episode, written atomically; ``checkpoints/latest.json``
  names the last complete one. Only the newest keeps its replay buffer;
- ``tb/``: TensorBoard logs; ``model.zip``: the final model, with the building it was
  trained on (:mod:`vavlab.env.building_record`); written as ``model.partial.zip`` before
  the deployment and renamed last, so a ``model.zip`` is always a finished training's;
- ``INCOMPLETE`` while the run is not finished (:mod:`vavlab.io.runfolder`; a rerun keeps
  ``checkpoints/``, ``tb/`` and ``episodes.csv`` when resuming and removes the rest);
- ``deployment/``: :func:`vavlab.env.run.simulate` outputs of the deployment with
  :func:`vavlab.rl.policy.drl_controller`; ``summary.json``.

Resume: with ``resume=True`` a run restarts from the last complete checkpoint. The model,
optimiser states, replay buffer and the Python/NumPy/torch RNG states are restored and every
environment reset is seeded by its episode index, so an interrupted and resumed run gives
the same episodes as an uninterrupted one (on the same machine and torch thread count).

Presets (:data:`PRESETS`, ``TrainConfig.from_preset(name, **overrides)``, ``vavlab train
--preset``):

- ``paper``: Table 2 exactly (the defaults of :class:`TrainConfig`): the 25-value Table 3
  observation, Eq. 2 unscaled, ``ent_coef="auto"``, γ 0.99, the A2006 30-min-mean warm start;
- ``vavlab``: this project's recipe: residual actions around a physics prior
  (:mod:`vavlab.rl.residual`: the ``reference`` rule, or with ``search_params`` the rule tuned
  by ``vavlab search``; the actor starts at the prior), demonstrations the agent can reproduce
  (the prior's own episode and one of held random corrections), a learning reward aligned with
  the KPIs (``learning_reward="kpi"``: energy plus 10 kWh per K·h of occupied deviation from
  the 23–25 °C band; Eq. 2 is still recorded), the calendar features
  (``observation="vavlab"``), fixed physical input scaling, the reward ×0.1, a small fixed α
  0.003, γ 0.95, 3-step returns (SB3's ``NStepReplayBuffer``), learning rate 3e-4, batch 256,
  2 gradient steps per step, 4 episodes (3 online, then the deployment; more episodes did not
  lower the validation energy in the probes, see CHANGELOG), no offline gradient steps before
  the first online episode (so ``ep_000`` is the prior itself). Its evaluation is :mod:`vavlab.protocol`.

Both presets store the end of the period as a time limit (``truncated``), not a terminal
state (so the learner bootstraps through it).
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from vavlab.control.hybrid import check_actions
from vavlab.errors import ConfigError
from vavlab.io.results import write_csv_atomic, write_json_atomic
from vavlab.io.runfolder import run_folder
from vavlab.rl.checkpoints import latest_checkpoint, rng_state, set_rng_state, write_checkpoint
from vavlab.rl.imitation import (
    COMPONENTS,
    ExpertEpisode,
    behavior_cloning,
    prefill_replay_buffer,
    record_expert_episode,
    record_teacher_episode,
)
from vavlab.rl.spaces import rescaled
from vavlab.spec import RunSpec

#: Columns of ``episodes.csv``.
EPISODE_COLUMNS = (
    "episode",
    "kind",
    "steps",
    "energy_fan_kWh",
    "energy_chiller_kWh",
    "energy_total_kWh",
    "zat_violation",
    "sat_violation",
    "reward",
    "comfort_Kh",
    "simulation_s",
    "learning_s",
    "wall_s",
)


@dataclass
class TrainConfig:
    """Settings of one training run (defaults: the paper's, July, Chicago TMY3).

    Attributes
    ----------
    episodes : int
        Episodes of the period in all, the last one the deterministic deployment (20).
    run : RunSpec
        Period of one episode, weather, building, steps, forecast error (default July,
        Chicago O'Hare TMY3, the generated small office); ``run.seed`` seeds SB3/torch/NumPy
        and the environment resets.
    net_arch : tuple of int
        Hidden layers of actor and critics (2 x 64).
    batch_size, learning_rate, learning_starts : int, float, int
        128, 1e-4, 0 (the buffer is pre-filled).
    initial_gradient_steps, gradient_steps : int
        Gradient steps before the first environment step (100), then per step (1).
    gamma, tau : float
        Discount factor and target smoothing (SB3 defaults 0.99, 0.005; the paper is silent).
    ent_coef : str or float
        Entropy coefficient (SB3 default "auto").
    buffer_size : int
        Replay buffer capacity [transitions]; 50 000 holds 20 July episodes plus the warm start.
    warm_start : bool
        Pre-fill the buffer with an A2006 episode (the paper's imitation learning).
    behavior_cloning_steps : int
        Optimiser steps fitting the actor to the A2006 actions before SAC starts
        (:func:`vavlab.rl.imitation.behavior_cloning`); 0 in the paper's setting.
    reward_scale : float
        Factor on the rewards SAC learns from (1 = the paper's Eq. 2 as is); the recorded
        components are always unscaled.
    normalize_observations : bool
        Scale observations inside the networks by fixed physical ranges
        (:func:`vavlab.env.observation.observation_scaling`, :mod:`vavlab.rl.features`); off
        in the paper's setting. (Standardising by the A2006 episode's statistics instead put
        actions the agent must explore far outside the range the networks saw.)
    torch_threads : int
        torch intra-op threads (1: EnergyPlus needs the other core; also deterministic).
    observation : str
        Observation variant, ``"paper"`` (Table 3) or ``"vavlab"`` (Table 3 and calendar
        features; :mod:`vavlab.env.observation`).
    demonstrations : str
        Warm-start data: ``"a2006"`` (A2006's 30-min means, the paper's) or ``"reference"``
        (the ``reference`` rule's held actions through ``env.step``, reproducible by the agent;
        :func:`vavlab.rl.imitation.record_teacher_episode`).
    n_steps : int
        n-step returns of the critic target (1: plain SAC; >1: SB3's ``NStepReplayBuffer``).
    residual : bool
        Learn residual actions around the reference prior (:mod:`vavlab.rl.residual`): the
        agent's [-1, 1]³ action is a bounded correction of the prior's action, the actor starts
        at the prior (zero mean head), and the demonstrations are the prior's own episode plus
        ``demonstration_noise`` episodes of held random corrections. Off in the paper's setting.
    residual_scale : tuple of float, optional
        Largest residual correction: SWT [K], OA damper [-], valve [-]; 0: the action is the
        prior's, exactly. None (the default): (3 K, 0.5, 0.5) with the paper actions; (0, 0, 0)
        with the extended actions, whose agent learns the zone offset alone around a prior
        that sets the other three (with all four learned, the July deployments of 5 seeds used
        1199.6–1201.7 kWh against the prior's 1180.6; with the offset alone, CHANGELOG).
    residual_prior : str
        ``"reference"`` (the reference rule) or ``"search"`` (the rule with the parameters of
        ``search_params``, a ``search.json`` written by ``vavlab search``).
    search_params : str, optional
        Path of the ``search.json`` of the ``search`` prior.
    demonstration_noise : tuple of float
        With ``residual``: one extra demonstration episode per value, with held random
        residuals of that standard deviation (in [-1, 1] units), for coverage.
    actor_log_std_init : float
        With ``residual``: initial log standard deviation of the actor (before the tanh).
    learning_reward : str
        What SAC learns from: ``"eq2"`` (the paper's Eq. 2) or ``"kpi"``: −(E_fan + E_chiller)
        − ``comfort_weight`` × the step's occupied deviation from the 23–25 °C band [K·h]
        (``info["comfort_Kh"]``), the KPIs' own measures (Eq. 2 is dominated
        by the unoccupied start-up hours and measures the ZAT term from the setpoint). Eq. 2 is
        recorded either way.
    comfort_weight : float, optional
        [kWh per K·h] of the ``"kpi"`` learning reward. None (the default): 10 with the paper
        actions, 100 with the extended actions. The zone offset trades comfort for energy
        directly, and on the validation month (June) every weight-100 trained checkpoint of 5
        seeds stayed within the comfort bounds, against 4 of 5 at weight 10 (CHANGELOG).
    actions : str
        Action set (:data:`vavlab.control.hybrid.ACTION_SETS`): ``"paper"`` (SWT, OA damper,
        cooling valve; the default of both presets) or ``"extended"`` (and the zone
        cooling-setpoint offset, 0 to +1 K). The warm-start demonstrations hold the
        offset at 0 (A2006 and the reference rule keep the 24 °C setpoint); residual runs start
        from the prior's offset ``prior_zone_offset``.
    prior_zone_offset : float
        Residual runs with the extended action set: the prior's zone cooling-setpoint offset [K].
        0.7: the fixed offset of the ``reference`` rule with the lowest June (validation) energy
        within the comfort bounds, out of 0.5 to 1.0 K in 0.1 K steps (0.8 K left the tdis bound
        on June); the residual moves it by up to ±``zone_offset_scale``.
    zone_offset_scale : float
        Largest residual correction of the zone offset [K] (0.3: 0.4 to 1.0 K around the 0.7 K
        prior, symmetric, so no exploration is clipped at the +1 K bound).
    preset : str
        Name of the preset the settings came from (:data:`PRESETS`), recorded with the run.
    """

    episodes: int = 20
    run: RunSpec = field(default_factory=RunSpec)
    net_arch: tuple[int, ...] = (64, 64)
    batch_size: int = 128
    learning_rate: float = 1e-4
    learning_starts: int = 0
    initial_gradient_steps: int = 100
    gradient_steps: int = 1
    gamma: float = 0.99
    tau: float = 0.005
    ent_coef: str | float = "auto"
    buffer_size: int = 50_000
    warm_start: bool = True
    behavior_cloning_steps: int = 0
    reward_scale: float = 1.0
    normalize_observations: bool = False
    torch_threads: int = 1
    observation: str = "paper"
    demonstrations: str = "a2006"
    n_steps: int = 1
    residual: bool = False
    residual_scale: tuple[float, ...] | None = None
    residual_prior: str = "reference"
    search_params: str | None = None
    demonstration_noise: tuple[float, ...] = ()
    actor_log_std_init: float = -1.5
    learning_reward: str = "eq2"
    comfort_weight: float | None = None
    actions: str = "paper"
    prior_zone_offset: float = 0.7
    zone_offset_scale: float = 0.3
    preset: str = "paper"

    @classmethod
    def from_preset(cls, name: str = "paper", **overrides: Any) -> TrainConfig:
        """The settings of preset ``name`` (:data:`PRESETS`), with ``overrides`` on top."""
        return preset(name).config(**overrides)

    def __post_init__(self) -> None:
        self.net_arch = tuple(int(n) for n in self.net_arch)
        self.actions = check_actions(self.actions)
        # the action set's defaults (docstring)
        if self.residual_scale is None:
            self.residual_scale = RESIDUAL_SCALE[self.actions]
        if self.comfort_weight is None:
            self.comfort_weight = COMFORT_WEIGHT[self.actions]
        self.residual_scale = tuple(float(v) for v in self.residual_scale)
        self.demonstration_noise = tuple(float(v) for v in self.demonstration_noise)
        if self.residual and (len(self.residual_scale) != 3 or not all(v >= 0 for v in self.residual_scale)):
            raise ConfigError(
                f"residual_scale must be 3 values >= 0 (SWT K, damper, valve; 0: the prior's), "
                f"got {self.residual_scale}"
            )
        if self.residual_prior not in ("reference", "search"):
            raise ConfigError(f"residual_prior must be 'reference' or 'search', got '{self.residual_prior}'")
        if self.residual and self.residual_prior == "search" and not self.search_params:
            raise ConfigError(
                "the 'search' residual prior needs search_params. Fix: run `vavlab search --out DIR` and "
                "pass DIR/search.json (--search-params)"
            )
        if self.search_params is not None:
            if not self.residual:
                raise ConfigError(
                    "search_params sets the prior of residual training. Fix: use the vavlab preset "
                    "(--preset vavlab) or leave out --search-params"
                )
            self.search_params = str(self.search_params)
        if not all(0 < v <= 1 for v in self.demonstration_noise):
            raise ConfigError(f"demonstration_noise values must be in (0, 1], got {self.demonstration_noise}")
        if isinstance(self.run, dict):  # read back from a checkpoint or summary
            self.run = RunSpec.from_dict(self.run)
        if self.episodes < 2:
            raise ConfigError(f"episodes must be >= 2 (training episodes + the final deployment), got {self.episodes}")
        for name in ("batch_size", "buffer_size", "torch_threads"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("initial_gradient_steps", "gradient_steps", "learning_starts", "behavior_cloning_steps"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not (self.learning_rate > 0 and 0 < self.gamma <= 1 and 0 < self.tau <= 1 and self.reward_scale > 0):
            raise ConfigError("learning_rate and reward_scale must be > 0, gamma and tau in (0, 1]")
        choices = {
            "observation": ("paper", "vavlab"),
            "demonstrations": ("a2006", "reference"),
            "learning_reward": LEARNING_REWARDS,
        }
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ConfigError(f"{name} must be one of {', '.join(allowed)}, got '{getattr(self, name)}'")
        if self.n_steps < 1:
            raise ConfigError(f"n_steps must be >= 1, got {self.n_steps}")
        if not self.comfort_weight >= 0:
            raise ConfigError(f"comfort_weight must be >= 0 kWh per K·h, got {self.comfort_weight}")
        from vavlab.control.hybrid import ZONE_OFFSET_RANGE

        lo, hi = ZONE_OFFSET_RANGE
        if not lo <= self.prior_zone_offset <= hi:
            raise ConfigError(f"prior_zone_offset must be within {lo:g} to {hi:g} K, got {self.prior_zone_offset}")
        if not self.zone_offset_scale > 0:
            raise ConfigError(f"zone_offset_scale must be > 0 K, got {self.zone_offset_scale}")
        if self.residual and self.actions == "paper" and not any(v > 0 for v in self.residual_scale):
            raise ConfigError(
                f"residual_scale {self.residual_scale} leaves the agent no action to learn. Fix: a value > 0 "
                "(SWT K, damper, valve), or actions='extended' (the zone offset)"
            )
        if self.preset not in PRESETS:
            raise ConfigError(f"unknown preset '{self.preset}'. Fix: choose one of {', '.join(PRESETS)}")

    @property
    def seed(self) -> int:
        """The run's seed (``run.seed``)."""
        return self.run.seed

    def as_dict(self) -> dict[str, Any]:
        """The settings as JSON-able values (``actions`` left out at its default, so checkpoints
        and study stages made before the field existed keep their identity)."""
        d = asdict(self)
        for name in ("net_arch", "residual_scale", "demonstration_noise"):
            d[name] = list(getattr(self, name))
        if d["actions"] == "paper":  # the offset settings only matter with the extended actions
            for name in ("actions", "prior_zone_offset", "zone_offset_scale"):
                d.pop(name)
        return d

    def residual_spec(self):
        """The :class:`vavlab.rl.residual.ResidualSpec` of a residual run (None otherwise)."""
        if not self.residual:
            return None
        from vavlab.rl.residual import PriorSettings, ResidualSpec

        if self.residual_prior == "search":
            assert self.search_params is not None
            settings = PriorSettings.from_search_file(self.search_params)
        else:
            settings = PriorSettings()
        scale = tuple(self.residual_scale)
        if self.actions == "extended" and len(scale) == 3:
            # zone offset: the prior's offset moved by up to ±zone_offset_scale (bounds 0 to +1 K)
            scale += (float(self.zone_offset_scale),)
            settings = settings.with_zone_offset(self.prior_zone_offset)
        return ResidualSpec(prior=self.residual_prior, scale=scale, settings=settings)


@dataclass(frozen=True)
class TrainPreset:
    """A named set of :class:`TrainConfig` settings (read-only).

    Attributes
    ----------
    name : str
    summary : str
        One line on what the preset is for.
    settings : Mapping
        TrainConfig field -> value; fields not named keep the paper's defaults.
    """

    name: str
    summary: str
    settings: Mapping[str, Any]

    def config(self, **overrides: Any) -> TrainConfig:
        """A TrainConfig with this preset's settings and ``overrides`` (None values ignored)."""
        given = {k: v for k, v in overrides.items() if v is not None}
        if "preset" in given:
            raise ConfigError("'preset' is set by the preset itself; pass the other settings as overrides")
        return TrainConfig(**{**self.settings, **given, "preset": self.name})


#: The training presets, by name.
PRESETS: Mapping[str, TrainPreset] = MappingProxyType(
    {
        "paper": TrainPreset(
            "paper",
            "Table 2 of the paper exactly: Table 3 observation, Eq. 2 unscaled, auto entropy, A2006 warm start",
            MappingProxyType({}),
        ),
        "vavlab": TrainPreset(
            "vavlab",
            "residual SAC around a physics prior with a KPI-aligned learning reward",
            MappingProxyType(
                {
                    "observation": "vavlab",
                    "normalize_observations": True,
                    "demonstrations": "reference",
                    "reward_scale": 0.1,
                    "ent_coef": 0.003,
                    "gamma": 0.95,
                    "n_steps": 3,
                    "residual": True,
                    "demonstration_noise": (0.3,),
                    "learning_rate": 3e-4,
                    "batch_size": 256,
                    "gradient_steps": 2,
                    "learning_reward": "kpi",
                    "episodes": 4,
                    # no offline gradient steps before the first online episode: against a critic
                    # that has seen nothing yet they moved the actor off its prior (protocol, seed 1:
                    # ep_000 used 1154 kWh on June against the prior's 958, tdis 0.18)
                    "initial_gradient_steps": 0,
                }
            ),
        ),
    }
)


def preset(name: str) -> TrainPreset:
    """The preset ``name`` (ConfigError naming the choices if unknown)."""
    key = str(name).strip().lower()
    if key not in PRESETS:
        raise ConfigError(f"unknown training preset '{name}'. Fix: choose one of {', '.join(PRESETS)}")
    return PRESETS[key]


@dataclass
class TrainResult:
    """Outcome of :func:`train`."""

    out_dir: Path
    model_path: Path
    episodes: pd.DataFrame
    deployment_kpis: dict[str, float]
    wall_time_s: float
    extra: dict[str, Any] = field(default_factory=dict)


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


def make_env(config: TrainConfig):
    """The physical-action environment for ``config``."""
    from vavlab.env.gym_env import AHUSupervisoryEnv

    return AHUSupervisoryEnv(config.run, observation=config.observation, actions=config.actions)


def record_demonstrations(base, config: TrainConfig) -> list[ExpertEpisode]:
    """The warm-start episodes of ``config`` on the environment ``base`` (the first one is
    reported as episode 0 of ``episodes.csv``).

    Residual runs: the prior itself (residual 0), then one episode per ``demonstration_noise``
    value with held random residuals; actions stored as residuals. Otherwise one episode of
    ``config.demonstrations`` with physical actions.
    """
    seed = episode_seed(config.seed, -1)
    spec = config.residual_spec()
    if spec is not None:
        from vavlab.rl.residual import ResidualAction, held_noise_policy, record_residual_episode

        env = ResidualAction(base, spec)
        n = int(env.action_space.shape[0])  # type: ignore[index]
        episodes = [record_residual_episode(env, lambda _o: np.zeros(n), seed=seed)]
        for k, sigma in enumerate(config.demonstration_noise):
            noise = held_noise_policy(sigma, seed=config.seed * 7919 + k, n=n)
            episodes.append(record_residual_episode(env, noise, seed=episode_seed(config.seed, 500 + k)))
        return episodes
    return [_record_one_demonstration(base, config, seed)]


def _record_one_demonstration(base, config: TrainConfig, seed: int) -> ExpertEpisode:
    if config.demonstrations == "reference":
        from vavlab.control.reference import ReferenceRule

        return record_teacher_episode(base, ReferenceRule(), seed=seed)
    return record_expert_episode(base, seed=seed)


#: Learning rewards (:attr:`TrainConfig.learning_reward`).
LEARNING_REWARDS = ("eq2", "kpi")

#: The residual scales of SWT [K], OA damper, valve by action set, when not given
#: (:class:`TrainConfig` ``residual_scale``; 0: the prior's action).
RESIDUAL_SCALE: Mapping[str, tuple[float, ...]] = MappingProxyType(
    {"paper": (3.0, 0.5, 0.5), "extended": (0.0, 0.0, 0.0)}
)

#: The ``"kpi"`` learning reward's comfort weight [kWh per K·h] by action set, when not given
#: (:class:`TrainConfig` ``comfort_weight``).
COMFORT_WEIGHT: Mapping[str, float] = MappingProxyType({"paper": 10.0, "extended": 100.0})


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


def _learning_env(base, config: TrainConfig) -> tuple[gym.Env, EpisodeLog]:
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


def _make_model(env: gym.Env, config: TrainConfig):
    from stable_baselines3 import SAC

    policy_kwargs: dict[str, Any] = {"net_arch": list(config.net_arch)}
    if config.normalize_observations:
        from vavlab.rl.features import physical_scaling_kwargs

        box = env.observation_space
        assert isinstance(box, gym.spaces.Box)
        policy_kwargs.update(physical_scaling_kwargs(box, config.observation))
    buffer_kwargs: dict[str, Any] = {}
    if config.n_steps > 1:
        from stable_baselines3.common.buffers import NStepReplayBuffer

        buffer_kwargs = {
            "replay_buffer_class": NStepReplayBuffer,
            "replay_buffer_kwargs": {"n_steps": config.n_steps, "gamma": config.gamma},
        }
    model = SAC(
        "MlpPolicy",
        env,
        learning_rate=config.learning_rate,
        buffer_size=config.buffer_size,
        learning_starts=config.learning_starts,
        batch_size=config.batch_size,
        tau=config.tau,
        gamma=config.gamma,
        train_freq=(1, "step"),
        gradient_steps=config.gradient_steps,
        ent_coef=config.ent_coef,
        policy_kwargs=policy_kwargs,
        seed=config.seed,
        **buffer_kwargs,
        device="cpu",
        verbose=0,
    )
    if config.residual:
        from vavlab.rl.residual import zero_residual_init

        zero_residual_init(model, log_std=config.actor_log_std_init)
    return model


def _row(episode: int, kind: str, sums: dict[str, float], sim_s: float, learn_s: float) -> dict[str, Any]:
    return {
        "episode": episode,
        "kind": kind,
        "steps": int(sums["steps"]),
        "energy_fan_kWh": sums["energy_fan_kWh"],
        "energy_chiller_kWh": sums["energy_chiller_kWh"],
        "energy_total_kWh": sums["energy_fan_kWh"] + sums["energy_chiller_kWh"],
        "zat_violation": sums["zat_violation"],
        "sat_violation": sums["sat_violation"],
        "reward": sums["reward"],
        "comfort_Kh": sums.get("comfort_Kh", float("nan")),
        "simulation_s": sim_s,
        "learning_s": learn_s,
        "wall_s": sim_s + learn_s,
    }


def _check_or_clear(out: Path, ck_root: Path, config: TrainConfig, resume: bool) -> tuple[Path, dict] | None:
    """The checkpoint to resume from (refused when made with other settings), or None; clears with ``resume=False``."""
    found = latest_checkpoint(ck_root) if resume else None
    if found is not None and found[1]["config"] != config.as_dict():
        diff = {k: (v, config.as_dict().get(k)) for k, v in found[1]["config"].items() if config.as_dict().get(k) != v}
        raise ConfigError(
            f"the checkpoint in {ck_root} was made with other settings (checkpoint vs now: {diff}). "
            "Fix: use the same settings, or resume=False (--no-resume) to start afresh"
        )
    if not resume:
        shutil.rmtree(ck_root, ignore_errors=True)
        for name in ("episodes.csv", "summary.json", "model.zip"):
            (out / name).unlink(missing_ok=True)
        shutil.rmtree(out / "tb", ignore_errors=True)
    return found


def _fresh_model(base, env: gym.Env, config: TrainConfig, out: Path):
    """A new SAC model with the A2006 warm start; returns (model, episode rows, steps per episode)."""
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed

    set_random_seed(config.seed)
    t0 = time.perf_counter()
    demos = record_demonstrations(base, config)
    expert = demos[0]
    expert_s = time.perf_counter() - t0
    kind = "expert_prior" if config.residual else f"expert_{config.demonstrations}"
    rows = [_row(0, kind, {"steps": len(expert), **expert.totals()}, expert_s, 0.0)]
    model = _make_model(env, config)
    model.set_logger(configure(str(out / "tb"), ["tensorboard"]))
    # the space the stored actions are in: residuals are already in [-1, 1]
    demo_space = env.action_space if config.residual else base.action_space
    t0 = time.perf_counter()
    if config.warm_start:
        for demo in demos:
            prefill_replay_buffer(
                model.replay_buffer, learning_episode(demo, config), demo_space, reward_scale=config.reward_scale
            )
        behavior_cloning(
            model,
            expert,
            demo_space,
            steps=config.behavior_cloning_steps,
            batch_size=config.batch_size,
            seed=config.seed,
        )
        if config.initial_gradient_steps:
            model.train(gradient_steps=config.initial_gradient_steps, batch_size=config.batch_size)
    rows[0]["learning_s"] = time.perf_counter() - t0
    rows[0]["wall_s"] = rows[0]["simulation_s"] + rows[0]["learning_s"]
    return model, rows, len(expert)


def _resumed_model(found: tuple[Path, dict], env: gym.Env, log: EpisodeLog, out: Path):
    """The SAC model, replay buffer, RNG states and rows of a checkpoint; returns (model, rows, steps, done)."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.logger import configure

    folder, state = found
    model = SAC.load(folder / "model.zip", env=env, device="cpu")
    model.load_replay_buffer(folder / "replay_buffer.pkl")
    model.set_logger(configure(str(out / "tb"), ["tensorboard"]))
    set_rng_state(state["rng"])  # after load: SAC.load re-seeds from the saved seed
    log.resets = int(state["env_resets"])
    return model, state["rows"], int(state["steps_per_episode"]), int(state["episodes_done"])


def _train_episode(model, log: EpisodeLog, k: int, n_steps: int) -> dict[str, Any]:
    """Learn over one episode (``n_steps`` environment steps); its row of ``episodes.csv``."""
    sim0, t0 = log.simulation_s, time.perf_counter()
    n_done = len(log.completed)
    model.learn(total_timesteps=n_steps, reset_num_timesteps=False, log_interval=1, progress_bar=False)
    wall = time.perf_counter() - t0
    if len(log.completed) != n_done + 1 or log.completed[-1]["steps"] != n_steps:
        raise RuntimeError(f"episode {k} did not end after {n_steps} steps as the warm-start episode did")
    sim = log.simulation_s - sim0
    row = _row(k, "train", log.completed[-1], sim, wall - sim)
    for key in ("energy_total_kWh", "zat_violation", "sat_violation", "reward"):
        model.logger.record(f"episode/{key}", row[key])
    model.logger.dump(step=model.num_timesteps)
    return row


def model_record(base, config: TrainConfig) -> dict[str, Any]:
    """The building record of the models of this run (final and checkpoints): zones, observation
    layout, and the residual map of a residual run."""
    from vavlab.env.building_record import building_record

    spec = config.residual_spec()
    return building_record(
        base.design,
        building=config.run.building,
        observation=config.observation,
        residual=spec.as_dict() if spec is not None else None,
    )


#: The final model while training has not completed (renamed to ``model.zip`` last).
PARTIAL_MODEL = "model.partial.zip"


def _deploy(model, out: Path, config: TrainConfig, base):
    """Save the model (as :data:`PARTIAL_MODEL`) and deploy it once through simulate.

    Returns (path the model will have, result, Eq. 2 sums, wall [s]). The zip carries the
    building record (:mod:`vavlab.env.building_record`). The sums are those the environment
    would report for the same deterministic episode
    (:func:`vavlab.env.reward.operating_reward_terms` of the run's time series).
    """
    from vavlab.env.building_record import write_model_record
    from vavlab.env.reward import operating_reward_terms
    from vavlab.env.run import simulate
    from vavlab.rl.policy import drl_controller

    model_path = out / "model.zip"
    partial = out / PARTIAL_MODEL
    model.save(out / ".model.zip.tmp.zip")
    write_model_record(out / ".model.zip.tmp.zip", model_record(base, config))
    os.replace(out / ".model.zip.tmp.zip", partial)
    t0 = time.perf_counter()
    drl = drl_controller(partial)
    result = simulate(drl, out / "deployment", spec=config.run, controller_inputs={"model": model_path})
    sums = {"steps": len(drl.decisions), **operating_reward_terms(result.timeseries, setpoint=base.cooling_setpoint)}
    return model_path, result, sums, time.perf_counter() - t0


def train(
    config: TrainConfig | None = None,
    out_dir: str | Path = "results/train",
    *,
    resume: bool = True,
    progress: bool = True,
) -> TrainResult:
    """Train the SAC agent, deploy it, and write the outputs listed in the module docstring.

    Parameters
    ----------
    config : TrainConfig, optional
        Settings (default: the paper's).
    out_dir : path
        Output folder.
    resume : bool
        Continue from the last complete checkpoint in ``out_dir`` if there is one (its
        settings must equal ``config``); False starts afresh, deleting earlier checkpoints.
    progress : bool
        tqdm progress bar over episodes.
    """
    config = config or TrainConfig()
    t_start = time.perf_counter()
    keep = ("checkpoints", "tb", "episodes.csv") if resume else ()
    with run_folder(out_dir, command="train", keep=keep) as out:
        return _train_into(out, config, resume=resume, progress=progress, t_start=t_start)


def _state(k: int, n_steps: int, log: EpisodeLog, model, config: TrainConfig, rows: list) -> dict[str, Any]:
    """The ``state.json`` of the checkpoint after ``k`` training episodes."""
    return {
        "episodes_done": k,
        "steps_per_episode": n_steps,
        "env_resets": log.resets,
        "num_timesteps": int(model.num_timesteps),
        "config": config.as_dict(),
        "rng": rng_state(),
        "rows": list(rows),
    }


def _train_into(out: Path, config: TrainConfig, *, resume: bool, progress: bool, t_start: float) -> TrainResult:
    import torch
    from tqdm.auto import tqdm

    ck_root = out / "checkpoints"
    torch.set_num_threads(config.torch_threads)
    found = _check_or_clear(out, ck_root, config, resume)

    base = make_env(config)
    env, log = _learning_env(base, config)
    try:
        record = model_record(base, config)
        if found is None:
            model, rows, n_steps = _fresh_model(base, env, config, out)
            done = 0
            # ep_000: the policy after the warm start, before any online episode (a residual
            # policy: about its prior); a candidate of checkpoint selection like the others
            write_checkpoint(ck_root, model, _state(0, n_steps, log, model, config, rows), record=record)
        else:
            model, rows, n_steps, done = _resumed_model(found, env, log, out)

        n_train = config.episodes - 1
        bar = tqdm(total=config.episodes, initial=done, desc="train SAC", unit="episode", disable=not progress)
        try:
            for k in range(done + 1, n_train + 1):
                row = _train_episode(model, log, k, n_steps)
                rows.append(row)
                write_checkpoint(ck_root, model, _state(k, n_steps, log, model, config, rows), record=record)
                write_csv_atomic(out / "episodes.csv", pd.DataFrame(rows, columns=list(EPISODE_COLUMNS)), index=False)
                bar.update(1)
                bar.set_postfix(reward=f"{row['reward']:.0f}", kWh=f"{row['energy_total_kWh']:.0f}")

            # Final episode: deterministic deployment, no learning, run once.
            model_path, sim_result, sums, deploy_s = _deploy(model, out, config, base)
            rows = [r for r in rows if r["kind"] != "deployment"]
            rows.append(_row(config.episodes, "deployment", sums, deploy_s, 0.0))
            episodes = pd.DataFrame(rows, columns=list(EPISODE_COLUMNS))
            write_csv_atomic(out / "episodes.csv", episodes, index=False)
            bar.update(1)
        finally:
            bar.close()
    finally:
        env.close()

    wall = time.perf_counter() - t_start
    summary = {
        "config": config.as_dict(),
        "wall_time_s_this_call": wall,
        "simulation_s": float(episodes["simulation_s"].sum()),
        "learning_s": float(episodes["learning_s"].sum()),
        "deployment_kpis": sim_result.kpis,
        "deployment_components": sums,
        "resumed_from_episode": done,
    }
    write_json_atomic(out / "summary.json", summary)
    os.replace(out / PARTIAL_MODEL, model_path)  # last: a model.zip is a finished training's
    return TrainResult(
        out_dir=out,
        model_path=model_path,
        episodes=episodes,
        deployment_kpis=sim_result.kpis,
        wall_time_s=wall,
        extra=summary,
    )
