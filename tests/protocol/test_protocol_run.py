"""A tiny real protocol (2 seeds, 2-day periods, 2 episodes): failures recorded, resume, the tables.

Run first without the rules rows, then with them (only the rules trials and the failed ones run).

One test period runs on a building EnergyPlus cannot read: its baseline and test trials
fail, the others finish, and a rerun skips every finished trial and retries only the failed
ones, writing the same summary. Two learned rows (the vavlab preset with the paper's actions
and with ``actions=extended``) and two baselines (``g36``, ``g36+0.5K``): the humidity KPIs in
the tables, and the report's paper-vs-extended table and zone-offset profile (issue 17)
checked against hand computations from the trials' files.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.protocol import Baseline, run_protocol
from vavlab.protocol.select import select_checkpoint
from vavlab.spec import RunSpec

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("protocol")
    broken = root / "broken.idf"
    broken.write_text("this is not an EnergyPlus model\n")
    settings = {
        "seeds": (0, 1),
        "train_spec": RunSpec(start="07-03", end="07-04"),
        "validation": RunSpec(start="06-05", end="06-06"),
        "tests": {
            "july": RunSpec(start="07-05", end="07-06"),
            "broken": RunSpec(start="07-05", end="07-06", building=str(broken)),
        },
        "presets": ("vavlab", ("vavlab-extended", "vavlab", {"actions": "extended"})),
        "baselines": (Baseline("g36", label="g36"), Baseline("g36+0.5K")),
        "episodes": 2,
        "engine": "serial",
        "progress": False,
    }
    without_rules = run_protocol(root / "out", **settings, rules=False)
    first = run_protocol(root / "out", **settings)  # with the rules rows (the default)
    md_first = (root / "out" / "summary.md").read_text()
    parquet_first = pd.read_parquet(root / "out" / "summary.parquet")
    second = run_protocol(root / "out", **settings)
    return root / "out", first, second, md_first, parquet_first, without_rules


def test_a_rerun_with_rules_runs_only_the_rules_trials_and_the_failed_ones(tiny):
    _, first, _, _, _, before = tiny
    assert not (before.table["kind"] == "rules").any()
    rules = set(first.table.loc[first.table["kind"] == "rules", "trial_id"])
    assert len(rules) == 8  # 2 rows x 2 seeds x 2 test periods
    assert set(first.outcomes) == rules | set(before.failed)
    assert set(first.skipped) == set(before.table.loc[before.table["status"] == "done", "trial_id"])
    s = first.summary
    assert list(dict.fromkeys(s.loc[s["kind"] == "learned", "row"])) == [
        "vavlab",
        "vavlab/rules",
        "vavlab-extended",
        "vavlab-extended/rules",
    ]
    assert set(s.loc[s["row"] == "vavlab/rules", "n_expected"]) == {2}
    assert "## Rules against their model" in (first.out_dir / "summary.md").read_text()


def test_failed_trials_are_recorded_and_the_rest_finish(tiny):
    out, first, _, _, _, *_ = tiny
    t = first.table.set_index("trial_id")
    broken = t[t["period"] == "broken"]
    # 2 baselines + 2 rows x 2 seeds' tests + their 4 rules trials
    assert len(broken) == 10 and set(broken["status"]) == {"failed"}
    assert all("broken" in str(e) or "IDF" in str(e) or "object" in str(e) for e in broken["error"]), broken["error"]
    rest = t[t["period"] != "broken"]
    # 4 trainings, 2 baselines on validation and july, every checkpoint on validation, 4 july tests,
    # 4 july rules trials
    n_val = int((t["kind"] == "validation").sum())
    assert n_val >= 4 and len(rest) == 4 + 4 + n_val + 4 + 4 and set(rest["status"]) == {"done"}
    assert sorted(first.failed) == sorted(broken.index)
    failed = json.loads((out / "trials" / broken.index[0] / "FAILED.json").read_text())
    assert "Traceback" in failed["traceback"]
    md = (out / "summary.md").read_text()
    assert "## Failed or not run" in md and broken.index[0] in md


def test_resume_skips_finished_trials_and_retries_failed_ones(tiny):
    _, first, second, md_first, parquet_first, *_ = tiny
    done = set(first.table.loc[first.table["status"] == "done", "trial_id"])
    assert set(second.skipped) == done
    assert set(second.outcomes) == set(first.failed)  # only the failed ones ran again (and failed again)
    assert (second.out_dir / "summary.md").read_text() == md_first
    pd.testing.assert_frame_equal(pd.read_parquet(second.out_dir / "summary.parquet"), parquet_first)


def test_selection_tests_and_paired_difference(tiny):
    out, first, _, _, _, *_ = tiny
    t = first.table
    selection = json.loads((out / "selection.json").read_text())
    assert set(selection) == {"vavlab/s0", "vavlab/s1", "vavlab-extended/s0", "vavlab-extended/s1"}
    for s in selection.values():
        mine = t[t["row"] == s["preset"]]
        val = mine[(mine["kind"] == "validation") & (mine["seed"] == s["seed"])]
        # every checkpoint the training wrote (2 episodes: one learning episode, its checkpoint ep 1) was
        # validated, and the selected one is the validation-best of them
        ckpts = sorted(int(c) for c in val["checkpoint"])
        train_dir = out / "trials" / s["train_trial"] / "train" / "checkpoints"
        assert ckpts == sorted(int(d.name[3:]) for d in train_dir.glob("ep_*")) and 1 in ckpts
        assert s["checkpoint"] == select_checkpoint(val.to_dict("records"))["checkpoint"]
        assert val.loc[val["selected"], "checkpoint"].tolist() == [s["checkpoint"]]
        test = mine[(mine["kind"] == "test") & (mine["seed"] == s["seed"]) & (mine["period"] == "july")].iloc[0]
        assert test["checkpoint"] == s["checkpoint"] and test["status"] == "done"
        # the rules of the seed: extracted from the selected checkpoint's validation trial, done on july
        rules = t[(t["row"] == f"{s['preset']}/rules") & (t["seed"] == s["seed"]) & (t["period"] == "july")].iloc[0]
        assert rules["kind"] == "rules" and rules["checkpoint"] == s["checkpoint"] and rules["status"] == "done"
        record = json.loads((out / "trials" / rules["trial_id"] / "trial.json").read_text())
        assert record["source"] == val.loc[val["selected"], "trial_id"].iloc[0]
    # the two seeds learned different policies (the seed matters): their trained checkpoint (ep 1)
    # differs on validation; the selected ones may both be ep 0, the policy before learning (for
    # the residual vavlab preset: its prior, the same for every seed)
    for row in ("vavlab", "vavlab-extended"):
        val1 = t[(t["kind"] == "validation") & (t["checkpoint"] == 1) & (t["row"] == row)]
        assert val1["energy_total_kWh"].nunique() == 2, row
    tests = t[(t["kind"] == "test") & (t["period"] == "july") & (t["row"] == "vavlab")]
    # paired daily difference over 2 complete days: the daily energies add up to the totals, so
    # the mean daily difference is (E_learned - E_G36) / 2 (1e-9 relative: float sums)
    g36 = t[(t["row"] == "g36") & (t["period"] == "july")].iloc[0]
    for rec in tests.itertuples():
        expected = (rec.energy_total_kWh - g36["energy_total_kWh"]) / 2
        assert rec.daily_diff_vs_g36_kWh == pytest.approx(expected, rel=1e-9) and rec.n_days == 2
    # summary: the learned row on july has both seeds, its median their median
    s = first.summary.set_index(["row", "period"])
    assert s.loc[("vavlab", "july"), "n"] == 2
    assert s.loc[("vavlab", "july"), "energy_median"] == pytest.approx(tests["energy_total_kWh"].median())
    assert s.loc[("vavlab", "july"), "daily_diff_mean_kWh"] == pytest.approx(
        (tests["energy_total_kWh"].mean() - g36["energy_total_kWh"]) / 2, rel=1e-9
    )
    assert s.loc[("g36", "july"), "n"] == 1 and s.loc[("vavlab", "broken"), "n"] == 0


def test_humidity_is_in_every_trial_row_and_the_summary(tiny):
    out, first, _, _, _, *_ = tiny
    t = first.table
    done = t[(t["status"] == "done") & (t["kind"] != "train")]
    # per deployment and baseline run: the humidity KPIs of its own simulate kpis.json
    for rec in done.itertuples():
        kpis = json.loads((out / "trials" / rec.trial_id / "sim" / "kpis.json").read_text())
        for k in ("occupied_rh_mean_pct", "occupied_rh_max_pct", "rh_above_60_h_per_zone"):
            assert getattr(rec, k) == pytest.approx(kpis[k], rel=1e-12), (rec.trial_id, k)
        assert 20.0 < rec.occupied_rh_mean_pct <= rec.occupied_rh_max_pct < 100.0  # July RH in a cooled office
    s = first.summary.set_index(["row", "period"])
    for row in ("vavlab", "vavlab-extended"):
        tests = t[(t["kind"] == "test") & (t["period"] == "july") & (t["row"] == row)]
        for k in ("occupied_rh_mean_pct", "rh_above_60_h_per_zone"):
            assert s.loc[(row, "july"), f"{k}_median"] == pytest.approx(tests[k].median(), rel=1e-12)
    g36 = t[(t["row"] == "g36") & (t["period"] == "july")].iloc[0]
    assert s.loc[("g36", "july"), "occupied_rh_max_pct_median"] == pytest.approx(g36["occupied_rh_max_pct"])
    assert np.isnan(s.loc[("vavlab", "broken"), "occupied_rh_mean_pct_median"])  # no results: NaN
    md = (out / "summary.md").read_text()
    assert "## Humidity" in md
    cell = f"{s.loc[('g36', 'july'), 'occupied_rh_mean_pct_median']:.1f} / "
    assert any(line.startswith("| g36 |") and cell in line for line in md.splitlines())


def test_paper_vs_extended_pairs_and_the_offset_profile_from_the_trials(tiny):
    from vavlab.report.heldout import action_pairs, load_heldout, offset_profile, paper_vs_extended_table

    out, first, _, _, _, *_ = tiny
    held = load_heldout(out, required=True)
    pairs = {(p.kind, p.paper): [r for r, _ in p.variants] for p in action_pairs(held)}
    assert pairs == {("learned", "vavlab"): ["vavlab-extended"], ("baseline", "g36"): ["g36+0.5K"]}
    table = paper_vs_extended_table(held)
    jul = table[table["period"] == "july"].set_index("controller")
    t = first.table
    for paper, ext in (("vavlab", "vavlab-extended"), ("g36", "g36+0.5K")):
        sel = t[(t["period"] == "july") & (t["kind"].isin(["test", "baseline"])) & (t["status"] == "done")]
        e_paper = sel.loc[sel["row"] == paper, "energy_total_kWh"].median()
        e_ext = sel.loc[sel["row"] == ext, "energy_total_kWh"].median()
        label = "DRL vavlab preset" if paper == "vavlab" else "G36"
        assert jul.loc[label, "vs paper actions [%]"] == "–"
        assert jul.loc[ext, "vs paper actions [%]"] == f"{100 * (e_ext - e_paper) / e_paper:+.1f}"
        assert jul.loc[ext, "kWh median [CI]"] == f"{e_ext:.1f}"  # 2 seeds: no CI
    # the fixed offset is applied: G36 +0.5 K holds warmer zones (more ZAT violation is allowed, less energy)
    assert float(jul.loc["g36+0.5K", "kWh median [CI]"]) < float(jul.loc["G36", "kWh median [CI]"])
    assert jul.loc["vavlab-extended", "RH mean [%]"] != "–"
    assert set(table["period"]) == {"july"}  # on "broken" no row has results: left out

    profile = offset_profile(held)
    assert set(profile["row"]) == {"vavlab-extended"} and set(profile["period"]) == {"july"}
    assert sorted(profile["seed"].unique()) == [0, 1] and sorted(profile["hour"].unique()) == list(range(8, 19))
    tests = t[(t["kind"] == "test") & (t["row"] == "vavlab-extended") & (t["period"] == "july")]
    for rec in tests.itertuples():
        sim = out / "trials" / rec.trial_id / "sim"
        # hand computation from the decisions file: occupied = 08–19 h on weekdays (5–6 July 2017: Wed, Thu)
        # (clock time to the minute: a decision at 16:00 may be stored as hour 15.999999999999998)
        dec = pd.read_parquet(sim / "decisions.parquet")
        minute = (dec["hour"] * 60.0).round().astype(int)
        occ_mask = (minute >= 8 * 60) & (minute < 19 * 60) & dec["day_of_week"].between(2, 6)
        occ = dec[occ_mask]
        hand = occ.groupby(minute[occ_mask] // 60)["zone_offset"].mean()
        mine = profile[profile["seed"] == rec.seed].set_index("hour")["offset_K"]
        pd.testing.assert_series_equal(mine, hand, check_names=False, check_index_type=False, rtol=1e-12)
        # independent: the offset the controller applied at every 5-min record (timeseries), time-weighted
        ts = pd.read_parquet(sim / "timeseries.parquet")
        ts = ts[ts["occupied"]]
        hour = (ts.index - pd.Timedelta(seconds=1)).hour
        w = ts["dt_s"]
        applied = (ts["ctrl:applied_zone_offset"] * w).groupby(hour).sum() / w.groupby(hour).sum()
        np.testing.assert_allclose(mine.to_numpy(), applied.to_numpy(), atol=1e-9)
        assert ((mine >= 0.0) & (mine <= 1.0)).all()  # the action's 0..+1 K


def test_offset_by_hour_of_a_trained_checkpoint_is_what_the_controller_applied(tiny):
    from vavlab.report.heldout import applied_offset_by_hour

    # both seeds may select ep 0 (the prior: 0.5 K at every hour); their trained checkpoints (ep 1,
    # deployed on validation, 5–6 June 2017: Mon, Tue) vary the offset, so check those as well
    out, first, _, _, _, *_ = tiny
    t = first.table
    val = t[(t["kind"] == "validation") & (t["row"] == "vavlab-extended") & (t["checkpoint"] == 1)]
    assert len(val) == 2
    for rec in val.itertuples():
        sim = out / "trials" / rec.trial_id / "sim"
        mine = applied_offset_by_hour(pd.read_parquet(sim / "decisions.parquet"))
        assert list(mine.index) == list(range(8, 19)) and mine.max() - mine.min() > 1e-3  # not a constant
        ts = pd.read_parquet(sim / "timeseries.parquet")
        ts = ts[ts["occupied"]]
        hour = (ts.index - pd.Timedelta(seconds=1)).hour
        w = ts["dt_s"]
        applied = (ts["ctrl:applied_zone_offset"] * w).groupby(hour).sum() / w.groupby(hour).sum()
        np.testing.assert_allclose(mine.to_numpy(), applied.to_numpy(), atol=1e-9)
