"""Overhead of the co-simulation driver over a plain EnergyPlus API run.

July, Chicago O'Hare TMY3, 12 zone steps per hour, a model with one ideal-loads system per
zone. Timed, interleaved, ``--repeat`` times (median):

- ``plain``: :func:`vavlab.energyplus.run_energyplus` (no callback);
- ``run``: :meth:`CoSimulation.run` with a no-op controller (supply None every zone step);
- ``step``: ``reset()`` then ``step(None)`` until the end (one thread hand-off per step);
- ``step_pin``: as ``step`` with ``pin_cpu=True`` (both threads on one CPU);
- ``advance6``: ``reset()`` then ``advance(no-op, steps=6)`` (one hand-off per 30 min).

Usage::

    python benchmarks/cosim_overhead.py [--idf PATH] [--repeat 5]

Without ``--idf`` the generated small office (:func:`vavlab.building.write_small_office`)
is used when available, else the two-zone test model, both prepared for July.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

from vavlab.energyplus import CoSimulation, run_energyplus
from vavlab.energyplus.install import default_weather_path

FIXTURE = Path(__file__).resolve().parents[1] / "tests" / "energyplus" / "data" / "two_zone_box.idf"


def july_model(folder: Path) -> tuple[Path, str]:
    """Write a July model with 12 steps/h into ``folder``; return its path and a label."""
    path = folder / "july.idf"
    try:
        from vavlab.building import write_small_office  # type: ignore[attr-defined]
    except ImportError:
        try:
            from vavlab.building.small_office import write_small_office
        except ImportError:
            write_small_office = None
    if write_small_office is not None:
        write_small_office(path, run_period=("07-01", "07-31"), timesteps_per_hour=12)
        return path, "generated DOE small office (5 zones)"
    text = FIXTURE.read_text()
    text = re.sub(r"\n  10,( +)!- Begin Day of Month", r"\n  1, \1!- Begin Day of Month", text)
    text = re.sub(r"\n  12,( +)!- End Day of Month", r"\n  31, \1!- End Day of Month", text)
    path.write_text(text)
    return path, "two-zone test box (fallback)"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--idf", type=Path, help="model to time (used as given)")
    ap.add_argument("--epw", type=Path, default=default_weather_path())
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="vavlab-bench-") as tmp:
        tmpd = Path(tmp)
        if args.idf is not None:
            idf, label = args.idf, str(args.idf)
        else:
            idf, label = july_model(tmpd)
        cosim = CoSimulation(idf, args.epw, tmpd / "cosim")
        pinned = CoSimulation(idf, args.epw, tmpd / "pinned", pin_cpu=True)

        def noop(_state):
            return None

        def t_plain() -> float:
            t0 = time.perf_counter()
            run_energyplus(idf, args.epw, tmpd / "plain")
            return time.perf_counter() - t0

        def t_run() -> float:
            t0 = time.perf_counter()
            cosim.run(noop)
            return time.perf_counter() - t0

        def t_step(c: CoSimulation = cosim) -> float:
            t0 = time.perf_counter()
            s = c.reset()
            while s is not None:
                s = c.step(None)
            return time.perf_counter() - t0

        def t_step_pin() -> float:
            return t_step(pinned)

        def t_advance() -> float:
            t0 = time.perf_counter()
            s = cosim.reset()
            while s is not None:
                s = cosim.advance(noop, steps=6)
            return time.perf_counter() - t0

        def timed(fn):
            def wrapper() -> tuple[float, float]:
                c0 = time.process_time()
                wall = fn()
                return wall, time.process_time() - c0

            return wrapper

        cases = {
            "plain": t_plain,
            "run": t_run,
            "step": t_step,
            "step_pin": t_step_pin,
            "advance6": t_advance,
        }
        times: dict[str, list[float]] = {k: [] for k in cases}
        cpu: dict[str, list[float]] = {k: [] for k in cases}
        n_steps = [0]

        def count(_s):
            n_steps[0] += 1

        cosim.run(count)  # warm the library and the file cache; count zone steps
        for _ in range(args.repeat):
            for name, fn in cases.items():
                wall, proc = timed(fn)()
                times[name].append(wall)
                cpu[name].append(proc)
        cosim.close()

    med = {k: statistics.median(v) for k, v in times.items()}
    med_cpu = {k: statistics.median(v) for k, v in cpu.items()}
    print(f"model: {label}; {n_steps[0]} zone steps (warm-up included), zones {cosim.zones}")
    print(f"repetitions: {args.repeat} (medians; process CPU time is less disturbed by a noisy host)")
    for name in cases:
        extra = (
            ""
            if name == "plain"
            else (f"  ratio {med[name] / med['plain']:.2f} (CPU {med_cpu[name] / med_cpu['plain']:.2f})")
        )
        spread = f"[{min(times[name]):.3f} .. {max(times[name]):.3f}]"
        print(f"  {name:9s} wall {med[name]:.3f} s {spread} CPU {med_cpu[name]:.3f} s{extra}")
    per_step = (med["step"] - med["run"]) / n_steps[0] * 1e6
    print(f"  thread hand-off cost ≈ {per_step:.0f} µs per step()")
    print(f"target run/plain <= 1.5: {'met' if med['run'] / med['plain'] <= 1.5 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
