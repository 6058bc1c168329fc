"""Fixtures of the building tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from building_testutils import REFERENCE_IDF

from shared_testutils import require_file


@pytest.fixture
def reference_idf() -> Path:
    """The DOE reference model; skip when <repo>/../shared is absent (fail in CI)."""
    return require_file(REFERENCE_IDF, "reference model")
