"""One run per output folder: an exclusive lock file naming the process that holds it.

:func:`folder_lock` takes ``FOLDER/.bridgecheck.lock`` for the duration of a run. The lock is an
advisory ``flock`` on that file (POSIX; ``msvcrt.locking`` on Windows): the operating system
releases it when the holder ends in any way, ``kill -9`` included, so a lock can never outlive
its process. The file holds the holder's pid, host, start time and command; a second run reads it
to say who is running, and a run that finds the file left by a process that is gone takes it over
and says so (:attr:`FolderLock.took_over`).

A pool worker forked while the lock is held gets a copy of its file descriptor; the copy is
closed in every forked child, so that only the holder keeps the lock alive.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bridgecheck.errors import InputError

__all__ = ["LOCK_FILE", "FolderLock", "folder_lock"]

#: The lock file's name inside the folder it locks.
LOCK_FILE = ".bridgecheck.lock"

#: The locks this process holds: real path of the lock file -> its file descriptor (closed in
#: forked children). A second :func:`folder_lock` of a folder this process holds is a no-op.
_HELD: dict[str, int] = {}


@dataclass(frozen=True)
class FolderLock:
    """A held lock: its file, and the message when a stale lock was taken over (else "")."""

    path: Path
    took_over: str = ""


def _try_lock(fd: int) -> bool:
    """Exclusive, non-blocking lock of the whole file; False when another process holds it."""
    if sys.platform == "win32":  # pragma: no cover - exercised on Windows only
        import msvcrt

        os.lseek(fd, 0, os.SEEK_SET)
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _read_holder(fd: int) -> dict[str, Any]:
    os.lseek(fd, 0, os.SEEK_SET)
    raw = os.read(fd, 4096)
    if sys.platform == "win32":  # pragma: no cover - the locked byte is a leading space
        raw = raw.lstrip()
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return {}
    return doc if isinstance(doc, dict) else {}


def _write_holder(fd: int, command: str) -> None:
    doc = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "command": command,
    }
    data = (" " if sys.platform == "win32" else "") + json.dumps(doc) + "\n"
    os.ftruncate(fd, 0)
    os.lseek(fd, 0, os.SEEK_SET)
    os.write(fd, data.encode("utf-8"))
    os.fsync(fd)


def _describe(holder: dict[str, Any]) -> str:
    pid = holder.get("pid", "?")
    host = holder.get("host")
    where = f" on {host}" if host and host != socket.gethostname() else ""
    since = f", started {holder['started_utc']}" if holder.get("started_utc") else ""
    return f"pid {pid}{where}{since}"


@contextlib.contextmanager
def folder_lock(
    folder: str | os.PathLike[str], command: str = "bridgecheck", *, create: bool = False
) -> Iterator[FolderLock]:
    """Hold ``FOLDER/.bridgecheck.lock`` for the block (``create``: make the folder first).

    Re-entrant within a process: a folder this process already holds is not locked again (the
    CLI locks before it starts any worker; :func:`bridgecheck.batch.run_batch` locks again).

    Raises:
        InputError: another process holds the lock; the message names the folder and the
            holder's pid (field ``output folder``, as the CLI's one line and exit status 2).
    """
    if create:
        _make_folder(folder)
    path = Path(folder) / LOCK_FILE
    key = os.path.realpath(path)
    if key in _HELD:
        yield FolderLock(path)
        return
    fd, took_over = _acquire(folder, path, command)
    _HELD[key] = fd
    try:
        yield FolderLock(path, took_over)
    finally:
        _HELD.pop(key, None)
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)  # an empty file: nobody holds it, nothing to take over
        os.close(fd)


def _make_folder(folder: str | os.PathLike[str]) -> None:
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            "output folder", str(folder), "a folder that can be created", exc.strerror
        ) from None


def _acquire(folder: str | os.PathLike[str], path: Path, command: str) -> tuple[int, str]:
    """Open and lock the file; (its descriptor, the take-over message or "")."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise InputError(
            "output folder", str(folder), "a folder where a lock file can be created", exc.strerror
        ) from None
    try:
        previous = _read_holder(fd)
        if not _try_lock(fd):
            raise InputError(
                "output folder",
                str(folder),
                "a folder no other bridgecheck run is writing to",
                f"in use by {previous.get('command') or 'another run'}, {_describe(previous)}; "
                "wait for it to finish or stop it",
            )
        took_over = ""
        if previous.get("pid") not in (None, os.getpid()):
            took_over = (
                f"took over the lock of {folder} left by {_describe(previous)}, "
                "which is no longer running"
            )
        _write_holder(fd, command)
    except BaseException:
        os.close(fd)
        raise
    return fd, took_over


def _close_in_child() -> None:
    for fd in list(_HELD.values()):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_in_child)
