"""The whole study in one command (``vavlab reproduce``): resumable stages, then the report."""

from vavlab.io.stages import StageRecord, inputs_hash, read_marker, run_stage
from vavlab.study.pipeline import STAGES, StudyConfig, StudyResult, reproduce

__all__ = [
    "STAGES",
    "StageRecord",
    "StudyConfig",
    "StudyResult",
    "inputs_hash",
    "read_marker",
    "reproduce",
    "run_stage",
]
