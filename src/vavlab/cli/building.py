"""``vavlab building``: write the generated DOE small office EnergyPlus model."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab building`` to ``subparsers``."""
    p = subparsers.add_parser("building", help="write the generated DOE small office EnergyPlus model")
    p.add_argument("--out", required=True, help="IDF file to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vavlab.building import write_small_office

    path = write_small_office(args.out)
    print(f"wrote {path}")
    return 0
