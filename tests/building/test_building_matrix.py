"""Every public test building × {A2006, G36}: runs, and comfort holds or the flag says why.

Issue 15's matrix. Each model of ``../shared/buildings`` is prepared, sized from its own
design-day loads (the default for a user's building), and simulated for two July weekdays
(11–12 July 2017, Chicago O'Hare TMY3) with each baseline. The full week, with energy and
sizing figures, is ``benchmarks/buildings.py`` (its table is in the issue's closing note);
two days keep the ten cases near 10 min on two shared cores (measured 589 s with another test
run beside it; the 25-zone school is the longest, 95 s A2006 and 154 s G36).

Pass: no exception, ``kpis.json`` with the capacity figures, and occupied zone-time in the
23–25 °C band ≥ 90 %, unless the run is flagged undersized or overcooled (a zone below the
band with its box at minimum flow: no reheat in the plant); the flag is then the explanation
the user gets.
"""

from __future__ import annotations

import json

import pytest

from shared_testutils import SHARED, require_file
from vavlab.controllers import make_controller
from vavlab.env.run import simulate
from vavlab.spec import RunSpec

#: Conditioned zones of each model, from ``../shared/buildings/README.md`` (its table).
MODELS = {
    "5ZoneAirCooled.idf": 5,
    "RefBldgMediumOfficeNew2004_Chicago.idf": 15,
    "ASHRAE901_OfficeMedium_STD2019_Denver.idf": 15,
    "ASHRAE901_SchoolPrimary_STD2019_Denver.idf": 25,
    "ASHRAE901_RetailStandalone_STD2019_Denver.idf": 5,
}
#: Bound on comfort: share of occupied zone-time in the band [-].
IN_BAND_MIN = 0.90


def test_the_matrix_covers_every_model_in_shared():
    folder = SHARED / "buildings"
    require_file(folder / "README.md", "test building README")
    assert sorted(p.name for p in folder.glob("*.idf")) == sorted(MODELS)


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["a2006", "g36"])
@pytest.mark.parametrize("model", sorted(MODELS))
def test_building_runs_and_comfort_holds_or_is_explained(model, controller, tmp_path):
    path = require_file(SHARED / "buildings" / model, "test building")
    spec = RunSpec(building=str(path), start="07-11", end="07-12")
    assert spec.sizing_method == "loads"
    res = simulate(make_controller(controller), tmp_path, spec=spec, plots=False)
    assert len(res.design.zones) == MODELS[model]
    kpis = json.loads((tmp_path / "kpis.json").read_text())
    meta = json.loads((tmp_path / "metadata.json").read_text())
    assert meta["sizing"]["method"] == "loads" and len(meta["sizing"]["zone_design_mass_flow"]) == MODELS[model]
    cap = kpis["capacity"]
    assert set(cap["box_starved_share"]) == set(res.design.zones)
    in_band = kpis["occupied_in_band_share"]
    assert in_band >= IN_BAND_MIN or cap["undersized"] or cap["overcooled"], (
        f"{model} {controller}: occupied in band {in_band:.1%} < {IN_BAND_MIN:.0%} and not flagged "
        f"undersized or overcooled (fan at max {cap['fan_at_max_share']:.1%}, worst box {cap['worst_zone']} "
        f"{cap['box_starved_share'][cap['worst_zone']]:.1%})"
    )
