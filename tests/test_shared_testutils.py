"""The ../shared guard: a missing reference file skips a user's run and fails a CI run."""

from __future__ import annotations

from pathlib import Path

import pytest

from shared_testutils import SHARED, in_ci, require_file


def test_missing_file_skips_outside_ci(monkeypatch, tmp_path):
    monkeypatch.delenv("CI", raising=False)
    assert not in_ci()
    with pytest.raises(pytest.skip.Exception, match="reference model .*missing.idf not available"):
        require_file(tmp_path / "missing.idf", "reference model")


@pytest.mark.parametrize("value", ["true", "TRUE", "1", "yes"])
def test_missing_file_fails_in_ci(monkeypatch, tmp_path, value):
    monkeypatch.setenv("CI", value)
    with pytest.raises(
        pytest.fail.Exception, match=r"reference model .*missing.idf not available, and CI=true: CI must provide it"
    ):
        require_file(tmp_path / "missing.idf", "reference model")


def test_present_file_is_returned(monkeypatch, tmp_path):
    monkeypatch.setenv("CI", "true")
    f = tmp_path / "here.idf"
    f.write_text("x")
    assert require_file(f, "reference model") == f


def test_shared_is_next_to_the_repository():
    repo = Path(__file__).resolve().parents[1]
    assert (repo / "pyproject.toml").is_file() and SHARED == repo.parent / "shared"
