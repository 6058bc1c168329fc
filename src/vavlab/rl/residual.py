"""Residual supervisory actions: a physics prior plus a learned, bounded correction.

The ``vavlab`` training preset does not learn the three AHU actions from scratch. The agent's
action ``a`` in [-1, 1]³ is a *residual* around a prior policy ``p(o)`` computed from the same
observation vector ``o`` the agent sees::

    action = clip(p(o) + scale ⊙ a, low, high)           (SWT [°C], OA damper [-], valve [-])

with ``scale`` the largest correction per action (:class:`ResidualSpec`, default ±3 K SWT,
±0.5 damper, ±0.5 valve) and (low, high) the bounds of
:class:`~vavlab.control.hybrid.SupervisoryActionSpace`. With the actor's mean head initialised
to zero the first policy *is* the prior, so exploration starts from a policy that already
holds comfort, and the learner only has to find where a correction saves energy (the
general idea is residual policy learning, Silver et al. 2018, arXiv:1812.06298, and
Johannink et al. 2019, ICRA).

The prior (:func:`reference_prior`) is the ``reference`` rule
(:mod:`vavlab.control.reference`), or the same rule with tuned parameters and an economizer
(the ``search`` rule, :mod:`vavlab.control.search`, parameters from ``vavlab search``'s
``search.json``), written as a function of the observation vector alone, so
the learned policy stays a function of its observation (Markov in it) and the deployed
controller (:class:`vavlab.rl.policy.DRLController`) computes exactly what the environment
applied during training:

- SWT: one integral step of the SAT loop from the *measured* chilled-water supply temperature,
  ``SWT ← SWT_measured − gain · (SAT − target)``; the first decision of a day (hour within
  15 min of the HVAC start) sets ``first_swt``. The reference rule keeps its own last setpoint
  instead of the measured SWT; the two agree while the chiller holds its setpoint;
- OA damper at the action's lower bound (the ventilation floor of the hybrid controller still
  applies on top); with an economizer limit (search prior) fully open while the outdoor
  dry-bulb is below both the limit and the mean zone temperature (the observation has no
  return-air temperature; the search rule compares with the measured return air, which is the
  zones' mixed exhaust);
- valve at the rule's position (1.0: fully open).

The ``"g36"`` prior belongs to the ``"g36"`` action set (offsets of Guideline 36's own set
points, :mod:`vavlab.control.hybrid`): its prior is the zero adjustment, G36 deciding, so the
map is ``offsets = clip(scale ⊙ a, low, high)`` [K] (SAT, chilled-water, zone cooling setpoint)
and reads nothing of the observation (any observation variant, ``"portable"`` included). The
``"reference"`` and ``"search"`` priors act on the A2006 sets (``"paper"``, ``"extended"``) only;
:func:`check_prior` refuses the other combinations.

The residual mapping is deterministic, so a transition recorded as (o, a) is reproduced by
replaying ``a`` from ``o``: the demonstrations (:func:`record_residual_episode`: the prior
itself, a = 0, and prior + held random corrections for coverage) are transitions the agent can
take.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from vavlab.control.hybrid import SupervisoryActionSpace
from vavlab.control.schedule import StudySchedule
from vavlab.errors import CallOrderError, ConfigError, InputError
from vavlab.rl.imitation import ExpertEpisode, _record

#: Names of the priors: the reference rule, the rule with parameters tuned by ``vavlab search``,
#: or (for the ``"g36"`` action set) Guideline 36 itself, the zero adjustment.
PRIORS = ("reference", "search", "g36")


def check_prior(prior: str, actions: str) -> None:
    """ConfigError unless the residual prior ``prior`` fits the action set ``actions``: ``"g36"``
    with the ``"g36"`` set, ``"reference"``/``"search"`` with ``"paper"``/``"extended"``."""
    if (prior == "g36") == (actions == "g36"):
        return
    if prior == "g36":
        raise ConfigError(
            f"the residual prior 'g36' (zero adjustment of Guideline 36's set points) needs the 'g36' action set, "
            f"got actions '{actions}'. Fix: actions='g36' (--actions g36), or the 'reference'/'search' prior"
        )
    raise ConfigError(
        f"the residual prior '{prior}' is a rule on the A2006 actions (SWT, OA damper, valve); the 'g36' action "
        "set adjusts Guideline 36's set points. Fix: residual_prior='g36' with actions='g36', or actions='paper'/"
        "'extended' with this prior"
    )


@dataclass(frozen=True)
class PriorSettings:
    """Parameters of the prior rule (defaults: the ``reference`` rule's, no economizer).

    Attributes
    ----------
    target_early, target_day : float
        SAT target before / from ``day_start_hour`` [°C].
    day_start_hour : float
        [h]
    gain : float
        SWT change per kelvin of SAT error and decision [K/K].
    cold_zone, cold_offset : float
        Any zone below ``cold_zone`` [°C] raises the target by ``cold_offset`` [K].
    first_swt : float
        SWT of the first decision of the day [°C].
    valve : float
        Cooling valve [-].
    economizer_limit : float or None
        Outdoor dry-bulb below which the OA damper opens fully [°C] (None: no economizer).
    zone_offset : float
        Zone cooling-setpoint offset of the prior [K] (extended action set only; 0 = the 24 °C
        setpoint; records made before the field existed read as 0).
    """

    target_early: float = 17.0
    target_day: float = 14.5
    day_start_hour: float = 8.0
    gain: float = 1.0
    cold_zone: float = 23.3
    cold_offset: float = 2.0
    first_swt: float = 12.0
    valve: float = 1.0
    economizer_limit: float | None = None
    zone_offset: float = 0.0

    @classmethod
    def from_search_file(cls, path: str | Path) -> PriorSettings:
        """The tuned parameters of a ``search.json`` (``vavlab search``), read and checked by
        :func:`vavlab.control.search.load_search_settings`."""
        from vavlab.control.search import load_search_settings

        return cls(**load_search_settings(path).to_dict())

    def with_zone_offset(self, zone_offset: float) -> PriorSettings:
        """These settings with the prior's zone offset ``zone_offset`` [K]."""
        from dataclasses import replace

        return replace(self, zone_offset=float(zone_offset))


@dataclass(frozen=True)
class ResidualSpec:
    """Settings of the residual action map (travel with the model in its building record).

    Attributes
    ----------
    prior : str
        Prior policy (:data:`PRIORS`): ``"reference"`` (the reference rule), ``"search"``
        (tuned parameters, ``settings`` from a ``search.json``) or ``"g36"`` (the ``"g36"``
        action set's zero adjustment: Guideline 36 decides; ``settings`` unused).
    scale : tuple of float
        Largest correction per action at |a| = 1: SWT [K], OA damper [-], valve [-] (the ``"g36"``
        prior: SAT, chilled-water and zone cooling-setpoint offsets [K]) (and, for the
        extended action set, the zone cooling-setpoint offset [K], whose prior is
        ``settings.zone_offset``). 0: that action is the prior's, exactly (the agent's value
        for it is ignored).
    settings : PriorSettings
        Parameters of the prior's rule (default: the ``reference`` controller's).
    """

    prior: str = "reference"
    scale: tuple[float, ...] = (3.0, 0.5, 0.5)
    settings: PriorSettings = field(default_factory=PriorSettings)

    def __post_init__(self) -> None:
        if self.prior not in PRIORS:
            raise ConfigError(f"unknown residual prior '{self.prior}'. Fix: choose one of {', '.join(PRIORS)}")
        scale = tuple(float(s) for s in self.scale)
        if len(scale) not in (3, 4) or not all(s >= 0 for s in scale) or not any(s > 0 for s in scale):
            raise ConfigError(
                "residual scale must be 3 or 4 values >= 0, at least one > 0 (SWT K, damper, valve[, zone offset K]; "
                f"0: the action is the prior's), got {self.scale}"
            )
        object.__setattr__(self, "scale", scale)
        if isinstance(self.settings, dict):
            object.__setattr__(self, "settings", PriorSettings(**self.settings))

    def as_dict(self) -> dict[str, Any]:
        return {"prior": self.prior, "scale": list(self.scale), "settings": asdict(self.settings)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ResidualSpec:
        return cls(prior=d["prior"], scale=tuple(d["scale"]), settings=PriorSettings(**d["settings"]))


def observation_indices(n_zones: int) -> dict[str, Any]:
    """Positions in the observation vector (:mod:`vavlab.env.observation`) the prior reads.

    ``sat`` (sensor SAT), ``zat`` (slice of the zone temperatures), ``swt`` (measured chilled
    water supply temperature), ``hour`` (hour of day): the same for both variants (the
    ``"vavlab"`` variant only appends calendar and heating features).
    """
    n = int(n_zones)
    return {"sat": 0, "zat": slice(3, 3 + n), "outdoor": 3 + n, "swt": 7 + 2 * n, "hour": 9 + 2 * n}


def reference_prior(
    vec: np.ndarray,
    n_zones: int,
    space: SupervisoryActionSpace,
    settings: PriorSettings | None = None,
    schedule: StudySchedule | None = None,
) -> np.ndarray:
    """The prior rule's action at observation ``vec`` (see the module doc).

    Parameters
    ----------
    vec : array
        Observation vector (either variant) [mixed units, :mod:`vavlab.env.observation`].
    n_zones : int
    space : SupervisoryActionSpace
        Bounds (the damper's lower bound is the prior's damper).
    settings : PriorSettings, optional
        Default: the reference rule's.
    schedule : StudySchedule, optional
        Gives the HVAC start hour [h] (first decision of the day).

    Returns
    -------
    ndarray
        (SWT [°C], OA damper [-], valve [-]), float64, within the bounds.
    """
    s = settings or PriorSettings()
    start = (schedule or StudySchedule()).hvac_start
    ix = observation_indices(n_zones)
    v = np.asarray(vec, dtype=np.float64)
    hour = float(v[ix["hour"]])
    if hour - start < 0.25:
        swt = s.first_swt
    else:
        target = s.target_early if hour < s.day_start_hour else s.target_day
        if float(np.min(v[ix["zat"]])) < s.cold_zone:
            target += s.cold_offset
        swt = float(v[ix["swt"]]) - s.gain * (float(v[ix["sat"]]) - target)
    damper = space.min_oa_damper
    if s.economizer_limit is not None:
        t_out = float(v[ix["outdoor"]])
        if t_out < s.economizer_limit and t_out < float(np.mean(v[ix["zat"]])):
            damper = 1.0
    return np.array([float(np.clip(swt, space.swt_low, space.swt_high)), damper, space.quantize_valve(s.valve)])


def residual_to_physical(
    residual: np.ndarray,
    vec: np.ndarray,
    n_zones: int,
    space: SupervisoryActionSpace,
    spec: ResidualSpec,
    schedule: StudySchedule | None = None,
) -> np.ndarray:
    """Physical action ``clip(p(vec) + scale ⊙ residual, low, high)``; residual clipped to [-1, 1].

    The actions are those of ``space`` (3, or 4 with the zone offset, whose prior is
    ``spec.settings.zone_offset`` [K]); with the ``"g36"`` prior ``clip(scale ⊙ residual, low,
    high)``, the offsets of G36's set points. ConfigError on a prior of another action set
    (:func:`check_prior`).
    """
    n = len(space.low)
    a = np.clip(np.asarray(residual, dtype=np.float64).reshape(-1), -1.0, 1.0)
    if a.shape != (n,) or len(spec.scale) != n:
        raise InputError(
            f"a residual action has {n} values ({', '.join(space.names)}) and as many scales, got shape "
            f"{a.shape} and {len(spec.scale)} scales"
        )
    check_prior(spec.prior, space.actions)
    prior = np.zeros(n)
    if spec.prior == "g36":  # the zero adjustment: G36's own set points
        return np.clip(np.asarray(spec.scale) * a, space.low.astype(np.float64), space.high.astype(np.float64))
    prior[:3] = reference_prior(vec, n_zones, space, spec.settings, schedule)
    if n == 4:
        prior[3] = spec.settings.zone_offset
    return np.clip(prior + np.asarray(spec.scale) * a, space.low.astype(np.float64), space.high.astype(np.float64))


class ResidualAction(gym.Wrapper):
    """The supervisory environment with residual actions in [-1, 1]³ (see the module doc).

    Parameters
    ----------
    env : gym.Env
        An :class:`~vavlab.env.gym_env.AHUSupervisoryEnv` (physical actions), possibly wrapped
        by wrappers that keep its spaces.
    spec : ResidualSpec
    """

    def __init__(self, env: gym.Env, spec: ResidualSpec) -> None:
        super().__init__(env)
        self.residual_spec = spec  # (gym.Wrapper.spec is the environment's registration spec)
        base = env.unwrapped
        self._n_zones = int(base.design.n_zones)  # type: ignore[attr-defined]
        self._space: SupervisoryActionSpace = base.actions  # type: ignore[attr-defined]
        check_prior(spec.prior, self._space.actions)
        self._schedule: StudySchedule = base.schedule  # type: ignore[attr-defined]
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(len(self._space.low),), dtype=np.float32)
        self._obs: np.ndarray | None = None

    def physical(self, residual: np.ndarray) -> np.ndarray:
        """The physical action of ``residual`` at the current observation."""
        if self._obs is None:
            raise CallOrderError("reset() the environment before step()")
        return residual_to_physical(residual, self._obs, self._n_zones, self._space, self.residual_spec, self._schedule)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._obs = np.asarray(obs)
        return obs, info

    def step(self, action):
        physical = self.physical(np.asarray(action))
        obs, r, terminated, truncated, info = self.env.step(physical.astype(np.float32))
        info = dict(info, residual_action=np.asarray(action, dtype=np.float64), prior_physical=physical)
        self._obs = np.asarray(obs)
        return obs, r, terminated, truncated, info


def record_residual_episode(
    env: ResidualAction,
    policy: Callable[[np.ndarray], np.ndarray],
    seed: int | None = None,
) -> ExpertEpisode:
    """One episode of ``env`` with ``policy(obs) -> residual`` deciding; actions stored as residuals.

    The stored actions are the residuals given (clipped to [-1, 1]): the map to physical actions
    is deterministic, so replaying them reproduces the transitions.
    """

    def step():
        assert env._obs is not None
        a = np.clip(np.asarray(policy(env._obs), dtype=np.float64), -1.0, 1.0)
        nxt, r, terminated, truncated, info = env.step(a.astype(np.float32))
        return nxt, r, terminated, truncated, info, a

    return _record(env, seed, step)


def held_noise_policy(sigma: float, seed: int, hold: int = 4, n: int = 3) -> Callable[[np.ndarray], np.ndarray]:
    """Random residuals N(0, sigma²) per action, each drawn anew every ``hold`` decisions (2 h at
    30 min): corrections held long enough for their effect on the zones to show."""
    return _HeldNoise(float(sigma), np.random.default_rng(seed), int(hold), int(n))


class _HeldNoise:
    def __init__(self, sigma: float, rng: np.random.Generator, hold: int, n: int) -> None:
        self.sigma, self.rng, self.hold, self.n = sigma, rng, hold, n
        self.k = 0
        self.a = np.zeros(n)

    def __call__(self, _obs: np.ndarray) -> np.ndarray:
        if self.k % self.hold == 0:
            self.a = np.clip(self.rng.normal(0.0, self.sigma, size=self.n), -1.0, 1.0)
        self.k += 1
        return self.a


def zero_residual_init(model, log_std: float = -1.5) -> None:
    """Make a new SB3 SAC actor start at the prior: mean head weights and bias zero, the
    log-std head's weights zero and its bias ``log_std`` (exp(−1.5) = 0.22 before the tanh:
    about ±0.7 K of SWT exploration at the default scale)."""
    import torch

    actor = model.actor
    with torch.no_grad():
        actor.mu.weight.zero_()
        actor.mu.bias.zero_()
        actor.log_std.weight.zero_()
        actor.log_std.bias.fill_(float(log_std))
