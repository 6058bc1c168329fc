"""A small toolkit to read, edit and write EnergyPlus input (IDF) text.

An IDF file is a sequence of objects ``Class, field1, field2, ... fieldN;`` where ``!``
starts a comment that runs to the end of the line (EnergyPlus Input Output Reference,
"Input Data File"). Class names are case-insensitive; so are object names for
cross-references. This module keeps the parsed form minimal: a class name and a list of
field strings per object, plus the comment lines at the top of the file (the header),
which carry the description and any metadata written by :mod:`vavlab.building`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from vavlab.errors import InputError
from vavlab.io.results import write_text_atomic


class IdfSyntaxError(InputError):
    """The text is not valid IDF syntax (e.g. an object without its terminating ``;``)."""


@dataclass
class IdfObject:
    """One IDF object.

    Attributes
    ----------
    cls : str
        Class name as written (e.g. ``"BuildingSurface:Detailed"``).
    fields : list of str
        Field values, whitespace-stripped, in IDD order (trailing blanks allowed).
    notes : list of str
        Optional per-field comments used when writing (e.g. IDD field names); not
        compared and not parsed back.
    line : int
        Line of the file the object starts on (1-based; 0 when not parsed from text); not
        compared.
    """

    cls: str
    fields: list[str]
    notes: list[str] = field(default_factory=list, compare=False, repr=False)
    line: int = field(default=0, compare=False, repr=False)

    @property
    def key(self) -> str:
        """Lower-case class name, for case-insensitive lookups."""
        return self.cls.lower()

    @property
    def name(self) -> str:
        """The first field, which is the object's name for most classes ('' if none)."""
        return self.fields[0] if self.fields else ""

    def get(self, index: int, default: str = "") -> str:
        """Field ``index`` (0-based, after the class name), or ``default`` when absent."""
        return self.fields[index] if index < len(self.fields) else default

    def set(self, index: int, value: object) -> None:
        """Set field ``index``, padding with blank fields when the object is shorter."""
        if index < 0:
            raise IndexError(f"field index must be >= 0, got {index}")
        while len(self.fields) <= index:
            self.fields.append("")
        self.fields[index] = _format_value(value)

    def to_text(self) -> str:
        """The object as IDF text, one field per line."""
        if not self.fields:
            return f"  {self.cls};\n"
        lines = [f"  {self.cls},"]
        last = len(self.fields) - 1
        for i, value in enumerate(self.fields):
            end = ";" if i == last else ","
            note = self.notes[i] if i < len(self.notes) and self.notes[i] else ""
            body = f"    {value}{end}"
            lines.append(f"{body:<34} !- {note}" if note else body)
        return "\n".join(lines) + "\n"


def _format_value(value: object) -> str:
    """IDF text for one field value (floats with enough digits to round-trip geometry)."""
    if isinstance(value, bool):
        return "Yes" if value else "No"
    if isinstance(value, float):
        text = f"{value:.10g}"
        return text
    text = "" if value is None else str(value)
    if any(ch in text for ch in ",;!\n"):
        raise InputError(f"IDF field value {text!r} contains one of , ; ! or a newline")
    return text.strip()


def _strip_comment(line: str) -> str:
    cut = line.find("!")
    return line if cut < 0 else line[:cut]


def parse_idf(text: str) -> Idf:
    """Parse IDF text.

    Parameters
    ----------
    text : str
        The content of an ``.idf`` file.

    Returns
    -------
    Idf

    Raises
    ------
    IdfSyntaxError
        When text is left after the last ``;`` (an unterminated object) or an object
        has an empty class name.
    """
    header: list[str] = []
    in_header = True
    objects: list[IdfObject] = []
    buf: list[str] = []
    line_no = 0
    start_line = 1
    for line_no, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if in_header:
            if stripped.startswith("!") or not stripped:
                header.append(raw.rstrip())
                continue
            in_header = False
        code = _strip_comment(raw)
        while code:
            if not "".join(buf).strip():
                start_line = line_no
            cut = code.find(";")
            if cut < 0:
                buf.append(code)
                break
            buf.append(code[:cut])
            objects.append(_make_object("".join(buf), start_line))
            buf = []
            code = code[cut + 1 :]
    rest = "".join(buf).strip()
    if rest:
        raise IdfSyntaxError(
            f"IDF object starting at line {start_line} ({rest[:40]!r}) has no terminating ';' "
            "(fix: end every object with ';')"
        )
    while header and not header[-1].strip():
        header.pop()
    return Idf(objects, header)


def _make_object(body: str, line_no: int) -> IdfObject:
    parts = [p.strip() for p in body.replace("\n", " ").split(",")]
    cls = parts[0]
    if not cls:
        raise IdfSyntaxError(f"IDF object at line {line_no} has no class name (fix: remove the stray ',' or ';')")
    if any(not (ch.isalnum() or ch in ":-_ ") for ch in cls):
        raise IdfSyntaxError(
            f"IDF object at line {line_no} has an invalid class name {cls[:40]!r} "
            "(fix: check that the file is EnergyPlus input)"
        )
    return IdfObject(cls, parts[1:], line=line_no)


class Idf:
    """An ordered collection of IDF objects with case-insensitive lookup and editing.

    Parameters
    ----------
    objects : iterable of IdfObject
    header : sequence of str, optional
        Comment lines (with their ``!``) written before the first object.
    """

    def __init__(self, objects: Iterable[IdfObject] = (), header: Sequence[str] = ()) -> None:
        self.objects: list[IdfObject] = list(objects)
        self.header: list[str] = list(header)

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> Idf:
        """Read and parse an IDF file (UTF-8, falling back to Latin-1 as EnergyPlus does)."""
        raw = Path(path).read_bytes()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
        return parse_idf(text)

    def __iter__(self) -> Iterator[IdfObject]:
        return iter(self.objects)

    def __len__(self) -> int:
        return len(self.objects)

    def classes(self) -> list[str]:
        """Distinct class names in file order (as first written)."""
        seen: dict[str, str] = {}
        for obj in self.objects:
            seen.setdefault(obj.key, obj.cls)
        return list(seen.values())

    def by_class(self, cls: str) -> list[IdfObject]:
        """All objects of class ``cls`` (case-insensitive)."""
        key = cls.lower()
        return [o for o in self.objects if o.key == key]

    def find(self, cls: str, name: str) -> IdfObject | None:
        """The object of class ``cls`` named ``name`` (both case-insensitive), or None."""
        key, low = cls.lower(), name.lower()
        for obj in self.objects:
            if obj.key == key and obj.name.lower() == low:
                return obj
        return None

    def add(self, cls: str, *fields: object, notes: Sequence[str] = ()) -> IdfObject:
        """Append a new object and return it."""
        obj = IdfObject(cls, [_format_value(f) for f in fields], list(notes))
        self.objects.append(obj)
        return obj

    def remove(self, obj: IdfObject) -> None:
        """Remove one object (by identity)."""
        for i, other in enumerate(self.objects):
            if other is obj:
                del self.objects[i]
                return
        raise KeyError(f"{obj.cls} {obj.name!r} is not in this model")

    def remove_where(self, predicate: Callable[[IdfObject], bool]) -> list[IdfObject]:
        """Remove every object for which ``predicate(obj)`` is true; return them."""
        kept: list[IdfObject] = []
        removed: list[IdfObject] = []
        for obj in self.objects:
            (removed if predicate(obj) else kept).append(obj)
        self.objects = kept
        return removed

    def remove_classes(self, *classes: str) -> list[IdfObject]:
        """Remove all objects of the given classes (case-insensitive); return them."""
        keys = {c.lower() for c in classes}
        return self.remove_where(lambda o: o.key in keys)

    def to_text(self) -> str:
        """The model as IDF text."""
        parts = [line + "\n" for line in self.header]
        if parts:
            parts.append("\n")
        parts.extend(obj.to_text() + "\n" for obj in self.objects)
        return "".join(parts)

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write the model atomically (temporary file in the same folder, then rename)."""
        return write_text_atomic(path, self.to_text())
