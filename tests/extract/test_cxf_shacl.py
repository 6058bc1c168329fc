"""``rules.cxf.jsonld`` of a real extraction conforms to the ASHRAE 231P SHACL shapes.

The independent reference is the 231P vocabulary with its SHACL shapes
(``../shared/cdl/s231ClassesProperties.ttl``, from modelica-json), checked with pyshacl. The
loader is checked on modelica-json's own ``CustomPWithLimiter.jsonld``, which misses
``S231:isOfDataType`` on its three connectors: exactly those three violations must come out.

The loader: the shapes file is both the shapes graph and the vocabulary mixed into the data
graph (its ``rdfs:subClassOf`` links give the connector shapes their implicit class targets);
RDFS inference applies the vocabulary's domains and ranges (``S231:isOfDataType`` ranges over
``S231:DataType``); the QUDT units (``unit:...``) the document names are typed ``qudt:Unit``,
as they are in the QUDT vocabulary (not shipped here), so the shapes' ``sh:class qudt:Unit``
on ``S231:hasDisplayUnit`` are satisfiable.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest
from rdflib import RDF, Graph, Namespace, URIRef

from shared_testutils import SHARED, require_file

pyshacl = pytest.importorskip("pyshacl")

S231 = Namespace("http://data.ashrae.org/S231#")
SH = Namespace("http://www.w3.org/ns/shacl#")
QUDT = Namespace("http://qudt.org/schema/qudt/")
UNIT_NS = "http://qudt.org/vocab/unit#"
SHARED_CDL = SHARED / "cdl"


@pytest.fixture(scope="module")
def shapes() -> Graph:
    path = require_file(SHARED_CDL / "s231ClassesProperties.ttl", "the ASHRAE 231P SHACL shapes")
    return Graph().parse(path, format="turtle")


def validate(text: str, shapes: Graph) -> tuple[bool, Counter, str]:
    """(conforms, Counter of (shape, path, constraint component, focus node), report text)."""
    data = Graph().parse(data=text, format="json-ld")
    for node in set(data.objects()):
        if isinstance(node, URIRef) and str(node).startswith(UNIT_NS):
            data.add((node, RDF.type, QUDT.Unit))
    data += shapes
    conforms, results, report = pyshacl.validate(data, shacl_graph=shapes, inference="rdfs")
    found: Counter = Counter()
    for r in results.subjects(RDF.type, SH.ValidationResult):
        source = results.value(r, SH.sourceShape)
        owners = sorted(str(s).removeprefix(str(S231)) for s in shapes.subjects(SH.property, source))
        found[
            (
                "/".join(owners) or str(source),
                str(results.value(r, SH.resultPath)).removeprefix(str(S231)),
                str(results.value(r, SH.sourceConstraintComponent)).removeprefix(str(SH)),
                str(results.value(r, SH.focusNode)),
            )
        ] += 1
    return conforms, found, report


def _exported(extracted) -> str:
    _, out = extracted
    return (Path(out) / "rules.cxf.jsonld").read_text(encoding="utf-8")


def test_exported_cxf_conforms(extracted, shapes):
    conforms, found, report = validate(_exported(extracted), shapes)
    assert conforms, f"rules.cxf.jsonld violates the 231P shapes:\n{report}"
    assert not found


@pytest.fixture(scope="module")
def g36_cxf(synthetic) -> str:
    """The CXF of a rule book of the ``"g36"`` action set (SAT, chilled-water and zone offsets [K]),
    fitted on the synthetic decisions with offsets made from the outdoor temperature."""
    import numpy as np

    from vavlab.extract import action_specs, build_rulebook, fit_trees
    from vavlab.extract.cdl import rules_blocks, to_cxf

    d = synthetic.drop(columns=["swt", "damper", "valve"]).copy()
    tout = d["outdoor_drybulb [°C]"].to_numpy()
    d["sat_offset"] = np.where(tout > 27.0, 1.5, -0.5)
    d["chw_offset"] = np.where(tout > 25.0, -2.0, 1.0)
    d["zone_offset"] = np.where(tout > 29.0, 0.5, 0.0)
    specs = action_specs(actions="g36")
    fits = fit_trees(d, specs, seed=0, depths=(2, 3), leaf_counts=(2, 4))
    book = build_rulebook({a: f.tree for a, f in fits.items()}, fits["sat_offset"].features, specs)
    assert all(len(rs.rules) >= 2 for rs in book.rulesets.values())  # every offset has conditions to export
    return to_cxf(rules_blocks(book))


def test_g36_rule_book_cxf_conforms(g36_cxf, shapes):
    conforms, found, report = validate(g36_cxf, shapes)
    assert conforms, f"the g36 rule book's CXF violates the 231P shapes:\n{report}"
    assert not found
    ids = {n["@id"] for n in json.loads(g36_cxf)["@graph"]}
    for name in ("SupplyAirTemperatureSetpointOffset", "ChilledWaterSetpointOffset", "ZoneCoolingSetpointOffset"):
        assert f"vl:VavlabRules.{name}" in ids, name
    # the offsets are temperature differences: kelvin, no degC display unit, no 273.15 shift
    doc = json.loads(g36_cxf)["@graph"]
    out = next(n for n in doc if n["@id"] == "vl:VavlabRules.SupplyAirTemperatureSetpointOffset.SAT_SETPOINT_OFFSET")
    assert out["qudt:hasUnit"] == {"@id": "unit:K"} and "S231:hasDisplayUnit" not in out


def test_every_connector_has_its_data_type(extracted):
    """Boolean connectors too (the shapes have none for them): the data type of the connector class."""
    g = Graph().parse(data=_exported(extracted), format="json-ld")
    connectors = set(g.objects(None, S231.hasInput)) | set(g.objects(None, S231.hasOutput))
    assert connectors
    kinds = Counter()
    for c in connectors:
        kind = str(g.value(c, RDF.type)).removeprefix(str(S231))
        base = kind.removesuffix("Input").removesuffix("Output")
        assert list(g.objects(c, S231.isOfDataType)) == [S231[base]], (c, kind)
        kinds[base] += 1
    assert kinds["Real"] > 0 and kinds["Boolean"] > 0 and kinds["Integer"] > 0


def test_a_dropped_data_type_is_a_violation(extracted, shapes):
    """The check can fail: without its data type, one connector gives one minCount violation."""
    doc = json.loads(_exported(extracted))
    node = next(n for n in doc["@graph"] if n.get("@type") == "S231:IntegerOutput")
    del node["S231:isOfDataType"]
    conforms, found, _ = validate(json.dumps(doc), shapes)
    focus = node["@id"].replace("vl:", "urn:vavlab:rules#", 1)
    assert not conforms
    assert found == Counter({("IntegerOutput", "isOfDataType", "MinCountConstraintComponent", focus): 1})


def test_modelica_json_reference_misses_three_data_types(shapes):
    """modelica-json's CustomPWithLimiter: exactly the three connectors without S231:isOfDataType."""
    ref = require_file(SHARED_CDL / "CustomPWithLimiter.jsonld", "modelica-json's CXF reference")
    conforms, found, report = validate(ref.read_text(encoding="utf-8"), shapes)
    ex = "http://example.org#FromModelica.CustomPWithLimiter."
    expected = Counter(
        {
            (shape, "isOfDataType", "MinCountConstraintComponent", ex + name): 1
            for shape, name in (("RealInput", "e"), ("RealInput", "yMax"), ("RealOutput", "y"))
        }
    )
    assert not conforms
    assert found == expected, report
