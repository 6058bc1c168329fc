"""Exports for a building automation system: test vectors, CXF/CDL, BACnet EDE, Brick.

The rule book is fitted on the synthetic teacher data (a real sklearn tree fit); the independent
references are the fitted trees themselves (sklearn ``predict``/``apply``), the CDL elementary
blocks of ``CXF-Core.jsonld`` and the modelica-json reference pair in ``../shared/cdl/`` (tests
that need them skip where ``shared/`` is absent), the CDL block semantics re-implemented in
``cdl_eval.py``, and Brick's SHACL shapes (brickschema, offline).
"""

from __future__ import annotations

import importlib.util
import io
import json
from pathlib import Path

import cdl_eval
import numpy as np
import pandas as pd
import pytest
from extract_st import evaluate as st_evaluate
from extract_st import parse as st_parse

from shared_testutils import SHARED, require_file
from vavlab.extract import (
    action_specs,
    build_rulebook,
    fit_trees,
    load_rules,
    save_rules,
    to_python,
)
from vavlab.extract.bas import BAS_FILES, write_bas_exports
from vavlab.extract.cdl import (
    AVAILABLE_SUFFIX,
    BLOCK_NAMES,
    DATA_TYPE_CLASSES,
    OUTPUTS,
    RULE_OUTPUTS,
    Block,
    CompositeBlock,
    Connector,
    Parameter,
    rules_blocks,
    to_cxf,
    to_modelica,
)
from vavlab.extract.export import ST_OUTPUTS, ST_RULE_OUTPUTS, to_structured_text
from vavlab.extract.features import split_unit
from vavlab.extract.points import (
    BUILDING_NS,
    EDE_HEADER,
    rule_points,
    to_brick_turtle,
    to_ede,
)
from vavlab.extract.rules import ACTIONS
from vavlab.extract.testvectors import (
    build_test_vectors,
    next_float32,
    previous_float32,
    read_test_vectors,
    to_csv,
)

SHARED_CDL = SHARED / "cdl"


@pytest.fixture
def _shared_cdl() -> Path:
    """../shared/cdl (CXF-Core.jsonld, modelica-json reference): skips for a user, fails in CI."""
    return require_file(SHARED_CDL / "CXF-Core.jsonld", "the ASHRAE 231P CXF vocabulary").parent


needs_shared = pytest.mark.usefixtures("_shared_cdl")
MIN_OA = 0.2
KELVIN = 273.15


@pytest.fixture(scope="module")
def fitted(synthetic):
    specs = action_specs(MIN_OA)
    fits = fit_trees(synthetic, specs, seed=0, depths=(2, 3, 4, 5), leaf_counts=(2, 4, 6, 8, 12))
    feats = fits["swt"].features
    book = build_rulebook({a: f.tree for a, f in fits.items()}, feats, specs)
    return fits, book, specs


@pytest.fixture(scope="module")
def ranges(fitted, synthetic):
    _, book, _ = fitted
    return {f: (float(synthetic[f].min()), float(synthetic[f].max())) for f in book.features}


@pytest.fixture(scope="module")
def vectors(fitted, ranges, tmp_path_factory):
    _, book, _ = fitted
    path = tmp_path_factory.mktemp("tv") / "rules_testvectors.csv"
    path.write_text(to_csv(build_test_vectors(book, ranges)), encoding="utf-8")
    return read_test_vectors(str(path))


@pytest.fixture(scope="module")
def cxf(fitted):
    _, book, _ = fitted
    return to_cxf(rules_blocks(book))


def _tree_reference(fits, specs, book, columns):
    """Values and rule numbers from the sklearn trees (preorder leaf numbering), for finite columns."""
    x = np.column_stack([columns[f] for f in book.features]).astype(np.float32)
    out = {}
    for a in ACTIONS:
        tree = fits[a].tree
        t = tree.tree_
        leaves, stack = [], [0]
        while stack:
            node = stack.pop()
            if t.children_left[node] == t.children_right[node]:
                leaves.append(node)
            else:
                stack += [t.children_right[node], t.children_left[node]]
        number = {leaf: k + 1 for k, leaf in enumerate(leaves)}
        out[a] = specs[a].clamp(tree.predict(x))
        out[f"{a}_rule"] = np.array([number[leaf] for leaf in tree.apply(x)])
    return out


def _states(vectors, book):
    return {f: vectors[book.identifiers[f]].to_numpy(float) for f in book.features}


# ---------------------------------------------------------------------------------------------
# test vectors
# ---------------------------------------------------------------------------------------------


def test_vectors_cover_rules_thresholds_and_missing(fitted, vectors, ranges):
    _, book, _ = fitted
    cols = set(vectors.columns)
    for f, (lo, hi) in ranges.items():  # states a commissioning test can set: inside the training range
        v = vectors[book.identifiers[f]].dropna()
        assert v.between(lo, hi).all(), f
    assert {"case", "kind", "action", "target_rule"} <= cols and set(book.identifiers.values()) <= cols
    for a, rs in book.rulesets.items():
        # every rule fires at least once, and each 'rule' row fires the rule it was built for
        assert set(vectors[f"{a}_rule"]) >= {r.number for r in rs.rules}
        own = vectors[(vectors["kind"] == "rule") & (vectors["action"] == a)]
        assert list(own["target_rule"]) == [r.number for r in rs.rules]
        np.testing.assert_array_equal(own[f"{a}_rule"], own["target_rule"])
        # every threshold at t and at the next float32 above, on the two sides of the split
        mine = vectors[vectors["action"] == a]
        for r in rs.rules:
            for c in r.conditions:
                col = mine[book.identifiers[c.feature]].to_numpy(float)
                at, above = mine[col == c.threshold], mine[col == next_float32(c.threshold)]
                assert len(at) and len(above), (a, c)
                assert next_float32(c.threshold) > c.threshold and np.float32(
                    next_float32(c.threshold)
                ) == next_float32(c.threshold)
        # a missing input fires rule 0
        miss = mine[mine["kind"] == "missing"]
        assert len(miss) == 1 and miss[f"{a}_rule"].iloc[0] == 0 and miss[a].iloc[0] == rs.default
        assert miss[book.identifiers[rs.rules[0].conditions[0].feature]].isna().all()
    every = vectors[vectors["action"] == "all"]
    assert len(every) == 1 and all(every[f"{a}_rule"].iloc[0] == 0 for a in ACTIONS)


def test_vectors_match_the_trees(fitted, vectors):
    """The expected outputs agree with sklearn (the trees the rules come from) on every complete row."""
    fits, book, specs = fitted
    full = vectors[vectors[list(book.identifiers.values())].notna().all(axis=1)]
    assert len(full) >= len(vectors) - 4
    ref = _tree_reference(fits, specs, book, _states(full, book))
    for a in ACTIONS:
        np.testing.assert_array_equal(full[f"{a}_rule"].to_numpy(), ref[f"{a}_rule"])
        np.testing.assert_array_equal(full[a].to_numpy(), ref[a])


def test_python_json_and_st_give_the_vectors(fitted, vectors, tmp_path):
    _, book, _ = fitted
    loaded = load_rules(save_rules(book, tmp_path / "rules.json"))
    src = tmp_path / "rules_generated.py"
    src.write_text(to_python(book), encoding="utf-8")
    spec = importlib.util.spec_from_file_location("rules_generated_tv", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    fb = st_parse(to_structured_text(book))
    for _, row in vectors.iterrows():
        feats = {f: float(row[book.identifiers[f]]) for f in book.features}
        py = mod.decide(feats)
        js = loaded.decide(feats)
        st = st_evaluate(fb, {book.identifiers[f]: v for f, v in feats.items()})
        for a in ACTIONS:
            assert py[f"{a}_rule"] == js[f"{a}_rule"] == st[ST_RULE_OUTPUTS[a]] == row[f"{a}_rule"], row["case"]
            assert py[a] == js[a] == row[a]
            assert st[ST_OUTPUTS[a]] == float(np.float32(row[a]))  # REAL is 32 bit


# ---------------------------------------------------------------------------------------------
# CXF / CDL
# ---------------------------------------------------------------------------------------------


@needs_shared
def test_cxf_uses_elementary_blocks_and_connects_every_input_once(fitted, cxf):
    _, book, _ = fitted
    core = cdl_eval.load_core(SHARED_CDL / "CXF-Core.jsonld")
    assert len(core) == 132
    graphs = cdl_eval.read_cxf(cxf)
    assert set(graphs) == set(BLOCK_NAMES.values())
    kinds_seen = set()
    for action, name in BLOCK_NAMES.items():
        gr = graphs[name]
        rs = book.rulesets[action]
        dest_count: dict[str, int] = {}
        for _a, b in gr.connections:
            dest_count[b] = dest_count.get(b, 0) + 1
        for inst, iri in gr.instances.items():
            cls = cdl_eval.cdl_class(iri)
            assert cls in core, f"{inst}: {iri} is not an elementary block of CXF-Core"
            kinds_seen.add(cls)
            for port in core[cls]["inputs"]:
                assert dest_count.get(f"{inst}.{port}") == 1, (
                    f"{name}.{inst}.{port} connected {dest_count.get(f'{inst}.{port}', 0)} times"
                )
            for i, p in gr.bindings:
                if i == inst:
                    assert p in core[cls]["parameters"], (cls, p)
        for out in gr.outputs:
            assert dest_count.get(out) == 1

        # connections join existing connectors of matching signal type
        def kind(ref, gr=gr):
            if ref in gr.inputs:
                return gr.inputs[ref]["kind"]
            if ref in gr.outputs:
                return gr.outputs[ref]["kind"]
            inst, port = ref.split(".")
            ports = core[cdl_eval.cdl_class(gr.instances[inst])]
            return ports["inputs"].get(port) or ports["outputs"][port]

        for a, b in gr.connections:
            ka, kb = kind(a), kind(b)
            assert ka.endswith("Output") or a in gr.inputs, (a, ka)
            assert kb.endswith("Input") or b in gr.outputs, (b, kb)
            assert ka.replace("Output", "").replace("Input", "") == kb.replace("Output", "").replace("Input", ""), (
                a,
                ka,
                b,
                kb,
            )
        sources = {a for a, _ in gr.connections}
        assert set(gr.inputs) <= sources  # every composite input is used
        # inputs: a RealInput (SI unit) and an availability BooleanInput per feature the rule set reads
        feats = rs.features_used
        assert set(gr.inputs) == {book.identifiers[f] for f in feats} | {
            book.identifiers[f] + AVAILABLE_SUFFIX for f in feats
        }
        for f in feats:
            c = gr.inputs[book.identifiers[f]]
            assert c["kind"] == "RealInput"
            assert (c["unit"], c["display"]) == {
                "°C": ("K", "DEG_C"),
                "m3/s": ("M3-PER-SEC", None),
                "-": ("UNITLESS", None),
            }[split_unit(f)[1]]
        assert gr.outputs[OUTPUTS[action]]["kind"] == "RealOutput"
        assert gr.outputs[RULE_OUTPUTS[action]]["kind"] == "IntegerOutput"
        assert gr.parameters["samplePeriod"] == 1800.0
        zoh = [i for i, t in gr.instances.items() if t.endswith("Discrete.ZeroOrderHold")]
        assert len(zoh) == 2 and all(gr.bindings[(i, "samplePeriod")] == "samplePeriod" for i in zoh)
    assert {
        "Reals.GreaterThreshold",
        "Logical.Not",
        "Logical.And",
        "Reals.Sources.Constant",
        "Reals.Switch",
        "Discrete.ZeroOrderHold",
        "Conversions.RealToInteger",
    } <= kinds_seen


def _cdl_inputs(gr, book, columns):
    """Composite inputs in SI (°C -> K), NaN -> value 0 with the availability input false."""
    out = {}
    for f in book.features:
        ident = book.identifiers[f]
        if ident not in gr.inputs:
            continue
        v = np.asarray(columns[f], dtype=float)
        ok = ~np.isnan(v)
        si = v + (KELVIN if split_unit(f)[1] == "°C" else 0.0)
        out[ident] = np.where(ok, si, 0.0)
        out[ident + AVAILABLE_SUFFIX] = ok
    n = len(next(iter(columns.values())))
    return out or {"_": np.zeros(n)}


def _check_cdl(graphs, book, columns, expected):
    for action, name in BLOCK_NAMES.items():
        gr = graphs[name]
        gr.instances = {k: cdl_eval.cdl_class(v) or v for k, v in gr.instances.items()}
        y = cdl_eval.evaluate(gr, _cdl_inputs(gr, book, columns))
        np.testing.assert_array_equal(y[RULE_OUTPUTS[action]], expected[f"{action}_rule"])
        value = y[OUTPUTS[action]] - (KELVIN if action == "swt" else 0.0)
        np.testing.assert_allclose(value, expected[action], rtol=0, atol=1e-9)


def test_cxf_evaluator_gives_the_vectors(fitted, vectors, cxf):
    _, book, _ = fitted
    expected = {c: vectors[c].to_numpy() for c in vectors.columns}
    _check_cdl(cdl_eval.read_cxf(cxf), book, _states(vectors, book), expected)


def test_cxf_evaluator_on_random_and_threshold_states(fitted, synthetic, cxf):
    """10 000 seeded in-range states plus, per threshold, states at t and one float32 step either side."""
    fits, book, specs = fitted
    rng = np.random.default_rng(7)
    cols = {}
    for f in book.features:
        lo, hi = synthetic[f].min(), synthetic[f].max()
        cols[f] = rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), 10_000).astype(np.float32).astype(float)
    thresholds = sorted(
        {(c.feature, c.threshold) for rs in book.rulesets.values() for r in rs.rules for c in r.conditions}
    )
    k = 0
    for f, t in thresholds:
        for x in (previous_float32(t), t, next_float32(t)):
            for _ in range(10):  # overwrite some random states
                cols[f][k % 10_000] = x
                k += 1
    expected = _tree_reference(fits, specs, book, cols)
    pred = book.predict(cols)
    for a in ACTIONS:
        np.testing.assert_array_equal(pred[f"{a}_rule"], expected[f"{a}_rule"])
    _check_cdl(cdl_eval.read_cxf(cxf), book, cols, expected)


@needs_shared
def test_modelica_parses_into_the_cxf_graph(fitted, cxf):
    _, book, _ = fitted
    mo = cdl_eval.read_modelica(to_modelica(rules_blocks(book)))
    js = cdl_eval.read_cxf(cxf)
    units = {"K": "K", "DEG_C": "degC", "M3-PER-SEC": "m3/s", "UNITLESS": "1", None: None}
    assert set(mo) == set(js)
    for name in mo:
        a, b = mo[name], js[name]
        assert a.instances == {k: cdl_eval.cdl_class(v) for k, v in b.instances.items()}
        assert a.connections == b.connections and len(a.connections) > 0
        assert a.parameters == b.parameters  # float64 literals round-trip exactly
        assert a.bindings == b.bindings
        assert {k: v["kind"] for k, v in a.inputs.items()} == {k: v["kind"] for k, v in b.inputs.items()}
        assert {k: (v["unit"], v["display"]) for k, v in (a.inputs | a.outputs).items()} == {
            k: (units[v["unit"]], units[v["display"]]) for k, v in (b.inputs | b.outputs).items()
        }


@needs_shared
def test_reference_pair_structure():
    """modelica-json's pair: our readers see the same graph in both; our writers give the same structure."""
    ref_mo = cdl_eval.read_modelica((SHARED_CDL / "CustomPWithLimiter.mo").read_text())["CustomPWithLimiter"]
    ref_js = cdl_eval.read_cxf((SHARED_CDL / "CustomPWithLimiter.jsonld").read_text())["CustomPWithLimiter"]
    ex = "http://example.org#Buildings.Controls.OBC.CDL."
    # modelica-json types the instances in the document's namespace (ex:Buildings...)
    assert {k: v.removeprefix(ex) for k, v in ref_js.instances.items()} == ref_mo.instances
    for attr in ("connections", "parameters", "bindings", "inputs", "outputs"):
        assert getattr(ref_js, attr) == getattr(ref_mo, attr), attr
    # the equivalent block written by vavlab's model
    block = CompositeBlock(
        "CustomPWithLimiter",
        "Custom implementation of a P controller with variable output limiter",
        (
            Connector("yMax", "RealInput", "Maximum value of output signal"),
            Connector("e", "RealInput", "Control error"),
        ),
        (Connector("y", "RealOutput", "Control signal"),),
        (Parameter("k", 2.0, "Constant gain"),),
        (
            Block("gain", "Reals.MultiplyByParameter", (("k", "k"),), "Constant gain"),
            Block("minValue", "Reals.Min", (), "Outputs the minimum of its inputs"),
        ),
        (("yMax", "minValue.u1"), ("e", "gain.u"), ("gain.y", "minValue.u2"), ("minValue.y", "y")),
    )
    ours_js = cdl_eval.read_cxf(to_cxf({"p": block}, package="FromModelica"))["CustomPWithLimiter"]
    ours_mo = cdl_eval.read_modelica(to_modelica({"p": block}, package="FromModelica"))["CustomPWithLimiter"]
    assert {k: cdl_eval.cdl_class(v) for k, v in ours_js.instances.items()} == ref_mo.instances
    for attr in ("connections", "parameters", "bindings", "inputs", "outputs"):
        assert getattr(ours_js, attr) == getattr(ref_js, attr), attr
        assert getattr(ours_mo, attr) == getattr(ref_mo, attr), attr
    # node by node: the same S231 properties on the same nodes (graphics and the instance type
    # namespace aside; see docs/rules.md)
    ref = json.loads((SHARED_CDL / "CustomPWithLimiter.jsonld").read_text())["@graph"]
    ours = json.loads(to_cxf({"p": block}, package="FromModelica"))["@graph"]
    skip = {"S231:graphics", "S231:documentation", "S231:description", "S231:accessSpecifier"}

    def shape(nodes, prefix):
        return {n["@id"].split(prefix, 1)[1]: sorted(k for k in n if k not in skip) for n in nodes}

    # ours adds the data type declarations and S231:isOfDataType on the three connectors, which
    # modelica-json's output misses (the 231P SHACL shapes require it: test_cxf_shacl.py)
    assert [n for n in ours if n["@id"] in DATA_TYPE_CLASSES] == [
        {"@id": "S231:Real", "@type": list(DATA_TYPE_CLASSES["S231:Real"])}
    ]
    expected = shape(ref, "FromModelica.")
    for name in ("e", "yMax", "y"):
        expected[f"CustomPWithLimiter.{name}"] = sorted(expected[f"CustomPWithLimiter.{name}"] + ["S231:isOfDataType"])
    assert shape([n for n in ours if n["@id"] not in DATA_TYPE_CLASSES], "FromModelica.") == expected


def test_cdl_rejects_bad_sample_period(fitted):
    _, book, _ = fitted
    with pytest.raises(ValueError, match="sample_period_s must be > 0"):
        rules_blocks(book, 0.0)


# ---------------------------------------------------------------------------------------------
# points: EDE and Brick
# ---------------------------------------------------------------------------------------------

#: BACnet object types (ASHRAE 135 clause 21, BACnetObjectType) and engineering units allowed here.
BACNET_ANALOG = {0: "analog-input", 1: "analog-output", 2: "analog-value"}
BACNET_UNIT = {"°C": 62, "m3/s": 85, "-": 95}  # degrees-celsius, cubic-meters-per-second, no-units


def test_ede_layout(fitted, ranges):
    _, book, specs = fitted
    text = to_ede(book, ranges)
    lines = text.splitlines()
    assert lines[0].startswith("#Engineering-Data-Exchange")
    head = dict(line.split(";", 1) for line in lines[1:6])
    assert (
        set(head)
        == {
            "PROJECT_NAME",
            "VERSION_OF_REFERENCEFILE",
            "TIMESTAMP_OF_LAST_CHANGE",
            "AUTHOR_OF_LAST_CHANGE",
            "VERSION_OF_LAYOUT",
        }
        and head["VERSION_OF_LAYOUT"] == "2.3"
    )
    assert lines[7] == (
        "# keyname;device obj.-instance;object-name;object-type;object-instance;description;"
        "present-value-default;min-present-value;max-present-value;settable;supports COV;"
        "hi-limit;low-limit;state-text-reference;unit-code;vendor-specific-address"
    )
    rows = pd.read_csv(
        io.StringIO("\n".join(lines[8:])),
        sep=";",
        header=None,
        names=list(EDE_HEADER),
        keep_default_na=False,
        dtype=str,
    )
    assert len(rows) == len(book.features) + 2 * len(ACTIONS)
    assert rows["keyname"].is_unique and not (rows[["object-type", "object-instance"]].duplicated().any())
    assert set(rows["object-type"].astype(int)) <= set(BACNET_ANALOG)
    assert set(rows["settable"]) <= {"Y", "N"}
    by_name = rows.set_index("object-name")
    for f in book.features:
        r = by_name.loc[book.identifiers[f]]
        assert int(r["unit-code"]) == BACNET_UNIT[split_unit(f)[1]]
        assert int(r["object-type"]) == (2 if f.startswith("outdoor_forecast_") else 0)
        assert float(r["min-present-value"]) == ranges[f][0] and float(r["max-present-value"]) == ranges[f][1]
    for a in ACTIONS:
        r = by_name.loc[OUTPUTS[a]]
        assert int(r["object-type"]) == (2 if a == "swt" else 1) and r["settable"] == "Y"
        assert (float(r["min-present-value"]), float(r["max-present-value"])) == (specs[a].low, specs[a].high)
        assert float(r["present-value-default"]) == book.rulesets[a].default
        assert by_name.loc[RULE_OUTPUTS[a], "settable"] == "N"


def test_write_bas_exports(fitted, tmp_path):
    _, book, _ = fitted
    paths = write_bas_exports(book, tmp_path)
    assert {k: p.name for k, p in paths.items()} == BAS_FILES
    again = write_bas_exports(book, tmp_path / "again")
    for role in BAS_FILES:  # deterministic
        assert paths[role].read_bytes() == again[role].read_bytes(), role


@pytest.mark.slow
def test_brick_model_validates(fitted, synthetic):
    brickschema = pytest.importorskip("brickschema")
    from rdflib import RDF, Namespace

    _, book, _ = fitted
    ttl = to_brick_turtle(book)
    g = brickschema.Graph(load_brick=True)  # the Brick version shipped in the wheel, no network
    g.parse(data=ttl, format="turtle")
    _, results, _ = g.validate()
    sh = Namespace("http://www.w3.org/ns/shacl#")
    ours = [
        (str(results.value(r, sh.focusNode)), str(results.value(r, sh.resultMessage)))
        for r in results.subjects(RDF.type, sh.ValidationResult)
        if str(results.value(r, sh.focusNode)).startswith(BUILDING_NS)
    ]
    assert ours == [], ours
    brick = Namespace("https://brickschema.org/schema/Brick#")
    bldg = Namespace(BUILDING_NS)
    assert (bldg.VAVLAB_SAT, RDF.type, brick.Supply_Air_Temperature_Sensor) in g
    assert (bldg.VAVLAB_SAT, brick.isPointOf, bldg.AHU_1) in g
    points = [p for p in rule_points(book) if not p.rule_number]
    for p in points:
        assert g.value(bldg[p.key], brick.hasUnit) is not None, p.key
        assert g.value(bldg[p.key], brick.isPointOf) is not None, p.key
    # every point's class is a Brick Point class (through the Brick class hierarchy)
    for p in points:
        cls = g.value(bldg[p.key], RDF.type)
        assert g.query(
            "ASK { ?c rdfs:subClassOf* brick:Point }",
            initBindings={"c": cls},
            initNs={"brick": brick, "rdfs": "http://www.w3.org/2000/01/rdf-schema#"},
        ).askAnswer, (p.key, cls)


@needs_shared
def test_rule_set_without_conditions(synthetic):
    """A constant teacher action gives one unconditional rule: a block with no inputs that still evaluates."""
    from sklearn.tree import DecisionTreeRegressor

    specs = action_specs(MIN_OA)
    feats = ["sat [°C]", "outdoor_forecast_2h [°C]"]
    x = synthetic[feats].to_numpy(np.float32)
    trees = {
        "swt": DecisionTreeRegressor(max_leaf_nodes=4, random_state=0).fit(x, synthetic["swt"]),
        "damper": DecisionTreeRegressor(max_depth=2).fit(x, np.full(len(x), 0.4)),
        "valve": DecisionTreeRegressor(max_depth=2).fit(x, np.full(len(x), 0.8)),
    }
    book = build_rulebook(trees, feats, specs)
    assert [len(book.rulesets[a].rules[0].conditions) for a in ("damper", "valve")] == [0, 0]
    vec = build_test_vectors(book)
    graphs = cdl_eval.read_cxf(to_cxf(rules_blocks(book)))
    assert graphs[BLOCK_NAMES["damper"]].inputs == {}
    core = cdl_eval.load_core(SHARED_CDL / "CXF-Core.jsonld")
    assert all(cdl_eval.cdl_class(t) in core for g in graphs.values() for t in g.instances.values())
    _check_cdl(
        graphs,
        book,
        {f: vec[book.identifiers[f]].to_numpy(float) for f in feats},
        {c: vec[c].to_numpy() for c in vec.columns},
    )
    assert set(vec["damper_rule"]) == {1} and set(vec["valve"]) == {0.8}
