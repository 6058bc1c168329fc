"""Rules from an extended-action policy (issue 17): the zone cooling-setpoint offset is a fourth
rule set, and every export carries it.

The synthetic decisions of ``extract_testutils`` get a ``zone_offset`` column from a known
step function of the outdoor temperature (+0.8 K above 27 °C, +0.2 K below), so the fitted
offset rules can be checked against it by hand.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from vavlab.extract import action_specs, build_rulebook, fit_trees, load_rules, save_rules
from vavlab.extract.bas import write_bas_exports
from vavlab.extract.export import to_markdown, to_python, to_structured_text
from vavlab.extract.rules import RulesFileError

MIN_OA = 0.33
OUT = "outdoor_drybulb [°C]"


def _offset(tout: np.ndarray) -> np.ndarray:
    return np.where(np.asarray(tout) > 27.0, 0.8, 0.2)


@pytest.fixture(scope="module")
def extended(synthetic):
    d = synthetic.copy()
    d["zone_offset"] = _offset(d[OUT].to_numpy())
    specs = action_specs(MIN_OA, actions="extended")
    fits = fit_trees(d, specs, seed=0, depths=(2, 3), leaf_counts=(2, 4))
    book = build_rulebook({a: f.tree for a, f in fits.items()}, fits["swt"].features, specs)
    return d, specs, fits, book


def test_extended_specs_and_rule_sets(extended):
    d, specs, fits, book = extended
    assert list(specs) == ["swt", "damper", "valve", "zone_offset"]
    assert (specs["zone_offset"].low, specs["zone_offset"].high) == (-1.0, 1.0)
    assert list(fits) == list(book.rulesets) == ["swt", "damper", "valve", "zone_offset"]
    # the offset rules reproduce the step by hand: 0.8 K above 27 °C, 0.2 K below (away from the step)
    for tout, want in ((20.0, 0.2), (25.0, 0.2), (29.0, 0.8), (33.0, 0.8)):
        row = d.iloc[(d[OUT] - tout).abs().argmin()]
        got = book.decide({f: float(row[f]) for f in book.features})["zone_offset"]
        assert got == pytest.approx(want, abs=0.05), (tout, got)
    # the paper's three actions alone: no offset rules
    paper = fit_trees(d.drop(columns="zone_offset"), action_specs(MIN_OA), seed=0, depths=(2,), leaf_counts=(2,))
    assert list(paper) == ["swt", "damper", "valve"]


def test_decisions_with_an_offset_need_its_range(extended):
    d, _, _, _ = extended
    with pytest.raises(ValueError, match=r"actions \['zone_offset'\] with no range.*actions='extended'"):
        fit_trees(d, action_specs(MIN_OA), seed=0, depths=(2,), leaf_counts=(2,))


def test_exports_carry_the_offset_rules(extended, tmp_path):
    d, _, _, book = extended
    md = to_markdown(book)
    assert "## zone cooling-setpoint offset" in md
    st = to_structured_text(book)
    assert "ZONE_COOLING_SETPOINT_OFFSET : REAL" in st and "ZONE_OFFSET_RULE : INT" in st
    namespace: dict = {}
    exec(compile(to_python(book), "rules.py", "exec"), namespace)  # the standalone module
    assert "zone_offset" in namespace
    paths = write_bas_exports(book, tmp_path)
    texts = {k: p.read_text(encoding="utf-8") for k, p in paths.items()}
    assert any("ZoneCoolingSetpointOffset" in t for t in texts.values())  # CXF / Modelica block
    ede = next(t for k, t in texts.items() if "ede" in k.lower())
    assert "ZONE_COOLING_SETPOINT_OFFSET" in ede
    vectors = pd.read_csv(next(p for k, p in paths.items() if "vector" in k.lower()))
    assert any("ZONE_OFFSET" in c.upper() for c in vectors.columns)
    # JSON round trip keeps four actions; a file with the offset but without the valve is refused
    path = save_rules(book, tmp_path / "rules.json")
    again = load_rules(path)
    assert list(again.rulesets) == list(book.rulesets)
    data = json.loads(path.read_text(encoding="utf-8"))
    del data["actions"]["valve"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(RulesFileError, match=r"missing \['valve'\]"):
        load_rules(bad)


def test_brick_point_of_the_offset_is_a_brick_point(extended):
    brickschema = pytest.importorskip("brickschema")
    from rdflib import RDF, Namespace

    from vavlab.extract.points import BUILDING_NS, rule_points, to_brick_turtle

    _, _, _, book = extended
    g = brickschema.Graph(load_brick=True)
    g.parse(data=to_brick_turtle(book), format="turtle")
    brick = Namespace("https://brickschema.org/schema/Brick#")
    (point,) = [p for p in rule_points(book) if p.action == "zone_offset" and not p.rule_number]
    cls = g.value(Namespace(BUILDING_NS)[point.key], RDF.type)
    assert cls == brick.Differential_Air_Temperature_Setpoint
    assert g.query(
        "ASK { ?c rdfs:subClassOf* brick:Point }",
        initBindings={"c": cls},
        initNs={"brick": brick, "rdfs": "http://www.w3.org/2000/01/rdf-schema#"},
    ).askAnswer


def test_rules_controller_applies_the_offset_rules_in_closed_loop(extended, tmp_path):
    from vavlab.env.run import simulate
    from vavlab.extract import rules_controller
    from vavlab.spec import RunSpec

    _, _, _, book = extended
    ctrl = rules_controller(book)
    assert ctrl.action_names == ("swt", "damper", "valve", "zone_offset")
    res = simulate(ctrl, tmp_path, spec=RunSpec(start="07-03", end="07-03"), plots=False)
    dec = pd.read_parquet(tmp_path / "decisions.parquet")
    assert {"zone_offset", "zone_offset_rule"} <= set(dec.columns) and len(dec) == 26
    # every logged offset is the rule book's decision on the logged observation
    for _, row in dec.iterrows():
        want = book.decide({f: float(np.float32(row[f])) for f in book.features})
        assert row["zone_offset"] == pytest.approx(want["zone_offset"], abs=1e-12)
        assert row["zone_offset_rule"] == want["zone_offset_rule"]
    ts = res.timeseries
    applied = ts.loc[ts["operating"].astype(bool), "ctrl:applied_zone_offset"]
    assert set(np.round(applied.unique(), 9)) <= {0.2, 0.8}


def test_extraction_from_an_extended_deployment_leaves_the_zone_temperatures_out(extended, tmp_path):
    """`extract` on a real extended-action deployment (2 days of the offset rules in closed loop):
    by default each action's own measurement is left out (the zone offset's tree sees no zone air
    temperature; measured on 5 weight-100 models: 3 rule sets within 2 % at comfort instead of 2);
    asked to keep them, they stay inputs."""
    from vavlab.env.run import simulate
    from vavlab.extract import extract, rules_controller
    from vavlab.spec import RunSpec

    _, _, _, book = extended
    src = tmp_path / "deployment"
    simulate(rules_controller(book), src, spec=RunSpec(start="07-03", end="07-04"), plots=False)
    auto = extract(src, tmp_path / "auto", n_splits=2, figures=False)
    assert auto.rules.metadata["exclude_own_measurement"] is True
    per = auto.rules.metadata["tree_features"]
    assert per["zone_offset"] and not any(f.startswith("zat:") for f in per["zone_offset"])
    assert "swt [°C]" not in per["swt"] and any(f.startswith("zat:") for f in per["swt"])
    kept = extract(src, tmp_path / "kept", n_splits=2, figures=False, exclude_own_measurement=False)
    assert kept.rules.metadata["exclude_own_measurement"] is False
    assert sum(f.startswith("zat:") for f in kept.rules.metadata["tree_features"]["zone_offset"]) == 5
