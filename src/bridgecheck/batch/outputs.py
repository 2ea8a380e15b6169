"""A bridge's output folder: atomic writes, the manifest written last, and completeness.

Every file is written atomically (temporary file in the same folder, ``fsync``, ``os.replace``):
an interruption (Ctrl-C, a killed worker, a full disk) leaves either the previous complete file
or the new complete file, never a partial one. ``manifest.json`` is written last and holds the
input hash and the SHA-256 of every output, so a bridge is *complete* only when its manifest
exists, its input hash matches and every output still has the recorded hash.
"""

from __future__ import annotations

import contextlib
import errno
import json
from collections.abc import Iterable, Mapping
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from bridgecheck import __version__
from bridgecheck.batch.hashing import file_digest, plain_json, sha256_hex
from bridgecheck.batch.inventory import BridgeRow
from bridgecheck.batch.layout import (
    MANIFEST_FILE,
    RESULT_FILE,
    RESULT_SCHEMA,
    TMP_PREFIX,
    report_file,
)
from bridgecheck.batch.outcomes import BridgeOutcome

__all__ = [
    "FATAL_ERRNOS",
    "atomic_write_bytes",
    "bridges_done",
    "clean_temp",
    "manifest_current",
    "outcome_from_result",
    "outputs_complete",
    "utc_now",
    "write_outputs",
]

#: Write errors after which no other bridge can be written either: the run stops.
FATAL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS})


def utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder + ``os.replace``.

    On any error (full disk, Ctrl-C) the temporary file is removed and ``path`` keeps its old
    content (or stays absent).
    """
    from bridgecheck.runtime.files import atomic_write_bytes as _atomic

    _atomic(path, data, prefix=TMP_PREFIX)


def clean_temp(folder: Path) -> None:
    """Remove temporary files left by a killed run (SIGKILL skips the cleanup above)."""
    if folder.is_dir():
        for f in folder.glob(f"{TMP_PREFIX}*"):
            with contextlib.suppress(OSError):
                f.unlink()


def outputs_complete(row: BridgeRow, folder: Path, report_format: str | None, engine: str) -> bool:
    """The folder holds this row's complete outputs (see the module docstring)."""
    outputs = _current_outputs(row, folder, report_format, engine)
    if outputs is None:
        return False
    return all(_has_digest(folder / name, digest) for name, digest in outputs.items())


def manifest_current(row: BridgeRow, folder: Path, report_format: str | None, engine: str) -> bool:
    """The folder's manifest is this row's (input hash, engine) and lists every output asked
    for: :func:`outputs_complete` without reading the outputs back (cheap enough to count the
    bridges done at a stop)."""
    return _current_outputs(row, folder, report_format, engine) is not None


def bridges_done(
    rows: Iterable[BridgeRow], outdir: Path, report_format: str | None, engine: str
) -> int:
    """How many of ``rows`` have a current manifest in ``outdir`` (see :func:`manifest_current`):
    what the disk holds, not what a progress record last said (a stop can fall between a
    manifest's rename and the record)."""
    return sum(manifest_current(r, outdir / r.id, report_format, engine) for r in rows)


def _current_outputs(
    row: BridgeRow, folder: Path, report_format: str | None, engine: str
) -> dict[str, str] | None:
    """The manifest's ``outputs`` (file name -> SHA-256) when the manifest is this row's and
    lists every output asked for; else None."""
    try:
        man = json.loads((folder / MANIFEST_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if (
        not isinstance(man, dict)
        or man.get("input_hash") != row.input_hash
        or man.get("engine") != engine
    ):
        return None
    outputs = man.get("outputs")
    if not isinstance(outputs, dict) or RESULT_FILE not in outputs:
        return None
    if report_format and report_file(report_format) not in outputs:
        return None
    return outputs


def _has_digest(path: Path, digest: str) -> bool:
    try:
        return file_digest(path) == digest
    except OSError:
        return False


def outcome_from_result(row: BridgeRow, folder: Path, state: str) -> BridgeOutcome:
    """The outcome of a bridge read back from its ``result.json``."""
    doc = json.loads((folder / RESULT_FILE).read_text(encoding="utf-8"))
    b = doc.get("bridge", {})
    return BridgeOutcome(
        id=row.id,
        line=row.line,
        state=state,
        status=doc.get("status", ""),
        summary=doc.get("summary", {}),
        passages=row.passages,
        span_m=b.get("span_m"),
        first_frequency_hz=b.get("first_frequency_hz"),
    )


def write_outputs(
    row: BridgeRow,
    folder: Path,
    payload: Mapping[str, Any],
    report_format: str | None,
    backend: str,
    started: str,
    engine: str,
) -> BridgeOutcome:
    """Write result, report, then manifest (each atomically). Raises OSError on a write error.

    A report that failed to render leaves no manifest: the bridge is incomplete and the next
    run redoes it.
    """
    folder.mkdir(parents=True, exist_ok=True)
    outputs: dict[str, str] = {}
    atomic_write_bytes(folder / RESULT_FILE, payload["json"])
    outputs[RESULT_FILE] = sha256_hex(payload["json"])
    if payload.get("report") is not None and report_format:
        name = report_file(report_format)
        atomic_write_bytes(folder / name, payload["report"])
        outputs[name] = sha256_hex(payload["report"])
    if payload.get("report_error"):
        (folder / MANIFEST_FILE).unlink(missing_ok=True)
        return replace(outcome_from_result(row, folder, "error"), error=payload["report_error"])
    manifest = {
        "id": row.id,
        "input_hash": row.input_hash,
        "bridgecheck_version": __version__,
        "result_schema": RESULT_SCHEMA,
        "outputs": outputs,
        "status": payload["status"],
        "backend": backend,
        "started_utc": started,
        "engine": engine,
        "finished_utc": utc_now(),
        "timings_s": payload.get("timings", {}),
        "inventory_row": row.line,
    }
    atomic_write_bytes(
        folder / MANIFEST_FILE,
        json.dumps(plain_json(manifest), sort_keys=True, indent=1).encode(),
    )
    return outcome_from_result(row, folder, "checked")
