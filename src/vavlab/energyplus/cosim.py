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

Both use the same callback, so they give identical trajectories. Every :meth:`reset`
creates a fresh EnergyPlus state (``stateNewPython``), so many episodes can run in one
process.

Environments: warm-up days of the run period are exposed (``warmup=True``); the supply
given there is applied. Sizing environments (design days, ``kindOfSim() != 3``) are not
exposed: they run free-floating with zero supply. Models prepared by vavlab have sizing
runs switched off.
"""

from __future__ import annotations

import math
import threading
from os import PathLike
from typing import Callable, Mapping, NamedTuple, Sequence

import numpy as np

from vavlab.energyplus.api import KIND_RUN_PERIOD_WEATHER, State
from vavlab.energyplus.errors import (
    EnergyPlusError,
    EnergyPlusRunError,
    UnknownActuatorError,
    UnknownVariableError,
    UnknownZoneError,
)
from vavlab.energyplus.runner import energyplus_args, prepare_run
from vavlab.energyplus.types import ZoneGeometry, ZoneStepState, ZoneSupply

#: EMS component type of ``ZoneHVAC:IdealLoadsAirSystem`` actuators.
IDEAL_LOADS_COMPONENT = "Ideal Loads Air System"
#: Its control types, in the order of one zone's actuator triple: [kg/s], [°C], [kg/kg].
IDEAL_LOADS_CONTROLS = ("Air Mass Flow Rate", "Air Temperature", "Air Humidity Ratio")

#: Outdoor conditions read at every zone step: [°C], [kg/kg], [Pa].
OUTDOOR_VARIABLES = (
    ("Site Outdoor Air Drybulb Temperature", "Environment"),
    ("Site Outdoor Air Humidity Ratio", "Environment"),
    ("Site Outdoor Air Barometric Pressure", "Environment"),
)
#: Zone conditions read at every zone step: [°C], [kg/kg].
ZONE_VARIABLES = ("Zone Mean Air Temperature", "Zone Air Humidity Ratio")

_STOP = object()  # command telling the worker to end the run


class _Advance(NamedTuple):
    """Command telling the worker to run a controller itself until a condition holds."""

    controller: Callable[[ZoneStepState], Sequence[ZoneSupply | None] | None]
    until: Callable[[ZoneStepState], bool] | None
    steps: int | None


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


def supply_vector(
    supply: Sequence[ZoneSupply | None] | None,
    zones: Sequence[str],
    zone_temperature: Sequence[float],
    zone_humidity_ratio: Sequence[float],
) -> list[float]:
    """Check the supply of every zone and flatten it to actuator values.

    Parameters
    ----------
    supply : sequence of ZoneSupply or None, or None
        One entry per zone in ``zones`` order; ``None`` (for all or one zone) = no supply.
    zones : sequence of str
        Zone names (for error messages).
    zone_temperature, zone_humidity_ratio : sequence of float
        Current zone air temperature [°C] and humidity ratio [kg/kg], used as the supply
        state when there is no flow.

    Returns
    -------
    list of float
        ``[m_1, T_1, w_1, m_2, ...]``: mass flow [kg/s], temperature [°C], humidity ratio
        [kg/kg] per zone.

    Raises
    ------
    ValueError
        Wrong number of entries, a non-finite value, a negative flow or humidity ratio.
    """
    n = len(zones)
    out: list[float] = []
    if supply is None:
        for i in range(n):
            out += (0.0, float(zone_temperature[i]), float(zone_humidity_ratio[i]))
        return out
    if len(supply) != n:
        raise ValueError(
            f"supply has {len(supply)} entries, expected {n} (one per zone, in the order "
            f"{tuple(zones)}; use None for a zone without supply)"
        )
    for i, s in enumerate(supply):
        if s is None:
            out += (0.0, float(zone_temperature[i]), float(zone_humidity_ratio[i]))
            continue
        m, t, w = float(s.mass_flow), float(s.temperature), float(s.humidity_ratio)
        for field, value in (("mass_flow", m), ("temperature", t), ("humidity_ratio", w)):
            if not math.isfinite(value):
                raise ValueError(
                    f"supply to zone {zones[i]!r}: {field} = {value} is not finite; "
                    "give a finite number"
                )
        if m < 0.0:
            raise ValueError(
                f"supply to zone {zones[i]!r}: mass_flow = {m} kg/s is negative; expected >= 0"
            )
        if w < 0.0:
            raise ValueError(
                f"supply to zone {zones[i]!r}: humidity_ratio = {w} kg/kg is negative; "
                "expected >= 0"
            )
        if m == 0.0:
            t, w = float(zone_temperature[i]), float(zone_humidity_ratio[i])
        out += (m, t, w)
    return out


class _Setup:
    """Inputs of a co-simulation, shared by all its episodes (read-only)."""

    def __init__(self, idf, epw, out_dir, zones, ideal_loads, extra_variables, quiet):
        self.idf, self.epw, self.out_dir = prepare_run(idf, epw, out_dir)
        self.requested_zones = None if zones is None else tuple(str(z) for z in zones)
        self.ideal_loads = {str(k).upper(): str(v) for k, v in (ideal_loads or {}).items()}
        self.extra_variables = tuple((str(n), str(k)) for n, k in extra_variables)
        self.quiet = quiet


class _Episode:
    """One EnergyPlus run: its state, handles, callback and the hand-off with the caller.

    Kept separate from :class:`CoSimulation` so that the worker thread holds no reference
    to the driver (the driver can then be garbage-collected and close the run).
    """

    def __init__(self, setup: _Setup) -> None:
        self.setup = setup
        self.state = State()
        self.error: BaseException | None = None
        self.stopping = False  # set by the callback: EnergyPlus is being stopped
        self.stop_requested = False  # set by the caller: stop at the next callback
        self.finished = False  # energyplus() has returned
        self.exit_code: int | None = None
        self.ready = False
        # controller called in EnergyPlus's thread (run(), advance()), and when to hand back
        self.controller: Callable[[ZoneStepState], object] | None = None
        self.until: Callable[[ZoneStepState], bool] | None = None
        self.remaining: int | None = None
        # hand-off: the worker releases to_caller and waits on to_worker, and vice versa
        self.to_caller = threading.Lock()
        self.to_caller.acquire()
        self.to_worker = threading.Lock()
        self.to_worker.acquire()
        self.msg: ZoneStepState | None = None
        self.cmd: object = None
        self.thread: threading.Thread | None = None
        self.running_here = False

        st = self.state
        st.set_console_output(not setup.quiet)
        for name, key in OUTDOOR_VARIABLES:
            st.request_variable(name, key)
        for name, key in setup.extra_variables:
            st.request_variable(name, key)
        if setup.requested_zones is not None:
            for z in setup.requested_zones:
                for name in ZONE_VARIABLES:
                    st.request_variable(name, z)
        else:
            for name in ZONE_VARIABLES:
                st.request_variable(name, "*")
        st.on_begin_zone_timestep_after_init_heat_balance(self._on_zone_step)

    # ----- run in the calling thread or in a worker ----------------------------------
    def run_here(self) -> None:
        self.running_here = True
        try:
            self.exit_code = self.state.run(self._args())
        finally:
            self.running_here = False
            self.finished = True
            self.state.delete()

    def start_thread(self) -> None:
        self.thread = threading.Thread(
            target=self._worker, name="vavlab-energyplus", daemon=True
        )
        self.thread.start()

    def _args(self) -> list[str]:
        s = self.setup
        return energyplus_args(s.idf, s.epw, s.out_dir)

    def _worker(self) -> None:
        try:
            self.exit_code = self.state.run(self._args())
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            if self.error is None:
                self.error = exc
        finally:
            self.state.delete()
            self.finished = True
            self.msg = None
            try:
                self.to_caller.release()
            except RuntimeError:  # already released: the caller has stopped listening
                pass

    def exchange(self, cmd: object) -> ZoneStepState | None:
        """Caller side: hand ``cmd`` to the worker, wait for the next state (None = ended)."""
        self.cmd = cmd
        self.to_worker.release()
        self.to_caller.acquire()
        return self.msg

    def wait_first(self) -> ZoneStepState | None:
        self.to_caller.acquire()
        return self.msg

    def stop(self) -> None:
        """Caller side: end the run (if any) and wait for the worker to finish."""
        self.stop_requested = True
        if self.thread is not None and self.thread.is_alive():
            self.cmd = _STOP
            try:
                self.to_worker.release()
            except RuntimeError:
                pass
            self.thread.join()
        elif self.thread is None and not self.finished and not self.running_here:
            self.state.delete()  # never started
            self.finished = True
        # running in the caller's thread (close() from inside run()'s controller): the
        # callback stops EnergyPlus at its next call and run() cleans up

    # ----- the EnergyPlus callback (EnergyPlus's thread) -------------------------------
    def _on_zone_step(self, _ptr: int) -> None:
        if self.stopping:
            return
        if self.stop_requested:
            self._halt()
            return
        try:
            lib, s = self.lib_ptr if self.ready else (self.state.lib, self.state.ptr)
            if not self.ready:
                if not lib.apiDataFullyReady(s):
                    return
                self._resolve()
            if lib.kindOfSim(s) != KIND_RUN_PERIOD_WEATHER:
                self._apply_values(
                    [v for i in range(self.n) for v in (0.0, 20.0, 0.008)]
                )
                return
            obs = self._observe()
            if self.controller is not None and self._handoff_due(obs):
                self.controller = None
            if self.controller is not None:
                values = supply_vector(
                    self.controller(obs), self.zones, obs.zone_temperature, obs.zone_humidity_ratio
                )
            else:
                self.msg = obs
                self.to_caller.release()
                self.to_worker.acquire()
                values = self.cmd
                if values is _STOP:
                    self._halt()
                    return
                if isinstance(values, _Advance):
                    self.controller, self.until, self.remaining = values
                    values = supply_vector(
                        self.controller(obs), self.zones, obs.zone_temperature,
                        obs.zone_humidity_ratio,
                    )
            self._apply_values(values)
        except BaseException as exc:  # noqa: BLE001 - must not cross into C
            if self.error is None:
                self.error = exc
            self._halt()

    def _handoff_due(self, obs: ZoneStepState) -> bool:
        """While advancing in this thread: has the caller's stopping condition been reached?"""
        due = False
        if self.remaining is not None:
            self.remaining -= 1
            due = self.remaining <= 0
        if not due and self.until is not None:
            due = bool(self.until(obs))
        if due:
            self.until = self.remaining = None
        return due

    def _halt(self) -> None:
        self.stopping = True
        self.state.stop()

    def _resolve(self) -> None:
        """Resolve all handles once the API data is ready; validate zones and actuators."""
        st = self.state
        setup = self.setup
        model_zones = st.object_names("Zone")
        by_upper = {z.upper(): z for z in model_zones}
        data = st.api_data()
        il_keys = {
            e.key.upper()
            for e in data
            if e.what == "Actuator" and e.name == IDEAL_LOADS_COMPONENT
        }

        def il_name(z: str) -> str:
            return setup.ideal_loads.get(z.upper(), ideal_loads_name(z))

        for z in setup.ideal_loads:
            if z not in by_upper:
                raise UnknownZoneError(z, model_zones, hint="(a key of ideal_loads)")
        if setup.requested_zones is None:
            # zones mapped explicitly are always included (and their actuators checked)
            zones = tuple(
                z
                for z in model_zones
                if z.upper() in setup.ideal_loads or il_name(z).upper() in il_keys
            )
            if not zones:
                raise UnknownActuatorError(
                    f"{IDEAL_LOADS_COMPONENT} for any of the zones {tuple(model_zones)}",
                    sorted(il_keys),
                    hint="each conditioned zone needs a ZoneHVAC:IdealLoadsAirSystem named "
                    "'<zone> Ideal Loads' (vavlab.building prepares models this way), "
                    "or pass ideal_loads={zone: name} or zones=[...]",
                )
        else:
            zones_l = []
            for z in setup.requested_zones:
                if z.upper() not in by_upper:
                    raise UnknownZoneError(z, model_zones, hint=f"model: {setup.idf}")
                zones_l.append(by_upper[z.upper()])
            zones = tuple(zones_l)

        act = []
        for z in zones:
            name = il_name(z)
            for ctrl in IDEAL_LOADS_CONTROLS:
                h = st.actuator_handle(IDEAL_LOADS_COMPONENT, ctrl, name)
                if h < 0:
                    raise UnknownActuatorError(
                        f"{IDEAL_LOADS_COMPONENT} / {ctrl} / {name}",
                        [
                            f"{e.name} / {e.type} / {e.key}"
                            for e in data
                            if e.what == "Actuator" and e.name == IDEAL_LOADS_COMPONENT
                        ],
                        hint=f"zone {z!r} needs a ZoneHVAC:IdealLoadsAirSystem named {name!r}, "
                        "or pass ideal_loads={zone: name}",
                    )
                act.append(h)

        out_vars = [(e.name, e.key) for e in data if e.what == "OutputVariable"]

        def var_handle(name: str, key: str) -> int:
            h = st.variable_handle(name, key)
            if h < 0:
                names = {n for n, _ in out_vars}
                if name.upper() in {n.upper() for n in names}:
                    raise UnknownVariableError(
                        f"{name} [{key}]",
                        [f"{n} [{k}]" for n, k in out_vars if n.upper() == name.upper()],
                    )
                raise UnknownVariableError(
                    name,
                    names,
                    hint="EnergyPlus only lists variables the model reports or that were "
                    "requested; Output:VariableDictionary writes them all to eplusout.rdd",
                )
            return h

        geometry = []
        for z in zones:
            vals = []
            for name in ("Zone Floor Area", "Zone Air Volume"):
                h = st.internal_variable_handle(name, z)
                if h < 0:
                    raise UnknownVariableError(f"{name} [{z}]", [])
                vals.append(st.internal_variable_value(h))
            geometry.append(ZoneGeometry(z, vals[0], vals[1]))

        self.zones = zones
        self.n = len(zones)
        self.geometry = tuple(geometry)
        self.steps_per_hour = st.num_time_steps_in_hour()
        self.timestep_s = 3600.0 / self.steps_per_hour
        self.h_zone_t = [var_handle(ZONE_VARIABLES[0], z) for z in zones]
        self.h_zone_w = [var_handle(ZONE_VARIABLES[1], z) for z in zones]
        self.h_out = [var_handle(n, k) for n, k in OUTDOOR_VARIABLES]
        self.h_extra = [(nk, var_handle(*nk)) for nk in setup.extra_variables]
        self.h_act = act
        self.last_set = [math.nan] * len(act)  # values written, to skip unchanged ones
        self.date: tuple[int, int, int, bool, bool] | None = None
        self.lib_ptr = (st.lib, st.ptr)
        self.ready = True

    def _observe(self) -> ZoneStepState:
        lib, s = self.lib_ptr
        hour = lib.hour(s)
        step = lib.zoneTimeStepNum(s)
        if self.date is None or (hour == 0 and step == 1):
            # date, day type and warm-up only change at the start of a day
            self.date = (
                lib.month(s),
                lib.dayOfMonth(s),
                lib.dayOfWeek(s),
                lib.holidayIndex(s) > 0,
                lib.warmupFlag(s) != 0,
            )
        month, day, dow, holiday, warmup = self.date
        get = lib.getVariableValue
        h_out = self.h_out
        return ZoneStepState(
            zones=self.zones,
            month=month,
            day=day,
            hour=hour + step / self.steps_per_hour,
            day_of_week=dow,
            holiday=holiday,
            warmup=warmup,
            timestep_s=self.timestep_s,
            zone_temperature=np.array([get(s, h) for h in self.h_zone_t]),
            zone_humidity_ratio=np.array([get(s, h) for h in self.h_zone_w]),
            outdoor_drybulb=get(s, h_out[0]),
            outdoor_humidity_ratio=get(s, h_out[1]),
            outdoor_pressure=get(s, h_out[2]),
            extra={nk: get(s, h) for nk, h in self.h_extra},
        )

    def _apply_values(self, values: list[float]) -> None:
        lib, s = self.lib_ptr
        put = lib.setActuatorValue
        last = self.last_set
        h = self.h_act
        for j in range(0, len(h), 3):
            m = values[j]
            if m != last[j]:
                put(s, h[j], m)
                prev_flow = last[j]
                last[j] = m
            else:
                prev_flow = m
            # with no flow the supply state is irrelevant: write it only when there is
            # flow, or once when the flow drops to zero (so reports show a sane value)
            if m > 0.0 or prev_flow != 0.0:
                for k in (j + 1, j + 2):
                    if values[k] != last[k]:
                        put(s, h[k], values[k])
                        last[k] = values[k]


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
    ) -> None:
        self._setup = _Setup(idf, epw, out_dir, zones, ideal_loads, extra_variables, quiet)
        self._episode: _Episode | None = None
        self._current: ZoneStepState | None = None
        self._zones: tuple[str, ...] | None = None
        self._geometry: tuple[ZoneGeometry, ...] | None = None
        self._timestep_s: float | None = None

    # ----- model facts ----------------------------------------------------------------
    def _known(self, value, what: str):
        if value is None:
            raise RuntimeError(f"{what} is known once the model runs: call reset() first")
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
    def _learn(self, ep: _Episode) -> None:
        if ep.ready:
            self._zones, self._geometry, self._timestep_s = ep.zones, ep.geometry, ep.timestep_s

    def _raise_if_failed(self, ep: _Episode, context: str) -> None:
        if ep.error is not None:
            raise ep.error
        if ep.finished and ep.exit_code not in (0, None):
            raise EnergyPlusRunError(
                ep.exit_code, self._setup.out_dir / "eplusout.err", context
            )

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
        ep = _Episode(self._setup)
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
            raise RuntimeError("no run in progress: call reset() first (the last run ended)")
        return self._exchange(
            supply_vector(supply, cur.zones, cur.zone_temperature, cur.zone_humidity_ratio)
        )

    def _exchange(self, cmd: object) -> ZoneStepState | None:
        ep = self._episode
        if self._current is None or ep is None:
            raise RuntimeError("no run in progress: call reset() first (the last run ended)")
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
        controller: Callable[[ZoneStepState], Sequence[ZoneSupply | None] | None],
        *,
        until: Callable[[ZoneStepState], bool] | None = None,
        steps: int | None = None,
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

        Returns
        -------
        ZoneStepState or None
            The state at which control came back, or None when the run ended.
        """
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps = {steps}; expected an integer >= 1 (or None)")
        return self._exchange(_Advance(controller, until, None if steps is None else int(steps)))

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
        ep = _Episode(self._setup)
        ep.controller = controller
        self._episode = ep
        try:
            ep.run_here()
        finally:
            self._episode = None
            self._learn(ep)
        self._raise_if_failed(ep, f"running {self._setup.idf.name}")
        if not ep.ready:
            raise EnergyPlusError(
                f"EnergyPlus ran {self._setup.idf.name} without any zone step with API data"
            )

    def _finish(self) -> None:
        ep = self._episode
        if ep is not None and ep.thread is not None:
            ep.thread.join()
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
