"""Command-line interface: ``vavlab <command> ...`` (thin: parses, then calls the library).

One module per command (:mod:`vavlab.cli.building`, ``simulate``, ``train``, ``extract``,
``reproduce``, ``search``, ``sweep``, ``protocol``), each with ``add_parser(subparsers)`` and
``run(args) -> int``; :mod:`vavlab.cli.parser` builds the top parser from them;
:mod:`vavlab.cli.common` holds the options and checks several commands share. :func:`main`
runs one command and turns its errors into exit codes.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from vavlab.cli.parser import build_parser
from vavlab.errors import VavlabError

__all__ = ["build_parser", "main"]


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
