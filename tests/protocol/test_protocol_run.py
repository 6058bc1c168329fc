"""A tiny real protocol (2 seeds, 2-day periods, 2 episodes): failures recorded, resume, the tables.

One test period runs on a building EnergyPlus cannot read: its baseline and test trials
fail, the others finish, and a rerun skips every finished trial and retries only the failed
ones, writing the same summary.
"""

from __future__ import annotations

import json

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
        "baselines": (Baseline("g36", label="g36"),),
        "episodes": 2,
        "engine": "serial",
        "progress": False,
    }
    first = run_protocol(root / "out", **settings)
    md_first = (root / "out" / "summary.md").read_text()
    parquet_first = pd.read_parquet(root / "out" / "summary.parquet")
    second = run_protocol(root / "out", **settings)
    return root / "out", first, second, md_first, parquet_first


def test_failed_trials_are_recorded_and_the_rest_finish(tiny):
    out, first, _, _, _ = tiny
    t = first.table.set_index("trial_id")
    broken = t[t["period"] == "broken"]
    assert len(broken) == 3 and set(broken["status"]) == {"failed"}  # the baseline + 2 seeds' tests
    assert all("broken" in str(e) or "IDF" in str(e) or "object" in str(e) for e in broken["error"]), broken["error"]
    rest = t[t["period"] != "broken"]
    # 2 trainings, the baseline on validation and july, every checkpoint on validation, 2 july tests
    n_val = int((t["kind"] == "validation").sum())
    assert n_val >= 2 and len(rest) == 2 + 2 + n_val + 2 and set(rest["status"]) == {"done"}
    assert sorted(first.failed) == sorted(broken.index)
    failed = json.loads((out / "trials" / broken.index[0] / "FAILED.json").read_text())
    assert "Traceback" in failed["traceback"]
    md = (out / "summary.md").read_text()
    assert "## Failed or not run" in md and broken.index[0] in md


def test_resume_skips_finished_trials_and_retries_failed_ones(tiny):
    _, first, second, md_first, parquet_first = tiny
    done = set(first.table.loc[first.table["status"] == "done", "trial_id"])
    assert set(second.skipped) == done
    assert set(second.outcomes) == set(first.failed)  # only the failed ones ran again (and failed again)
    assert (second.out_dir / "summary.md").read_text() == md_first
    pd.testing.assert_frame_equal(pd.read_parquet(second.out_dir / "summary.parquet"), parquet_first)


def test_selection_tests_and_paired_difference(tiny):
    out, first, _, _, _ = tiny
    t = first.table
    selection = json.loads((out / "selection.json").read_text())
    assert set(selection) == {"vavlab/s0", "vavlab/s1"}
    for s in selection.values():
        val = t[(t["kind"] == "validation") & (t["seed"] == s["seed"])]
        # every checkpoint the training wrote (2 episodes: one learning episode, its checkpoint ep 1) was
        # validated, and the selected one is the validation-best of them
        ckpts = sorted(int(c) for c in val["checkpoint"])
        train_dir = out / "trials" / s["train_trial"] / "train" / "checkpoints"
        assert ckpts == sorted(int(d.name[3:]) for d in train_dir.glob("ep_*")) and 1 in ckpts
        assert s["checkpoint"] == select_checkpoint(val.to_dict("records"))["checkpoint"]
        assert val.loc[val["selected"], "checkpoint"].tolist() == [s["checkpoint"]]
        test = t[(t["kind"] == "test") & (t["seed"] == s["seed"]) & (t["period"] == "july")].iloc[0]
        assert test["checkpoint"] == s["checkpoint"] and test["status"] == "done"
    # the two seeds learned different policies (the seed matters): their trained checkpoint (ep 1)
    # differs on validation; the selected ones may both be ep 0, the policy before learning (for
    # the residual vavlab preset: its prior, the same for every seed)
    val1 = t[(t["kind"] == "validation") & (t["checkpoint"] == 1)]
    assert val1["energy_total_kWh"].nunique() == 2
    tests = t[(t["kind"] == "test") & (t["period"] == "july")]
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
