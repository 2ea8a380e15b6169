"""A batch stopped by a signal or killed outright: what is kept, what is left, how it resumes.

The real ``bridgecheck batch`` (real checks; HTML reports rendered in the pool workers when the
parent is killed) on three small bridges, in a subprocess:

- SIGINT after the first bridge is done: one line saying how many bridges are done, exit 130, the
  finished bridges kept, no temporary file, no worker left; meanwhile a second run on the same
  folder exits 2 at once, naming the folder and the pid of the first;
- ``kill -9`` of the parent: every pool worker exits on its own (before the fix they slept on
  for minutes); the next run takes the stale lock over with a message;
- in both cases the resumed run's result files and summary are byte-identical to those of a run
  that was never interrupted (no tolerance: the same inputs give the same bytes).
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import pytest

from bridgecheck.batch.runner import run_batch
from bridgecheck.cli.app import main
from bridgecheck.runtime.executors import SerialExecutor, dask_available
from bridgecheck.runtime.locks import LOCK_FILE

from _support.processes import (
    CI_MARGIN_S,
    STOP_BUDGET_S,
    Run,
    alive,
    assert_clean_stop,
    on_linux,
    start,
    wait_for,
)

pytestmark = pytest.mark.skipif(not on_linux(), reason="reads the process tree from /proc")

INVENTORY = """\
id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains,speeds_kmh,speed_step_kmh,model,standards
K1,12,1.5e10,10,0.015,ballasted,160,HSLM-A1..A10,150..400,5,moving_load,EN1991-2;EN1990-A2
K2,20,5e10,6,0.01,ballastless,160,HSLM-A1..A10,150..400,5,moving_load,EN1991-2;EN1990-A2
K3,30,2.4e11,4.5,0.01,ballasted,160,HSLM-A1..A10,150..400,5,moving_load,EN1991-2
"""
IDS = ("K1", "K2", "K3")
#: After SIGKILL of the parent, a worker must be gone within this (it polls every 0.25 s).
ORPHAN_DEADLINE_S = 5.0


def _results(out: Path) -> dict[str, bytes]:
    files = [out / i / "result.json" for i in IDS] + [out / "summary.csv"]
    return {str(p.relative_to(out)): p.read_bytes() for p in files}


def _manifests(out: Path) -> int:
    return sum((out / i / "manifest.json").exists() for i in IDS)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """The outputs of a run that nobody interrupted (serial and without reports: the result
    files depend on neither)."""
    d = tmp_path_factory.mktemp("reference")
    (d / "inv.csv").write_text(INVENTORY)
    run_batch(d / "inv.csv", d / "out", executor=SerialExecutor(), report_format=None)
    return _results(d / "out")


def _start_batch(folder: Path, report: str) -> Run:
    (folder / "inv.csv").write_text(INVENTORY)
    args = ["batch", "inv.csv", "-o", "out", "--workers", "2", report, "--no-summary-pdf", "-q"]
    run = start(args, folder)
    assert wait_for(lambda: _manifests(folder / "out") >= 1, 120.0), run.stderr()
    run.watch_workers()
    return run


def _resume(folder: Path, report: str, capsys: pytest.CaptureFixture[str]) -> str:
    """The same command again (in this process, serially); returns its stderr."""
    capsys.readouterr()
    inv, out = str(folder / "inv.csv"), str(folder / "out")
    status = main(["batch", inv, "-o", out, "--serial", report, "--no-summary-pdf", "-q"])
    assert status == 1, capsys.readouterr()  # these bridges fail their checks: exit 1
    return capsys.readouterr().err


def test_stopped_batch_keeps_finished_bridges_and_resumes_identically(
    tmp_path: Path, reference: dict[str, bytes], capsys: pytest.CaptureFixture[str]
) -> None:
    run = _start_batch(tmp_path, "--no-report")
    holder = json.loads((tmp_path / "out" / LOCK_FILE).read_text())
    assert holder["pid"] == run.proc.pid
    # a second run on the same folder: exit 2 at once, one line naming the folder and the pid
    assert main(["batch", str(tmp_path / "inv.csv"), "-o", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(tmp_path / "out") in err[0] and f"pid {run.proc.pid}" in err[0]
    run.send(signal.SIGINT)
    line = assert_clean_stop(run, signal.SIGINT, keep={"inv.csv", "out"})
    done = _manifests(tmp_path / "out")
    assert line.startswith("bridgecheck batch: interrupted (SIGINT); ")
    assert f"{done} of 3 bridges done, kept in out" in line
    assert not list((tmp_path / "out").rglob(".bc-tmp-*"))
    assert (tmp_path / "out" / LOCK_FILE).read_text() == ""  # released, nothing to take over
    resumed = _resume(tmp_path, "--no-report", capsys)
    assert "took over" not in resumed
    assert _results(tmp_path / "out") == reference


def test_killed_batch_leaves_no_worker_and_resumes_identically(
    tmp_path: Path, reference: dict[str, bytes], capsys: pytest.CaptureFixture[str]
) -> None:
    run = _start_batch(tmp_path, "--html")
    workers = run.watch_workers()
    assert len(workers) >= 2
    t_kill = time.monotonic()
    run.proc.kill()  # SIGKILL: no clean-up of any kind in the parent
    run.proc.wait()
    try:
        gone = wait_for(lambda: not any(alive(p) for p in workers), ORPHAN_DEADLINE_S)
        survivors = {p for p in workers if alive(p)}
    finally:
        run.stop_survivors()
    assert gone, f"workers {survivors} still alive {time.monotonic() - t_kill:.1f} s after"
    assert run.temp_files() == []  # the orphans removed their pool's temporary folder
    resumed = _resume(tmp_path, "--html", capsys)
    assert f"took over the lock of {tmp_path / 'out'} left by pid {run.proc.pid}" in resumed
    assert not list((tmp_path / "out").rglob(".bc-tmp-*"))
    assert _results(tmp_path / "out") == reference


def test_a_batch_on_a_dask_local_cluster_stops_cleanly_too(tmp_path: Path) -> None:
    """Exit status, time, the line and no scratch space as with the local pool; Dask's worker
    processes end on their own when the process that runs their nannies is gone (Dask watches
    its parent), within :data:`ORPHAN_DEADLINE_S` rather than at once."""
    ok, why = dask_available()
    if not ok:
        pytest.skip(f"the optional dask extra is not installed: {why}")
    (tmp_path / "inv.csv").write_text(INVENTORY)
    args = ["batch", "inv.csv", "-o", "out", "--dask-local", "2", "--no-report"]
    run = start([*args, "--no-summary-pdf", "-q"], tmp_path)
    assert wait_for(lambda: _manifests(tmp_path / "out") >= 1, 120.0), run.stderr()
    run.send(signal.SIGTERM)
    status = run.wait()
    workers = run.workers
    try:
        gone = wait_for(lambda: not any(alive(p) for p in workers), ORPHAN_DEADLINE_S)
    finally:
        run.stop_survivors()
    assert gone and workers, "a Dask worker outlived its parent"
    assert status == 143 and run.exited_after_s <= STOP_BUDGET_S + CI_MARGIN_S
    lines = run.stderr().strip().splitlines()
    # Known limit of this backend: Python's resource tracker, a process Dask's nannies start,
    # may add a warning that it removed the semaphores of the ended process.
    ours = [ln for ln in lines if "resource_tracker" not in ln and "leaked semaphore" not in ln]
    assert len(ours) == 1 and "interrupted (SIGTERM)" in ours[0], lines
    assert "Traceback" not in run.stderr()
    assert f"{_manifests(tmp_path / 'out')} of 3 bridges done" in ours[0]
    assert run.temp_files() == []
