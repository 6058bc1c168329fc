"""Wall time of the full SAC training (paper settings) and its split into simulation and learning.

Usage: python benchmarks/train.py [--preset paper|vavlab] [--episodes N] [--start 07-01] [--end 07-31] [--out DIR]

Runs :func:`vavlab.rl.train.train` afresh (no resume) and prints, per episode and in total,
the simulation time (environment resets and steps: EnergyPlus + plant + A2006), the learning
time (SAC gradient steps, action sampling, replay buffer, SB3 overhead, checkpoints) and the
deployment (environment episode + ``simulate`` with the DRL controller).
``--episodes`` defaults to the preset's own count (paper 20, vavlab 4).
Target: a July training (one seed) within 15 min on the 2-core CI machine.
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
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="vavlab-bench-train-")
    config = TrainConfig.from_preset(
        args.preset, episodes=args.episodes, run=RunSpec(start=args.start, end=args.end, seed=args.seed)
    )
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
    print(f"outputs in {out}")


if __name__ == "__main__":
    main()
