"""Stage skipping and resume (vavlab.io.stages) with cheap stages."""

from __future__ import annotations

import json

import pytest

from vavlab.io.stages import DONE, STARTED, inputs_hash, read_marker, run_stage


class Counter:
    """A cheap stage: counts its runs, writes one output, optionally fails before returning."""

    def __init__(self, fail: bool = False) -> None:
        self.calls = 0
        self.fail = fail
        self.seen_partial: list[bool] = []

    def __call__(self, folder):
        self.calls += 1
        self.seen_partial.append((folder / "partial.txt").exists())
        (folder / "partial.txt").write_text("written before the end")
        if self.fail:
            raise KeyboardInterrupt("interrupted")  # as a user's Ctrl-C mid-stage
        (folder / "out.txt").write_text(f"run {self.calls}")
        return {"calls": self.calls}


def test_marker_skips_same_inputs(tmp_path):
    st = Counter()
    r1 = run_stage("a", tmp_path / "a", {"x": 1}, st)
    r2 = run_stage("a", tmp_path / "a", {"x": 1}, st)
    assert st.calls == 1 and not r1.skipped and r2.skipped
    assert r2.summary == {"calls": 1}
    marker = json.loads((tmp_path / "a" / DONE).read_text())
    assert marker["stage"] == "a" and marker["inputs_hash"] == r1.inputs_hash and marker["wall_time_s"] >= 0
    assert r2.wall_time_s == pytest.approx(marker["wall_time_s"])


def test_changed_inputs_rerun_from_empty_folder(tmp_path):
    st = Counter()
    run_stage("a", tmp_path / "a", {"x": 1}, st)
    (tmp_path / "a" / "stale.txt").write_text("from the old inputs")
    r = run_stage("a", tmp_path / "a", {"x": 2}, st)
    assert st.calls == 2 and not r.skipped
    assert not (tmp_path / "a" / "stale.txt").exists()
    assert st.seen_partial == [False, False]


def test_force_reruns(tmp_path):
    st = Counter()
    run_stage("a", tmp_path / "a", {"x": 1}, st)
    r = run_stage("a", tmp_path / "a", {"x": 1}, st, force=True)
    assert st.calls == 2 and not r.skipped and (tmp_path / "a" / "out.txt").read_text() == "run 2"


def test_interrupted_stage_reruns_and_keeps_its_partial_outputs(tmp_path):
    bad = Counter(fail=True)
    with pytest.raises(KeyboardInterrupt):
        run_stage("t", tmp_path / "t", {"x": 1}, bad)
    assert read_marker(tmp_path / "t") is None  # no marker: the stage is not done
    assert read_marker(tmp_path / "t", STARTED)["inputs_hash"] == inputs_hash({"stage": "t", "x": 1})
    good = Counter()
    r = run_stage("t", tmp_path / "t", {"x": 1}, good)
    assert good.calls == 1 and not r.skipped
    assert good.seen_partial == [True]  # same inputs: a resumable stage (training) finds its checkpoints


def test_interrupted_stage_with_other_inputs_starts_clean(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        run_stage("t", tmp_path / "t", {"x": 1}, Counter(fail=True))
    good = Counter()
    run_stage("t", tmp_path / "t", {"x": 2}, good)
    assert good.seen_partial == [False]


def test_marker_of_another_stage_name_does_not_match(tmp_path):
    st = Counter()
    run_stage("a", tmp_path / "s", {"x": 1}, st)
    r = run_stage("b", tmp_path / "s", {"x": 1}, st)
    assert st.calls == 2 and not r.skipped


def test_hash_is_order_independent_and_sensitive():
    assert inputs_hash({"a": 1, "b": [1, 2]}) == inputs_hash({"b": [1, 2], "a": 1})
    assert inputs_hash({"a": 1}) != inputs_hash({"a": 1.5})
