"""Run the real ``bridgecheck`` command in a subprocess, signal it, and watch its processes.

Linux only (the process tree is read from ``/proc``). The command runs in a session of its own
(so a signal can go to its whole process group, as a terminal's Ctrl-C does), with its own
``TMPDIR`` (so that every temporary file it makes can be looked for afterwards), and writes
stdout/stderr to files, not pipes: a surviving worker holding a pipe would block the test.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from pathlib import Path

#: The signal reaches the process at most this late after ``send``: the CLI's own budget is 1 s
#: (:data:`bridgecheck.runtime.interrupts.HARD_STOP_AFTER_S` = 0.7 s plus the teardown); the
#: margin is for a shared, loaded 2-core CI machine, where a process can wait that long for a
#: core. The stop measured on such a machine takes 0.03-0.3 s; before the fix, 5-20 s.
STOP_BUDGET_S = 1.0
CI_MARGIN_S = 1.0


def on_linux() -> bool:
    return sys.platform.startswith("linux") and Path("/proc/self/stat").exists()


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of ``pid`` from /proc, or None when it does not exist."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    rest = text[text.rindex(")") + 2 :].split()
    return rest[0], int(rest[1])


def alive(pid: int) -> bool:
    """The process exists and is not a zombie (a zombie holds no memory and runs nothing)."""
    st = _stat(pid)
    return st is not None and st[0] not in ("Z", "X")


def children_of(pid: int) -> set[int]:
    """Every living descendant of ``pid``."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            st = _stat(int(entry.name))
            if st is not None:
                parents[int(entry.name)] = st[1]
    found: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {c for c, p in parents.items() if p in frontier and c not in found}
        found |= frontier
    return {c for c in found if alive(c)}


def wait_for(predicate: Callable[[], bool], timeout_s: float, poll_s: float = 0.05) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(poll_s)
    return predicate()


@dataclass
class Run:
    """A running ``bridgecheck`` command and what was seen of it."""

    proc: subprocess.Popen[bytes]
    folder: Path
    tmpdir: Path
    workers: set[int] = field(default_factory=set)
    signalled_at: float = 0.0
    exited_after_s: float = float("nan")

    def watch_workers(self) -> set[int]:
        """Remember (and return) the command's child processes alive now."""
        now = children_of(self.proc.pid)
        self.workers |= now
        return now

    def wait_for_workers(self, n: int = 1, timeout_s: float = 60.0) -> None:
        ok = wait_for(
            lambda: len(self.watch_workers()) >= n and self.proc.poll() is None, timeout_s
        )
        assert ok, f"the command never had {n} worker(s) running: {self.stderr()}"

    def send(self, sig: int, group: bool = False) -> None:
        """Send ``sig`` to the command (``group``: to its process group, workers included)."""
        self.watch_workers()
        self.signalled_at = time.monotonic()
        if group:
            os.killpg(self.proc.pid, sig)
        else:
            self.proc.send_signal(sig)

    def wait(self, timeout_s: float = 60.0) -> int:
        """Wait for the exit (watching the workers meanwhile); the status, as a shell shows it."""
        end = time.monotonic() + timeout_s
        while self.proc.poll() is None and time.monotonic() < end:
            self.watch_workers()
            time.sleep(0.01)
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"still running {timeout_s} s after the signal")
        if self.signalled_at:
            self.exited_after_s = time.monotonic() - self.signalled_at
        rc = self.proc.returncode
        return 128 - rc if rc < 0 else rc

    def stderr(self) -> str:
        return (self.folder / "stderr.txt").read_text(encoding="utf-8", errors="replace")

    def stdout(self) -> str:
        return (self.folder / "stdout.txt").read_text(encoding="utf-8", errors="replace")

    def surviving_workers(self) -> set[int]:
        return {p for p in self.workers if alive(p)}

    def temp_files(self) -> list[Path]:
        return sorted(self.tmpdir.rglob("*"))

    def stop_survivors(self) -> None:
        """Kill what is left (a failed test must not leave processes behind)."""
        for p in self.surviving_workers():
            with contextlib.suppress(OSError):
                os.kill(p, signal.SIGKILL)
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def start(
    args: Sequence[str],
    folder: Path,
    env: dict[str, str] | None = None,
    *,
    sigint_ignored: bool = False,
) -> Run:
    """Start ``python -m bridgecheck.cli ARGS`` in ``folder`` (its own session and TMPDIR).

    ``sigint_ignored``: start it with SIGINT ignored, as a shell script starts a background job
    (``bridgecheck check ... &``).
    """
    tmpdir = folder / "tmp"
    tmpdir.mkdir(exist_ok=True)
    full_env = {**os.environ, "TMPDIR": str(tmpdir), **(env or {})}
    with (
        open(folder / "stdout.txt", "wb") as out,
        open(folder / "stderr.txt", "wb") as err,
    ):
        proc = subprocess.Popen(
            [sys.executable, "-m", "bridgecheck.cli", *args],
            cwd=folder,
            env=full_env,
            stdout=out,
            stderr=err,
            start_new_session=True,
            preexec_fn=_ignore_sigint if sigint_ignored else None,
        )
    return Run(proc, folder, tmpdir)


#: Exit status of a command stopped by each signal.
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def assert_clean_stop(
    run: Run, sig: int, keep: Collection[str] = (), *, with_workers: bool = True
) -> str:
    """Wait for ``run`` after ``sig`` and assert a clean stop; returns its one stderr line.

    Exit status 128 + signal; gone within :data:`STOP_BUDGET_S` + :data:`CI_MARGIN_S`; one line
    on stderr, no traceback; pool workers were used and none survives; no temporary file; the
    folder holds nothing but ``keep`` (and the captured output).
    """
    try:
        status = run.wait()
    finally:
        run.stop_survivors()
    err = run.stderr()
    assert status == STATUS[sig], err
    assert run.exited_after_s <= STOP_BUDGET_S + CI_MARGIN_S, run.exited_after_s
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert f"interrupted ({signal.Signals(sig).name})" in lines[0]
    assert bool(run.workers) == with_workers, "pool workers expected" if with_workers else ""
    assert not run.surviving_workers(), "a worker outlived the stop"
    assert run.temp_files() == [], run.temp_files()
    extra = {p.name for p in run.folder.iterdir()} - {"stdout.txt", "stderr.txt", "tmp"}
    assert extra == set(keep), extra
    return lines[0]
