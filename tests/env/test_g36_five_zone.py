"""G36 on the EnergyPlus 5-zone test building: why the east and west boxes starve (issue 11).

The east (SPACE2-1) and west (SPACE4-1) boxes run fully open below their airflow setpoint
while the static pressure stays far below its 410 Pa maximum and the fan below full speed,
so the plant could deliver more air. The request path explains it: with the guideline's
defaults a fully open box at 50–70 % of its setpoint sends 2 pressure requests and the T&R
ignores I = 2, so the summed requests stay at 2–3 (net −12 or +3 Pa per 2 min) and the
reset settles where the starving boxes get about 70 % of their setpoint (docs/sequences.md).
This test pins that diagnosis on a 3-day run (Mon 17 – Wed 19 July): it fails if the
mechanism changes (a fix of the request path, or a plant limit taking over).
"""

from __future__ import annotations

import numpy as np
import pytest

from shared_testutils import SHARED, require_file
from vavlab.controllers import make_controller
from vavlab.env.run import simulate
from vavlab.spec import RunSpec

pytestmark = pytest.mark.slow

BUILDING = SHARED / "buildings" / "5ZoneAirCooled.idf"


def test_east_west_boxes_starve_because_requests_are_ignored(tmp_path):
    building = require_file(BUILDING, "the EnergyPlus 5-zone test building")
    # the diagnosis is of the 4-ACH design the issue measured (sizing from loads changes the flows)
    spec = RunSpec(building=building, start="07-17", end="07-19", sizing="ach")
    ts = simulate(make_controller("g36"), tmp_path, spec=spec, plots=False).timeseries
    occ = ts[ts["occupied"]]
    starving = np.zeros(len(occ), dtype=bool)
    for z in ("SPACE2-1", "SPACE4-1"):
        starving |= (
            (occ[f"vav_damper:{z}"] >= 0.95) & (occ[f"zone_volume_flow:{z}"] < 0.9 * occ[f"cmd_zone_flow:{z}"])
        ).to_numpy()
    s = occ[starving]
    print(f"starving share {starving.mean():.2f}; requests {s['ctrl:pressure_requests'].value_counts().to_dict()}")
    assert starving.mean() > 0.5  # an east or west box is fully open and short of air most of the day
    # not a plant limit: pressure well below the 410 Pa maximum, fan below full speed
    assert (s["duct_static_pressure"] < 400.0).mean() > 0.95 and (s["fan_speed"] < 0.99).mean() > 0.95
    # the request path: at most I + 1 = 3 summed requests most of the time
    assert (s["ctrl:pressure_requests"] <= 3).mean() > 0.75
