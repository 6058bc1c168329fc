"""``vavlab search``: tune the search rule by CMA-ES (:func:`vavlab.tuning.tune_search`)."""

from __future__ import annotations

import argparse
import json
import sys

from vavlab.cli.common import (
    add_cost_arguments,
    add_objective_argument,
    add_sizing_arguments,
    check_out,
    interrupted,
    spec_from_args,
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab search`` to ``subparsers``."""
    p = subparsers.add_parser(
        "search",
        help="tune the search rule (8 parameters; --family precool: 12) by CMA-ES on the validation period "
        "(default June); --hindsight: on a test period, as a bound",
    )
    p.add_argument("--out", required=True, help="output folder (search.json, history.parquet, history.csv)")
    p.add_argument("--start", default=None, help="first validation day MM-DD (default 06-01)")
    p.add_argument("--end", default=None, help="last validation day MM-DD (default 06-30)")
    p.add_argument(
        "--family",
        default="default",
        choices=("default", "precool"),
        help="rule family: default (8 parameters, SAT rule) or precool (and zone-setpoint pre-cool/peak "
        "offsets and a peak SWT floor around the peak-price window of --price dynamic; constant: no window)",
    )
    p.add_argument(
        "--hindsight",
        action="store_true",
        help="tune on the TEST period given by --start/--end (required) as a hindsight bound: an upper bound "
        "on what any policy of the family reaches there, labelled so, not a controller",
    )
    p.add_argument(
        "--start-from",
        default=None,
        metavar="SEARCH_JSON",
        help="start CMA-ES at the parameters of this search.json (same family; default: the family's own "
        "start), e.g. a hindsight search from the rule tuned on June",
    )
    p.add_argument("--weather", default=None, help="EPW file (default: Chicago O'Hare TMY3)")
    p.add_argument("--building", default=None, help="EnergyPlus model (default: generated small office)")
    p.add_argument("--budget", type=int, default=48, help="evaluations at most, in whole generations (default 48)")
    p.add_argument("--popsize", type=int, default=8, help="CMA-ES candidates per generation (default 8)")
    p.add_argument("--jobs", type=int, default=1, help="evaluations at once, worker processes (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of CMA-ES and the runs (default 0)")
    p.add_argument(
        "--sigma0", type=float, default=0.1, help="initial CMA-ES step, share of each parameter's range (default 0.1)"
    )
    add_sizing_arguments(p)
    add_cost_arguments(p)
    add_objective_argument(p, "what the search minimises on the validation period, with the comfort penalty")
    p.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="continue from the history in --out (default) or start afresh",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vavlab.control.search import HINDSIGHT_LABEL
    from vavlab.errors import ConfigError
    from vavlab.tuning import OBJECTIVE_UNITS, tune_search

    check_out(args)
    if args.hindsight and (args.start is None or args.end is None):
        raise ConfigError(
            "--hindsight tunes on the test period itself, which has no default. "
            "Fix: give it with --start MM-DD --end MM-DD (e.g. --start 07-01 --end 07-31)"
        )
    if args.start is None:
        args.start = "06-01"
    if args.end is None:
        args.end = "06-30"
    spec = spec_from_args(args)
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
            objective=args.objective,
            family=args.family,
            hindsight=args.hindsight,
            start_from=args.start_from,
        )
    except KeyboardInterrupt:
        return interrupted("search", "evaluations done", args.out)
    head: dict = {"controller": "search", "family": args.family}
    if result.hindsight:
        head = {**head, "hindsight": True, "label": HINDSIGHT_LABEL}
    print(json.dumps({**head, "parameters": result.settings.to_dict(), **result.kpis}, indent=2))
    if not result.feasible:
        print(
            "vavlab search: warning: no candidate held the comfort limits on the validation period; "
            "search.json holds the least penalised one. Fix: a larger --budget",
            file=sys.stderr,
        )
    if args.family == "precool" and getattr(result.settings, "peak_window", None) is None:
        print(
            f"vavlab search: note: price {spec.cost.price} has no peak window: the precool offsets are 0 and "
            "there is no SWT floor (the family acts as the default one). Fix: --price dynamic",
            file=sys.stderr,
        )
    if result.hindsight:
        print(
            f"vavlab search: {HINDSIGHT_LABEL.upper()}: tuned on {spec.start} to {spec.end}, the period it is "
            "evaluated on; its KPIs bound what the family reaches there (vavlab simulate refuses it without "
            "--allow-hindsight-bound)"
        )
    print(
        f"{len(result.history)} evaluations ({result.reused} from an earlier run), objective "
        f"{result.objective:.2f} {OBJECTIVE_UNITS[result.objective_name]}; {result.search_json} "
        f"({result.wall_time_s:.0f} s)"
    )
    return 0
