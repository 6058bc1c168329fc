"""The loop reuses the fan-off plant state within a zone step only for the same commands."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_testutils import run_closed_loop

from vavlab.control.base import Controller
from vavlab.hvac.types import PlantCommands


class _FanOff(Controller):
    """Fan off all day; the OA damper changes at every third HVAC step, optionally NaN once."""

    name = "fan_off"

    def __init__(self, nan_at: int | None = None) -> None:
        self.nan_at = nan_at

    def reset(self, design, dt) -> None:
        self.k = 0
        self.flows = np.zeros(design.n_zones)

    def predict(self, obs) -> PlantCommands:
        self.k += 1
        oa = 0.1 * ((self.k // 3) % 4)
        if self.k == self.nan_at:
            oa = math.nan
        return PlantCommands(False, 0.0, self.flows, oa, 1.0 - 0.1 * ((self.k // 3) % 4), 0.0, 7.0)


def test_fan_off_state_is_reused_for_equal_commands_only(tmp_path):
    """Within a zone step the same fan-off commands give the same state object; other commands
    (or a new zone step) give a state solved for them; a NaN command reaches the plant's check."""
    seen: list = []

    def hook(system, o, cmd, s):
        seen.append((system.zone_state, cmd.oa_damper, cmd.return_damper, s))

    run_closed_loop(_FanOff(), tmp_path / "a", on_hvac_step=hook)
    assert len(seen) > 1000
    reused = solved = 0
    for (z0, oa0, ret0, s0), (z1, oa1, ret1, s1) in zip(seen, seen[1:]):
        assert s1.oa_damper == oa1 and s1.return_damper == ret1  # solved for its own commands
        assert s1.supply_air_mass_flow == 0.0 and s1.fan_power == 0.0
        if z1 is z0 and (oa1, ret1) == (oa0, ret0):
            assert s1 is s0
            reused += 1
        else:
            assert s1 is not s0
            solved += 1
    assert reused > 0 and solved > 0
    with pytest.raises(ValueError, match="oa_damper"):
        run_closed_loop(_FanOff(nan_at=2), tmp_path / "b")
