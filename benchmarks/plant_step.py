"""Cost of one plant step (vavlab.hvac.plant.Plant.step) for the DOE small office.

Runs a seeded set of realistic operating points (July cooling: outdoor 15–34 °C, zones
22–27 °C, airflow setpoints 15–90 % of design, static pressure setpoints 50–410 Pa, any
damper / valve / SWT command) and prints the median, mean and 90th percentile of the wall
time per step in µs. Usage: ``python benchmarks/plant_step.py [n_steps] [--compare]``.

``--compare`` adds a line with the kernel path (``Plant.step``) and the component-object path
(``Plant.step_reference``) timed alternately at each operating point, so that both see the
same machine load (the summary line above it is unchanged).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from vavlab.hvac.plant import Plant
from vavlab.hvac.sizing import size_plant
from vavlab.hvac.types import PlantCommands, PlantInputs

ZONES = ("Core_ZN", "Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4")
AREA = (149.66, 113.45, 67.30, 113.45, 67.30)
VOLUME = (456.46, 346.02, 205.27, 346.02, 205.27)


def operating_points(design, n: int, seed: int = 20260713):
    rng = np.random.default_rng(seed)
    v_design = design.zone_design_mass_flow / 1.2
    points = []
    for _ in range(n):
        t_oa = rng.uniform(15.0, 34.0)
        inputs = PlantInputs(
            outdoor_drybulb=t_oa,
            outdoor_humidity_ratio=rng.uniform(0.006, 0.016),
            pressure=rng.uniform(98500.0, 100500.0),
            zone_temperature=rng.uniform(22.0, 27.0, 5),
            zone_humidity_ratio=rng.uniform(0.007, 0.012, 5),
        )
        y_oa = rng.uniform(0.1, 1.0)
        commands = PlantCommands(
            fan_on=True,
            duct_static_pressure_setpoint=rng.uniform(50.0, 410.0),
            zone_flow_setpoint=v_design * rng.uniform(0.15, 0.9, 5),
            oa_damper=y_oa,
            return_damper=1.0 - y_oa,
            cooling_valve=rng.uniform(0.0, 1.0),
            chw_supply_setpoint=rng.uniform(4.0, 15.0),
        )
        points.append((inputs, commands))
    return points


def main(n: int = 5000, compare: bool = False) -> None:
    design = size_plant(ZONES, AREA, VOLUME)
    plant = Plant(design, dt=60.0)
    points = operating_points(design, n)
    for inp, cmd in points[:200]:  # warm up
        plant.step(inp, cmd)
    times = np.empty(n)
    clock = time.perf_counter
    for i, (inp, cmd) in enumerate(points):
        t0 = clock()
        plant.step(inp, cmd)
        times[i] = clock() - t0
    us = times * 1e6
    print(
        f"plant step over {n} seeded operating points: median {np.median(us):.1f} us, "
        f"mean {us.mean():.1f} us, p90 {np.percentile(us, 90):.1f} us"
    )
    if compare:
        ref = Plant(design, dt=60.0, fast=False)
        t_fast, t_ref = np.empty(n), np.empty(n)
        for i, (inp, cmd) in enumerate(points):
            t0 = clock()
            plant.step(inp, cmd)
            t1 = clock()
            ref.step(inp, cmd)
            t_fast[i], t_ref[i] = t1 - t0, clock() - t1
        kern, obj = np.median(t_fast) * 1e6, np.median(t_ref) * 1e6
        print(f"alternating: kernel path {kern:.1f} us, component objects {obj:.1f} us (x{obj / kern:.2f})")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--compare"]
    main(int(args[0]) if args else 5000, compare="--compare" in sys.argv[1:])
