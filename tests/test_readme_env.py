"""The README's gymnasium example runs as written (one July day, two steps)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_env_example() -> str:
    """The Python block of the README section 'The gymnasium environment'."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## The gymnasium environment", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the README section should hold exactly one python block"
    return blocks[0]


def test_readme_env_example_runs(tmp_path):
    code = readme_env_example()
    assert 'gymnasium.make("vavlab/AHUSupervisory-v0"' in code and "import vavlab" in code
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    # a fresh interpreter: the registration must come from `import vavlab` alone
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("25 observations"), lines  # 15 + 2 x 5 zones of the small office
    steps = [ln for ln in lines if ": reward " in ln]
    assert len(steps) == 2
    assert all(float(ln.rsplit(" ", 1)[1]) <= 0.0 for ln in steps)  # Eq. 2: costs, never a gain


def test_import_vavlab_registers_without_importing_gymnasium():
    code = (
        "import sys, vavlab; assert 'gymnasium' not in sys.modules; "
        "import gymnasium; print(gymnasium.spec(vavlab.ENV_ID).entry_point)"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "vavlab.env.gym_env:AHUSupervisoryEnv"
