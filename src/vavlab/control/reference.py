"""The ``reference`` supervisory rule: SWT used as the supply-air-temperature actuator.

A hand-written rule inside the DRL action space (a row of the headroom table), run through the
same hybrid supervisory interface as the learned policy (:class:`HybridController`: A2006 fan
and VAV boxes, three held AHU actions every 30 min of operating time). At each decision:

- cooling valve 1.0 (fully open: the chilled-water setpoint alone sets the coil's output);
- OA damper at the lower bound of the action space, the design minimum-OA position
  (:func:`~vavlab.control.hybrid.min_oa_damper_position`);
- SWT setpoint as an integral SAT controller with one update per decision,
  ``SWT ← SWT − gain · (SAT − target)`` [°C], clipped to the action bounds (4–15 °C), where SAT
  is the supply air temperature the controller measures at the decision and the target is
  17 °C before 08:00 (morning pull-down, lighter coil load) and 14.5 °C from 08:00, raised by
  2 K while any zone is below 23.3 °C (over-cooled zone: less supply cooling);
- the first decision of each operating day sets SWT 12 °C (the fan has just started; the SAT
  it would react to is not yet that of a running coil).

There is no physics to cite here: it is a plain integral rule with the settings the issue
measured; its numbers are in ``CHANGELOG.md`` and the issue's closing note.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import ControlObservation, measured_sat
from vavlab.control.hybrid import HybridController, SupervisoryAction, SupervisoryActionSpace
from vavlab.hvac.types import PlantDesign


@dataclass(frozen=True)
class ReferenceRuleSettings:
    """Settings of the reference rule (defaults: the issue's).

    Attributes
    ----------
    gain : float
        SWT change per kelvin of SAT error and decision [K/K].
    target_early, target_day : float
        SAT target before / from ``day_start_hour`` [°C].
    day_start_hour : float
        Hour of day at which the target drops to ``target_day`` [h].
    cold_zone : float
        Any zone below this temperature raises the target [°C].
    cold_offset : float
        Raise of the target while a zone is cold [K].
    first_swt : float
        SWT of the first decision of an operating day [°C].
    valve : float
        Cooling valve of every decision [-].
    """

    gain: float = 1.0
    target_early: float = 17.0
    target_day: float = 14.5
    day_start_hour: float = 8.0
    cold_zone: float = 23.3
    cold_offset: float = 2.0
    first_swt: float = 12.0
    valve: float = 1.0


class ReferenceRule:
    """The rule's state (last SWT, date of the last decision) and one decision per call.

    ``settings`` needs the fields the methods read (``first_swt``, ``gain``, ``valve`` and those
    of :meth:`target`); :class:`vavlab.control.search.SearchRule` reuses the integral step with
    its own target and damper.

    Call :meth:`reset` before a run; ``rule(obs)`` returns the action for the decision at
    ``obs`` (a :class:`ControlObservation` at an operating instant).
    """

    def __init__(self, settings: Any = None) -> None:
        self.settings = settings if settings is not None else ReferenceRuleSettings()
        self.space = SupervisoryActionSpace()
        self._swt = self.settings.first_swt
        self._day: tuple[int, int] | None = None

    def reset(self, design: PlantDesign) -> None:
        """Start a run on ``design`` (sets the damper bound)."""
        self.space = SupervisoryActionSpace.for_design(design)
        self._swt = self.settings.first_swt
        self._day = None

    def target(self, obs: ControlObservation) -> float:
        """SAT target at ``obs`` [°C]."""
        s = self.settings
        t = s.target_early if obs.hour < s.day_start_hour else s.target_day
        if float(np.min(obs.zone_temperature)) < s.cold_zone:
            t += s.cold_offset
        return t

    def __call__(self, obs: ControlObservation) -> SupervisoryAction:
        s = self.settings
        day = (obs.month, obs.day)
        if day != self._day or obs.plant is None:
            swt = s.first_swt
        else:
            swt = self._swt - s.gain * (measured_sat(obs.plant) - self.target(obs))
        self._day = day
        self._swt = float(np.clip(swt, self.space.swt_low, self.space.swt_high))
        return SupervisoryAction(self._swt, self.damper(obs), self.space.quantize_valve(s.valve))

    def damper(self, obs: ControlObservation) -> float:
        """OA damper action [-]: the action space's lower bound (the min-OA position)."""
        return float(self.space.min_oa_damper)


class ReferenceController(HybridController):
    """The reference rule as a controller (A2006 fan and boxes; see the module doc).

    Parameters
    ----------
    settings : ReferenceRuleSettings, optional
    base : ASHRAE2006Controller, optional
        Low-level controller (default: A2006 defaults, as for the DRL).
    control_step_s : float
        Decision interval [s] (1800).
    name : str
    """

    def __init__(
        self,
        settings: ReferenceRuleSettings | None = None,
        *,
        base: ASHRAE2006Controller | None = None,
        control_step_s: float = 1800.0,
        name: str = "reference",
    ) -> None:
        self.rule = ReferenceRule(settings)
        super().__init__(base=base, policy=self._act, control_step_s=control_step_s, name=name)

    def reset(self, design: PlantDesign, dt: float) -> None:
        super().reset(design, dt)
        self.rule.reset(design)

    @staticmethod
    def _act(ctrl: ReferenceController, obs: ControlObservation) -> SupervisoryAction:
        return ctrl.rule(obs)
