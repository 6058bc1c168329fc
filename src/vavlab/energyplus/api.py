"""A small ctypes binding to the EnergyPlus 25.2 C API (``libenergyplusapi.so``).

Only what vavlab needs is bound: state life cycle (``state.h``), running and callbacks
(``runtime.h``), data exchange (``datatransfer.h``). The prototypes follow the C headers in
``payload/include/EnergyPlus/api/``. The library is loaded once per process.

Notes measured on EnergyPlus 25.2 (see the project's system notes, §4):

- States are created with ``stateNewPython``: with plain ``stateNew`` the plugin manager
  finalises the host interpreter and ``stateDelete`` segfaults.
- Callbacks are called on the thread that called :meth:`State.run`. A Python exception
  cannot cross the C boundary: callers catch everything inside their callback and call
  :meth:`State.stop`.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Callable, Sequence
from ctypes import POINTER, c_char_p, c_double, c_int, c_uint, c_void_p
from dataclasses import dataclass
from os import PathLike

from vavlab.energyplus.install import library_path
from vavlab.errors import CallOrderError

#: C type of every calling-point callback: ``void (*f)(EnergyPlusState)``.
CALLBACK = ctypes.CFUNCTYPE(None, c_void_p)

#: ``kindOfSim()`` values (datatransfer.h).
KIND_DESIGN_DAY = 1
KIND_DESIGN_RUN_PERIOD = 2
KIND_RUN_PERIOD_WEATHER = 3
KIND_HVAC_SIZE_DESIGN_DAY = 4
KIND_HVAC_SIZE_RUN_PERIOD = 5
KIND_READ_ALL_WEATHER = 6


class _APIDataEntry(ctypes.Structure):
    _fields_ = [
        ("what", c_char_p),
        ("name", c_char_p),
        ("key", c_char_p),
        ("type", c_char_p),
        ("unit", c_char_p),
    ]


@dataclass(frozen=True)
class APIDataEntry:
    """One data-exchange point of a running model (``getAPIData``).

    Attributes
    ----------
    what : str
        ``Actuator``, ``InternalVariable``, ``OutputVariable``, ``OutputMeter``, ...
    name : str
        Variable name, or the actuator's component type.
    key : str
        Instance key (zone, object name, ``Environment``); empty for meters.
    type : str
        Actuator control type; empty otherwise.
    unit : str
        Unit string as EnergyPlus reports it.
    """

    what: str
    name: str
    key: str
    type: str
    unit: str


# name -> (restype, argtypes); EnergyPlusState is an opaque pointer.
_S = c_void_p
_PROTOTYPES: dict[str, tuple[object, list[object]]] = {
    # state.h
    "stateNewPython": (c_void_p, []),
    "stateReset": (None, [_S]),
    "stateDelete": (None, [_S]),
    # runtime.h
    "energyplus": (c_int, [_S, c_int, POINTER(c_char_p)]),
    "stopSimulation": (None, [_S]),
    "setConsoleOutputState": (None, [_S, c_int]),
    "callbackBeginNewEnvironment": (None, [_S, CALLBACK]),
    "callbackAfterNewEnvironmentWarmupComplete": (None, [_S, CALLBACK]),
    "callbackBeginZoneTimeStepAfterInitHeatBalance": (None, [_S, CALLBACK]),
    "callbackBeginTimeStepBeforePredictor": (None, [_S, CALLBACK]),
    "callbackAfterPredictorAfterHVACManagers": (None, [_S, CALLBACK]),
    "callbackEndOfZoneTimeStepAfterZoneReporting": (None, [_S, CALLBACK]),
    # datatransfer.h
    "listAllAPIDataCSV": (c_void_p, [_S]),
    "getAPIData": (POINTER(_APIDataEntry), [_S, POINTER(c_uint)]),
    "freeAPIData": (None, [POINTER(_APIDataEntry), c_uint]),
    "getObjectNames": (POINTER(c_char_p), [_S, c_char_p, POINTER(c_uint)]),
    "freeObjectNames": (None, [POINTER(c_char_p), c_uint]),
    "apiDataFullyReady": (c_int, [_S]),
    "apiErrorFlag": (c_int, [_S]),
    "resetErrorFlag": (None, [_S]),
    "requestVariable": (None, [_S, c_char_p, c_char_p]),
    "getVariableHandle": (c_int, [_S, c_char_p, c_char_p]),
    "getVariableValue": (c_double, [_S, c_int]),
    "getMeterHandle": (c_int, [_S, c_char_p]),
    "getMeterValue": (c_double, [_S, c_int]),
    "getInternalVariableHandle": (c_int, [_S, c_char_p, c_char_p]),
    "getInternalVariableValue": (c_double, [_S, c_int]),
    "getActuatorHandle": (c_int, [_S, c_char_p, c_char_p, c_char_p]),
    "setActuatorValue": (None, [_S, c_int, c_double]),
    "getActuatorValue": (c_double, [_S, c_int]),
    "resetActuator": (None, [_S, c_int]),
    "warmupFlag": (c_int, [_S]),
    "kindOfSim": (c_int, [_S]),
    "currentEnvironmentNum": (c_int, [_S]),
    "year": (c_int, [_S]),
    "month": (c_int, [_S]),
    "dayOfMonth": (c_int, [_S]),
    "dayOfWeek": (c_int, [_S]),
    "dayOfYear": (c_int, [_S]),
    "hour": (c_int, [_S]),
    "zoneTimeStepNum": (c_int, [_S]),
    "numTimeStepsInHour": (c_int, [_S]),
    "zoneTimeStep": (c_double, [_S]),
    "systemTimeStep": (c_double, [_S]),
    "holidayIndex": (c_int, [_S]),
    "daylightSavingsTimeIndicator": (c_int, [_S]),
    "currentSimTime": (c_double, [_S]),
}

_lib: ctypes.CDLL | None = None
_lib_lock = threading.Lock()


def library() -> ctypes.CDLL:
    """The EnergyPlus API library with its prototypes declared (loaded once per process).

    Returns
    -------
    ctypes.CDLL
        Calls through it release the GIL, so an EnergyPlus run in one thread does not
        block Python code in another.
    """
    global _lib
    with _lib_lock:
        if _lib is None:
            path = library_path()
            lib = ctypes.CDLL(str(path))
            for name, (restype, argtypes) in _PROTOTYPES.items():
                fn = getattr(lib, name)
                fn.restype = restype
                fn.argtypes = argtypes
            _lib = lib
        return _lib


def _b(text: str) -> bytes:
    return text.encode("utf-8")


def _s(raw: bytes | None) -> str:
    return "" if raw is None else raw.decode("utf-8", errors="replace")


class State:
    """One EnergyPlus simulation state (``EnergyPlusState``) and the calls made on it.

    A state runs one simulation. Create a new one per run; :meth:`delete` it when the run
    has returned. Callback objects registered here are kept alive until deletion.

    Attributes
    ----------
    lib : ctypes.CDLL
        The loaded API library (for callers that bind hot-loop functions locally).
    ptr : int
        The opaque state pointer, to pass as first argument to ``lib`` functions.
    """

    def __init__(self) -> None:
        self.lib = library()
        ptr = self.lib.stateNewPython()
        if not ptr:
            raise MemoryError("EnergyPlus stateNewPython() returned NULL")
        self.ptr: int | None = ptr
        self._callbacks: list[object] = []

    # ----- life cycle -------------------------------------------------------------------
    def _p(self) -> int:
        if self.ptr is None:
            raise CallOrderError("this EnergyPlus state has been deleted; create a new State")
        return self.ptr

    def delete(self) -> None:
        """Free the state (idempotent). Only call when no run is in progress on it."""
        if self.ptr is not None:
            self.lib.stateDelete(self.ptr)
            self.ptr = None
            self._callbacks.clear()

    def reset(self) -> None:
        """``stateReset``: clear the state so it can run another simulation."""
        self.lib.stateReset(self._p())
        self._callbacks.clear()

    def set_console_output(self, enabled: bool) -> None:
        """Turn EnergyPlus's progress printing to stdout on or off."""
        self.lib.setConsoleOutputState(self._p(), 1 if enabled else 0)

    def run(self, args: Sequence[str | PathLike[str]]) -> int:
        """Run ``energyplus`` with command-line ``args`` (without the program name).

        Parameters
        ----------
        args : sequence of str or path
            E.g. ``["-w", epw, "-d", out_dir, idf]``.

        Returns
        -------
        int
            EnergyPlus exit code (0 on success).
        """
        argv = [b"energyplus", *(_b(str(a)) for a in args)]
        arr = (c_char_p * len(argv))(*argv)
        return int(self.lib.energyplus(self._p(), len(argv), arr))

    def stop(self) -> None:
        """``stopSimulation``: end the run gracefully at the next opportunity."""
        self.lib.stopSimulation(self._p())

    # ----- callbacks --------------------------------------------------------------------
    def _register(self, c_name: str, fn: Callable[[int], None]) -> None:
        cb = CALLBACK(fn)
        self._callbacks.append(cb)  # a collected CFUNCTYPE object would crash EnergyPlus
        getattr(self.lib, c_name)(self._p(), cb)

    def on_begin_zone_timestep_after_init_heat_balance(self, fn: Callable[[int], None]) -> None:
        """Call ``fn(state_ptr)`` at the start of every zone time step, after heat balance init."""
        self._register("callbackBeginZoneTimeStepAfterInitHeatBalance", fn)

    def on_begin_timestep_before_predictor(self, fn: Callable[[int], None]) -> None:
        """Call ``fn(state_ptr)`` at the start of every HVAC step, before the zone predictor."""
        self._register("callbackBeginTimeStepBeforePredictor", fn)

    def on_after_predictor_after_hvac_managers(self, fn: Callable[[int], None]) -> None:
        """Call ``fn(state_ptr)`` after the zone predictor and the HVAC managers."""
        self._register("callbackAfterPredictorAfterHVACManagers", fn)

    # ----- inventory --------------------------------------------------------------------
    def list_all_api_data_csv(self) -> str:
        """``listAllAPIDataCSV``: the model's data-exchange points as CSV text.

        The C string is allocated with C++ ``new[]`` and the API has no matching free
        function; it is copied and left allocated (a few kB per call). Prefer
        :meth:`api_data`, whose memory is released through ``freeAPIData``.
        """
        raw = self.lib.listAllAPIDataCSV(self._p())
        return _s(ctypes.string_at(raw)) if raw else ""

    def api_data(self) -> list[APIDataEntry]:
        """``getAPIData``: the model's data-exchange points (memory freed with ``freeAPIData``)."""
        size = c_uint(0)
        arr = self.lib.getAPIData(self._p(), ctypes.byref(size))
        try:
            return [APIDataEntry(_s(e.what), _s(e.name), _s(e.key), _s(e.type), _s(e.unit)) for e in arr[: size.value]]
        finally:
            if arr:
                self.lib.freeAPIData(arr, size)

    def object_names(self, object_type: str) -> list[str]:
        """``getObjectNames``: names of the input objects of one type, as written in the input.

        Parameters
        ----------
        object_type : str
            Input-schema object type with its exact casing, e.g. ``"Zone"``.
        """
        size = c_uint(0)
        arr = self.lib.getObjectNames(self._p(), _b(object_type), ctypes.byref(size))
        try:
            return [_s(arr[i]) for i in range(size.value)]
        finally:
            if arr:
                self.lib.freeObjectNames(arr, size)

    def api_data_fully_ready(self) -> bool:
        """True once variable, actuator and internal-variable handles can be requested."""
        return bool(self.lib.apiDataFullyReady(self._p()))

    # ----- variables, internal variables, actuators ----------------------------------------
    def request_variable(self, name: str, key: str) -> None:
        """Ask EnergyPlus to compute output variable ``name`` for ``key``; call before run."""
        self.lib.requestVariable(self._p(), _b(name), _b(key))

    def variable_handle(self, name: str, key: str) -> int:
        """Handle of an output variable, -1 when the model has no such variable."""
        return int(self.lib.getVariableHandle(self._p(), _b(name), _b(key)))

    def internal_variable_handle(self, name: str, key: str) -> int:
        """Handle of an internal variable (e.g. ``Zone Floor Area``), -1 when unknown."""
        return int(self.lib.getInternalVariableHandle(self._p(), _b(name), _b(key)))

    def internal_variable_value(self, handle: int) -> float:
        """Value of an internal variable."""
        return float(self.lib.getInternalVariableValue(self._p(), handle))

    def actuator_handle(self, component_type: str, control_type: str, key: str) -> int:
        """Handle of an actuator, -1 when the model has none with these names."""
        return int(self.lib.getActuatorHandle(self._p(), _b(component_type), _b(control_type), _b(key)))

    def set_actuator(self, handle: int, value: float) -> None:
        """Override the actuated value until :meth:`reset_actuator`."""
        self.lib.setActuatorValue(self._p(), handle, float(value))

    def reset_actuator(self, handle: int) -> None:
        """Give control of the actuated value back to EnergyPlus."""
        self.lib.resetActuator(self._p(), handle)

    # ----- simulation clock -------------------------------------------------------------

    def kind_of_sim(self) -> int:
        """Environment kind: 1 design day, 3 weather-file run period, ... (``KIND_*``)."""
        return int(self.lib.kindOfSim(self._p()))

    def hour(self) -> int:
        """Hour of day at the start of the current hour, 0-23, standard time."""
        return int(self.lib.hour(self._p()))

    def zone_time_step_num(self) -> int:
        """Zone time step within the hour, 1..numTimeStepsInHour."""
        return int(self.lib.zoneTimeStepNum(self._p()))

    def num_time_steps_in_hour(self) -> int:
        """Zone time steps per hour (the ``Timestep`` object)."""
        return int(self.lib.numTimeStepsInHour(self._p()))

    def zone_time_step(self) -> float:
        """Zone time step [h]."""
        return float(self.lib.zoneTimeStep(self._p()))
