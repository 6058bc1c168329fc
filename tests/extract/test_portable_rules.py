"""Rules on the ``"portable"`` observation: they name aggregate features, load from a rules file,
and deploy on a building other than the one they were made on without a zone mapping."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vavlab.env.building_record import OtherBuildingError, building_record
from vavlab.env.observation import PORTABLE_NAMES
from vavlab.extract import rules_from_dict, save_rules
from vavlab.extract.features import PORTABLE_FEATURES, identifier, tree_features
from vavlab.hvac.sizing import size_plant
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03")  # Monday 3 July


def test_tree_features_of_a_portable_vector():
    feats = tree_features(list(PORTABLE_NAMES))
    assert feats == list(PORTABLE_FEATURES)
    assert "zat_minus_setpoint_max [K]" in feats and "sat_requests [-]" in feats
    assert "mixed_air_temperature [°C]" not in feats and "hour [h]" not in feats


def test_rules_fitted_on_portable_decisions_name_the_aggregates():
    """The analytic teacher's SWT follows the mean zone temperature: a tree on the portable
    columns finds it as ``zat_minus_setpoint_mean``, and no rule names a zone."""
    from extract_testutils import ZONES, synthetic_decisions

    from vavlab.env.observation import zone_aggregates
    from vavlab.extract import action_specs, build_rulebook, fit_trees

    d = synthetic_decisions()
    tz = d[[f"zat:{z} [°C]" for z in ZONES]].to_numpy()
    dm = d[[f"vav_damper:{z} [-]" for z in ZONES]].to_numpy()
    agg = np.array([zone_aggregates(t, m) for t, m in zip(tz, dm)])
    for k, name in enumerate(PORTABLE_NAMES[4:12]):
        d[name] = agg[:, k]
    for name in ("supply_air_flow_fraction [-]", "return_air_temperature [°C]"):
        d[name] = 0.5 if "fraction" in name else 24.0
    for k, name in enumerate(PORTABLE_NAMES[21:]):
        d[name] = float(k + 1)
    portable = d.drop(columns=[c for c in d.columns if c.startswith(("zat:", "vav_damper:"))])
    feats = tree_features(portable.columns)
    assert sorted(feats) == sorted(PORTABLE_FEATURES)  # in the table's column order
    specs = action_specs(0.2)
    fits = fit_trees(portable, specs, features=feats, seed=0, depths=(2, 3), leaf_counts=(2, 4, 6))
    book = build_rulebook({a: f.tree for a, f in fits.items()}, feats, specs, {"observation_variant": "portable"})
    assert "zat_minus_setpoint_mean [K]" in book.rulesets["swt"].features_used
    assert set(book.features) <= set(PORTABLE_FEATURES)


def _one(name, thr, lo, hi):
    return {
        "range": [lo, hi],
        "step": None,
        "default": lo,
        "rules": [
            {"number": 1, "value": hi, "conditions": [{"feature": name, "op": "<=", "threshold": thr}]},
            {"number": 2, "value": lo, "conditions": [{"feature": name, "op": ">", "threshold": thr}]},
        ],
    }


def _book(record):
    names = ("zat_minus_setpoint_max [K]", "vav_damper_mean [-]", "sat_requests [-]")
    return rules_from_dict(
        {
            "schema": "vavlab.rules/1",
            "features": [{"name": n, "identifier": identifier(n), "unit": n.split("[")[1][:-1]} for n in names],
            "actions": {
                "swt": _one("zat_minus_setpoint_max [K]", 0.0, 8.0, 12.0),
                "damper": _one("vav_damper_mean [-]", 0.5, 0.3, 0.6),
                "valve": _one("sat_requests [-]", 100.0, 0.0, 1.0),
            },
            "metadata": {"building": record, "observation_variant": record["observation_variant"]},
        }
    )


def test_portable_rules_run_on_another_building(tmp_path):
    from vavlab.controllers import make_controller
    from vavlab.env.observation import decision_table
    from vavlab.env.run import simulate

    three = size_plant(["West", "Middle", "East"], [100.0] * 3, [300.0] * 3)
    record = building_record(three, building="three-zone", observation="portable")
    record["observation_variant"] = "portable"
    save_rules(_book(record), tmp_path / "rules.json")
    ctrl = make_controller("rules", rules=tmp_path / "rules.json")  # no allow_other_building
    res = simulate(ctrl, tmp_path / "run", spec=DAY, plots=False)  # the 5-zone small office
    assert ctrl.observation_variant == "portable"
    d = decision_table(ctrl, res.design)
    assert len(d) == 26 and all(n in d.columns for n in PORTABLE_NAMES)
    # the vector the rules read: its zone aggregates recomputed here from the recorded time series
    # (zone temperatures and dampers of the zone step that ends at the decision)
    ts = res.timeseries
    zones = list(res.design.zones)
    index = {t: k for k, t in enumerate(ts.index)}
    year = ts.index[0].year
    for _, row in d.iterrows():
        t = pd.Timestamp(year=year, month=int(row["month"]), day=int(row["day"])) + pd.Timedelta(
            seconds=round(float(row["hour"]) * 3600.0)
        )
        rec = ts.iloc[index[t]]
        rel = np.array([rec[f"zat:{z}"] for z in zones]) - 24.0
        dm = np.array([rec[f"vav_damper:{z}"] for z in zones])
        req = sum(3 if r > 3 else 2 if r > 2 else 1 if r > 1 else 0 for r in rel)
        want = [rel.max(), rel.mean(), rel.min(), (rel > 0).mean(), dm.max(), dm.mean(), req, (dm > 0.95).sum()]
        got = [row[n] for n in PORTABLE_NAMES[4:12]]
        np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5, err_msg=str(t))
    np.testing.assert_array_equal(d["swt_rule"], np.where(d["zat_minus_setpoint_max [K]"] <= 0.0, 1, 2))
    np.testing.assert_array_equal(d["damper_rule"], np.where(d["vav_damper_mean [-]"] <= 0.5, 1, 2))


def test_paper_rules_of_another_building_are_still_refused(tmp_path):
    from vavlab.controllers import make_controller
    from vavlab.hvac.sizing import size_plant as sp

    five = sp([f"Z{i}" for i in range(5)], [100.0] * 5, [300.0] * 5)
    record = building_record(five, observation="paper")
    record["observation_variant"] = "paper"
    book = _book(record)  # refused at the building check, before its features are looked at
    save_rules(book, tmp_path / "rules.json")
    ctrl = make_controller("rules", rules=tmp_path / "rules.json")
    with pytest.raises(OtherBuildingError, match="allow-other-building"):
        ctrl.reset(sp(["A", "B", "C", "D", "E"], [100.0] * 5, [300.0] * 5), 60.0)


def test_portable_drl_model_of_another_building_deploys_and_extracts(tmp_path):
    """An untrained SAC on the 24-value portable observation (the wiring is under test), recorded
    as made on a 3-zone building (where 'vavlab' also has 24 values), deployed on the 5-zone small
    office without --allow-other-building; the extraction reads its decisions as portable."""
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import SAC

    from vavlab.env.building_record import read_model_record, write_model_record
    from vavlab.env.run import simulate
    from vavlab.extract.pipeline import observation_of_deployment
    from vavlab.rl.policy import drl_controller

    class Shapes(gym.Env):
        observation_space = gym.spaces.Box(-200.0, 200.0, (24,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    model = tmp_path / "model.zip"
    SAC("MlpPolicy", Shapes(), seed=0, policy_kwargs={"net_arch": [16, 16]}).save(model)
    three = size_plant(["West", "Middle", "East"], [100.0] * 3, [300.0] * 3)
    write_model_record(model, building_record(three, building="three-zone", observation="portable"))
    ctrl = drl_controller(model)
    res = simulate(ctrl, tmp_path / "drl", spec=DAY, controller_inputs={"model": model}, plots=False)
    assert ctrl.observation_variant == "portable" and res.design.n_zones == 5
    d = pd.read_parquet(tmp_path / "drl" / "decisions.parquet")
    assert len(d) == 26 and set(PORTABLE_NAMES) <= set(d.columns)
    variant, names = observation_of_deployment(d, res.design, read_model_record(model))
    assert (variant, names) == ("portable", list(PORTABLE_NAMES))
