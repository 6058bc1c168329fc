"""``vavlab sweep``: many trials from a TOML spec (:func:`vavlab.sweep.run_sweep`)."""

from __future__ import annotations

import argparse

from vavlab.cli.common import interrupted, print_trials


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab sweep`` to ``subparsers``."""
    p = subparsers.add_parser(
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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vavlab.sweep import run_sweep

    try:
        result = run_sweep(
            args.spec, args.out, jobs=args.jobs, engine=args.engine, address=args.address, progress=not args.quiet
        )
    except KeyboardInterrupt:
        return interrupted("sweep", "finished trials", args.out)
    return print_trials(result, len(result.trials))
