"""Closed loop: every controller holds the common 62.1 requirement (a few July days)."""

from __future__ import annotations

import pytest

from vavlab.api import run
from vavlab.spec import RunSpec


@pytest.mark.parametrize("controller", ["a2006", "g36", "reference"])
def test_below_the_62_1_requirement_at_most_1_percent(controller):
    r = run(controller, RunSpec(start="07-03", end="07-07"))  # Monday to Friday
    k = r.kpis
    assert k["occupied_hours"] == pytest.approx(55.0)
    assert k["ventilation_deficit_share"] <= 0.01
