"""One EnergyPlus run of a :class:`~vavlab.energyplus.cosim.CoSimulation`: its state,
handles, zone-step callback and the thread hand-off with the caller (internal module).

Values are read at ``BeginZoneTimeStepAfterInitHeatBalance`` and the supply is written to
the ideal-loads actuators at the same calling point, so EnergyPlus simulates the zone step
with it (EnergyPlus Application Guide for EMS, "Ideal Loads Air System" actuators).
"""

from __future__ import annotations

import ctypes
import math
import os
import threading
from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, NamedTuple

import numpy as np

from vavlab.energyplus.api import KIND_RUN_PERIOD_WEATHER, State
from vavlab.energyplus.handles import (  # noqa: F401  (the constants are re-exported)
    IDEAL_LOADS_COMPONENT,
    IDEAL_LOADS_CONTROLS,
    OUTDOOR_VARIABLES,
    ZONE_VARIABLES,
    actuator_handles,
    select_zones,
    variable_handle,
    zone_geometry,
)
from vavlab.energyplus.runner import energyplus_args, prepare_run
from vavlab.energyplus.state import ZoneStepState
from vavlab.energyplus.types import ZoneSupply
from vavlab.errors import ConfigError, EnergyPlusSetupError, InputError

_STOP = object()  # command telling the worker to end the run


def batch_module() -> Any:
    """The optional C extension :mod:`vavlab.energyplus._batch` (one call for all of a zone
    step's reads, one for its writes), or None where it is not built (an editable install, no
    C compiler, ``VAVLAB_PURE_PYTHON=1``): then every value goes through its own ctypes call."""
    try:
        from vavlab.energyplus import _batch  # type: ignore[attr-defined]
    except ImportError:
        return None
    return _batch


def function_address(fn: Any) -> int:
    """The address of a ctypes foreign function (for :mod:`vavlab.energyplus._batch`)."""
    address = ctypes.cast(fn, ctypes.c_void_p).value
    if not address:
        raise EnergyPlusSetupError(f"no address for the EnergyPlus API function {fn!r}")
    return int(address)


class AdvanceCommand(NamedTuple):
    """Command telling the worker to run a controller itself until a condition holds.

    ``flat``: the controller returns the flat actuator list of :func:`flat_supply_vector`
    instead of one :class:`ZoneSupply` per zone.
    """

    controller: Callable[[ZoneStepState], Any]
    until: Callable[[ZoneStepState], bool] | None
    steps: int | None
    flat: bool = False


class CpuPin:
    """Keep the caller's thread and EnergyPlus's worker on one CPU during an episode.

    On a VM, waking a thread on an idle vCPU costs ~0.1 ms, twice per :meth:`step`; with
    both threads on one CPU the hand-off is a local context switch (measured: step-by-step
    overhead 3x lower). The caller thread's affinity is restored when the episode ends;
    threads it creates meanwhile inherit the single CPU, hence opt-in (Linux only).
    """

    def __init__(self) -> None:
        self.tid = threading.get_native_id()
        self.saved = os.sched_getaffinity(self.tid)
        try:
            cpu = int(ctypes.CDLL(None).sched_getcpu())
        except (AttributeError, OSError):
            cpu = -1
        self.cpu = cpu if cpu in self.saved else min(self.saved)
        os.sched_setaffinity(self.tid, {self.cpu})

    def pin_current_thread(self) -> None:
        os.sched_setaffinity(0, {self.cpu})

    def restore(self) -> None:
        try:
            os.sched_setaffinity(self.tid, self.saved)
        except OSError:  # the caller's thread has ended
            pass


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
        raise InputError(
            f"supply has {len(supply)} entries, expected {n} (one per zone, in the order "
            f"{tuple(zones)}; use None for a zone without supply)"
        )
    for i, s in enumerate(supply):
        if s is None:
            out += (0.0, float(zone_temperature[i]), float(zone_humidity_ratio[i]))
            continue
        m, t, w = float(s.mass_flow), float(s.temperature), float(s.humidity_ratio)
        if m > 0.0 and w >= 0.0 and math.isfinite(m) and math.isfinite(t) and math.isfinite(w):
            out += (m, t, w)  # the common case, checked without building the error tables
            continue
        for field, value in (("mass_flow", m), ("temperature", t), ("humidity_ratio", w)):
            if not math.isfinite(value):
                raise InputError(f"supply to zone {zones[i]!r}: {field} = {value} is not finite; give a finite number")
        if m < 0.0:
            raise InputError(f"supply to zone {zones[i]!r}: mass_flow = {m} kg/s is negative; expected >= 0")
        if w < 0.0:
            raise InputError(f"supply to zone {zones[i]!r}: humidity_ratio = {w} kg/kg is negative; expected >= 0")
        if m == 0.0:
            t, w = float(zone_temperature[i]), float(zone_humidity_ratio[i])
        out += (m, t, w)
    return out


def flat_supply_vector(
    values: list[float],
    zones: Sequence[str],
    zone_temperature: Sequence[float],
    zone_humidity_ratio: Sequence[float],
) -> list[float]:
    """Check a supply given as the flat actuator list of :func:`supply_vector`.

    The same checks and the same result as :func:`supply_vector` of the
    :class:`ZoneSupply` objects ``ZoneSupply(values[3i], values[3i+1], values[3i+2])``,
    without building them (the closed loop's per-zone-step path).

    Parameters
    ----------
    values : list of float
        ``[m_1, T_1, w_1, m_2, ...]``: mass flow [kg/s], temperature [°C], humidity ratio
        [kg/kg] per zone, in ``zones`` order.
    zones, zone_temperature, zone_humidity_ratio
        As for :func:`supply_vector`.

    Returns
    -------
    list of float
        ``values`` itself when every zone has a finite, positive flow and a finite state;
        otherwise a copy in which each zone without flow has the zone's own state.

    Raises
    ------
    ValueError
        Wrong length, a non-finite value, a negative flow or humidity ratio.
    """
    n = len(zones)
    if len(values) != 3 * n:
        raise InputError(
            f"flat supply has {len(values)} values, expected {3 * n} (flow, temperature and "
            f"humidity ratio of each zone, in the order {tuple(zones)})"
        )
    out = values
    for i in range(n):
        m, t, w = values[3 * i], values[3 * i + 1], values[3 * i + 2]
        if m > 0.0 and w >= 0.0 and math.isfinite(m) and math.isfinite(t) and math.isfinite(w):
            continue  # the common case with flow
        if m == 0.0 and w >= 0.0 and math.isfinite(t) and math.isfinite(w):
            # no flow (the fan is off): the zone's own state, as supply_vector gives it
            if out is values:
                out = list(values)
            out[3 * i + 1] = float(zone_temperature[i])
            out[3 * i + 2] = float(zone_humidity_ratio[i])
            continue
        # a bad value: supply_vector's checks raise its error for this zone
        supply_vector(
            [ZoneSupply(values[3 * j], values[3 * j + 1], values[3 * j + 2]) for j in range(n)],
            zones,
            zone_temperature,
            zone_humidity_ratio,
        )
        raise AssertionError("unreachable: supply_vector accepted a value flat_supply_vector rejects")
    return out


class EpisodeSetup:
    """Inputs of a co-simulation, shared by all its episodes (read-only)."""

    def __init__(
        self,
        idf: str | PathLike[str],
        epw: str | PathLike[str],
        out_dir: str | PathLike[str],
        zones: Sequence[str] | None,
        ideal_loads: Mapping[str, str] | None,
        extra_variables: Sequence[tuple[str, str]],
        quiet: bool,
        pin: bool,
        naming: Callable[[str], str],
    ) -> None:
        self.idf, self.epw, self.out_dir = prepare_run(idf, epw, out_dir)
        self.requested_zones = None if zones is None else tuple(str(z) for z in zones)
        self.ideal_loads = {str(k).upper(): str(v) for k, v in (ideal_loads or {}).items()}
        self.extra_variables = tuple((str(n), str(k)) for n, k in extra_variables)
        self.quiet = quiet
        if pin and not hasattr(os, "sched_setaffinity"):
            raise ConfigError("pin_cpu=True needs os.sched_setaffinity (Linux); use pin_cpu=False")
        self.pin = bool(pin)
        self.naming: Callable[[str], str] = naming  # zone -> default ideal-loads name


class Episode:
    """One EnergyPlus run: its state, handles, callback and the hand-off with the caller.

    Kept separate from :class:`CoSimulation` so that the worker thread holds no reference
    to the driver (the driver can then be garbage-collected and close the run).
    """

    def __init__(self, setup: EpisodeSetup) -> None:
        self.setup = setup
        self.state = State()
        self.error: BaseException | None = None
        self.stopping = False  # set by the callback: EnergyPlus is being stopped
        self.stop_requested = False  # set by the caller: stop at the next callback
        self.finished = False  # energyplus() has returned
        self.exit_code: int | None = None
        self.ready = False
        # controller called in EnergyPlus's thread (run(), advance()), and when to hand back
        self.controller: Callable[[ZoneStepState], Any] | None = None
        self.until: Callable[[ZoneStepState], bool] | None = None
        self.remaining: int | None = None
        self.flat = False  # the controller returns flat actuator lists (flat_supply_vector)
        # hand-off: the worker releases to_caller and waits on to_worker, and vice versa
        self.to_caller = threading.Lock()
        self.to_caller.acquire()
        self.to_worker = threading.Lock()
        self.to_worker.acquire()
        self.msg: ZoneStepState | None = None
        self.cmd: object = None
        self.thread: threading.Thread | None = None
        self.running_here = False
        self.pin: CpuPin | None = None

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
        if self.setup.pin:
            self.pin = CpuPin()
        self.thread = threading.Thread(target=self._worker, name="vavlab-energyplus", daemon=True)
        self.thread.start()

    def _args(self) -> list[str]:
        s = self.setup
        return energyplus_args(s.idf, s.epw, s.out_dir)

    def _worker(self) -> None:
        try:
            if self.pin is not None:
                self.pin.pin_current_thread()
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
        if self.pin is not None:
            self.pin.restore()
            self.pin = None
        if self.thread is None and not self.finished and not self.running_here:
            self.state.delete()  # never started
            self.finished = True
        # running in the caller's thread (close() from inside run()'s controller): the
        # callback stops EnergyPlus at its next call and run() cleans up

    # ----- the EnergyPlus callback (EnergyPlus's thread) -------------------------------
    def _on_zone_step(self, _ptr: object) -> None:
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
                self._apply_values([v for i in range(self.n) for v in (0.0, 20.0, 0.008)])
                return
            obs: Any = self._observe()
            values: Any
            if self.controller is not None and self._handoff_due(obs):
                self.controller = None
            if self.controller is not None:
                values = self._checked(self.controller(obs), obs)
            else:
                self.msg = obs
                self.to_caller.release()
                self.to_worker.acquire()
                values = self.cmd
                if values is _STOP:
                    self._halt()
                    return
                if isinstance(values, AdvanceCommand):
                    self.controller, self.until, self.remaining, self.flat = values
                    values = self._checked(values.controller(obs), obs)
            self._apply_values(values)
        except BaseException as exc:  # noqa: BLE001 - must not cross into C
            if self.error is None:
                self.error = exc
            self._halt()

    def _checked(self, supply: Any, obs: Any) -> list[float]:
        """The advancing controller's supply, checked and flattened to actuator values."""
        if self.flat:
            return flat_supply_vector(supply, self.zones, obs.zone_temperature, obs.zone_humidity_ratio)
        return supply_vector(supply, self.zones, obs.zone_temperature, obs.zone_humidity_ratio)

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
        data = st.api_data()
        zones = select_zones(st, data, setup.ideal_loads, setup.naming, setup.requested_zones, setup.idf)
        act = actuator_handles(st, data, zones, setup.ideal_loads, setup.naming)
        out_vars = [(e.name, e.key) for e in data if e.what == "OutputVariable"]

        def var_handle(name: str, key: str) -> int:
            return variable_handle(st, out_vars, name, key)

        self.zones = zones
        self.n = len(zones)
        self.geometry = zone_geometry(st, zones)
        self.steps_per_hour = st.num_time_steps_in_hour()
        self.timestep_s = 3600.0 / self.steps_per_hour
        self.h_zone_t = [var_handle(ZONE_VARIABLES[0], z) for z in zones]
        self.h_zone_w = [var_handle(ZONE_VARIABLES[1], z) for z in zones]
        self.h_out = [var_handle(n, k) for n, k in OUTDOOR_VARIABLES]
        self.h_extra = [(nk, var_handle(*nk)) for nk in setup.extra_variables]
        self.h_all = self.h_zone_t + self.h_zone_w + self.h_out + [h for _, h in self.h_extra]
        first_extra = 2 * len(zones) + len(self.h_out)
        self.extra_index = [(first_extra + j, nk) for j, (nk, _) in enumerate(self.h_extra)]
        self.h_act = act
        self.last_set = [math.nan] * len(act)  # values written, to skip unchanged ones
        self.date: tuple[int, int, int, bool, bool] | None = None
        self.lib_ptr = (st.lib, st.ptr)
        lib = st.lib
        self.batch = batch_module()
        if self.batch is not None:
            self.fn_get = function_address(lib.getVariableValue)
            self.fn_put = function_address(lib.setActuatorValue)
            self.fn_clock = [function_address(lib.hour), function_address(lib.zoneTimeStepNum)]
        self.ready = True

    def _observe(self) -> ZoneStepState:
        lib, s = self.lib_ptr
        batch = self.batch
        if batch is not None:
            hour, step = batch.ints(s, self.fn_clock)
        else:
            hour = lib.hour(s)
            step = lib.zoneTimeStepNum(s)
        if self.date is None or (hour == 0 and step == 1):
            # date, day type and warm-up only change at the start of a day; write every
            # actuator again then, in case a new environment has reset them
            self.last_set = [math.nan] * len(self.h_act)
            self.date = (
                lib.month(s),
                lib.dayOfMonth(s),
                lib.dayOfWeek(s),
                lib.holidayIndex(s) > 0,
                lib.warmupFlag(s) != 0,
            )
        month, day, dow, holiday, warmup = self.date
        # all values in one pass: zone T (n), zone w (n), outdoor (3), extras
        if batch is not None:
            vals = batch.read(self.fn_get, s, self.h_all)
        else:
            get = lib.getVariableValue
            vals = [get(s, h) for h in self.h_all]
        n = self.n
        zone = np.array(vals[: 2 * n])
        extra = {nk: vals[j] for j, nk in self.extra_index} if self.extra_index else {}
        return ZoneStepState(
            self.zones,
            month,
            day,
            hour + step / self.steps_per_hour,
            dow,
            holiday,
            warmup,
            self.timestep_s,
            zone[:n],
            zone[n:],
            vals[2 * n],
            vals[2 * n + 1],
            vals[2 * n + 2],
            extra,
        )

    def _apply_values(self, values: list[float]) -> None:
        lib, s = self.lib_ptr
        last = self.last_set
        h = self.h_act
        handles: list[int] = []  # the actuators to write, in order, and their values
        new: list[float] = []
        for j in range(0, len(h), 3):
            m = values[j]
            if m != last[j]:
                handles.append(h[j])
                new.append(m)
                prev_flow = last[j]
                last[j] = m
            else:
                prev_flow = m
            # with no flow the supply state is irrelevant: write it only when there is
            # flow, or once when the flow drops to zero (so reports show a sane value)
            if m > 0.0 or prev_flow != 0.0:
                for k in (j + 1, j + 2):
                    if values[k] != last[k]:
                        handles.append(h[k])
                        new.append(values[k])
                        last[k] = values[k]
        if not handles:
            return
        if self.batch is not None:
            self.batch.write(self.fn_put, s, handles, new)
        else:
            put = lib.setActuatorValue
            for i in range(len(handles)):
                put(s, handles[i], new[i])
