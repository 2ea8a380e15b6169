"""Output files of the CLI: checked before any work, written atomically.

A target is refused (InputError naming the option) when it is a folder, its folder does not exist
or is not writable — *before* the solve, so a bad ``--out`` costs nothing and leaves nothing behind.
Files are written to a temporary file in the target's folder and ``os.replace``-d onto it, so an
existing file is either replaced whole or left untouched. The temporary file is known to
:mod:`bridgecheck.runtime.interrupts` while it exists (a stop removes it even when the main thread
cannot), and a written target is reported to it (a stop removes a command's partial outputs).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from bridgecheck.errors import InputError
from bridgecheck.runtime import interrupts


def check_target(option: str, path: str | os.PathLike[str]) -> Path:
    """Refuse an output path that cannot be written (a folder, or in a missing/read-only folder)."""
    target = Path(path)
    if str(path) == "":
        raise InputError(option, str(path), "a file path")
    if target.is_dir():
        raise InputError(option, str(path), "a file path, not a folder")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(option, str(path), "a file in an existing folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(option, str(path), "a file in a folder you can write to")
    return target


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *, prefix: str = ".") -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder, ``fsync`` and
    ``os.replace``: ``path`` ends up with either its old content or the whole new one. On any
    error (full disk, Ctrl-C) the temporary file is removed and the error re-raised. The file gets
    the usual mode (0666 minus the umask; mkstemp alone would give 0600)."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f"{prefix}{target.name}.", suffix=".tmp", dir=folder)
        interrupts.register_temp(tmp)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        with interrupts.file_guard():  # noted first: a stop right after the rename removes it
            interrupts.note_written(target)
            os.replace(tmp, target)
            interrupts.unregister_temp(tmp)
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            interrupts.unregister_temp(tmp)
        raise
    return target


def write_text_atomic(option: str, path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to a checked ``path`` atomically; an OSError becomes an InputError
    naming ``option``."""
    target = check_target(option, path)
    try:
        return atomic_write_bytes(target, text.encode("utf-8"))
    except OSError as exc:
        raise InputError(option, str(path), "a writable file", exc.strerror) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
