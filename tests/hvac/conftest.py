"""Shared fixtures for the plant tests: the DOE small office of system.md §2."""

from __future__ import annotations

import pytest

from vavlab.hvac.plant import Plant
from vavlab.hvac.sizing import size_plant

ZONES = ("Core_ZN", "Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4")
AREA = (149.66, 113.45, 67.30, 113.45, 67.30)
VOLUME = (456.46, 346.02, 205.27, 346.02, 205.27)


@pytest.fixture(scope="module")
def design():
    return size_plant(ZONES, AREA, VOLUME)


@pytest.fixture()
def plant(design):
    return Plant(design, dt=60.0)
