"""Sweeps: many trials (controller × preset × seed × weather × building × period) in parallel.

``vavlab sweep SPEC.toml --out DIR``: :mod:`~vavlab.sweep.spec` (the TOML spec and its
trials), :mod:`~vavlab.sweep.trial` (one trial: the only module that calls the rest of
vavlab), :mod:`~vavlab.sweep.engines` (the trials on the engines of :mod:`vavlab.parallel`),
:mod:`~vavlab.sweep.summary` (per-group statistics), :mod:`~vavlab.sweep.run` (the whole sweep,
resumable). Top layer beside :mod:`vavlab.study`: only the CLI imports it.
"""

from vavlab.sweep.run import SweepResult, run_sweep
from vavlab.sweep.spec import SweepSpec, SweepSpecError, Trial, load_spec, parse_spec

__all__ = ["SweepResult", "SweepSpec", "SweepSpecError", "Trial", "load_spec", "parse_spec", "run_sweep"]
