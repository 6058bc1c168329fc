"""The evaluation protocol of learned supervisors: train, select on validation, test, statistics.

``vavlab protocol --out DIR``: :mod:`~vavlab.protocol.run` (the whole protocol, resumable, on
the engines of :mod:`vavlab.parallel`), :mod:`~vavlab.protocol.trials` (one trial: training,
a validation or test deployment, a baseline run), :mod:`~vavlab.protocol.select` (checkpoint
selection on the validation period), :mod:`~vavlab.protocol.stats` (median, IQM, bootstrap
CIs, paired daily differences), :mod:`~vavlab.protocol.summary` (protocol.parquet,
summary.parquet, summary.md), :mod:`~vavlab.protocol.cells` (the test cells of weather ×
building against G36: cells.csv, the worst cell, the heat map cells.png), :mod:`~vavlab.protocol.rules`
(the rules rows extracted from the selected checkpoints against their model). Its trials run on the trial runner of
:mod:`vavlab.parallel.trials` into the folders of :mod:`vavlab.io.layout`, as the sweep's do;
its layer is between :mod:`vavlab.sweep` and the CLI.
"""

from vavlab.kpi.comfort import ComfortBounds
from vavlab.protocol.run import (
    DEFAULT_BASELINES,
    DEFAULT_TESTS,
    DEFAULT_TRAIN,
    DEFAULT_VALIDATION,
    QUICK_EPISODES,
    QUICK_TESTS,
    QUICK_TRAIN,
    QUICK_VALIDATION,
    TAMPA_EPW,
    Baseline,
    ProtocolResult,
    run_protocol,
)
from vavlab.protocol.select import select_checkpoint

__all__ = [
    "DEFAULT_BASELINES",
    "DEFAULT_TESTS",
    "DEFAULT_TRAIN",
    "DEFAULT_VALIDATION",
    "QUICK_EPISODES",
    "QUICK_TESTS",
    "QUICK_TRAIN",
    "QUICK_VALIDATION",
    "TAMPA_EPW",
    "Baseline",
    "ComfortBounds",
    "ProtocolResult",
    "run_protocol",
    "select_checkpoint",
]
