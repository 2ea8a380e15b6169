"""The input hash of a bridge and the canonical JSON that the hash and result.json are made of.

Input hash = SHA-256 of the canonical JSON of: the row as validated project data (after merging
the defaults file), the digests of every train file the row uses, the digest of every non-train
file under ``standards/`` (rule-pack data), the bridgecheck version, the result schema and the
name of the check function (``bridgecheck.check`` for the default). A bridge whose stored hash
equals this one and whose outputs are intact is not checked again.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from bridgecheck import __version__
from bridgecheck.batch.layout import RESULT_SCHEMA

__all__ = [
    "DEFAULT_CHECK_NAME",
    "canonical_json",
    "check_fn_name",
    "file_digest",
    "input_hash",
    "plain_json",
    "sha256_hex",
    "standards_digest",
    "train_files",
]

#: Name of the default check function in the hash (kept when the function moves).
DEFAULT_CHECK_NAME = "bridgecheck.check"


# --------------------------------------------------------------------------- canonical JSON
def plain_json(x: Any) -> Any:
    """Plain JSON values: numpy scalars/arrays → Python, non-finite floats → None, keys → str."""
    if x is None or isinstance(x, (bool, str)):
        return str(x) if isinstance(x, str) and type(x) is not str else x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, Mapping):
        return {str(k): plain_json(val) for k, val in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain_json(val) for val in x]
    if hasattr(x, "tolist"):  # numpy scalar or array
        return plain_json(x.tolist())
    if hasattr(x, "item"):
        return plain_json(x.item())
    return str(x)


def canonical_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, repr floats (shortest round trip), NaN/inf → null."""
    return (
        json.dumps(plain_json(obj), sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False)
        + "\n"
    )


# --------------------------------------------------------------------------- digests
def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


_DIGESTS: dict[tuple[str, float, int], str] = {}


def file_digest(path: Path) -> str:
    """SHA-256 of a file, remembered per (path, modification time, size)."""
    st = path.stat()
    key = (str(path.resolve()), st.st_mtime, st.st_size)
    if key not in _DIGESTS:
        _DIGESTS[key] = sha256_hex(path.read_bytes())
    return _DIGESTS[key]


def standards_digest() -> str:
    """Digest of every file under ``standards/`` except the train library (hashed per train)."""
    from bridgecheck.runtime.resources import standards_dir

    root = standards_dir()
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.is_file()):
        rel = f.relative_to(root).as_posix()
        if rel.startswith("trains/") or "__pycache__" in rel:
            continue
        h.update(rel.encode() + b"\0" + file_digest(f).encode() + b"\n")
    return h.hexdigest()


def train_files(data: Mapping[str, Any]) -> list[Path]:
    """Data files behind the row's trains (library files or user train files)."""
    from bridgecheck.model.train_library import HSLM_A_NAMES, _library_files
    from bridgecheck.runtime.resources import standards_dir

    library = {name.upper(): Path(f) for name, f in _library_files().items()}
    trains_dir = standards_dir() / "trains"
    out: list[Path] = []
    for t in data.get("trains", []) or []:
        name = str(t.get("name", ""))
        key = name.strip().upper()
        if key in HSLM_A_NAMES or key == "HSLM-B":
            out.append(trains_dir / "hslm.toml")
        elif key in library:
            out.append(library[key])
        elif Path(name).suffix.lower() in (".toml", ".csv") and Path(name).is_file():
            out.append(Path(name))
        else:
            out.extend(sorted(trains_dir.rglob("*.toml")))
    return out


# --------------------------------------------------------------------------- the hash
def check_fn_name(fn: Callable[..., Any] | None) -> str:
    """The check function's name as it enters the hash and the manifest (``engine``)."""
    if fn is None:
        return DEFAULT_CHECK_NAME
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"


def input_hash(
    data: Mapping[str, Any],
    project: Any,
    base: Path,
    std_digest: str | None = None,
    engine: str = "",
) -> str:
    """SHA-256 of the row's project data, its train files, the rule-pack data and the version
    (see the module docstring). ``project`` and ``base`` are not hashed: the validated data and
    the resolved train files already say everything they hold."""
    doc = {
        "data": plain_json(data),
        "version": __version__,
        "schema": RESULT_SCHEMA,
        "standards": std_digest if std_digest is not None else standards_digest(),
        "trains": [file_digest(f) for f in train_files(data)],
        "engine": engine,
    }
    return sha256_hex(canonical_json(doc).encode())
