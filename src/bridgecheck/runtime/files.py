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
import secrets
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
    the usual mode (0666 minus the umask; mkstemp would give 0600).

    The temporary name is chosen and registered with :mod:`~bridgecheck.runtime.interrupts`
    before the file is created (exclusively), so a stop at any moment — even between the
    creation and the assignment of its name — finds it and removes it."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    tmp: Path | None = None
    try:
        fd = -1
        for _ in range(_NAME_TRIES):
            tmp = folder / f"{prefix}{target.name}.{secrets.token_hex(5)}.tmp"
            interrupts.register_temp(tmp)
            try:
                fd = os.open(tmp, _CREATE_FLAGS, 0o666)  # the umask applies: the usual mode
                break
            except FileExistsError:
                interrupts.unregister_temp(tmp)
                tmp = None
        if tmp is None:
            raise FileExistsError(f"no free temporary name next to {target}")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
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


def temp_folder(prefix: str) -> str:
    """A new private folder (0700) in the system's temporary folder whose name is registered
    with :mod:`~bridgecheck.runtime.interrupts` before it is created (as in
    :func:`atomic_write_bytes`): a stop at any moment removes it. The caller unregisters it
    when it removes it."""
    root = Path(tempfile.gettempdir())
    for _ in range(_NAME_TRIES):
        path = root / f"{prefix}{secrets.token_hex(5)}"
        interrupts.register_temp(path)
        try:
            os.mkdir(path, 0o700)
        except FileExistsError:
            interrupts.unregister_temp(path)
            continue
        except OSError:
            interrupts.unregister_temp(path)
            raise
        return str(path)
    raise FileExistsError(f"no free temporary folder name {prefix}… in {root}")


def write_text_atomic(option: str, path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to a checked ``path`` atomically; an OSError becomes an InputError
    naming ``option``."""
    target = check_target(option, path)
    try:
        return atomic_write_bytes(target, text.encode("utf-8"))
    except OSError as exc:
        raise InputError(option, str(path), "a writable file", exc.strerror) from None


#: Names tried before giving up (random 40-bit suffixes: a clash is already unlikely).
_NAME_TRIES = 100
#: Create a new file, never open an existing one (O_BINARY: Windows).
_CREATE_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
