"""The compiled build (setup.py, mypyc): the module lists agree, and CI runs the compiled modules.

The numerical equality of the compiled modules with the interpreted reference is checked where
the physics and sequences are tested (``tests/hvac/test_kernel.py`` compares the kernel with
the component objects field by field, the July goldens of both sequences are exact); in CI
those tests run against the installed, compiled package.
"""

from __future__ import annotations

import ast
import importlib.machinery
import os
from pathlib import Path

import pytest

import vavlab

ROOT = Path(__file__).resolve().parents[1]


def _setup_list(name: str) -> list[str]:
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return list(ast.literal_eval(node.value))
    raise AssertionError(f"setup.py has no {name} list")


def _module(path: str) -> str:
    return path.removeprefix("src/").removesuffix(".py").replace("/", ".")


def test_setup_compiles_the_listed_modules() -> None:
    if not (ROOT / "setup.py").is_file():
        pytest.skip("no setup.py beside the tests (installed package only)")
    assert tuple(_module(p) for p in _setup_list("COMPILED")) == vavlab.COMPILED_MODULES
    for path in _setup_list("COMPILED") + _setup_list("ANALYSED"):
        assert (ROOT / path).is_file(), path


def test_compiled_base_classes_are_analysed() -> None:
    """A compiled class whose base mypyc cannot see is miscompiled (it crashes at run time)."""
    if not (ROOT / "setup.py").is_file():
        pytest.skip("no setup.py beside the tests (installed package only)")
    seen = {_module(p) for p in _setup_list("COMPILED") + _setup_list("ANALYSED")}
    for path in _setup_list("COMPILED"):
        tree = ast.parse((ROOT / path).read_text())
        imported = {
            alias.asname or alias.name: node.module
            for node in tree.body
            if isinstance(node, ast.ImportFrom) and node.module
            for alias in node.names
        }
        for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
            for base in cls.bases:
                if isinstance(base, ast.Name) and imported.get(base.id, "").startswith("vavlab"):
                    assert imported[base.id] in seen, f"{path}: {cls.name}({base.id}) from {imported[base.id]}"


@pytest.mark.skipif(
    os.environ.get("CI") != "true", reason="CI installs the compiled build; a source checkout runs interpreted"
)
def test_ci_runs_the_compiled_modules() -> None:
    """In CI the package is installed from its wheel: every per-step module must be a C extension
    (an extension that failed to build is optional and would silently cost the speed)."""
    assert vavlab.compiled_modules() == vavlab.COMPILED_MODULES, vavlab.build_summary()
    import vavlab.hvac.kernel as kernel

    assert isinstance(kernel.__loader__, importlib.machinery.ExtensionFileLoader)
