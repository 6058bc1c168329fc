"""cProfile of one July closed loop (EnergyPlus worker thread and main thread together).

Usage: python benchmarks/profile_month.py [--controller a2006] [--top 25] [--out prof.pstats]

EnergyPlus runs the loop in its worker thread (plant and controller are called from its
zone-step callback), so the profiler is enabled in every new thread as well as in the main
one (``threading.setprofile``). Prints the top entries by own time and the cumulative time
of the per-step path's main parts. cProfile adds a fixed cost per Python call, so it
overstates small, frequently called functions: compare shares, not absolute times.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import threading
import time
from pathlib import Path

from july import july_small_office  # benchmarks/july.py
from vavlab.controllers import make_controller
from vavlab.env.loop import evaluate
from vavlab.env.system import HVACSystem
from vavlab.weather import OutdoorForecast

#: (label, file suffix, function name) of the per-step path's parts shown cumulatively.
PARTS = (
    ("zone-step callback (all Python per zone step)", "env/system.py", "zone_step"),
    ("controller predict", "", "predict"),
    ("plant step", "hvac/plant.py", "step"),
    ("recording on_hvac_step", "env/loop.py", "on_hvac_step"),
    ("observation", "env/system.py", "_observation"),
    ("E+ callback _on_zone_step", "energyplus/episode.py", "_on_zone_step"),
    ("results frame", "env/loop.py", "frame"),
    ("KPIs", "kpi/metrics.py", "compute_kpis"),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controller", default="a2006")
    parser.add_argument("--top", type=int, default=25)
    parser.add_argument("--out", type=Path, default=None, help="also write the raw pstats here")
    args = parser.parse_args()
    work, wx, model = july_small_office("vavlab-prof-")
    system = HVACSystem(model.idf_path, wx.path, work / "run", model.zones, OutdoorForecast(wx))
    ctrl = make_controller(args.controller)

    pr = cProfile.Profile()

    def _start(*_: object) -> None:
        sys.setprofile(None)
        pr.enable()  # runs in the EnergyPlus worker thread

    threading.setprofile(_start)
    t0 = time.perf_counter()
    pr.enable()
    result = evaluate(ctrl, system, year=model.year)
    pr.disable()
    wall = time.perf_counter() - t0
    threading.setprofile(None)
    if args.out is not None:
        pr.dump_stats(args.out)
    buf = io.StringIO()
    st = pstats.Stats(pr, stream=buf)
    st.sort_stats("tottime").print_stats(args.top)
    print(
        f"{args.controller}: profiled July closed loop {wall:.1f} s, energy {result.kpis['energy_total_kWh']:.4f} kWh"
    )
    raw = st.stats  # type: ignore[attr-defined]
    for label, suffix, func in PARTS:
        hits = [(k, v) for k, v in raw.items() if k[2] == func and k[0].replace("\\", "/").endswith(suffix)]
        if func == "predict":
            hits = [(k, v) for k, v in hits if "/control/" in k[0].replace("\\", "/")]
            hits = [max(hits, key=lambda kv: kv[1][3])] if hits else []
        for k, v in hits:
            print(f"  {label:48s} {v[3]:8.2f} s cum  ({v[1]} calls)  {Path(k[0]).name}:{k[1]}")
    print(buf.getvalue())


if __name__ == "__main__":
    main()
