"""The report's seed helpers: the representative seed, the medians, the seeds table with its bootstrap CI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.stats import bootstrap

from vavlab.report.build import _seed_spreads, median_kpis, representative_seed, seed_kpis, seeds_table


def _write(folder, energy: float, zat: float) -> None:
    for sub in ("drl", "rules"):
        (folder / sub).mkdir(parents=True)
        k = {
            "controller": sub,
            "energy_total_kWh": energy + (1.0 if sub == "rules" else 0.0),
            "zat_violation_degC": zat,
        }
        (folder / sub / "kpis.json").write_text(json.dumps(k))


def _dirs(tmp_path, energies):
    out = {}
    for seed, e in enumerate(energies):
        _write(tmp_path / str(seed), e, 0.1 * seed)
        out[seed] = tmp_path / str(seed)
    return out


def test_representative_seed_is_the_median_run_not_the_best(tmp_path):
    assert representative_seed(_dirs(tmp_path / "a", [30.0, 10.0, 20.0])) == 2  # 20 kWh: the median
    assert representative_seed(_dirs(tmp_path / "b", [10.0, 20.0])) == 1  # even: the upper middle one


def test_seeds_table_median_range_and_ci(tmp_path):
    energies = [41.0, 44.5, 39.0, 47.25, 43.0, 40.5]
    per = seed_kpis(_dirs(tmp_path, energies))
    table = seeds_table(per).set_index("row")
    assert list(table.index) == [f"seed {s}" for s in range(6)] + ["median", "min", "max", "CI95 low", "CI95 high"]
    col = table["DRL total_kWh"]
    assert col["median"] == pytest.approx(np.median(energies)) and col["min"] == 39.0 and col["max"] == 47.25
    # the CI: scipy's percentile bootstrap of the median, 9 999 resamples, seed 0, done here independently
    ref = bootstrap(
        (np.array(energies),), np.median, n_resamples=9999, method="percentile", rng=np.random.default_rng(0)
    ).confidence_interval
    assert (col["CI95 low"], col["CI95 high"]) == (pytest.approx(ref.low), pytest.approx(ref.high))
    assert table["RE total_kWh"]["median"] == pytest.approx(np.median(energies) + 1.0)
    med = median_kpis(per)
    assert med["drl"]["energy_total_kWh"] == pytest.approx(np.median(energies))
    assert med["drl"]["zat_violation_degC"] == pytest.approx(np.median([0.1 * s for s in range(6)]))
    # the summary's spread column: the same CI, as text
    assert _seed_spreads(per)["drl"] == f"CI {ref.low:.1f}–{ref.high:.1f}"
    assert _seed_spreads(seed_kpis(_dirs(tmp_path / "two", [10.0, 20.0])))["drl"] == "range 10.0–20.0"
