"""Rules from a supervisor of Guideline 36 (the ``"g36"`` action set): one tree per offset
(``sat_offset``, ``chw_offset``, ``zone_offset``), exports named for the offsets, and the rules
controller that runs G36 with the rule books' offsets.

Independent references: a step function of the outdoor temperature the offsets are made from
(the fitted rules are checked against it by hand); plain G36's own closed loop
(``vavlab simulate --controller g36``), which an all-zero rule book must reproduce; the teacher's
own deployment, which the rules of a constant-offset teacher must reproduce.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import G36_ACTION_NAMES
from vavlab.env.building_record import building_record
from vavlab.env.observation import PORTABLE_NAMES
from vavlab.extract import action_specs, build_rulebook, fit_trees, load_rules, rules_from_dict, save_rules
from vavlab.extract.bas import write_bas_exports
from vavlab.extract.export import to_markdown, to_python, to_structured_text
from vavlab.extract.features import PORTABLE_FEATURES, action_features, identifier
from vavlab.hvac.sizing import size_plant
from vavlab.spec import RunSpec

OUT = "outdoor_drybulb [°C]"
DAY = RunSpec(start="07-03", end="07-03")  # Monday 3 July: 26 decisions


def _sat_offset(tout: np.ndarray) -> np.ndarray:
    """The hand-made SAT offset: +1.5 K above 27 °C outdoors, -0.5 K below."""
    return np.where(np.asarray(tout) > 27.0, 1.5, -0.5)


@pytest.fixture(scope="module")
def g36_decisions(synthetic) -> pd.DataFrame:
    """The synthetic Table 3 decisions with the g36 set's offsets instead of the paper's actions."""
    d = synthetic.drop(columns=["swt", "damper", "valve"]).copy()
    d["sat_offset"] = _sat_offset(d[OUT].to_numpy())
    d["chw_offset"] = -1.0
    d["zone_offset"] = np.where(d[OUT].to_numpy() > 29.0, 0.5, 0.0)
    return d


@pytest.fixture(scope="module")
def g36_book(g36_decisions):
    from vavlab.extract.features import tree_features

    specs = action_specs(actions="g36")
    # without the forecasts (near copies of the outdoor temperature the step is made of)
    feats = [f for f in tree_features(g36_decisions.columns) if not f.startswith("outdoor_forecast")]
    fits = fit_trees(g36_decisions, specs, features=feats, seed=0, depths=(2, 3), leaf_counts=(2, 4))
    return fits, build_rulebook({a: f.tree for a, f in fits.items()}, feats, specs)


def test_trees_over_the_offsets(g36_book, g36_decisions):
    fits, book = g36_book
    assert tuple(fits) == G36_ACTION_NAMES and tuple(book.rulesets) == G36_ACTION_NAMES
    spec = {a: (rs.spec.low, rs.spec.high, rs.spec.step) for a, rs in book.rulesets.items()}
    assert spec == {"sat_offset": (-2.0, 2.0, None), "chw_offset": (-3.0, 3.0, None), "zone_offset": (-1.0, 1.0, None)}
    # the SAT offset's rules are the step: split on the outdoor temperature near 27 °C, +1.5 / -0.5 K
    sat = book.rulesets["sat_offset"]
    assert sat.features_used == [OUT]
    by_side = {r.conditions[0].op: r.value for r in sat.rules if len(r.conditions) == 1}
    assert len(sat.rules) == 2 and by_side == {"<=": -0.5, ">": 1.5}
    tout = g36_decisions[OUT].to_numpy()
    assert tout[tout <= 27.0].max() <= sat.rules[0].conditions[0].threshold < tout[tout > 27.0].min()
    # the constant chilled-water offset: one rule that always fires
    chw = book.rulesets["chw_offset"]
    assert [(r.conditions, r.value) for r in chw.rules] == [((), -1.0)] and chw.default == -1.0
    pred = book.predict({f: g36_decisions[f].to_numpy(np.float32).astype(float) for f in book.features})
    np.testing.assert_array_equal(pred["sat_offset"], g36_decisions["sat_offset"])
    np.testing.assert_array_equal(pred["zone_offset"], g36_decisions["zone_offset"])


def test_own_measurements_of_the_offsets():
    feats = list(PORTABLE_FEATURES)
    per = action_features(feats, G36_ACTION_NAMES, exclude_own_measurement=True)
    assert set(feats) - set(per["sat_offset"]) == {"sat [°C]"}
    assert set(feats) - set(per["chw_offset"]) == {"swt [°C]"}
    assert set(feats) - set(per["zone_offset"]) == {
        "zat_minus_setpoint_max [K]",
        "zat_minus_setpoint_mean [K]",
        "zat_minus_setpoint_min [K]",
        "cooling_zone_share [-]",
        "sat_requests [-]",
    }
    table3 = ["sat [°C]", "swt [°C]", "zat:Core_ZN [°C]", "vav_damper:Core_ZN [-]", OUT]
    per3 = action_features(table3, G36_ACTION_NAMES, exclude_own_measurement=True)
    assert per3["zone_offset"] == ["sat [°C]", "swt [°C]", "vav_damper:Core_ZN [-]", OUT]
    # the extended set's zone offset keeps its own (per-zone temperatures only): its extractions unchanged
    ext = action_features(feats, ("swt", "damper", "valve", "zone_offset"), exclude_own_measurement=True)
    assert ext["zone_offset"] == feats


def test_exports_name_the_offsets(g36_book, tmp_path):
    _, book = g36_book
    back = load_rules(save_rules(book, tmp_path / "rules.json"))
    assert tuple(back.rulesets) == G36_ACTION_NAMES and back.n_rules == book.n_rules
    md = to_markdown(book)
    assert "## SAT setpoint offset (2 rules; range -2–2 K)" in md
    assert "set chilled-water setpoint offset to -1.000 K" in md and "supervise Guideline 36" in md
    st = to_structured_text(book)
    for name in ("SAT_SETPOINT_OFFSET", "CHW_SETPOINT_OFFSET", "ZONE_COOLING_SETPOINT_OFFSET", "SAT_OFFSET_RULE"):
        assert f"    {name} : " in st, name
    ns: dict = {}
    exec(to_python(book), ns)  # the standalone module decides as the book
    x = {"outdoor_drybulb [°C]": 30.0, **{f: 0.5 for f in book.features if f != OUT}}
    assert ns["decide"](x) == book.decide(x)
    paths = write_bas_exports(book, tmp_path)
    cxf = json.loads(paths["rules_cxf"].read_text(encoding="utf-8"))
    blocks = {n["@id"] for n in cxf["@graph"] if n.get("@type") == "S231:Block"}
    for name in ("SupplyAirTemperatureSetpointOffset", "ChilledWaterSetpointOffset", "ZoneCoolingSetpointOffset"):
        assert any(b.endswith(name) for b in blocks), (name, blocks)
    ede = paths["points_ede"].read_text(encoding="utf-8")
    assert "VAVLAB_SAT_SETPOINT_OFFSET" in ede and "VAVLAB_CHW_OFFSET_RULE" in ede
    mo = paths["rules_mo"].read_text(encoding="utf-8")
    for name in ("SupplyAirTemperatureSetpointOffset", "ChilledWaterSetpointOffset", "ZoneCoolingSetpointOffset"):
        assert f"  block {name}\n" in mo, name


def _constant(value: float, lo: float, hi: float) -> dict:
    rule = {"number": 1, "value": value, "conditions": []}
    return {"range": [lo, hi], "step": None, "default": value, "rules": [rule]}


def zero_book(record: dict):
    """A g36 rule book whose every rule is offset 0 (plain G36), on two portable features."""
    names = ("zat_minus_setpoint_max [K]", "outdoor_drybulb [°C]")
    actions = {
        "sat_offset": _constant(0.0, -2.0, 2.0),
        "chw_offset": _constant(0.0, -3.0, 3.0),
        "zone_offset": {
            "range": [-1.0, 1.0],
            "step": None,
            "default": 0.0,
            "rules": [  # two rules, both 0: the fired rule number follows the warmest zone
                {"number": 1, "value": 0.0, "conditions": [{"feature": names[0], "op": "<=", "threshold": -0.5}]},
                {"number": 2, "value": 0.0, "conditions": [{"feature": names[0], "op": ">", "threshold": -0.5}]},
            ],
        },
    }
    return rules_from_dict(
        {
            "schema": "vavlab.rules/1",
            "features": [{"name": n, "identifier": identifier(n), "unit": n.split("[")[1][:-1]} for n in names],
            "actions": actions,
            "metadata": {"building": record, "observation_variant": "portable", "actions": "g36"},
        }
    )


def test_zero_rules_are_plain_g36_on_another_building(tmp_path):
    """An all-zero g36 rule book recorded as made on a 3-zone building, run on the 5-zone office with
    `vavlab simulate --controller rules` (portable features: no zone mapping), equals
    `vavlab simulate --controller g36` (KPIs to 1e-12 relative: the same G36 commands)."""
    from vavlab.cli import main

    three = size_plant(["West", "Middle", "East"], [100.0] * 3, [300.0] * 3)
    save_rules(zero_book(building_record(three, building="three-zone", observation="portable")), tmp_path / "r.json")
    period = ["--start", "07-03", "--end", "07-03", "--quiet"]
    rules = ["simulate", "--controller", "rules", "--rules", str(tmp_path / "r.json"), "--out", str(tmp_path / "rules")]
    assert main([*rules, *period]) == 0
    assert main(["simulate", "--controller", "g36", "--out", str(tmp_path / "g36"), *period]) == 0
    got = json.loads((tmp_path / "rules" / "kpis.json").read_text())
    want = json.loads((tmp_path / "g36" / "kpis.json").read_text())
    for k in ("energy_fan_kWh", "energy_chiller_kWh", "energy_total_kWh", "zat_violation_degC", "tdis_Kh_per_zone"):
        assert got[k] == pytest.approx(want[k], rel=1e-12, abs=1e-12), k
    dec = pd.read_parquet(tmp_path / "rules" / "decisions.parquet")
    assert len(dec) == 26 and set(PORTABLE_NAMES) <= set(dec.columns)
    assert (dec[list(G36_ACTION_NAMES)] == 0.0).all().all()
    assert (dec["sat_offset_rule"] == 1).all() and (dec["chw_offset_rule"] == 1).all()
    np.testing.assert_array_equal(dec["zone_offset_rule"], np.where(dec["zat_minus_setpoint_max [K]"] <= -0.5, 1, 2))


def _plus_one(v: np.ndarray) -> np.ndarray:
    """A constant teacher: SAT setpoint +1 K, chilled water and zones unchanged."""
    return np.array([1.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def plus_one_run(tmp_path_factory):
    """The constant teacher deployed as a G36 supervisor on the portable observation, one weekday."""
    from vavlab.env.run import simulate
    from vavlab.extract import teacher_controller

    src = tmp_path_factory.mktemp("g36_teacher")
    ctrl = teacher_controller(_plus_one, actions="g36", variant="portable")
    assert isinstance(ctrl.base, Guideline36Controller)
    res = simulate(ctrl, src, spec=DAY, plots=False)
    return src, res


def test_constant_teacher_gives_rules_that_reproduce_it(plus_one_run, tmp_path):
    from vavlab.extract import extract

    src, teacher = plus_one_run
    res = extract(src, tmp_path / "out", deploy=True, n_splits=2, figures=False)
    book = res.rules
    assert tuple(book.rulesets) == G36_ACTION_NAMES and book.metadata["actions"] == "g36"
    assert book.metadata["observation_variant"] == "portable" and set(book.features) == set(PORTABLE_FEATURES)
    # by hand: a constant teacher is one unconditional rule per offset with its value
    got = {a: [(r.conditions, r.value) for r in rs.rules] for a, rs in book.rulesets.items()}
    assert got == {"sat_offset": [((), 1.0)], "chw_offset": [((), 0.0)], "zone_offset": [((), 0.0)]}
    # the g36 default: each offset's own measurement left out of its tree
    per = book.metadata["tree_features"]
    assert book.metadata["exclude_own_measurement"] is True
    assert "sat [°C]" not in per["sat_offset"] and "sat [°C]" in per["chw_offset"]
    assert "swt [°C]" not in per["chw_offset"] and "zat_minus_setpoint_max [K]" not in per["zone_offset"]
    assert "set SAT setpoint offset to 1.000 K" in (tmp_path / "out" / "rules.md").read_text(encoding="utf-8")
    metrics = pd.read_csv(tmp_path / "out" / "tree_metrics.csv")
    assert list(metrics["action"]) == list(G36_ACTION_NAMES) and (metrics["fit_mae"] == 0.0).all()
    # the rules' deployment is the teacher's: the same offsets, the same closed loop
    dep = pd.read_parquet(tmp_path / "out" / "deploy" / "decisions.parquet")
    assert len(dep) == 26 and (dep["sat_offset"] == 1.0).all() and (dep["sat_offset_rule"] == 1).all()
    kp = json.loads((tmp_path / "out" / "deploy" / "kpis.json").read_text())
    for k in ("energy_total_kWh", "zat_violation_degC"):
        assert kp[k] == pytest.approx(teacher.kpis[k], rel=1e-12, abs=1e-12), k
    usage = pd.read_csv(tmp_path / "out" / "rule_usage.csv")
    assert set(usage["action"]) == set(G36_ACTION_NAMES)


def test_refinement_of_a_g36_book(plus_one_run, tmp_path):
    """DAgger works on a g36 book: the shadow labels the visited states with the teacher's offsets."""
    from vavlab.extract import extract

    src, _ = plus_one_run
    res = extract(src, tmp_path / "out", teacher=_plus_one, refine=1, n_splits=2, figures=False)
    assert res.refinement is not None and len(res.refinement.table) == 2
    d = res.refinement.decisions[1]
    assert (d["teacher_sat_offset"] == 1.0).all() and (d["teacher_chw_offset"] == 0.0).all()
    assert {"mae_sat_offset", "mae_chw_offset", "mae_zone_offset"} <= set(res.refinement.table.columns)
    assert (res.refinement.table["mae_sat_offset"] == 0.0).all()


def test_extract_and_refine_from_an_untrained_g36_model(tmp_path):
    """A real g36 deployment: an untrained residual SAC on the portable observation (residual 0:
    plain G36, so every logged offset is 0), extracted and refined once with the model itself as the
    teacher (`vavlab extract --refine 1`, the teacher from the deployment's model.zip)."""
    pytest.importorskip("stable_baselines3")
    from vavlab.cli import main
    from vavlab.env.building_record import write_model_record
    from vavlab.env.gym_env import AHUSupervisoryEnv
    from vavlab.env.run import simulate
    from vavlab.rl.config import TrainConfig
    from vavlab.rl.policy import drl_controller
    from vavlab.rl.residual import ResidualAction
    from vavlab.rl.train import _make_model, model_record
    from vavlab.rl.wrappers import EpisodeLog

    config = TrainConfig.from_preset("vavlab", run=DAY, actions="g36", observation="portable")
    env = AHUSupervisoryEnv(DAY, observation=config.observation, actions="g36")
    try:
        spec = config.residual_spec()
        assert spec is not None
        model = _make_model(ResidualAction(EpisodeLog(env, 0), spec), config)
        src = tmp_path / "drl"
        src.mkdir()
        model.save(src / "model.zip")
        write_model_record(src / "model.zip", model_record(env, config))
    finally:
        env.close()
    simulate(drl_controller(src / "model.zip"), src, spec=DAY, plots=False)
    out = tmp_path / "rules"
    assert main(["extract", "--from", str(src), "--out", str(out), "--refine", "1"]) == 0
    book = load_rules(out / "rules.json")
    assert tuple(book.rulesets) == G36_ACTION_NAMES
    assert all(r.value == 0.0 for rs in book.rulesets.values() for r in rs.rules)
    table = pd.read_csv(out / "refinement.csv")
    assert len(table) == 2 and (table[["mae_sat_offset", "mae_chw_offset", "mae_zone_offset"]] == 0.0).all().all()
    d = pd.read_parquet(out / "refine" / "iter_1" / "decisions.parquet")
    assert (d[["teacher_sat_offset", "teacher_chw_offset", "teacher_zone_offset"]] == 0.0).all().all()
