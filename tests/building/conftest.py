"""Fixtures of the building tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from building_testutils import REFERENCE_IDF


@pytest.fixture
def reference_idf() -> Path:
    """The DOE reference model, or skip when <repo>/../shared is absent."""
    if not REFERENCE_IDF.is_file():
        pytest.skip(f"reference model {REFERENCE_IDF} not available")
    return REFERENCE_IDF
