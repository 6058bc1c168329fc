"""Print the requirements of the named optional-dependency groups of pyproject.toml, one per line.

CI installs the tools and extras it needs with ``pip install -r <(python .ci/extra_requirements.py dev ray)``
so that it does not build the package again for them, and the pins stay written once.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

extras = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())["project"][
    "optional-dependencies"
]
for name in sys.argv[1:]:
    if name not in extras:
        sys.exit(f"no optional-dependency group {name!r} in pyproject.toml (there are: {', '.join(extras)})")
    print("\n".join(extras[name]))
