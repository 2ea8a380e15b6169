"""One run per output folder: held, refused naming the holder, released, taken over when stale."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bridgecheck.batch.runner import run_batch
from bridgecheck.errors import InputError
from bridgecheck.runtime.executors import SerialExecutor
from bridgecheck.runtime.locks import LOCK_FILE, folder_lock

from _support.batch_fakes import fake_check

HOLD = (
    "import sys, time\n"
    "from bridgecheck.runtime.locks import folder_lock\n"
    "with folder_lock(sys.argv[1], 'bridgecheck batch'):\n"
    "    print('locked', flush=True)\n"
    "    time.sleep(60)\n"
)
INVENTORY = (
    "id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains\n"
    "A,20,5e10,6,0.01,ballasted,160,HSLM-A1\n"
)


def _holder(folder: Path) -> subprocess.Popen[str]:
    p = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE, text=True
    )
    assert p.stdout is not None and p.stdout.readline().strip() == "locked"
    return p


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_held_folder_is_refused_naming_the_folder_and_the_pid(tmp_path: Path) -> None:
    p = _holder(tmp_path)
    try:
        with pytest.raises(InputError) as e, folder_lock(tmp_path):
            pass
    finally:
        p.kill()
        p.wait()
    msg = str(e.value)
    assert "\n" not in msg and str(tmp_path) in msg and f"pid {p.pid}" in msg
    assert "bridgecheck batch" in msg
    with folder_lock(tmp_path) as lock:  # the holder died: free again, and said so
        assert "no longer running" in lock.took_over and f"pid {p.pid}" in lock.took_over


def test_the_lock_is_released_re_entrant_and_names_its_holder(tmp_path: Path) -> None:
    with folder_lock(tmp_path, "bridgecheck batch") as lock:
        doc = json.loads(lock.path.read_text())
        assert doc["pid"] == os.getpid() and doc["command"] == "bridgecheck batch"
        with folder_lock(tmp_path) as inner:  # the same process: no second lock
            assert inner.took_over == ""
        assert json.loads(lock.path.read_text())["pid"] == os.getpid()
    assert (tmp_path / LOCK_FILE).read_text() == ""
    with folder_lock(tmp_path) as again:
        assert again.took_over == ""  # a released lock is not "stale"


def test_a_stale_lock_is_taken_over_with_a_notice(tmp_path: Path) -> None:
    inv, out = tmp_path / "inv.csv", tmp_path / "out"
    inv.write_text(INVENTORY)
    out.mkdir()
    pid = _dead_pid()
    (out / LOCK_FILE).write_text(json.dumps({"pid": pid, "command": "bridgecheck batch"}))
    notices: list[str] = []
    s = run_batch(
        inv,
        out,
        executor=SerialExecutor(),
        check_fn=fake_check,
        report_format=None,
        summary_pdf=False,
        notice=notices.append,
    )
    assert [o.state for o in s.outcomes] == ["checked"]
    assert len(notices) == 1 and f"pid {pid}" in notices[0] and str(out) in notices[0]


def _sleep_in_child(seconds: float) -> None:
    time.sleep(seconds)


@pytest.mark.skipif(sys.platform == "win32", reason="fork")
def test_a_forked_child_does_not_keep_the_lock(tmp_path: Path) -> None:
    """A pool worker forked while the lock is held must not hold it after the parent let go."""
    ctx = multiprocessing.get_context("fork")
    with folder_lock(tmp_path):
        child = ctx.Process(target=_sleep_in_child, args=(30.0,))
        child.start()
    try:
        p = _holder(tmp_path)  # another process gets it while the child still lives
        p.kill()
        p.wait()
    finally:
        child.kill()
        child.join()
