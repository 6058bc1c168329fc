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
  ventilation floor :class:`VentilationFloor`: the position at which the mixing box passes the
  62.1 requirement V_ot(t) of the zones' observed primary flows (the requirement the
  ventilation KPI and G36 use) at the supply flow of the previous HVAC step (the OA fraction of
  the box depends on the positions only, so at part flow the design position alone passes
  proportionally less; a floor fixed at the design position under-ventilated 99.7 % of
  occupied July time). It is the feed-forward of A2006's and G36's minimum-OA control without
  their PI trim (the supervisor's damper action replaces A2006's damper command);
- ``valve`` [-], 0–1, applied in 0.1 increments (rounded to the nearest tenth);
- ``zone_offset`` [K], only in the ``"extended"`` action set, −1 to +1 K by default:
  added to the base controller's occupied zone cooling setpoint (A2006 A.2 ``TCooOn``, 24 °C),
  which the VAV box cooling loops (A.8) track. The range is symmetric within the study's
  23–25 °C comfort band (23–25 °C moved setpoints, the band's edges): a negative offset
  pre-cools (e.g. ahead of a price peak), a positive one lets the zones float warmer; any
  range within −1…+1 K keeps the setpoint in the band. Comfort (the reward's ZAT term, the
  KPIs) stays measured against the fixed band and the fixed 24 °C setpoint, never against the
  moved one.

The action sets (:data:`ACTION_SETS`): ``"paper"`` (the paper's three actions, the default
everywhere), ``"extended"`` (the three and ``zone_offset``) and ``"g36"``. With ``"paper"`` the
controller behaves exactly as before the fourth action existed.

The ``"g36"`` set (:data:`G36_ACTION_NAMES`, :class:`G36Adjustment`) supervises Guideline 36
instead of replacing commands: the base is :class:`~vavlab.control.g36.Guideline36Controller`,
which keeps running the fan, the boxes, the economizer (with its high limit), the ventilation
floor, the heating and every mode, and the held action adjusts three of its own set points
(bounds independent of the building, symmetric about 0):

- ``sat_offset`` [K], ±2 K (:data:`SAT_OFFSET_RANGE`): added to G36's SAT setpoint reset (B.7)
  where G36 uses it, clamped to its 12–18 °C range. ±2 K is a third of that 6 K range: the
  supervisor shifts G36's reset (e.g. 14–18 °C at its mild end to 16–18 °C) rather than replacing
  it, and the clamp keeps the sum inside G36's own range;
- ``chw_offset`` [K], ±3 K (:data:`CHW_OFFSET_RANGE`): added to the chilled-water supply setpoint
  of the reset G36 shares with A2006 (6–10 °C over OAT 27–16 °C), clamped to the chiller
  curves' 4–15 °C (:data:`SWT_RANGE`); ±3 K takes the 6 °C pull-down value to 9 °C and the
  10 °C mild-weather value down to 7 °C, about the curve's own 4 K span, and is the default
  SWT residual scale of the ``"paper"`` set;
- ``zone_offset`` [K], ±1 K (:data:`ZONE_OFFSET_RANGE`, the comfort band as above): G36's
  ``cooling_setpoint_occupied``.

A zero action is G36's commands exactly (bit for bit), so a policy whose actor starts at the
Box's centre starts at G36 in every building and climate.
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
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.schedule import StudySchedule
from vavlab.errors import ConfigError, InputError
from vavlab.hvac.chiller import X_RANGE
from vavlab.hvac.mixing import OutdoorAirInverse, coupled_dampers
from vavlab.hvac.plant import measured_sat
from vavlab.hvac.sizing import RHO_AIR, design_min_oa_position
from vavlab.hvac.types import PlantCommands, PlantDesign
from vavlab.kpi.ventilation import VentilationDesign, anticipated_oa_requirement, zone_effectiveness

#: Names of the paper's three supervisory actions, in array order.
ACTION_NAMES = ("swt", "damper", "valve")
#: The extended action set: the three and the common zone cooling-setpoint offset [K].
EXTENDED_ACTION_NAMES = (*ACTION_NAMES, "zone_offset")
#: The G36 action set: adjustments of Guideline 36's own set points [K] (module doc).
G36_ACTION_NAMES = ("sat_offset", "chw_offset", "zone_offset")
#: Action sets by name (``actions="paper"|"extended"|"g36"`` in the environment, training, sweeps).
ACTION_SETS: dict[str, tuple[str, ...]] = {
    "paper": ACTION_NAMES,
    "extended": EXTENDED_ACTION_NAMES,
    "g36": G36_ACTION_NAMES,
}
#: The action sets a model's action count names when its record does not name the set (models
#: made before the ``"g36"`` set existed; it has 3 actions too, so it is never inferred).
ACTION_SETS_BY_LENGTH = ("paper", "extended")
#: Bounds of the G36 set's SAT setpoint offset [K] (module doc).
SAT_OFFSET_RANGE = (-2.0, 2.0)
#: Bounds of the G36 set's chilled-water supply setpoint offset [K] (module doc).
CHW_OFFSET_RANGE = (-3.0, 3.0)
#: Default bounds of the zone cooling-setpoint offset [K]: symmetric, the 24 °C setpoint moves
#: within the 23–25 °C band (down to pre-cool, up to float).
ZONE_OFFSET_RANGE = (-1.0, 1.0)
#: Largest offset magnitude that keeps the 24 °C setpoint inside the 23–25 °C band [K].
ZONE_OFFSET_LIMIT = 1.0


def check_actions(actions: str) -> str:
    """The action set name ``actions`` (``"paper"`` or ``"extended"``); ConfigError otherwise."""
    key = str(actions).strip().lower()
    if key not in ACTION_SETS:
        raise ConfigError(
            f"unknown action set '{actions}'. Fix: choose one of {', '.join(ACTION_SETS)}"
            " (paper: SWT, OA damper, cooling valve; extended: and the zone cooling-setpoint offset;"
            " g36: offsets of Guideline 36's SAT, chilled-water and zone cooling setpoints)"
        )
    return key


def actions_of_length(n: int) -> str:
    """The action set with ``n`` actions (a model's action shape, for a model whose record does not
    name its set): ``"paper"`` or ``"extended"`` (:data:`ACTION_SETS_BY_LENGTH`); ConfigError otherwise."""
    for name in ACTION_SETS_BY_LENGTH:
        if len(ACTION_SETS[name]) == n:
            return name
    sizes = ", ".join(f"{len(ACTION_SETS[k])} ({k})" for k in ACTION_SETS_BY_LENGTH)
    raise ConfigError(f"no action set has {n} actions; expected {sizes}")


def min_oa_damper_position(design: PlantDesign) -> float:
    """Lower bound of the damper action: the design minimum-OA position [-]
    (:func:`vavlab.hvac.sizing.design_min_oa_position`, the position at which the mixing box
    passes V_ot at the fan nominal flow); the hybrid controller floors the applied position
    at the same value."""
    return design_min_oa_position(design)


class VentilationFloor:
    """Lowest OA damper position that passes the 62.1 outdoor-air requirement at a supply flow.

    The requirement is the time-varying V_ot(t) = min(V_ou / E_v, V_ot,design) of the zones'
    observed primary flows (:meth:`requirement`, :func:`vavlab.kpi.ventilation.system_oa_requirement`:
    the one the ventilation KPI and Guideline 36 use), the position the inverse of the plant's
    mixing box with the return damper at 1 − y, as the supervisor couples them
    (:class:`vavlab.hvac.mixing.OutdoorAirInverse`, the feed-forward A2006 and G36 use too).

    Parameters
    ----------
    design : PlantDesign
        Gives V_ot,design (``oa_design_total`` [m³/s]), V_ou, the zones' floor areas (V_bz at the
        62.1 office rates) and the fan nominal flow [kg/s].
    """

    def __init__(self, design: PlantDesign) -> None:
        v_nom = design.fan_nominal_mass_flow / RHO_AIR
        self.inverse = OutdoorAirInverse(v_nom, coupled_dampers)
        self.ventilation = VentilationDesign.of(design)
        self.v_ot = float(design.oa_design_total)
        self.v_nominal = float(v_nom)
        #: The design minimum-OA position (V_ot at the fan nominal flow) [-].
        self.design_position = min_oa_damper_position(design)

    def requirement(self, obs: ControlObservation, zone_flow_setpoint: Any) -> float:
        """V_ot(t) [m³/s] from the zone primary flows (the larger requirement of the observed
        ones and of the box setpoints now commanded, :func:`vavlab.kpi.ventilation.anticipated_oa_requirement`)
        and the supply/zone temperatures; V_ot,design while no plant state is observed."""
        pl = obs.plant
        if pl is None:
            return self.v_ot
        vent = self.ventilation
        e_z = zone_effectiveness(measured_sat(pl), obs.zone_temperature)
        return anticipated_oa_requirement(
            vent.breathing_zone_oa,
            e_z.tolist(),
            pl.zone_volume_flow.tolist(),
            np.asarray(zone_flow_setpoint, dtype=float).tolist(),
            vent.uncorrected,
            vent.design_total,
        )

    def __call__(self, supply_volume_flow: float, requirement: float | None = None) -> float:
        """Floor [-] that passes ``requirement`` [m³/s] (default V_ot,design) at
        ``supply_volume_flow`` [m³/s]; below 5 % of the nominal flow (fan starting or off: no
        flow to measure yet) the position that passes it at the nominal flow."""
        return self.inverse(self.v_ot if requirement is None else requirement, supply_volume_flow)


@dataclass(frozen=True)
class SupervisoryActionSpace:
    """Bounds of the supervisory actions (SWT [°C], OA damper [-], cooling valve [-] and, with
    ``actions="extended"``, the zone cooling-setpoint offset [K]).

    The one definition used by the gymnasium environment, the DRL policy, rule extraction and
    this controller. The SWT bounds are the chiller curves' leaving-water range
    (:data:`vavlab.hvac.chiller.X_RANGE`, 4–15 °C). :attr:`names`, :attr:`low`, :attr:`high`
    and :meth:`bounds` list the actions of the set, in array order.

    Attributes
    ----------
    swt_low, swt_high : float
        Chilled-water supply temperature setpoint bounds [°C].
    min_oa_damper : float
        Lowest damper action [-] (:func:`min_oa_damper_position` of the plant design).
    valve_step : float
        The valve is applied in multiples of this step [-].
    actions : str
        The action set (:data:`ACTION_SETS`): ``"paper"`` (3 actions), ``"extended"`` (4) or
        ``"g36"`` (3 set-point offsets [K]: :data:`SAT_OFFSET_RANGE`, :data:`CHW_OFFSET_RANGE`
        and the zone offset's bounds; the other fields do not apply to it).
    zone_offset_low, zone_offset_high : float
        Bounds of the zone cooling-setpoint offset [K] (extended set only; default −1 to +1 K,
        :data:`ZONE_OFFSET_RANGE`); within ±:data:`ZONE_OFFSET_LIMIT` so that the 24 °C
        setpoint stays inside the 23–25 °C comfort band.
    """

    swt_low: float = X_RANGE[0]
    swt_high: float = X_RANGE[1]
    min_oa_damper: float = 0.0
    valve_step: float = 0.1
    actions: str = "paper"
    zone_offset_low: float = ZONE_OFFSET_RANGE[0]
    zone_offset_high: float = ZONE_OFFSET_RANGE[1]

    def __post_init__(self) -> None:
        object.__setattr__(self, "actions", check_actions(self.actions))
        lo, hi = float(self.zone_offset_low), float(self.zone_offset_high)
        if not (-ZONE_OFFSET_LIMIT <= lo < hi <= ZONE_OFFSET_LIMIT):
            raise ConfigError(
                f"zone offset bounds must satisfy -{ZONE_OFFSET_LIMIT} <= low < high <= {ZONE_OFFSET_LIMIT} K"
                f" (the 24 °C setpoint stays inside the 23–25 °C comfort band), got {lo} to {hi} K."
                " Fix: choose a range inside -1…+1 K, e.g. the default -1 to +1 K"
            )

    @classmethod
    def for_design(
        cls,
        design: PlantDesign | None,
        *,
        actions: str = "paper",
        zone_offset_range: tuple[float, float] = ZONE_OFFSET_RANGE,
    ) -> SupervisoryActionSpace:
        """The space of a plant ``design`` (None: damper down to 0; the A2006 min-OA loop still
        holds) for the action set ``actions``, the offset within ``zone_offset_range`` [K]."""
        return cls(
            min_oa_damper=min_oa_damper_position(design) if design is not None else 0.0,
            actions=actions,
            zone_offset_low=float(zone_offset_range[0]),
            zone_offset_high=float(zone_offset_range[1]),
        )

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the actions of this set, in array order."""
        return ACTION_SETS[self.actions]

    @property
    def low(self) -> np.ndarray:
        """Lower bounds, float32, in :attr:`names` order."""
        return np.array([b[0] for b in self.bounds().values()], dtype=np.float32)

    @property
    def high(self) -> np.ndarray:
        """Upper bounds, float32, in :attr:`names` order."""
        return np.array([b[1] for b in self.bounds().values()], dtype=np.float32)

    def bounds(self) -> dict[str, tuple[float, float, float | None]]:
        """Action name -> (low, high, step or None), in :attr:`names` order."""
        if self.actions == "g36":
            return {
                "sat_offset": (SAT_OFFSET_RANGE[0], SAT_OFFSET_RANGE[1], None),
                "chw_offset": (CHW_OFFSET_RANGE[0], CHW_OFFSET_RANGE[1], None),
                "zone_offset": (self.zone_offset_low, self.zone_offset_high, None),
            }
        out: dict[str, tuple[float, float, float | None]] = {
            "swt": (self.swt_low, self.swt_high, None),
            "damper": (self.min_oa_damper, 1.0, None),
            "valve": (0.0, 1.0, self.valve_step),
        }
        if "zone_offset" in self.names:
            out["zone_offset"] = (self.zone_offset_low, self.zone_offset_high, None)
        return out

    def to_array(self, action: HeldAction) -> np.ndarray:
        """``action``'s values in :attr:`names` order (physical units)."""
        return action.as_array(self.names)

    def from_array(self, values: np.ndarray) -> HeldAction:
        """The action of physical ``values`` in :attr:`names` order (valve rounded to its step;
        no other clipping; a :class:`G36Adjustment` for the ``"g36"`` set). InputError on a wrong
        length."""
        a = np.asarray(values, dtype=float).reshape(-1)
        if a.shape != (len(self.names),):
            raise InputError(f"expected {len(self.names)} action values ({', '.join(self.names)}), got shape {a.shape}")
        kw = {n: float(v) for n, v in zip(self.names, a)}
        if self.actions == "g36":
            return G36Adjustment(**kw)
        kw["valve"] = self.quantize_valve(kw["valve"])
        return SupervisoryAction(**kw)

    def quantize_valve(self, valve: float) -> float:
        """Valve position rounded to the nearest multiple of :attr:`valve_step` [-]."""
        return quantize_valve(valve, self.valve_step)


#: The default space's SWT bounds and valve step (module-level shorthands).
SWT_RANGE = (SupervisoryActionSpace.swt_low, SupervisoryActionSpace.swt_high)
VALVE_STEP = SupervisoryActionSpace.valve_step


@dataclass(frozen=True)
class SupervisoryAction:
    """One held supervisory action (physical units, already within range).

    ``zone_offset`` [K] is added to the occupied zone cooling setpoint of the base controller
    (0: the paper's three actions alone).
    """

    swt: float
    damper: float
    valve: float
    zone_offset: float = 0.0

    def as_array(self, names: tuple[str, ...] = ACTION_NAMES) -> np.ndarray:
        """The values of the actions ``names`` (default the paper's three), in that order."""
        return np.array([float(getattr(self, n)) for n in names])


@dataclass(frozen=True)
class G36Adjustment:
    """One held action of the ``"g36"`` set: offsets [K] of Guideline 36's SAT setpoint, its
    chilled-water supply setpoint and its occupied zone cooling setpoint (all 0: plain G36)."""

    sat_offset: float
    chw_offset: float
    zone_offset: float = 0.0

    def as_array(self, names: tuple[str, ...] = G36_ACTION_NAMES) -> np.ndarray:
        """The values of the actions ``names`` (default the set's three), in that order."""
        return np.array([float(getattr(self, n)) for n in names])


#: An action a :class:`HybridController` holds: one of the A2006 sets' or of the ``"g36"`` set.
HeldAction = SupervisoryAction | G36Adjustment


def quantize_valve(valve: float, step: float = VALVE_STEP) -> float:
    """Valve position rounded to the nearest multiple of ``step`` [-]."""
    return float(np.clip(np.round(valve / step) * step, 0.0, 1.0))


class HybridController(Controller):
    """A2006 for fan and boxes; OA damper, cooling valve and SWT from a supervisory action.

    With ``actions="g36"`` the base is Guideline 36 and a held :class:`G36Adjustment` moves its
    SAT, chilled-water and occupied zone cooling setpoints at operating instants (G36's
    ``sat_offset``, ``chw_offset``, ``cooling_setpoint_occupied``); every command stays G36's
    (module doc); outside operating instants and with no action held the offsets are 0: plain G36.

    A held action's ``zone_offset`` [K] moves the base controller's occupied zone cooling
    setpoint (``cooling_setpoint_occupied``, which the VAV cooling loops track) to the nominal
    value + offset at operating instants; outside them (and with no action held) the nominal
    setpoint applies. The nominal value is the base's setpoint at :meth:`reset`.

    Parameters
    ----------
    base : ASHRAE2006Controller or Guideline36Controller, optional
        The low-level controller (default: A2006 with its defaults; with ``actions="g36"``
        Guideline 36 with its defaults, and only a Guideline36Controller).
    policy : callable, optional
        ``policy(controller, obs) -> SupervisoryAction`` (a :class:`G36Adjustment` for the
        ``"g36"`` set) called every ``control_step_s`` of
        operating time (fan on); used for deployment of learned or extracted controllers.
        Without a policy, actions are set from outside with :meth:`hold`.
    control_step_s : float
        Control step of the policy [s] (30 min in the paper).
    name : str
        Name in tables and file names.
    actions : str
        The action set the policy decides (:data:`ACTION_SETS`); it names the columns of the
        decision log (``"paper"``: swt, damper, valve; ``"extended"``: and zone_offset;
        ``"g36"``: sat_offset, chw_offset, zone_offset).
    """

    def __init__(
        self,
        base: ASHRAE2006Controller | Guideline36Controller | None = None,
        # Any: subclasses pass policies typed with themselves (e.g. DRLController)
        policy: Callable[[Any, ControlObservation], HeldAction] | None = None,
        control_step_s: float = 1800.0,
        name: str = "hybrid",
        actions: str = "paper",
    ) -> None:
        if control_step_s <= 0:
            raise ConfigError(f"control_step_s must be > 0 s, got {control_step_s}")
        self.actions_set = check_actions(actions)
        g36 = self.actions_set == "g36"
        if base is None:
            base = Guideline36Controller() if g36 else ASHRAE2006Controller()
        if g36 != isinstance(base, Guideline36Controller):
            want = "a Guideline36Controller" if g36 else "an ASHRAE2006Controller"
            raise ConfigError(
                f"the '{self.actions_set}' action set supervises {want}, got a {type(base).__name__} base. "
                "Fix: actions='g36' with a Guideline36Controller base (or none), 'paper'/'extended' with an "
                "ASHRAE2006Controller base (or none)"
            )
        self.base: ASHRAE2006Controller | Guideline36Controller = base
        self.policy = policy
        self.control_step_s = float(control_step_s)
        self.name = name
        self.action: HeldAction | None = None
        #: Decision log of the policy (one dict per call outside warm-up), see :meth:`decision_table`.
        self.decisions: list[dict] = []
        self.log_decisions = True
        #: The policy may store the observation vector it acted on here (logged with the decision).
        self.last_observation: np.ndarray | None = None
        self._since_action = 0.0
        self._last_applied: tuple[float, float, float] = (float("nan"),) * 3
        #: The base's occupied cooling setpoint without offset [°C] (set at reset).
        self.nominal_cooling_setpoint = float(self.base.cooling_setpoint_occupied)
        self._applied_offset = 0.0
        self._offset_active = False

    @property
    def action_names(self) -> tuple[str, ...]:
        """Names of the actions the policy decides (:attr:`actions_set`)."""
        return ACTION_SETS[self.actions_set]

    def reset(self, design: PlantDesign, dt: float) -> None:
        if self._offset_active:
            # an earlier run ended with an offset applied: restore the nominal setpoint first
            self.base.cooling_setpoint_occupied = self.nominal_cooling_setpoint
        self.nominal_cooling_setpoint = float(self.base.cooling_setpoint_occupied)
        self._offset_active = False
        self._applied_offset = 0.0
        if isinstance(self.base, Guideline36Controller):
            self.base.sat_offset = self.base.chw_offset = 0.0
            self.base.report_offsets = True
        self.base.reset(design, dt)
        self.design = design
        #: Floor of the applied OA damper position: V_ot(t) at the last supply flow (:class:`VentilationFloor`).
        self.ventilation_floor = VentilationFloor(design)
        #: The damper action's lower bound, where the economizer high limit holds the damper.
        self._min_oa_position = min_oa_damper_position(design)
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
                    raise InputError(
                        f"{len(labels)} observation names for vectors of {len(vec)} values. Fix: name them "
                        "with vavlab.env.observation.decision_table(controller, design) (the names of the "
                        "variant of that length)"
                    )
                row.update({label: float(v) for label, v in zip(labels, vec)})
            rows.append(row)
        return pd.DataFrame(rows)

    def hold(self, action: HeldAction | None) -> None:
        """Hold ``action`` from the next step on (None: plain A2006, or plain G36 with ``"g36"``)."""
        self.action = action

    def operating(self, obs: ControlObservation) -> bool:
        """True at HVAC operating instants (schedule available, not warm-up): where actions apply."""
        return (not obs.warmup) and self.base.schedule.hvac_available(obs.hour, obs.day_of_week, obs.holiday)

    def _set_offset(self, offset: float) -> None:
        """Move the base's occupied cooling setpoint to nominal + ``offset`` [K], the offset
        limited to ±:data:`ZONE_OFFSET_LIMIT` (no-op while no offset is or was applied: the
        paper's path never touches the setpoint)."""
        offset = min(max(float(offset), -ZONE_OFFSET_LIMIT), ZONE_OFFSET_LIMIT)
        if offset != 0.0 or self._offset_active:
            self.base.cooling_setpoint_occupied = self.nominal_cooling_setpoint + offset
            self._offset_active = offset != 0.0
        self._applied_offset = offset

    def _decide(self, obs: ControlObservation) -> None:
        """Ask the policy for a new action at ``obs`` and log the decision."""
        assert self.policy is not None
        self.action = self.policy(self, obs)
        self._since_action = 0.0
        if self.log_decisions:
            row: dict[str, Any] = {
                "month": obs.month,
                "day": obs.day,
                "hour": obs.hour,
                "day_of_week": obs.day_of_week,
            }
            row.update({n: float(getattr(self.action, n)) for n in self.action_names})
            row["observation"] = self.last_observation
            self.decisions.append(row)

    def _predict_g36(self, obs: ControlObservation, base: Guideline36Controller) -> PlantCommands:
        """The ``"g36"`` set's step: the held offsets given to G36 before it runs, its commands
        unchanged (the policy decides before G36 runs: the offsets act through its loops)."""
        operating = self.operating(obs)
        if operating and self.policy is not None and self._since_action >= self.control_step_s - 1e-9:
            self._decide(obs)
        act = self.action if operating else None
        if act is not None and not isinstance(act, G36Adjustment):
            raise InputError(
                f"the 'g36' action set holds a G36Adjustment, got a {type(act).__name__}. Fix: hold "
                "G36Adjustment(sat_offset, chw_offset, zone_offset) (SupervisoryActionSpace(actions='g36').from_array)"
            )
        if act is None:
            sat = chw = zone = 0.0
        else:
            sat = min(max(float(act.sat_offset), SAT_OFFSET_RANGE[0]), SAT_OFFSET_RANGE[1])
            chw = min(max(float(act.chw_offset), CHW_OFFSET_RANGE[0]), CHW_OFFSET_RANGE[1])
            zone = act.zone_offset
        self._set_offset(zone)
        base.sat_offset, base.chw_offset = sat, chw
        cmd = base.predict(obs)
        if cmd.fan_on and operating:
            self._since_action += obs.dt
        else:  # as the A2006 sets: the next operating step starts a new control step
            self._since_action = float("inf")
        self._last_applied = (base.applied_sat_offset, base.applied_chw_offset, self._applied_offset)
        return cmd

    def predict(self, obs: ControlObservation) -> PlantCommands:
        base = self.base
        if isinstance(base, Guideline36Controller):
            return self._predict_g36(obs, base)
        operating = self.operating(obs)
        due = self.policy is not None and self._since_action >= self.control_step_s - 1e-9
        decided = False
        if due and operating and "zone_offset" in self.action_names:
            # The offset acts through the base's VAV loops, so it must be known before the
            # base runs this step: an extended policy decides first (the observation is the
            # same; the paper's path keeps its order below).
            self._decide(obs)
            decided = True
        self._set_offset(self.action.zone_offset if (operating and self.action is not None) else 0.0)
        cmd = base.predict(obs)
        if not (cmd.fan_on and operating):
            # Expert schedule (as in the environment): A2006 alone outside operating hours and
            # during warm-up (e.g. a night or optimal-start run); the next operating step starts a
            # new control step, where a policy decides anew.
            self._since_action = float("inf")
            self._last_applied = (cmd.chw_supply_setpoint, cmd.oa_damper, cmd.cooling_valve)
            return cmd
        if due and not decided:
            self._decide(obs)
        self._since_action += obs.dt
        if self.action is not None:
            assert isinstance(self.action, SupervisoryAction)
            # the floor at V_ot(t), at the smaller of the measured supply flow and the sum of the
            # box setpoints now sent (the boxes reach them within the step)
            vf = self.ventilation_floor
            v_sup = float(obs.plant.supply_air_volume_flow) if obs.plant is not None else 0.0
            v_sup = min(v_sup, float(np.sum(cmd.zone_flow_setpoint)))
            floor = vf(v_sup, vf.requirement(obs, cmd.zone_flow_setpoint))
            damper = self.action.damper
            if not base.economizer_allowed:
                # the economizer high limit (vavlab.control.economizer) holds the damper at its
                # minimum-OA bound, as it holds the baselines' economizer
                damper = min(damper, self._min_oa_position)
            oa = float(min(max(damper, floor), 1.0))
            cmd.oa_damper = oa
            cmd.return_damper = 1.0 - oa
            cmd.cooling_valve = quantize_valve(self.action.valve)
            cmd.chw_supply_setpoint = float(np.clip(self.action.swt, *SWT_RANGE))
        self._last_applied = (cmd.chw_supply_setpoint, cmd.oa_damper, cmd.cooling_valve)
        return cmd

    @property
    def applied_offset(self) -> float:
        """Zone cooling-setpoint offset [K] applied at the last step (0 outside operating hours)."""
        return self._applied_offset

    @property
    def applied(self) -> tuple[float, float, float]:
        """(SWT setpoint, OA damper, cooling valve) applied at the last step; with the ``"g36"``
        set the three offsets' effect [K] (SAT and chilled-water setpoints after G36's clamps,
        0 where G36 does not use its reset; the zone offset)."""
        return self._last_applied

    def info(self) -> dict[str, float]:
        if isinstance(self.base, Guideline36Controller):
            out = {f"g36_{k}": v for k, v in self.base.info().items()}
            if self.action is not None:
                out.update({f"action_{n}": float(getattr(self.action, n)) for n in G36_ACTION_NAMES})
            out["applied_zone_offset"] = self._applied_offset
            return out
        out = {f"a2006_{k}": v for k, v in self.base.info().items()}
        if self.action is not None:
            assert isinstance(self.action, SupervisoryAction)
            out.update(action_swt=self.action.swt, action_damper=self.action.damper, action_valve=self.action.valve)
        if "zone_offset" in self.action_names or self._applied_offset != 0.0:
            if self.action is not None:
                out["action_zone_offset"] = self.action.zone_offset
            out["applied_zone_offset"] = self._applied_offset
        return out
