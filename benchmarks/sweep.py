"""Wall time of N sweep trials at --jobs 1 and --jobs 2 (process pool), and the ratio.

Usage: python benchmarks/sweep.py [--climates 2] [--days 2] [--engine local]

The trials are the baselines (a2006, g36) over ``--days`` July days from 07-03 in
``--climates`` climates (EnergyPlus's shipped TMY3 files): 2 x climates trials.
Each --jobs setting runs the same trials into a fresh folder; the summaries must be equal
(the benchmark checks it). Prints the wall times, the speed-up (jobs 1 / jobs 2) and the
CPU count. On a shared machine the numbers are noisy: run it when the machine is idle.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

from vavlab.energyplus.install import weather_dir
from vavlab.sweep import parse_spec, run_sweep
from vavlab.sweep.engines import available_cpus


def spec(climates: int, days: int) -> dict:
    weathers = sorted(p.name for p in weather_dir().glob("*.epw"))
    if not 1 <= climates <= len(weathers):
        raise SystemExit(f"--climates must be 1..{len(weathers)} (the weather files shipped with EnergyPlus)")
    return {
        "name": "benchmark",
        "axes": {"controller": ["a2006", "g36"], "weather": weathers[:climates]},
        "fixed": {"period": f"07-03..07-{2 + days:02d}"},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--climates", type=int, default=2)
    parser.add_argument("--days", type=int, default=2)
    parser.add_argument("--engine", default="local", choices=("local", "ray"))
    args = parser.parse_args()
    sweep = parse_spec(spec(args.climates, args.days))
    trials = sweep.trials()
    work = Path(tempfile.mkdtemp(prefix="vavlab-bench-sweep-"))
    walls, stats = {}, {}
    for jobs in (1, 2):
        t0 = time.perf_counter()
        res = run_sweep(sweep, work / f"jobs{jobs}", jobs=jobs, engine=args.engine, progress=False)
        walls[jobs] = time.perf_counter() - t0
        if res.failed:
            raise SystemExit(f"failed trials at --jobs {jobs}: {res.failed}")
        stats[jobs] = res.stats
    pd.testing.assert_frame_equal(stats[1], stats[2])  # same results whatever the parallelism
    print(f"{len(trials)} trials of {args.days} day(s), engine {args.engine}, {available_cpus()} CPUs")
    for jobs, wall in walls.items():
        print(f"--jobs {jobs}: {wall:7.1f} s wall  ({wall / len(trials):5.1f} s per trial)")
    print(f"speed-up jobs 1 / jobs 2: {walls[1] / walls[2]:.2f}x; summaries identical")


if __name__ == "__main__":
    main()
