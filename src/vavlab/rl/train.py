"""Training of the SAC supervisory agent (paper §3.1.1), with checkpoints and resume.

:func:`train` runs the settings of a :class:`~vavlab.rl.config.TrainConfig` (default: the
``vavlab`` preset, :mod:`vavlab.rl.presets`). The paper's recipe (``TrainConfig()``):
stable-baselines3 SAC (MLP 2 x 64, batch 128, learning rate 1e-4, ``learning_starts = 0``)
on the environment with its actions rescaled to [-1, 1]; the replay buffer pre-filled with
one A2006 episode (:mod:`vavlab.rl.imitation`); 100 gradient steps once before the first
environment step, then 1 per step; ``episodes`` episodes of the period, the last one a
deterministic deployment of the learned policy with no learning.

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

Parallel training (``n_envs`` > 1, :attr:`vavlab.rl.config.TrainConfig.n_envs`): the
episodes are simulated by ``n_envs`` subprocess workers (:func:`vector_env`) in rounds of one
episode each, rows of ``episodes.csv`` numbered worker by worker; the warm start and the
deployment run on an environment of this process. Such a run is not resumable.

Settings: :class:`vavlab.rl.config.TrainConfig`; presets: :mod:`vavlab.rl.presets`;
the environment wrappers of the learner: :mod:`vavlab.rl.wrappers`.
"""

from __future__ import annotations

import functools
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd

from vavlab.errors import ConfigError
from vavlab.io.results import write_csv_atomic, write_json_atomic
from vavlab.io.runfolder import run_folder
from vavlab.rl.checkpoints import latest_checkpoint, rng_state, set_rng_state, write_checkpoint
from vavlab.rl.config import TrainConfig
from vavlab.rl.imitation import (
    ExpertEpisode,
    behavior_cloning,
    prefill_replay_buffer,
    record_expert_episode,
    record_teacher_episode,
)
from vavlab.rl.wrappers import EpisodeLog, episode_seed, learning_env, learning_episode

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
class TrainResult:
    """Outcome of :func:`train`."""

    out_dir: Path
    model_path: Path
    episodes: pd.DataFrame
    deployment_kpis: dict[str, float]
    wall_time_s: float
    extra: dict[str, Any] = field(default_factory=dict)


def make_env(config: TrainConfig, work_dir: str | Path | None = None):
    """The physical-action environment for ``config``: over the train cells of ``config.cells``
    (:class:`vavlab.env.multicell.MultiCellEnv`, its models in ``work_dir``; None: a temporary
    folder), else over ``config.run``."""
    if config.cells is not None:
        from vavlab.env.cells import CellSet
        from vavlab.env.multicell import MultiCellEnv

        return MultiCellEnv(
            CellSet.load(config.cells).train,
            base=config.run,
            work_dir=work_dir,
            episode_days=config.cell_days,
            observation=config.observation,
            actions=config.actions,
        )
    from vavlab.env.gym_env import AHUSupervisoryEnv

    return AHUSupervisoryEnv(config.run, observation=config.observation, actions=config.actions)


def _worker_env(config: TrainConfig, worker: int) -> gym.Env:
    """Worker ``worker``'s learning environment of a vectorised run (built in its subprocess,
    with its own temporary work folder)."""
    env, _log = learning_env(make_env(config), config, worker=worker)
    return env


def vector_env(config: TrainConfig):
    """The ``config.n_envs`` learning environments of a vectorised run, each in a subprocess
    (``SubprocVecEnv``, start method "spawn")."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    factories: list[Callable[[], gym.Env]] = [functools.partial(_worker_env, config, j) for j in range(config.n_envs)]
    return SubprocVecEnv(factories, start_method="spawn")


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


def _make_model(env, config: TrainConfig):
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
        # per vector step: the same gradient steps per transition with n environments as with one
        gradient_steps=config.gradient_steps * config.n_envs,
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


def _fresh_model(base, env, config: TrainConfig, out: Path):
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
    demo_space = model.action_space if config.residual else base.action_space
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


def _learn_until(model, done: Callable[[], bool]) -> None:
    """Learn one (vector) step at a time until ``done()``: episodes of unknown lengths (cells)."""
    while not done():
        model.learn(total_timesteps=1, reset_num_timesteps=False, log_interval=1, progress_bar=False)


def _train_episode(model, log: EpisodeLog, k: int, n_steps: int | None) -> dict[str, Any]:
    """Learn over one episode (``n_steps`` environment steps; None: until it ends, the episodes
    over cells differ in length); its row of ``episodes.csv``."""
    sim0, t0 = log.simulation_s, time.perf_counter()
    n_done = len(log.completed)
    if n_steps is None:
        _learn_until(model, lambda: len(log.completed) > n_done)
    else:
        model.learn(total_timesteps=n_steps, reset_num_timesteps=False, log_interval=1, progress_bar=False)
    wall = time.perf_counter() - t0
    if len(log.completed) != n_done + 1 or (n_steps is not None and log.completed[-1]["steps"] != n_steps):
        raise RuntimeError(f"episode {k} did not end after {n_steps} steps as the warm-start episode did")
    sim = log.simulation_s - sim0
    row = _row(k, "train", log.completed[-1], sim, wall - sim)
    for key in ("energy_total_kWh", "zat_violation", "sat_violation", "reward"):
        model.logger.record(f"episode/{key}", row[key])
    model.logger.dump(step=model.num_timesteps)
    return row


def _train_round(model, venv, k0: int, n_steps: int | None) -> list[dict[str, Any]]:
    """Learn over one round of a vectorised run: one episode of ``n_steps`` steps in each of
    its environments, numbered ``k0 + 1`` on. Each row's ``simulation_s`` is its worker's; its
    ``learning_s`` is the round's wall time less the longest worker simulation, over the
    number of environments (the workers simulate at the same time). ``n_steps`` None (cells,
    episodes of different lengths): the round lasts until every environment has ended an
    episode; an environment that ended more gives a row for each, numbered after the others."""
    n = int(venv.num_envs)
    sim0 = list(venv.get_attr("simulation_s"))
    done0 = [len(c) for c in venv.get_attr("completed")]
    t0 = time.perf_counter()
    if n_steps is None:
        _learn_until(model, lambda: all(len(c) > d for c, d in zip(venv.get_attr("completed"), done0, strict=True)))
    else:
        model.learn(total_timesteps=n_steps * n, reset_num_timesteps=False, log_interval=1, progress_bar=False)
    wall = time.perf_counter() - t0
    sims = [s1 - s0 for s0, s1 in zip(sim0, venv.get_attr("simulation_s"), strict=True)]
    learn = (wall - max(sims)) / n
    rows = []
    extra = []
    for j, completed in enumerate(venv.get_attr("completed")):
        if n_steps is None:
            rows.append(_row(k0 + j + 1, "train", completed[done0[j]], sims[j], learn))
            extra += [(completed[i], sims[j]) for i in range(done0[j] + 1, len(completed))]
            continue
        if len(completed) != done0[j] + 1 or completed[-1]["steps"] != n_steps:
            raise RuntimeError(
                f"episode {k0 + j + 1} (environment {j}) did not end after {n_steps} steps as the warm-start "
                "episode did"
            )
        rows.append(_row(k0 + j + 1, "train", completed[-1], sims[j], learn))
    rows += [_row(k0 + n + i + 1, "train", c, sim, learn) for i, (c, sim) in enumerate(extra)]
    for key in ("energy_total_kWh", "zat_violation", "sat_violation", "reward"):
        model.logger.record(f"episode/{key}", float(np.mean([r[key] for r in rows])))
    model.logger.dump(step=model.num_timesteps)
    return rows


def model_record(base, config: TrainConfig) -> dict[str, Any]:
    """The building record of the models of this run (final and checkpoints): zones, observation
    layout, and the residual map of a residual run."""
    from vavlab.env.building_record import building_record

    spec = config.residual_spec()
    return building_record(
        base.design,
        building=config.run.building if config.cells is None else f"the train cells of {config.cells}",
        observation=config.observation,
        residual=spec.as_dict() if spec is not None else None,
        actions=config.actions,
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
    # over cells: deployed on the first train cell
    spec = config.run if config.cells is None else base.cell_spec(0)
    result = simulate(drl, out / "deployment", spec=spec, controller_inputs={"model": model_path})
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
        Settings (default: the ``vavlab`` preset, ``TrainConfig.from_preset("vavlab")``, as
        ``vavlab train``; ``TrainConfig()`` is the paper's).
    out_dir : path
        Output folder.
    resume : bool
        Continue from the last complete checkpoint in ``out_dir`` if there is one (its
        settings must equal ``config``); False starts afresh, deleting earlier checkpoints.
    progress : bool
        tqdm progress bar over episodes.
    """
    config = config or TrainConfig.from_preset("vavlab")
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

    if config.n_envs > 1:
        if found is not None:
            raise ConfigError(
                f"a run with n_envs={config.n_envs} cannot be resumed (found the checkpoint {found[0]}). "
                "Fix: resume=False (--no-resume) to start afresh"
            )
        return _train_vectorised(out, config, ck_root, progress=progress, t_start=t_start)
    base = make_env(config, work_dir=out / "cells")
    env, log = learning_env(base, config)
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
        fixed = None if config.cells is not None else n_steps  # cells: episodes of different lengths
        bar = tqdm(total=config.episodes, initial=done, desc="train SAC", unit="episode", disable=not progress)
        try:
            for k in range(done + 1, n_train + 1):
                row = _train_episode(model, log, k, fixed)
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

    return _finish(out, config, model_path, episodes, sim_result, sums, done, t_start)


def _train_vectorised(out: Path, config: TrainConfig, ck_root: Path, *, progress: bool, t_start: float) -> TrainResult:
    """:func:`train` on ``config.n_envs`` environments in subprocesses (afresh; the warm start and
    the deployment on an environment of this process)."""
    from tqdm.auto import tqdm

    n = config.n_envs
    base = make_env(config, work_dir=out / "cells")
    venv = vector_env(config)
    try:
        record = model_record(base, config)
        model, rows, n_steps = _fresh_model(base, venv, config, out)
        state = {
            "episodes_done": 0,
            "steps_per_episode": n_steps,
            "env_resets": list(venv.get_attr("resets")),
            "num_timesteps": int(model.num_timesteps),
            "config": config.as_dict(),
            "rng": rng_state(),
            "rows": list(rows),
        }
        write_checkpoint(ck_root, model, state, record=record)
        bar = tqdm(total=config.episodes, desc=f"train SAC x{n}", unit="episode", disable=not progress)
        try:
            k0 = 0
            fixed = None if config.cells is not None else n_steps  # cells: episodes of different lengths
            while k0 < config.episodes - 1:
                new = _train_round(model, venv, k0, fixed)
                rows.extend(new)
                k0 += len(new)
                state = {
                    **state,
                    "episodes_done": k0,
                    "env_resets": list(venv.get_attr("resets")),
                    "num_timesteps": int(model.num_timesteps),
                    "rng": rng_state(),
                    "rows": list(rows),
                }
                write_checkpoint(ck_root, model, state, record=record)
                write_csv_atomic(out / "episodes.csv", pd.DataFrame(rows, columns=list(EPISODE_COLUMNS)), index=False)
                bar.update(len(new))
            model_path, sim_result, sums, deploy_s = _deploy(model, out, config, base)
            # numbered after every row (over cells a round may end more episodes than workers)
            rows.append(_row(max(config.episodes, len(rows)), "deployment", sums, deploy_s, 0.0))
            episodes = pd.DataFrame(rows, columns=list(EPISODE_COLUMNS))
            write_csv_atomic(out / "episodes.csv", episodes, index=False)
            bar.update(1)
        finally:
            bar.close()
    finally:
        venv.close()
        base.close()
    return _finish(out, config, model_path, episodes, sim_result, sums, 0, t_start)


def _finish(out: Path, config: TrainConfig, model_path: Path, episodes, sim_result, sums, done: int, t_start: float):
    """Write ``summary.json``, rename the final model, and return the :class:`TrainResult`."""
    wall = time.perf_counter() - t_start
    summary = {
        "config": config.as_dict(),
        "objective": config.objective,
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
