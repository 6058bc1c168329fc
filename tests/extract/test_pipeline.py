"""extract() on a closed-loop teacher deployment, RE controller deployment, refinement, bad input.

EnergyPlus runs of 2–3 days (a few seconds each) with the analytic teacher of conftest.py.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from extract_testutils import analytic_teacher

from vavlab.env.observation import observation_names
from vavlab.env.run import simulate
from vavlab.errors import InputFileError
from vavlab.extract import extract, load_rules, rule_usage_grid, rules_controller
from vavlab.extract.pipeline import design_from_metadata
from vavlab.extract.rules import ACTIONS, RuleBook, rules_from_dict
from vavlab.hvac.mixing import size_mixing_box
from vavlab.spec import RunSpec


def _is_png(path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_teacher_run_has_decisions(teacher_run):
    src, result = teacher_run
    d = pd.read_parquet(src / "decisions.parquet")
    assert len(d) == 3 * 26  # three weekdays, 06:00–19:00 every 30 min
    assert d["hour"].min() == 6.0 and d["hour"].max() == 18.5


def test_extract_writes_everything(extracted, teacher_run):
    res, out = extracted
    for name in (
        "rules.json",
        "rules.md",
        "rules.py",
        "rules.st",
        "tree_metrics.csv",
        "tree_tradeoff.csv",
        "rule_usage.csv",
        "rules_never_fired.json",
        "rules_testvectors.csv",
        "rules.cxf.jsonld",
        "VavlabRules.mo",
        "points_ede.csv",
        "points.ttl",
    ):
        assert (out / name).is_file(), name
        assert name in {p.name for p in res.paths.values()}, name
    for a in ACTIONS:
        assert _is_png(out / f"tree_{a}.png") and _is_png(out / f"rule_usage_{a}.png")
    book = load_rules(out / "rules.json")
    assert book.rulesets == res.rules.rulesets
    m = pd.read_csv(out / "tree_metrics.csv").set_index("action")
    assert set(m.index) == set(ACTIONS)
    np.testing.assert_allclose(m["fit_rmse"] ** 2, m["fit_mse"], rtol=1e-12)
    np.testing.assert_allclose(m["cv_rmse"] ** 2, m["cv_mse"], rtol=1e-12)
    # no refinement: the teacher's data are the fitting data
    np.testing.assert_allclose(m["teacher_data_mae"], m["fit_mae"], rtol=1e-12)
    # damper lower bound = design min-OA position (mixing box passes V_ot at the fan nominal flow)
    src, _ = teacher_run
    design = design_from_metadata(json.loads((src / "metadata.json").read_text()))
    box = size_mixing_box(design.fan_nominal_mass_flow / 1.2)
    y = book.rulesets["damper"].spec.low
    assert box.split(y, 1.0 - y)[0] == pytest.approx(
        design.oa_design_total / (design.fan_nominal_mass_flow / 1.2), rel=1e-6
    )


def test_rules_controller_applies_and_logs_rules(extracted, tmp_path):
    res, out = extracted
    book: RuleBook = load_rules(out / "rules.json")
    ctrl = rules_controller(out / "rules.json")
    result = simulate(ctrl, tmp_path / "rules", spec=RunSpec(start="07-03", end="07-05"), plots=False)
    d = ctrl.decision_table(observation_names(result.design))
    assert len(d) == 3 * 26 and d["hour"].between(6.0, 18.5).all()  # acts within the HVAC schedule only
    written = pd.read_parquet(tmp_path / "rules" / "decisions.parquet")
    assert {"swt_rule", "damper_rule", "valve_rule"} <= set(written.columns)
    # every logged action is what the rule book gives for the logged observation
    for _, row in d.iterrows():
        out_ = book.decide({f: row[f] for f in book.features})
        for a in ACTIONS:
            assert row[a] == out_[a] and row[f"{a}_rule"] == out_[f"{a}_rule"] >= 1
    # the deployment inside extract() is the same deterministic run
    usage = pd.read_csv(out / "rule_usage.csv")
    for a in ACTIONS:
        counts = d[f"{a}_rule"].value_counts()
        u = usage[(usage["action"] == a) & (usage["rule"] >= 1)].set_index("rule")["decisions"]
        assert all(u.get(k, 0) == counts.get(k, 0) for k in u.index)
    never = json.loads((out / "rules_never_fired.json").read_text())
    for a in ACTIONS:
        grid = rule_usage_grid(d, a)
        assert grid.shape == (3, 26) and list(grid.columns[[0, -1]]) == ["06:00", "18:30"]
        fired = set(np.unique(grid.to_numpy())) - {0}
        assert sorted(set(range(1, len(book.rulesets[a].rules) + 1)) - fired) == never[a]


def test_rules_for_another_building_fail_at_reset(extracted, teacher_run):
    res, out = extracted
    src, result = teacher_run
    doc = res.rules.to_dict()
    doc["features"][0]["name"] = "zat:Attic [°C]"
    for rs in doc["actions"].values():
        for r in rs["rules"]:
            for c in r["conditions"]:
                if c["feature"] == res.rules.features[0]:
                    c["feature"] = "zat:Attic [°C]"
    ctrl = rules_controller(rules_from_dict(doc))
    with pytest.raises(
        ValueError,
        match=r"the rules use features \['zat:Attic \[°C\]'\] that this building's "
        r"observation vector lacks",
    ):
        ctrl.reset(result.design, 60.0)


def test_refinement_tiny_period(teacher_run, tmp_path):
    src, _ = teacher_run
    res = extract(
        src, tmp_path / "ref", teacher=analytic_teacher, refine=1, start="07-03", end="07-04", seed=0, figures=False
    )
    table = pd.read_csv(tmp_path / "ref" / "refinement.csv")
    assert list(table["iteration"]) == [0, 1]
    n0 = len(pd.read_parquet(src / "decisions.parquet"))
    assert table.loc[0, "n_samples"] == n0 and table.loc[0, "n_visited"] == 2 * 26
    assert table.loc[1, "n_samples"] == n0 + table.loc[0, "n_visited"]  # DAgger aggregation
    for col in (
        "mae_swt",
        "mae_damper",
        "mae_valve",
        "energy_total_kWh",
        "zat_violation_degC",
        "energy_gap_kWh",
        "violation_gap_degC",
        "n_rules",
        "n_never_fired",
    ):
        assert np.isfinite(table[col]).all(), col
    assert table["selected"].sum() == 1
    # gaps are against the teacher's own deployment over the same two days
    teacher_kpis = json.loads((tmp_path / "ref" / "refine" / "teacher" / "kpis.json").read_text())
    assert table["energy_gap_kWh"].to_numpy() == pytest.approx(
        table["energy_total_kWh"].to_numpy() - teacher_kpis["energy_total_kWh"]
    )
    k = int(table.loc[table["selected"], "iteration"].iloc[0])
    assert load_rules(tmp_path / "ref" / "rules.json").rulesets == res.refinement.books[k].rulesets
    # fidelity: the teacher labels logged during deployment are the teacher's action on the logged state
    d = res.refinement.decisions[0]
    row = d.iloc[10]
    vec = row[observation_names(design_from_metadata(json.loads((src / "metadata.json").read_text())))]
    np.testing.assert_allclose(
        row[["teacher_swt", "teacher_damper", "teacher_valve"]].to_numpy(float),
        analytic_teacher(vec.to_numpy(float)),
        rtol=1e-6,
    )


def test_bad_inputs(tmp_path, teacher_run):
    with pytest.raises(
        FileNotFoundError,
        match=r"has no decisions\.parquet \(the policy's decisions\)\. Fix: give "
        r"the output folder of a DRL deployment",
    ):
        extract(tmp_path, tmp_path / "out")
    with pytest.raises(InputFileError, match="does not exist"):
        extract(tmp_path / "nowhere", tmp_path / "out")
    src, _ = teacher_run
    with pytest.raises(ValueError, match=r"refine > 0 needs the teacher \(DRL\) policy"):
        extract(src, tmp_path / "out", refine=1)


def test_deployment_teacher_is_the_folders_drl_model(tmp_path):
    # An untrained SAC (seeded) stands in for a trained one: the wiring, not the policy, is under test.
    policy = pytest.importorskip("vavlab.rl.policy")
    import gymnasium as gym
    from stable_baselines3 import SAC

    class Shapes(gym.Env):
        observation_space = gym.spaces.Box(-100.0, 100.0, (25,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    drl = tmp_path / "drl"
    drl.mkdir()
    SAC("MlpPolicy", Shapes(), seed=0, policy_kwargs={"net_arch": [16, 16]}).save(drl / "model.zip")
    simulate(policy.drl_controller(drl / "model.zip"), drl, spec=RunSpec(start="07-03", end="07-03"), plots=False)
    from vavlab.controllers import deployment_teacher

    assert deployment_teacher(tmp_path) is None  # no model.zip there
    res = extract(drl, tmp_path / "out", teacher=deployment_teacher(drl), refine=1, figures=False)
    table = res.refinement.table
    assert len(table) == 2 and table["selected"].sum() == 1
    # same period as the deployment: the teacher's KPIs are its kpis.json (no extra teacher run)
    assert not (tmp_path / "out" / "refine" / "teacher").exists()
    kpis = json.loads((drl / "kpis.json").read_text())
    assert table["teacher_energy_total_kWh"].iloc[0] == pytest.approx(kpis["energy_total_kWh"])
    # the shadow DRL controller labels states with the action the DRL deployment itself logged
    deployed = pd.read_parquet(drl / "decisions.parquet")
    first = res.refinement.decisions[0]
    assert first["teacher_swt"].iloc[0] == pytest.approx(deployed["swt"].iloc[0], abs=1e-6)


def test_max_leaves_caps_the_rule_count(teacher_run, tmp_path):
    src, _ = teacher_run
    res = extract(src, tmp_path / "small", max_leaves=4, figures=False)
    assert all(1 <= n <= 4 for n in res.rules.n_rules.values())
    with pytest.raises(ValueError, match="max_leaves must be >= 2"):
        extract(src, tmp_path / "bad", max_leaves=1)
