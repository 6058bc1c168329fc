"""End-to-end: ``reproduce(quick=True)`` runs every stage and writes a complete report."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from vavlab.report.build import FIGURES
from vavlab.study import STAGES, reproduce

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick_study")
    seen = []
    result = reproduce(out, quick=True, progress=False, on_stage=seen.append)
    return out, result, seen


def test_every_stage_ran_and_is_recorded(quick_study):
    out, result, seen = quick_study
    assert [r.name for r in seen] == list(STAGES)
    stages = json.loads((out / "stages.json").read_text())["stages"]
    assert list(stages) == list(STAGES)
    for name in STAGES:
        done = json.loads((out / name / "DONE.json").read_text())
        assert done["stage"] == name and done["inputs_hash"] == stages[name]["inputs_hash"]
        assert stages[name]["wall_time_s"] >= 0 and not stages[name]["skipped"]


def test_kpis_finite_and_equal_to_the_time_series_integral(quick_study):
    out, result, _ = quick_study
    assert set(result.kpis) == {
        "a2006",
        "g36",
        "reference",
        "search",
        "drl",
        "rules",
        "rules_refined",
        "drl_vavlab",
        "rules_vavlab",
    }
    for key, folder in (
        ("a2006", "a2006"),
        ("g36", "g36"),
        ("reference", "reference"),
        ("search", "search"),
        ("drl", "drl"),
        ("rules", "rules"),
        ("rules_refined", "refined"),
        ("drl_vavlab", "vavlab_drl"),
        ("rules_vavlab", "vavlab_rules"),
    ):
        k = result.kpis[key]
        for name in (
            "energy_fan_kWh",
            "energy_chiller_kWh",
            "energy_total_kWh",
            "zat_violation_degC",
            "tdis_Kh_per_zone",
            "energy_kWh_per_m2",
        ):
            assert math.isfinite(k[name]), (key, name)
        ts = pd.read_parquet(out / folder / "timeseries.parquet")
        # independent integral: mean power per record [W] x record length [s] -> kWh
        e = float(np.sum((ts["fan_power"].to_numpy() + ts["chiller_power"].to_numpy()) * ts["dt_s"].to_numpy()) / 3.6e6)
        assert k["energy_total_kWh"] == pytest.approx(e, rel=1e-6)
        assert k["energy_total_kWh"] > 0


def test_report_has_all_tables_figures_and_discussion(quick_study):
    out, result, _ = quick_study
    md = result.report_md.read_text()
    html = result.report_html.read_text()
    for title in ("Table 4", "Table 5", "Table 6", "Discussion", "Extracted rules", "Run metadata"):
        assert title in md and title in html
    assert html.count("data:image/png;base64,") == len(FIGURES)
    for name, _ in FIGURES.values():
        path = out / "report" / "figures" / name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"(report/figures/{name})" in md
    for t in ("table4", "table5", "table6"):
        assert (out / "report" / "tables" / f"{t}.csv").is_file()
    t5 = pd.read_csv(out / "report" / "tables" / "table5.csv")
    assert list(t5["controller"]) == [
        "A2006",
        "G36",
        "Reference rule",
        "Search (CMA-ES rule)",
        "DRL",
        "RE",
        "RE (refined)",
        "DRL (vavlab preset)",
        "RE (vavlab preset)",
    ]
    vavlab = t5.set_index("controller").loc["DRL (vavlab preset)", "total_kWh"]
    assert vavlab == pytest.approx(result.kpis["drl_vavlab"]["energy_total_kWh"])
    drl = t5.set_index("controller").loc["DRL", "total_kWh"]
    assert drl == pytest.approx(result.kpis["drl"]["energy_total_kWh"])
    a = result.kpis["a2006"]["energy_total_kWh"]
    s = 100 * (a - result.kpis["drl"]["energy_total_kWh"]) / a
    summary = md.split("## Summary", 1)[1].split("## Discussion", 1)[0]  # the report opens with it
    assert f"DRL (paper preset) uses {abs(s):.1f} % {'less' if s >= 0 else 'more'} than A2006" in summary
    assert f"| DRL paper preset | {result.kpis['drl']['energy_total_kWh']:.1f} |" in summary
    assert "QUICK run" in md and "Missing inputs" not in md


def test_second_call_skips_every_stage(quick_study):
    out, _, _ = quick_study
    again = reproduce(out, quick=True, progress=False)
    assert all(r.skipped for r in again.stages.values())
    assert again.wall_time_s < 30.0


def test_new_protocol_results_rebuild_the_report(quick_study):
    # last in this module: it adds a protocol folder to the study (the report stage's inputs change)
    out, _, _ = quick_study
    proto = out / "protocol"
    proto.mkdir()
    summary = pd.DataFrame(
        {
            "row": ["vavlab", "g36"],
            "kind": ["learned", "baseline"],
            "period": ["july", "july"],
            "n": [5, 1],
            "energy_median": [1300.0, 1400.0],
            "zat_median": [0.1, 0.0],
            "tdis_median": [0.01, 0.0],
            "gap_captured": [math.nan, math.nan],
            "daily_diff_mean_kWh": [-3.2, math.nan],
        }
    )
    summary.to_parquet(proto / "summary.parquet")
    again = reproduce(out, quick=True, progress=False)
    assert not again.stages["report"].skipped and all(r.skipped for n, r in again.stages.items() if n != "report")
    md = again.report_md.read_text()
    assert "## Held-out evaluation over seeds (vavlab protocol)" in md
    assert "| DRL vavlab preset (median of 5 seeds, protocol july) | 1300.0 | – | -7.1 |" in md  # (1300-1400)/1400
    summary.loc[0, "energy_median"] = 1290.0  # new protocol results: rebuilt again
    summary.to_parquet(proto / "summary.parquet")
    third = reproduce(out, quick=True, progress=False)
    assert not third.stages["report"].skipped and "| 1290.0 | – | -7.9 |" in third.report_md.read_text()
