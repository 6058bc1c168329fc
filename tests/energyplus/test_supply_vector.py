"""The supply checks of the co-simulation: ``supply_vector`` (one ZoneSupply per zone) and
``flat_supply_vector`` (the flat list HVACSystem hands over), which must agree value for value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vavlab.energyplus.episode import flat_supply_vector, supply_vector
from vavlab.energyplus.types import ZoneSupply

ZONES = ("A", "B", "C")
TZ = np.array([24.5, 23.0, 26.25])
WZ = np.array([0.0101, 0.0092, 0.0110])


def _flat(supply):
    return [v for s in supply for v in (s.mass_flow, s.temperature, s.humidity_ratio)]


def test_supply_vector_by_hand():
    """Hand-written expectation: flows as given, and a zone without flow gets its own state."""
    out = supply_vector([ZoneSupply(0.4, 13.0, 0.008), None, ZoneSupply(0.0, 99.0, 0.5)], ZONES, TZ, WZ)
    assert out == [0.4, 13.0, 0.008, 0.0, 23.0, 0.0092, 0.0, 26.25, 0.0110]
    assert supply_vector(None, ZONES, TZ, WZ) == [0.0, 24.5, 0.0101, 0.0, 23.0, 0.0092, 0.0, 26.25, 0.0110]
    flat = [0.4, 13.0, 0.008, 0.0, 12.0, 0.007, 0.0, 99.0, 0.5]  # zones B and C without flow
    assert flat_supply_vector(flat, ZONES, TZ, WZ) == [0.4, 13.0, 0.008, 0.0, 23.0, 0.0092, 0.0, 26.25, 0.0110]
    assert flat == [0.4, 13.0, 0.008, 0.0, 12.0, 0.007, 0.0, 99.0, 0.5]  # the caller's list is not changed


def test_flat_supply_vector_agrees_with_supply_vector():
    rng = np.random.default_rng(3)
    for _ in range(200):
        m = rng.choice([0.0, 0.05, 0.3, 1.2], size=3)
        t, w = rng.uniform(10, 20, size=3), rng.uniform(0.005, 0.01, size=3)
        supply = [ZoneSupply(float(m[i]), float(t[i]), float(w[i])) for i in range(3)]
        flat = _flat(supply)
        assert flat_supply_vector(list(flat), ZONES, TZ, WZ) == supply_vector(supply, ZONES, TZ, WZ)


def test_flat_supply_vector_common_case_is_the_list_itself():
    flat = [0.4, 13.0, 0.008, 0.2, 14.0, 0.009, 0.1, 15.0, 0.0085]
    assert flat_supply_vector(flat, ZONES, TZ, WZ) is flat


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ([0.4, 13.0, 0.008] * 2, "flat supply has 6 values, expected 9"),
        ([0.4, 13.0, 0.008, -0.1, 14.0, 0.009, 0.1, 15.0, 0.0085], "zone 'B': mass_flow = -0.1 kg/s is negative"),
        ([0.4, 13.0, 0.008, 0.1, math.nan, 0.009, 0.1, 15.0, 0.0085], "zone 'B': temperature = nan is not finite"),
        ([0.4, 13.0, 0.008, 0.1, 14.0, 0.009, 0.1, 15.0, -1e-3], "zone 'C': humidity_ratio = -0.001 kg/kg is negative"),
        ([math.inf, 13.0, 0.008, 0.1, 14.0, 0.009, 0.1, 15.0, 0.0085], "zone 'A': mass_flow = inf is not finite"),
    ],
)
def test_flat_supply_vector_names_the_bad_value(values, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        flat_supply_vector(values, ZONES, TZ, WZ)
