"""The top parser of ``vavlab``, built from the command modules."""

from __future__ import annotations

import argparse

from vavlab.cli import building, extract, protocol, reproduce, search, simulate, sweep, train

#: The commands in the order ``vavlab --help`` lists them.
COMMANDS = (building, simulate, train, extract, reproduce, search, sweep, protocol)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; a parsed command's ``args.func`` is its module's ``run``."""
    parser = argparse.ArgumentParser(prog="vavlab", description="Supervisory control of multi-zone VAV AHUs.")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser
