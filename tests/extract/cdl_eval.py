"""Readers and an evaluator for CDL block graphs, independent of vavlab's exporter.

- :func:`read_cxf`: a CXF (JSON-LD) document -> :class:`Graph` through rdflib (S231 vocabulary only);
- :func:`read_modelica`: the CDL subset of Modelica (parameter declarations, component
  declarations with ``final`` modifiers, ``connect`` equations) -> :class:`Graph`;
- :func:`load_core`: the elementary blocks of ``CXF-Core.jsonld`` (connectors with their types,
  parameters);
- :func:`evaluate`: one evaluation at a sample instant of the blocks used by vavlab, with the
  semantics of their CDL documentation (``Reals.GreaterThreshold`` with ``h = 0``: ``y = u > t``;
  ``Reals.Switch``: ``y = u1`` if ``u2`` else ``u3``; ``Discrete.ZeroOrderHold`` at a sample
  instant: ``y = u``; ``Conversions.RealToInteger``: ``y = integer(floor(u + 0.5))``...),
  vectorised over numpy arrays.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

S231 = "http://data.ashrae.org/S231#"
CDL = "Buildings.Controls.OBC.CDL."
QUDT = "http://qudt.org/schema/qudt/"


@dataclass
class Graph:
    """A composite block: connectors (kind, unit), parameters, instances (type, bindings), connections."""

    name: str
    inputs: dict[str, dict] = field(default_factory=dict)
    outputs: dict[str, dict] = field(default_factory=dict)
    parameters: dict[str, float] = field(default_factory=dict)
    instances: dict[str, str] = field(default_factory=dict)  # name -> CDL class (without the prefix)
    bindings: dict[tuple[str, str], object] = field(default_factory=dict)  # (instance, parameter) -> value
    connections: set[tuple[str, str]] = field(default_factory=set)


# ---------------------------------------------------------------------------------------------
# CXF-Core
# ---------------------------------------------------------------------------------------------


def load_core(path: str | Path) -> dict[str, dict]:
    """Elementary blocks of CXF-Core: class (``Reals.Switch``) -> {"inputs": {name: kind}, "outputs": ...,
    "parameters": set}."""
    doc = json.loads(Path(path).read_text(encoding="utf-8"))
    nodes = {n["@id"]: n for n in doc["@graph"]}

    def ids(node: dict, key: str) -> list[str]:
        v = node.get(key, [])
        return [x["@id"] for x in (v if isinstance(v, list) else [v])]

    out = {}
    for n in doc["@graph"]:
        if n.get("@type") != "S231:ElementaryBlock":
            continue
        cls = n["@id"].split("#", 1)[1].removeprefix(CDL)
        entry = {"inputs": {}, "outputs": {}, "parameters": set()}
        for key, slot in (("S231:hasInput", "inputs"), ("S231:hasOutput", "outputs")):
            for i in ids(n, key):
                entry[slot][nodes[i]["S231:label"]] = nodes[i]["@type"].removeprefix("S231:")
        for i in ids(n, "S231:hasParameter"):
            entry["parameters"].add(nodes[i]["S231:label"])
        out[cls] = entry
    return out


# ---------------------------------------------------------------------------------------------
# CXF (JSON-LD) through rdflib
# ---------------------------------------------------------------------------------------------


def read_cxf(text: str) -> dict[str, Graph]:
    """Composite blocks of a CXF document (``S231:Block`` nodes), by label."""
    from rdflib import RDF, Literal, Namespace
    from rdflib import Graph as RDFGraph

    s = Namespace(S231)
    qudt = Namespace(QUDT)
    g = RDFGraph()
    g.parse(data=text, format="json-ld")

    def local(node, base: str) -> str:
        text = str(node)
        if not text.startswith(base + "."):
            raise ValueError(f"{text} is not inside {base}")
        return text[len(base) + 1 :]

    out = {}
    for blk in g.subjects(RDF.type, s.Block):
        base = str(blk)
        gr = Graph(str(g.value(blk, s.label)))
        for pred, slot in ((s.hasInput, gr.inputs), (s.hasOutput, gr.outputs)):
            for c in g.objects(blk, pred):
                unit = g.value(c, qudt.hasUnit)
                disp = g.value(c, s.hasDisplayUnit)
                slot[local(c, base)] = {
                    "kind": str(g.value(c, RDF.type)).removeprefix(S231),
                    "unit": str(unit).rsplit("#", 1)[-1] if unit else None,
                    "display": str(disp).rsplit("#", 1)[-1] if disp else None,
                }
        for p in g.objects(blk, s.hasParameter):
            gr.parameters[local(p, base)] = float(g.value(p, s.value).toPython())
        for inst in g.objects(blk, s.containsBlock):
            name = local(inst, base)
            types = [str(t) for t in g.objects(inst, RDF.type)]
            if len(types) != 1:
                raise ValueError(f"instance {name} has types {types}")
            gr.instances[name] = types[0]
            for sub in g.objects(inst, s.hasInstance):
                v = g.value(sub, s.value)
                if v is not None:
                    gr.bindings[(name, local(sub, base).split(".", 1)[1])] = (
                        v.toPython() if isinstance(v, Literal) else str(v)
                    )
        for a, _, b in g.triples((None, s.isConnectedTo, None)):
            if str(a).startswith(base + ".") and str(b).startswith(base + "."):
                gr.connections.add((local(a, base), local(b, base)))
        out[gr.name] = gr
    return out


def cdl_class(iri: str) -> str | None:
    """``Reals.Switch`` for an instance type IRI in the S231 namespace (None otherwise)."""
    if iri.startswith(S231 + CDL):
        return iri[len(S231 + CDL) :]
    return None


# ---------------------------------------------------------------------------------------------
# Modelica (CDL subset)
# ---------------------------------------------------------------------------------------------

_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
_BLOCK = re.compile(r"\bblock\s+(\w+)\b(.*?)\bend\s+\1\s*;", re.DOTALL)
_PARAM = re.compile(
    r"^parameter\s+Real\s+(\w+)\s*(\((?P<mods>[^)]*)\))?\s*=\s*(?P<value>[-+0-9.eE]+)\s*(\"(?:[^\"\\]|\\.)*\")?"
    r"\s*(annotation\s*\(.*\))?$",
    re.DOTALL,
)
_COMP = re.compile(
    r"^Buildings\.Controls\.OBC\.CDL\.(?P<cls>[\w.]+)\s+(?P<name>\w+)\s*(\((?P<mods>.*?)\))?\s*"
    r"(\"(?:[^\"\\]|\\.)*\")?\s*(annotation\s*\(.*\))?$",
    re.DOTALL,
)
_CONNECT = re.compile(r"^connect\s*\(\s*([\w.]+)\s*,\s*([\w.]+)\s*\)\s*(annotation\s*\(.*\))?$", re.DOTALL)


def _statements(body: str) -> list[str]:
    """Split on top-level ``;`` (outside strings and parentheses)."""
    out, depth, cur, in_str, i = [], 0, [], False, 0
    while i < len(body):
        ch = body[i]
        if in_str:
            cur.append(ch)
            if ch == "\\":
                cur.append(body[i + 1])
                i += 1
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
            cur.append(ch)
        elif ch in "({":
            depth += 1
            cur.append(ch)
        elif ch in ")}":
            depth -= 1
            cur.append(ch)
        elif ch == ";" and depth == 0:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
        i += 1
    if "".join(cur).strip():
        out.append("".join(cur).strip())
    return out


def _mods(text: str | None) -> dict[str, str]:
    out = {}
    for part in (text or "").split(","):
        part = part.strip()
        if not part:
            continue
        part = part.removeprefix("final ").strip()
        key, _, value = part.partition("=")
        out[key.strip()] = value.strip().strip('"')
    return out


def _literal(text: str):
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def read_modelica(src: str) -> dict[str, Graph]:
    """Composite blocks of Modelica CDL source, by name."""
    src = _COMMENT.sub("", src)
    out = {}
    for m in _BLOCK.finditer(src):
        name, body = m.group(1), m.group(2)
        decl, _, eqs = body.partition("equation")
        gr = Graph(name)
        stmts = _statements(decl)
        for st in stmts:
            st = st.strip()
            if st.startswith('"'):  # the class description string before the first declaration
                st = st[st.index('"', 1) + 1 :].strip()
            if not st or st.startswith("annotation"):
                continue
            pm = _PARAM.match(st)
            if pm:
                gr.parameters[pm.group(1)] = float(pm.group("value"))
                continue
            cm = _COMP.match(st)
            if not cm:
                raise ValueError(f"block {name}: cannot read declaration {st[:80]!r}")
            cls, inst, mods = cm.group("cls"), cm.group("name"), _mods(cm.group("mods"))
            if cls.startswith("Interfaces."):
                kind = cls.removeprefix("Interfaces.")
                slot = gr.inputs if kind.endswith("Input") else gr.outputs
                slot[inst] = {"kind": kind, "unit": mods.get("unit"), "display": mods.get("displayUnit")}
            else:
                gr.instances[inst] = cls
                for k, v in mods.items():
                    gr.bindings[(inst, k)] = _literal(v)
        for st in _statements(eqs):
            if not st or st.startswith("annotation"):
                continue
            cm = _CONNECT.match(st)
            if not cm:
                raise ValueError(f"block {name}: not a connect equation: {st[:80]!r}")
            gr.connections.add((cm.group(1), cm.group(2)))
        out[name] = gr
    return out


# ---------------------------------------------------------------------------------------------
# Evaluation at a sample instant
# ---------------------------------------------------------------------------------------------


def evaluate(gr: Graph, inputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Outputs of composite ``gr`` (instance types as CDL classes, e.g. ``Reals.Switch``) for arrays of inputs."""
    source = {}
    for a, b in gr.connections:
        if b in source:
            raise ValueError(f"{b} is connected twice")
        source[b] = a
    n = len(next(iter(inputs.values())))
    cache: dict[str, np.ndarray] = {}

    def param(inst: str, name: str):
        v = gr.bindings[(inst, name)]
        return gr.parameters[v] if isinstance(v, str) else v

    def signal(ref: str) -> np.ndarray:
        if ref in cache:
            return cache[ref]
        if ref in gr.inputs:
            val = np.asarray(inputs[ref])
        elif ref in gr.outputs:
            val = signal(source[ref])
        else:
            inst, port = ref.split(".", 1)
            if port != "y":
                val = signal(source[ref])
            else:
                cls = gr.instances[inst]

                def u(p: str) -> np.ndarray:
                    return signal(source[f"{inst}.{p}"])

                if cls == "Reals.GreaterThreshold":
                    if param(inst, "h") != 0:
                        raise NotImplementedError("hysteresis needs state; vavlab uses h = 0")
                    val = u("u") > param(inst, "t")
                elif cls == "Logical.Not":
                    val = ~u("u")
                elif cls == "Logical.And":
                    val = u("u1") & u("u2")
                elif cls in ("Logical.Sources.Constant", "Reals.Sources.Constant"):
                    val = np.full(n, param(inst, "k"))
                elif cls == "Reals.Switch":
                    val = np.where(u("u2"), u("u1"), u("u3"))
                elif cls == "Discrete.ZeroOrderHold":
                    if not param(inst, "samplePeriod") > 0:
                        raise ValueError("samplePeriod must be > 0")
                    val = u("u")
                elif cls == "Conversions.RealToInteger":
                    x = u("u")
                    val = np.where(x > 0, np.floor(x + 0.5), np.ceil(x - 0.5)).astype(int)
                else:
                    raise NotImplementedError(cls)
        cache[ref] = val
        return val

    return {name: signal(name) for name in gr.outputs}
