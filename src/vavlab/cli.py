"""Command-line interface: ``vavlab <command> ...`` (thin: parses, then calls the library)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vavlab.errors import ConfigError, VavlabError


def _building(args: argparse.Namespace) -> int:
    from vavlab.building import write_small_office

    path = write_small_office(args.out)
    print(f"wrote {path}")
    return 0


def _run_spec(**fields: Any) -> Any:
    from vavlab.spec import RunSpec

    return RunSpec(**{k: v for k, v in fields.items() if v is not None})


def _check_out(args: argparse.Namespace) -> None:
    """``--out`` must be a folder that can be written: checked before any work."""
    from vavlab.io.runfolder import check_out_dir

    check_out_dir(args.out, create=False)


def _add_sizing_arguments(p: argparse.ArgumentParser) -> None:
    """``--sizing`` and ``--ach`` (the plant sizing of :class:`vavlab.spec.RunSpec`)."""
    p.add_argument(
        "--sizing",
        choices=("auto", "loads", "ach"),
        default=None,
        help="plant sizing: loads = from the building's design-day cooling loads (EnergyPlus zone "
        "sizing), ach = air changes per hour (--ach), auto (default) = the documented 4/6 ACH "
        "design for the generated small office, loads for any --building",
    )
    p.add_argument(
        "--ach",
        type=float,
        default=None,
        help="air changes per hour of every zone with --sizing ach (default: 4, 6 for the small office's east/west)",
    )


def _sizing_fields(args: argparse.Namespace) -> dict[str, Any]:
    sizing = args.sizing
    if args.ach is not None and sizing is None:
        sizing = "ach"  # --ach alone means sizing by air changes
    return {"sizing": sizing, "ach": args.ach}


def _warn_undersized(capacity: dict[str, Any] | None) -> None:
    from vavlab.kpi.capacity import overcooled_message, undersized_message

    for message in (undersized_message(capacity or {}), overcooled_message(capacity or {})):
        if message:
            print(message, file=sys.stderr)


def _simulate(args: argparse.Namespace) -> int:
    from vavlab.controllers import canonical_name, make_controller
    from vavlab.env.run import simulate

    _check_out(args)
    name = canonical_name(args.controller)
    files = {
        "drl": ("model", args.model, "--model DIR/model.zip (from `vavlab train --out DIR`)"),
        "rules": ("rules", args.rules, "--rules DIR/rules.json (from `vavlab extract --out DIR`)"),
        "search": ("params", args.params, "--params DIR/search.json (from `vavlab search --out DIR`)"),
    }
    kwargs = {}
    for owner, (key, value, hint) in files.items():
        if name == owner:
            if value is None:
                raise ConfigError(f"--controller {args.controller} needs {hint}")
            kwargs[key] = value
        elif value is not None:
            raise ConfigError(f"--{key} is only used with --controller {owner}, not '{args.controller}'")
    if args.allow_other_building:
        if name not in ("drl", "rules"):
            raise ConfigError(
                f"--allow-other-building is only used with --controller drl or rules, not '{args.controller}'"
            )
        kwargs["allow_other_building"] = True
    spec = _run_spec(
        start=args.start,
        end=args.end,
        weather=args.weather,
        building=args.building,
        hvac_step_s=args.hvac_step,
        timesteps_per_hour=args.timesteps_per_hour,
        seed=args.seed,
        **_sizing_fields(args),
    )
    ctrl = make_controller(name, **kwargs)
    result = simulate(ctrl, args.out, spec=spec, controller_inputs=kwargs, progress=not args.quiet)
    if name == "rules":
        import pandas as pd

        from vavlab.extract import load_rules, write_rule_usage

        decisions = pd.read_parquet(Path(args.out) / "decisions.parquet")
        write_rule_usage(load_rules(args.rules), decisions, args.out, start=spec.start, end=spec.end)
    print(json.dumps({"controller": result.controller, **result.kpis}, indent=2))
    _warn_undersized(result.extra.get("capacity"))
    print(f"results in {args.out} ({result.wall_time_s:.1f} s)")
    return 0


def _extract(args: argparse.Namespace) -> int:
    from vavlab.controllers import deployment_teacher
    from vavlab.extract import extract

    _check_out(args)
    teacher = deployment_teacher(args.from_dir) if args.refine > 0 else None
    result = extract(
        args.from_dir,
        args.out,
        teacher=teacher,
        refine=args.refine,
        weather=args.weather,
        start=args.start,
        end=args.end,
        seed=args.seed,
        max_leaves=args.max_leaves,
        deploy=args.deploy,
        exclude_own_measurement=args.exclude_own_measurement,
    )
    print(result.metrics.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    for action, rule_set in result.rules.rulesets.items():
        print(f"{action}: {len(rule_set.rules)} rules")
    if result.never_fired is not None:
        print(f"rules that never fired in deployment: {result.never_fired} (why: rule_usage.md)")
    if result.refinement is not None:
        cols = ["iteration", "energy_total_kWh", "zat_violation_degC", "tdis_Kh_per_zone", "energy_gap_pct"]
        cols += ["within_comfort_bounds", "feasible", "selected"]
        table = result.refinement.table
        print(table[[c for c in cols if c in table.columns]].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print(f"kept: iteration {result.refinement.selected} (refinement.csv)")
    print(
        f"rules in {args.out} (rules.json, rules.md, rules.py, rules.st, tree_metrics.csv; for a BAS: "
        "rules_testvectors.csv, rules.cxf.jsonld, VavlabRules.mo, points_ede.csv, points.ttl)"
    )
    return 0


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


def _train(args: argparse.Namespace) -> int:
    from vavlab.rl.train import TrainConfig, train

    _check_out(args)
    run = _run_spec(
        start=args.start,
        end=args.end,
        weather=args.weather,
        building=args.building,
        seed=args.seed,
        **_sizing_fields(args),
    )
    # The preset's settings, with only the options given on the command line on top.
    config = TrainConfig.from_preset(
        args.preset,
        episodes=args.episodes,
        run=run,
        reward_scale=args.reward_scale,
        normalize_observations=True if args.normalize_observations else None,
        behavior_cloning_steps=args.bc_steps,
        ent_coef=_ent_coef(args.ent_coef) if args.ent_coef is not None else None,
        residual_prior="search" if args.search_params else None,
        search_params=args.search_params,
        actions=args.actions,
    )
    result = train(config, args.out, resume=args.resume, progress=not args.quiet)
    cols = ["episode", "kind", "energy_total_kWh", "zat_violation", "sat_violation", "reward", "wall_s"]
    print(result.episodes[cols].to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    print(json.dumps({"controller": "drl", **result.deployment_kpis}, indent=2))
    deployed = result.out_dir / "deployment" / "kpis.json"
    if deployed.is_file():
        _warn_undersized(json.loads(deployed.read_text(encoding="utf-8")).get("capacity"))
    print(f"model {result.model_path}; deployment in {result.out_dir / 'deployment'} ({result.wall_time_s:.0f} s)")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    from vavlab.study import reproduce

    def stage_line(rec) -> None:
        state = "skipped (done before)" if rec.skipped else "done"
        tqdm.write(f"stage {rec.name:<8} {state:<21} {rec.wall_time_s:8.1f} s  -> {rec.folder}")

    _check_out(args)
    try:
        result = reproduce(
            args.out,
            quick=args.quick,
            weather=args.weather,
            seed=args.seed,
            seeds=args.seeds,
            jobs=args.jobs,
            engine=args.engine,
            address=args.address,
            force=args.force,
            **{k: v for k, v in _sizing_fields(args).items() if v is not None},
            progress=not args.quiet,
            on_stage=stage_line,
            protocol_dir=args.protocol,
        )
    except KeyboardInterrupt:
        print(
            f"vavlab reproduce: interrupted; finished stages are kept in {args.out}. Rerun the same command to resume.",
            file=sys.stderr,
        )
        return 130
    per_seed = result.extra.get("seed_kpis", {})
    if len(per_seed) > 1:
        for seed, by_key in per_seed.items():
            for key, k in by_key.items():
                print(
                    f"seed {seed:<4} {key:<13} total {k['energy_total_kWh']:8.1f} kWh  "
                    f"ZAT violation {k['zat_violation_degC']:7.2f} °C·h"
                )
        print("medians over the seeds:")
    for key, k in result.kpis.items():
        print(
            f"{key:<11} total {k['energy_total_kWh']:8.1f} kWh  fan {k['energy_fan_kWh']:7.1f}  "
            f"chiller {k['energy_chiller_kWh']:8.1f}  ZAT violation {k['zat_violation_degC']:7.2f} °C·h"
        )
    print(f"report: {result.report_md} and {result.report_html} ({result.wall_time_s:.0f} s)")
    return 0


def _search(args: argparse.Namespace) -> int:
    from vavlab.tuning import tune_search

    _check_out(args)
    spec = _run_spec(
        start=args.start,
        end=args.end,
        weather=args.weather,
        building=args.building,
        seed=args.seed,
        **_sizing_fields(args),
    )
    try:
        result = tune_search(
            args.out,
            spec=spec,
            budget=args.budget,
            popsize=args.popsize,
            jobs=args.jobs,
            seed=args.seed,
            sigma0=args.sigma0,
            resume=args.resume,
            progress=not args.quiet,
        )
    except KeyboardInterrupt:
        print(
            f"vavlab search: interrupted; evaluations done are kept in {args.out}. Rerun the same command to resume.",
            file=sys.stderr,
        )
        return 130
    print(json.dumps({"controller": "search", "parameters": result.settings.to_dict(), **result.kpis}, indent=2))
    if not result.feasible:
        print(
            "vavlab search: warning: no candidate held the comfort limits on the validation period; "
            "search.json holds the least penalised one. Fix: a larger --budget",
            file=sys.stderr,
        )
    print(
        f"{len(result.history)} evaluations ({result.reused} from an earlier run), objective "
        f"{result.objective:.2f} kWh; {result.search_json} ({result.wall_time_s:.0f} s)"
    )
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from vavlab.sweep import run_sweep

    try:
        result = run_sweep(
            args.spec, args.out, jobs=args.jobs, engine=args.engine, address=args.address, progress=not args.quiet
        )
    except KeyboardInterrupt:
        print(
            f"vavlab sweep: interrupted; finished trials are kept in {args.out}. Rerun the same command to resume.",
            file=sys.stderr,
        )
        return 130
    done = int((result.table["status"] == "done").sum())
    print(
        f"{len(result.trials)} trials: {done} done ({len(result.skipped)} found done before), "
        f"{len(result.failed)} failed or not run ({result.wall_time_s:.0f} s)"
    )
    for tid in result.failed:
        row = result.table.set_index("trial_id").loc[tid]
        print(f"  {row['status']}: {tid}: {row['error']}")
    print(f"summary: {result.summary_md} and {result.out_dir / 'summary.parquet'}")
    return 1 if result.failed else 0


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"0-4"`` -> (0, 1, 2, 3, 4); ``"0,2,5"`` -> (0, 2, 5); ``"3"`` -> (3,) (ConfigError otherwise)."""
    seeds: list[int] = []
    for part in str(text).split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        if not (lo.isdigit() and (not sep or hi.isdigit())):
            raise ConfigError(f"--seeds {text!r} is not a list of seeds. Fix: e.g. --seeds 0-4 or --seeds 0,1,2")
        first, last = int(lo), int(hi) if sep else int(lo)
        if last < first:
            raise ConfigError(f"--seeds {text!r}: the range {part} ends before it starts. Fix: e.g. 0-4")
        seeds += range(first, last + 1)
    return tuple(seeds)


def parse_baseline(
    text: str, *, option: str = "--baseline", example: str = "search:params=search.json", what: str = "controller"
) -> tuple[str, dict[str, str]]:
    """``"g36"`` -> ("g36", {}); ``"search:params=search.json"`` -> ("search", {"params": "search.json"})."""
    name, _, rest = str(text).partition(":")
    kwargs: dict[str, str] = {}
    for item in filter(None, (r.strip() for r in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"{option} {text!r}: {item!r} is not KEY=VALUE. Fix: e.g. {option} {example}")
        kwargs[key.strip()] = value.strip()
    if not name.strip():
        raise ConfigError(f"{option} {text!r} names no {what}. Fix: e.g. {option} {example.partition(':')[0]}")
    return name.strip(), kwargs


def _protocol(args: argparse.Namespace) -> int:
    from vavlab import protocol

    _check_out(args)
    kwargs: dict[str, Any] = {}
    if args.quick:
        kwargs.update(train_spec=protocol.QUICK_TRAIN, validation=protocol.QUICK_VALIDATION, tests=protocol.QUICK_TESTS)
    episodes = args.episodes if args.episodes is not None else (protocol.QUICK_EPISODES if args.quick else None)
    seeds = parse_seeds(args.seeds) if args.seeds is not None else ((0, 1) if args.quick else (0, 1, 2, 3, 4))
    baselines: list[Any] = (
        [parse_baseline(b) for b in args.baseline] if args.baseline else list(protocol.DEFAULT_BASELINES)
    )
    try:
        result = protocol.run_protocol(
            args.out,
            presets=tuple(
                parse_baseline(t, option="--preset", example="vavlab:actions=extended", what="preset")
                for t in (args.preset or ("vavlab",))
            ),
            seeds=seeds,
            baselines=baselines,
            episodes=episodes,
            select_every=args.select_every,
            jobs=args.jobs,
            engine=args.engine,
            progress=not args.quiet,
            search_params=args.search_params,
            **kwargs,
        )
    except KeyboardInterrupt:
        print(
            f"vavlab protocol: interrupted; finished trials are kept in {args.out}. Rerun the same command to resume.",
            file=sys.stderr,
        )
        return 130
    done = int((result.table["status"] == "done").sum())
    print(
        f"{len(result.table)} trials: {done} done ({len(result.skipped)} found done before), "
        f"{len(result.failed)} failed or not run ({result.wall_time_s:.0f} s)"
    )
    for tid in result.failed:
        row = result.table.set_index("trial_id").loc[tid]
        print(f"  {row['status']}: {tid}: {row['error']}")
    print(f"summary: {result.summary_md} and {result.out_dir / 'summary.parquet'}")
    return 1 if result.failed else 0


def build_parser() -> argparse.ArgumentParser:
    from vavlab.spec import RunSpec

    DEFAULT = RunSpec()  # noqa: N806 (the defaults shown in --help)
    parser = argparse.ArgumentParser(prog="vavlab", description="Supervisory control of multi-zone VAV AHUs.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("building", help="write the generated DOE small office EnergyPlus model")
    p.add_argument("--out", required=True, help="IDF file to write")
    p.set_defaults(func=_building)

    p = sub.add_parser("simulate", help="simulate one controller over a period")
    p.add_argument(
        "--controller",
        default="a2006",
        help="a2006, g36, reference, search (with --params), drl (with --model) or rules (alias re; with "
        "--rules); a2006/g36 with a fixed zone cooling-setpoint offset: e.g. g36+0.5K (within ±1 K)",
    )
    p.add_argument("--params", default=None, help="search.json for --controller search (from vavlab search)")
    p.add_argument("--model", default=None, help="SAC model zip for --controller drl (DIR/model.zip of train)")
    p.add_argument("--rules", default=None, help="rules.json for --controller rules (from vavlab extract)")
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--building", default=None, help="EnergyPlus model (default: generated small office)")
    p.add_argument("--start", default=None, help=f"first day MM-DD (default {DEFAULT.start})")
    p.add_argument("--end", default=None, help=f"last day MM-DD (default {DEFAULT.end})")
    p.add_argument(
        "--hvac-step", type=float, default=None, help=f"plant/controller step [s] (default {DEFAULT.hvac_step_s:g})"
    )
    p.add_argument(
        "--timesteps-per-hour",
        type=int,
        default=None,
        help=f"EnergyPlus zone steps per hour (default {DEFAULT.timesteps_per_hour})",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--allow-other-building",
        action="store_true",
        help="run a --model/--rules made on another building, its zones mapped by order (with a warning)",
    )
    _add_sizing_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_simulate)

    p = sub.add_parser("train", help="train the SAC supervisory agent (A2006 warm start), then deploy it")
    p.add_argument(
        "--episodes",
        type=int,
        default=None,
        help="episodes incl. the final deployment (default: the preset's, paper 20, vavlab 4)",
    )
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--building", default=None, help="EnergyPlus model (default: generated small office)")
    p.add_argument("--start", default=None, help=f"first day of an episode MM-DD (default {DEFAULT.start})")
    p.add_argument("--end", default=None, help=f"last day of an episode MM-DD (default {DEFAULT.end})")
    p.add_argument("--seed", type=int, default=0)
    _add_sizing_arguments(p)
    p.add_argument(
        "--preset",
        choices=["paper", "vavlab"],
        default="vavlab",
        help="training settings: vavlab (default: residual actions around a physics prior, KPI-aligned "
        "learning reward; see docs/usage.md 'Training presets') or paper (Table 2 exactly); the options below "
        "override it",
    )
    p.add_argument(
        "--search-params",
        default=None,
        help="vavlab preset: learn residuals around the search rule tuned by `vavlab search` "
        "(its search.json) instead of the reference rule",
    )
    p.add_argument(
        "--actions",
        choices=["paper", "extended"],
        default=None,
        help="supervisory actions: paper (SWT, OA damper, cooling valve; the presets' default) or extended "
        "(and a common zone cooling-setpoint offset, 0 to +1 K; comfort still measured against 23-25 °C)",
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
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="continue from the last checkpoint in --out (default) or start afresh",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--out", required=True, help="output folder (model.zip, episodes.csv, checkpoints/, tb/, deployment/)"
    )
    p.set_defaults(func=_train)

    p = sub.add_parser("extract", help="extract IF-THEN rules from a DRL deployment (regression trees)")
    p.add_argument(
        "--from",
        dest="from_dir",
        required=True,
        help="DRL deployment folder (decisions.parquet; model.zip for --refine), or the --out folder of "
        "`vavlab train` (its deployment/ is read)",
    )
    p.add_argument("--refine", type=int, default=0, help="closed-loop (DAgger) refinement iterations (default 0)")
    p.add_argument("--deploy", action="store_true", help="deploy the rules once and report rule usage")
    p.add_argument("--max-leaves", type=int, default=None, help="upper bound on the rules per action")
    p.add_argument("--weather", default=None, help="EPW for refinement runs (default: the deployment's)")
    p.add_argument("--start", default=None, help="refinement period start MM-DD (default: the deployment's)")
    p.add_argument("--end", default=None, help="refinement period end MM-DD (default: the deployment's)")
    p.add_argument(
        "--exclude-own-measurement",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="leave each action's own measured value out of its tree (the measured SWT from the SWT tree, the "
        "chilled-water flow from the valve tree, the zone temperatures from the zone-offset tree; docs/rules.md). "
        "Default: kept for paper-action models, as in the paper; left out for extended-action models",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_extract)

    p = sub.add_parser("reproduce", help="the whole study: baselines, SAC, DRL, rules, refined rules, report")
    p.add_argument("--out", required=True, help="study folder (one subfolder per stage; report.md, report.html)")
    p.add_argument("--quick", action="store_true", help="short demo: 07-03..07-05, 2 SAC episodes, 1 refinement")
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--seed", type=int, default=0, help="seed of the runs (the first training seed; default 0)")
    p.add_argument(
        "--seeds",
        type=int,
        default=1,
        help="training seeds SEED, SEED+1, ... (default 1: as before); more: DIR/seeds/<seed>/, the report "
        "shows every seed and the spread",
    )
    p.add_argument("--jobs", type=int, default=1, help="seeds at once (default 1: one after another here)")
    p.add_argument(
        "--engine",
        choices=("local", "ray", "serial"),
        default=None,
        help="where the seeds run: serial (default for --jobs 1), local process pool (default for --jobs > 1), "
        'ray (pip install "vavlab[ray]")',
    )
    p.add_argument("--address", default=None, help="Ray cluster address (--engine ray)")
    p.add_argument("--force", action="store_true", help="redo every stage (default: resume, skip finished stages)")
    p.add_argument(
        "--protocol",
        default=None,
        metavar="DIR",
        help="a `vavlab protocol --out DIR` folder the report shows (default: OUT/protocol when it holds "
        "summary.parquet); new protocol results rebuild the report",
    )
    _add_sizing_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser(
        "search",
        help="tune the search rule (8 parameters) by CMA-ES on the validation period (default June)",
    )
    p.add_argument("--out", required=True, help="output folder (search.json, history.parquet, history.csv)")
    p.add_argument("--start", default="06-01", help="first validation day MM-DD (default 06-01)")
    p.add_argument("--end", default="06-30", help="last validation day MM-DD (default 06-30)")
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--building", default=None, help="EnergyPlus model (default: generated small office)")
    p.add_argument("--budget", type=int, default=48, help="evaluations at most, in whole generations (default 48)")
    p.add_argument("--popsize", type=int, default=8, help="CMA-ES candidates per generation (default 8)")
    p.add_argument("--jobs", type=int, default=1, help="evaluations at once, worker processes (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of CMA-ES and the runs (default 0)")
    p.add_argument(
        "--sigma0", type=float, default=0.1, help="initial CMA-ES step, share of each parameter's range (default 0.1)"
    )
    _add_sizing_arguments(p)
    p.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="continue from the history in --out (default) or start afresh",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_search)

    p = sub.add_parser(
        "sweep",
        help="run many trials (controllers x presets x seeds x weather x buildings x "
        "periods) in parallel, resumable, with a summary per group",
    )
    p.add_argument("spec", help="sweep spec TOML (see examples/sweep_quick.toml)")
    p.add_argument("--out", required=True, help="sweep folder (trials/<id>/, summary.parquet, summary.md)")
    p.add_argument("--jobs", type=int, default=None, help="trials at once (default: the CPUs available)")
    p.add_argument(
        "--engine",
        choices=("local", "ray", "serial"),
        default="local",
        help='local: process pool (default); ray: Ray (pip install "vavlab[ray]"); '
        "serial: one after another in this process",
    )
    p.add_argument("--address", default=None, help="Ray cluster address (--engine ray; default: start a local one)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)

    p = sub.add_parser(
        "protocol",
        help="the evaluation protocol of learned supervisors: train on July, select the checkpoint on June, "
        "test on July, August and Tampa; baselines; median, IQM, bootstrap CIs, paired daily differences",
    )
    p.add_argument("--out", required=True, help="protocol folder (trials/, protocol.parquet, summary.parquet/.md)")
    p.add_argument(
        "--preset",
        action="append",
        default=None,
        metavar="PRESET[:KEY=VALUE,...]",
        help="training preset, one learned row each (repeat for several; default vavlab), with training "
        "settings overridden for variants and ablations, e.g. vavlab:actions=extended or "
        "vavlab:residual=false,label=no-residual (tuples as a/b/c); the row is named PRESET+KEY=VALUE unless "
        "label= names it",
    )
    p.add_argument("--seeds", default=None, help="training seeds, e.g. 0-4 or 0,1,2 (default 0-4; --quick: 0-1)")
    p.add_argument("--episodes", type=int, default=None, help="episodes per training run (default: the preset's)")
    p.add_argument(
        "--baseline",
        action="append",
        default=None,
        metavar="NAME[:KEY=VALUE,...]",
        help="baseline controller with its keyword arguments, e.g. g36 or search:params=search.json "
        "(repeat; default a2006, g36, reference; g36 is required)",
    )
    p.add_argument(
        "--search-params",
        default=None,
        help="search.json of `vavlab search` (tuned on the validation period): the vavlab preset learns its "
        "residuals around this rule, and a search baseline row is added",
    )
    p.add_argument(
        "--select-every", type=int, default=1, help="validate every k-th checkpoint, the last always (default 1)"
    )
    p.add_argument("--jobs", type=int, default=2, help="trials at once (default 2)")
    p.add_argument(
        "--engine", choices=("local", "ray", "serial"), default="local", help="local: process pool (default)"
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: two-day periods, seeds 0-1 and 3 episodes unless given",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_protocol)
    return parser


def _interrupted_line(args: argparse.Namespace) -> str:
    from vavlab.io.runfolder import INCOMPLETE

    out = getattr(args, "out", None)
    where = ""
    if out is not None and Path(out, INCOMPLETE).is_file():
        where = f"; {out} is marked incomplete ({INCOMPLETE}), rerun the command to redo it"
    return f"vavlab {args.command}: interrupted{where}"


def _warning_line(message, category, filename, lineno, line=None) -> str:  # noqa: ANN001 - warnings' hook
    return f"vavlab: warning: {message}\n"


def _bug_line(args: argparse.Namespace, exc: BaseException) -> str:
    return (
        f"vavlab {args.command}: internal error ({type(exc).__name__}), a bug in vavlab. "
        "Please report it on the project's issue tracker with the command and the traceback below."
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command. Exit codes: 0 done, 2 a :class:`~vavlab.errors.VavlabError` (bad input
    or settings, one line naming the fix) or an operating-system error (permissions, full disk),
    130 interrupted. Any other exception is a bug: one line asking to report it, then the
    exception propagates with its traceback."""
    import warnings

    args = build_parser().parse_args(argv)
    warnings.formatwarning = _warning_line  # one line per warning, no source line
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(_interrupted_line(args), file=sys.stderr)
        return 130
    except VavlabError as exc:
        print(f"vavlab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno is None:  # raised by code, not by the operating system: a bug
            print(_bug_line(args, exc), file=sys.stderr)
            raise
        # permissions, full disk, ...: name the file and the fix
        where = f" ({exc.filename})" if exc.filename else ""
        print(
            f"vavlab {args.command}: error: {exc.strerror or exc}{where}. "
            "Fix: check that the path exists and can be written, and that the disk has room",
            file=sys.stderr,
        )
        return 2
    except Exception as exc:
        print(_bug_line(args, exc), file=sys.stderr)
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
