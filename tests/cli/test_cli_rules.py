"""CLI: `vavlab extract` on a deployment folder, then `vavlab simulate --controller rules`."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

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
    # simulating into the extract folder would empty it first, its rules.json too: refused
    args = ["simulate", "--controller", "rules", "--rules", str(rules_dir / "rules.json"), "--quiet"]
    assert main([*args, "--out", str(rules_dir)]) == 2
    assert "is an earlier run's output inside the output folder" in capsys.readouterr().err
    assert (rules_dir / "rules.json").is_file()
    out = tmp_path / "rules_run"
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


BOX = Path(__file__).parents[1] / "energyplus" / "data" / "two_zone_box.idf"


def _office_zones(deployment) -> list[str]:
    return json.loads((deployment / "metadata.json").read_text())["design"]["zones"]


@pytest.fixture(scope="module")
def rules_file(deployment, tmp_path_factory):
    d = tmp_path_factory.mktemp("rules")
    assert main(["extract", "--from", str(deployment), "--out", str(d)]) == 0
    return d / "rules.json"


def test_rules_record_their_building(rules_file, deployment):
    building = json.loads(rules_file.read_text())["metadata"]["building"]
    assert building["zones"] == _office_zones(deployment) and len(building["zones"]) == 5
    assert building["observation"][3] == f"zat:{building['zones'][0]} [°C]" and len(building["observation"]) == 25


def test_rules_on_another_building(rules_file, deployment, tmp_path, capsys):
    office = _office_zones(deployment)
    args = ["simulate", "--controller", "rules", "--rules", str(rules_file), "--start", "07-03", "--end", "07-03"]
    # two zones: refused, with or without --allow-other-building (no mapping by order between 5 and 2)
    for extra in ([], ["--allow-other-building"]):
        assert main([*args, *extra, "--building", str(BOX), "--quiet", "--out", str(tmp_path / "box")]) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err
        assert f"with 5 zones {office}; this building has 2 zones ['West Zone', 'East Zone']" in err
        assert "Fix: use one made on this building" in err
    # five zones of other names (the office with its zones renamed): refused, then mapped by order
    text = (deployment / "model" / "small_office.idf").read_text()
    renamed = [f"Office_{i}" for i in range(5)]
    for old, new in zip(office, renamed):
        text = text.replace(old, new)
    other = tmp_path / "renamed_office.idf"
    other.write_text(text)
    assert main([*args, "--building", str(other), "--quiet", "--out", str(tmp_path / "other")]) == 2
    err = capsys.readouterr().err
    assert "this building has 5 zones" in err and "--allow-other-building" in err
    out = tmp_path / "other_allowed"
    with pytest.warns(UserWarning, match=r"--allow-other-building: .* mapped by order: " + re.escape(office[0])):
        code = main([*args, "--allow-other-building", "--building", str(other), "--quiet", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    assert json.loads((out / "metadata.json").read_text())["design"]["zones"] != office
    assert (out / "kpis.json").is_file()


def test_extract_from_the_train_folder(deployment, tmp_path, capsys):
    train_dir = tmp_path / "train"
    shutil.copytree(deployment, train_dir / "deployment")
    out = tmp_path / "rules"
    assert main(["extract", "--from", str(train_dir), "--out", str(out)]) == 0
    meta = json.loads((out / "rules.json").read_text())["metadata"]
    assert meta["source"] == str(train_dir / "deployment")


def test_extract_exclude_own_measurement_flag(deployment, tmp_path):
    """--exclude-own-measurement leaves the measured SWT out of the SWT tree and the chilled-water
    flow out of the valve tree; a paper-observation deployment keeps them by default."""
    assert main(["extract", "--from", str(deployment), "--out", str(tmp_path / "keep")]) == 0
    keep = json.loads((tmp_path / "keep" / "rules.json").read_text())["metadata"]
    assert keep["observation_variant"] == "paper" and keep["exclude_own_measurement"] is False
    assert "swt [°C]" in keep["tree_features"]["swt"]
    out = tmp_path / "drop"
    assert main(["extract", "--from", str(deployment), "--exclude-own-measurement", "--out", str(out)]) == 0
    drop = json.loads((out / "rules.json").read_text())
    assert drop["metadata"]["exclude_own_measurement"] is True
    assert "swt [°C]" not in drop["metadata"]["tree_features"]["swt"]
    assert "chw_flow [m3/s]" not in drop["metadata"]["tree_features"]["valve"]
    for r in drop["actions"]["swt"]["rules"]:
        assert all(c["feature"] != "swt [°C]" for c in r["conditions"])
