"""Files for a building automation system: test vectors, CXF/CDL, BACnet EDE and Brick.

:func:`write_bas_exports` writes, atomically, from one :class:`~vavlab.extract.rules.RuleBook`:

- ``rules_testvectors.csv`` (:mod:`vavlab.extract.testvectors`);
- ``rules.cxf.jsonld`` and ``VavlabRules.mo`` (:mod:`vavlab.extract.cdl`);
- ``points_ede.csv`` and ``points.ttl`` (:mod:`vavlab.extract.points`).

``docs/rules.md`` explains each format and how to import it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from vavlab.extract.cdl import SAMPLE_PERIOD_S, rules_blocks, to_cxf, to_modelica
from vavlab.extract.points import to_brick_turtle, to_ede
from vavlab.extract.rules import RuleBook
from vavlab.extract.testvectors import build_test_vectors
from vavlab.extract.testvectors import to_csv as test_vectors_csv
from vavlab.io.results import write_text_atomic

#: File name of each export, by role (the keys of :func:`write_bas_exports`' result).
BAS_FILES = {
    "rules_testvectors": "rules_testvectors.csv",
    "rules_cxf": "rules.cxf.jsonld",
    "rules_mo": "VavlabRules.mo",
    "points_ede": "points_ede.csv",
    "points_ttl": "points.ttl",
}


def write_bas_exports(
    book: RuleBook,
    out_dir: str | Path,
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    sample_period_s: float = SAMPLE_PERIOD_S,
) -> dict[str, Path]:
    """Write the five BAS files of ``book`` to ``out_dir``; returns their paths by role.

    Parameters
    ----------
    ranges : mapping, optional
        Feature name -> (min, max) of the training data [feature unit], for the points' ranges.
    sample_period_s : float
        Control step of the CDL blocks' zero-order holds [s] (default 1800 s, paper §3.1).
    """
    out = Path(out_dir)
    blocks = rules_blocks(book, sample_period_s)
    texts = {
        "rules_testvectors": test_vectors_csv(build_test_vectors(book, ranges)),
        "rules_cxf": to_cxf(blocks),
        "rules_mo": to_modelica(blocks),
        "points_ede": to_ede(book, ranges),
        "points_ttl": to_brick_turtle(book, ranges),
    }
    return {role: write_text_atomic(out / BAS_FILES[role], text) for role, text in texts.items()}
