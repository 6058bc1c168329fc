"""The report builder on small synthetic result folders (no simulation).

Also the one-screen summary, the held-out (protocol) section from a tiny protocol summary
written by the protocol's own :func:`vavlab.protocol.summary.summary_table` on hand-made
trials, the tables' scroll boxes, and that no finding is repeated.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vavlab.errors import InputFileError
from vavlab.kpi import compute_kpis
from vavlab.kpi.comfort import ComfortBounds
from vavlab.protocol.summary import add_paired, summary_table
from vavlab.report.build import FIGURES, build_report, energy_integral_kwh, wrap_tables
from vavlab.report.discussion import discuss, pct_saving
from vavlab.report.paper import PAPER_KPIS, PAPER_TREE_METRICS
from vavlab.report.tables import table4, table5, table6
from vavlab.study.pipeline import protocol_digests

ZONES = ("Core_ZN", "Perimeter_ZN_1", "Perimeter_ZN_2", "Perimeter_ZN_3", "Perimeter_ZN_4")
AREA = 511.16


def synthetic_timeseries(fan_w: float, chiller_w: float, zat_offset: float, swt: float, seed: int) -> pd.DataFrame:
    """Two weekdays at 5-min records: HVAC 06–19 h with constant powers, zone temperatures 24 °C + offset."""
    rng = np.random.default_rng(seed)
    idx = pd.date_range("2017-07-03 00:05", "2017-07-05 00:00", freq="5min")
    hour = ((idx - pd.Timedelta(minutes=5)).hour + (idx - pd.Timedelta(minutes=5)).minute / 60.0).to_numpy()
    on = (hour >= 6) & (hour < 19)
    occ = (hour >= 8) & (hour < 19)
    n = len(idx)
    ts = pd.DataFrame(index=pd.DatetimeIndex(idx, name="time"))
    ts["dt_s"] = 300.0
    ts["hvac_on"] = on
    ts["occupied"] = occ
    ts["operating"] = on  # HVAC operating hours (06–19 h), as vavlab.env.loop records them
    ts["fan_power"] = np.where(on, fan_w, 0.0)
    ts["chiller_power"] = np.where(on, chiller_w, 0.0)
    ts["chiller_load"] = ts["chiller_power"] * 3.5
    ts["outdoor_drybulb"] = 22.0 + 6.0 * np.sin(2 * np.pi * (hour - 9) / 24)
    ts["supply_air_temperature"] = np.where(on, 13.0 + rng.normal(0, 0.3, n), 24.0)
    ts["supply_air_volume_flow"] = np.where(on, 0.8 + rng.normal(0, 0.05, n), 0.0)
    ts["chw_supply_setpoint"] = swt
    for k, z in enumerate(ZONES):
        ts[f"zat:{z}"] = 24.0 + zat_offset + 0.1 * k + rng.normal(0, 0.05, n)
        ts[f"vav_damper:{z}"] = np.where(on, 0.5 + 0.05 * k, 0.0)
    return ts


def write_run(folder, key, ts):
    folder.mkdir(parents=True)
    ts.to_parquet(folder / "timeseries.parquet")
    kpis = compute_kpis(ts, ZONES, AREA)
    (folder / "kpis.json").write_text(json.dumps({"controller": key, **kpis}))
    (folder / "metadata.json").write_text(
        json.dumps({"inputs": {"start": "07-03", "end": "07-04", "weather": "/x/Chicago_TMY3.epw"}})
    )
    return kpis


# (fan W, chiller W, ZAT offset K, SWT °C); energy ordering DRL < RE < G36 < A2006 as in the paper
SPECS = {
    "a2006": (900.0, 6000.0, 1.5, 7.0),
    "g36": (800.0, 5900.0, 1.8, 7.0),
    "reference": (700.0, 5600.0, 1.0, 9.0),
    "search": (450.0, 5200.0, 0.3, 10.0),
    "drl": (300.0, 5000.0, 0.2, 11.0),
    "rules": (320.0, 5100.0, 0.6, 10.5),
    "rules_refined": (310.0, 5050.0, 0.4, 10.8),
}
FOLDERS = {
    "a2006": "a2006",
    "g36": "g36",
    "reference": "reference",
    "search": "search",
    "drl": "drl",
    "rules": "rules",
    "rules_refined": "refined",
}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    kpis = {}
    for i, (key, (fan, ch, off, swt)) in enumerate(SPECS.items()):
        kpis[key] = write_run(root / FOLDERS[key], key, synthetic_timeseries(fan, ch, off, swt, seed=i))
    dec = pd.DataFrame(
        {
            "month": 7,
            "day": np.repeat([3, 4], 26),
            "hour": np.tile(np.arange(6, 19, 0.5), 2),
            "swt_rule": np.tile(np.arange(26) % 4 + 1, 2),
        }
    )
    dec.to_parquet(root / "rules" / "decisions.parquet")
    (root / "rules" / "rules_never_fired.json").write_text(json.dumps({"swt": [5], "damper": [], "valve": []}))
    (root / "train").mkdir()
    pd.DataFrame(
        {
            "episode": [0, 1, 2],
            "kind": ["expert_a2006", "train", "deployment"],
            "energy_fan_kWh": [20.0, 15.0, 8.0],
            "energy_chiller_kWh": [140.0, 130.0, 120.0],
            "zat_violation": [300.0, 900.0, 50.0],
            "sat_violation": [100.0, 400.0, 20.0],
            "reward": [-560.0, -1445.0, -198.0],
        }
    ).to_csv(root / "train" / "episodes.csv", index=False)
    ex = root / "extract"
    ex.mkdir()
    pd.DataFrame(
        {
            "action": ["swt", "damper", "valve"],
            "depth": [3, 2, 3],
            "n_leaves": [5, 4, 6],
            "fit_mae": [0.5, 0.02, 0.05],
            "fit_mse": [0.4, 0.001, 0.01],
            "fit_rmse": [0.63, 0.03, 0.1],
            "cv_rmse": [0.9, 0.05, 0.2],
            "teacher_data_mae": [0.5, 0.02, 0.05],
            "teacher_data_mse": [0.4, 0.001, 0.01],
            "teacher_data_rmse": [0.63, 0.03, 0.1],
        }
    ).to_csv(ex / "tree_metrics.csv", index=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.text(0.5, 0.5, "SWT tree")
    fig.savefig(ex / "tree_swt.png")
    plt.close(fig)
    (ex / "rules.md").write_text(
        "# Extracted supervisory rules\n\n- **Rule 1:** IF SAT <= 13 °C THEN set SWT to 11 °C\n"
    )
    rep = build_report(
        root,
        context={"quick": True, "episodes": 3, "seed": 0, "refined_iteration": 1},
        stages={"a2006": {"wall_time_s": 1.0, "skipped": False}},
    )
    return root, rep, kpis


def test_tables_rows_columns_and_paper_values(study):
    root, rep, kpis = study
    t5 = rep.tables["table5"]
    assert list(t5["key"]) == list(SPECS)
    for col in ("fan_kWh", "chiller_kWh", "total_kWh", "paper_fan_kWh", "paper_chiller_kWh", "paper_total_kWh"):
        assert col in t5.columns
    row = t5.set_index("key").loc["drl"]
    assert row["total_kWh"] == pytest.approx(kpis["drl"]["energy_total_kWh"], rel=1e-12)
    assert row["paper_total_kWh"] == PAPER_KPIS["drl"]["energy_total_kWh"] == 938.0
    assert math.isnan(t5.set_index("key").loc["rules_refined", "paper_total_kWh"])  # not in the paper
    t6 = rep.tables["table6"].set_index("key")
    assert t6.loc["g36", "paper_zat_violation_degC"] == 14.8
    assert t6.loc["a2006", "paper_kWh_per_m2"] == pytest.approx(1179.0 / 511.16)
    assert t6.loc["rules", "tdis_Kh_per_zone"] == pytest.approx(kpis["rules"]["tdis_Kh_per_zone"])
    op = kpis["rules"]["zat_violation_operating_degC"]
    assert math.isfinite(op) and t6.loc["rules", "zat_violation_operating_degC"] == pytest.approx(op)
    t4 = rep.tables["table4"].set_index("key")
    assert list(t4.index) == ["swt", "damper", "valve"]
    assert t4.loc["swt", "paper_RMSE"] == PAPER_TREE_METRICS["swt"]["rmse"] == 1.064
    assert t4.loc["valve", "MAE"] == 0.05 and t4.loc["valve", "rules"] == 6
    for name in ("table4", "table5", "table6"):
        csv = pd.read_csv(rep.out_dir / "tables" / f"{name}.csv")
        assert len(csv) == len(rep.tables[name])
        md = (rep.out_dir / "tables" / f"{name}.md").read_text()
        assert md.count("\n") == len(rep.tables[name]) + 2


def test_energy_check_equals_hand_integral(study):
    _, rep, kpis = study
    # hand: (fan + chiller) W x 13 h/day x 2 days / 1000
    for key, (fan, ch, _, _) in SPECS.items():
        assert rep.energy_check[key] == pytest.approx((fan + ch) * 13 * 2 / 1000.0, rel=1e-9)
        assert kpis[key]["energy_total_kWh"] == pytest.approx(rep.energy_check[key], rel=1e-9)


def test_discussion_numbers_are_the_computed_ones(study):
    _, rep, kpis = study
    num = rep.discussion.numbers
    e = {k: v["energy_total_kWh"] for k, v in kpis.items()}
    s = 100 * (e["a2006"] - e["drl"]) / e["a2006"]
    assert num["saving_drl_vs_a2006_pct"] == pytest.approx(s)
    text = rep.discussion.markdown()
    summary = "\n".join(rep.discussion.summary)
    assert f"DRL (paper preset) uses {s:.1f} % less than A2006" in summary and f"{s:.1f} %" not in text
    assert num["re_vs_drl_pct"] == pytest.approx(100 * (e["rules"] - e["drl"]) / e["drl"])
    assert num["order"] == ["drl", "rules", "g36", "a2006"] and num["paper_order_holds"]
    assert "holds in this simulation" in text
    assert num["drl_fewer_violations_than_baselines"] is True
    assert num["n_rules_never_fired"] == 1
    assert "QUICK run" in text


def test_discussion_says_when_the_ordering_fails():
    k = {
        "a2006": {
            "energy_total_kWh": 100.0,
            "energy_fan_kWh": 10.0,
            "energy_chiller_kWh": 90.0,
            "zat_violation_degC": 1.0,
        },
        "g36": {
            "energy_total_kWh": 110.0,
            "energy_fan_kWh": 12.0,
            "energy_chiller_kWh": 98.0,
            "zat_violation_degC": 2.0,
        },
        "drl": {
            "energy_total_kWh": 105.0,
            "energy_fan_kWh": 8.0,
            "energy_chiller_kWh": 97.0,
            "zat_violation_degC": 3.0,
        },
        "rules": {
            "energy_total_kWh": 95.0,
            "energy_fan_kWh": 8.0,
            "energy_chiller_kWh": 87.0,
            "zat_violation_degC": 0.5,
        },
    }
    d = discuss(k)
    assert not d.numbers["paper_order_holds"] and d.numbers["order"] == ["rules", "a2006", "drl", "g36"]
    text = d.markdown()
    assert "does not hold" in text and "DRL uses 105.0 kWh, more than RE (95.0 kWh)" in text
    assert "A2006 uses 100.0 kWh, more than" not in text  # A2006 < G36 is an inversion of the paper too
    assert "G36 uses 110.0 kWh, more than A2006 (100.0 kWh)" in text
    assert d.numbers["saving_drl_vs_a2006_pct"] == pytest.approx(pct_saving(100.0, 105.0)) == pytest.approx(-5.0)
    summary = "\n".join(d.summary)
    assert "DRL (paper preset) uses 5.0 % more than A2006" in summary
    assert d.numbers["drl_saving_in_paper_range"] is False
    assert "~18–20 % saving **does not hold** (smaller here)" in summary
    assert "G36 uses 10.0 % more energy than A2006 (paper: 2.8 % less): **does not hold**" in summary


def test_figures_exist_and_are_png(study):
    root, rep, _ = study
    assert set(rep.figures) == set(FIGURES)
    for key, path in rep.figures.items():
        assert path.name == FIGURES[key][0]
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert rep.missing == []


def test_html_is_self_contained(study):
    _, rep, _ = study
    html = rep.html_path.read_text()
    assert html.count("data:image/png;base64,") == len(FIGURES)
    assert not re.search(r"src=['\"](?!data:)", html)  # no external image references
    for title in ("Table 4", "Table 5", "Table 6", "Discussion", "Extracted rules", "Run metadata"):
        assert title in html
    md = rep.markdown_path.read_text()
    for name, _ in FIGURES.values():
        assert f"(figures/{name})" in md


def test_table4_rejects_other_csv():
    with pytest.raises(ValueError, match="tree_metrics.csv"):
        table4(pd.DataFrame({"x": [1]}))


def test_missing_results_raise(tmp_path):
    with pytest.raises(InputFileError, match="vavlab reproduce"):
        build_report(tmp_path)


def test_table6_and_5_handle_a_partial_study():
    k = {
        "g36": {
            "energy_total_kWh": 10.0,
            "energy_fan_kWh": 1.0,
            "energy_chiller_kWh": 9.0,
            "zat_violation_degC": 0.0,
            "tdis_Kh_per_zone": 0.0,
            "energy_kWh_per_m2": 0.02,
        }
    }
    assert math.isnan(table5(k).loc[0, "vs_A2006_pct"])
    assert table6(k).loc[0, "paper_zat_violation_degC"] == 14.8
    # KPIs a result lacks stay NaN (an older kpis.json); present ones map to the percent columns
    assert math.isnan(table6(k).loc[0, "rh_mean_pct"]) and math.isnan(table6(k).loc[0, "oa_deficit_m3"])
    k["g36"].update(
        fan_share=0.1,
        occupied_rh_mean_pct=52.0,
        occupied_rh_max_pct=61.0,
        rh_above_60_h_per_zone=1.5,
        ventilation_deficit_share=0.88,
        ventilation_deficit_m3=1234.0,
    )
    row = table6(k).loc[0]
    assert row["fan_share_pct"] == pytest.approx(10.0) and row["rh_max_pct"] == 61.0
    assert row["oa_below_Vot_pct"] == pytest.approx(88.0) and row["oa_deficit_m3"] == 1234.0


def test_discussion_reports_computing_time_from_context():
    k = {
        "a2006": {
            "energy_total_kWh": 100.0,
            "energy_fan_kWh": 10.0,
            "energy_chiller_kWh": 90.0,
            "zat_violation_degC": 1.0,
        }
    }
    d = discuss(k, context={"train_wall_s": 150.0, "episodes": 3, "deployment_wall_s": 12.5})
    text = d.markdown()
    assert "took 2.5 min here" in text and "took 12.5 s" in text and d.numbers["train_wall_s"] == 150.0


def test_energy_integral_hand_value():
    # 1 kW fan + 2 kW chiller for two 30-min records = 3 kWh
    ts = pd.DataFrame({"fan_power": [1000.0, 1000.0], "chiller_power": [2000.0, 2000.0], "dt_s": [1800.0, 1800.0]})
    assert energy_integral_kwh(ts) == pytest.approx(3.0, rel=1e-12)


def test_report_uses_the_runs_floor_area_and_shows_plant_capacity(study, tmp_path):
    root, rep, _ = study
    text = rep.markdown_path.read_text()
    # the fixture's runs have no design in metadata.json: area = total energy / intensity
    assert f"kWh/m² ({AREA:.2f} m² conditioned floor area of this run)" in text
    assert "## Plant capacity" in text and "not recorded (run of an older vavlab)" in text
    # a run with capacity figures and a design: its own floor area and the flag's warning
    from vavlab.report.build import floor_area_m2, load_run
    from vavlab.report.sections import _capacity_lines

    run = load_run(root / "a2006", "a2006")
    run.metadata["design"] = {"floor_area": [100.0, 50.5]}
    assert floor_area_m2({"a2006": run}) == pytest.approx(150.5)
    cap = {
        "fan_at_max_share": 0.5,
        "box_starved_share": {"Z": 0.2},
        "worst_zone": "Z",
        "undersized": True,
        "undersized_share": 0.1,
        "zone_hours_out_of_plant_range": 3.0,
        "overcooled_share": {"Z": 0.0},
        "overcooled_zone": "Z",
        "overcooled": False,
    }
    (line,) = _capacity_lines({"a2006": {"capacity": cap}})
    assert "fan at full speed 50.0% of occupied time" in line and "undersized: **yes**" in line
    assert "3.0 h" in line and "warning: the plant looks undersized" in line


# -- summary, held-out section, table boxes, findings once (issue 14) --------------------------------

# hand-made protocol results: two test periods, 5 seeds of the vavlab preset, three baselines;
# energy [kWh], ZAT [°C·h], tdis [K·h/zone]; days 1..5 of each period with equal daily shares
SEEDS = (0, 1, 2, 3, 4)
LEARNED = {"july": [1300.0, 1320.0, 1280.0, 1400.0, 1310.0], "august": [1350.0, 1500.0, 1340.0, 1330.0, 1360.0]}
LEARNED_ZAT = [0.1, 0.2, 0.7, 0.05, 0.3]  # seed 2 outside the 0.5 °C·h bound
BASE = {
    "july": {"a2006": 1450.0, "g36": 1380.0, "search": 1200.0},
    "august": {"a2006": 1480.0, "g36": 1400.0, "search": 1250.0},
}
DAYS = 5


def _protocol(folder):
    rows, daily = [], {}

    def add(tid, kind, row, period, seed, e, zat, ckpt=None):
        rows.append(
            {
                "trial_id": tid,
                "kind": kind,
                "row": row,
                "period": period,
                "seed": seed,
                "checkpoint": ckpt,
                "selected": False,
                "status": "done",
                "error": None,
                "energy_total_kWh": e,
                "energy_fan_kWh": 0.1 * e,
                "energy_chiller_kWh": 0.9 * e,
                "zat_violation_degC": zat,
                "zat_violation_operating_degC": zat,
                "tdis_Kh_per_zone": zat / 10.0,
                "ventilation_deficit_share": 0.0,
            }
        )
        if period is not None:
            daily[tid] = {f"07-{d:02d}": e / DAYS for d in range(1, DAYS + 1)}

    for s in SEEDS:
        add(f"train-{s}", "train", "vavlab", None, s, np.nan, np.nan)
        for period, energies in LEARNED.items():
            add(f"test-{period}-{s}", "test", "vavlab", period, s, energies[s], LEARNED_ZAT[s], ckpt=3)
    for period, base in BASE.items():
        for name, e in base.items():
            add(f"base-{period}-{name}", "baseline", name, period, None, e, 0.0)
    table = pd.DataFrame(rows)
    for c in ("seed", "checkpoint"):
        table[c] = table[c].astype("Int64")
    table = add_paired(table, daily, "g36")
    summary = summary_table(
        table,
        daily,
        presets=["vavlab"],
        baselines=["a2006", "g36", "search"],
        periods=list(LEARNED),
        comfort=ComfortBounds(),
    )
    folder.mkdir(parents=True)
    table.to_parquet(folder / "protocol.parquet")
    summary.to_parquet(folder / "summary.parquet")
    return folder


@pytest.fixture(scope="module")
def with_protocol(study, tmp_path_factory):
    root, _, kpis = study
    proto = _protocol(tmp_path_factory.mktemp("proto") / "protocol")
    rep = build_report(root, tmp_path_factory.mktemp("rep"), protocol_dir=proto, context={"quick": True})
    return rep, kpis, proto


def _summary_section(md: str) -> str:
    return md.split("## Summary", 1)[1].split("\n## ", 1)[0]


def test_summary_opens_the_report_with_a_row_per_controller(study):
    _, rep, kpis = study
    md = rep.markdown_path.read_text()
    headings = re.findall(r"^## (.+)$", md, flags=re.M)
    assert headings[:2] == ["Summary", "Discussion"] and md.index("## Summary") < md.index("Table 4")
    head = rep.tables["summary"].set_index("key")
    assert list(head.index) == list(kpis)  # every controller present: A2006 … RE refined
    g36 = kpis["g36"]["energy_total_kWh"]
    for key, k in kpis.items():
        assert head.loc[key, "kWh"] == pytest.approx(k["energy_total_kWh"], rel=1e-12)
        assert head.loc[key, "vs G36 [%]"] == pytest.approx(100 * (k["energy_total_kWh"] - g36) / g36)
        assert head.loc[key, "ZAT [°C·h]"] == pytest.approx(k["zat_violation_degC"])
        assert head.loc[key, "tdis [K·h/zone]"] == pytest.approx(k["tdis_Kh_per_zone"])
    section = _summary_section(md)
    assert f"| DRL paper preset | {kpis['drl']['energy_total_kWh']:.1f} |" in section
    bullets = [line for line in section.splitlines() if line.startswith("- ")]
    assert 3 <= len(bullets) <= 6 and len(section.splitlines()) <= 25  # one screen
    # the bullets' numbers are the data's: G36 vs A2006 against the paper's 2.8 %
    a = kpis["a2006"]["energy_total_kWh"]
    s = 100 * (a - g36) / a
    p = 100 * (PAPER_KPIS["a2006"]["energy_total_kWh"] - PAPER_KPIS["g36"]["energy_total_kWh"]) / 1179.0
    assert f"G36 uses {s:.1f} % less energy than A2006 (paper: {p:.1f} % less): **holds**" in section
    share = kpis["a2006"]["energy_fan_kWh"] / a
    assert f"{100 * share:.1f} % here vs {100 * 213 / 1179:.1f} % in the paper" in section
    assert "Held-out evaluation over seeds: not in this report" in section
    assert "Held-out evaluation over seeds (vavlab protocol)" not in headings  # no protocol: no section


def test_each_finding_is_stated_once(study):
    _, rep, kpis = study
    md = rep.markdown_path.read_text()
    e = {k: v["energy_total_kWh"] for k, v in kpis.items()}
    g36_vs_a2006 = f"{100 * (e['a2006'] - e['g36']) / e['a2006']:.1f} %"
    drl_vs_a2006 = f"{100 * (e['a2006'] - e['drl']) / e['a2006']:.1f} %"
    fan_share = f"{100 * kpis['a2006']['energy_fan_kWh'] / e['a2006']:.1f} %"
    for claim in (g36_vs_a2006, drl_vs_a2006, fan_share):
        assert md.count(claim) == 1, claim
    disc = rep.discussion.markdown()
    assert g36_vs_a2006 not in disc and fan_share not in disc  # the summary states them; the discussion doesn't
    # the seeds/figures provenance and the totals are not restated in the discussion
    assert f"A2006 {e['a2006']:.1f} kWh" not in disc


def test_html_wraps_every_table_in_a_scroll_box(study):
    _, rep, _ = study
    html = rep.html_path.read_text()
    n_tables = html.count("<table")
    assert n_tables >= 4  # summary, Tables 4-6
    assert html.count("<div class='tablewrap'><table") == n_tables and html.count("</table></div>") == n_tables
    assert ".tablewrap{overflow-x:auto" in html
    assert "<h2 id='summary'>Summary</h2>" in html and 'href="#discussion"' in html
    assert "paper_<wbr>total_<wbr>kWh" in html  # long column names may wrap at underscores
    assert wrap_tables("<p>x</p><table a='1'></table>") == "<p>x</p><div class='tablewrap'><table a='1'></table></div>"


def test_heldout_section_and_rows_from_the_protocol_files(with_protocol):
    rep, _, proto = with_protocol
    md = rep.markdown_path.read_text()
    assert "## Held-out evaluation over seeds (vavlab protocol)" in md
    head = rep.tables["summary"].set_index("key")
    row = head.loc["protocol:vavlab"]
    med = float(np.median(LEARNED["july"]))  # 1310 kWh, hand median of the five seeds
    assert row["controller"] == "DRL vavlab preset (median of 5 seeds, protocol july)"
    assert row["kWh"] == pytest.approx(med)
    assert row["vs G36 [%]"] == pytest.approx(100 * (med - 1380.0) / 1380.0)  # the protocol's G36, not the study's
    assert row["ZAT [°C·h]"] == pytest.approx(0.2)
    written = pd.read_parquet(proto / "summary.parquet").set_index(["row", "period"]).loc[("vavlab", "july")]
    lo, hi = written["energy_median_ci_low"], written["energy_median_ci_high"]
    assert 1280.0 <= lo <= med <= hi <= 1400.0 and row["kWh spread"] == f"CI {lo:.1f}–{hi:.1f}"
    assert head.loc["a2006", "kWh spread"] == "–"  # one run: no spread
    t = rep.tables["heldout"]
    assert list(dict.fromkeys(t["period"])) == ["july", "august"]
    jul = t[(t["period"] == "july") & (t["controller"] == "DRL vavlab preset")].iloc[0]
    assert jul["kWh median [CI]"].startswith(f"{med:.1f} [")
    # seeds below G36's 1380 kWh and within ZAT <= 0.5, tdis <= 0.1: seeds 0, 1, 4 (seed 2 too warm, 3 above)
    assert jul["beat G36"] == "3/5"
    assert jul["gap captured [%]"] == f"{100 * (1380.0 - med) / (1380.0 - 1200.0):.0f}"
    # paired daily difference: equal daily shares -> (mean of seeds - G36) / days, exactly
    d = (np.mean(LEARNED["july"]) - 1380.0) / DAYS
    assert jul["Δ/day vs G36 [kWh] [CI]"].startswith(f"{d:.2f}")
    seeds = rep.tables["heldout_seeds"]
    assert len(seeds) == len(SEEDS) and seeds.iloc[2]["august"] == f"{LEARNED['august'][2]:.1f} / 0.70 / 0.070"
    bullet = [b for b in rep.discussion.summary if b.startswith("Best learned row")][0]
    assert f"july: DRL vavlab preset {100 * (med - 1380.0) / 1380.0:+.1f} % vs G36, 3/5 seeds beat G36" in bullet
    html = rep.html_path.read_text()
    assert html.count("<table") == html.count("<div class='tablewrap'><table")


def test_protocol_dir_without_summary_is_a_clear_error(study, tmp_path):
    root, _, _ = study
    with pytest.raises(InputFileError, match="vavlab protocol --out"):
        build_report(root, tmp_path / "r", protocol_dir=tmp_path / "nothing")


def test_report_inputs_digest_follows_the_protocol_summary(tmp_path):
    assert protocol_digests(tmp_path) == {}
    proto = _protocol(tmp_path / "protocol")
    first = protocol_digests(proto)
    assert set(first) == {"summary.parquet", "protocol.parquet"}
    s = pd.read_parquet(proto / "summary.parquet")
    s.loc[0, "energy_median"] += 1.0  # new protocol results
    s.to_parquet(proto / "summary.parquet")
    second = protocol_digests(proto)
    assert second["summary.parquet"] != first["summary.parquet"]
    assert second["protocol.parquet"] == first["protocol.parquet"]


# -- paper actions vs extended actions, the zone offset by hour (issue 17) ---------------------------

# hand-made protocol: the vavlab preset with the paper's actions and with actions=extended (5 seeds),
# baselines g36 and g36+0.5K; one test period (july, 3 weekdays + a weekend day), humidity per trial.
EXT_ENERGY = {
    "vavlab": [1300.0, 1320.0, 1280.0, 1400.0, 1310.0],
    "vavlab-extended": [1150.0, 1170.0, 1120.0, 1160.0, 1190.0],
}
EXT_BASE = {"g36": 1380.0, "g36+0.5K": 1300.0}
EXT_RH = {"vavlab": 52.0, "vavlab-extended": 55.0, "g36": 50.0, "g36+0.5K": 53.0}  # RH mean [%], + EXT_RH_SEED
EXT_RH_SEED = (0.0, 0.1, 0.2, 0.3, 2.0)  # skewed: the median (+0.2) is not the mean (+0.52)


def _offset_decisions(seed: int) -> pd.DataFrame:
    """30-min decisions 06:00–18:30 on 3–5 July 2017 (Mon–Wed) and Sunday 2 July: the offset
    0.08 K x (hour − 8) + 0.05 K x seed on the weekdays (seed 4 at 18:30: 1.04 K, applied as the 1 K
    limit), 0.9 K on Sunday."""
    rows = []
    for day, dow in ((2, 1), (3, 2), (4, 3), (5, 4)):
        for h in np.arange(6.0, 19.0, 0.5):
            off = 0.9 if dow == 1 else 0.08 * (h - 8.0) + 0.05 * seed
            rows.append({"month": 7, "day": day, "hour": h, "day_of_week": dow, "swt": 10.0, "zone_offset": off})
    return pd.DataFrame(rows)


def _extended_protocol(folder, *, with_json: bool = True, label: str = "vavlab-extended"):
    rows, daily = [], {}
    (folder / "trials").mkdir(parents=True)

    def add(tid, kind, row, period, seed, e, rh):
        rows.append(
            {
                "trial_id": tid,
                "kind": kind,
                "row": row,
                "period": period,
                "seed": seed,
                "checkpoint": None if kind == "baseline" else 3,
                "selected": False,
                "status": "done",
                "error": None,
                "energy_total_kWh": e,
                "energy_fan_kWh": 0.1 * e,
                "energy_chiller_kWh": 0.9 * e,
                "zat_violation_degC": 0.1,
                "zat_violation_operating_degC": 0.1,
                "tdis_Kh_per_zone": 0.01,
                "ventilation_deficit_share": 0.0,
                "occupied_rh_mean_pct": rh,
                "occupied_rh_max_pct": rh + 10.0,
                "rh_above_60_h_per_zone": rh - 50.0,
            }
        )
        daily[tid] = {f"07-{d:02d}": e / DAYS for d in range(1, DAYS + 1)}

    for s in SEEDS:
        for row, energies in EXT_ENERGY.items():
            name = label if row == "vavlab-extended" else row
            add(f"train-{name}-{s}", "train", name, None, s, np.nan, np.nan)
            tid = f"test-{name}-july-{s}"
            add(tid, "test", name, "july", s, energies[s], EXT_RH[row] + EXT_RH_SEED[s])
            sim = folder / "trials" / tid / "sim"
            sim.mkdir(parents=True)
            if row == "vavlab-extended":
                _offset_decisions(s).to_parquet(sim / "decisions.parquet")
    for name, e in EXT_BASE.items():
        add(f"base-july-{name}", "baseline", name, "july", None, e, EXT_RH[name])
    table = pd.DataFrame(rows)
    for c in ("seed", "checkpoint"):
        table[c] = table[c].astype("Int64")
    table = add_paired(table, daily, "g36")
    summary = summary_table(
        table,
        daily,
        presets=["vavlab", label],
        baselines=list(EXT_BASE),
        periods=["july"],
        comfort=ComfortBounds(),
    )
    table.to_parquet(folder / "protocol.parquet")
    summary.to_parquet(folder / "summary.parquet")
    if with_json:
        settings = {
            "learned": [
                {"row": "vavlab", "preset": "vavlab", "overrides": {}},
                {"row": label, "preset": "vavlab", "overrides": {"actions": "extended"}},
            ],
            "baselines": [{"row": n, "name": n, "kwargs": {}} for n in EXT_BASE],
        }
        (folder / "protocol.json").write_text(json.dumps({"settings": settings, "trials": []}))
    return folder


def _hand_profile(seeds=SEEDS) -> dict[int, float]:
    """Mean over the seeds of the hourly mean offset on the weekdays' occupied hours (08–19 h)."""
    out = {}
    for h in range(8, 19):
        per_seed = [np.mean([min(0.08 * (x - 8.0) + 0.05 * s, 1.0) for x in (h, h + 0.5)]) for s in seeds]
        out[h] = float(np.mean(per_seed))
    return out


@pytest.fixture(scope="module")
def with_extended(study, tmp_path_factory):
    root, _, _ = study
    proto = _extended_protocol(tmp_path_factory.mktemp("proto_ext") / "protocol")
    rep = build_report(root, tmp_path_factory.mktemp("rep_ext"), protocol_dir=proto, context={"quick": True})
    return rep, proto


def test_paper_vs_extended_table_pairs_rows_from_the_protocol_files(with_extended):
    rep, _ = with_extended
    t = rep.tables["paper_vs_extended"].set_index("controller")
    assert list(t.index) == ["DRL vavlab preset", "vavlab-extended", "G36", "g36+0.5K"]
    assert list(t["actions"]) == ["paper (3 actions)", "extended actions", "no offset", "fixed +0.5 K"]
    med_p, med_e = float(np.median(EXT_ENERGY["vavlab"])), float(np.median(EXT_ENERGY["vavlab-extended"]))
    assert t.loc["vavlab-extended", "vs paper actions [%]"] == f"{100 * (med_e - med_p) / med_p:+.1f}"  # -11.5
    assert t.loc["g36+0.5K", "vs paper actions [%]"] == f"{100 * (1300.0 - 1380.0) / 1380.0:+.1f}"  # -5.8
    assert t.loc["DRL vavlab preset", "vs paper actions [%]"] == "–"
    assert t.loc["vavlab-extended", "kWh median [CI]"].startswith(f"{med_e:.1f} [")  # 5 seeds: with a CI
    assert t.loc["vavlab-extended", "seeds"] == 5 and t.loc["G36", "seeds"] == "–"
    # humidity: medians over the seeds (RH 55.0 + 0, 0.1, 0.2, 0.3, 2.0: median 55.2), the baseline's one run
    assert t.loc["vavlab-extended", "RH mean [%]"] == "55.2" and t.loc["vavlab-extended", "RH max [%]"] == "65.2"
    assert t.loc["vavlab-extended", "h > 60 % RH [h/zone]"] == "5.2" and t.loc["g36+0.5K", "RH mean [%]"] == "53.0"
    md = rep.markdown_path.read_text()
    assert "\n## Paper actions vs extended actions (zone offset)\n" in md
    html = rep.html_path.read_text()
    assert html.count("<table") == html.count("<div class='tablewrap'><table")  # every table in a scroll box


def test_offset_profile_table_and_figure_match_a_hand_computation(with_extended):
    rep, _ = with_extended
    prof = rep.tables["offset_profile"]
    col = "vavlab-extended, july [K]"
    assert list(prof["hour"]) == [f"{h:02d}–{h + 1:02d}" for h in range(8, 19)] + ["occupied mean"]
    hand = _hand_profile()
    for i, h in enumerate(range(8, 19)):
        per_seed = [np.mean([min(0.08 * (x - 8.0) + 0.05 * s, 1.0) for x in (h, h + 0.5)]) for s in SEEDS]
        # Sunday's 0.9 K and the hours before 08:00 are not occupied: left out; 1.04 K is applied as 1 K
        assert prof.loc[i, col] == f"{hand[h]:.2f} [{min(per_seed):.2f}–{max(per_seed):.2f}]"
    assert prof.loc[0, col] == "0.12 [0.02–0.22]"  # 08–09 h: 0.02 + 0.05 s, mean over s = 0..4
    assert prof.loc[10, col] == "0.92 [0.82–1.00]"  # 18–19 h: seed 4 (0.98, 1.04 -> 1.0) 0.99, shown 1.00
    whole = [np.mean([min(0.08 * (x - 8.0) + 0.05 * s, 1.0) for x in np.arange(8.0, 19.0, 0.5)]) for s in SEEDS]
    assert prof.iloc[-1][col] == f"{np.mean(whole):.2f} [{min(whole):.2f}–{max(whole):.2f}]"
    fig = rep.figures["offset_profile"]
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.name in rep.markdown_path.read_text()


def test_summary_adds_one_line_for_the_extended_actions(with_extended, with_protocol):
    rep, _ = with_extended
    md = rep.markdown_path.read_text()
    section = _summary_section(md)
    bullets = [line for line in section.splitlines() if line.startswith("- ")]
    old = [line for line in _summary_section(with_protocol[0].markdown_path.read_text()).splitlines()]
    assert len(bullets) == len([x for x in old if x.startswith("- ")]) + 1 <= 6 and len(section.splitlines()) <= 25
    med_p, med_e = float(np.median(EXT_ENERGY["vavlab"])), float(np.median(EXT_ENERGY["vavlab-extended"]))
    line = [b for b in bullets if b.startswith("- Extended actions (zone offset)")][0]
    # hand: 1160 vs 1310 kWh (paper-action row), vs 1300 kWh (g36+0.5K, the only fixed offset)
    assert f"july: vavlab-extended {100 * (med_e - med_p) / med_p:+.1f} % vs its paper-action row" in line
    assert f"{100 * (med_e - 1300.0) / 1300.0:+.1f} % vs the best fixed offset (g36+0.5K)" in line
    assert rep.discussion.numbers["heldout_extended_vs_paper_pct"]["july"] == pytest.approx(
        100 * (med_e - med_p) / med_p
    )
    assert md.count("Paper actions vs extended actions") == 1  # the table once, not restated


def test_pairing_from_labels_of_an_older_protocol_without_json_or_humidity(study, tmp_path):
    from vavlab.report.heldout import action_pairs, load_heldout, paper_vs_extended_table

    proto = _extended_protocol(tmp_path / "protocol", with_json=False, label="vavlab+actions=extended")
    s = pd.read_parquet(proto / "summary.parquet")
    s.drop(columns=[c for c in s.columns if "rh" in c]).to_parquet(proto / "summary.parquet")
    t = pd.read_parquet(proto / "protocol.parquet")
    t.drop(columns=["occupied_rh_mean_pct", "occupied_rh_max_pct", "rh_above_60_h_per_zone"]).to_parquet(
        proto / "protocol.parquet"
    )
    held = load_heldout(proto, required=True)
    pairs = {(p.kind, p.paper): [r for r, _ in p.variants] for p in action_pairs(held)}
    assert pairs == {("learned", "vavlab"): ["vavlab+actions=extended"], ("baseline", "g36"): ["g36+0.5K"]}
    table = paper_vs_extended_table(held).set_index("controller")
    assert table.loc["vavlab+actions=extended", "RH mean [%]"] == "–"  # no humidity anywhere: "–", no crash
    root, _, _ = study
    rep = build_report(root, tmp_path / "rep", protocol_dir=proto, context={"quick": True})
    assert "paper_vs_extended" in rep.tables


def test_no_extended_rows_no_table(with_protocol):
    rep, _, _ = with_protocol
    assert "paper_vs_extended" not in rep.tables and "offset_profile" not in rep.tables
    assert "Paper actions vs extended actions" not in rep.markdown_path.read_text()


def test_best_learned_row_is_chosen_comfort_first():
    """The summary's best learned row: the most seeds beating G36 within the comfort bounds, then
    the lowest median energy. A row 10 kWh cheaper whose fifth seed overheats (4/5) is not it."""
    from vavlab.report.heldout import HeldOut, best_learned

    rows = [
        ("g36", "baseline", 1396.0, None),
        ("cheap-but-hot", "learned", 1218.0, 4),
        ("comfortable", "learned", 1228.0, 5),
        ("also-comfortable", "learned", 1240.0, 5),
    ]
    summary = pd.DataFrame(
        [{"period": "july", "row": r, "kind": k, "energy_median": e, "n_beat_g36": b, "n": 5} for r, k, e, b in rows]
    )
    summary["n_beat_g36"] = summary["n_beat_g36"].astype("Int64")
    (b,) = best_learned(HeldOut(folder=Path("."), summary=summary, trials=None))
    assert b["row"] == "comfortable" and b["n_beat"] == 5
    assert b["vs_g36_pct"] == pytest.approx(100 * (1228.0 - 1396.0) / 1396.0, abs=1e-9)
    # equal seed counts: the lower energy
    summary.loc[summary["row"] == "cheap-but-hot", "n_beat_g36"] = 5
    (b,) = best_learned(HeldOut(folder=Path("."), summary=summary, trials=None))
    assert b["row"] == "cheap-but-hot"


def test_best_fixed_offset_is_chosen_on_validation_within_the_comfort_bounds():
    """The fixed offset a learned offset is compared with (protocol numbers of this version): on
    June only 0.7 K is within the bounds (0.8 K: tdis 0.111; 1.0 K: 6.2 °C·h), so it is the
    comparison on July although 0.8 K and 1.0 K use less there; without validation results the
    lowest energy within the bounds on the period itself (0.8 K); none within: None."""
    from vavlab.report.heldout import HeldOut, best_fixed_offset

    runs = {  # row: (June kWh, ZAT, tdis), (July kWh, ZAT, tdis)
        "reference+0.7K": ((843.1, 0.0, 0.074), (1180.6, 0.0, 0.007)),
        "reference+0.8K": ((830.2, 0.0, 0.111), (1159.1, 0.0, 0.072)),
        "reference+1.0K": ((807.5, 6.2, 1.946), (1119.9, 8.87, 2.728)),
    }
    recs = [
        {
            "period": p,
            "row": r,
            "kind": "baseline",
            "energy_median": v[0],
            "zat_median": v[1],
            "tdis_median": v[2],
            "n": 1,
        }
        for r, (june, july) in runs.items()
        for p, v in (("validation", june), ("july", july))
    ]
    held = HeldOut(folder=Path("."), summary=pd.DataFrame(recs), trials=None)
    assert best_fixed_offset(held, list(runs), "july") == "reference+0.7K"
    july_only = HeldOut(folder=Path("."), summary=pd.DataFrame([x for x in recs if x["period"] == "july"]), trials=None)
    assert best_fixed_offset(july_only, list(runs), "july") == "reference+0.8K"
    assert best_fixed_offset(july_only, ["reference+1.0K"], "july") is None
