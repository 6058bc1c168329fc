"""Rule extraction from a supervisory (DRL) policy: trees, rules, exports, RE controller, refinement.

Exports for a building automation system (test vectors, CXF/CDL, BACnet EDE, Brick):
:mod:`vavlab.extract.bas`.

Paper §3.1.2 and §4.2; the closed-loop refinement (:mod:`vavlab.extract.refine`) goes beyond it.
"""

from vavlab.extract.bas import BAS_FILES, write_bas_exports
from vavlab.extract.cdl import rules_blocks, to_cxf, to_modelica
from vavlab.extract.controller import (
    RulesController,
    Teacher,
    plot_rule_usage,
    rule_usage_grid,
    rule_usage_report,
    rules_controller,
    rules_never_fired,
    teacher_controller,
    write_rule_usage,
)
from vavlab.extract.export import to_markdown, to_python, to_structured_text
from vavlab.extract.pipeline import ExtractResult, extract
from vavlab.extract.points import to_brick_turtle, to_ede
from vavlab.extract.refine import RefineResult, refine_rules
from vavlab.extract.rules import (
    SCHEMA,
    ActionSpec,
    Condition,
    Rule,
    RuleBook,
    RuleSet,
    RulesFileError,
    action_specs,
    build_rulebook,
    load_rules,
    rules_from_dict,
    save_rules,
)
from vavlab.extract.testvectors import build_test_vectors
from vavlab.extract.trees import TreeFit, fit_trees, metrics_table, tradeoff_table

__all__ = [
    "BAS_FILES",
    "build_test_vectors",
    "rules_blocks",
    "to_brick_turtle",
    "to_cxf",
    "to_ede",
    "to_modelica",
    "write_bas_exports",
    "SCHEMA",
    "ActionSpec",
    "Condition",
    "ExtractResult",
    "RefineResult",
    "Rule",
    "RuleBook",
    "RuleSet",
    "RulesController",
    "RulesFileError",
    "Teacher",
    "TreeFit",
    "action_specs",
    "build_rulebook",
    "extract",
    "fit_trees",
    "load_rules",
    "metrics_table",
    "plot_rule_usage",
    "refine_rules",
    "rule_usage_grid",
    "rule_usage_report",
    "rules_controller",
    "rules_from_dict",
    "rules_never_fired",
    "save_rules",
    "teacher_controller",
    "to_markdown",
    "to_python",
    "to_structured_text",
    "tradeoff_table",
    "write_rule_usage",
]
