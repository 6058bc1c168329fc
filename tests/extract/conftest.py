"""Shared fixtures: synthetic and closed-loop (analytic teacher) decision tables."""

from __future__ import annotations

import pandas as pd
import pytest
from extract_testutils import analytic_teacher, synthetic_decisions


@pytest.fixture(scope="session")
def synthetic() -> pd.DataFrame:
    return synthetic_decisions()


@pytest.fixture(scope="session")
def teacher_run(tmp_path_factory):
    """A closed-loop deployment of the analytic teacher, 07-03..07-05 (three weekdays), Chicago TMY3."""
    from vavlab.env.run import simulate
    from vavlab.extract import teacher_controller
    from vavlab.spec import RunSpec

    out = tmp_path_factory.mktemp("teacher_run")
    result = simulate(teacher_controller(analytic_teacher), out, spec=RunSpec(start="07-03", end="07-05"), plots=False)
    return out, result


@pytest.fixture(scope="session")
def extracted(teacher_run, tmp_path_factory):
    """``extract()`` on :func:`teacher_run` (with the deployment): its result and output folder."""
    from vavlab.extract import extract

    src, _ = teacher_run
    out = tmp_path_factory.mktemp("extract")
    return extract(src, out, deploy=True, seed=0), out
