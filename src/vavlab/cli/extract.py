"""``vavlab extract``: IF-THEN rules from a DRL deployment (:func:`vavlab.api.extract_rules`)."""

from __future__ import annotations

import argparse

from vavlab.cli.common import check_out


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab extract`` to ``subparsers``."""
    p = subparsers.add_parser("extract", help="extract IF-THEN rules from a DRL deployment (regression trees)")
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
        "Default: kept for paper-action models, as in the paper; left out for extended- and g36-action models "
        "(g36: the measured SAT, SWT and zone temperatures from the SAT, chilled-water and zone offsets' trees)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vavlab.api import extract_rules

    check_out(args)
    # the teacher of --refine: the deployment's model (extract_rules's default, as here always)
    result = extract_rules(
        args.from_dir,
        out_dir=args.out,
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
