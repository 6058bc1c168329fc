"""Suite-wide settings: per-test timeouts for slow tests.

``pyproject.toml`` sets a default timeout (pytest-timeout) for every test; tests marked
``slow`` (EnergyPlus runs of a month) get :data:`SLOW_TIMEOUT_S` unless they set their own
``@pytest.mark.timeout``. A deadlock in the threaded EnergyPlus driver then fails one test
instead of hanging CI until its overall limit.
"""

from __future__ import annotations

import pytest

#: Timeout of a test marked ``slow`` [s] (15 min; the July tests take ~1–3 min on 2 cores).
SLOW_TIMEOUT_S = 900


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("slow") is not None and item.get_closest_marker("timeout") is None:
            item.add_marker(pytest.mark.timeout(SLOW_TIMEOUT_S))
