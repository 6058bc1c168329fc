"""The protocol's rules rows: rules extracted from each selected checkpoint's validation deployment.

Planning on marker files written by the trial runner (no EnergyPlus): one rules trial per
selected checkpoint and test period, extracting from that checkpoint's validation trial (never a
test trial), its identity holding the source; the progress count; the other trials keep their
ids (a rerun with rules runs only the rules trials). The tables from hand-made trial tables: the
rules row after its learned row with the learned row's seed count, the rules-vs-model change by
hand. One cheap EnergyPlus pair (one-day periods, an untrained SAC: the wiring is under test):
a validation deployment, then a rules trial extracting from it and deploying on a test day; and
a rules trial whose source has no decisions fails saying why.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.errors import ConfigError
from vavlab.kpi.comfort import ComfortBounds
from vavlab.parallel import trials as runner
from vavlab.protocol.rules import rules_markdown, rules_vs_model
from vavlab.protocol.run import (
    _select_and_plan_tests,
    _trial_count,
    _validation_trials,
    baseline_trials,
    plan,
    rules_row,
    rules_trial,
    rules_trials,
    train_trials,
    with_rules,
)
from vavlab.protocol.summary import markdown, summary_table
from vavlab.protocol.trials import ProtocolTrial, execute_trial
from vavlab.spec import RunSpec

TESTS = {"a": RunSpec(start="08-01", end="08-02"), "b": RunSpec(start="08-03", end="08-04")}


def _plan(rules=True, seeds=(0, 1)):
    p = plan(presets=("vavlab",), seeds=seeds, tests=TESTS, baselines=("g36",), episodes=2)
    return with_rules(p, rules)


def _mark_done(trial: ProtocolTrial, folder, summary):
    """A DONE.json for ``trial`` written by the protocol's trial runner (the run returns ``summary``)."""
    out = runner.execute(
        folder,
        trial_id=trial.trial_id,
        stage=trial.kind,
        inputs=trial.inputs(),
        record={"trial_id": trial.trial_id},
        run=lambda f: summary,
        pools_on_failure=False,
    )
    assert out["status"] == "done"


def _kpis(energy, zat=0.0, tdis=0.0):
    return {"kpis": {"energy_total_kWh": energy, "zat_violation_degC": zat, "tdis_Kh_per_zone": tdis}}


def test_one_rules_trial_per_selected_checkpoint_and_test_period_from_its_validation_trial(tmp_path):
    p = _plan()
    trains = train_trials(p)
    blocked: dict = {}
    for t in trains:  # seed 0 trained, seed 1's training failed (no marker)
        if t.seed == 0:
            _mark_done(t, tmp_path / t.trial_id, {"checkpoints": [0, 1]})
    validations = _validation_trials(p, trains, tmp_path, blocked)
    assert {v.checkpoint for v in validations} == {0, 1} and all(v.seed == 0 for v in validations)
    # validation: ep 1 uses less energy within the bounds -> selected
    energy = {0: 50.0, 1: 40.0}
    for v in validations:
        _mark_done(v, tmp_path / v.trial_id, _kpis(energy[v.checkpoint]))
    selection, tests = _select_and_plan_tests(p, trains, validations, tmp_path, blocked)
    rules = rules_trials(p, trains, validations, selection, tmp_path, blocked)
    (chosen,) = [v for v in validations if v.checkpoint == 1]
    assert selection["vavlab/s0"]["checkpoint"] == 1
    assert [(r.period, r.seed) for r in rules] == [("a", 0), ("b", 0)]
    for r in rules:
        assert r.kind == "rules" and r.row == "vavlab/rules" == rules_row("vavlab") and r.controller == "rules"
        assert r.source == chosen.trial_id and r.checkpoint == 1  # the validation trial, not a test trial
        assert r.source not in {t.trial_id for t in tests}
        assert r.source_dir == str(tmp_path / chosen.trial_id / "sim")
        assert r.spec == p.tests[r.period] and r.model is None
    # seed 1 (no checkpoint selected): its rules trials are recorded as not run, with the reason
    not_run = [(t, why) for t, why in blocked.values() if t.kind == "rules"]
    assert sorted(t.period for t, _ in not_run) == ["a", "b"] and {t.seed for t, _ in not_run} == {1}
    assert all("no checkpoint selected for vavlab/s1" in why for _, why in not_run)
    # without rules: none
    off = _plan(rules=False)
    assert rules_trials(off, trains, validations, selection, tmp_path, {}) == []


def test_the_rules_identity_holds_its_source_and_a_test_trial_is_refused(tmp_path):
    from vavlab.protocol.run import deployment_trial

    p = _plan()
    t0, t1 = train_trials(p)
    v = deployment_trial("validation", t0, tmp_path / t0.trial_id, 1, "validation", p.validation)
    same = deployment_trial("validation", t0, tmp_path / t0.trial_id, 1, "validation", p.validation)
    other_ckpt = deployment_trial("validation", t0, tmp_path / t0.trial_id, 0, "validation", p.validation)
    other_seed = deployment_trial("validation", t1, tmp_path / t1.trial_id, 1, "validation", p.validation)
    ids = {
        name: rules_trial(src, tmp_path, "a", p.tests["a"]).trial_id
        for name, src in (("v", v), ("other_ckpt", other_ckpt), ("other_seed", other_seed))
    }
    assert rules_trial(same, tmp_path, "a", p.tests["a"]).trial_id == ids["v"]
    assert len(set(ids.values())) == 3
    assert rules_trial(v, tmp_path, "b", p.tests["b"]).trial_id != ids["v"]
    # the source's id is in the identity, its folder is not
    moved = rules_trial(v, tmp_path / "elsewhere", "a", p.tests["a"])
    assert moved.trial_id == ids["v"] and moved.inputs()["source"] == v.trial_id
    test = deployment_trial("test", t0, tmp_path / t0.trial_id, 1, "a", p.tests["a"])
    with pytest.raises(ConfigError, match="not from a test trial"):
        rules_trial(test, tmp_path, "a", p.tests["a"])


def test_rules_add_one_trial_per_seed_and_test_period_and_leave_the_other_ids(tmp_path):
    on, off = _plan(), _plan(rules=False)
    trains, bases = train_trials(on), baseline_trials(on)
    # 2 trainings, g36 on validation + 2 tests, 2 checkpoints validated each, 2 x 2 tests, 2 x 2 rules
    assert _trial_count(off, trains, bases) == 2 + 3 + 4 + 4
    assert _trial_count(on, trains, bases) == 2 + 3 + 4 + 4 + 4
    # rules on: the trials without rules keep their identities (a rerun with rules skips them)
    assert [t.trial_id for t in trains + bases] == [t.trial_id for t in train_trials(off) + baseline_trials(off)]
    assert on.as_dict()["rules"] is True and off.as_dict()["rules"] is False
    assert on.learned_rows() == ["vavlab", "vavlab/rules"] and off.learned_rows() == ["vavlab"]


def test_a_rules_row_that_is_already_a_row_is_refused():
    p = plan(presets=("vavlab", ("vavlab/rules", "vavlab", {})), tests=TESTS, baselines=("g36",))
    with pytest.raises(ConfigError, match=r"also the rules rows.*--no-rules"):
        with_rules(p, True)
    assert with_rules(p, False).rules is False


def _table() -> pd.DataFrame:
    """Row L (3 seeds trained) with its rules row L/rules on periods a and b, g36 on both.

    By hand, period a: L 100/200/150 kWh (cost 10/20/15), L/rules 101/210/– (seed 2's rules
    failed): over seeds 0, 1 the rules' median 155.5 vs the model's 150 -> +3.667 %; cost 15.55
    vs 15 -> +3.667 %; seed 0 within 2 % (+1 %), seed 1 not (+5 %) -> 1/2; comfort met 2/2, 2/2.
    Period b: L 100 (zat 0.6: out of bounds), 100, 100; L/rules 99 (zat 0.6), 98, 103: medians
    99 vs 100 -> -1 %; within: seed 1 (-2 %, in bounds) only (seed 0 out of bounds, seed 2 +3 %)
    -> 1/3; comfort met rules 2/3, model 2/3.
    """
    rows = [
        # kind, row, period, seed, status, energy, cost, zat, tdis
        ("train", "L", "train", 0, "done", np.nan, np.nan, np.nan, np.nan),
        ("train", "L", "train", 1, "done", np.nan, np.nan, np.nan, np.nan),
        ("train", "L", "train", 2, "done", np.nan, np.nan, np.nan, np.nan),
        ("validation", "L", "validation", 0, "done", 50.0, 5.0, 0.0, 0.0),
        ("baseline", "g36", "a", None, "done", 160.0, 16.0, 0.0, 0.0),
        ("baseline", "g36", "b", None, "done", 100.0, 10.0, 0.0, 0.0),
        ("baseline", "g36", "validation", None, "done", 60.0, 6.0, 0.0, 0.0),
        ("test", "L", "a", 0, "done", 100.0, 10.0, 0.1, 0.0),
        ("test", "L", "a", 1, "done", 200.0, 20.0, 0.1, 0.0),
        ("test", "L", "a", 2, "done", 150.0, 15.0, 0.1, 0.0),
        ("rules", "L/rules", "a", 0, "done", 101.0, 10.1, 0.2, 0.0),
        ("rules", "L/rules", "a", 1, "done", 210.0, 21.0, 0.2, 0.0),
        ("rules", "L/rules", "a", 2, "failed", np.nan, np.nan, np.nan, np.nan),
        ("test", "L", "b", 0, "done", 100.0, 10.0, 0.6, 0.0),
        ("test", "L", "b", 1, "done", 100.0, 10.0, 0.0, 0.0),
        ("test", "L", "b", 2, "done", 100.0, 10.0, 0.0, 0.0),
        ("rules", "L/rules", "b", 0, "done", 99.0, 9.9, 0.6, 0.0),
        ("rules", "L/rules", "b", 1, "done", 98.0, 9.8, 0.0, 0.0),
        ("rules", "L/rules", "b", 2, "done", 103.0, 10.3, 0.0, 0.0),
    ]
    cols = ["kind", "row", "period", "seed", "status", "energy_total_kWh", "cost_total"]
    frame = pd.DataFrame(rows, columns=[*cols, "zat_violation_degC", "tdis_Kh_per_zone"])
    frame["seed"] = frame["seed"].astype("Int64")
    frame["trial_id"] = [f"t{i}" for i in range(len(frame))]
    frame["selected"] = frame["kind"] == "validation"
    frame["ventilation_deficit_share"] = 0.0
    frame["error"] = np.where(frame["status"] == "failed", "too few decisions", None)
    return frame


def test_rules_against_their_model_by_hand():
    frame = rules_vs_model(_table(), sources={"L/rules": "L"}, periods=["a", "b"], comfort=ComfortBounds())
    a, b = (frame.set_index("period").loc[q] for q in ("a", "b"))
    assert a["n"] == 2 and a["energy_rules_median_kWh"] == 155.5 and a["energy_model_median_kWh"] == 150.0
    assert a["energy_change_pct"] == pytest.approx(100 * 5.5 / 150)
    assert a["cost_rules_median"] == pytest.approx(15.55) and a["cost_change_pct"] == pytest.approx(100 * 0.55 / 15)
    assert (a["n_rules_meet_comfort"], a["n_model_meet_comfort"], a["n_within"]) == (2, 2, 1)
    assert b["n"] == 3 and b["energy_change_pct"] == pytest.approx(-1.0)
    assert (b["n_rules_meet_comfort"], b["n_model_meet_comfort"], b["n_within"]) == (2, 2, 1)
    lines = rules_markdown(frame, comfort=ComfortBounds())
    assert "| L/rules | a | 2 | 155.5 / 150.0 | +3.7 % | 15.55 / 15.00 | +3.7 % | 2/2 / 2/2 | 1/2 |" in lines
    assert "| L/rules | b | 3 | 99.0 / 100.0 | -1.0 % | 9.90 / 10.00 | -1.0 % | 2/3 / 2/3 | 1/3 |" in lines
    assert "within 2 % of the model's energy" in "\n".join(lines)
    # the cost objective judges the rules by cost_total: on a, seed 0's cost +1 % within, seed 1 +5 %
    table = _table()
    table.loc[(table["kind"] == "rules") & (table["period"] == "a") & (table["seed"] == 0), "cost_total"] = 10.5
    cost = rules_vs_model(table, sources={"L/rules": "L"}, periods=["a"], comfort=ComfortBounds(), objective="cost")
    assert cost["n_within"].tolist() == [0]  # +5 % cost, +1 % energy: not within on cost
    assert "of the model's cost (cost_total)" in "\n".join(
        rules_markdown(cost, comfort=ComfortBounds(), objective="cost")
    )
    assert rules_markdown(cost.iloc[:0], comfort=ComfortBounds()) == []


def test_the_summary_places_the_rules_row_after_its_model_with_its_seeds():
    table = _table()
    summary = summary_table(
        table,
        {},
        presets=["L", "L/rules"],
        baselines=["g36"],
        periods=["validation", "a", "b"],
        comfort=ComfortBounds(),
        sources={"L/rules": "L"},
    )
    assert list(dict.fromkeys(summary["row"])) == ["L", "L/rules", "g36"]
    s = summary.set_index(["row", "period"])
    assert (s.loc[("L/rules", "a"), "n_expected"], s.loc[("L/rules", "a"), "n"]) == (3, 2)
    assert s.loc[("L/rules", "a"), "energy_median"] == pytest.approx(155.5)
    assert s.loc[("L/rules", "b"), "energy_median"] == pytest.approx(99.0)
    assert s.loc[("L/rules", "validation"), "n"] == 0  # rules are tested only on the test periods
    # beat G36 (160 on a) within the bounds: both rules seeds on a are within, 101 < 160 only
    assert s.loc[("L/rules", "a"), "n_beat_g36"] == 1
    assert s.loc[("L", "a"), "n_expected"] == 3 and s.loc[("L", "a"), "energy_median"] == 150.0
    # the tables and every seed's table of summary.md: the rules row right after its model
    p = with_rules(plan(presets=(("L", "vavlab", {}),), seeds=(0, 1, 2), tests=TESTS, baselines=("g36",)), True)
    selection = {f"L/s{k}": {"preset": "L", "seed": k, "checkpoint": 1, "feasible": True} for k in (2, 0, 1)}
    md = markdown(p, table, summary, selection)
    assert md.index("| L (3 seeds) |") < md.index("| L/rules (3 seeds) |") < md.index("| g36 |")
    assert "| L/rules | 2 | ep 1 | – | – | 103.0 / 0.00 / 0.000 |" in md
    seeds = md[md.index("## Every seed") :]
    order = [line.split(" | ")[0:2] for line in seeds.splitlines() if line.startswith("| L")]
    assert order == [
        ["| L", "0"],
        ["| L", "1"],
        ["| L", "2"],
        ["| L/rules", "0"],
        ["| L/rules", "1"],
        ["| L/rules", "2"],
    ]


def test_the_cells_table_has_the_rules_row():
    from vavlab.protocol.cells import cell_table

    cells = cell_table(_table(), cells=["a"], presets=["L", "L/rules"], baselines=["g36"])
    rules = cells[cells["row"] == "L/rules"]
    assert rules["seed"].tolist() == [0, 1] and rules["kind"].tolist() == ["learned", "learned"]
    assert rules["change_vs_g36_pct"].tolist() == pytest.approx([100 * (101 - 160) / 160, 100 * (210 - 160) / 160])


def _office_model(path):
    """An untrained SAC of the paper observation on the generated small office (the wiring is under test)."""
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import SAC

    from vavlab.building.prepare import DOE_ZONE_ORDER
    from vavlab.env.building_record import building_record, write_model_record
    from vavlab.env.observation import n_observations
    from vavlab.hvac.sizing import size_plant

    office = size_plant(list(DOE_ZONE_ORDER), [100.0] * 5, [300.0] * 5)

    class Shapes(gym.Env):
        observation_space = gym.spaces.Box(-200.0, 200.0, (n_observations(office, "paper"),), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    SAC("MlpPolicy", Shapes(), seed=0, policy_kwargs={"net_arch": [16, 16]}).save(path)
    write_model_record(path, building_record(office, observation="paper"))
    return str(path)


def test_a_rules_trial_extracts_from_the_validation_deployment_and_deploys_on_the_test_day(tmp_path):
    from vavlab.protocol.run import _digests

    val_spec, test_spec = RunSpec(start="06-05", end="06-05"), RunSpec(start="07-05", end="07-05")
    validation = ProtocolTrial(
        kind="validation",
        row="L",
        period="validation",
        spec=val_spec,
        seed=0,
        source="train-x",
        checkpoint=1,
        model=_office_model(tmp_path / "model.zip"),
        digests=_digests(val_spec),
    )
    trials = tmp_path / "trials"
    assert execute_trial(validation, trials / validation.trial_id)["status"] == "done"
    trial = rules_trial(validation, trials, "july", test_spec)
    outcome = execute_trial(trial, trials / trial.trial_id)
    assert outcome["status"] == "done", outcome.get("error")
    folder = trials / trial.trial_id
    book = json.loads((folder / "extract" / "rules.json").read_text())
    # extracted from the validation day's decisions (June), deployed on the test day (July)
    source = pd.read_parquet(trials / validation.trial_id / "sim" / "decisions.parquet")
    assert set(source["month"]) == {6}
    deployed = pd.read_parquet(folder / "sim" / "decisions.parquet")
    assert set(deployed["month"]) == {7} and {"swt_rule", "damper_rule", "valve_rule"} <= set(deployed.columns)
    meta = json.loads((folder / "sim" / "metadata.json").read_text())
    assert meta["inputs"]["controller_inputs"]["rules"] == str(folder / "extract" / "rules.json")
    done = json.loads((folder / "DONE.json").read_text())["summary"]
    kpis = json.loads((folder / "sim" / "kpis.json").read_text())
    assert done["kpis"]["energy_total_kWh"] == kpis["energy_total_kWh"] > 0
    assert done["n_rules"] == {a: len(rs["rules"]) for a, rs in book["actions"].items()}
    assert (folder / "sim" / "rules_never_fired.json").is_file()


def test_a_rules_trial_whose_source_has_no_decisions_fails_saying_why(tmp_path):
    spec = RunSpec(start="07-05", end="07-05")
    validation = ProtocolTrial(kind="validation", row="L", period="validation", spec=spec, seed=0, checkpoint=1)
    (tmp_path / "trials" / validation.trial_id / "sim").mkdir(parents=True)  # a deployment without decisions
    trial = rules_trial(validation, tmp_path / "trials", "july", spec)
    folder = tmp_path / "trials" / trial.trial_id
    outcome = execute_trial(trial, folder)
    assert outcome["status"] == "failed"
    failed = json.loads((folder / "FAILED.json").read_text())
    assert "has no decisions.parquet" in failed["error"] and validation.trial_id in failed["error"]
    assert "Fix: rerun the protocol" in failed["error"]


def test_the_cli_runs_rules_unless_no_rules():
    from vavlab.cli.parser import build_parser

    parser = build_parser()
    assert parser.parse_args(["protocol", "--out", "x"]).rules is True
    assert parser.parse_args(["protocol", "--out", "x", "--no-rules"]).rules is False
