"""`reproduce --seeds 2`: the per-seed stages on the process pool give the serial results bit for bit.

The study is the shortest the pipeline allows (one day, 2 SAC episodes, no refinement): the
point is the runner and the report, not the numbers. The baselines of the pool run are copied
into the serial run's folder, where their markers make them skip (they run once per study).
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from vavlab.study import reproduce
from vavlab.study.pipeline import BASELINE_STAGES, SEED_STAGES, StudyConfig

pytestmark = pytest.mark.slow

CONFIG = StudyConfig.make(quick=True, start="07-03", end="07-03", refine=0)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("seeds")
    pool = reproduce(root / "j2", config=CONFIG, seeds=2, jobs=2, progress=False)
    for name in BASELINE_STAGES:
        shutil.copytree(root / "j2" / name, root / "j1" / name)
    serial = reproduce(root / "j1", config=CONFIG, seeds=2, jobs=1, progress=False)
    return pool, serial


def _kpis(path) -> dict:
    return {k: v for k, v in json.loads(path.read_text()).items() if k != "controller"}


def test_same_seed_same_result_whatever_jobs(runs):
    pool, serial = runs
    assert all(serial.stages[n].skipped for n in BASELINE_STAGES)  # baselines once per study
    for seed in (0, 1):
        for stage in SEED_STAGES:
            done = json.loads((pool.out_dir / "seeds" / str(seed) / stage / "DONE.json").read_text())
            assert done["stage"] == stage
            assert done["inputs"].get("seed", seed) == seed
        assert not (pool.out_dir / "train").exists()  # one seed's layout is not used
        for key, sub in (("drl", "drl"), ("rules", "rules")):
            got = _kpis(pool.out_dir / "seeds" / str(seed) / sub / "kpis.json")
            ref = _kpis(serial.out_dir / "seeds" / str(seed) / sub / "kpis.json")
            assert got == ref, (seed, key)  # bit-identical floats (JSON keeps every bit)
            assert pool.extra["seed_kpis"][seed][key] == got
    # the seed matters: the two seeds' policies differ (the comparison is not between equal runs)
    e = [pool.extra["seed_kpis"][s]["drl"]["energy_total_kWh"] for s in (0, 1)]
    assert e[0] != e[1]


def test_report_shows_every_seed_and_the_spread(runs):
    pool, _ = runs
    md = pool.report_md.read_text()
    seeds = pd.read_csv(pool.out_dir / "report" / "tables" / "seeds.csv").set_index("row")
    assert list(seeds.index) == ["seed 0", "seed 1", "median", "min", "max"]  # no CI below 5 seeds
    for key, sub, label in (("drl", "drl", "DRL"), ("rules", "rules", "RE")):
        vals = [_kpis(pool.out_dir / "seeds" / str(s) / sub / "kpis.json")["energy_total_kWh"] for s in (0, 1)]
        col = seeds[f"{label} total_kWh"]
        assert col["seed 0"] == pytest.approx(vals[0], rel=1e-12) and col["seed 1"] == pytest.approx(vals[1], rel=1e-12)
        assert col["median"] == pytest.approx((vals[0] + vals[1]) / 2, rel=1e-12)
        assert (col["min"], col["max"]) == (pytest.approx(min(vals)), pytest.approx(max(vals)))
        # Table 5 and the discussion speak of the median with its spread
        t5 = pd.read_csv(pool.out_dir / "report" / "tables" / "table5.csv").set_index("controller")
        assert t5.loc[label, "total_kWh"] == pytest.approx(np.median(vals), rel=1e-12)
        assert pool.kpis[key]["energy_total_kWh"] == pytest.approx(np.median(vals), rel=1e-12)
        assert f"{label} median {np.median(vals):.1f} kWh (range {min(vals):.1f} to {max(vals):.1f}" in md
    assert "## Seeds — every training seed and the spread" in md
    assert "| seed 0 |" in md and "| seed 1 |" in md and "| median |" in md
    assert "medians over 2 seeds" in md
    html = pool.report_html.read_text()
    assert "seed 1" in html and "Seeds — every training seed" in html


def test_rerun_skips_every_seed(runs):
    pool, _ = runs
    again = reproduce(pool.out_dir, config=CONFIG, seeds=2, jobs=2, progress=False)
    assert set(again.stages) == set(pool.stages)
    assert all(r.skipped for r in again.stages.values())
    assert again.extra["seed_kpis"] == pool.extra["seed_kpis"]
