"""Ctrl-C and SIGTERM: every command stops within a second, cleans up and says so in one line.

The one place that decides what a stop does; :func:`bridgecheck.cli.app.main` installs it around
every command (:func:`handling_signals`). A stop is:

1. **The signal.** :func:`install` puts a handler on SIGINT and SIGTERM — also when the process
   was started with SIGINT ignored (a background job of a shell script inherits SIG_IGN, and
   Python then installs no handler at all: that is how ``check`` came to ignore ``kill -INT``) —
   and a wake-up pipe (:func:`signal.set_wakeup_fd`), to which the C-level handler writes the
   signal number at once, whatever the main thread is doing.
2. **The main thread unwinds.** The Python handler raises :class:`Interrupted` (a
   ``KeyboardInterrupt``, so every ``except KeyboardInterrupt`` clean-up runs) the first time
   only: a second Ctrl-C cannot break a clean-up half way. The command's ``finally`` blocks run,
   the CLI removes this command's partial outputs (:func:`discard_on_interrupt`), prints one
   line (:func:`stop_line`) and exits with :data:`EXIT_STATUS` (130 for SIGINT, 143 for SIGTERM).
3. **The watcher thread** reads the pipe. At the signal it (a) kills the workers of every live
   process pool (:func:`register_pool`; their running tasks are useless now, and waiting for
   them made ``shutdown(wait=True)`` and the interpreter's exit take seconds), (b) sends the
   signal again to the main thread, so that a main thread blocked in a wait (which the kernel
   need not have interrupted) runs the handler now, and (c) if the process still runs
   :data:`HARD_STOP_AFTER_S` after the signal — a long compiled call, a library that caught the
   ``KeyboardInterrupt``, a thread pool that waits for compiled loops on its way out — does the
   stop itself: removes the temporary files and partial outputs, prints the line and ends the
   process with the same exit status. Only when the process is the ``bridgecheck`` program
   (``install(hard_stop=True)``); inside somebody else's process step (c) is left out.

Temporary files are registered by :mod:`bridgecheck.runtime.files` while they exist; a pool's
workers make their temporary files in a folder the pool owns (:mod:`bridgecheck.runtime.executors`),
removed with the pool. Nothing here runs unless :func:`install` was called: the Python API keeps
Python's own Ctrl-C behaviour.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import threading
import time
import weakref
from collections.abc import Callable, Iterator
from pathlib import Path
from types import FrameType
from typing import Any, Protocol

__all__ = [
    "EXIT_STATUS",
    "HARD_STOP_AFTER_S",
    "SIGNALS",
    "Interrupted",
    "clean_up",
    "discard_on_interrupt",
    "exit_process",
    "file_guard",
    "finished",
    "handling_signals",
    "install",
    "installed",
    "note_written",
    "print_stop_line",
    "register_pool",
    "register_temp",
    "requested",
    "set_stop_detail",
    "stop_line",
    "uninstall",
    "unregister_pool",
    "unregister_temp",
]

#: The signals that stop a command.
SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)
#: Exit status after a stop: 128 + the signal number, as a shell reports a process killed by it.
EXIT_STATUS: dict[int, int] = {int(s): 128 + int(s) for s in SIGNALS}
#: Seconds the main thread has to unwind on its own before the watcher ends the process; the
#: rest of the one-second budget is left for the operating system to tear the process down.
HARD_STOP_AFTER_S = 0.7


class Interrupted(KeyboardInterrupt):
    """Raised in the main thread by SIGINT or SIGTERM (a KeyboardInterrupt: the usual clean-up
    paths apply to both)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_status(self) -> int:
        return EXIT_STATUS.get(self.signum, 130)


class _Pool(Protocol):
    """What :func:`register_pool` needs of a pool: a way to kill its workers at once."""

    def kill_workers(self) -> None: ...


class _State:
    """Everything a stop needs, shared by the main thread and the watcher (under ``lock``)."""

    def __init__(self) -> None:
        self.lock = threading.RLock()
        self.files = threading.RLock()  # held while a file is put in place, and by a hard stop
        self.signum: int | None = None
        self.signal_time = 0.0
        self.raised = False
        self.watching = False
        self.line_done = False
        self.finished = threading.Event()
        self.temps: set[Path] = set()
        self.discard: set[Path] = set()
        self.written: set[Path] = set()
        self.pools: weakref.WeakSet[Any] = weakref.WeakSet()
        self.detail: Callable[[], str] | None = None
        self.prefix = "bridgecheck"
        self.installed = False
        self.hard_stop = True
        self.saved: dict[int, Any] = {}
        self.saved_wakeup = -1
        self.pipe: tuple[int, int] | None = None
        self.watcher: threading.Thread | None = None


_S = _State()


# =========================================================================== registries
def register_pool(pool: _Pool) -> None:
    """A pool whose workers a stop kills at once (kept weakly: a pool gone is forgotten)."""
    with _S.lock:
        _S.pools.add(pool)
        stopping = requested() is not None
    if stopping:  # a pool made while the command stops never gets to work
        pool.kill_workers()


def unregister_pool(pool: _Pool) -> None:
    with _S.lock:
        _S.pools.discard(pool)


def register_temp(path: str | os.PathLike[str]) -> None:
    """A temporary file or folder that a stop removes (until :func:`unregister_temp`)."""
    with _S.lock:
        _S.temps.add(Path(path))


def unregister_temp(path: str | os.PathLike[str]) -> None:
    with _S.lock:
        _S.temps.discard(Path(path))


def discard_on_interrupt(*paths: str | os.PathLike[str]) -> None:
    """Outputs of a command that are only valid complete: a stop removes every file written in
    this process at one of ``paths`` or inside one of them (a folder), and nothing else."""
    with _S.lock:
        _S.discard.update(Path(p).absolute() for p in paths)


def note_written(path: str | os.PathLike[str]) -> None:
    """``path`` was written in this process (called by the atomic writer once it is in place)."""
    target = Path(path).absolute()
    with _S.lock:
        if any(target == d or d in target.parents for d in _S.discard):
            _S.written.add(target)


@contextlib.contextmanager
def file_guard() -> Iterator[None]:
    """Held while a file is put in place: a hard stop never races a rename it then misses."""
    with _S.files:
        yield


def set_stop_detail(detail: Callable[[], str] | None, prefix: str = "bridgecheck") -> None:
    """What the stop line adds after the signal (e.g. how many bridges are done), and the
    program name it starts with; called when the line is printed."""
    with _S.lock:
        _S.detail = detail
        _S.prefix = prefix


def requested() -> int | None:
    """The signal that asks the running command to stop, or None (also once the command is
    over: after ``main([...])`` returned 130 to a Python caller, the caller's pools and
    batches run as before)."""
    return _S.signum if _S.installed else None


def installed() -> bool:
    return _S.installed


# =========================================================================== the stop
def stop_line(signum: int) -> str:
    """``bridgecheck: interrupted (SIGINT)`` and the detail of :func:`set_stop_detail`."""
    name = signal.Signals(signum).name
    detail = ""
    if _S.detail is not None:
        try:
            detail = _S.detail()
        except Exception as exc:  # the line is printed in any case
            detail = f"({type(exc).__name__} while describing the stop)"
    return f"{_S.prefix}: interrupted ({name})" + (f"; {detail}" if detail else "")


def clean_up() -> None:
    """Remove the registered temporary files and this command's partial outputs."""
    with _S.lock:
        paths = sorted(_S.temps | _S.written, key=str, reverse=True)
        _S.temps.clear()
        _S.written.clear()
    for p in paths:
        with contextlib.suppress(OSError):
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink()


def print_stop_line(signum: int) -> None:
    """Print :func:`stop_line` on stderr, once per process."""
    with _S.lock:
        if _S.line_done:
            return
        _S.line_done = True
    with contextlib.suppress(Exception):
        print(stop_line(signum), file=sys.stderr, flush=True)


def exit_process(status: int) -> None:
    """End the process now with ``status``, after flushing stdout and stderr: no waiting for
    pool manager threads or compiled loops in other threads (used once a stop is handled)."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(status)


def _kill_pools() -> None:
    with _S.lock:
        pools = list(_S.pools)
    for pool in pools:
        with contextlib.suppress(Exception):
            pool.kill_workers()


def _hard_stop(signum: int) -> None:
    """The watcher's last resort: the main thread did not finish in time."""
    with _S.files:  # no rename lands between the clean-up and the end
        _kill_pools()
        clean_up()
        print_stop_line(signum)
        exit_process(EXIT_STATUS.get(signum, 130))


def _on_signal(signum: int) -> None:
    """In the watcher thread, at a stop signal (see the module docstring, step 3)."""
    with _S.lock:
        if _S.watching:
            return
        _S.watching = True
        if _S.signum is None:
            _S.signum = signum
            _S.signal_time = time.monotonic()
        signum, deadline = _S.signum, _S.signal_time + HARD_STOP_AFTER_S
    _kill_pools()
    with _S.lock:  # uninstall() waits: the signal reaches the main thread while ours
        if not _S.raised and _S.installed:
            with contextlib.suppress(Exception):
                signal.pthread_kill(threading.main_thread().ident or 0, signum)
    if not _S.hard_stop:
        return
    if not _S.finished.wait(max(deadline - time.monotonic(), 0.0)):
        _hard_stop(signum)


def _handler(signum: int, frame: FrameType | None) -> None:
    """The Python-level handler (main thread): raise :class:`Interrupted` once."""
    with _S.lock:
        if _S.signum is None:
            _S.signum = signum
            _S.signal_time = time.monotonic()
        if _S.raised:
            return
        _S.raised = True
    raise Interrupted(signum)


def _watch(read_fd: int) -> None:
    while True:
        try:
            data = os.read(read_fd, 64)
        except OSError:
            return
        if not data or 0 in data:  # closed, or the stop byte of uninstall()
            return
        for b in data:
            if b in EXIT_STATUS:
                threading.Thread(target=_on_signal, args=(b,), daemon=True).start()


# =========================================================================== set-up
def install(prefix: str = "bridgecheck", *, hard_stop: bool = True) -> None:
    """Take over SIGINT and SIGTERM for this process (main thread only; idempotent).

    ``hard_stop``: the process is ours (the ``bridgecheck`` program), so the watcher may end it
    when the main thread does not finish in time (step 3c). False when a command runs inside
    somebody else's process (``main([...])`` from Python): the workers are still killed at once
    and the main thread still interrupted, but the process is left to the caller.
    """
    if _S.installed:
        return
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("interrupts.install() must be called from the main thread")
    r, w = os.pipe()
    os.set_blocking(w, False)
    _reset_state(prefix)
    _S.hard_stop = hard_stop
    _S.pipe = (r, w)
    _S.saved = {int(s): signal.getsignal(s) for s in SIGNALS}
    _S.saved_wakeup = signal.set_wakeup_fd(w, warn_on_full_buffer=False)
    for s in SIGNALS:
        signal.signal(s, _handler)
    _S.watcher = threading.Thread(
        target=_watch, args=(r,), name="bridgecheck-signal-watch", daemon=True
    )
    _S.watcher.start()
    _S.installed = True


def uninstall() -> None:
    """Give the signals back to what they were before :func:`install`; a stop under way still
    ends the process unless :func:`finished` was called."""
    if not _S.installed:
        return
    with _S.lock:
        _S.raised = True  # no Interrupted from here on: the command is over
        _S.discard.clear()
        _S.written.clear()
        for s, h in _S.saved.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
        signal.set_wakeup_fd(_S.saved_wakeup)
    assert _S.pipe is not None
    r, w = _S.pipe
    with contextlib.suppress(OSError):
        os.write(w, b"\0")
    if _S.watcher is not None:
        _S.watcher.join(1.0)
    for fd in (r, w):
        with contextlib.suppress(OSError):
            os.close(fd)
    _S.pipe, _S.watcher, _S.installed = None, None, False


def finished() -> None:
    """The main thread has handled the stop (line printed, clean-up done): no hard stop."""
    _S.finished.set()


def _reset_state(prefix: str) -> None:
    with _S.lock:
        _S.signum, _S.raised, _S.watching, _S.line_done = None, False, False, False
        _S.finished = threading.Event()
        _S.temps.clear()
        _S.discard.clear()
        _S.written.clear()
        _S.detail, _S.prefix = None, prefix


@contextlib.contextmanager
def handling_signals(prefix: str = "bridgecheck", *, hard_stop: bool = True) -> Iterator[None]:
    """:func:`install` for the block, :func:`uninstall` after it."""
    install(prefix, hard_stop=hard_stop)
    try:
        yield
    finally:
        uninstall()


def _after_fork_in_child() -> None:
    """A forked child (a pool worker) has no watcher thread: forget the parent's stop set-up.

    Signals go back to what they were before :func:`install` (the pool's worker initialiser then
    makes its own choice), the wake-up pipe is closed, and nothing of the parent is cleaned up.
    """
    if not _S.installed:
        return
    _S.lock = threading.RLock()
    _S.files = threading.RLock()
    with contextlib.suppress(ValueError, OSError):
        signal.set_wakeup_fd(-1)
        for s, h in _S.saved.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
    if _S.pipe is not None:
        for fd in _S.pipe:
            with contextlib.suppress(OSError):
                os.close(fd)
    _S.pipe, _S.watcher, _S.installed = None, None, False
    _S.temps.clear()
    _S.discard.clear()
    _S.written.clear()
    _S.pools = weakref.WeakSet()
    _S.signum, _S.raised, _S.watching = None, False, False


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)
