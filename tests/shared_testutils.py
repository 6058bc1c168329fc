"""Access to the read-only reference data in ``<repo>/../shared`` from the tests.

A user's clone may lack ``shared/``: the tests that need it then skip. CI has it, so in CI
(environment variable ``CI`` set to ``true``, as GitHub Actions, GitLab CI and most others
do) its absence is a failure, never a silent skip: otherwise the only validation of the
generated building against the DOE model could vanish from CI unnoticed.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: <repo>/../shared (reference data; absent in a user's clone).
SHARED = Path(__file__).resolve().parents[2] / "shared"


def in_ci() -> bool:
    """True when the environment says this is a CI run (``CI=true``, ``1`` or ``yes``)."""
    return os.environ.get("CI", "").strip().lower() in ("true", "1", "yes")


def require_file(path: Path, what: str) -> Path:
    """Return ``path`` if it is a file; otherwise skip the test, or fail it in CI.

    Parameters
    ----------
    path : Path
        The file a test needs.
    what : str
        What it is, for the message (e.g. ``"reference model"``).
    """
    path = Path(path)
    if path.is_file():
        return path
    message = f"{what} {path} not available"
    if in_ci():
        pytest.fail(
            f"{message}, and CI=true: CI must provide it. Fix: check out shared/ next to the "
            "repository (or install the EnergyPlus wheel) before running the tests",
            pytrace=False,
        )
    pytest.skip(message)
