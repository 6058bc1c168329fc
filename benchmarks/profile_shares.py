"""Shares of a closed-loop run's busy time by part, from a py-spy raw profile.

Usage::

    py-spy record --native -r 100 -f raw -o spy.txt -- python benchmarks/profile_shares.py --run a2006
    python benchmarks/profile_shares.py spy.txt

``--run CONTROLLER`` runs one July closed loop of the generated small office and prints its
wall time and energy (the run to profile). Each stack is put in the first part whose function it
contains: EnergyPlus's own code, the parts of the HVAC-step loop (controller, plant,
observation, recording, zone supply average), the EnergyPlus callback's reading and writing,
the results frame, the KPIs. Samples of the main thread waiting for the worker, of imports
and of the model's preparation are left out. Works on stacks of interpreted and of compiled
(mypyc) builds: it matches function names, which both keep.
"""

from __future__ import annotations

import argparse
import collections
import re

#: (part, names of which any marks a stack of the HVAC-step loop as that part), in order.
LOOP_PARTS = (
    ("controller predict", ("predict",)),
    ("plant step (+ bookkeeping)", ("_plant_step",)),
    ("observation", ("_observation",)),
    ("recording", ("on_hvac_step",)),
    ("zone supply average", ("_averaged_supply",)),
)


def classify(frames: list[str]) -> str | None:
    """The part of one stack (innermost frame last), or None for a stack left out."""

    def has(name: str) -> bool:
        return any(name in f for f in frames)

    if has("TMonitor") or has("_find_and_load") or has("prepare_model") or has("write_small_office"):
        return None
    if has("read_epw") or (has("lock_PyThread_acquire_lock") and not has("_on_zone_step")):
        return None
    if has("_on_zone_step"):
        if has("zone_step_advance") or has("advance.<locals>.zone_step"):
            for part, names in LOOP_PARTS:
                if any(has(n) for n in names):
                    return part
            return "HVAC-step loop, rest"
        if has("_observe"):
            return "E+ callback: read values"
        if has("_apply_values") or has("supply_vector"):
            return "E+ callback: check and write supply"
        return "E+ callback: rest"
    if has("_worker") or has("EnergyPlus::"):
        return "EnergyPlus"
    if has("frame"):
        return "results frame"
    if has("compute_kpis") or has("capacity_shares"):
        return "KPIs"
    return "other (main thread: reset, set-up)"


def run_july(controller: str) -> None:
    """One July closed loop of the generated small office (Chicago TMY3), no plots."""
    import time

    from july import july_small_office  # benchmarks/july.py
    from vavlab.controllers import make_controller
    from vavlab.env.loop import evaluate
    from vavlab.env.system import HVACSystem
    from vavlab.weather import OutdoorForecast

    work, wx, model = july_small_office("vavlab-shares-")
    system = HVACSystem(model.idf_path, wx.path, work / "run", model.zones, OutdoorForecast(wx))
    t = time.perf_counter()
    result = evaluate(make_controller(controller), system, year=model.year)
    print(f"{controller}: July closed loop {time.perf_counter() - t:.2f} s, {result.kpis['energy_total_kWh']!r} kWh")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("profile", nargs="?", help="py-spy output written with -f raw")
    parser.add_argument("--run", metavar="CONTROLLER", help="run one July closed loop instead (to profile)")
    args = parser.parse_args()
    if args.run:
        run_july(args.run)
        return
    if not args.profile:
        parser.error("give a py-spy raw profile, or --run CONTROLLER")
    counts: collections.Counter[str] = collections.Counter()
    with open(args.profile, encoding="utf-8") as fh:
        for line in fh:
            stack, _, n = line.rstrip("\n").rpartition(" ")
            if not stack:
                continue
            part = classify([re.sub(r" \(.*?\)$", "", f) for f in stack.split(";")])
            if part is not None:
                counts[part] += int(n)
    total = sum(counts.values())
    print(f"busy samples: {total}")
    for part, n in counts.most_common():
        print(f"| {part} | {100 * n / total:.1f} % |")
    if counts["EnergyPlus"]:
        print(f"1 / EnergyPlus share: {total / counts['EnergyPlus']:.2f}x")


if __name__ == "__main__":
    main()
