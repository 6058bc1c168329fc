"""Trace EnergyPlus input errors on the prepared model back to the user's model file.

EnergyPlus reads the prepared ``model/model.idf`` (:func:`vavlab.building.prepare_model`),
so its messages cite that file: by object (``<root>[Material][Stucco 25mm][thickness] - ...``
from the epJSON input check, or ``Class="Name"`` in ``Get...Input`` messages) or by line
(``Line: 123 Index: 4 - ...`` from the IDF parser). :func:`trace_messages` finds each cited
object in the prepared model, then the object of the same class and name in the user's
file, and returns one line per object found there: ``<user file> line N: Class 'Name'``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from pathlib import Path

from vavlab.building.idf import Idf, IdfObject
from vavlab.errors import EnergyPlusError

_ROOT = re.compile(r"<root>\[([^\]]+)\]\[([^\]]*)\]")
_LINE = re.compile(r"\bLine:\s*(\d+)\b|\bIDF line~?\s*(\d+)\b", re.IGNORECASE)
_QUOTED = re.compile(r"\b([A-Za-z][A-Za-z0-9:]*)\s*=\s*\"?([^\",\]]+?)\"?(?:[,\]\s]|$)")


def _object_at_line(objects: list[IdfObject], line: int) -> IdfObject | None:
    """The object whose text spans ``line`` (the last one starting at or before it)."""
    found = None
    for obj in objects:
        if 0 < obj.line <= line:
            found = obj
        elif obj.line > line:
            break
    return found


def cited_objects(messages: Iterable[str], prepared: Idf) -> list[tuple[str, str]]:
    """(class, name) of the objects of ``prepared`` cited by EnergyPlus ``messages``, in order, once each."""
    out: list[tuple[str, str]] = []
    objects = list(prepared)
    for msg in messages:
        for cls, name in _ROOT.findall(msg):
            out.append((cls, name))
        for a, b in _LINE.findall(msg):
            obj = _object_at_line(objects, int(a or b))
            if obj is not None:
                out.append((obj.cls, obj.name))
        for cls, name in _QUOTED.findall(msg):
            if prepared.by_class(cls):
                out.append((cls, name.strip()))
    seen: set[tuple[str, str]] = set()
    unique = []
    for cls, name in out:
        key = (cls.lower(), name.lower())
        if key not in seen:
            seen.add(key)
            unique.append((cls, name))
    return unique


def trace_messages(messages: Iterable[str], prepared_idf: str | Path, source_idf: str | Path) -> list[str]:
    """Where the objects cited by EnergyPlus ``messages`` (about ``prepared_idf``) are in ``source_idf``.

    Returns
    -------
    list of str
        ``"<source> line N: Class 'Name'"`` for each cited object found in the source file
        (empty when none can be traced, or a file cannot be read).
    """
    try:
        prepared = Idf.read(prepared_idf)
        source = Idf.read(source_idf)
    except (OSError, ValueError):
        return []
    lines = []
    for cls, name in cited_objects(messages, prepared):
        obj = source.find(cls, name) if name else None
        if obj is None and not name:
            matches = source.by_class(cls)
            obj = matches[0] if len(matches) == 1 else None
        if obj is not None and obj.line > 0:
            label = f"{obj.cls} '{obj.name}'" if obj.name else obj.cls
            lines.append(f"{source_idf} line {obj.line}: {label}")
    return lines


class ModelInputError(EnergyPlusError):
    """EnergyPlus refused the (prepared) model; the message says where in the user's file."""


def traced_error(
    messages: Sequence[str], summary: str, prepared_idf: str | Path, source_idf: str | Path
) -> ModelInputError:
    """A :class:`ModelInputError`: ``summary`` (EnergyPlus's messages) and where they point in ``source_idf``."""
    where = trace_messages(messages, prepared_idf, source_idf)
    if where:
        fix = "Fix: correct " + ("this object" if len(where) == 1 else "these objects") + " in your model:\n  "
        fix += "\n  ".join(where)
    else:
        fix = (
            f"Fix: correct {source_idf} (EnergyPlus cites its prepared copy {prepared_idf}, which keeps "
            "your object names)"
        )
    return ModelInputError(f"{summary}\n{fix}")
