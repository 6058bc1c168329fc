"""The chiller sensitivity stage of a study and its report table."""

from __future__ import annotations

import json
import math

import pytest

from vavlab.io.layout import CHILLER_STAGE, CHILLER_TABLE, STAGES
from vavlab.report.build import chiller_table
from vavlab.study.pipeline import SENSITIVITY_CHILLERS, SENSITIVITY_CONTROLLERS, sensitivity_rows


def test_sensitivity_rows_by_hand():
    kpis = {}
    for i, ch in enumerate(SENSITIVITY_CHILLERS):
        for ctrl, e in zip(SENSITIVITY_CONTROLLERS, (1100.0, 1000.0, 980.0)):
            kpis[(ch, ctrl)] = {
                "energy_total_kWh": e + 10.0 * i,
                "chiller_outside_data_share": 0.1 * i,
                "chiller_chw_outside_data_share": 0.05 * i,
            }
    rows = sensitivity_rows(kpis)
    assert len(rows) == len(SENSITIVITY_CHILLERS) * len(SENSITIVITY_CONTROLLERS) >= 9
    assert len(set(SENSITIVITY_CHILLERS)) >= 3  # at least three data-backed curve sets
    ref = next(r for r in rows if r["chiller"] == SENSITIVITY_CHILLERS[2] and r["controller"] == "reference")
    # reference 1000 kWh vs G36 1020 kWh under the same chiller: -1.96 %
    assert ref["energy_total_kWh"] == 1000.0
    assert ref["vs_g36_pct"] == pytest.approx(100.0 * (1000.0 - 1020.0) / 1020.0, rel=1e-12)
    assert ref["chiller_outside_data_share"] == pytest.approx(0.2)
    g36 = next(r for r in rows if r["controller"] == "g36")
    assert g36["vs_g36_pct"] == 0.0
    # a missing G36 gives NaN, not a made-up change
    del kpis[(SENSITIVITY_CHILLERS[1], "g36")]
    rows2 = sensitivity_rows(kpis)
    a = next(r for r in rows2 if r["chiller"] == SENSITIVITY_CHILLERS[1] and r["controller"] == "a2006")
    assert math.isnan(a["vs_g36_pct"])


def test_report_table_of_the_stage(tmp_path):
    assert STAGES.index(CHILLER_STAGE) == STAGES.index("search") + 1
    assert chiller_table(tmp_path) is None  # no stage: no section
    rows = sensitivity_rows(
        {
            ("carrier-30rb100", "g36"): {"energy_total_kWh": 1500.0, "chiller_outside_data_share": 0.75},
            ("carrier-30rb100", "reference"): {"energy_total_kWh": 1470.0, "chiller_outside_data_share": 0.7},
        }
    )
    (tmp_path / CHILLER_STAGE).mkdir()
    (tmp_path / CHILLER_STAGE / CHILLER_TABLE).write_text(json.dumps({"rows": rows}), encoding="utf-8")
    t = chiller_table(tmp_path)
    assert list(t["chiller"]) == ["carrier-30rb100"] * 2
    assert t["vs G36 [%]"].iloc[1] == pytest.approx(-2.0)
    assert t["outside data [%]"].iloc[0] == pytest.approx(75.0)
    assert math.isnan(t["SWT outside data [%]"].iloc[0])


@pytest.mark.slow
def test_stage_runs_the_rule_rows_under_each_chiller(tmp_path):
    """One day: the stage's non-default rows are real runs with the named curve set."""
    from vavlab.study.pipeline import StudyConfig, _chillers, _kpis

    cfg = StudyConfig.make(quick=True, start="07-03", end="07-03", refine=0)
    from vavlab.controllers import make_controller
    from vavlab.env.run import simulate

    for ctrl in SENSITIVITY_CONTROLLERS:
        simulate(make_controller(ctrl), tmp_path / ctrl, spec=cfg.run, progress=False)
    out = _chillers(cfg, tmp_path, engine="serial", jobs=1, address=None)(tmp_path / CHILLER_STAGE)
    assert len(out["rows"]) == len(SENSITIVITY_CHILLERS) * len(SENSITIVITY_CONTROLLERS)
    meta = json.loads((tmp_path / CHILLER_STAGE / "g36__trane-cgam20" / "metadata.json").read_text())
    assert meta["run_spec"]["chiller"] == "trane-cgam20"
    assert (
        _kpis(tmp_path / CHILLER_STAGE / "g36__trane-cgam20")["energy_total_kWh"]
        != _kpis(tmp_path / "g36")["energy_total_kWh"]
    )
