"""The stop machinery in one process: what is cleaned up, and how pool workers behave.

The end-to-end behaviour (real commands in a subprocess, timed) is in tests/robustness/.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
from pathlib import Path

import pytest

from bridgecheck.cli.app import main
from bridgecheck.runtime import interrupts
from bridgecheck.runtime.executors import owned_pool, process_pool, stop_pool
from bridgecheck.runtime.files import atomic_write_bytes


def test_interrupted_is_a_keyboard_interrupt_with_the_shell_status() -> None:
    assert issubclass(interrupts.Interrupted, KeyboardInterrupt)
    assert interrupts.Interrupted(signal.SIGINT).exit_status == 130
    assert interrupts.Interrupted(signal.SIGTERM).exit_status == 143


def test_stop_line_is_one_line_with_the_detail() -> None:
    interrupts.set_stop_detail(lambda: "3 of 7 bridges done", "bridgecheck batch")
    try:
        line = interrupts.stop_line(signal.SIGTERM)
    finally:
        interrupts.set_stop_detail(None)
    assert line == "bridgecheck batch: interrupted (SIGTERM); 3 of 7 bridges done"
    assert interrupts.stop_line(signal.SIGINT) == "bridgecheck: interrupted (SIGINT)"


def test_clean_up_removes_temporary_files_and_only_the_declared_outputs(tmp_path: Path) -> None:
    out, other, old = tmp_path / "report.pdf", tmp_path / "other.csv", tmp_path / "old.txt"
    tables = tmp_path / "tables"
    tables.mkdir()
    old.write_text("untouched")
    interrupts.discard_on_interrupt(out, tables)
    try:
        atomic_write_bytes(out, b"%PDF")
        atomic_write_bytes(tables / "t1.csv", b"a,b")
        atomic_write_bytes(other, b"x")  # not declared: kept
        temp = tmp_path / "scratch"
        temp.mkdir()
        interrupts.register_temp(temp)
        interrupts.clean_up()
    finally:
        interrupts.uninstall()  # not installed: a no-op
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["old.txt", "other.csv", "tables"]


def test_an_atomic_write_registers_its_temporary_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A stop while the temporary file exists removes it, even if the writer never resumes."""
    seen: list[list[str]] = []
    real_fsync = os.fsync

    def fsync_then_stop(fd: int) -> None:
        real_fsync(fd)
        interrupts.clean_up()  # what a hard stop does from the watcher thread
        seen.append(sorted(p.name for p in tmp_path.iterdir()))
        raise interrupts.Interrupted(signal.SIGINT)

    monkeypatch.setattr(os, "fsync", fsync_then_stop)
    with pytest.raises(interrupts.Interrupted):
        atomic_write_bytes(tmp_path / "r.json", b"{}")
    assert seen == [[]] and list(tmp_path.iterdir()) == []


def _stop_right_after(real, stops: list[str]):
    """``real`` (os.open / os.mkdir), then a stop as the signal handler raises it: before the
    caller has the result — the name is not yet the writer's own (its except clause cannot
    know it); only the registry can."""

    def call(path, *args, **kwargs):
        real(path, *args, **kwargs)  # the file or folder now exists; its name is not returned
        stops.append(str(path))
        raise interrupts.Interrupted(signal.SIGINT)

    return call


def test_a_stop_as_the_temporary_file_is_created_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    stops: list[str] = []
    monkeypatch.setattr(os, "open", _stop_right_after(os.open, stops))
    with pytest.raises(interrupts.Interrupted):
        atomic_write_bytes(tmp_path / "r.pdf", b"%PDF")
    monkeypatch.undo()
    assert len(stops) == 1 and Path(stops[0]).parent == tmp_path
    interrupts.clean_up()  # what the stop does next
    assert list(tmp_path.iterdir()) == []


def test_a_stop_as_a_pool_folder_is_created_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from bridgecheck.runtime.files import temp_folder

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    stops: list[str] = []
    monkeypatch.setattr(os, "mkdir", _stop_right_after(os.mkdir, stops))
    with pytest.raises(interrupts.Interrupted):
        temp_folder("bridgecheck-pool-")
    monkeypatch.setattr(os, "mkdir", os.mkdir)
    assert len(stops) == 1 and Path(stops[0]).is_dir()
    interrupts.clean_up()
    assert list(tmp_path.iterdir()) == []


def test_atomic_files_get_the_usual_mode(tmp_path: Path) -> None:
    mask = os.umask(0o022)
    try:
        atomic_write_bytes(tmp_path / "a.csv", b"x")
    finally:
        os.umask(mask)
    assert (tmp_path / "a.csv").stat().st_mode & 0o777 == 0o644


def _pid_and_tempdir() -> tuple[int, str]:
    return os.getpid(), tempfile.gettempdir()


def _slow(seconds: float) -> str:
    time.sleep(seconds)
    return "done"


def test_pool_workers_leave_sigint_to_the_parent() -> None:
    """A Ctrl-C reaches every process of the group: a worker goes on with its task."""
    with owned_pool(1) as pool:
        pid, _ = pool.submit(_pid_and_tempdir).result()
        fut = pool.submit(_slow, 0.5)
        time.sleep(0.2)
        os.kill(pid, signal.SIGINT)
        assert fut.result(timeout=30) == "done"


def test_killing_the_workers_breaks_the_pool_and_removes_its_temporary_folder() -> None:
    pool = process_pool(2)
    pid, temp = pool.submit(_pid_and_tempdir).result()
    assert temp == pool.temp_root and Path(temp).is_dir()
    running = pool.submit(_slow, 30.0)
    t0 = time.monotonic()
    stop_pool(pool, kill=True)
    with pytest.raises(Exception, match="terminated abruptly"):
        running.result(timeout=10)
    assert time.monotonic() - t0 < 10  # not the 30 s of the task (a loose bound: no timing)
    assert not Path(temp).exists()
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


ORPHAN_PARENT = textwrap.dedent(
    """
    import os, signal, sys
    from bridgecheck.runtime.executors import process_pool
    pool = process_pool(2)
    futs = [pool.submit(os.getpid) for _ in range(8)]
    print(*sorted({f.result() for f in futs}), pool.temp_root, flush=True)
    pool.submit(__import__("time").sleep, 60)
    os.kill(os.getpid(), signal.SIGKILL)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process states from /proc")
def test_workers_of_any_pool_exit_when_their_parent_is_killed() -> None:
    """The pool of sweep, check and study is the same factory as batch's."""
    p = subprocess.run(
        [sys.executable, "-c", ORPHAN_PARENT], capture_output=True, text=True, timeout=60
    )
    assert p.returncode == -signal.SIGKILL, p.stderr
    *pids, root = p.stdout.split()

    def alive(pid: str) -> bool:
        try:
            return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] not in "ZX"
        except OSError:
            return False

    deadline = time.monotonic() + 5.0  # the workers poll their parent every 0.25 s
    while any(alive(x) for x in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    survivors = [x for x in pids if alive(x)]
    for x in survivors:
        os.kill(int(x), signal.SIGKILL)
    assert not survivors and pids
    assert not Path(root).exists()  # an orphan removed the pool's temporary folder


def test_main_in_process_returns_the_status_and_gives_the_signals_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``main([...])`` (argv given: not the program) returns 130 and leaves this process as it
    was: the handlers restored, no hard stop (the serial VBI sweep runs compiled loops in a
    thread pool, which waits for them on its way out: more than the hard stop's 0.7 s)."""
    before = {s: signal.getsignal(s) for s in interrupts.SIGNALS}
    toml = tmp_path / "p.toml"
    toml.write_text(
        Path(__file__).resolve().parents[2].joinpath("examples", "crh3_32m.toml").read_text()
    )
    timer = threading.Timer(1.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        status = main(["sweep", str(toml), "--model", "vbi", "--serial", "--out", "s.csv"])
    finally:
        timer.cancel()
    assert status == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "bridgecheck: interrupted (SIGINT)"
    assert {s: signal.getsignal(s) for s in interrupts.SIGNALS} == before
    assert not interrupts.installed()
    time.sleep(interrupts.HARD_STOP_AFTER_S + 0.3)  # still alive: no hard stop after the return
    assert not (tmp_path / "s.csv").exists()
    # the command is over: the caller's pools keep their temporary folder (a pool made after
    # the stop lost it at once), and a worker that dies is not taken for the old stop
    assert interrupts.requested() is None
    with owned_pool(1) as pool:
        assert pool.submit(_pid_and_tempdir).result()[1] == pool.temp_root
