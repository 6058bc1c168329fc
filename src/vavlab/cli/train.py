"""``vavlab train``: train the SAC supervisory agent, then deploy it (:func:`vavlab.api.train`)."""

from __future__ import annotations

import argparse
import json

from vavlab.cli.common import (
    add_cost_arguments,
    add_objective_argument,
    add_sizing_arguments,
    check_out,
    spec_from_args,
    warn_undersized,
)
from vavlab.control.hybrid import ACTION_SETS
from vavlab.errors import ConfigError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab train`` to ``subparsers``."""
    from vavlab.spec import RunSpec

    DEFAULT = RunSpec()  # noqa: N806 (the defaults shown in --help)
    p = subparsers.add_parser("train", help="train the SAC supervisory agent (A2006 warm start), then deploy it")
    p.add_argument(
        "--episodes",
        type=int,
        default=None,
        help="episodes incl. the final deployment (default: the preset's, paper 20, vavlab 4, portable 10)",
    )
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--building", default=None, help="EnergyPlus model (default: generated small office)")
    p.add_argument("--start", default=None, help=f"first day of an episode MM-DD (default {DEFAULT.start})")
    p.add_argument("--end", default=None, help=f"last day of an episode MM-DD (default {DEFAULT.end})")
    p.add_argument("--seed", type=int, default=0)
    add_sizing_arguments(p)
    add_cost_arguments(p)
    add_objective_argument(p, "what the learning reward's energy term measures")
    p.add_argument(
        "--preset",
        choices=["paper", "vavlab", "portable"],  # vavlab.rl.presets.PRESETS (not imported here: torch)
        default="vavlab",
        help="training settings: vavlab (default: residual actions around a physics prior, KPI-aligned "
        "learning reward; see docs/usage.md 'Training presets'), portable (residuals around Guideline 36, "
        "the portable observation, over the default cell set's climates, months and buildings) or paper "
        "(Table 2 exactly); the options below override it",
    )
    p.add_argument(
        "--search-params",
        default=None,
        help="vavlab preset: learn residuals around the search rule tuned by `vavlab search` "
        "(its search.json) instead of the reference rule",
    )
    p.add_argument(
        "--actions",
        choices=list(ACTION_SETS),
        default=None,
        help="supervisory actions: paper (SWT, OA damper, cooling valve; the presets' default), extended "
        "(and a common zone cooling-setpoint offset, -1 to +1 K; comfort still measured against 23-25 °C) or "
        "g36 (Guideline 36 runs the plant; offsets of its SAT ±2 K, chilled-water ±3 K and zone cooling ±1 K "
        "setpoints, the zero action is G36; with the vavlab preset the residual's prior is G36)",
    )
    p.add_argument(
        "--reward-scale",
        type=float,
        default=None,
        help="factor on the rewards SAC learns from (paper: 1, Eq. 2 as is; vavlab: 0.1)",
    )
    p.add_argument(
        "--normalize-observations",
        action="store_true",
        help="scale observations by fixed physical ranges inside the networks (paper: off; vavlab: on)",
    )
    p.add_argument(
        "--bc-steps",
        type=int,
        default=None,
        help="behaviour-cloning steps of the actor on the demonstrations (default 0, as in the paper)",
    )
    p.add_argument(
        "--ent-coef",
        default=None,
        help="SAC entropy coefficient: auto, auto_<initial> (e.g. auto_0.01) or a number (paper: auto; vavlab: 0.003)",
    )
    p.add_argument(
        "--n-envs",
        type=int,
        default=None,
        help="environments simulated at once, each in its own process (default 1); --episodes minus 1 must be "
        "a multiple of it (e.g. --n-envs 2 --episodes 5); such a run cannot be resumed",
    )
    p.add_argument(
        "--cells",
        default=None,
        help="train over the train cells of a cell set: a TOML file or 'default' (each episode one cell drawn at "
        "random; --weather, --building, --start and --end then do not apply; see docs/usage.md 'Training over cells')",
    )
    p.add_argument(
        "--cell-days",
        default=None,
        help="with --cells: episodes of a random window of LO-HI days of the drawn cell's period (e.g. 7-14; "
        "default: the whole period)",
    )
    p.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="continue from the last checkpoint in --out (default) or start afresh",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--out", required=True, help="output folder (model.zip, episodes.csv, checkpoints/, tb/, deployment/)"
    )
    p.set_defaults(func=run)


def _ent_coef(text: str) -> str | float:
    """SB3 entropy coefficient: 'auto', 'auto_<initial>' or a number."""
    value = text.strip()
    if value == "auto" or value.startswith("auto_"):
        return value
    try:
        return float(value)
    except ValueError:
        raise ConfigError(
            f"--ent-coef '{text}' must be 'auto', 'auto_<initial value>' (e.g. auto_0.01) or a number"
        ) from None


def _cell_days(text: str) -> tuple[int, int]:
    """``--cell-days`` ``LO-HI`` (or one number N: N-N)."""
    parts = text.strip().split("-")
    try:
        days = [int(p) for p in parts]
    except ValueError:
        days = []
    if len(days) not in (1, 2):
        raise ConfigError(f"--cell-days '{text}' must be LO-HI whole days (e.g. 7-14) or one number of days")
    return (days[0], days[-1])


def run(args: argparse.Namespace) -> int:
    from vavlab.api import train

    check_out(args)
    from vavlab.rl.presets import preset

    over_cells = args.cells is not None or preset(args.preset).settings.get("cells") is not None
    if over_cells:
        ignored = [f"--{k}" for k in ("weather", "building", "start", "end") if getattr(args, k) is not None]
        if ignored:
            raise ConfigError(
                f"--cells (or the preset's cells) gives each episode's weather, building and period, so "
                f"{', '.join(ignored)} would not apply. Fix: leave them out, or train on one setting without cells"
            )
    elif args.cell_days is not None:
        raise ConfigError("--cell-days sets the episodes over cells. Fix: give --cells too, or leave --cell-days out")
    spec = spec_from_args(args)
    # The preset's settings, with only the options given on the command line on top (None: the preset's).
    given = {
        "episodes": args.episodes,
        "run": spec,
        "reward_scale": args.reward_scale,
        "normalize_observations": True if args.normalize_observations else None,
        "behavior_cloning_steps": args.bc_steps,
        "ent_coef": _ent_coef(args.ent_coef) if args.ent_coef is not None else None,
        "residual_prior": "search" if args.search_params else None,
        "search_params": args.search_params,
        "actions": args.actions,
        "objective": args.objective,
        "n_envs": args.n_envs,
        "cells": args.cells,
        "cell_days": _cell_days(args.cell_days) if args.cell_days is not None else None,
    }
    overrides = {k: v for k, v in given.items() if v is not None}
    result = train(out_dir=args.out, preset=args.preset, resume=args.resume, progress=not args.quiet, **overrides)
    cols = ["episode", "kind", "energy_total_kWh", "zat_violation", "sat_violation", "reward", "wall_s"]
    print(result.episodes[cols].to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    print(json.dumps({"controller": "drl", **result.deployment_kpis}, indent=2))
    deployed = result.out_dir / "deployment" / "kpis.json"
    if deployed.is_file():
        warn_undersized(json.loads(deployed.read_text(encoding="utf-8")).get("capacity"))
    print(f"model {result.model_path}; deployment in {result.out_dir / 'deployment'} ({result.wall_time_s:.0f} s)")
    return 0
