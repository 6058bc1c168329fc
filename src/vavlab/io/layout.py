"""Where files and folders live in vavlab's output folders: the one description of the layout.

A **stage folder** (:mod:`vavlab.io.stages`): ``STARTED.json`` when the stage starts, its own
outputs, ``DONE.json`` written last (the stage is complete).

A **study folder** (``vavlab reproduce``, :mod:`vavlab.study.pipeline`): one stage folder per
stage, named as the stage (:data:`STAGES`), ``stages.json``, ``report.md`` and ``report.html``
(copied from the ``report`` stage). With one seed the per-seed stages (:data:`SEED_STAGES`) are
in the study folder itself; with several, seed ``s``'s are in ``seeds/<s>/<stage>/``
(:func:`seed_dirs`). :data:`CONTROLLER_FOLDERS` names the stage folder holding each
controller's ``simulate`` outputs.

A **sweep or protocol folder** (``vavlab sweep``, ``vavlab protocol``): ``sweep.json`` and
``trials.parquet``, or ``protocol.json``, ``selection.json``, ``protocol.parquet`` and the
per-cell ``cells.parquet``, ``cells.csv`` and ``cells.png``;
``summary.parquet`` and ``summary.md``; ``trials/<trial_id>/`` per trial (:func:`trial_dir`):
``trial.json`` (its inputs), the run's outputs (``sim/`` of a deployment, ``train/`` of a
training run), ``STARTED.json``, then ``DONE.json`` (complete) or ``FAILED.json`` (the error and
traceback).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

#: Marker of a complete stage or trial, written last.
DONE = "DONE.json"
#: Marker of a started stage or trial (the hash of its inputs).
STARTED = "STARTED.json"
#: Record of a failed trial: its error and traceback.
FAILED = "FAILED.json"
#: A trial's inputs, written when it starts.
TRIAL_FILE = "trial.json"

#: Folder of the trials of a sweep or protocol folder.
TRIALS_DIR = "trials"
#: Sub-folder of a trial with a deployment's ``simulate`` outputs.
SIM_DIR = "sim"
#: Sub-folder of a trial with a training run (checkpoints, episodes).
TRAIN_DIR = "train"

#: A sweep or protocol folder's statistics (per group or per row and period) and their Markdown.
SUMMARY_TABLE = "summary.parquet"
SUMMARY_MD = "summary.md"
#: A sweep folder's spec name and trials, and its table of one row per trial.
SWEEP_FILE = "sweep.json"
SWEEP_TABLE = "trials.parquet"
#: A protocol folder's settings and trials, its table of one row per trial, the selected checkpoints.
PROTOCOL_FILE = "protocol.json"
PROTOCOL_TABLE = "protocol.parquet"
SELECTION_FILE = "selection.json"
#: A protocol folder's per-cell results (cell × row × seed, against G36 on the cell) and their heat map.
CELLS_TABLE = "cells.parquet"
CELLS_CSV = "cells.csv"
CELLS_HEATMAP = "cells.png"

#: Folder of the per-seed stages of a study with several seeds.
SEEDS_DIR = "seeds"
#: A study's record of its stages (wall time, skipped, inputs hash).
STAGES_FILE = "stages.json"

#: The baseline stages of a study (run once per study, before the learned ones).
BASELINE_STAGES = ("a2006", "g36", "reference", "search")
#: The stages of a study run once per seed (the others, the baselines and the report, once per study).
SEED_STAGES = (
    "train",
    "drl",
    "extract",
    "rules",
    "refined",
    "vavlab_train",
    "vavlab_drl",
    "vavlab_extract",
    "vavlab_rules",
)
#: The chiller sensitivity stage of a study (the rule rows under other chiller curve sets; after
#: the baselines, once per study).
CHILLER_STAGE = "chillers"
#: Its table (one row per chiller curve set and controller) in the stage folder.
CHILLER_TABLE = "sensitivity.json"
#: The report stage of a study (last).
REPORT_STAGE = "report"
#: A study's stage names in execution order (each stage's folder has its name).
STAGES = (*BASELINE_STAGES, CHILLER_STAGE, *SEED_STAGES, REPORT_STAGE)

#: Stage folder holding each controller's ``simulate`` outputs in a study (or seed) folder.
CONTROLLER_FOLDERS: Mapping[str, str] = MappingProxyType(
    {
        "a2006": "a2006",
        "g36": "g36",
        "reference": "reference",
        "search": "search",
        "drl": "drl",
        "rules": "rules",
        "rules_refined": "refined",
        "drl_vavlab": "vavlab_drl",
        "rules_vavlab": "vavlab_rules",
    }
)

#: The controllers with one result per training seed (their folders are per-seed stages).
SEED_CONTROLLERS = ("drl", "rules", "rules_refined", "drl_vavlab", "rules_vavlab")


_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def trial_name(parts: Sequence[object], digest: str) -> str:
    """A trial's folder name: its readable ``parts`` joined by ``-`` (every run of characters other
    than letters, digits, ``_``, ``.`` and ``-`` as one ``_``), then ``-`` and 8 hex of ``digest``."""
    text = _UNSAFE.sub("_", "-".join(str(p) for p in parts))
    return f"{text}-{digest[:8]}"


def trials_dir(out_dir: str | Path) -> Path:
    """The trials folder of a sweep or protocol folder."""
    return Path(out_dir) / TRIALS_DIR


def trial_dir(out_dir: str | Path, trial_id: str) -> Path:
    """The folder of trial ``trial_id`` in a sweep or protocol folder."""
    return trials_dir(out_dir) / trial_id


def seed_dir(study_dir: str | Path, seed: int) -> Path:
    """The folder of seed ``seed``'s stages in a study with several seeds."""
    return Path(study_dir) / SEEDS_DIR / str(int(seed))


def seed_dirs(study_dir: str | Path, seeds: Sequence[int]) -> dict[int, Path]:
    """Seed -> the folder of its stages: the study folder itself for one seed, else ``seeds/<seed>/``."""
    if len(seeds) == 1:
        return {int(seeds[0]): Path(study_dir)}
    return {int(s): seed_dir(study_dir, s) for s in seeds}


def seed_prefix(seed: int, n_seeds: int) -> str:
    """Prefix of seed ``seed``'s stage names in ``stages.json`` (``seeds/<seed>/``; ``""`` for one seed)."""
    return f"{SEEDS_DIR}/{int(seed)}/" if n_seeds > 1 else ""
