"""``tune_search`` / ``vavlab search`` on real closed loops (one July weekday, popsize 2, 4 evaluations).

- interrupted after 3 of 4 evaluations (Ctrl-C inside generation 1), the rerun evaluates only
  the fourth and ends with the same history and best parameters as one uninterrupted run on
  two worker processes (determinism across resume and across serial/parallel evaluation);
- the best objective is no worse than the start point's (the reference rule's values);
- ``search.json`` feeds ``vavlab simulate --controller search --params``, whose run reproduces
  the recorded validation KPIs (the same day, an independent simulation).
"""

from __future__ import annotations

import json

import pandas as pd
import pytest

import vavlab.tuning
from vavlab.cli import main
from vavlab.errors import ConfigError
from vavlab.io.runfolder import INCOMPLETE
from vavlab.spec import RunSpec
from vavlab.tuning import tune_search

pytestmark = pytest.mark.slow  # 9 one-day closed loops (about 1-2 min on 2 idle cores)

DAY = RunSpec(start="07-03", end="07-03")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("search")
    interrupted = root / "interrupted"
    calls = {"n": 0}
    real = vavlab.tuning.evaluate_candidate

    def stop_at_fourth(params, spec):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(params, spec)

    mp = pytest.MonkeyPatch()
    mp.setattr(vavlab.tuning, "evaluate_candidate", stop_at_fourth)
    with pytest.raises(KeyboardInterrupt):
        tune_search(interrupted, spec=DAY, budget=4, popsize=2, jobs=1, seed=3)
    mp.undo()
    was_marked = (interrupted / INCOMPLETE).is_file()
    kept = pd.read_parquet(interrupted / "history.parquet")
    resumed = tune_search(interrupted, spec=DAY, budget=4, popsize=2, jobs=1, seed=3)
    fresh = tune_search(root / "fresh", spec=DAY, budget=4, popsize=2, jobs=2, seed=3)
    return root, was_marked, kept, resumed, fresh


def test_interrupted_search_resumes_to_the_same_result(runs):
    _, was_marked, kept, resumed, fresh = runs
    assert was_marked and len(kept) == 3  # each evaluation persisted as it finished
    assert (resumed.evaluated, resumed.reused) == (1, 3)
    assert (fresh.evaluated, fresh.reused) == (4, 0)
    cols = ["generation", "member", "objective", "energy_total_kWh", "zat_violation_degC", "target_day", "gain"]
    pd.testing.assert_frame_equal(resumed.history[cols], fresh.history[cols])
    assert resumed.settings == fresh.settings
    assert not (resumed.out_dir / INCOMPLETE).exists()


def test_best_is_no_worse_than_the_start_and_written(runs):
    _, _, _, resumed, _ = runs
    h = resumed.history
    start = h[(h["generation"] == 0) & (h["member"] == 0)].iloc[0]
    assert resumed.objective <= float(start["objective"])
    assert resumed.objective == pytest.approx(float(h["objective"].min()))
    doc = json.loads(resumed.search_json.read_text())
    assert doc["parameters"] == resumed.settings.to_dict()
    assert doc["start"]["objective_kWh"] == pytest.approx(float(start["objective"]))
    assert (doc["seed"], doc["budget"], doc["popsize"], doc["evaluations"]) == (3, 4, 2, 4)
    assert doc["run_spec"]["start"] == "07-03" and doc["optimizer"]["package"] == "cma"
    csv = pd.read_csv(resumed.out_dir / "history.csv")
    assert len(csv) == 4 and csv["objective"].tolist() == pytest.approx(h["objective"].tolist(), rel=1e-12)


def test_other_settings_are_refused_before_any_run(runs):
    root, *_ = runs
    before = sorted(p.name for p in (root / "interrupted").iterdir())
    with pytest.raises(ConfigError, match="other settings.*--no-resume"):
        tune_search(root / "interrupted", spec=DAY, budget=4, popsize=2, seed=4)
    assert sorted(p.name for p in (root / "interrupted").iterdir()) == before  # nothing removed


def test_search_json_reproduces_its_kpis_in_simulate(runs, tmp_path, capsys):
    _, _, _, resumed, _ = runs
    out = tmp_path / "sim"
    args = ["simulate", "--controller", "search", "--params", str(resumed.search_json), "--start", "07-03"]
    assert main([*args, "--end", "07-03", "--quiet", "--out", str(out)]) == 0
    kpis = json.loads((out / "kpis.json").read_text())
    for key, value in resumed.kpis.items():
        assert kpis[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
