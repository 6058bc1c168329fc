"""The repository speaks of the project only: no machine paths, no tracker numbers.

Scanned: README.md, CONTRIBUTING.md, CHANGELOG.md, every Markdown file under docs/, and every
Python file (docstrings and comments included) under src/, benchmarks/ and examples/. A hit
fails the test naming ``file:line`` and the offending text. Say what a thing does, not which
ticket asked for it; write example paths relative (``results/...``), not a machine's.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: Absolute paths of one machine: /work/..., /root/..., /home/<name>/..., /Users/..., C:\...
MACHINE_PATH = re.compile(r"/work/|/root/|/home/[^/\s]+/|/Users/|\b[A-Z]:\\{1,2}[A-Za-z]")
#: Tracker references: "issue 12", "issues 12 and 14", "issue #12", "(#12)", "see #3".
#: A ``#`` right after a quote, a word character or ``&`` (colours like "#000", HTML entities)
#: and ``#123abc`` (hex) are not references.
ISSUE_REF = re.compile(r"\bissues?\s+#?\d+|(?<![\w&\"'#])#\d{1,5}(?![\w])", re.IGNORECASE)


def scanned_files() -> list[Path]:
    """The files this test reads, in a stable order."""
    files = [ROOT / name for name in ("README.md", "CONTRIBUTING.md", "CHANGELOG.md")]
    files += sorted((ROOT / "docs").rglob("*.md"))
    for folder in ("src", "benchmarks", "examples"):
        files += sorted((ROOT / folder).rglob("*.py"))
    return [f for f in files if f.is_file()]


def hits(text: str) -> list[tuple[int, str]]:
    """(line number, matched text) of every machine path and tracker reference in ``text``."""
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        for pattern in (MACHINE_PATH, ISSUE_REF):
            out += [(number, m.group(0)) for m in pattern.finditer(line)]
    return out


def test_the_scanner_finds_what_it_should_and_nothing_else():
    bad = [
        "see /work/main/src",
        "python run.py --out /root/runs",
        "a file in /home/alice/data",
        "on a Mac: /Users/bob/x",
        r"C:\Users\bob",
        "the recipe of issue 14",
        "Issues 12 and 14",
        "issue #7",
        "fixed in (#12)",
        "see #3 for details",
    ]
    for text in bad:
        assert hits(text), text
    good = [
        "results/search_june/search.json",
        "an example on NFS: /shared/sweep",
        'color = "#000"',
        "background: #1f77b4",
        "&#123; is an HTML entity",
        "# 1. a numbered comment",
        "the issue is the damper floor",
        "from 0 to 1 K, 12 zones",
        "/home is a folder",
    ]
    for text in good:
        assert not hits(text), (text, hits(text))


def test_no_machine_paths_or_tracker_numbers_in_docs_and_sources():
    files = scanned_files()
    assert ROOT / "README.md" in files and any(f.suffix == ".py" for f in files)
    found = []
    for path in files:
        for number, match in hits(path.read_text(encoding="utf-8")):
            found.append(f"{path.relative_to(ROOT)}:{number}: {match!r}")
    assert not found, (
        "machine paths or tracker numbers (write what the thing does and relative example "
        "paths instead):\n" + "\n".join(found)
    )
