"""``vavlab reproduce``: the whole study (:func:`vavlab.study.reproduce`)."""

from __future__ import annotations

import argparse

from vavlab.cli.common import add_sizing_arguments, check_out, interrupted, sizing_fields


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab reproduce`` to ``subparsers``."""
    p = subparsers.add_parser("reproduce", help="the whole study: baselines, SAC, DRL, rules, refined rules, report")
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
    add_sizing_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    from vavlab.study import reproduce

    def stage_line(rec) -> None:
        state = "skipped (done before)" if rec.skipped else "done"
        tqdm.write(f"stage {rec.name:<8} {state:<21} {rec.wall_time_s:8.1f} s  -> {rec.folder}")

    check_out(args)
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
            **{k: v for k, v in sizing_fields(args).items() if v is not None},
            progress=not args.quiet,
            on_stage=stage_line,
            protocol_dir=args.protocol,
        )
    except KeyboardInterrupt:
        return interrupted("reproduce", "finished stages", args.out)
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
