"""A gymnasium environment over a distribution of cells (:mod:`vavlab.env.cells`).

:class:`MultiCellEnv` holds one :class:`~vavlab.env.gym_env.AHUSupervisoryEnv` per cell, each
in its own work folder, built the first time its cell is drawn (the first cell's at
construction: it gives the spaces). ``reset(seed=...)`` draws the episode's cell uniformly with
the environment's own ``np_random`` (the same seed gives the same cell, the same sequence of
resets the same sequence of cells) and resets that cell's environment with a seed drawn from
the same generator; ``step`` and ``expert_step`` go to it. Every ``info`` has ``"cell"`` (the
cell's name) and ``"period"`` (the episode's days).

Episodes are the whole cell period by default. With ``episode_days=(lo, hi)`` an episode is a
window of ``lo``–``hi`` consecutive days (drawn uniformly, both included; the whole period when
it is shorter) at a uniformly drawn start inside the cell's period, run through the cell
environment's ``period`` reset option, so a month-long cell costs a week's simulation. A window
is drawn per reset; it starts on any weekday, and one with no operating hour (a weekend)
is drawn again.

All cells must give the same observation and action spaces. The ``"portable"`` observation has
one length on any building; ``"paper"`` and ``"vavlab"`` grow with the zone count, so they are
accepted only where every cell has the same building (the generated small office and its
variants count as one: the same five zones). The action space's damper bound comes from the
plant design: cells whose spaces differ are refused when the second is built.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from datetime import timedelta
from pathlib import Path
from typing import Any

import gymnasium as gym

from vavlab.control.schedule import StudySchedule
from vavlab.env.cells import Cell, check_cells
from vavlab.env.gym_env import AHUSupervisoryEnv
from vavlab.errors import CallOrderError, ConfigError
from vavlab.spec import Period, RunSpec

__all__ = ["MultiCellEnv"]


class MultiCellEnv(gym.Env):
    """The supervisory environment over ``cells``, one cell per episode (module doc).

    Parameters
    ----------
    cells : sequence of Cell
        E.g. ``CellSet.load("default").train``.
    base : RunSpec, optional
        Every setting but the weather, building and period of the cells' specs (default ``RunSpec()``).
    work_dir : path, optional
        Folder of the cells' models, variants and EnergyPlus output (default: a temporary folder).
    episode_days : (int, int), optional
        Shortest and longest episode window [days] (None: the whole cell period).
    observation, actions, control_step_s, cooling_setpoint, schedule
        As :class:`~vavlab.env.gym_env.AHUSupervisoryEnv`.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        cells: Sequence[Cell],
        *,
        base: RunSpec | None = None,
        work_dir: str | Path | None = None,
        episode_days: tuple[int, int] | None = None,
        observation: str = "portable",
        actions: str = "paper",
        control_step_s: float = 1800.0,
        cooling_setpoint: float = 24.0,
        schedule: StudySchedule | None = None,
    ) -> None:
        super().__init__()
        self.cells = check_cells(cells)
        self.base = base or RunSpec()
        if observation != "portable":
            first = self.cells[0]
            other = next((c for c in self.cells if _zones_key(c) != _zones_key(first)), None)
            if other is not None:
                raise ConfigError(
                    f"the '{observation}' observation's length depends on the building's zones, and cells "
                    f"{first.describe()} and {other.describe()} have different buildings. Fix: "
                    "observation='portable' (--observation portable; the same 24 values on any building), or "
                    "cells of one building"
                )
        if episode_days is not None:
            lo, hi = (int(v) for v in episode_days)
            if not 1 <= lo <= hi:
                raise ConfigError(
                    f"episode_days must be (shortest, longest) with 1 <= shortest <= longest, got {episode_days}"
                )
            episode_days = (lo, hi)
        self.episode_days = episode_days
        self._tmp = None
        if work_dir is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="vavlab-cells-")
            work_dir = self._tmp.name
        self.work_dir = Path(work_dir)
        self._kwargs: dict[str, Any] = dict(
            observation=observation,
            actions=actions,
            control_step_s=control_step_s,
            cooling_setpoint=cooling_setpoint,
            schedule=schedule,
        )
        self._envs: dict[int, AHUSupervisoryEnv] = {}
        self._current = 0
        self._period: Period = self.cells[0].period
        first_env = self._env(0)
        self.observation_space = first_env.observation_space
        self.action_space = first_env.action_space
        self.observation_variant = first_env.observation_variant
        self.cooling_setpoint = first_env.cooling_setpoint
        self._episode_open = False

    # ------------------------------------------------------------------ cells
    def cell_spec(self, k: int) -> RunSpec:
        """The run spec of cell ``k`` (its variant's IDF written into the work folder)."""
        return self.cells[k].run_spec(self.base, work_dir=self.work_dir)

    def _env(self, k: int) -> AHUSupervisoryEnv:
        if k not in self._envs:
            cell = self.cells[k]
            env = AHUSupervisoryEnv(self.cell_spec(k), work_dir=self.work_dir / "cells" / f"{k:03d}", **self._kwargs)
            if self._envs:
                ref_k = min(self._envs)
                ref = self._envs[ref_k]
                for what in ("observation_space", "action_space"):
                    if getattr(env, what) != getattr(ref, what):
                        env.close()
                        raise ConfigError(
                            f"cells {self.cells[ref_k].describe()} and {cell.describe()} give different {what}s "
                            f"({getattr(ref, what)} and {getattr(env, what)}): one learner cannot act on both. Fix: "
                            "cells whose buildings share the plant design (e.g. small-office variants, sized by ACH), "
                            "and observation='portable' across buildings"
                        )
            self._envs[k] = env
        return self._envs[k]

    @property
    def cell(self) -> Cell:
        """The cell of the current (or, before the first reset, the first) episode."""
        return self.cells[self._current]

    @property
    def current(self) -> AHUSupervisoryEnv:
        """The environment of :attr:`cell`."""
        return self._env(self._current)

    # what wrappers and the trainer read of the environment: the current cell's
    @property
    def design(self):
        return self.current.design

    @property
    def actions(self):
        return self.current.actions

    @property
    def schedule(self):
        return self.current.schedule

    @property
    def names(self):
        return self.current.names

    @property
    def run_spec(self) -> RunSpec:
        return self.current.run_spec

    @property
    def control_observation(self):
        return self.current.control_observation

    # ------------------------------------------------------------------ gymnasium API
    def _draw_period(self, whole: Period) -> Period:
        if self.episode_days is None:
            return whole
        lo, hi = self.episode_days
        for _ in range(100):
            days = min(int(self.np_random.integers(lo, hi + 1)), whole.days)
            offset = int(self.np_random.integers(0, whole.days - days + 1))
            first = whole.first + timedelta(days=offset)
            last = first + timedelta(days=days - 1)
            if any((first + timedelta(days=d)).weekday() < 5 for d in range(days)):  # an operating day
                return Period(f"{first:%m-%d}", f"{last:%m-%d}")
        raise ConfigError(f"no window of {lo}-{hi} days of {whole} holds a weekday. Fix: longer episode_days")

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if options:
            raise ConfigError(f"MultiCellEnv.reset takes no options, got {sorted(options)}. Fix: leave them out")
        if self._episode_open:
            self.current.close_system()
        self._current = int(self.np_random.integers(len(self.cells)))
        self._period = self._draw_period(self.cell.period)
        inner_seed = int(self.np_random.integers(0, 2**31 - 1))
        obs, info = self.current.reset(seed=inner_seed, options={"period": self._period})
        self._episode_open = True
        return obs, self._info(info)

    def _info(self, info: dict[str, Any]) -> dict[str, Any]:
        info["cell"] = self.cell.name
        info["period"] = str(self._period)
        return info

    def _forward(self, out):
        obs, r, terminated, truncated, info = out
        if terminated or truncated:
            self._episode_open = False
        return obs, r, terminated, truncated, self._info(info)

    def step(self, action):
        if not self._episode_open:
            raise CallOrderError("step() called before reset() or after the episode ended; call reset()")
        return self._forward(self.current.step(action))

    def expert_step(self):
        """:meth:`AHUSupervisoryEnv.expert_step` of the current cell."""
        if not self._episode_open:
            raise CallOrderError("expert_step() called before reset() or after the episode ended; call reset()")
        return self._forward(self.current.expert_step())

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None
        super().close()


def _zones_key(cell: Cell) -> tuple[str, ...]:
    """Cells with equal keys have the same zones: every small-office variant, or one model file."""
    return ("small-office",) if cell.is_small_office else cell.building_key
