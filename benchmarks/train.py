"""Wall time of the full SAC training (paper settings) and its split into simulation and learning.

Usage: python benchmarks/train.py [--preset paper|vavlab] [--episodes N] [--start 07-01] [--end 07-31] [--out DIR]
                                  [--n-envs 1 2]

Runs :func:`vavlab.rl.train.train` afresh (no resume) and prints, per episode and in total,
the simulation time (environment resets and steps: EnergyPlus + plant + A2006), the learning
time (SAC gradient steps, action sampling, replay buffer, SB3 overhead, checkpoints) and the
deployment (environment episode + ``simulate`` with the DRL controller).
``--episodes`` defaults to the preset's own count (paper 20, vavlab 4).
Target: a July training (one seed) within 15 min on the 2-core CI machine.

``--n-envs 1 2`` runs the same training once per value (``TrainConfig.n_envs``: environments
in parallel subprocesses; ``episodes`` − 1 must be a multiple of each) and prints the training
throughput of each, environment steps per second of the training rounds (warm start and
deployment left out), and its ratio to the first value's.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from vavlab.rl.config import TrainConfig
from vavlab.rl.train import train
from vavlab.spec import RunSpec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper", help="training preset (paper, vavlab)")
    parser.add_argument("--episodes", type=int, default=None, help="default: the preset's")
    parser.add_argument("--start", default=RunSpec.start)
    parser.add_argument("--end", default=RunSpec.end)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="output folder (default: a temporary one)")
    parser.add_argument(
        "--n-envs", type=int, nargs="+", default=[1], help="parallel environments, one training per value"
    )
    args = parser.parse_args()
    rates = []
    for n in args.n_envs:
        rates.append(run_one(args, n))
    if len(rates) > 1:
        print("\ntraining throughput [environment steps/s]:")
        for n, rate in zip(args.n_envs, rates, strict=True):
            print(f"  n_envs={n}: {rate:.2f} steps/s, {rate / rates[0]:.2f} x n_envs={args.n_envs[0]}")


def training_throughput(episodes, n_envs: int) -> float:
    """Environment steps per second of the training rounds of ``episodes`` (``episodes.csv``):
    a round of n parallel episodes took the longest worker's simulation plus n times the
    ``learning_s`` of its rows (:func:`vavlab.rl.train.train` splits it so)."""
    train_rows = episodes[episodes["kind"] == "train"].reset_index(drop=True)
    rounds = train_rows.groupby(train_rows.index // n_envs)
    wall = float((rounds["simulation_s"].max() + n_envs * rounds["learning_s"].mean()).sum())
    return float(train_rows["steps"].sum()) / wall


def run_one(args: argparse.Namespace, n_envs: int) -> float:
    """One training with ``n_envs`` environments; prints its times, returns its training throughput."""
    out = args.out or tempfile.mkdtemp(prefix="vavlab-bench-train-")
    if args.out and len(args.n_envs) > 1:
        out = f"{args.out}/n_envs_{n_envs}"
    config = TrainConfig.from_preset(
        args.preset,
        episodes=args.episodes,
        run=RunSpec(start=args.start, end=args.end, seed=args.seed),
        n_envs=n_envs,
    )
    print(f"\n== n_envs={n_envs}")
    t0 = time.perf_counter()
    result = train(config, out, resume=False, progress=False)
    wall = time.perf_counter() - t0
    ep = result.episodes
    print(
        ep[["episode", "kind", "steps", "simulation_s", "learning_s", "wall_s"]].to_string(
            index=False, float_format=lambda v: f"{v:.1f}"
        )
    )
    sim, learn = float(ep["simulation_s"].sum()), float(ep["learning_s"].sum())
    train_rows = ep[ep["kind"] == "train"]
    print(
        f"\ntotal wall time {wall:.1f} s ({wall / 60:.1f} min) for {config.episodes} episodes "
        f"({config.preset} preset) {args.start}..{args.end}"
    )
    print(
        f"  simulation {sim:.1f} s ({100 * sim / wall:.0f} %), learning {learn:.1f} s ({100 * learn / wall:.0f} %), "
        f"other (setup, model saving outside episodes) {wall - sim - learn:.1f} s"
    )
    print(
        f"  per training episode: simulation {train_rows['simulation_s'].mean():.1f} s, "
        f"learning {train_rows['learning_s'].mean():.1f} s, {int(train_rows['steps'].mean())} steps"
    )
    print(f"  deployment (env episode + simulate): {ep.iloc[-1]['simulation_s']:.1f} s")
    rate = training_throughput(ep, n_envs)
    print(f"  training throughput: {rate:.2f} environment steps/s (n_envs={n_envs})")
    print(f"outputs in {out}")
    return rate


if __name__ == "__main__":
    main()
