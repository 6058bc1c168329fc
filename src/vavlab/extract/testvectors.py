"""Test vectors of a rule book: input states -> expected outputs and fired rules (``rules_testvectors.csv``).

One file checks every port of the rules (``rules.py``, the Structured Text, the CXF/CDL blocks)
and serves as the functional test at commissioning: feed each row's inputs, compare the outputs.
Built from the :class:`~vavlab.extract.rules.RuleBook` alone, for every action:

- ``rule``: one state inside each rule's region (every rule of every action fires at least once);
- ``at_threshold`` / ``above_threshold``: for every distinct threshold ``t`` of a feature, a state
  with the feature at ``t`` (the ``<=`` side) and at the next float32 above ``t`` (the ``>``
  side), the other inputs from a rule that tests that threshold;
- ``missing``: a state with the feature of the tree's root split missing (empty cell = NaN;
  CDL: its ``_AVA`` input false), so the action's rule 0 fires; and one with every input missing.

Values are float32 (the observation vector is float32) written in shortest round-trip form.
The expected outputs are :meth:`RuleBook.decide` of each state.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd

from vavlab.errors import InputError
from vavlab.extract.features import split_unit
from vavlab.extract.rules import Rule, RuleBook

#: Value of a feature that no rule tests when its training range is unknown, by unit (22 °C,
#: 1 m3/s, half open, 6 h).
NOMINAL = {"°C": 22.0, "m3/s": 1.0, "-": 0.5, "h": 6.0}


def next_float32(value: float) -> float:
    """The next float32 above ``value`` (``value`` itself a float32)."""
    return float(np.nextafter(np.float32(value), np.float32(np.inf), dtype=np.float32))


def previous_float32(value: float) -> float:
    """The next float32 below ``value``."""
    return float(np.nextafter(np.float32(value), np.float32(-np.inf), dtype=np.float32))


def _nominal(book: RuleBook, feature: str, ranges: Mapping[str, tuple[float, float]] | None = None) -> float:
    """A value for an unconstrained feature: the median of its thresholds in ``book``, else the middle
    of its training range (``ranges``), else :data:`NOMINAL` (float32)."""
    thr = sorted(
        c.threshold for rs in book.rulesets.values() for r in rs.rules for c in r.conditions if c.feature == feature
    )
    if thr:
        return float(np.float32(thr[len(thr) // 2]))
    if ranges and feature in ranges:
        lo, hi = ranges[feature]
        return float(np.float32(0.5 * (lo + hi)))
    return float(np.float32(NOMINAL.get(split_unit(feature)[1], 0.0)))


def witness(book: RuleBook, rule: Rule, base: Mapping[str, float] | None = None) -> dict[str, float]:
    """A float32 state in the region of ``rule`` (``lo < x <= hi`` per feature): ``x = hi``, else the
    float32 just above ``lo``; unconstrained features from ``base`` (default: :func:`_nominal`)."""
    state = dict(base) if base is not None else {f: _nominal(book, f) for f in book.features}
    lo: dict[str, float] = {}
    hi: dict[str, float] = {}
    for c in rule.conditions:
        if c.op == "<=":
            hi[c.feature] = min(hi.get(c.feature, math.inf), c.threshold)
        else:
            lo[c.feature] = max(lo.get(c.feature, -math.inf), c.threshold)
    for f in set(lo) | set(hi):
        if f in hi:
            state[f] = float(np.float32(hi[f]))
        else:
            state[f] = next_float32(lo[f])
        if f in lo and not state[f] > lo[f]:
            raise InputError(f"rule {rule.number} has an empty region on {f} ({lo[f]} < x <= {hi.get(f)})")
    return state


def build_test_vectors(book: RuleBook, ranges: Mapping[str, tuple[float, float]] | None = None) -> pd.DataFrame:
    """The test-vector table (module docstring).

    ``ranges`` (feature -> training (min, max)) gives the values of the features no rule tests.

    Columns: ``case``, ``kind``, ``action`` (the action the row targets), ``target_rule``
    (the rule it is built to fire, -1 for threshold rows), ``description``, one column per
    feature identifier (NaN = missing), then per action ``<action>`` and ``<action>_rule``.
    """
    rows: list[tuple[str, str, int, str, dict[str, float]]] = []
    for action, rs in book.rulesets.items():
        base = {f: _nominal(book, f, ranges) for f in book.features}
        witnesses = {r.number: witness(book, r, base) for r in rs.rules}
        for r in rs.rules:
            rows.append(("rule", action, r.number, f"{action} rule {r.number}", witnesses[r.number]))
        seen: set[tuple[str, float]] = set()
        for r in rs.rules:
            for c in r.conditions:
                if (c.feature, c.threshold) in seen:
                    continue
                seen.add((c.feature, c.threshold))
                ident = book.identifiers[c.feature]
                for kind, x, side in (
                    ("at_threshold", c.threshold, "<="),
                    ("above_threshold", next_float32(c.threshold), ">"),
                ):
                    state = dict(witnesses[r.number])
                    state[c.feature] = x
                    rows.append((kind, action, -1, f"{action}: {ident} {side} {c.threshold!r}", state))
        root = next((r.conditions[0].feature for r in rs.rules if r.conditions), None)
        if root is not None:
            state = dict(witnesses[rs.rules[0].number])
            state[root] = math.nan
            rows.append(("missing", action, 0, f"{action}: {book.identifiers[root]} missing", state))
    rows.append(("missing", "all", 0, "every input missing", {f: math.nan for f in book.features}))
    records = []
    for k, (kind, action, target, desc, state) in enumerate(rows, start=1):
        rec: dict[str, object] = {"case": k, "kind": kind, "action": action, "target_rule": target, "description": desc}
        rec.update({book.identifiers[f]: state[f] for f in book.features})
        rec.update(book.decide(state))
        records.append(rec)
    frame = pd.DataFrame.from_records(records)
    for a in book.rulesets:
        frame[f"{a}_rule"] = frame[f"{a}_rule"].astype(int)
    return frame


def to_csv(frame: pd.DataFrame) -> str:
    """CSV text of a test-vector table, floats in shortest round-trip form, NaN as an empty cell."""
    return frame.to_csv(index=False, float_format=None, na_rep="", lineterminator="\n")


def read_test_vectors(path: str) -> pd.DataFrame:
    """Read ``rules_testvectors.csv`` back (empty cells -> NaN)."""
    return pd.read_csv(path, keep_default_na=True)
