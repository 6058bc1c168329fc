"""Resumable stages of a study: :mod:`vavlab.io.stages` (the trials of a sweep or protocol are
stages too, so the mechanism sits in the ``io`` layer below them all; its names stay importable here)."""

from vavlab.io.stages import DONE, STARTED, StageRecord, file_digest, inputs_hash, read_marker, run_stage

__all__ = ["DONE", "STARTED", "StageRecord", "file_digest", "inputs_hash", "read_marker", "run_stage"]
