"""The same 4 short trials serially, on the process pool and on Ray: bit-identical KPIs.

Also: distinct worker processes with one BLAS thread each, resume after SIGINT with the
same summary, and a failing trial recorded while the others finish.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from vavlab.cli import main
from vavlab.parallel import SINGLE_THREAD_ENV
from vavlab.sweep import parse_spec, run_sweep

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
SPEC = {
    "name": "engines",
    "axes": {"controller": ["a2006", "g36"], "weather": ["default", "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"]},
    "fixed": {"period": "07-03..07-03"},
}
SPEC_TOML = """name = "engines"
[axes]
controller = ["a2006", "g36"]
weather = ["default", "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"]
[fixed]
period = "07-03..07-03"
"""


def kpis(result) -> dict[str, dict]:
    out = {}
    for trial in result.trials:
        marker = json.loads((result.out_dir / "trials" / trial.trial_id / "DONE.json").read_text())
        out[trial.trial_id] = marker["summary"]
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    # in this process, with the BLAS threads limited as in the workers
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        return run_sweep(parse_spec(SPEC), tmp_path_factory.mktemp("serial"), engine="serial", progress=False)


@pytest.fixture(scope="module")
def pool(tmp_path_factory):
    return run_sweep(parse_spec(SPEC), tmp_path_factory.mktemp("pool"), engine="local", jobs=2, progress=False)


def check_workers(reference, result) -> None:
    ref, got = kpis(reference), kpis(result)
    assert len(got) == 4 and got.keys() == ref.keys()
    for tid in ref:
        assert got[tid]["kpis"] == ref[tid]["kpis"], tid  # bit-identical floats (JSON keeps every bit)
    pids = {s["pid"] for s in got.values()}
    assert len(pids) == 4 and os.getpid() not in pids  # a fresh worker process per trial
    for s in got.values():
        assert s["thread_pools"], "no BLAS pool seen in the worker"
        assert {p["num_threads"] for p in s["thread_pools"]} == {1}, s["thread_pools"]


def test_pool_matches_serial_bit_for_bit(serial, pool):
    assert not serial.failed and not pool.failed
    check_workers(serial, pool)
    # the weather axis matters: Tampa is not Chicago (the comparison is not between equal runs)
    totals = sorted({s["kpis"]["energy_total_kWh"] for s in kpis(pool).values()})
    assert len(totals) == 4
    assert (pool.out_dir / "summary.md").read_text() == (serial.out_dir / "summary.md").read_text()
    pd.testing.assert_frame_equal(
        pd.read_parquet(pool.out_dir / "summary.parquet"), pd.read_parquet(serial.out_dir / "summary.parquet")
    )


@pytest.fixture
def ray_local():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_ray_matches_serial_bit_for_bit(ray_local, serial, tmp_path):
    result = run_sweep(parse_spec(SPEC), tmp_path / "ray", engine="ray", progress=False)
    assert not result.failed
    check_workers(serial, result)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    for k in SINGLE_THREAD_ENV:  # the sweep must set these itself
        env.pop(k, None)
    return env


def test_sigint_then_resume_gives_the_uninterrupted_summary(pool, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC_TOML)
    out = tmp_path / "sweep"
    # `python -m vavlab.cli sweep ...` with SIGINT handled as in a terminal, also where this test
    # runs with SIGINT ignored (a background job), in a session of its own: its process group
    # (the driver and its workers) gets the SIGINT, as from a terminal's Ctrl-C
    boot = (
        "import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "sys.argv = ['vavlab'] + sys.argv[1:]; runpy.run_module('vavlab.cli', run_name='__main__', alter_sys=True)"
    )
    cmd = [sys.executable, "-c", boot, "sweep", str(spec), "--out", str(out), "--jobs", "1", "--quiet"]
    proc = subprocess.Popen(
        cmd, env=_env(), start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list(out.glob("trials/*/DONE.json"))) >= 1:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C in a terminal: the driver and its worker
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Rerun the same command to resume" in err
    done_before = {p.parent.name for p in out.glob("trials/*/DONE.json")}
    assert 1 <= len(done_before) < 4
    assert not (out / "summary.md").exists()

    result = run_sweep(spec, out, jobs=2, progress=False)
    assert set(result.skipped) == done_before
    assert set(result.outcomes) == {t.trial_id for t in result.trials} - done_before
    assert (out / "summary.md").read_text() == (pool.out_dir / "summary.md").read_text()
    pd.testing.assert_frame_equal(
        pd.read_parquet(out / "summary.parquet"), pd.read_parquet(pool.out_dir / "summary.parquet")
    )


def test_a_bad_building_fails_alone(tmp_path, capsys):
    bad = tmp_path / "broken.idf"
    bad.write_text("this is not an EnergyPlus model\n")
    spec = tmp_path / "spec.toml"
    spec.write_text(
        '[axes]\ncontroller = ["a2006"]\nbuilding = ["default", "broken.idf"]\n[fixed]\nperiod = "07-03..07-03"\n'
    )
    rc = main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--jobs", "2", "--quiet"])
    assert rc == 1
    table = pd.read_parquet(tmp_path / "out" / "trials.parquet").set_index("building")
    assert table.loc["default", "status"] == "done" and table.loc["default", "energy_total_kWh"] > 0
    assert table.loc["broken", "status"] == "failed"
    error = table.loc["broken", "error"]
    assert "broken.idf" in error or "IDF" in error or "object" in error, error
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "## Failed trials" in md and error.splitlines()[0][:40] in md
    failed = json.loads(next((tmp_path / "out").glob("trials/a2006-default-broken*/FAILED.json")).read_text())
    assert "Traceback" in failed["traceback"]
    assert "failed" in capsys.readouterr().out
