"""CI runs what the README tells a newcomer to run, as written, in a fresh venv with its stock pip.

The README's quick start is two commands (install and run the study; install the test extras and
run the tests). ``.ci/run`` must run both, letter for letter and in that order, after making a
fresh virtual environment and without upgrading pip first: otherwise CI tests a build no user gets.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def quick_start_commands(readme: str) -> list[str]:
    """The command lines of the fenced ``bash`` blocks of the README's ``## Quick start`` section."""
    match = re.search(r"^## Quick start\s*$(.*?)(?=^## )", readme, flags=re.M | re.S)
    if match is None:
        raise AssertionError("README.md has no '## Quick start' section")
    blocks = re.findall(r"^```(?:bash|sh|console)\s*$(.*?)^```\s*$", match.group(1), flags=re.M | re.S)
    return [line.strip() for block in blocks for line in block.splitlines() if line.strip()]


def ci_lines(script: str) -> list[str]:
    """The command lines of a shell script (comments and blank lines left out)."""
    return [line.strip() for line in script.splitlines() if line.strip() and not line.strip().startswith("#")]


def check(readme: str, script: str) -> None:
    """Raise AssertionError naming what of the README's quick start ``script`` does not run as written."""
    commands = quick_start_commands(readme)
    assert len(commands) == 2, f"the quick start should be two commands, it has {commands}"
    lines = ci_lines(script)
    where = []
    for command in commands:
        assert command in lines, f".ci/run does not run the README's command as written: {command!r}"
        where.append(lines.index(command))
    assert where == sorted(where), ".ci/run runs the README's two commands in the other order"
    before = lines[: where[0]]
    venv = [k for k, line in enumerate(before) if re.match(r"python3? -m venv \S+", line)]
    assert venv, ".ci/run makes no fresh virtual environment before the README's first command"
    assert any(re.match(r"(\.|source) \S+/bin/activate$", line) for line in before[venv[-1] :]), (
        ".ci/run does not activate its fresh venv before the README's first command"
    )
    upgrades = [line for line in before if re.search(r"pip install\b.*(--upgrade|-U)\b.*\bpip\b", line)]
    assert not upgrades, f".ci/run upgrades pip before the README's commands (a newcomer has the stock pip): {upgrades}"


def test_ci_runs_the_readme_quick_start_as_written():
    if not (ROOT / ".ci" / "run").is_file():
        pytest.skip("no .ci/run beside the tests (installed package only)")
    check((ROOT / "README.md").read_text(encoding="utf-8"), (ROOT / ".ci" / "run").read_text(encoding="utf-8"))


README = """# x
## Quick start

```bash
pip install . && vavlab reproduce --out results
```

Then:

```bash
pip install ".[test]" && python -m pytest -q
```

## Next
"""

GOOD = """python3 -m venv .v
. .v/bin/activate
pip install . && vavlab reproduce --out results
pip install ".[test]" && python -m pytest -q
"""


@pytest.mark.parametrize(
    ("script", "message"),
    [
        (GOOD.replace("&& vavlab reproduce --out results", "&& vavlab reproduce --quick --out results"), "as written"),
        (GOOD.replace(". .v/bin/activate\n", ". .v/bin/activate\npython -m pip install --upgrade pip\n"), "upgrades"),
        (GOOD.replace("python3 -m venv .v\n", ""), "fresh virtual environment"),
        ("\n".join(reversed(GOOD.splitlines())), "order"),
        (GOOD.replace('pip install ".[test]"', '# pip install ".[test]"'), "as written"),
    ],
)
def test_the_check_fails_where_ci_departs_from_the_readme(script, message):
    check(README, GOOD)
    with pytest.raises(AssertionError, match=message):
        check(README, script)
