"""Rule object model: numbered IF-THEN rules per action, built from regression trees.

A :class:`RuleBook` holds one :class:`RuleSet` per supervisory action (``swt``, ``damper``,
``valve``, paper §3.1.2, and ``zone_offset`` for an extended-action model; ``sat_offset``,
``chw_offset``, ``zone_offset`` for a model of the ``"g36"`` action set, offsets of Guideline 36's
set points). Every root-to-leaf path of a fitted tree is one :class:`Rule`: the
conjunction of the split :class:`Condition` s met on the way (``feature <= threshold`` for the
left branch, ``feature > threshold`` for the right one), and the leaf's value — the mean of
the teacher's actions in that leaf — clamped to the actuator range (:class:`ActionSpec`).
Rules are numbered 1…n in depth-first order, left branch first (the order in which
:func:`sklearn.tree.plot_tree` draws the leaves, so the numbers match the tree figure).
The leaves of a tree partition the input space, so exactly one rule fires for any finite
input; rule 0 (the set's ``default``, the clamped mean of all training actions) applies only
to inputs with a missing (NaN) feature.

Thresholds are stored as float32 values: the observation vector is float32, and sklearn
compares float32 inputs against float64 midpoints, so the largest float32 not above the
midpoint gives the identical branch for every float32 input and can be written exactly as an
IEC 61131-3 REAL literal.

:func:`load_rules` reads the JSON form (schema ``vavlab.rules/1``) with full validation;
exports to Markdown, Python and Structured Text are in :mod:`vavlab.extract.export`.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vavlab.control.hybrid import ACTION_SETS, EXTENDED_ACTION_NAMES, G36_ACTION_NAMES, SupervisoryActionSpace
from vavlab.errors import ConfigError, InputError, InputFileError
from vavlab.extract.features import TABLE3_NAME, identifiers, split_unit

SCHEMA = "vavlab.rules/1"
#: The paper's three actions (every rule book has them).
ACTIONS = ("swt", "damper", "valve")
ACTION_UNITS = {
    "swt": "°C",
    "damper": "-",
    "valve": "-",
    "zone_offset": "K",
    "sat_offset": "K",
    "chw_offset": "K",
}
ACTION_LABELS = {
    "swt": "SWT",
    "damper": "economizer damper",
    "valve": "cooling valve",
    "zone_offset": "zone cooling-setpoint offset",
    "sat_offset": "SAT setpoint offset",
    "chw_offset": "chilled-water setpoint offset",
}


def actions_of(columns) -> tuple[str, ...]:
    """The actions a decision table (or a set of tree / rule-set names) holds, in array order:
    the ``"g36"`` set's three offsets where ``sat_offset`` is present (a model supervising
    Guideline 36), else the paper's three, and ``zone_offset`` where present (an extended-action
    model)."""
    present = set(columns)
    if "sat_offset" in present:
        return G36_ACTION_NAMES
    return EXTENDED_ACTION_NAMES if "zone_offset" in present else ACTIONS


def action_set_of(columns) -> str:
    """The name of the action set (:data:`vavlab.control.hybrid.ACTION_SETS`) of :func:`actions_of`."""
    acts = actions_of(columns)
    return next(name for name, names in ACTION_SETS.items() if names == acts)


OPERATORS = ("<=", ">")
_IDENT = re.compile(r"^[A-Z_][A-Z0-9_]*$")


class RulesFileError(InputError):
    """A rules file (or dict) that does not follow the ``vavlab.rules/1`` schema."""


@dataclass(frozen=True)
class ActionSpec:
    """Range and resolution of one supervisory action.

    Attributes
    ----------
    low, high : float
        Actuator range (SWT 4–15 °C; damper min-OA position–1; valve 0–1).
    step : float or None
        Resolution (valve: 0.1, as the hybrid controller applies it); None = continuous.
    """

    low: float
    high: float
    step: float | None = None

    def clamp(self, value: float | np.ndarray) -> float | np.ndarray:
        """``value`` limited to ``[low, high]`` and rounded to ``step`` (valve)."""
        v = np.clip(np.asarray(value, dtype=float), self.low, self.high)
        if self.step is not None:
            # round(…, 12) drops the binary residue of k × 0.1 (0.6000000000000001 -> 0.6)
            v = np.clip(np.round(np.round(v / self.step) * self.step, 12), self.low, self.high)
        return float(v) if v.ndim == 0 else v


def action_specs(min_oa_damper: float = 0.0, *, actions: str = "paper") -> dict[str, ActionSpec]:
    """The action ranges for a damper lower bound [-]: the paper's three (Table 2) or, with
    ``actions="extended"``, also the zone cooling-setpoint offset (−1 to +1 K); with
    ``actions="g36"`` the three offsets of Guideline 36's set points (SAT ±2 K, chilled water
    ±3 K, zone ±1 K; the damper bound does not apply).

    From the one :class:`~vavlab.control.hybrid.SupervisoryActionSpace`.
    """
    if not 0.0 <= min_oa_damper <= 1.0:
        raise ConfigError(f"min_oa_damper must be in [0, 1], got {min_oa_damper}")
    space = SupervisoryActionSpace(min_oa_damper=float(min_oa_damper), actions=actions)
    return {name: ActionSpec(float(low), float(high), step) for name, (low, high, step) in space.bounds().items()}


def float32_floor(value: float) -> float:
    """Largest float32 not above ``value`` (as a Python float)."""
    f = np.float32(value)
    if float(f) > value:
        f = np.nextafter(f, np.float32(-np.inf), dtype=np.float32)
    return float(f)


@dataclass(frozen=True)
class Condition:
    """``feature op threshold`` with op ``"<="`` or ``">"``; ``unit`` for display."""

    feature: str
    op: str
    threshold: float
    unit: str = ""

    def holds(self, x: float | np.ndarray) -> bool | np.ndarray:
        return x <= self.threshold if self.op == "<=" else x > self.threshold


@dataclass(frozen=True)
class Rule:
    """Rule ``number``: IF all ``conditions`` THEN set the action to ``value``."""

    number: int
    conditions: tuple[Condition, ...]
    value: float
    n_samples: int = 0

    def matches(self, features: Mapping[str, float]) -> bool:
        return all(bool(c.holds(features[c.feature])) for c in self.conditions)


@dataclass(frozen=True)
class RuleSet:
    """The numbered rules of one action."""

    action: str
    spec: ActionSpec
    rules: tuple[Rule, ...]
    default: float

    def evaluate(self, features: Mapping[str, float]) -> tuple[float, int]:
        """(action value, rule number) for one feature dict; rule 0 = default (NaN input)."""
        for rule in self.rules:
            if rule.matches(features):
                return rule.value, rule.number
        return self.default, 0

    def predict(self, columns: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`evaluate` over arrays of equal length (values, rule numbers)."""
        n = len(next(iter(columns.values())))
        values = np.full(n, self.default)
        numbers = np.zeros(n, dtype=int)
        free = np.ones(n, dtype=bool)
        for rule in self.rules:
            hit = free.copy()
            for c in rule.conditions:
                hit &= c.holds(np.asarray(columns[c.feature], dtype=float))
            values[hit] = rule.value
            numbers[hit] = rule.number
            free &= ~hit
        return values, numbers

    @property
    def features_used(self) -> list[str]:
        return sorted({c.feature for r in self.rules for c in r.conditions})


@dataclass(frozen=True)
class RuleBook:
    """The three rule sets applied together, with their input features.

    Attributes
    ----------
    features : tuple of str
        Input feature names (Table 3 names with units).
    identifiers : dict
        Feature name -> Python/Structured Text identifier.
    rulesets : dict
        Action name (``swt``, ``damper``, ``valve``) -> :class:`RuleSet`.
    metadata : dict
        Provenance (source folder, tree sizes, metrics...), free form.
    """

    features: tuple[str, ...]
    identifiers: dict[str, str]
    rulesets: dict[str, RuleSet]
    metadata: dict[str, Any] = field(default_factory=dict)

    def decide(self, features: Mapping[str, float]) -> dict[str, float | int]:
        """Actions and fired rule numbers: ``{"swt": ..., "swt_rule": ..., ...}``."""
        missing = [f for f in self.features if f not in features]
        if missing:
            raise KeyError(f"feature values missing for {missing}")
        out: dict[str, float | int] = {}
        for action, rs in self.rulesets.items():
            out[action], out[f"{action}_rule"] = rs.evaluate(features)
        return out

    def predict(self, columns: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Vectorised :meth:`decide` (arrays per action and per ``<action>_rule``)."""
        out: dict[str, np.ndarray] = {}
        for action, rs in self.rulesets.items():
            out[action], out[f"{action}_rule"] = rs.predict(columns)
        return out

    @property
    def n_rules(self) -> dict[str, int]:
        return {a: len(rs.rules) for a, rs in self.rulesets.items()}

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (schema ``vavlab.rules/1``)."""
        return {
            "schema": SCHEMA,
            "features": [
                {"name": f, "identifier": self.identifiers[f], "unit": split_unit(f)[1]} for f in self.features
            ],
            "actions": {
                a: {
                    "unit": ACTION_UNITS[a],
                    "range": [rs.spec.low, rs.spec.high],
                    "step": rs.spec.step,
                    "default": rs.default,
                    "rules": [
                        {
                            "number": r.number,
                            "value": r.value,
                            "n_samples": r.n_samples,
                            "conditions": [
                                {"feature": c.feature, "op": c.op, "threshold": c.threshold, "unit": c.unit}
                                for c in r.conditions
                            ],
                        }
                        for r in rs.rules
                    ],
                }
                for a, rs in self.rulesets.items()
            },
            "metadata": self.metadata,
        }


def ruleset_from_tree(tree: Any, feature_names: Sequence[str], action: str, spec: ActionSpec) -> RuleSet:
    """One rule per root-to-leaf path of a fitted sklearn regression tree.

    Parameters
    ----------
    tree : sklearn.tree.DecisionTreeRegressor
        Fitted on columns ``feature_names`` (single output).
    feature_names : sequence of str
    action : str
    spec : ActionSpec
        Clamping of the leaf values.
    """
    t = tree.tree_
    if t.n_outputs != 1:
        raise InputError(f"tree has {t.n_outputs} outputs; one tree per action is expected")
    rules: list[Rule] = []

    def walk(node: int, path: list[Condition]) -> None:
        left, right = t.children_left[node], t.children_right[node]
        if left == right:  # leaf
            rules.append(
                Rule(
                    len(rules) + 1, _tighten(path), float(spec.clamp(t.value[node][0][0])), int(t.n_node_samples[node])
                )
            )
            return
        name = feature_names[t.feature[node]]
        thr = float32_floor(float(t.threshold[node]))
        unit = split_unit(name)[1]
        walk(left, path + [Condition(name, "<=", thr, unit)])
        walk(right, path + [Condition(name, ">", thr, unit)])

    walk(0, [])
    return RuleSet(action, spec, tuple(rules), float(spec.clamp(t.value[0][0][0])))


def _tighten(path: list[Condition]) -> tuple[Condition, ...]:
    """Keep the tightest bound per (feature, operator), in order of first appearance."""
    best: dict[tuple[str, str], Condition] = {}
    for c in path:
        key = (c.feature, c.op)
        old = best.get(key)
        if old is None or (c.threshold < old.threshold if c.op == "<=" else c.threshold > old.threshold):
            best[key] = c
    order = list(dict.fromkeys((c.feature, c.op) for c in path))
    return tuple(best[k] for k in order)


def build_rulebook(
    trees: Mapping[str, Any],
    feature_names: Sequence[str],
    specs: Mapping[str, ActionSpec],
    metadata: Mapping[str, Any] | None = None,
    *,
    tree_features: Mapping[str, Sequence[str]] | None = None,
) -> RuleBook:
    """A :class:`RuleBook` from one fitted tree per action.

    ``feature_names`` are the book's inputs; each tree was fitted on ``tree_features[action]``
    (a subset, in that column order; default all of ``feature_names``).
    """
    names = tuple(feature_names)
    acts = actions_of(trees)
    cols = {a: tuple(tree_features[a]) if tree_features and a in tree_features else names for a in acts}
    for a, c in cols.items():
        if not set(c) <= set(names):
            raise InputError(f"{a}: tree features {sorted(set(c) - set(names))} are not among the book's features")
    sets = {a: ruleset_from_tree(trees[a], cols[a], a, specs[a]) for a in acts}
    return RuleBook(names, identifiers(names), sets, dict(metadata or {}))


# ---------------------------------------------------------------------------------------------
# JSON: save, load, validate
# ---------------------------------------------------------------------------------------------


def save_rules(book: RuleBook, path: str | Path) -> Path:
    """Write ``book`` as JSON (atomic)."""
    from vavlab.io.results import write_json_atomic

    return write_json_atomic(path, book.to_dict())


def load_rules(path: str | Path) -> RuleBook:
    """Read and validate a rules JSON file.

    Raises
    ------
    FileNotFoundError
        No such file.
    RulesFileError
        Not JSON, wrong schema version, unknown feature, malformed rule (the message names the
        problem and the fix).
    """
    p = Path(path)
    if p.is_dir():
        p = p / "rules.json"
    if not p.is_file():
        raise InputFileError(f"rules file {p} not found. Fix: give the rules.json written by `vavlab extract`")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise RulesFileError(
            f"rules file {p} is not valid JSON ({exc}). Fix: re-export it with `vavlab extract`"
        ) from exc
    return rules_from_dict(data, source=str(p))


def _fail(source: str, problem: str, fix: str) -> RulesFileError:
    return RulesFileError(f"rules file {source}: {problem}. Fix: {fix}")


def _number(value: Any, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _fail(source, f"{where} is {value!r}, not a finite number", f"write a number for {where}")
    return float(value)


def rules_from_dict(data: Any, source: str = "<dict>") -> RuleBook:
    """Validate the JSON form of a rule book and build it (see :func:`load_rules`)."""
    if not isinstance(data, dict):
        raise _fail(
            source,
            f"top level is a {type(data).__name__}, not an object",
            "write a JSON object with 'schema', 'features' and 'actions'",
        )
    schema = data.get("schema")
    if schema != SCHEMA:
        raise _fail(
            source,
            f"schema is {schema!r}, this vavlab reads {SCHEMA!r}",
            f'set "schema": "{SCHEMA}" if the content follows it, or re-export the rules with '
            "this vavlab's `vavlab extract`",
        )
    feats = data.get("features")
    if not isinstance(feats, list) or not feats:
        raise _fail(
            source,
            "'features' is missing or not a non-empty list",
            'list the inputs as {"name", "identifier", "unit"} objects',
        )
    names: list[str] = []
    idents: dict[str, str] = {}
    for i, f in enumerate(feats):
        if not isinstance(f, dict) or not isinstance(f.get("name"), str):
            raise _fail(source, f"features[{i}] has no 'name' string", "give every feature a 'name'")
        name = f["name"]
        if not TABLE3_NAME.match(name):
            raise _fail(
                source,
                f"unknown feature '{name}' (not a Table 3 observation name)",
                "use a name of vavlab.env.observation.observation_names(design), e.g. 'sat [°C]', "
                "'zat:Core_ZN [°C]', 'outdoor_forecast_2h [°C]'",
            )
        ident = f.get("identifier")
        if not isinstance(ident, str) or not _IDENT.match(ident):
            raise _fail(
                source,
                f"feature '{name}' has identifier {ident!r}, not an upper-case identifier",
                "use letters, digits and underscores (e.g. ZAT_CORE_ZN)",
            )
        if name in idents or ident in idents.values():
            raise _fail(source, f"feature '{name}' or identifier '{ident}' is declared twice", "declare each once")
        names.append(name)
        idents[name] = ident
    actions = data.get("actions")
    if not isinstance(actions, dict):
        raise _fail(source, "'actions' is missing or not an object", f"give an object with keys {list(ACTIONS)}")
    expected = actions_of(actions)
    unknown = sorted(set(actions) - set(expected))
    missing = [a for a in expected if a not in actions]
    if unknown or missing:
        sets_text = " or ".join(str(list(v)) for v in ACTION_SETS.values())
        raise _fail(
            source,
            f"actions {sorted(actions)} (unknown {unknown}, missing {missing})",
            f"give exactly the actions {sets_text}",
        )
    sets = {a: _ruleset_from_dict(a, actions[a], set(names), source) for a in expected}
    meta = data.get("metadata", {})
    return RuleBook(tuple(names), idents, sets, dict(meta) if isinstance(meta, dict) else {})


def _ruleset_from_dict(action: str, d: Any, names: set[str], source: str) -> RuleSet:
    where = f"action '{action}'"
    if not isinstance(d, dict):
        raise _fail(source, f"{where} is not an object", "give 'range', 'step', 'default' and 'rules'")
    rng = d.get("range")
    if not isinstance(rng, list) or len(rng) != 2:
        raise _fail(source, f"{where} 'range' is {rng!r}", "give [low, high]")
    low, high = (_number(v, source, f"{where} range") for v in rng)
    if not low <= high:
        raise _fail(source, f"{where} range [{low}, {high}] has low > high", "give [low, high] with low <= high")
    step = d.get("step")
    if step is not None:
        step = _number(step, source, f"{where} step")
        if step <= 0:
            raise _fail(source, f"{where} step {step} is not positive", "give a step > 0 or null")
    spec = ActionSpec(low, high, step)
    default = _number(d.get("default"), source, f"{where} default")
    raw = d.get("rules")
    if not isinstance(raw, list) or not raw:
        raise _fail(source, f"{where} has no 'rules' list", "give at least one rule")
    rules = []
    for k, r in enumerate(raw, start=1):
        rw = f"{where} rule {k}"
        if not isinstance(r, dict):
            raise _fail(source, f"{rw} is not an object", "give 'number', 'conditions' and 'value'")
        if r.get("number") != k:
            raise _fail(source, f"{rw} has number {r.get('number')!r}", "number the rules 1, 2, 3… in order")
        value = _number(r.get("value"), source, f"{rw} value")
        if not low - 1e-9 <= value <= high + 1e-9:
            raise _fail(
                source,
                f"{rw} value {value} is outside the range [{low}, {high}]",
                "clamp the value into the action range",
            )
        conds = r.get("conditions")
        if not isinstance(conds, list):
            raise _fail(source, f"{rw} 'conditions' is not a list", "give a list (empty = always)")
        parsed = []
        for c in conds:
            if not isinstance(c, dict):
                raise _fail(
                    source, f"{rw} has a condition that is not an object", 'give {"feature", "op", "threshold"}'
                )
            feat = c.get("feature")
            if feat not in names:
                raise _fail(
                    source,
                    f"{rw} uses unknown feature {feat!r} (not in 'features')",
                    "declare it in 'features' or use one of the declared features",
                )
            if c.get("op") not in OPERATORS:
                raise _fail(source, f"{rw} has operator {c.get('op')!r}", f"use one of {list(OPERATORS)}")
            thr = _number(c.get("threshold"), source, f"{rw} threshold")
            parsed.append(Condition(feat, c["op"], thr, str(c.get("unit", split_unit(feat)[1]))))
        n = r.get("n_samples", 0)
        rules.append(Rule(k, tuple(parsed), value, int(n) if isinstance(n, int) else 0))
    return RuleSet(action, spec, tuple(rules), default)
