"""Rules from trees, exports and their round trip (no simulation; synthetic teacher data)."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from extract_st import STSyntaxError, evaluate, parse
from extract_testutils import names
from sklearn.tree import DecisionTreeRegressor

from vavlab.errors import InputFileError
from vavlab.extract import (
    SCHEMA,
    RulesFileError,
    action_specs,
    build_rulebook,
    fit_trees,
    load_rules,
    save_rules,
    to_markdown,
    to_python,
    to_structured_text,
)
from vavlab.extract.export import ST_OUTPUTS, ST_RULE_OUTPUTS
from vavlab.extract.features import identifier, identifiers, tree_features
from vavlab.extract.rules import ACTIONS, ActionSpec, float32_floor, rules_from_dict

MIN_OA = 0.2


@pytest.fixture(scope="module")
def fitted(synthetic):
    specs = action_specs(MIN_OA)
    fits = fit_trees(synthetic, specs, seed=0, depths=(2, 3, 4, 5), leaf_counts=(2, 4, 6, 8, 12, 16))
    feats = fits["swt"].features
    book = build_rulebook({a: f.tree for a, f in fits.items()}, feats, specs)
    return fits, book, specs


@pytest.fixture(scope="module")
def random_inputs(synthetic, fitted):
    """10 000 seeded in-range feature vectors (uniform over the data range ±10 %), float32 values."""
    _, book, _ = fitted
    rng = np.random.default_rng(42)
    cols = {}
    for f in book.features:
        lo, hi = synthetic[f].min(), synthetic[f].max()
        pad = 0.1 * (hi - lo)
        cols[f] = rng.uniform(lo - pad, hi + pad, 10_000).astype(np.float32).astype(float)
    return cols


def test_identifiers():
    assert identifier("zat:Core_ZN [°C]") == "ZAT_CORE_ZN"
    assert identifier("outdoor_forecast_2h [°C]") == "OUTDOOR_FORECAST_2H"
    assert identifier("vav_damper:Perimeter_ZN_1 [-]") == "VAV_DAMPER_PERIMETER_ZN_1"
    with pytest.raises(ValueError, match="map to the same identifier ZAT_A_B"):
        identifiers(["zat:A B [°C]", "zat:a-b [°C]"])


def test_feature_subset_is_documented_list():
    feats = tree_features(names())
    assert "hour [h]" not in feats and "fan_speed [-]" not in feats and "outdoor_air_flow [m3/s]" not in feats
    assert len(feats) == 10 + 2 * 5  # 10 fixed + zone temperatures + VAV dampers


def test_action_spec_clamp():
    specs = action_specs(MIN_OA)
    assert specs["valve"].clamp(0.26) == pytest.approx(0.3)
    assert specs["valve"].clamp(1.3) == 1.0 and specs["valve"].clamp(-0.2) == 0.0
    assert specs["swt"].clamp(3.0) == 4.0 and specs["swt"].clamp(16.0) == 15.0
    assert specs["damper"].clamp(0.05) == MIN_OA


def test_float32_floor_keeps_branches():
    # sklearn's threshold is the float64 midpoint of two float32 values; every float32 x must branch alike
    a, b = np.float32(13.1), np.nextafter(np.float32(13.1), np.float32(20))
    t = float(a) / 2 + float(b) / 2
    f = float32_floor(t)
    assert np.float32(f) == f and f <= t
    for x in (a, b):
        assert (float(x) <= f) == (float(x) <= t)


def test_paper_style_rule_text():
    # Hand-checkable tree: SWT 11 °C below SAT 13 °C (split at the midpoint of 12 and 14), else 13 °C.
    x = np.array([[12.0], [12.0], [14.0], [14.0]], dtype=np.float32)
    y = np.array([11.0, 11.0, 13.0, 13.0])
    trees = {a: DecisionTreeRegressor(max_depth=1).fit(x, y if a == "swt" else y / 20.0) for a in ACTIONS}
    book = build_rulebook(trees, ["sat [°C]"], action_specs(0.0))
    md = to_markdown(book)
    assert "- **Rule 1:** IF SAT <= 13.00 °C THEN set SWT to 11.00 °C" in md
    assert "- **Rule 2:** IF SAT > 13.00 °C THEN set SWT to 13.00 °C" in md
    assert book.decide({"sat [°C]": 12.9}) == {
        "swt": 11.0,
        "swt_rule": 1,
        "damper": 0.55,
        "damper_rule": 1,
        "valve": 0.6,
        "valve_rule": 1,
    }  # 11/20 = 0.55; valve 0.55 -> 0.6


def test_one_rule_per_leaf_in_dfs_order(fitted, random_inputs):
    fits, book, _ = fitted
    x = np.column_stack([random_inputs[f] for f in book.features]).astype(np.float32)
    for a in ACTIONS:
        tree = fits[a].tree
        assert len(book.rulesets[a].rules) == tree.get_n_leaves()
        t = tree.tree_
        leaves, stack = [], [0]
        while stack:  # preorder, left child first
            n = stack.pop()
            if t.children_left[n] == t.children_right[n]:
                leaves.append(n)
            else:
                stack += [t.children_right[n], t.children_left[n]]
        number = {leaf: k + 1 for k, leaf in enumerate(leaves)}
        expected = np.array([number[leaf] for leaf in tree.apply(x)])
        _, got = book.rulesets[a].predict(random_inputs)
        np.testing.assert_array_equal(got, expected)


def test_round_trip_json_python_tree(tmp_path, fitted, random_inputs):
    fits, book, specs = fitted
    path = save_rules(book, tmp_path / "rules.json")
    loaded = load_rules(path)
    assert loaded == book
    src = tmp_path / "rules_generated.py"
    src.write_text(to_python(book), encoding="utf-8")
    assert "vavlab" not in src.read_text().replace("vavlab (generated", "")  # no vavlab import
    spec = importlib.util.spec_from_file_location("rules_generated", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    x = np.column_stack([random_inputs[f] for f in book.features]).astype(np.float32)
    pred_json = loaded.predict(random_inputs)
    for a in ACTIONS:
        tree_pred = specs[a].clamp(fits[a].tree.predict(x))
        np.testing.assert_array_equal(pred_json[a], tree_pred)  # identical, not approximately
    for i in range(0, 10_000, 7):
        feats = {f: random_inputs[f][i] for f in book.features}
        out = mod.decide(feats)
        for a in ACTIONS:
            assert out[a] == pred_json[a][i] and out[f"{a}_rule"] == pred_json[f"{a}_rule"][i]
    # identifiers are accepted as keys too
    ident_feats = {book.identifiers[f]: random_inputs[f][0] for f in book.features}
    assert mod.decide(ident_feats)["swt"] == pred_json["swt"][0]


def test_structured_text_parses_and_matches(fitted, random_inputs):
    _, book, _ = fitted
    fb = parse(to_structured_text(book))
    assert set(fb.inputs) == set(book.identifiers.values()) and all(t == "REAL" for t in fb.inputs.values())
    assert {ST_OUTPUTS[a] for a in ACTIONS} | {ST_RULE_OUTPUTS[a] for a in ACTIONS} == set(fb.outputs)
    # one IF chain per action, one branch per rule plus ELSE; same thresholds as the JSON (float32-exact)
    chains = [s for s in fb.body]
    assert len(chains) == 3
    data = book.to_dict()
    for a, chain in zip(ACTIONS, chains):
        rules = data["actions"][a]["rules"]
        assert len(chain.branches) == len(rules) + 1 and chain.branches[-1][0] is None
        for (conds, body), rule in zip(chain.branches, rules):
            assert [(c.name, c.op) for c in conds] == [
                (book.identifiers[c["feature"]], c["op"]) for c in rule["conditions"]
            ]
            for c, jc in zip(conds, rule["conditions"]):
                assert np.float32(c.value) == np.float32(jc["threshold"])
            assert body[1].value == rule["number"]
    pred = book.predict(random_inputs)
    for i in range(0, 10_000, 50):
        out = evaluate(fb, {book.identifiers[f]: random_inputs[f][i] for f in book.features})
        for a in ACTIONS:
            assert out[ST_RULE_OUTPUTS[a]] == pred[f"{a}_rule"][i]
            assert out[ST_OUTPUTS[a]] == float(np.float32(pred[a][i]))


def test_st_grammar_rejects_invalid():
    good = (
        "FUNCTION_BLOCK F VAR_INPUT X : REAL; END_VAR VAR_OUTPUT Y : REAL; R : INT; END_VAR "
        "IF X <= 1.5 THEN Y := 2.0; R := 1; ELSE Y := 0.0; R := 0; END_IF; END_FUNCTION_BLOCK"
    )
    assert evaluate(parse(good), {"X": 1.0}) == {"Y": 2.0, "R": 1}
    for bad in (
        good.replace("END_IF;", "END_IF"),
        good.replace("Y := 2.0", "Y := 2"),
        good.replace("X <= 1.5", "Z <= 1.5"),
        good.replace("END_FUNCTION_BLOCK", ""),
    ):
        with pytest.raises(STSyntaxError):
            parse(bad)


def _doc(book):
    return json.loads(json.dumps(book.to_dict()))


def test_load_errors(tmp_path, fitted):
    _, book, _ = fitted
    doc = _doc(book)
    doc["schema"] = "vavlab.rules/2"
    p = tmp_path / "r.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(
        RulesFileError,
        match=r"schema is 'vavlab\.rules/2', this vavlab reads 'vavlab\.rules/1'\. "
        r"Fix: set \"schema\"",
    ):
        load_rules(p)
    doc = _doc(book)
    doc["features"][0]["name"] = "sat_error [°C]"
    with pytest.raises(
        RulesFileError,
        match=r"unknown feature 'sat_error \[°C\]' \(not a Table 3 observation "
        r"name\)\. Fix: use a name of vavlab\.env\.observation",
    ):
        rules_from_dict(doc, "r.json")
    doc = _doc(book)
    doc["actions"]["swt"]["rules"][0]["conditions"][0]["feature"] = "zat:Attic [°C]"
    with pytest.raises(
        RulesFileError,
        match=r"action 'swt' rule 1 uses unknown feature 'zat:Attic \[°C\]' "
        r"\(not in 'features'\)",
    ):
        rules_from_dict(doc, "r.json")
    doc = _doc(book)
    del doc["actions"]["valve"]
    with pytest.raises(RulesFileError, match=r"missing \['valve'\]"):
        rules_from_dict(doc)
    doc = _doc(book)
    doc["actions"]["swt"]["rules"][0]["value"] = 30.0
    with pytest.raises(RulesFileError, match=r"value 30\.0 is outside the range \[4\.0, 15\.0\]"):
        rules_from_dict(doc)
    p.write_text("{not json")
    with pytest.raises(RulesFileError, match="is not valid JSON"):
        load_rules(p)
    with pytest.raises(InputFileError, match="not found"):
        load_rules(tmp_path / "missing.json")
    assert _doc(book)["schema"] == SCHEMA


def test_nan_input_fires_rule_zero(fitted):
    _, book, _ = fitted
    feats = {f: float("nan") for f in book.features}
    out = book.decide(feats)
    assert all(out[f"{a}_rule"] == 0 and out[a] == book.rulesets[a].default for a in ACTIONS)
    assert isinstance(ActionSpec(0, 1).clamp(0.5), float)
