"""Errors raised by the EnergyPlus binding, the plain runner and the co-simulation driver."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from os import PathLike
from pathlib import Path

from vavlab.errors import EnergyPlusError

#: How many severe/fatal messages an :class:`EnergyPlusRunError` quotes at most.
MAX_QUOTED_MESSAGES = 10


class MissingInputFileError(EnergyPlusError, FileNotFoundError):
    """An input file (IDF, EPW) given to EnergyPlus does not exist."""

    def __init__(self, kind: str, path: str | PathLike[str], fix: str) -> None:
        self.kind = kind
        self.path = Path(path)
        super().__init__(f"{kind} file not found: {self.path}. Fix: {fix}")

    def __str__(self) -> str:  # FileNotFoundError would format (errno, strerror)
        return str(self.args[0])


def check_input_file(kind: str, path: str | PathLike[str], fix: str) -> Path:
    """Return ``path`` resolved, or raise :class:`MissingInputFileError` naming it and ``fix``."""
    p = Path(path).expanduser()
    if not p.is_file():
        raise MissingInputFileError(kind, p, fix)
    return p.resolve()


def read_err_messages(err_path: str | PathLike[str]) -> list[str]:
    """The severe and fatal messages of an EnergyPlus ``eplusout.err`` file.

    Each message is the ``** Severe  **`` or ``**  Fatal  **`` line with the
    ``**   ~~~   **`` continuation lines that follow it, joined by newlines.

    Parameters
    ----------
    err_path : path
        The ``.err`` file; a missing file gives an empty list.

    Returns
    -------
    list of str
    """
    p = Path(err_path)
    if not p.is_file():
        return []
    blocks: list[list[str]] = []
    in_block = False
    for raw in p.read_text(errors="replace").splitlines():
        line = raw.strip()
        if line.startswith(("** Severe  **", "**  Fatal  **")):
            blocks.append([line])
            in_block = True
        elif in_block and line.startswith("**   ~~~   **"):
            blocks[-1].append(line)
        else:
            in_block = False
    return ["\n".join(b) for b in blocks]


class EnergyPlusRunError(EnergyPlusError):
    """An EnergyPlus run failed; the message quotes its severe and fatal errors.

    Attributes
    ----------
    exit_code : int
        EnergyPlus's return code.
    err_path : Path
        The run's ``eplusout.err``.
    messages : list of str
        The severe/fatal messages with their continuation lines.
    """

    def __init__(self, exit_code: int, err_path: str | PathLike[str], context: str = "") -> None:
        self.exit_code = int(exit_code)
        self.err_path = Path(err_path)
        self.messages = read_err_messages(self.err_path)
        head = f"EnergyPlus failed (exit code {self.exit_code})"
        if context:
            head += f" {context}"
        if self.messages:
            quoted = self.messages[:MAX_QUOTED_MESSAGES]
            more = len(self.messages) - len(quoted)
            body = "\n".join(quoted)
            if more > 0:
                body += f"\n... and {more} more severe/fatal messages"
            text = f"{head}. Errors from {self.err_path}:\n{body}"
        elif self.err_path.is_file():
            text = f"{head}; {self.err_path} has no severe or fatal message, read it for details"
        else:
            text = f"{head}; no error file was written at {self.err_path}"
        super().__init__(text)


class UnknownNameError(EnergyPlusError, LookupError):
    """A name asked of the model does not exist; the message lists the closest names.

    Attributes
    ----------
    requested : str
        What was asked for.
    available : tuple of str
        Every name of that kind the model has.
    suggestions : tuple of str
        The closest names (``difflib.get_close_matches``).
    """

    kind = "name"

    def __init__(self, requested: str, available: Iterable[str], hint: str = "") -> None:
        self.requested = requested
        self.available = tuple(sorted(set(available)))
        self.suggestions = tuple(closest_names(requested, self.available))
        text = f"unknown {self.kind} {requested!r}"
        if self.suggestions:
            text += f"; closest available: {', '.join(repr(s) for s in self.suggestions)}"
        elif self.available:
            listed = self.available[:20]
            text += f"; available: {', '.join(repr(s) for s in listed)}"
            if len(self.available) > len(listed):
                text += f" (and {len(self.available) - len(listed)} more)"
        else:
            text += f"; the model has no {self.kind} of this kind"
        if hint:
            text += f". {hint}"
        super().__init__(text)

    def __str__(self) -> str:  # LookupError subclasses such as KeyError would repr() it
        return str(self.args[0])


class UnknownVariableError(UnknownNameError):
    """An output or internal variable (name, key) the model does not have."""

    kind = "variable"


class UnknownActuatorError(UnknownNameError):
    """An actuator (component type, control type, key) the model does not have."""

    kind = "actuator"


class UnknownZoneError(UnknownNameError):
    """A zone the model does not have."""

    kind = "zone"


def closest_names(requested: str, available: Sequence[str], n: int = 5) -> list[str]:
    """Names in ``available`` closest to ``requested``, compared case-insensitively.

    Returns
    -------
    list of str
        Up to ``n`` names, in their original spelling, best first.
    """
    by_upper: dict[str, str] = {}
    for name in available:
        by_upper.setdefault(name.upper(), name)
    matches = difflib.get_close_matches(requested.upper(), list(by_upper), n=n, cutoff=0.5)
    return [by_upper[m] for m in matches]
