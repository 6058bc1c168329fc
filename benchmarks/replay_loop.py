"""The Python side of a closed-loop month alone: a real July's zone steps replayed without EnergyPlus.

Usage: python benchmarks/replay_loop.py [--rounds 3] [--controllers a2006 g36]

Per controller, one real closed-loop July (EnergyPlus, plant, controller) is run once and the
zone-step states EnergyPlus handed to the loop are kept. The same states are then fed again to
``HVACSystem.advance`` by a co-simulation that replays them instead of running EnergyPlus. The
controller, the plant, the observations and the recording see exactly what they saw in the real
run, so the replayed July must give the real run's total energy to the last digit (checked: the
script stops otherwise). What is timed is then the Python side only (everything but EnergyPlus
and the ctypes reads and writes of its values), without EnergyPlus's share of the machine's
drift: a steadier figure than ``simulate_month.py`` to compare builds with.

Each round times the loop twice, alternated: without recording (``HVACSystem.advance`` alone)
and as ``evaluate`` runs it (recording, results frame and KPIs included).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

from july import july_small_office  # benchmarks/july.py
from vavlab import build_summary
from vavlab.controllers import make_controller
from vavlab.energyplus.cosim import CoSimulation
from vavlab.energyplus.types import ZoneGeometry, ZoneStepState
from vavlab.env.loop import evaluate
from vavlab.env.system import HVACSystem
from vavlab.weather import OutdoorForecast


class RecordingCoSimulation(CoSimulation):
    """A real co-simulation that keeps every zone-step state it hands to the loop."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.states: list[ZoneStepState] = []

    def advance(self, controller: Callable[[ZoneStepState], Any], **kwargs: Any) -> ZoneStepState | None:
        def keep(z: ZoneStepState) -> Any:
            self.states.append(z)
            return controller(z)

        return super().advance(keep, **kwargs)


class ReplayCoSimulation(CoSimulation):
    """Hands recorded zone-step states to the loop; runs no EnergyPlus (the supply is dropped)."""

    def __init__(self, states: list[ZoneStepState], geometry: tuple[ZoneGeometry, ...]) -> None:
        # no EpisodeSetup: nothing is prepared or run
        self._states = states
        self._replay_geometry = geometry

    @property
    def zones(self) -> tuple[str, ...]:
        return tuple(self._states[0].zones)

    @property
    def geometry(self) -> tuple[ZoneGeometry, ...]:
        return self._replay_geometry

    def reset(self) -> ZoneStepState:
        return self._states[0]

    def advance(self, controller: Callable[[ZoneStepState], Any], **kwargs: Any) -> ZoneStepState | None:
        if kwargs.get("until") is not None or kwargs.get("steps") is not None:
            raise ValueError("the replay runs whole periods only (no until / steps)")
        for z in self._states:
            controller(z)
        return None

    def close(self) -> None:
        pass

    def __del__(self) -> None:
        pass


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--controllers", nargs="+", default=["a2006", "g36"])
    args = parser.parse_args()
    work, wx, model = july_small_office("vavlab-replay-")
    print(f"build: {build_summary()}")

    def system(cosim: CoSimulation | None, tag: str) -> HVACSystem:
        s = HVACSystem(model.idf_path, wx.path, work / tag, model.zones, OutdoorForecast(wx))
        if cosim is not None:
            s.cosim = cosim
        return s

    for name in args.controllers:
        real = system(None, f"{name}_real")
        rec = RecordingCoSimulation(model.idf_path, wx.path, work / f"{name}_rec", zones=model.zones)
        real.cosim = rec
        energy = evaluate(make_controller(name), real, year=model.year).kpis["energy_total_kWh"]
        states, geometry = rec.states, rec.geometry
        loop: list[float] = []
        full: list[float] = []
        for _ in range(args.rounds):
            s = system(ReplayCoSimulation(states, geometry), f"{name}_a")
            ctrl = make_controller(name)
            t = time.perf_counter()
            s.reset()
            assert s.design is not None
            ctrl.reset(s.design, s.dt)
            s.advance(ctrl)
            loop.append(time.perf_counter() - t)
            s = system(ReplayCoSimulation(states, geometry), f"{name}_b")
            t = time.perf_counter()
            replayed = evaluate(make_controller(name), s, year=model.year).kpis["energy_total_kWh"]
            full.append(time.perf_counter() - t)
            if replayed != energy:
                raise SystemExit(f"{name}: the replay gave {replayed!r} kWh, the real run {energy!r} kWh")
        print(
            f"{name}: replayed July ({len(states)} zone steps), Python side: loop median "
            f"{statistics.median(loop):.2f} s (runs: {', '.join(f'{x:.2f}' for x in loop)}); with recording, "
            f"frame and KPIs median {statistics.median(full):.2f} s (runs: {', '.join(f'{x:.2f}' for x in full)}); "
            f"total energy {energy!r} kWh, the same as the real run"
        )


if __name__ == "__main__":
    main()
