"""CLI: `vavlab extract` on a deployment folder, then `vavlab simulate --controller rules`."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.cli import main
from vavlab.env.run import simulate
from vavlab.extract import teacher_controller
from vavlab.spec import RunSpec


def _teacher(v: np.ndarray) -> np.ndarray:
    """Stand-in for a DRL policy (test only): SWT from the 2 h forecast, damper and valve fixed."""
    return np.array([np.clip(12.0 - 0.3 * (v[22] - 22.0), 4.0, 15.0), 0.4, 0.8])


@pytest.fixture(scope="module")
def deployment(tmp_path_factory):
    d = tmp_path_factory.mktemp("teacher")
    simulate(teacher_controller(_teacher), d, spec=RunSpec(start="07-03", end="07-04"), plots=False)
    return d


def test_extract_then_simulate_rules(deployment, tmp_path, capsys):
    rules_dir = tmp_path / "rules"
    assert main(["extract", "--from", str(deployment), "--out", str(rules_dir)]) == 0
    for name in (
        "rules.json",
        "rules.md",
        "rules.py",
        "rules.st",
        "tree_metrics.csv",
        "rules_testvectors.csv",
        "rules.cxf.jsonld",
        "VavlabRules.mo",
        "points_ede.csv",
        "points.ttl",
    ):
        assert (rules_dir / name).is_file(), name
    # the damper and valve teacher actions are constants: one rule each, exact (MAE 0)
    metrics = pd.read_csv(rules_dir / "tree_metrics.csv")
    assert len(metrics) == 3
    out = tmp_path / "rules"
    code = main(
        [
            "simulate",
            "--controller",
            "rules",
            "--rules",
            str(rules_dir / "rules.json"),
            "--start",
            "07-03",
            "--end",
            "07-04",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    assert code == 0, capsys.readouterr().err
    kpis = json.loads((out / "kpis.json").read_text())
    assert np.isfinite(kpis["energy_total_kWh"]) and kpis["energy_total_kWh"] > 0
    assert (out / "rule_usage.csv").is_file() and (out / "rules_never_fired.json").is_file()
    decisions = pd.read_parquet(out / "decisions.parquet")
    # 2 weekdays x 13 h x 2 decisions per hour
    assert len(decisions) == 2 * 13 * 2
    assert np.allclose(decisions["valve"], 0.8)


def test_rules_controller_needs_a_file(tmp_path, capsys):
    assert main(["simulate", "--controller", "rules", "--out", str(tmp_path)]) == 2
    assert "--controller rules needs --rules" in capsys.readouterr().err


def test_extract_from_a_folder_without_decisions(tmp_path, capsys):
    assert main(["extract", "--from", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "decisions.parquet" in capsys.readouterr().err
