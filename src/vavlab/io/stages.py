"""Resumable stages: one folder per stage, a ``DONE.json`` marker written last.

A stage is a function ``run(folder) -> dict`` (a small JSON-able summary) with a dict of
*inputs* (its settings and the input hashes of the stages it reads). :func:`run_stage`

1. skips the stage when ``folder/DONE.json`` exists with the same inputs hash (unless
   ``force``) and returns the recorded summary;
2. otherwise empties the folder when it holds the outputs of *other* inputs (a ``DONE.json`` or
   ``STARTED.json`` with another hash, or ``force``), keeps it when an interrupted run with
   the same inputs left it (so a stage that can resume, like SAC training, resumes), writes
   ``STARTED.json``, runs the stage and writes ``DONE.json`` (stage, inputs hash, inputs,
   wall time, summary) atomically as the very last file.

A stage interrupted before its marker is therefore rerun; every stage writes its own files
atomically (:mod:`vavlab.io.results`), so no half-written file is ever taken for a result.

The stages of a study (:mod:`vavlab.study.pipeline`) and the trials of a sweep or protocol
(:mod:`vavlab.parallel.trials`) are such stages; the file names are :mod:`vavlab.io.layout`'s.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from vavlab.io.layout import DONE, STARTED
from vavlab.io.results import _jsonable, write_json_atomic
from vavlab.spec import RESULTS_VERSION

__all__ = ["DONE", "STARTED", "StageRecord", "file_digest", "inputs_hash", "read_marker", "run_stage"]


def inputs_hash(inputs: Mapping[str, Any]) -> str:
    """SHA-256 (hex, 16 chars) of the canonical JSON form of ``inputs`` and
    :data:`vavlab.spec.RESULTS_VERSION` (results of an earlier simulation model never match)."""
    tagged = {"results_version": RESULTS_VERSION, **dict(inputs)}
    text = json.dumps(_jsonable(tagged), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def file_digest(path: str | Path) -> str:
    """SHA-256 (hex, 16 chars) of a file's bytes (to make a user's input file part of a hash)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


@dataclass
class StageRecord:
    """What :func:`run_stage` did.

    Attributes
    ----------
    name : str
    folder : Path
    inputs_hash : str
    skipped : bool
        True when the marker was found with the same inputs.
    wall_time_s : float
        Wall time of the run that produced the outputs (the recorded one when skipped).
    summary : dict
        The stage's summary (from its marker when skipped).
    """

    name: str
    folder: Path
    inputs_hash: str
    skipped: bool
    wall_time_s: float
    summary: dict[str, Any] = field(default_factory=dict)


def read_marker(folder: str | Path, name: str = DONE) -> dict[str, Any] | None:
    """The marker ``name`` of a stage folder, or None when absent or unreadable."""
    path = Path(folder) / name
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


def _clear(folder: Path) -> None:
    if folder.exists():
        shutil.rmtree(folder)


def run_stage(
    name: str,
    folder: str | Path,
    inputs: Mapping[str, Any],
    run: Callable[[Path], Mapping[str, Any] | None],
    *,
    force: bool = False,
) -> StageRecord:
    """Run (or skip) one stage; see the module docstring.

    Parameters
    ----------
    name : str
        Stage name (recorded in the marker; a marker of another stage name never matches).
    folder : path
        The stage's own output folder.
    inputs : mapping
        Everything the outputs depend on (JSON-able).
    run : callable
        ``run(folder)`` produces the outputs and returns a JSON-able summary (or None).
    force : bool
        Rerun from an empty folder even when the marker matches.
    """
    folder = Path(folder)
    digest = inputs_hash({"stage": name, **dict(inputs)})
    done = read_marker(folder)
    if not force and done is not None and done.get("inputs_hash") == digest and done.get("stage") == name:
        return StageRecord(
            name, folder, digest, True, float(done.get("wall_time_s", 0.0)), dict(done.get("summary") or {})
        )
    started = read_marker(folder, STARTED)
    if force or done is not None or (started is not None and started.get("inputs_hash") != digest):
        _clear(folder)  # outputs of other inputs (or a forced rerun): start from nothing
    folder.mkdir(parents=True, exist_ok=True)
    write_json_atomic(
        folder / STARTED,
        {"stage": name, "inputs_hash": digest, "started_utc": datetime.now(UTC).isoformat(timespec="seconds")},
    )
    t0 = time.perf_counter()
    summary = dict(run(folder) or {})
    wall = time.perf_counter() - t0
    marker = {
        "stage": name,
        "inputs_hash": digest,
        "inputs": dict(inputs),
        "wall_time_s": wall,
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "summary": summary,
    }
    write_json_atomic(folder / DONE, marker)  # last: its presence means the outputs are complete
    return StageRecord(name, folder, digest, False, wall, summary)
