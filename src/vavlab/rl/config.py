"""The settings of one training run: :class:`TrainConfig` and its checks.

``TrainConfig()`` holds the paper's settings (Table 2; the ``paper`` preset is these
defaults unchanged); the presets (:mod:`vavlab.rl.presets`) name sets of settings laid on
top of them. :func:`vavlab.rl.train.train` and :func:`vavlab.train` run with one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from types import MappingProxyType
from typing import Any

from vavlab.control.hybrid import check_actions
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec


@dataclass
class TrainConfig:
    """Settings of one training run (defaults: the paper's, July, Chicago TMY3).

    Attributes
    ----------
    episodes : int
        Episodes of the period in all, the last one the deterministic deployment (20).
    run : RunSpec
        Period of one episode, weather, building, steps, forecast error (default July,
        Chicago O'Hare TMY3, the generated small office); ``run.seed`` seeds SB3/torch/NumPy
        and the environment resets.
    net_arch : tuple of int
        Hidden layers of actor and critics (2 x 64).
    batch_size, learning_rate, learning_starts : int, float, int
        128, 1e-4, 0 (the buffer is pre-filled).
    initial_gradient_steps, gradient_steps : int
        Gradient steps before the first environment step (100), then per step (1).
    gamma, tau : float
        Discount factor and target smoothing (SB3 defaults 0.99, 0.005; the paper is silent).
    ent_coef : str or float
        Entropy coefficient (SB3 default "auto").
    buffer_size : int
        Replay buffer capacity [transitions]; 50 000 holds 20 July episodes plus the warm start.
    warm_start : bool
        Pre-fill the buffer with an A2006 episode (the paper's imitation learning).
    behavior_cloning_steps : int
        Optimiser steps fitting the actor to the A2006 actions before SAC starts
        (:func:`vavlab.rl.imitation.behavior_cloning`); 0 in the paper's setting.
    reward_scale : float
        Factor on the rewards SAC learns from (1 = the paper's Eq. 2 as is); the recorded
        components are always unscaled.
    normalize_observations : bool
        Scale observations inside the networks by fixed physical ranges
        (:func:`vavlab.env.observation.observation_scaling`, :mod:`vavlab.rl.features`); off
        in the paper's setting. (Standardising by the A2006 episode's statistics instead put
        actions the agent must explore far outside the range the networks saw.)
    torch_threads : int
        torch intra-op threads (1: EnergyPlus needs the other core; also deterministic).
    observation : str
        Observation variant, ``"paper"`` (Table 3), ``"vavlab"`` (Table 3, calendar
        and heating features) or ``"portable"`` (zone aggregates, the same 24 values on any building; not
        with ``residual`` except with the ``"g36"`` prior, which reads no observation); :mod:`vavlab.env.observation`.
    demonstrations : str
        Warm-start data: ``"a2006"`` (A2006's 30-min means, the paper's) or ``"reference"``
        (the ``reference`` rule's held actions through ``env.step``, reproducible by the agent;
        :func:`vavlab.rl.imitation.record_teacher_episode`).
    n_steps : int
        n-step returns of the critic target (1: plain SAC; >1: SB3's ``NStepReplayBuffer``).
    residual : bool
        Learn residual actions around the reference prior (:mod:`vavlab.rl.residual`): the
        agent's [-1, 1]³ action is a bounded correction of the prior's action, the actor starts
        at the prior (zero mean head), and the demonstrations are the prior's own episode plus
        ``demonstration_noise`` episodes of held random corrections. Off in the paper's setting.
    residual_scale : tuple of float, optional
        Largest residual correction: SWT [K], OA damper [-], valve [-]; 0: the action is the
        prior's, exactly. None (the default): (3 K, 0.5, 0.5) with the paper actions; (0, 0, 0)
        with the extended actions, whose agent learns the zone offset alone around a prior
        that sets the other three (with all four learned, the July deployments of 5 seeds used
        1199.6–1201.7 kWh against the prior's 1180.6; with the offset alone, CHANGELOG);
        (2 K, 3 K, 1 K) with the ``"g36"`` actions (SAT, chilled-water, zone offsets: the whole
        action bounds around G36's zero adjustment).
    residual_prior : str, optional
        ``"reference"`` (the reference rule), ``"search"`` (the rule with the parameters of
        ``search_params``, a ``search.json`` written by ``vavlab search``) or ``"g36"`` (the
        ``"g36"`` actions' zero adjustment: G36 itself). None (the default): ``"g36"`` with the
        ``"g36"`` actions, ``"reference"`` otherwise.
    search_params : str, optional
        Path of the ``search.json`` of the ``search`` prior.
    demonstration_noise : tuple of float
        With ``residual``: one extra demonstration episode per value, with held random
        residuals of that standard deviation (in [-1, 1] units), for coverage.
    actor_log_std_init : float
        With ``residual``: initial log standard deviation of the actor (before the tanh).
    learning_reward : str
        What SAC learns from: ``"eq2"`` (the paper's Eq. 2) or ``"kpi"``: −(E_fan + E_chiller)
        − ``comfort_weight`` × the step's occupied deviation from the 23–25 °C band [K·h]
        (``info["comfort_Kh"]``), the KPIs' own measures (Eq. 2 is dominated
        by the unoccupied start-up hours and measures the ZAT term from the setpoint). Eq. 2 is
        recorded either way.
    comfort_weight : float, optional
        [kWh per K·h] of the ``"kpi"`` learning reward. None (the default): 10 with the paper
        actions, 100 with the extended actions. The zone offset trades comfort for energy
        directly, and on the validation month (June) every weight-100 trained checkpoint of 5
        seeds stayed within the comfort bounds, against 4 of 5 at weight 10 (CHANGELOG).
    actions : str
        Action set (:data:`vavlab.control.hybrid.ACTION_SETS`): ``"paper"`` (SWT, OA damper,
        cooling valve; the default of both presets), ``"extended"`` (and the zone
        cooling-setpoint offset, −1 to +1 K) or ``"g36"`` (Guideline 36 runs the plant; offsets
        of its SAT ±2 K, chilled-water ±3 K and zone cooling ±1 K setpoints; the zero action is
        G36; its residual prior is ``"g36"``, its demonstrations G36's). The warm-start
        demonstrations hold the offset at 0 (A2006 and the reference rule keep the 24 °C setpoint); residual runs start
        from the prior's offset ``prior_zone_offset``.
    prior_zone_offset : float
        Residual runs with the extended action set: the prior's zone cooling-setpoint offset [K].
        0.7: the fixed offset of the ``reference`` rule with the lowest June (validation) energy
        within the comfort bounds, out of 0.5 to 1.0 K in 0.1 K steps (0.8 K left the tdis bound
        on June); the residual moves it by up to ±``zone_offset_scale``.
    zone_offset_scale : float
        Largest residual correction of the zone offset [K] (0.3: 0.4 to 1.0 K around the 0.7 K
        prior, symmetric, so no exploration is clipped at the +1 K bound).
    objective : str
        What the learning reward's energy term measures (:data:`OBJECTIVES`): ``"energy"``
        (the default, the step's electric energy [kWh]) or ``"cost"``: the step's electricity
        cost under ``run.cost`` (energy × the price of its hour) and the demand charge on the
        steps that raise the running monthly 15-min peak, divided by the mean price of the run's
        hours (:func:`vavlab.env.reward.cost_energy_term`, which gives the reasons), so the
        comfort terms (Eq. 2's ZAT and SAT terms, or ``comfort_weight``) are the same. The
        recorded Eq. 2 components stay in kWh.
    n_envs : int
        Environments simulated at once, each in its own subprocess (stable-baselines3
        ``SubprocVecEnv``, start method "spawn"); 1 (the default) trains on one in-process
        environment. With n > 1 every training round runs n episodes in parallel (``episodes``
        − 1 must be a multiple of n, so the run sees as many training episodes as with one),
        worker ``j``'s ``r``-th reset is seeded as training episode ``j + n r``, SAC takes
        ``gradient_steps`` × n gradient steps per vector step (the same gradient steps per
        transition as with one environment), and the warm-start episodes are stored once per
        environment slot of the replay buffer. Not with ``n_steps`` > 1, and a run with n > 1
        cannot be resumed.
    cells : str, optional
        Train over the ``train`` group of this cell set (a TOML file or ``"default"``,
        :meth:`vavlab.env.cells.CellSet.load`): each episode one cell drawn at random
        (:class:`vavlab.env.multicell.MultiCellEnv`; ``run`` gives every setting but the cell's
        weather, building and period); the deployment runs on the first train cell. None (the
        default): every episode is ``run``.
    cell_days : (int, int), optional
        With ``cells``: episodes of a random window of this many days (shortest, longest) of the
        drawn cell's period (None: the whole period).
    preset : str
        Name of the preset the settings came from (:data:`PRESETS`), recorded with the run.
    """

    episodes: int = 20
    run: RunSpec = field(default_factory=RunSpec)
    net_arch: tuple[int, ...] = (64, 64)
    batch_size: int = 128
    learning_rate: float = 1e-4
    learning_starts: int = 0
    initial_gradient_steps: int = 100
    gradient_steps: int = 1
    gamma: float = 0.99
    tau: float = 0.005
    ent_coef: str | float = "auto"
    buffer_size: int = 50_000
    warm_start: bool = True
    behavior_cloning_steps: int = 0
    reward_scale: float = 1.0
    normalize_observations: bool = False
    torch_threads: int = 1
    observation: str = "paper"
    demonstrations: str = "a2006"
    n_steps: int = 1
    residual: bool = False
    residual_scale: tuple[float, ...] | None = None
    residual_prior: str | None = None
    search_params: str | None = None
    demonstration_noise: tuple[float, ...] = ()
    actor_log_std_init: float = -1.5
    learning_reward: str = "eq2"
    comfort_weight: float | None = None
    actions: str = "paper"
    prior_zone_offset: float = 0.7
    zone_offset_scale: float = 0.3
    objective: str = "energy"
    n_envs: int = 1
    cells: str | None = None
    cell_days: tuple[int, int] | None = None
    preset: str = "paper"

    @classmethod
    def from_preset(cls, name: str = "vavlab", **overrides: Any) -> TrainConfig:
        """The settings of preset ``name`` (:data:`vavlab.rl.presets.PRESETS`; default
        ``"vavlab"``, as ``vavlab train``), with ``overrides`` on top."""
        from vavlab.rl.presets import preset

        return preset(name).config(**overrides)

    def __post_init__(self) -> None:
        self.net_arch = tuple(int(n) for n in self.net_arch)
        self.actions = check_actions(self.actions)
        # the action set's defaults (docstring)
        if self.residual_prior is None:
            self.residual_prior = "g36" if self.actions == "g36" else "reference"
        if self.residual_scale is None:
            self.residual_scale = RESIDUAL_SCALE[self.actions]
        if self.comfort_weight is None:
            self.comfort_weight = COMFORT_WEIGHT[self.actions]
        self.residual_scale = tuple(float(v) for v in self.residual_scale)
        self.demonstration_noise = tuple(float(v) for v in self.demonstration_noise)
        if self.residual and (len(self.residual_scale) != 3 or not all(v >= 0 for v in self.residual_scale)):
            raise ConfigError(
                f"residual_scale must be 3 values >= 0 (SWT K, damper, valve; g36 actions: SAT, CHW, zone "
                f"offsets K; 0: the prior's), "
                f"got {self.residual_scale}"
            )
        if self.residual_prior not in ("reference", "search", "g36"):
            raise ConfigError(f"residual_prior must be 'reference', 'search' or 'g36', got '{self.residual_prior}'")
        if self.residual:
            from vavlab.rl.residual import check_prior

            check_prior(self.residual_prior, self.actions)
        if self.actions == "g36" and not self.residual and self.demonstrations != "a2006":
            raise ConfigError(
                f"demonstrations '{self.demonstrations}' act on the A2006 actions; with actions='g36' the "
                "warm-start episode is plain G36. Fix: demonstrations='a2006' (the environment's expert: G36 here)"
            )
        if self.residual and self.residual_prior == "search" and not self.search_params:
            raise ConfigError(
                "the 'search' residual prior needs search_params. Fix: run `vavlab search --out DIR` and "
                "pass DIR/search.json (--search-params)"
            )
        if self.search_params is not None:
            if not self.residual:
                raise ConfigError(
                    "search_params sets the prior of residual training. Fix: use the vavlab preset "
                    "(--preset vavlab) or leave out --search-params"
                )
            self.search_params = str(self.search_params)
        if not all(0 < v <= 1 for v in self.demonstration_noise):
            raise ConfigError(f"demonstration_noise values must be in (0, 1], got {self.demonstration_noise}")
        if isinstance(self.run, dict):  # read back from a checkpoint or summary
            self.run = RunSpec.from_dict(self.run)
        if self.episodes < 2:
            raise ConfigError(f"episodes must be >= 2 (training episodes + the final deployment), got {self.episodes}")
        for name in ("batch_size", "buffer_size", "torch_threads"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("initial_gradient_steps", "gradient_steps", "learning_starts", "behavior_cloning_steps"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not (self.learning_rate > 0 and 0 < self.gamma <= 1 and 0 < self.tau <= 1 and self.reward_scale > 0):
            raise ConfigError("learning_rate and reward_scale must be > 0, gamma and tau in (0, 1]")
        choices = {
            "observation": ("paper", "vavlab", "portable"),
            "demonstrations": ("a2006", "reference"),
            "learning_reward": LEARNING_REWARDS,
            "objective": OBJECTIVES,
        }
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ConfigError(f"{name} must be one of {', '.join(allowed)}, got '{getattr(self, name)}'")
        if self.residual and self.observation == "portable" and self.residual_prior != "g36":
            raise ConfigError(
                "residual training reads the reference prior from the per-zone Table 3 entries, which the "
                "'portable' observation aggregates away. Fix: observation='paper' or 'vavlab' with residual, "
                "or residual=False with 'portable'"
            )
        if self.n_steps < 1:
            raise ConfigError(f"n_steps must be >= 1, got {self.n_steps}")
        if self.n_envs < 1:
            raise ConfigError(f"n_envs must be >= 1, got {self.n_envs}. Fix: 1 (one environment) or more")
        if self.n_envs > 1 and (self.episodes - 1) % self.n_envs:
            raise ConfigError(
                f"with n_envs={self.n_envs} the {self.episodes - 1} training episodes (episodes - 1) must be a "
                f"multiple of n_envs (each round runs one episode per environment). Fix: episodes = "
                f"{self.n_envs} k + 1, e.g. {self.n_envs + 1}"
            )
        if self.n_envs > 1 and self.n_steps > 1:
            raise ConfigError(
                f"n_steps={self.n_steps} (n-step returns) is not supported with n_envs={self.n_envs}. "
                "Fix: n_envs=1, or n_steps=1"
            )
        if not self.comfort_weight >= 0:
            raise ConfigError(f"comfort_weight must be >= 0 kWh per K·h, got {self.comfort_weight}")
        from vavlab.control.hybrid import ZONE_OFFSET_RANGE

        lo, hi = ZONE_OFFSET_RANGE
        if not lo <= self.prior_zone_offset <= hi:
            raise ConfigError(f"prior_zone_offset must be within {lo:g} to {hi:g} K, got {self.prior_zone_offset}")
        if not self.zone_offset_scale > 0:
            raise ConfigError(f"zone_offset_scale must be > 0 K, got {self.zone_offset_scale}")
        if self.residual and self.actions == "paper" and not any(v > 0 for v in self.residual_scale):
            raise ConfigError(
                f"residual_scale {self.residual_scale} leaves the agent no action to learn. Fix: a value > 0 "
                "(SWT K, damper, valve), or actions='extended' (the zone offset)"
            )
        if self.cells is not None:
            self.cells = str(self.cells)
        if self.cell_days is not None:
            if self.cells is None:
                raise ConfigError("cell_days sets the episodes over cells. Fix: give cells too, or leave cell_days out")
            days = tuple(self.cell_days)
            if (
                len(days) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in days)
                or not (1 <= days[0] <= days[1])
            ):
                raise ConfigError(
                    f"cell_days must be (shortest, longest) whole days with 1 <= shortest <= longest, got "
                    f"{self.cell_days}. Fix: e.g. (7, 14)"
                )
            self.cell_days = (int(days[0]), int(days[1]))
        from vavlab.rl.presets import PRESETS

        if self.preset not in PRESETS:
            raise ConfigError(f"unknown preset '{self.preset}'. Fix: choose one of {', '.join(PRESETS)}")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        """Read back an :meth:`as_dict` (its identity-only ``zone_offset_range`` checked, not a field).

        Raises
        ------
        ConfigError
            The recorded offset bounds are not this version's (a run of an earlier version).
        """
        from vavlab.control.hybrid import ZONE_OFFSET_RANGE

        d = dict(data)
        bounds = d.pop("zone_offset_range", None)
        if bounds is not None and [float(v) for v in bounds] != list(ZONE_OFFSET_RANGE):
            raise ConfigError(
                f"the settings record zone offset bounds {bounds}, not this version's {list(ZONE_OFFSET_RANGE)} K. "
                "Fix: train again with this version"
            )
        return cls(**d)

    @property
    def seed(self) -> int:
        """The run's seed (``run.seed``)."""
        return self.run.seed

    def as_dict(self) -> dict[str, Any]:
        """The settings as JSON-able values (``actions``, ``objective``, ``n_envs`` and ``cells`` left out at
        their defaults, so checkpoints and study stages made before the fields existed keep their identity)."""
        d = asdict(self)
        for name in ("net_arch", "residual_scale", "demonstration_noise"):
            d[name] = list(getattr(self, name))
        if d["actions"] == "paper":  # the offset settings only matter with the extended actions
            for name in ("actions", "prior_zone_offset", "zone_offset_scale"):
                d.pop(name)
        elif not self.residual:
            # the agent's [-1, 1] action maps onto the offset bounds, which became -1..+1 K
            # (from 0..+1 K): such runs are not those of earlier versions (a residual run's
            # offset, prior ± scale, never reached the old bound and keeps its identity)
            from vavlab.control.hybrid import ZONE_OFFSET_RANGE

            d["zone_offset_range"] = list(ZONE_OFFSET_RANGE)
        if d["objective"] == "energy":
            d.pop("objective")
        if d["n_envs"] == 1:
            d.pop("n_envs")
        if d["cells"] is None:  # one episode setting, as before the fields existed
            d.pop("cells")
            d.pop("cell_days")
        elif d["cell_days"] is not None:
            d["cell_days"] = list(d["cell_days"])
        return d

    def residual_spec(self):
        """The :class:`vavlab.rl.residual.ResidualSpec` of a residual run (None otherwise)."""
        if not self.residual:
            return None
        from vavlab.rl.residual import PriorSettings, ResidualSpec

        if self.residual_prior == "search":
            assert self.search_params is not None
            settings = PriorSettings.from_search_file(self.search_params)
        else:
            settings = PriorSettings()
        scale = tuple(self.residual_scale)
        if self.actions == "extended" and len(scale) == 3:
            # zone offset: the prior's offset moved by up to ±zone_offset_scale (bounds −1 to +1 K)
            scale += (float(self.zone_offset_scale),)
            settings = settings.with_zone_offset(self.prior_zone_offset)
        return ResidualSpec(prior=self.residual_prior, scale=scale, settings=settings)


#: Learning rewards (:attr:`TrainConfig.learning_reward`).
LEARNING_REWARDS = ("eq2", "kpi")

#: Objectives of the learning reward's energy term (:attr:`TrainConfig.objective`).
OBJECTIVES = ("energy", "cost")

#: The residual scales of SWT [K], OA damper, valve by action set, when not given
#: (:class:`TrainConfig` ``residual_scale``; 0: the prior's action).
RESIDUAL_SCALE: Mapping[str, tuple[float, ...]] = MappingProxyType(
    {"paper": (3.0, 0.5, 0.5), "extended": (0.0, 0.0, 0.0), "g36": (2.0, 3.0, 1.0)}
)

#: The ``"kpi"`` learning reward's comfort weight [kWh per K·h] by action set, when not given
#: (:class:`TrainConfig` ``comfort_weight``).
COMFORT_WEIGHT: Mapping[str, float] = MappingProxyType({"paper": 10.0, "extended": 100.0, "g36": 100.0})
