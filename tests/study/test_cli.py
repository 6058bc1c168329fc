"""`vavlab reproduce` parses its options and hands them to vavlab.study.reproduce."""

from __future__ import annotations

from pathlib import Path

import pytest

import vavlab.study
from vavlab.cli import main
from vavlab.io.stages import StageRecord
from vavlab.study.pipeline import StudyConfig, StudyResult


def test_cli_forwards_options_and_prints_stage_lines(monkeypatch, tmp_path, capsys):
    calls = {}

    def fake_reproduce(out, **kw):
        calls.update(out=out, **kw)
        rec = StageRecord("a2006", Path(out) / "a2006", "abc", False, 1.25)
        kw["on_stage"](rec)
        k = {"energy_total_kWh": 3.0, "energy_fan_kWh": 1.0, "energy_chiller_kWh": 2.0, "zat_violation_degC": 0.5}
        return StudyResult(
            Path(out),
            StudyConfig.make(quick=True),
            {"a2006": rec},
            {"a2006": k},
            Path(out) / "report.md",
            Path(out) / "report.html",
            2.0,
        )

    monkeypatch.setattr(vavlab.study, "reproduce", fake_reproduce)
    rc = main(["reproduce", "--out", str(tmp_path), "--quick", "--seed", "3", "--force", "--quiet"])
    assert rc == 0
    assert calls["quick"] is True and calls["seed"] == 3 and calls["force"] is True and calls["progress"] is False
    assert calls["weather"] is None
    assert calls["seeds"] == 1 and calls["jobs"] == 1 and calls["engine"] is None  # default: one seed, serial
    assert calls["protocol_dir"] is None  # default: DIR/protocol when it holds a summary
    out = capsys.readouterr().out
    assert "stage a2006" in out and "1.2 s" in out and "report:" in out


def test_cli_protocol_without_summary_is_a_clear_error(tmp_path, capsys):
    rc = main(["reproduce", "--out", str(tmp_path / "s"), "--quick", "--protocol", str(tmp_path / "p")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "summary.parquet is missing" in err and "vavlab protocol --out" in err and "Traceback" not in err
    assert not (tmp_path / "s" / "a2006").exists()  # checked before any stage runs


def test_cli_bad_weather_is_a_clear_error(tmp_path, capsys):
    rc = main(["reproduce", "--out", str(tmp_path / "s"), "--weather", str(tmp_path / "missing.epw")])
    assert rc == 2
    assert "missing.epw does not exist" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, message",
    [
        (["--seeds", "0"], "--seeds must be an integer >= 1"),
        (["--seeds", "-2"], "--seeds must be an integer >= 1"),
        (["--seeds", "2", "--jobs", "0"], "--jobs must be an integer >= 1"),
        (["--seeds", "2", "--address", "ray://x:10001"], "--address is for --engine ray"),
    ],
)
def test_cli_bad_seeds_or_jobs_is_a_clear_error(tmp_path, capsys, args, message):
    out = tmp_path / "s"
    rc = main(["reproduce", "--out", str(out), "--quick", *args])
    assert rc == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()  # nothing ran


def test_cli_seeds_not_a_number(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--out", str(tmp_path / "s"), "--seeds", "two"])
    assert exc.value.code == 2
    assert "--seeds: invalid int value: 'two'" in capsys.readouterr().err
