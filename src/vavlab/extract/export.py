"""Exports of a :class:`~vavlab.extract.rules.RuleBook`: Markdown, Python, Structured Text.

All three are generated from the rule object model, so they encode the same thresholds and
values as ``rules.json``:

- :func:`to_markdown`: the rules in the paper's style (§4.2) — "Rule 3: IF SAT <= 13.0 °C AND
  vav_damper:Core_ZN > 0.68 THEN set SWT to 11.0 °C" (numbers rounded for reading; the JSON
  holds the exact values);
- :func:`to_python`: a standalone module (standard library only) with one function per action
  and ``decide(features: dict) -> dict``;
- :func:`to_structured_text`: an IEC 61131-3 Structured Text ``FUNCTION_BLOCK`` with a REAL
  input per feature, a REAL output per action, an INT output per action with the fired rule
  number, and one IF/ELSIF/ELSE chain per action. REAL literals are the float32 values of the
  thresholds written in shortest round-trip form, so a 32-bit PLC compares exactly as vavlab.
"""

from __future__ import annotations

import numpy as np

from vavlab.control.hybrid import ACTION_SETS
from vavlab.errors import InputError
from vavlab.extract.features import CALENDAR_DEFINITIONS, display_name
from vavlab.extract.rules import ACTION_LABELS, ACTION_UNITS, RuleBook, RuleSet

#: Structured Text names of the outputs (values, fired rule numbers).
ST_OUTPUTS = {
    "swt": "SWT_SETPOINT",
    "damper": "DAMPER_POSITION",
    "valve": "VALVE_POSITION",
    "zone_offset": "ZONE_COOLING_SETPOINT_OFFSET",
    "sat_offset": "SAT_SETPOINT_OFFSET",
    "chw_offset": "CHW_SETPOINT_OFFSET",
}
ST_RULE_OUTPUTS = {a: f"{a.upper()}_RULE" for names in ACTION_SETS.values() for a in names}
ST_BLOCK_NAME = "VAVLAB_RULES"

#: Decimals of a value in rule text, by unit.
DECIMALS = {"°C": 2, "-": 3, "m3/s": 4, "h": 2}


_COUNT_WORDS = {3: "three", 4: "four"}


def _fmt(value: float, unit: str) -> str:
    text = f"{value:.{DECIMALS.get(unit, 3)}f}"
    return f"{text} {unit}" if unit and unit != "-" else text


def ruleset_markdown(rs: RuleSet) -> list[str]:
    """Markdown lines of one rule set."""
    label = ACTION_LABELS[rs.action]
    unit = ACTION_UNITS[rs.action]
    lines = []
    for r in rs.rules:
        cond = " AND ".join(f"{display_name(c.feature)} {c.op} {_fmt(c.threshold, c.unit)}" for c in r.conditions)
        head = f"IF {cond} THEN" if cond else "ALWAYS"
        lines.append(
            f"- **Rule {r.number}:** {head} set {label} to {_fmt(r.value, unit)} ({r.n_samples} training decisions)"
        )
    return lines


def to_markdown(book: RuleBook, title: str = "Extracted supervisory rules") -> str:
    """The rule book as Markdown text (paper §4.2 style)."""
    out = [f"# {title}", ""]
    meta = book.metadata
    if meta.get("source"):
        out += [f"Extracted from `{meta['source']}` ({meta.get('n_samples', '?')} operating-hour decisions).", ""]
    out += [
        f"The {_COUNT_WORDS.get(len(book.rulesets), len(book.rulesets))} rule sets are applied together every "
        "30 min of HVAC operating time. Thresholds "
        "are rounded here; `rules.json` holds the exact values. Exactly one rule of each set "
        "fires for any state; rule 0 (a missing input) sets the default.",
        "",
    ]
    if "sat_offset" in book.rulesets:
        out += [
            "The rules supervise Guideline 36: it runs the fan, the boxes, the economizer and the "
            "plant, and the rules' offsets move its SAT setpoint, its chilled-water supply setpoint "
            "and its occupied zone cooling setpoint (all offsets 0: plain Guideline 36).",
            "",
        ]
    for action, rs in book.rulesets.items():
        spec = rs.spec
        rng = f"{spec.low:g}–{spec.high:g} {ACTION_UNITS[action]}".replace(" -", "")
        step = f", steps of {spec.step:g}" if spec.step else ""
        out += [f"## {ACTION_LABELS[action]} ({len(rs.rules)} rules; range {rng}{step})", ""]
        out += ruleset_markdown(rs)
        out += [
            f"- **Rule 0:** a missing input: set {ACTION_LABELS[action]} to {_fmt(rs.default, ACTION_UNITS[action])}",
            "",
        ]
    out += ["## Inputs", "", "| feature | identifier |", "|---|---|"]
    out += [f"| `{f}` | `{book.identifiers[f]}` |" for f in book.features]
    calendar = [f for f in book.features if f in CALENDAR_DEFINITIONS]
    if calendar:
        out += ["", "Calendar inputs, computed by the BAS from its clock and the HVAC schedule:", ""]
        out += [f"- `{book.identifiers[f]}` (`{f}`): {CALENDAR_DEFINITIONS[f]}." for f in calendar]
    left_out = {
        a: [f for f in book.features if f not in set(cols)]
        for a, cols in (book.metadata.get("tree_features") or {}).items()
        if isinstance(cols, list)
    }
    if any(left_out.values()):
        out += ["", "Inputs left out of a tree (its action's own measurement, `exclude_own_measurement`):", ""]
        out += [f"- {ACTION_LABELS[a]}: {', '.join(f'`{f}`' for f in fs)}" for a, fs in left_out.items() if fs]
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------------------
# Python
# ---------------------------------------------------------------------------------------------


def to_python(book: RuleBook) -> str:
    """Source of a standalone Python module applying the rules (no vavlab import)."""
    ids = book.identifiers
    lines = [
        '"""Supervisory AHU rules extracted by vavlab (generated; do not edit).',
        "",
        "decide(features) takes a dict keyed by the feature names (e.g. 'sat [°C]') or by their",
        "identifiers (e.g. 'SAT') and returns the actions and the fired rule numbers.",
        '"""',
        "",
        "#: Feature name -> identifier.",
        "FEATURES = {",
    ]
    lines += [f"    {f!r}: {ids[f]!r}," for f in book.features]
    lines += ["}", "", ""]
    for action, rs in book.rulesets.items():
        lines += [
            f"def {action}(x):",
            f'    """{ACTION_LABELS[action]} [{ACTION_UNITS[action]}] and the fired rule number; '
            'x keyed by identifier."""',
        ]
        for r in rs.rules:
            cond = " and ".join(f"x[{ids[c.feature]!r}] {c.op} {c.threshold!r}" for c in r.conditions) or "True"
            lines += [f"    if {cond}:", f"        return {r.value!r}, {r.number}"]
        lines += [f"    return {rs.default!r}, 0", "", ""]
    lines += [
        "def decide(features):",
        '    """Actions and fired rule numbers for one state."""',
        "    x = {}",
        "    for name, ident in FEATURES.items():",
        "        value = features[name] if name in features else features.get(ident)",
        "        if value is None:",
        "            raise KeyError('missing feature %r (identifier %s)' % (name, ident))",
        "        x[ident] = float(value)",
        "    out = {}",
    ]
    for action in book.rulesets:
        lines += [f"    out[{action!r}], out[{action + '_rule'!r}] = {action}(x)"]
    lines += ["    return out", ""]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# IEC 61131-3 Structured Text
# ---------------------------------------------------------------------------------------------


def st_real(value: float) -> str:
    """A REAL literal: the float32 value in shortest round-trip positional form (``13.045``)."""
    return np.format_float_positional(np.float32(value), unique=True, trim="0")


def to_structured_text(book: RuleBook, name: str = ST_BLOCK_NAME) -> str:
    """An IEC 61131-3 FUNCTION_BLOCK applying the three rule sets."""
    ids = book.identifiers
    clash = set(ids.values()) & (set(ST_OUTPUTS.values()) | set(ST_RULE_OUTPUTS.values()) | {name})
    if clash:
        raise InputError(f"feature identifiers {sorted(clash)} clash with the function block's own names")
    out = [
        f"FUNCTION_BLOCK {name}",
        "(* Supervisory AHU rules extracted by vavlab (generated). Call every 30 min of HVAC",
        "   operating time; outputs: setpoints and the number of the rule that fired (0 = input missing). *)",
        "VAR_INPUT",
    ]
    out += [f"    {ids[f]} : REAL; (* {f} *)" for f in book.features]
    out += ["END_VAR", "VAR_OUTPUT"]
    for action in book.rulesets:
        out.append(f"    {ST_OUTPUTS[action]} : REAL; (* {ACTION_LABELS[action]} [{ACTION_UNITS[action]}] *)")
    for action in book.rulesets:
        out.append(f"    {ST_RULE_OUTPUTS[action]} : INT; (* fired {ACTION_LABELS[action]} rule *)")
    out.append("END_VAR")
    for action, rs in book.rulesets.items():
        out.append(f"(* {ACTION_LABELS[action]}: {len(rs.rules)} rules *)")
        for k, r in enumerate(rs.rules):
            cond = " AND ".join(f"{ids[c.feature]} {c.op} {st_real(c.threshold)}" for c in r.conditions) or "TRUE"
            out.append(f"{'IF' if k == 0 else 'ELSIF'} {cond} THEN")
            out += [f"    {ST_OUTPUTS[action]} := {st_real(r.value)};", f"    {ST_RULE_OUTPUTS[action]} := {r.number};"]
        out += [
            "ELSE",
            f"    {ST_OUTPUTS[action]} := {st_real(rs.default)};",
            f"    {ST_RULE_OUTPUTS[action]} := 0;",
            "END_IF;",
        ]
    out.append("END_FUNCTION_BLOCK")
    return "\n".join(out) + "\n"
