"""Training presets: named sets of :class:`~vavlab.rl.config.TrainConfig` settings.

The presets (:data:`PRESETS`, ``TrainConfig.from_preset(name, **overrides)``, ``vavlab train
--preset``):

- ``paper``: Table 2 exactly (the defaults of :class:`TrainConfig`): the 25-value Table 3
  observation, Eq. 2 unscaled, ``ent_coef="auto"``, γ 0.99, the A2006 30-min-mean warm start;
- ``vavlab``: this project's recipe: residual actions around a physics prior
  (:mod:`vavlab.rl.residual`: the ``reference`` rule, or with ``search_params`` the rule tuned
  by ``vavlab search``; the actor starts at the prior), demonstrations the agent can reproduce
  (the prior's own episode and one of held random corrections), a learning reward aligned with
  the KPIs (``learning_reward="kpi"``: energy plus 10 kWh per K·h of occupied deviation from
  the 23–25 °C band; Eq. 2 is still recorded), the calendar features
  (``observation="vavlab"``), fixed physical input scaling, the reward ×0.1, a small fixed α
  0.003, γ 0.95, 3-step returns (SB3's ``NStepReplayBuffer``), learning rate 3e-4, batch 256,
  2 gradient steps per step, 4 episodes (3 online, then the deployment; more episodes did not
  lower the validation energy in the probes, see CHANGELOG), no offline gradient steps before
  the first online episode (so ``ep_000`` is the prior itself). Its evaluation is :mod:`vavlab.protocol`;
- ``portable``: the ``vavlab`` recipe for a supervisor that travels: Guideline 36 as the prior
  (``actions="g36"``: the residual adjusts G36's SAT and chilled-water set points and the zone
  cooling set point, G36 runs the fan, the boxes and its economizer, so the untrained policy *is*
  G36 on any building), the ``"portable"`` observation (zone aggregates, the same 24 values on
  any building), comfort weight 100 kWh per K·h, trained over the train cells of the default
  cell set (:mod:`vavlab.env.cells`: Chicago, four small-office variants, May–September), each
  episode a random 7–10-day window of one cell, 10 episodes (two demonstrations of G36 itself and
  of held random corrections, 8 online, the last the deployment on the first train cell).

Both presets store the end of the period as a time limit (``truncated``), not a terminal
state (so the learner bootstraps through it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from vavlab.errors import ConfigError
from vavlab.rl.config import TrainConfig


@dataclass(frozen=True)
class TrainPreset:
    """A named set of :class:`TrainConfig` settings (read-only).

    Attributes
    ----------
    name : str
    summary : str
        One line on what the preset is for.
    settings : Mapping
        TrainConfig field -> value; fields not named keep the paper's defaults.
    """

    name: str
    summary: str
    settings: Mapping[str, Any]

    def config(self, **overrides: Any) -> TrainConfig:
        """A TrainConfig with this preset's settings and ``overrides`` (None values ignored)."""
        given = {k: v for k, v in overrides.items() if v is not None}
        if "preset" in given:
            raise ConfigError("'preset' is set by the preset itself; pass the other settings as overrides")
        return TrainConfig(**{**self.settings, **given, "preset": self.name})


#: The settings of the ``vavlab`` recipe (the ``portable`` preset changes a few of them).
_VAVLAB: dict[str, Any] = {
    "observation": "vavlab",
    "normalize_observations": True,
    "demonstrations": "reference",
    "reward_scale": 0.1,
    "ent_coef": 0.003,
    "gamma": 0.95,
    "n_steps": 3,
    "residual": True,
    "demonstration_noise": (0.3,),
    "learning_rate": 3e-4,
    "batch_size": 256,
    "gradient_steps": 2,
    "learning_reward": "kpi",
    "episodes": 4,
    # no offline gradient steps before the first online episode: against a critic that has seen
    # nothing yet they moved the actor off its prior (protocol, seed 1: ep_000 used 1154 kWh on
    # June against the prior's 958, tdis 0.18)
    "initial_gradient_steps": 0,
}

#: The training presets, by name.
PRESETS: Mapping[str, TrainPreset] = MappingProxyType(
    {
        "paper": TrainPreset(
            "paper",
            "Table 2 of the paper exactly: Table 3 observation, Eq. 2 unscaled, auto entropy, A2006 warm start",
            MappingProxyType({}),
        ),
        "vavlab": TrainPreset(
            "vavlab",
            "residual SAC around a physics prior with a KPI-aligned learning reward",
            MappingProxyType(dict(_VAVLAB)),
        ),
        "portable": TrainPreset(
            "portable",
            "residual SAC around Guideline 36 over climates, months and buildings (portable observation)",
            MappingProxyType(
                {
                    **_VAVLAB,
                    "observation": "portable",
                    "actions": "g36",
                    "comfort_weight": 100.0,
                    "episodes": 10,
                    "cells": "default",
                    "cell_days": (7, 10),
                }
            ),
        ),
    }
)


def preset(name: str) -> TrainPreset:
    """The preset ``name`` (ConfigError naming the choices if unknown)."""
    key = str(name).strip().lower()
    if key not in PRESETS:
        raise ConfigError(f"unknown training preset '{name}'. Fix: choose one of {', '.join(PRESETS)}")
    return PRESETS[key]
