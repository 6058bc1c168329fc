"""The layer rule: every vavlab module imports only from its own package or lower layers.

The layer order is written here, once (CONTRIBUTING.md points to it). Packages on one line
are one layer and do not import each other. Every ``import`` statement counts, also those
inside functions and under ``TYPE_CHECKING``: an upward import inside a function is still a
dependency cycle, only a hidden one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "vavlab"

#: Lowest first. A module may import from its own package and from any earlier line.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    ("spec",),
    ("energyplus", "kpi", "io"),
    ("hvac", "building", "weather"),
    ("control",),
    ("env",),
    ("rl", "extract"),
    ("controllers", "report"),
    ("api", "parallel"),
    ("tuning",),
    ("study",),
    ("sweep",),
    ("protocol",),
    ("cli",),
)

LEVEL = {name: k for k, layer in enumerate(LAYERS) for name in layer}


def _package(path: Path) -> str:
    """Top-level part of vavlab a source file belongs to ('' for vavlab/__init__.py)."""
    rel = path.relative_to(SRC).with_suffix("")
    return "" if rel.parts == ("__init__",) else rel.parts[0]


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported vavlab module) of every import statement in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] if node.module != "vavlab" else [f"vavlab.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found += [(node.lineno, n) for n in names if n == "vavlab" or n.startswith("vavlab.")]
    return found


def _target(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


SOURCES = sorted(SRC.rglob("*.py"))


def test_every_package_has_a_layer():
    packages = {_package(p) for p in SOURCES} - {""}
    assert packages - set(LEVEL) == set(), "add the new package to LAYERS (and CONTRIBUTING.md)"


def test_no_relative_imports():
    for path in SOURCES:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        rel = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level > 0]
        assert not rel, f"{path.relative_to(SRC)}: relative imports at lines {rel}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_only_go_down(path):
    own = _package(path)
    bad = []
    for line, module in _imports(path):
        target = _target(module)
        if own == "":  # vavlab/__init__.py: the version only, imports nothing of vavlab
            bad.append((line, module))
        elif target in (own, ""):  # own package, or the version of vavlab/__init__.py
            continue
        elif LEVEL.get(target, len(LAYERS)) >= LEVEL[own]:
            bad.append((line, module))
    assert not bad, (
        f"{path.relative_to(SRC)} (layer {LEVEL.get(own)}: {own}) imports from its own or a higher "
        f"layer: {bad}. Layers, lowest first: {LAYERS}"
    )
