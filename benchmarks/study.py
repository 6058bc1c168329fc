"""Timing of the whole study: wall time per stage, simulation speed per controller, overheads, memory.

Reads a study folder written by ``vavlab reproduce --out DIR`` (its ``stages.json`` and the
controllers' ``metadata.json`` / ``timeseries.parquet``), or runs one first (``--run``,
``--quick`` for the short demo), and prints:

- wall time of every stage (and whether it was skipped because its marker matched);
- simulated time / wall time of each controller's simulation (how many times faster than
  real time), from the simulation's own wall time in ``metadata.json``;
- the co-simulation overhead: a plain EnergyPlus API run of the July model vs the same run
  with a no-op Python callback every zone step vs a full closed-loop A2006 simulation
  (``--cosim``; uses ``benchmarks/cosim_overhead.py``'s model);
- peak resident memory of this process and of its children (``resource.getrusage``).

Usage::

    python benchmarks/study.py --study results/study           # read a finished run
    python benchmarks/study.py --study results/quick --run --quick  # run the quick study, then read it
    python benchmarks/study.py --study results/study --cosim    # also time the co-simulation overhead
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent
FOLDERS = {"A2006": "a2006", "G36": "g36", "DRL": "drl", "RE": "rules", "RE (refined)": "refined"}


def peak_rss_mib() -> tuple[float, float]:
    """Peak resident set size of this process and of its waited-for children [MiB] (Linux: KiB units)."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return own, kids


def stage_table(study: Path) -> pd.DataFrame:
    """Stage, wall time [s], skipped, from ``stages.json``."""
    path = study / "stages.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing. Fix: run `vavlab reproduce --out {study}` (or pass --run)")
    data = json.loads(path.read_text())
    rows = [{"stage": n, "wall_s": s["wall_time_s"], "skipped": s["skipped"]} for n, s in data["stages"].items()]
    return pd.DataFrame(rows)


def speed_table(study: Path) -> pd.DataFrame:
    """Simulated hours, simulation wall time [s] and speed (simulated / wall) per controller."""
    rows = []
    for label, folder in FOLDERS.items():
        meta_p, ts_p = study / folder / "metadata.json", study / folder / "timeseries.parquet"
        if not (meta_p.is_file() and ts_p.is_file()):
            continue
        wall = json.loads(meta_p.read_text()).get("wall_time_s")
        sim_s = float(pd.read_parquet(ts_p, columns=["dt_s"])["dt_s"].sum())
        rows.append(
            {
                "controller": label,
                "simulated_h": sim_s / 3600.0,
                "wall_s": wall,
                "speed_x_realtime": sim_s / wall if wall else float("nan"),
            }
        )
    return pd.DataFrame(rows)


def cosim_overhead(repeat: int = 3) -> pd.DataFrame:
    """Median wall time [s] of a plain EnergyPlus July run, with a no-op callback, and closed-loop A2006."""
    spec = importlib.util.spec_from_file_location("cosim_overhead", HERE / "cosim_overhead.py")
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    from vavlab.controllers import make_controller
    from vavlab.energyplus import CoSimulation, run_energyplus
    from vavlab.energyplus.install import default_weather_path
    from vavlab.env.run import simulate

    epw = default_weather_path()
    times: dict[str, list[float]] = {
        "plain EnergyPlus": [],
        "no-op callback (CoSimulation.run)": [],
        "closed-loop A2006 (simulate)": [],
    }
    with tempfile.TemporaryDirectory(prefix="vavlab-study-bench-") as tmp:
        d = Path(tmp)
        idf, _ = mod.july_model(d)
        cosim = CoSimulation(idf, epw, d / "cosim")
        for _ in range(repeat):
            t0 = time.perf_counter()
            run_energyplus(idf, epw, d / "plain")
            times["plain EnergyPlus"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            cosim.run(lambda _s: None)
            times["no-op callback (CoSimulation.run)"].append(time.perf_counter() - t0)
        res = simulate(make_controller("a2006"), d / "a2006", plots=False)
        times["closed-loop A2006 (simulate)"].append(res.wall_time_s)
    plain = statistics.median(times["plain EnergyPlus"])
    return pd.DataFrame(
        [
            {"case": k, "median_wall_s": statistics.median(v), "x_plain": statistics.median(v) / plain}
            for k, v in times.items()
        ]
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", type=Path, required=True, help="study folder (vavlab reproduce --out)")
    ap.add_argument("--run", action="store_true", help="run (or resume) the study first")
    ap.add_argument("--quick", action="store_true", help="with --run: the quick study")
    ap.add_argument("--cosim", action="store_true", help="also time the co-simulation overhead (July, ~1 min)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    if args.run:
        from vavlab.study import reproduce

        t0 = time.perf_counter()
        reproduce(args.study, quick=args.quick, progress=False)
        print(f"reproduce: {time.perf_counter() - t0:.1f} s")
    fmt = lambda v: f"{v:.2f}"  # noqa: E731
    st = stage_table(args.study)
    print("\nWall time per stage [s]")
    print(st.to_string(index=False, float_format=fmt))
    print(f"total (stages run or recorded): {st['wall_s'].sum():.1f} s")
    sp = speed_table(args.study)
    if len(sp):
        print("\nSimulation speed per controller (simulated time / wall time)")
        print(sp.to_string(index=False, float_format=fmt))
    ep = args.study / "train" / "episodes.csv"
    if ep.is_file():
        e = pd.read_csv(ep)
        print(
            f"\nTraining: {len(e)} episodes, simulation {e['simulation_s'].sum():.1f} s, "
            f"learning {e['learning_s'].sum():.1f} s"
        )
    if args.cosim:
        print("\nCo-simulation overhead (July, 12 zone steps/h)")
        print(cosim_overhead(args.repeat).to_string(index=False, float_format=fmt))
    own, kids = peak_rss_mib()
    print(f"\nPeak resident memory: this process {own:.0f} MiB, children {kids:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
