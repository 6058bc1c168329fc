"""vavlab's deliberate errors are VavlabErrors; the few bare builtins left are internal checks.

The command line prints a :class:`~vavlab.errors.VavlabError` as one line with exit code 2 and
treats every other exception as a bug (traceback), so a bare ``raise ValueError(...)`` for bad
input would show the user a traceback. This test scans the source for such raises.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import vavlab.errors as E
from vavlab.energyplus.errors import EnergyPlusRunError, MissingInputFileError, UnknownZoneError
from vavlab.env.building_record import OtherBuildingError
from vavlab.extract.rules import RulesFileError
from vavlab.sweep.spec import SweepSpecError

SRC = Path(__file__).resolve().parents[2] / "src" / "vavlab"

BUILTINS = {"ValueError", "TypeError", "RuntimeError", "FileNotFoundError", "OSError", "Exception"}

#: Bare builtins that stay: internal checks, a bug in vavlab when they fire (file, message start).
INTERNAL = {
    ("control/weekly.py", "no HVAC start within a week"),
    ("hvac/kernel.py", "vavlab.hvac.kernel constants differ"),
    ("hvac/kernel.py", "vavlab.hvac.kernel: parameter vector not fully set"),
    ("hvac/kernel.py", "root not bracketed (supply network pressure)"),
    ("hvac/kernel.py", "root not bracketed (floating chilled water)"),
    ("hvac/network.py", "root not bracketed: f("),
    ("parallel/engine.py", "job "),
    ("report/build.py", "figure "),
    ("rl/train.py", "episode "),
    ("study/pipeline.py", "seed "),
}


def _message_start(call: ast.expr) -> str:
    if not isinstance(call, ast.Call) or not call.args:
        return ""
    arg = call.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return arg.value
    if isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
        return str(arg.values[0].value)
    return ""


def _bare_raises() -> list[tuple[str, int, str, str]]:
    found = []
    for path in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Raise) or node.exc is None:
                continue
            func = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(func, ast.Name) and func.id in BUILTINS:
                found.append((path.relative_to(SRC).as_posix(), node.lineno, func.id, _message_start(node.exc)))
    return found


def test_no_bare_builtin_raises_outside_internal_checks():
    bad = [
        f"{f}:{line}: raise {name}({msg!r}...)"
        for f, line, name, msg in _bare_raises()
        if not any(f == file and msg.startswith(start) for file, start in INTERNAL)
    ]
    assert bad == [], "raise a vavlab.errors class (the message naming the fix) instead of:\n" + "\n".join(bad)


def test_internal_list_is_current():
    """Each INTERNAL entry still matches a raise (so the list cannot hide a removed check)."""
    raises = _bare_raises()
    stale = [e for e in INTERNAL if not any(f == e[0] and msg.startswith(e[1]) for f, _, _, msg in raises)]
    assert stale == []


@pytest.mark.parametrize(
    ("cls", "kinds"),
    [
        (E.InputError, (ValueError,)),
        (E.InputTypeError, (E.InputError, TypeError, ValueError)),
        (E.ConfigError, (ValueError,)),
        (E.InputFileError, (FileNotFoundError,)),
        (E.EnergyPlusSetupError, (E.EnergyPlusError, RuntimeError)),
        (E.ModelCompatibilityError, (ValueError,)),
        (E.CallOrderError, (RuntimeError,)),
        (SweepSpecError, (E.ConfigError, ValueError)),
        (OtherBuildingError, (E.ModelCompatibilityError, E.ConfigError)),
        (RulesFileError, (E.InputError,)),
        (MissingInputFileError, (E.EnergyPlusError, FileNotFoundError)),
        (EnergyPlusRunError, (E.EnergyPlusError,)),
        (UnknownZoneError, (E.EnergyPlusError, LookupError)),
    ],
)
def test_every_error_is_a_vavlab_error_and_keeps_its_builtin(cls, kinds):
    assert issubclass(cls, E.VavlabError)
    for kind in kinds:
        assert issubclass(cls, kind)


def test_classes_in_errors_module_are_vavlab_errors():
    classes = [v for v in vars(E).values() if isinstance(v, type) and v.__module__ == E.__name__]
    assert len(classes) >= 8
    assert all(issubclass(c, E.VavlabError) for c in classes)
