"""Hybrid supervisory control: ASHRAE 2006 fan and VAV logic, AHU actions from a policy.

The paper's DRL agent (and the rules extracted from it) set three AHU actions every 30 min
during HVAC operating hours: the economizer (outdoor air) damper position, the cooling valve
position and the chilled-water supply temperature (SWT) setpoint; the supply fan and the VAV
boxes keep following ASHRAE 2006 (Table 2). :class:`HybridController` runs the A2006
controller at every HVAC step and replaces those three commands while an action is held.

Action conventions (physical units):

- ``swt`` [°C], 4–15;
- ``damper`` [-], from the design minimum-outdoor-air position to 1 (the action's bound,
  :func:`vavlab.hvac.sizing.design_min_oa_position`: the position at which the mixing box
  passes the 62.1 V_ot at the fan nominal flow). The *applied* position is never below the
  ventilation floor :func:`ventilation_floor`: the position at which the mixing box passes V_ot
  at the supply flow of the previous HVAC step (the OA fraction of the box depends on the
  positions only, so at part flow the design position alone passes proportionally less than
  V_ot; a floor fixed at the design position under-ventilated 99.7 % of occupied July time).
  This is a feed-forward form of the minimum-OA control of A2006 and G36, not A2006's
  minimum-OA PI output: that loop winds up to 1 overnight (fan off, no OA flow) and would
  force 100 % OA at every morning start whatever the supervisor commands. A2006 alone keeps the
  library's behaviour (PI minimum-OA loop, ``max(y_oa_T, y_min_oa)``);
- ``valve`` [-], 0–1, applied in 0.1 increments (rounded to the nearest tenth).
Outside HVAC operating hours (the A2006 schedule: 06:00–19:00 weekdays), during EnergyPlus
warm-up and whenever the fan is off, the A2006 commands apply unchanged: the expert schedule,
exactly as in the gymnasium environment.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import Controller, ControlObservation
from vavlab.control.schedule import StudySchedule
from vavlab.hvac.chiller import X_RANGE
from vavlab.hvac.mixing import MixingBox, size_mixing_box
from vavlab.hvac.sizing import RHO_AIR, design_min_oa_position
from vavlab.hvac.types import PlantCommands, PlantDesign

#: Names of the three supervisory actions, in array order.
ACTION_NAMES = ("swt", "damper", "valve")


def min_oa_damper_position(design: PlantDesign) -> float:
    """Lower bound of the damper action: the design minimum-OA position [-]
    (:func:`vavlab.hvac.sizing.design_min_oa_position`, the position at which the mixing box
    passes V_ot at the fan nominal flow); the hybrid controller floors the applied position
    at the same value."""
    return design_min_oa_position(design)


class VentilationFloor:
    """Lowest OA damper position that passes the 62.1 outdoor air V_ot at a supply flow.

    The mixing box is the plant's (:func:`vavlab.hvac.mixing.size_mixing_box` at the fan
    nominal flow), with the return damper at 1 − y as the supervisor couples them. Its OA
    fraction depends on the positions only, so the OA flow at supply flow V and position y is
    f(y)·V, and the floor is f⁻¹(min(V_ot / V, f(1))). The inverse is tabulated once (f rises
    strictly with y; 2001 points, linear interpolation: position error < 1e-4).

    Parameters
    ----------
    design : PlantDesign
        Gives V_ot (``oa_design_total`` [m³/s]) and the fan nominal flow [kg/s].
    """

    def __init__(self, design: PlantDesign) -> None:
        v_nom = design.fan_nominal_mass_flow / RHO_AIR
        box: MixingBox = size_mixing_box(v_nom)
        self.y = np.linspace(0.0, 1.0, 2001)
        self.fraction = np.array([box.split(float(y), 1.0 - float(y))[0] for y in self.y])
        self.v_ot = float(design.oa_design_total)
        self.v_nominal = float(v_nom)
        #: The design minimum-OA position (V_ot at the fan nominal flow) [-].
        self.design_position = min_oa_damper_position(design)

    def __call__(self, supply_volume_flow: float) -> float:
        """Floor [-] at ``supply_volume_flow`` [m³/s]; the design position below 5 % of the
        nominal flow (fan starting or off: no flow to measure yet)."""
        v = float(supply_volume_flow)
        if not v > 0.05 * self.v_nominal:
            return self.design_position
        frac = min(self.v_ot / v, float(self.fraction[-1]))
        return float(np.interp(frac, self.fraction, self.y))


@dataclass(frozen=True)
class SupervisoryActionSpace:
    """Bounds of the three supervisory actions (SWT [°C], OA damper [-], cooling valve [-]).

    The one definition used by the gymnasium environment, the DRL policy, rule extraction and
    this controller. The SWT bounds are the chiller curves' leaving-water range
    (:data:`vavlab.hvac.chiller.X_RANGE`, 4–15 °C).

    Attributes
    ----------
    swt_low, swt_high : float
        Chilled-water supply temperature setpoint bounds [°C].
    min_oa_damper : float
        Lowest damper action [-] (:func:`min_oa_damper_position` of the plant design).
    valve_step : float
        The valve is applied in multiples of this step [-].
    """

    swt_low: float = X_RANGE[0]
    swt_high: float = X_RANGE[1]
    min_oa_damper: float = 0.0
    valve_step: float = 0.1

    @classmethod
    def for_design(cls, design: PlantDesign | None) -> SupervisoryActionSpace:
        """The space of a plant ``design`` (None: damper down to 0; the A2006 min-OA loop still holds)."""
        return cls(min_oa_damper=min_oa_damper_position(design) if design is not None else 0.0)

    @property
    def low(self) -> np.ndarray:
        """Lower bounds, float32 (SWT, damper, valve)."""
        return np.array([self.swt_low, self.min_oa_damper, 0.0], dtype=np.float32)

    @property
    def high(self) -> np.ndarray:
        """Upper bounds, float32 (SWT, damper, valve)."""
        return np.array([self.swt_high, 1.0, 1.0], dtype=np.float32)

    def bounds(self) -> dict[str, tuple[float, float, float | None]]:
        """Action name -> (low, high, step or None)."""
        return {
            "swt": (self.swt_low, self.swt_high, None),
            "damper": (self.min_oa_damper, 1.0, None),
            "valve": (0.0, 1.0, self.valve_step),
        }

    def quantize_valve(self, valve: float) -> float:
        """Valve position rounded to the nearest multiple of :attr:`valve_step` [-]."""
        return quantize_valve(valve, self.valve_step)


#: The default space's SWT bounds and valve step (module-level shorthands).
SWT_RANGE = (SupervisoryActionSpace.swt_low, SupervisoryActionSpace.swt_high)
VALVE_STEP = SupervisoryActionSpace.valve_step


@dataclass(frozen=True)
class SupervisoryAction:
    """One held supervisory action (physical units, already within range)."""

    swt: float
    damper: float
    valve: float

    def as_array(self) -> np.ndarray:
        return np.array([self.swt, self.damper, self.valve])


def quantize_valve(valve: float, step: float = VALVE_STEP) -> float:
    """Valve position rounded to the nearest multiple of ``step`` [-]."""
    return float(np.clip(np.round(valve / step) * step, 0.0, 1.0))


class HybridController(Controller):
    """A2006 for fan and boxes; OA damper, cooling valve and SWT from a supervisory action.

    Parameters
    ----------
    base : ASHRAE2006Controller, optional
        The low-level controller (default: A2006 with its defaults).
    policy : callable, optional
        ``policy(controller, obs) -> SupervisoryAction`` called every ``control_step_s`` of
        operating time (fan on); used for deployment of learned or extracted controllers.
        Without a policy, actions are set from outside with :meth:`hold`.
    control_step_s : float
        Control step of the policy [s] (30 min in the paper).
    name : str
        Name in tables and file names.
    """

    def __init__(
        self,
        base: ASHRAE2006Controller | None = None,
        # Any: subclasses pass policies typed with themselves (e.g. DRLController)
        policy: Callable[[Any, ControlObservation], SupervisoryAction] | None = None,
        control_step_s: float = 1800.0,
        name: str = "hybrid",
    ) -> None:
        if control_step_s <= 0:
            raise ValueError(f"control_step_s must be > 0 s, got {control_step_s}")
        self.base = base if base is not None else ASHRAE2006Controller()
        self.policy = policy
        self.control_step_s = float(control_step_s)
        self.name = name
        self.action: SupervisoryAction | None = None
        #: Decision log of the policy (one dict per call outside warm-up), see :meth:`decision_table`.
        self.decisions: list[dict] = []
        self.log_decisions = True
        #: The policy may store the observation vector it acted on here (logged with the decision).
        self.last_observation: np.ndarray | None = None
        self._since_action = 0.0
        self._last_applied: tuple[float, float, float] = (float("nan"),) * 3

    def reset(self, design: PlantDesign, dt: float) -> None:
        self.base.reset(design, dt)
        self.design = design
        #: Floor of the applied OA damper position: V_ot at the last supply flow (:class:`VentilationFloor`).
        self.ventilation_floor = VentilationFloor(design)
        self.action = None
        self.decisions = []
        self.last_observation = None
        self._since_action = float("inf")
        self._last_applied = (float("nan"),) * 3

    @property
    def schedule(self) -> StudySchedule:  # type: ignore[override]
        """The base controller's schedule (the hybrid acts only when it says HVAC is available)."""
        return self.base.schedule

    def decision_table(self, names: list[str] | None = None):
        """The policy's decisions as a DataFrame: time, the observation vector, the action.

        Parameters
        ----------
        names : list of str, optional
            Column names of the observation vector entries, as many as the logged vectors hold
            (:func:`vavlab.env.observation.decision_table` picks them by the vectors' length);
            ValueError on a count that differs.
        """
        import pandas as pd

        rows = []
        for d in self.decisions:
            row = {k: v for k, v in d.items() if k != "observation"}
            vec = d.get("observation")
            if vec is not None:
                labels = names or [f"obs_{i}" for i in range(len(vec))]
                if len(labels) != len(vec):
                    raise ValueError(
                        f"{len(labels)} observation names for vectors of {len(vec)} values. Fix: name them "
                        "with vavlab.env.observation.decision_table(controller, design) (the names of the "
                        "variant of that length)"
                    )
                row.update({label: float(v) for label, v in zip(labels, vec)})
            rows.append(row)
        return pd.DataFrame(rows)

    def hold(self, action: SupervisoryAction | None) -> None:
        """Hold ``action`` from the next step on (None: plain A2006)."""
        self.action = action

    def operating(self, obs: ControlObservation) -> bool:
        """True at HVAC operating instants (schedule available, not warm-up): where actions apply."""
        return (not obs.warmup) and self.base.schedule.hvac_available(obs.hour, obs.day_of_week, obs.holiday)

    def predict(self, obs: ControlObservation) -> PlantCommands:
        cmd = self.base.predict(obs)
        if not (cmd.fan_on and self.operating(obs)):
            # Expert schedule (as in the environment): A2006 alone outside operating hours and
            # during warm-up (e.g. a night or optimal-start run); the next operating step starts a
            # new control step, where a policy decides anew.
            self._since_action = float("inf")
            self._last_applied = (cmd.chw_supply_setpoint, cmd.oa_damper, cmd.cooling_valve)
            return cmd
        if self.policy is not None and self._since_action >= self.control_step_s - 1e-9:
            self.action = self.policy(self, obs)
            self._since_action = 0.0
            if self.log_decisions:
                self.decisions.append(
                    {
                        "month": obs.month,
                        "day": obs.day,
                        "hour": obs.hour,
                        "day_of_week": obs.day_of_week,
                        "swt": self.action.swt,
                        "damper": self.action.damper,
                        "valve": self.action.valve,
                        "observation": self.last_observation,
                    }
                )
        self._since_action += obs.dt
        if self.action is not None:
            floor = self.ventilation_floor(obs.plant.supply_air_volume_flow if obs.plant is not None else 0.0)
            oa = float(min(max(self.action.damper, floor), 1.0))
            cmd.oa_damper = oa
            cmd.return_damper = 1.0 - oa
            cmd.cooling_valve = quantize_valve(self.action.valve)
            cmd.chw_supply_setpoint = float(np.clip(self.action.swt, *SWT_RANGE))
        self._last_applied = (cmd.chw_supply_setpoint, cmd.oa_damper, cmd.cooling_valve)
        return cmd

    @property
    def applied(self) -> tuple[float, float, float]:
        """(SWT setpoint, OA damper, cooling valve) applied at the last step."""
        return self._last_applied

    def info(self) -> dict[str, float]:
        out = {f"a2006_{k}": v for k, v in self.base.info().items()}
        if self.action is not None:
            out.update(action_swt=self.action.swt, action_damper=self.action.damper, action_valve=self.action.valve)
        return out
