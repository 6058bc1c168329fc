"""Wall time of one July simulation per controller, and its ratio to the plain EnergyPlus run.

Usage: python benchmarks/simulate_month.py [--repeat 3] [--controllers a2006 g36]

Prints, per controller, the median wall time of the closed-loop month (EnergyPlus + plant +
controller + recording, no plots), the time spent in the plant (with the loop's per-step
bookkeeping of its result) and in the controller, timed by the loop itself
(``HVACSystem.time_parts``; the rest is EnergyPlus, the coupling and the recording of the
time series), and the ratio to a plain EnergyPlus API run of the same prepared model (median
of the same number of runs), all measured in this one process. The EnergyPlus library is
loaded before the first timed run (its one-time load, ~1 s, used to fall into the first plain
run). Each line also gives the process CPU time and its ratio ("CPU ratio"), which a loaded
machine disturbs less than the wall time.
Target: <= 10 s per month on the 2-core CI machine.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from vavlab import build_summary
from vavlab.building import prepare_model, write_small_office
from vavlab.controllers import make_controller
from vavlab.energyplus.api import library
from vavlab.energyplus.install import default_weather_path
from vavlab.energyplus.runner import run_energyplus
from vavlab.env.loop import evaluate
from vavlab.env.system import HVACSystem
from vavlab.weather import OutdoorForecast, read_epw


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--controllers", nargs="+", default=["a2006", "g36"])
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="vavlab-bench-"))
    wx = read_epw()
    src = write_small_office(work / "small_office.idf")
    model = prepare_model(src, work / "model.idf", run_period=("07-01", "07-31"), output_frequency="Hourly")

    print(f"build: {build_summary()}")
    library()  # load the EnergyPlus library once, outside the timed runs
    plain, plain_cpu = [], []
    for i in range(args.repeat):
        t, c = time.perf_counter(), time.process_time()
        run_energyplus(model.idf_path, default_weather_path(), work / f"plain{i}")
        plain.append(time.perf_counter() - t)
        plain_cpu.append(time.process_time() - c)
    plain_med = statistics.median(plain)
    plain_cpu_med = statistics.median(plain_cpu)
    print(
        f"plain EnergyPlus API run, July: median {plain_med:.2f} s  (runs: {', '.join(f'{x:.2f}' for x in plain)}); "
        f"CPU {plain_cpu_med:.2f} s"
    )

    for name in args.controllers:
        walls, cpus, splits = [], [], []
        for i in range(args.repeat):
            system = HVACSystem(model.idf_path, wx.path, work / f"{name}{i}", model.zones, OutdoorForecast(wx))
            ctrl = make_controller(name)
            system.time_parts = True  # wall time of predict and of the plant step, accumulated by the loop
            t, c = time.perf_counter(), time.process_time()
            result = evaluate(ctrl, system, year=model.year)
            wall = time.perf_counter() - t
            cpus.append(time.process_time() - c)
            walls.append(wall)
            splits.append((system.plant_seconds, system.controller_seconds))
            kpi = result.kpis
        med = statistics.median(walls)
        pl, co = (statistics.median(s[k] for s in splits) for k in range(2))
        print(
            f"{name}: July closed loop median {med:.2f} s  (runs: {', '.join(f'{x:.2f}' for x in walls)}); "
            f"ratio to plain EnergyPlus {med / plain_med:.1f}x; plant {pl:.2f} s, controller {co:.2f} s, "
            f"EnergyPlus + coupling + recording {med - pl - co:.2f} s; "
            f"total energy {kpi['energy_total_kWh']:.1f} kWh; "
            f"CPU {statistics.median(cpus):.2f} s, CPU ratio {statistics.median(cpus) / plain_cpu_med:.1f}x"
        )
        print(f"  {name}: total energy {kpi['energy_total_kWh']!r} kWh (all digits, to compare builds)")


if __name__ == "__main__":
    main()
