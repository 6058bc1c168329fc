"""The ``search`` supervisory rule: a parametric SAT rule whose 8 parameters a black-box optimiser tunes.

The second reference controller (a row of Tables 5 and 6): the best known policy in the
DRL's action space, so the report can state what share of the headroom the DRL captures. It
generalises the ``reference`` hand rule (:mod:`vavlab.control.reference`; that rule and its
settings are unchanged) and runs through the same :class:`HybridController` (A2006 fan and VAV
boxes, three held AHU actions every 30 min of operating time, every decision inside
:class:`SupervisoryActionSpace`). At each decision:

- SWT setpoint: an integral SAT controller, one update per decision,
  ``SWT ← SWT − gain · (SAT − target)`` [°C], clipped to the action bounds (4–15 °C); the
  target is ``target_early`` before ``day_start_hour`` and ``target_day`` from it, raised by
  ``cold_offset`` while any zone is below :data:`COLD_ZONE` (23.3 °C, just above the 23 °C
  lower comfort limit); the first decision of an operating day sets ``first_swt`` (the fan
  has just started: start-up rule);
- cooling valve: ``valve`` (applied in 0.1 steps);
- OA damper: a fixed dry-bulb economizer: fully open (1.0) while the outdoor dry-bulb is below
  both ``economizer_limit`` and the return-air temperature (ASHRAE 90.1-2016 §6.5.1.1.3,
  Table 6.5.1.1.3: "fixed dry-bulb" high-limit shutoff; the return-air comparison is the
  differential dry-bulb condition), else the design minimum-OA position (the action's lower
  bound; the hybrid controller still floors the applied position at the ventilation floor).

:data:`PARAMETERS` gives each parameter's bounds; :meth:`SearchRuleSettings.from_unit` maps the
optimiser's unit cube onto them. :func:`load_search_settings` reads the ``search.json`` that
``vavlab search`` writes (:mod:`vavlab.tuning`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import ControlObservation
from vavlab.control.hybrid import HybridController, SupervisoryAction
from vavlab.control.reference import ReferenceRule
from vavlab.errors import ConfigError, InputError
from vavlab.hvac.types import PlantDesign

#: A zone below this temperature raises the SAT target by ``cold_offset`` [°C] (as the reference rule).
COLD_ZONE = 23.3


@dataclass(frozen=True)
class SearchParameter:
    """One tuned parameter: name, bounds [unit], unit, meaning."""

    name: str
    low: float
    high: float
    unit: str
    doc: str


#: The tuned parameters and their bounds, in the optimiser's vector order.
PARAMETERS: tuple[SearchParameter, ...] = (
    SearchParameter("target_early", 12.0, 19.0, "°C", "SAT target before day_start_hour"),
    SearchParameter("target_day", 11.0, 18.0, "°C", "SAT target from day_start_hour"),
    SearchParameter("day_start_hour", 6.0, 12.0, "h", "hour at which the day target starts (operation 06:00–19:00)"),
    SearchParameter("gain", 0.1, 2.0, "K/K", "SWT change per kelvin of SAT error and decision"),
    SearchParameter("cold_offset", 0.0, 4.0, "K", "raise of the SAT target while a zone is below 23.3 °C"),
    SearchParameter("first_swt", 4.0, 15.0, "°C", "SWT of the first decision of an operating day"),
    SearchParameter("valve", 0.2, 1.0, "-", "cooling valve position (applied in 0.1 steps)"),
    SearchParameter("economizer_limit", 10.0, 24.0, "°C", "outdoor dry-bulb below which the OA damper opens fully"),
)

#: Parameter names in vector order.
PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)


@dataclass(frozen=True)
class SearchRuleSettings:
    """The 8 parameters of the search rule (defaults: the reference rule's values, economizer
    limit at its 10 °C lower bound, i.e. practically off in summer operating hours).

    Attributes
    ----------
    target_early, target_day : float
        SAT target before / from ``day_start_hour`` [°C].
    day_start_hour : float
        Hour of day at which the target drops to ``target_day`` [h].
    gain : float
        SWT change per kelvin of SAT error and decision [K/K].
    cold_offset : float
        Raise of the target while a zone is below :data:`COLD_ZONE` [K].
    first_swt : float
        SWT of the first decision of an operating day [°C].
    valve : float
        Cooling valve of every decision [-].
    economizer_limit : float
        Outdoor dry-bulb high limit of the economizer [°C].
    """

    target_early: float = 17.0
    target_day: float = 14.5
    day_start_hour: float = 8.0
    gain: float = 1.0
    cold_offset: float = 2.0
    first_swt: float = 12.0
    valve: float = 1.0
    economizer_limit: float = 10.0

    def __post_init__(self) -> None:
        for p in PARAMETERS:
            value = getattr(self, p.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
                raise ConfigError(f"search rule parameter {p.name} must be a finite number, got {value!r}")
            if not p.low - 1e-9 <= value <= p.high + 1e-9:
                raise ConfigError(
                    f"search rule parameter {p.name} = {value} {p.unit} is outside its bounds "
                    f"{p.low}–{p.high} {p.unit}. Fix: give a value within the bounds"
                )
            object.__setattr__(self, p.name, float(value))

    @classmethod
    def from_unit(cls, x: Any) -> SearchRuleSettings:
        """Settings at the point ``x`` of the unit cube (one entry per :data:`PARAMETERS`, clipped to 0–1)."""
        u = np.clip(np.asarray(x, dtype=float).reshape(-1), 0.0, 1.0)
        if u.size != len(PARAMETERS):
            raise InputError(f"expected {len(PARAMETERS)} unit coordinates, got {u.size}")
        return cls(**{p.name: p.low + float(v) * (p.high - p.low) for p, v in zip(PARAMETERS, u)})

    def to_unit(self) -> np.ndarray:
        """The settings as a point of the unit cube (inverse of :meth:`from_unit`)."""
        return np.array([(getattr(self, p.name) - p.low) / (p.high - p.low) for p in PARAMETERS])

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def load_search_settings(path: str | Path) -> SearchRuleSettings:
    """Read the tuned parameters from a ``search.json`` written by ``vavlab search`` (its ``"parameters"``).

    Raises
    ------
    ConfigError
        The file is missing, not JSON, or its parameters are missing, unknown or out of bounds.
    """
    path = Path(path)
    hint = "Fix: run `vavlab search --out DIR` first and pass params=DIR/search.json (--params)"
    if not path.is_file():
        raise ConfigError(f"search parameters file {path} does not exist. {hint}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"search parameters file {path} is not readable JSON ({exc}). {hint}") from None
    params = data.get("parameters") if isinstance(data, dict) else None
    names = {f.name for f in fields(SearchRuleSettings)}
    if not isinstance(params, dict) or set(params) != names:
        got = sorted(params) if isinstance(params, dict) else type(params).__name__
        raise ConfigError(
            f"search parameters file {path} has no 'parameters' entry with exactly {sorted(names)} (got {got}). {hint}"
        )
    try:
        return SearchRuleSettings(**params)
    except ConfigError as exc:
        raise ConfigError(f"search parameters file {path}: {exc}") from None


class SearchRule(ReferenceRule):
    """The reference rule's integral SWT step and state (:class:`ReferenceRule`) with the
    search parameters: the target's cold-zone limit is :data:`COLD_ZONE`, the damper the
    economizer of the module doc.

    Call :meth:`reset` before a run; ``rule(obs)`` returns the action for the decision at
    ``obs`` (a :class:`ControlObservation` at an operating instant).
    """

    settings: SearchRuleSettings

    def __init__(self, settings: SearchRuleSettings | None = None) -> None:
        super().__init__(settings if settings is not None else SearchRuleSettings())

    def target(self, obs: ControlObservation) -> float:
        """SAT target at ``obs`` [°C]."""
        s = self.settings
        t = s.target_early if obs.hour < s.day_start_hour else s.target_day
        if float(np.min(obs.zone_temperature)) < COLD_ZONE:
            t += s.cold_offset
        return t

    def damper(self, obs: ControlObservation) -> float:
        """OA damper action [-]: 1 while the economizer may run, else the min-OA bound."""
        t_out = float(obs.outdoor_drybulb)
        t_ret = float(obs.plant.return_air_temperature) if obs.plant is not None else float("-inf")
        if t_out < self.settings.economizer_limit and t_out < t_ret:
            return 1.0
        return float(self.space.min_oa_damper)


class SearchController(HybridController):
    """The search rule as a controller (A2006 fan and boxes; see the module doc).

    Parameters
    ----------
    settings : SearchRuleSettings, optional
        The rule's parameters (default: the reference rule's values, economizer off).
    params : path, optional
        A ``search.json`` of ``vavlab search`` to read the settings from (not with ``settings``).
    base : ASHRAE2006Controller, optional
        Low-level controller (default: A2006 defaults, as for the DRL).
    control_step_s : float
        Decision interval [s] (1800).
    name : str
    """

    def __init__(
        self,
        settings: SearchRuleSettings | None = None,
        *,
        params: str | Path | None = None,
        base: ASHRAE2006Controller | None = None,
        control_step_s: float = 1800.0,
        name: str = "search",
    ) -> None:
        if params is not None:
            if settings is not None:
                raise ConfigError("give the search rule settings or a params file, not both")
            settings = load_search_settings(params)
        self.rule = SearchRule(settings)
        super().__init__(base=base, policy=self._act, control_step_s=control_step_s, name=name)

    def reset(self, design: PlantDesign, dt: float) -> None:
        super().reset(design, dt)
        self.rule.reset(design)

    @staticmethod
    def _act(ctrl: SearchController, obs: ControlObservation) -> SupervisoryAction:
        return ctrl.rule(obs)
