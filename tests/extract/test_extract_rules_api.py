"""vavlab.extract_rules: the rules of `extract()` on the same deployment, from a folder, a Result
or a decisions frame, in memory unless an out_dir is given.

EnergyPlus runs of 3 days with the analytic teacher of conftest.py.
"""

from __future__ import annotations

import pandas as pd
import pytest
from extract_testutils import analytic_teacher

import vavlab
from vavlab.errors import InputError, InputTypeError
from vavlab.extract import extract, load_rules, teacher_controller
from vavlab.spec import RunSpec

PERIOD = RunSpec(start="07-03", end="07-05")


@pytest.fixture(scope="module")
def reference(teacher_run, tmp_path_factory):
    """extract() of the teacher's deployment folder into a folder: what `vavlab extract` runs."""
    src, _ = teacher_run
    out = tmp_path_factory.mktemp("extract_ref")
    return extract(src, out, seed=0), out


def _rules(book) -> dict:
    return {action: rule_set.rules for action, rule_set in book.rulesets.items()}


def test_a_folder_gives_the_rules_of_extract_and_keeps_no_files(teacher_run, reference, tmp_path, monkeypatch):
    src, _ = teacher_run
    monkeypatch.chdir(tmp_path)
    result = vavlab.extract_rules(src)
    ref, ref_dir = reference
    assert _rules(result.rules) == _rules(ref.rules) == _rules(load_rules(ref_dir / "rules.json"))
    assert result.metrics.equals(ref.metrics)
    assert result.paths == {} and list(tmp_path.iterdir()) == []  # nothing written


def test_out_dir_keeps_the_files_of_vavlab_extract(teacher_run, reference, tmp_path):
    src, _ = teacher_run
    result = vavlab.extract_rules(src, out_dir=tmp_path / "rules")
    ref, ref_dir = reference
    assert sorted(p.name for p in (tmp_path / "rules").iterdir()) == sorted(p.name for p in ref_dir.iterdir())
    assert (tmp_path / "rules" / "rules.md").read_text() == (ref_dir / "rules.md").read_text()
    assert result.paths["rules_json"] == tmp_path / "rules" / "rules.json"


def test_a_result_in_memory_gives_the_rules_of_its_saved_folder(reference):
    run = vavlab.run(teacher_controller(analytic_teacher), PERIOD)  # the deployment of conftest, in memory
    result = vavlab.extract_rules(run)
    assert _rules(result.rules) == _rules(reference[0].rules)


def test_a_decisions_frame_alone(teacher_run, reference):
    src, _ = teacher_run
    frame = pd.read_parquet(src / "decisions.parquet")
    result = vavlab.extract_rules(frame)
    ref = reference[0].rules
    # no plant design with a frame: the damper's lower bound is 0, the other actions' rules are the folder's
    assert _rules(result.rules)["swt"] == _rules(ref)["swt"]
    assert _rules(result.rules)["valve"] == _rules(ref)["valve"]


def test_bad_sources_name_the_fix(teacher_run):
    src, _ = teacher_run
    with pytest.raises(InputTypeError, match="source must be a deployment folder"):
        vavlab.extract_rules(3)
    with pytest.raises(InputTypeError, match="spec is only used with a decisions frame"):
        vavlab.extract_rules(src, spec=PERIOD)
    baseline = vavlab.run("a2006", RunSpec(start="07-03", end="07-03"))
    with pytest.raises(InputError, match="has no decisions"):
        vavlab.extract_rules(baseline)
