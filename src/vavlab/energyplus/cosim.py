"""Co-simulation of an EnergyPlus model whose zones are supplied from Python.

Each conditioned zone has one ``ZoneHVAC:IdealLoadsAirSystem`` and no thermostat. At the
start of every zone time step (calling point ``BeginZoneTimeStepAfterInitHeatBalance``) the
driver reads the zone and outdoor conditions, asks the caller for the supply air of every zone
(mass flow, temperature, humidity ratio) and writes it to the ideal-loads EMS actuators
``Air Mass Flow Rate`` / ``Air Temperature`` / ``Air Humidity Ratio``; EnergyPlus then
simulates that step with this supply.

EnergyPlus owns the time loop and calls Python back. Two ways to drive it:

- :meth:`CoSimulation.run` with a controller: EnergyPlus runs in the calling thread and
  the controller is called from the callback (no thread hand-off, lowest overhead).
- :meth:`CoSimulation.reset` / :meth:`CoSimulation.step`: EnergyPlus runs in a worker
  thread that stops in the callback and hands control back and forth with the caller
  through two locks, so the caller drives the run step by step (a gymnasium ``step``).

- :meth:`CoSimulation.advance`: step-by-step, but the caller's controller is run in the
  worker thread for several steps (until a condition holds) before control comes back.

All use the same callback, so they give identical trajectories. Every :meth:`reset`
creates a fresh EnergyPlus state (``stateNewPython``), so many episodes can run in one
process.

Cost (2-core VM, two-zone box, July at 12 steps/h, CPU time): reading the states and
writing the actuators costs ~40 µs per zone step in the callback (``getVariableValue`` is
~2 µs a call); :meth:`~CoSimulation.step` adds two thread wake-ups, ~0.05-0.3 ms per step
on a VM where waking an idle vCPU is slow. ``pin_cpu=True``, :meth:`~CoSimulation.advance`
or pinning the process to one CPU (``taskset -c 0``) reduce that.

Environments: warm-up days of the run period are exposed (``warmup=True``); the supply
given there is applied. Sizing environments (design days, ``kindOfSim() != 3``) are not
exposed: they run free-floating with zero supply. Models prepared by vavlab have sizing
runs switched off.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any

from vavlab.energyplus.episode import (
    IDEAL_LOADS_COMPONENT,
    IDEAL_LOADS_CONTROLS,
    OUTDOOR_VARIABLES,
    ZONE_VARIABLES,
    AdvanceCommand,
    Episode,
    EpisodeSetup,
    supply_vector,
)
from vavlab.energyplus.errors import EnergyPlusError, EnergyPlusRunError
from vavlab.energyplus.types import ZoneGeometry, ZoneStepState, ZoneSupply
from vavlab.errors import CallOrderError, InputError

__all__ = [
    "IDEAL_LOADS_COMPONENT",
    "IDEAL_LOADS_CONTROLS",
    "OUTDOOR_VARIABLES",
    "ZONE_VARIABLES",
    "CoSimulation",
    "ideal_loads_name",
    "supply_vector",
]


def ideal_loads_name(zone: str) -> str:
    """Name of the ``ZoneHVAC:IdealLoadsAirSystem`` serving ``zone`` in vavlab models.

    Parameters
    ----------
    zone : str
        Zone name.

    Returns
    -------
    str
        ``"<zone> Ideal Loads"``.
    """
    return f"{zone} Ideal Loads"


class CoSimulation:
    """Drive an EnergyPlus model whose zones are supplied through ideal-loads actuators.

    Parameters
    ----------
    idf : path
        EnergyPlus 25.2 model with one ``ZoneHVAC:IdealLoadsAirSystem`` per conditioned
        zone and no thermostat (see :mod:`vavlab.building`).
    epw : path
        Weather file.
    out_dir : path
        Output folder (created); each run overwrites ``eplusout.*`` there.
    zones : sequence of str, optional
        Conditioned zones, in the order of all arrays (names matched case-insensitively,
        reported in the model's spelling). Default: every zone that is a key of
        ``ideal_loads`` or has an ideal-loads system named :func:`ideal_loads_name`, in
        EnergyPlus's order (``getObjectNames("Zone")``: the epJSON order, sorted by name).
    ideal_loads : mapping, optional
        Zone name -> ideal-loads object name, where it differs from ``"<zone> Ideal Loads"``.
    extra_variables : sequence of (name, key)
        Further output variables to read at every step, in :attr:`ZoneStepState.extra`.
    quiet : bool
        Suppress EnergyPlus's console output.
    pin_cpu : bool
        Step-by-step runs only (Linux): keep the calling thread and EnergyPlus's worker
        thread on one CPU from :meth:`reset` to the end of the run, which makes
        :meth:`step` hand-offs several times cheaper on virtual machines. The caller
        thread's CPU affinity is restored afterwards; threads it starts meanwhile inherit
        the single CPU. Alternatives: :meth:`advance`, or pin the process (``taskset``).

    Notes
    -----
    ``zones``, ``geometry`` and ``timestep_s`` are known after the first :meth:`reset` (or
    :meth:`run`). One caller thread at a time. Each run costs about 0.7 MB that EnergyPlus
    does not return; recycle the process on very long sweeps.
    """

    def __init__(
        self,
        idf: str | PathLike[str],
        epw: str | PathLike[str],
        out_dir: str | PathLike[str],
        *,
        zones: Sequence[str] | None = None,
        ideal_loads: Mapping[str, str] | None = None,
        extra_variables: Sequence[tuple[str, str]] = (),
        quiet: bool = True,
        pin_cpu: bool = False,
    ) -> None:
        self._setup = EpisodeSetup(
            idf, epw, out_dir, zones, ideal_loads, extra_variables, quiet, pin_cpu, ideal_loads_name
        )
        self._episode: Episode | None = None
        self._current: ZoneStepState | None = None
        self._zones: tuple[str, ...] | None = None
        self._geometry: tuple[ZoneGeometry, ...] | None = None
        self._timestep_s: float | None = None

    # ----- model facts ----------------------------------------------------------------
    def _known(self, value, what: str):
        if value is None:
            raise CallOrderError(f"{what} is known once the model runs: call reset() first")
        return value

    @property
    def zones(self) -> tuple[str, ...]:
        """Conditioned zones, in the order used by all arrays (model spelling)."""
        return self._known(self._zones, "zones")

    @property
    def geometry(self) -> tuple[ZoneGeometry, ...]:
        """Floor area [m²] and air volume [m³] of each zone, from EnergyPlus."""
        return self._known(self._geometry, "geometry")

    @property
    def timestep_s(self) -> float:
        """Zone time step [s]."""
        return self._known(self._timestep_s, "timestep_s")

    @property
    def done(self) -> bool:
        """True when no run is in progress (not started, ended, or closed)."""
        return self._current is None

    @property
    def state(self) -> ZoneStepState | None:
        """The state of the current zone step (what the last reset()/step() returned)."""
        return self._current

    # ----- episode control ------------------------------------------------------------
    def _learn(self, ep: Episode) -> None:
        if ep.ready:
            self._zones, self._geometry, self._timestep_s = ep.zones, ep.geometry, ep.timestep_s

    def _raise_if_failed(self, ep: Episode, context: str) -> None:
        if ep.error is not None:
            raise ep.error
        if ep.finished and ep.exit_code not in (0, None):
            raise EnergyPlusRunError(ep.exit_code, self._setup.out_dir / "eplusout.err", context)

    def reset(self) -> ZoneStepState:
        """Start a fresh EnergyPlus run; return the state at its first zone step.

        The first step is a warm-up step (``warmup=True``) unless the model has no warm-up.

        Raises
        ------
        EnergyPlusRunError
            When EnergyPlus fails before the first step (quotes ``eplusout.err``).
        UnknownZoneError, UnknownActuatorError, UnknownVariableError
            When the model lacks a requested zone, an ideal-loads actuator or a variable.
        """
        self.close()
        ep = Episode(self._setup)
        self._episode = ep
        ep.start_thread()
        try:
            first = ep.wait_first()
        except BaseException:
            self.close()
            raise
        self._learn(ep)
        if first is None:
            self._finish()
            self._raise_if_failed(ep, f"running {self._setup.idf.name}")
            raise EnergyPlusError(
                f"EnergyPlus ran {self._setup.idf.name} without any weather-file run-period "
                "zone step: add a RunPeriod and set 'Run Simulation for Weather File Run "
                "Periods' to Yes in SimulationControl"
            )
        self._current = first
        return first

    def step(self, supply: Sequence[ZoneSupply | None] | None) -> ZoneStepState | None:
        """Apply ``supply`` for the current zone step, simulate it, return the next state.

        Parameters
        ----------
        supply : sequence of ZoneSupply or None, or None
            One entry per zone in :attr:`zones` order; ``None`` = no supply (flow 0).

        Returns
        -------
        ZoneStepState or None
            The state at the start of the next zone step, or None when the run has ended.

        Raises
        ------
        ValueError
            Invalid supply (the run stays at the current step and can be stepped again).
        EnergyPlusRunError, EnergyPlusError
            When EnergyPlus fails during the step.
        """
        cur = self._current
        if cur is None:
            raise CallOrderError("no run in progress: call reset() first (the last run ended)")
        return self._exchange(supply_vector(supply, cur.zones, cur.zone_temperature, cur.zone_humidity_ratio))

    def _exchange(self, cmd: object) -> ZoneStepState | None:
        ep = self._episode
        if self._current is None or ep is None:
            raise CallOrderError("no run in progress: call reset() first (the last run ended)")
        try:
            nxt = ep.exchange(cmd)
        except BaseException:
            self.close()
            raise
        if nxt is None:
            self._finish()
            self._raise_if_failed(ep, f"while simulating {self._setup.idf.name}")
        self._current = nxt
        return nxt

    def advance(
        self,
        controller: Callable[[ZoneStepState], Any],
        *,
        until: Callable[[ZoneStepState], bool] | None = None,
        steps: int | None = None,
        flat_supply: bool = False,
    ) -> ZoneStepState | None:
        """Step with ``controller`` called in EnergyPlus's thread, without hand-offs.

        Equivalent to ``while ...: state = self.step(controller(state))``, but the
        controller runs in the worker thread, which saves the two thread wake-ups of every
        :meth:`step` (about 0.2 ms per zone step on a 2-core VM). The caller's thread waits.

        Parameters
        ----------
        controller : callable
            ``controller(state) -> supply``, first called with the current state.
        until : callable, optional
            ``until(state) -> bool``, checked on every new state; the first state for which
            it is True is returned, before any supply is applied for it.
        steps : int, optional
            Return after this many zone steps at the latest (``steps=1`` is one step).
            With neither ``until`` nor ``steps`` the run continues to its end.
        flat_supply : bool
            The controller returns the zones' supply as one flat list of floats, ``[m_1, T_1,
            w_1, m_2, ...]`` (mass flow [kg/s], temperature [°C], humidity ratio [kg/kg] per
            zone), instead of one :class:`ZoneSupply` (or None) per zone. Checked as strictly
            (:func:`~vavlab.energyplus.episode.flat_supply_vector`), without building an
            object per zone: the path of :class:`vavlab.env.system.HVACSystem`.

        Returns
        -------
        ZoneStepState or None
            The state at which control came back, or None when the run ended.
        """
        if steps is not None and int(steps) < 1:
            raise InputError(f"steps = {steps}; expected an integer >= 1 (or None)")
        cmd = AdvanceCommand(controller, until, None if steps is None else int(steps), bool(flat_supply))
        return self._exchange(cmd)

    def run(self, controller: Callable[[ZoneStepState], Sequence[ZoneSupply | None] | None]) -> None:
        """Run the whole period, calling ``controller(state) -> supply`` at every zone step.

        If a step-by-step run is in progress (after :meth:`reset`), it is continued to the
        end, starting with the current state (see :meth:`advance`). Otherwise a new run
        starts, with EnergyPlus and the controller in the calling thread (no hand-off).

        An exception raised by the controller stops EnergyPlus, and is re-raised here with
        its traceback.
        """
        if self._current is not None:
            self.advance(controller)
            return
        self.close()
        ep = Episode(self._setup)
        ep.controller = controller
        self._episode = ep
        try:
            ep.run_here()
        finally:
            self._episode = None
            self._learn(ep)
        self._raise_if_failed(ep, f"running {self._setup.idf.name}")
        if not ep.ready:
            raise EnergyPlusError(f"EnergyPlus ran {self._setup.idf.name} without any zone step with API data")

    def _finish(self) -> None:
        ep = self._episode
        if ep is not None:
            ep.stop()  # the run has ended: joins the worker, restores CPU affinity
        self._episode = None
        self._current = None

    def close(self) -> None:
        """Stop the run in progress, if any; wait for EnergyPlus to end. Idempotent."""
        ep, self._episode, self._current = self._episode, None, None
        if ep is not None:
            ep.stop()

    def __enter__(self) -> CoSimulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - nothing to report to at garbage collection
            pass
