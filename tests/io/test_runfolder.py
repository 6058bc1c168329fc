"""Run folders: --out checks, the lock, the INCOMPLETE marker and the clean rerun (vavlab.io.runfolder)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from vavlab.errors import ConfigError
from vavlab.io.runfolder import INCOMPLETE, LOCK, STATE, BusyFolderError, check_out_dir, folder_status, run_folder


def readonly_parent(tmp_path):
    """A folder this process cannot create entries in, by an honest means for its user.

    Not root: a folder with mode 0o555. Root ignores permission bits, so there the test uses
    /sys (sysfs refuses mkdir with EPERM even for root); skipped where neither works.
    """
    if os.geteuid() != 0:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        return ro
    probe = "/sys/vavlab_probe"
    try:
        os.mkdir(probe)
    except OSError:
        return type(tmp_path)("/sys")
    os.rmdir(probe)
    pytest.skip("no folder is read-only for root here")


def test_out_is_an_existing_file(tmp_path):
    f = tmp_path / "results.txt"
    f.write_text("mine")
    with pytest.raises(ConfigError, match=r"is an existing file, not a folder\. Fix: give a folder path"):
        check_out_dir(f)
    assert f.read_text() == "mine"


def test_out_below_a_file(tmp_path):
    f = tmp_path / "results.txt"
    f.write_text("mine")
    with pytest.raises(ConfigError, match=r"cannot be created: .*results\.txt is a file, not a folder"):
        check_out_dir(f / "run1")


def test_out_in_a_read_only_folder(tmp_path):
    ro = readonly_parent(tmp_path)
    with pytest.raises(ConfigError, match=r"is not writable \(.*\)\. Fix: choose a folder you can write to"):
        check_out_dir(ro / "vavlab_run")
    with pytest.raises(ConfigError, match="is not writable"):
        check_out_dir(ro / "vavlab_run", create=False)
    assert not (ro / "vavlab_run").exists()


def test_check_without_create_leaves_nothing(tmp_path):
    assert check_out_dir(tmp_path / "a" / "b", create=False) == tmp_path / "a" / "b"
    assert list(tmp_path.iterdir()) == []


def test_busy_folder_is_refused_and_a_stale_lock_taken_over(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (out / LOCK).write_text(json.dumps({"pid": live.pid, "host": os.uname().nodename, "command": "simulate g36"}))
        with pytest.raises(BusyFolderError, match=rf"in use by another vavlab run \(simulate g36, pid {live.pid}"):
            with run_folder(out, command="simulate a2006"):
                pass
    finally:
        live.kill()
        live.wait()
    # the same lock, its process now gone: stale, taken over, and released at the end
    with run_folder(out, command="simulate a2006") as d:
        assert json.loads((d / LOCK).read_text())["pid"] == os.getpid()
    assert not (out / LOCK).exists()
    assert folder_status(out) == "complete"


def test_interrupted_run_is_marked_and_the_rerun_starts_clean(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "notes.txt").write_text("the user's own file, there before vavlab")
    with run_folder(out, command="simulate g36") as d:
        (d / "kpis.json").write_text('{"controller": "g36"}')
        (d / "eplus").mkdir()
    assert not (out / INCOMPLETE).exists()
    with pytest.raises(KeyboardInterrupt):
        with run_folder(out, command="simulate a2006") as d:
            assert not (d / "kpis.json").exists() and not (d / "eplus").exists()  # the old run is gone
            (d / "timeseries.parquet").write_text("half")
            raise KeyboardInterrupt
    assert (out / INCOMPLETE).is_file() and "has not completed" in (out / INCOMPLETE).read_text()
    state = json.loads((out / STATE).read_text())
    assert state["status"] == "interrupted" and state["command"] == "simulate a2006"
    assert not (out / LOCK).exists()
    with pytest.raises(RuntimeError):
        with run_folder(out, command="simulate a2006"):
            raise RuntimeError("EnergyPlus failed")
    assert folder_status(out) == "failed" and (out / INCOMPLETE).is_file()
    with run_folder(out, command="simulate a2006") as d:
        assert sorted(p.name for p in d.iterdir()) == sorted(["notes.txt", LOCK, INCOMPLETE, STATE])
        (d / "kpis.json").write_text('{"controller": "a2006"}')
    assert sorted(p.name for p in out.iterdir()) == sorted(["notes.txt", "kpis.json", STATE])
    assert (out / "notes.txt").read_text().startswith("the user's own file")


def test_keep_carries_entries_over(tmp_path):
    with run_folder(tmp_path / "t", command="train") as d:
        (d / "checkpoints").mkdir()
        (d / "model.partial.zip").write_text("x")
    with run_folder(tmp_path / "t", command="train", keep=("checkpoints",)) as d:
        assert (d / "checkpoints").is_dir() and not (d / "model.partial.zip").exists()
