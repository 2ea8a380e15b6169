"""Line-scale batch checking: one inventory CSV row per bridge, resumable, on any executor.

``bridgecheck batch INVENTORY.csv -o OUTDIR`` (see :mod:`bridgecheck.cli.batch`) or
:func:`run_batch` checks every bridge of a line with :func:`bridgecheck.check` and writes

- ``OUTDIR/<id>/result.json``: every CheckResult (``as_dict``), the governing values per train and
  a summary block; no timestamps, sorted keys, shortest round-trip floats (``repr``), so the same
  inputs give byte-identical files on one process or many;
- ``OUTDIR/<id>/report.pdf`` (or ``.html``): the design-check report (``write_report``);
- ``OUTDIR/<id>/manifest.json``: the input hash, the SHA-256 of every output, version, backend and
  timestamps; written last, so a bridge is *complete* only when its manifest exists, its input
  hash matches and every output still has the recorded hash;
- ``OUTDIR/summary.csv`` and ``OUTDIR/summary.pdf``: bridges ranked by governing utilisation,
  every failure, every bad row with its error.

Every file is written atomically (temporary file in the same folder, ``fsync``, ``os.replace``):
an interruption (Ctrl-C, a killed worker, a full disk) leaves either the previous complete file
or the new complete file, never a partial one. A rerun skips complete bridges whose input hash
has not changed and redoes the rest.

Input hash = SHA-256 of: the row as validated project data (after merging the defaults file),
the bytes of every train file the row uses, every non-train file under ``standards/`` (rule-pack
data), the bridgecheck version, the result schema and the name of the check function.

Inventory columns (one row per bridge; the header names the columns, any order; ``#`` lines and
blank lines are skipped; UTF-8, comma-separated, cells with commas quoted):

==================== ========= ==========================================================
column               required  meaning
==================== ========= ==========================================================
id                   yes       folder name: letters, digits, ``.``, ``_``, ``-`` (≤ 100)
span_m               yes       span L [m]
EI_Nm2               one of    bending stiffness [N·m²], or E_Pa [Pa] with I_m4 [m⁴]
E_Pa, I_m4
mass_kg_per_m        one of    mass per metre [kg/m], or first_frequency_hz [Hz]
first_frequency_hz             (both: they must agree within 1 %)
damping_ratio        yes       fraction of critical, e.g. 0.02
track                yes       ballasted | ballastless
max_line_speed_kmh   yes       maximum line speed [km/h]; checked to 1.2× (EN 1991-2 6.4.6.2)
trains               yes       ``;``-separated library names; ``HSLM-A1..A10`` ranges;
                               ``NAME:CARS`` (e.g. ``CRH3:8``); or a .toml/.csv train file
                               (relative to the inventory)
name, type           no        bridge name; EN 1991-2 Table 6.6 bridge type
n_modes              no        modes kept
speeds_kmh           no        ``FROM..TO`` or ``v1;v2;...`` [km/h]; empty: EN 1991-2 range
speed_step_kmh       no        step of a ``FROM..TO`` or of the default range (default 1)
model                no        corrected_moving_load (default) | moving_load | moving_mass |
                               sprung_mass | vbi
cross_check          no        none | vbi
standards            no        ``;``-separated rule packs, e.g. ``EN1991-2;EN1990-A2``
track_maintenance    no        careful | standard
==================== ========= ==========================================================

Row numbers in messages are line numbers of the file (the header is row 1).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import hashlib
import io
import json
import math
import os  # noqa: F401  (the tests patch os.replace / os.fsync through this module)
import re
import tempfile
import time
import traceback
from collections import deque
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from bridgecheck import __version__
from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.model import validate as v

__all__ = [
    "RESULT_SCHEMA",
    "BatchProgress",
    "BatchSummary",
    "BridgeOutcome",
    "BridgeRow",
    "Inventory",
    "RowError",
    "atomic_write_bytes",
    "canonical_json",
    "input_hash",
    "load_inventory",
    "parse_trains_cell",
    "result_document",
    "run_batch",
]

#: Version of the result.json layout (part of the input hash: a new layout redoes every bridge).
RESULT_SCHEMA = 1
RESULT_FILE = "result.json"
MANIFEST_FILE = "manifest.json"
TMP_PREFIX = ".bc-tmp-"

REQUIRED_COLUMNS = ("id", "span_m", "damping_ratio", "track", "max_line_speed_kmh", "trains")
STIFFNESS_COLUMNS = ("EI_Nm2", "E_Pa", "I_m4")
MASS_COLUMNS = ("mass_kg_per_m", "first_frequency_hz")
OPTIONAL_COLUMNS = (
    "name",
    "type",
    "n_modes",
    "speeds_kmh",
    "speed_step_kmh",
    "model",
    "cross_check",
    "standards",
    "track_maintenance",
)
ALL_COLUMNS = (
    REQUIRED_COLUMNS[:2]
    + STIFFNESS_COLUMNS
    + MASS_COLUMNS
    + REQUIRED_COLUMNS[2:]
    + OPTIONAL_COLUMNS
)
_NUMERIC = {
    "span_m": "m",
    "EI_Nm2": "N·m²",
    "E_Pa": "Pa",
    "I_m4": "m⁴",
    "mass_kg_per_m": "kg/m",
    "first_frequency_hz": "Hz",
    "damping_ratio": "fraction of critical, e.g. 0.02",
    "max_line_speed_kmh": "km/h",
    "speed_step_kmh": "km/h",
}
_BRIDGE_COLUMNS = (
    "name",
    "span_m",
    "EI_Nm2",
    "E_Pa",
    "I_m4",
    "mass_kg_per_m",
    "first_frequency_hz",
    "damping_ratio",
    "track",
    "type",
    "n_modes",
)
_ANALYSIS_COLUMNS = ("max_line_speed_kmh", "model", "cross_check", "track_maintenance")
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
_MAX_RANGE = 100
#: Default lower end of the checked speeds [km/h]: 40 m/s (EN 1991-2 6.4.6.2), as project.py.
_DEFAULT_LOW_KMH = 144.0

CheckFn = Callable[..., Any]
RenderFn = Callable[..., Any]


# ====================================================================================== inventory
@dataclass(frozen=True)
class BridgeRow:
    """One valid inventory row.

    Attributes:
        id: the bridge id (output folder name).
        line: line number in the inventory file.
        data: the project mapping given to :func:`bridgecheck.model.project.project_from_mapping`.
        project: the validated project.
        input_hash: see the module docstring.
        passages: nominal passages of the main sweep (trains × speeds).
    """

    id: str
    line: int
    data: Mapping[str, Any]
    project: Any
    input_hash: str
    passages: int


@dataclass(frozen=True)
class RowError:
    """A bad inventory row: reported in the summary, the other rows still run."""

    id: str
    line: int
    error: str
    column: str = ""


@dataclass(frozen=True)
class Inventory:
    path: str
    rows: tuple[BridgeRow, ...]
    errors: tuple[RowError, ...]

    @property
    def passages(self) -> int:
        return sum(r.passages for r in self.rows)


def _where(line: int, rid: str | None, column: str) -> str:
    who = f" (id {rid!r})" if rid else ""
    return f"row {line}{who}, column {column}"


def _number(cell: str, where: str, column: str) -> float:
    unit = _NUMERIC.get(column, "")
    text = cell.strip()
    try:
        val = float(text)
    except ValueError:
        hint = "use a decimal point, not a comma" if re.fullmatch(r"-?\d+,\d+", text) else None
        raise InputError(where, cell, f"a number ({unit})" if unit else "a number", hint) from None
    if not math.isfinite(val):
        raise InputError(where, cell, f"a finite number ({unit})" if unit else "a finite number")
    return val


def _integer(cell: str, where: str, lo: int, hi: int) -> int:
    try:
        val = int(cell.strip())
    except ValueError:
        raise InputError(where, cell, f"an integer in [{lo}, {hi}]") from None
    if not lo <= val <= hi:
        raise InputError(where, cell, f"an integer in [{lo}, {hi}]")
    return val


def parse_trains_cell(cell: str, where: str = "trains") -> list[dict[str, Any]]:
    """``"HSLM-A1..A10"``, ``"CRH3;ICE2"``, ``"CRH3:8"`` → ``[[trains]]`` tables.

    Separators ``;`` (or ``,`` inside a quoted cell). A range ``PREFIXa..[PREFIX]b`` expands to
    ``PREFIXa … PREFIXb`` (at most 100 names). ``NAME:CARS`` sets the number of cars.
    Names are checked against the library when the project is built.
    """
    tokens = [t.strip() for t in re.split(r"[;,]", cell)]
    if not cell.strip() or any(not t for t in tokens):
        raise InputError(
            where,
            cell,
            "train names separated by ';', e.g. 'HSLM-A1..A10' or 'CRH3;ICE2' (no empty names)",
        )
    out: list[dict[str, Any]] = []
    for tok in tokens:
        if ".." in tok:
            out.extend({"name": n} for n in _expand_range(tok, cell, where))
            continue
        name, cars = tok, None
        if ":" in tok and not re.match(r"^[A-Za-z]:[\\/]", tok):  # not a Windows drive path
            name, _, cars_txt = tok.rpartition(":")
            name = name.strip()
            try:
                cars = int(cars_txt.strip())
            except ValueError:
                cars = 0
            if not 1 <= cars <= 40:
                raise InputError(
                    where, tok, "NAME:CARS with CARS an integer in [1, 40], e.g. 'CRH3:8'"
                )
            if not name:
                raise InputError(where, tok, "NAME:CARS, e.g. 'CRH3:8'")
        t: dict[str, Any] = {"name": name}
        if cars is not None:
            t["cars"] = cars
        out.append(t)
    return out


def _expand_range(tok: str, cell: str, where: str) -> list[str]:
    allowed = "a range such as 'HSLM-A1..A10' (same prefix, increasing numbers, at most 100)"
    left, _, right = (s.strip() for s in tok.partition(".."))
    ml = re.fullmatch(r"(.*?)(\d+)", left)
    mr = re.fullmatch(r"(.*?)(\d+)", right)
    if not ml or not mr or not ml.group(1):
        raise InputError(where, tok, allowed)
    prefix, a = ml.group(1), int(ml.group(2))
    rprefix, b = mr.group(1), int(mr.group(2))
    if rprefix and not prefix.upper().endswith(rprefix.upper()):
        raise InputError(where, tok, allowed, f"{rprefix!r} is not the end of {prefix!r}")
    if b < a or b - a >= _MAX_RANGE:
        raise InputError(where, tok, allowed)
    return [f"{prefix}{i}" for i in range(a, b + 1)]


def _speeds_cell(cell: str, step_cell: str, vmax: float | None, where: str, where_step: str) -> Any:
    step = None
    if step_cell.strip():
        step = _number(step_cell, where_step, "speed_step_kmh")
        if step <= 0:
            raise InputError(where_step, step_cell, "a number > 0 (km/h)")
    text = cell.strip()
    if not text:
        if step is None:
            return None  # project default: EN 1991-2 range at 1 km/h
        if vmax is None or vmax <= 0:
            return None  # max_line_speed_kmh is bad: its own error is raised by the project
        hi = 1.2 * vmax
        return {"from": min(_DEFAULT_LOW_KMH, hi), "to": hi, "step": step}
    if ".." in text:
        lo_t, _, hi_t = text.partition("..")
        lo = _number(lo_t, where, "speeds_kmh") if lo_t.strip() else None
        hi = _number(hi_t, where, "speeds_kmh") if hi_t.strip() else None
        if lo is None or hi is None:
            raise InputError(where, cell, "FROM..TO in km/h (e.g. 144..360) or v1;v2;...")
        return {"from": lo, "to": hi, "step": 1.0 if step is None else step}
    if step is not None:
        raise InputError(
            where_step,
            step_cell,
            "empty when speeds_kmh is a list of speeds",
            "a step only applies to a FROM..TO range or the default range",
        )
    return [_number(t, where, "speeds_kmh") for t in re.split(r"[;,]", text) if t.strip()] or None


_FIELD_TO_COLUMN = {
    **{f"bridge.{c}": c for c in _BRIDGE_COLUMNS},
    **{f"analysis.{c}": c for c in _ANALYSIS_COLUMNS},
    "analysis.standards": "standards",
    "analysis.speeds_kmh": "speeds_kmh",
    "trains": "trains",
}


def _column_of(field_name: str, step_given: bool) -> str | None:
    """Inventory column an InputError field of project_from_mapping refers to (None: defaults)."""
    if field_name in _FIELD_TO_COLUMN:
        return _FIELD_TO_COLUMN[field_name]
    if field_name.startswith("trains"):
        return "trains"
    if field_name.startswith("analysis.speeds_kmh"):
        if field_name.endswith(".step") and step_given:
            return "speed_step_kmh"
        return "speeds_kmh"
    if field_name.startswith("bridge."):
        return field_name.split(".", 1)[1]
    return None


def _merge(defaults: Mapping[str, Any], row: Mapping[str, Any]) -> dict[str, Any]:
    """Row values override the defaults file, table by table (``trains`` as a whole)."""
    out: dict[str, Any] = {
        k: (dict(val) if isinstance(val, Mapping) else val) for k, val in defaults.items()
    }
    for key, val in row.items():
        if isinstance(val, Mapping) and isinstance(out.get(key), dict):
            out[key].update(val)
        else:
            out[key] = val
    return out


def load_defaults(path: str | Path) -> dict[str, Any]:
    """A project-like TOML whose tables apply to every row unless the row overrides them."""
    import tomllib

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("--defaults", str(p), "an existing .toml file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("--defaults", str(p), "a readable UTF-8 file", str(exc)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError("--defaults", str(p), "valid TOML", str(exc)) from None
    from bridgecheck.model.project import _TOP

    v.known_keys("defaults", data, _TOP)
    return data


def load_inventory(
    path: str | Path, defaults: Mapping[str, Any] | None = None, *, check_fn: CheckFn | None = None
) -> Inventory:
    """Read and validate the inventory: good rows become projects, bad rows RowErrors.

    A bad header (unknown or duplicate column, a required column missing) or an unreadable file
    raises :class:`InputError`: nothing can be checked. ``check_fn`` only enters the input hash.
    """
    from bridgecheck.model.project import project_from_mapping

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("inventory", str(p), "an existing CSV file") from None
    except UnicodeDecodeError:
        raise InputError("inventory", str(p), "UTF-8 text") from None
    except OSError as exc:
        raise InputError("inventory", str(p), "a readable file", exc.strerror) from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())]
    body = [(n, ln) for n, ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise InputError("inventory", str(p), "a header row and at least one bridge row")
    reader = csv.reader(io.StringIO("\n".join(ln for _, ln in body)), strict=True)
    try:
        records = list(reader)
    except csv.Error as exc:
        raise InputError("inventory", str(p), "well-formed CSV", str(exc)) from None
    if len(records) != len(body):
        raise InputError("inventory", str(p), "one bridge per line (no line breaks inside cells)")
    header = [h.strip() for h in records[0]]
    _check_header(header, p.name)
    defaults = dict(defaults or {})
    base = p.parent
    std_digest = _standards_digest()
    engine = _fn_name(check_fn)
    rows: list[BridgeRow] = []
    errors: list[RowError] = []
    seen: dict[str, int] = {}
    for (line, _), rec in zip(body[1:], records[1:]):
        cells = dict(zip(header, rec))
        rid = cells.get("id", "").strip()
        try:
            if len(rec) != len(header):
                raise InputError(
                    f"row {line}", f"{len(rec)} cells", f"{len(header)} cells, as the header"
                )
            data = _row_mapping(cells, line, base)
            if rid.lower() in seen:
                raise InputError(
                    _where(line, rid, "id"),
                    rid,
                    f"a unique id (already used on row {seen[rid.lower()]})",
                )
            merged = _merge(defaults, data)
            step_given = bool(cells.get("speed_step_kmh", "").strip())
            try:
                project = project_from_mapping(merged, base_dir=base)
            except InputError as exc:
                col = _column_of(exc.field, step_given)
                where = (
                    _where(line, rid, col)
                    if col
                    else f"row {line} (id {rid!r}), defaults file {exc.field}"
                )
                value = exc.value  # the cell as written, except the single train named
                if col and col != "trains" and col in cells:
                    value = cells[col]
                raise InputError(where, value, exc.allowed, exc.hint) from None
            seen[rid.lower()] = line
            h = input_hash(merged, project, base, std_digest, engine)
            n = len(project.trains) * len(project.analysis.speeds)
            rows.append(
                BridgeRow(
                    id=rid,
                    line=line,
                    data=_canon(merged),
                    project=project,
                    input_hash=h,
                    passages=n,
                )
            )
        except BridgecheckError as exc:
            col = ""
            if isinstance(exc, InputError):
                m = re.search(r"column (\S+)$", exc.field)
                col = m.group(1) if m else ""
            errors.append(RowError(id=rid, line=line, error=str(exc), column=col))
    return Inventory(path=str(p), rows=tuple(rows), errors=tuple(errors))


def _check_header(header: list[str], fname: str) -> None:
    for i, col in enumerate(header):
        if not col:
            raise InputError(f"{fname} header", f"(empty column {i + 1})", "a column name")
        if col not in ALL_COLUMNS:
            raise InputError(
                f"{fname} header",
                col,
                "one of " + ", ".join(ALL_COLUMNS),
                v.did_you_mean(col, ALL_COLUMNS),
            )
        if header.count(col) > 1:
            raise InputError(f"{fname} header", col, "each column once")
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise InputError(
            f"{fname} header",
            ",".join(header),
            "columns " + ", ".join(REQUIRED_COLUMNS) + f" (missing: {', '.join(missing)})",
        )
    if "EI_Nm2" not in header and not ("E_Pa" in header and "I_m4" in header):
        raise InputError(f"{fname} header", ",".join(header), "a column EI_Nm2, or E_Pa and I_m4")
    if not any(c in header for c in MASS_COLUMNS):
        raise InputError(
            f"{fname} header", ",".join(header), "a column mass_kg_per_m or first_frequency_hz"
        )


def _row_mapping(cells: Mapping[str, str], line: int, base: Path) -> dict[str, Any]:
    """Cells → project mapping, every cell checked with a message naming row, column, value."""
    rid = cells.get("id", "").strip()
    w = lambda col: _where(line, rid, col)  # noqa: E731
    if not _ID_RE.match(rid):
        raise InputError(
            w("id"),
            cells.get("id", ""),
            "letters, digits, '.', '_' or '-' (starting with a letter or digit, "
            "at most 100 characters)",
        )
    for col in REQUIRED_COLUMNS:
        if not cells.get(col, "").strip():
            raise InputError(w(col), cells.get(col, ""), "a value (required column)")
    bridge: dict[str, Any] = {}
    for col in (
        "span_m",
        "EI_Nm2",
        "E_Pa",
        "I_m4",
        "mass_kg_per_m",
        "first_frequency_hz",
        "damping_ratio",
    ):
        cell = cells.get(col, "")
        if cell.strip():
            bridge[col] = _number(cell, w(col), col)
    if "EI_Nm2" not in bridge and not ("E_Pa" in bridge and "I_m4" in bridge):
        col = (
            "EI_Nm2"
            if "E_Pa" not in bridge and "I_m4" not in bridge
            else ("I_m4" if "E_Pa" in bridge else "E_Pa")
        )
        raise InputError(w(col), cells.get(col, ""), "EI_Nm2, or both E_Pa and I_m4 (numbers > 0)")
    if not any(c in bridge for c in MASS_COLUMNS):
        col = "mass_kg_per_m" if "mass_kg_per_m" in cells else "first_frequency_hz"
        raise InputError(w(col), cells.get(col, ""), "mass_kg_per_m or first_frequency_hz (> 0)")
    bridge["track"] = cells["track"].strip()
    bridge["name"] = cells.get("name", "").strip() or rid
    if cells.get("type", "").strip():
        bridge["type"] = cells["type"].strip()
    if cells.get("n_modes", "").strip():
        bridge["n_modes"] = _integer(cells["n_modes"], w("n_modes"), 1, 200)
    analysis: dict[str, Any] = {}
    vmax = _number(cells["max_line_speed_kmh"], w("max_line_speed_kmh"), "max_line_speed_kmh")
    analysis["max_line_speed_kmh"] = vmax
    speeds = _speeds_cell(
        cells.get("speeds_kmh", ""),
        cells.get("speed_step_kmh", ""),
        vmax,
        w("speeds_kmh"),
        w("speed_step_kmh"),
    )
    if speeds is not None:
        analysis["speeds_kmh"] = speeds
    for col in ("model", "cross_check", "track_maintenance"):
        if cells.get(col, "").strip():
            analysis[col] = cells[col].strip()
    if cells.get("standards", "").strip():
        std = [s.strip() for s in re.split(r"[;,]", cells["standards"])]
        if any(not s for s in std):
            raise InputError(
                w("standards"),
                cells["standards"],
                "rule pack names separated by ';', e.g. 'EN1991-2;EN1990-A2'",
            )
        analysis["standards"] = std
    trains = parse_trains_cell(cells["trains"], w("trains"))
    for t in trains:  # train files are relative to the inventory
        name = t["name"]
        if Path(name).suffix.lower() in (".toml", ".csv") and not Path(name).is_absolute():
            t["name"] = str((base / name).resolve())
    return {
        "project": {"name": bridge["name"], "reference": rid},
        "bridge": bridge,
        "trains": trains,
        "analysis": analysis,
    }


# ========================================================================================== hashing
def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


_DIGESTS: dict[tuple[str, float, int], str] = {}


def _file_digest(path: Path) -> str:
    st = path.stat()
    key = (str(path.resolve()), st.st_mtime, st.st_size)
    if key not in _DIGESTS:
        _DIGESTS[key] = _sha256(path.read_bytes())
    return _DIGESTS[key]


def _standards_digest() -> str:
    """Digest of every file under ``standards/`` except the train library (hashed per train)."""
    from bridgecheck.runtime.resources import standards_dir

    root = standards_dir()
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.is_file()):
        rel = f.relative_to(root).as_posix()
        if rel.startswith("trains/") or "__pycache__" in rel:
            continue
        h.update(rel.encode() + b"\0" + _file_digest(f).encode() + b"\n")
    return h.hexdigest()


def _train_files(data: Mapping[str, Any]) -> list[Path]:
    """Data files behind the row's trains (library files or user train files)."""
    from bridgecheck.model.train_library import HSLM_A_NAMES
    from bridgecheck.runtime.resources import standards_dir

    try:
        from bridgecheck.model.train_library import _library_files

        lib = {k.upper(): f for k, f in _library_files().items()}
    except ImportError:  # pragma: no cover - library layout changed: hash the whole library
        lib = {}
    out: list[Path] = []
    for t in data.get("trains", []) or []:
        name = str(t.get("name", ""))
        key = name.strip().upper()
        if key in HSLM_A_NAMES or key == "HSLM-B":
            out.append(standards_dir() / "trains" / "hslm.toml")
        elif key in lib:
            out.append(Path(lib[key]))
        elif Path(name).suffix.lower() in (".toml", ".csv") and Path(name).is_file():
            out.append(Path(name))
        else:
            out.extend(sorted((standards_dir() / "trains").rglob("*.toml")))
    return out


def input_hash(
    data: Mapping[str, Any],
    project: Any,
    base: Path,
    std_digest: str | None = None,
    engine: str = "",
) -> str:
    """SHA-256 of the row's project data, its train files, the rule-pack data and the version."""
    doc = {
        "data": _canon(data),
        "version": __version__,
        "schema": RESULT_SCHEMA,
        "standards": std_digest if std_digest is not None else _standards_digest(),
        "trains": [_file_digest(f) for f in _train_files(data)],
        "engine": engine,
    }
    return _sha256(canonical_json(doc).encode())


def _fn_name(fn: Callable[..., Any] | None) -> str:
    if fn is None:
        return "bridgecheck.check"
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"


# ======================================================================================== writing
def _canon(x: Any) -> Any:
    """Plain JSON values: numpy scalars/arrays → Python, non-finite floats → None, keys → str."""
    if x is None or isinstance(x, (bool, str)):
        return str(x) if isinstance(x, str) and type(x) is not str else x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, Mapping):
        return {str(k): _canon(val) for k, val in x.items()}
    if isinstance(x, (list, tuple)):
        return [_canon(val) for val in x]
    if hasattr(x, "tolist"):  # numpy scalar or array
        return _canon(x.tolist())
    if hasattr(x, "item"):
        return _canon(x.item())
    return str(x)


def canonical_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, repr floats (shortest round trip), NaN/inf → null."""
    return (
        json.dumps(_canon(obj), sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False)
        + "\n"
    )


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder + ``os.replace``.

    On any error (full disk, Ctrl-C) the temporary file is removed and ``path`` keeps its old
    content (or stays absent).
    """
    from bridgecheck.runtime.files import atomic_write_bytes as _atomic

    _atomic(path, data, prefix=TMP_PREFIX)


def _clean_temp(folder: Path) -> None:
    """Remove temporary files left by a killed run (SIGKILL skips the cleanup above)."""
    if folder.is_dir():
        for f in folder.glob(f"{TMP_PREFIX}*"):
            try:
                f.unlink()
            except OSError:
                pass


# ===================================================================================== the task
@dataclass(frozen=True)
class _Task:
    id: str
    data: Mapping[str, Any]
    project: Any
    input_hash: str
    check_fn: CheckFn | None
    render_fn: RenderFn | None
    report_format: str | None


def _default_check(project: Any, executor: Any = None) -> Any:
    from bridgecheck.analysis.pipeline import check

    return check(project, executor=executor)


def _default_render(report: Any, path: Path, fmt: str = "pdf") -> Any:
    from bridgecheck.reporting.render import write_report

    return write_report(report, path, fmt=fmt)


def _status_str(s: Any) -> str:
    return str(getattr(s, "value", s))


def summarise_report(report: Any) -> dict[str, Any]:
    """Governing utilisation and the failures of one CheckReport (top-level results)."""
    results = list(getattr(report, "results", ()))
    util = [
        r
        for r in results
        if r.utilisation is not None and _status_str(r.status) in ("pass", "fail", "warn")
    ]
    gov = max(util, key=lambda r: r.utilisation) if util else None
    by = lambda s: [r.rule_id for r in results if _status_str(r.status) == s]  # noqa: E731
    g = dict(gov.governing) if gov is not None else {}
    return _canon(
        {
            "status": _status_str(report.status),
            "governing_utilisation": gov.utilisation if gov else None,
            "governing_rule": gov.rule_id if gov else None,
            "governing_clause": str(gov.clause) if gov else None,
            "governing_train": g.get("train"),
            "governing_speed_kmh": g.get("speed_kmh"),
            "failing_rules": by("fail"),
            "warning_rules": by("warn"),
            "error_rules": by("error"),
            "n_results": len(results),
        }
    )


def _table_records(table: Any) -> Any:
    if table is None:
        return None
    if hasattr(table, "to_dict"):
        try:
            return _canon(table.to_dict(orient="records"))
        except TypeError:
            return _canon(table.to_dict())
    return _canon(table)


def result_document(
    task_id: str, data: Mapping[str, Any], input_hash_: str, project: Any, report: Any
) -> dict[str, Any]:
    """The content of ``result.json`` (no timestamps: it is compared byte for byte)."""
    b = project.bridge
    return {
        "schema": RESULT_SCHEMA,
        "id": task_id,
        "input_hash": input_hash_,
        "bridgecheck_version": __version__,
        "input": _canon(data),
        "bridge": {
            "span_m": b.span_m,
            "EI_Nm2": b.ei_nm2,
            "mass_kg_per_m": b.mass_kg_per_m,
            "first_frequency_hz": b.frequency_hz(1),
            "damping_ratio": b.damping_ratio,
            "track": b.track,
        },
        "trains": [t.name for t in project.trains],
        "n_speeds": len(project.analysis.speeds),
        "passages": len(project.trains) * len(project.analysis.speeds),
        "status": _status_str(report.status),
        "summary": summarise_report(report),
        "results": [r.as_dict() for r in report.results],
        "governing": _table_records(getattr(report, "governing", None)),
    }


def _run_task(task: _Task) -> dict[str, Any]:
    """Worker side: check one bridge; return the outputs' bytes (the client writes them).

    Never raises for a bridge's own problem: errors come back as ``{"ok": False, ...}`` so one
    bridge cannot stop the others and the exception need not be picklable.
    """
    t0 = time.perf_counter()
    try:
        check_fn = task.check_fn or _default_check
        report = check_fn(task.project, executor="serial")
        doc = result_document(task.id, task.data, task.input_hash, task.project, report)
        payload: dict[str, Any] = {
            "ok": True,
            "json": canonical_json(doc).encode("utf-8"),
            "status": doc["status"],
            "report": None,
            "report_error": None,
        }
        t1 = time.perf_counter()
        if task.report_format:
            render = task.render_fn or _default_render
            try:
                with tempfile.TemporaryDirectory(prefix="bridgecheck-batch-") as d:
                    out = Path(d) / f"report.{task.report_format}"
                    render(report, out, fmt=task.report_format)
                    payload["report"] = out.read_bytes()
            except Exception as exc:
                payload["report_error"] = f"report: {type(exc).__name__}: {exc}"
        payload["timings"] = {"check_s": t1 - t0, "report_s": time.perf_counter() - t1}
        return payload
    except BridgecheckError as exc:
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}", "traceback": ""}
    except Exception as exc:
        return {
            "ok": False,
            "error": f"internal error ({type(exc).__name__}: {exc})",
            "traceback": traceback.format_exc(),
        }


# ======================================================================================= running
@dataclass(frozen=True)
class BatchProgress:
    """Progress of a batch run (passages of the bridges to do in this run)."""

    passages_done: int
    passages_total: int
    bridges_done: int
    bridges_total: int
    elapsed_s: float
    last_id: str = ""

    @property
    def rate_passages_per_s(self) -> float:
        return self.passages_done / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def eta_s(self) -> float | None:
        r = self.rate_passages_per_s
        return (self.passages_total - self.passages_done) / r if r > 0 else None


@dataclass(frozen=True)
class BridgeOutcome:
    """What happened to one bridge.

    ``state``: ``checked`` (ran now), ``skipped`` (complete and unchanged), ``input_error``
    (bad row), ``error`` (the check, the report or writing failed), ``not_run`` (interrupted).
    """

    id: str
    line: int
    state: str
    status: str = ""
    summary: Mapping[str, Any] = field(default_factory=dict)
    error: str = ""
    passages: int = 0
    span_m: float | None = None
    first_frequency_hz: float | None = None


@dataclass(frozen=True)
class BatchSummary:
    outdir: str
    outcomes: tuple[BridgeOutcome, ...]
    passages_run: int
    elapsed_s: float
    backend: str
    aborted: str = ""

    def count(self, state: str) -> int:
        return sum(o.state == state for o in self.outcomes)

    @property
    def rate_passages_per_s(self) -> float:
        return self.passages_run / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def exit_code(self) -> int:
        """0 every bridge checked and none fails; 1 a failure, an error or a bad row; 3 aborted."""
        if self.aborted:
            return 3
        bad = any(
            o.state in ("input_error", "error", "not_run") or o.status in ("fail", "error")
            for o in self.outcomes
        )
        return 1 if bad else 0


def _window(ex: Executor) -> int:
    """Tasks in flight: one for the serial executor, twice the workers otherwise (keeps workers
    busy while bounding memory and what a Ctrl-C throws away)."""
    from bridgecheck.runtime.executors import SerialExecutor

    if isinstance(ex, SerialExecutor):
        return 1
    n = getattr(ex, "_max_workers", None)
    if n is None:
        client = getattr(ex, "_client", None)
        try:
            n = sum(client.nthreads().values()) if client is not None else None
        except Exception:
            n = None
    return max(2 * int(n or 8), 2)


def _row_outcome(row: BridgeRow, state: str, error: str) -> BridgeOutcome:
    b = row.project.bridge
    return BridgeOutcome(
        id=row.id,
        line=row.line,
        state=state,
        status="error" if state == "error" else "",
        error=error,
        passages=row.passages,
        span_m=b.span_m,
        first_frequency_hz=float(b.frequency_hz(1)),
    )


def _outputs_complete(row: BridgeRow, folder: Path, report_format: str | None, engine: str) -> bool:
    mpath = folder / MANIFEST_FILE
    try:
        man = json.loads(mpath.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if (
        not isinstance(man, dict)
        or man.get("input_hash") != row.input_hash
        or man.get("engine") != engine
    ):
        return False
    outputs = man.get("outputs")
    if not isinstance(outputs, dict) or RESULT_FILE not in outputs:
        return False
    if report_format and f"report.{report_format}" not in outputs:
        return False
    for name, digest in outputs.items():
        f = folder / name
        try:
            if _file_digest(f) != digest:
                return False
        except OSError:
            return False
    return True


def _outcome_from_result(row: BridgeRow, folder: Path, state: str) -> BridgeOutcome:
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


_FATAL_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS}


def _write_outputs(
    row: BridgeRow,
    folder: Path,
    payload: Mapping[str, Any],
    report_format: str | None,
    backend: str,
    started: str,
    engine: str,
) -> BridgeOutcome:
    """Write result, report, then manifest (each atomically). Raises OSError on a write error."""
    folder.mkdir(parents=True, exist_ok=True)
    outputs: dict[str, str] = {}
    atomic_write_bytes(folder / RESULT_FILE, payload["json"])
    outputs[RESULT_FILE] = _sha256(payload["json"])
    if payload.get("report") is not None and report_format:
        name = f"report.{report_format}"
        atomic_write_bytes(folder / name, payload["report"])
        outputs[name] = _sha256(payload["report"])
    if payload.get("report_error"):
        # no manifest: the bridge is incomplete and the next run redoes it
        (folder / MANIFEST_FILE).unlink(missing_ok=True)
        return replace(_outcome_from_result(row, folder, "error"), error=payload["report_error"])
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
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "timings_s": payload.get("timings", {}),
        "inventory_row": row.line,
    }
    atomic_write_bytes(
        folder / MANIFEST_FILE, json.dumps(_canon(manifest), sort_keys=True, indent=1).encode()
    )
    return _outcome_from_result(row, folder, "checked")


def run_batch(
    inventory: Inventory | str | Path,
    outdir: str | Path,
    *,
    executor: Executor | None = None,
    check_fn: CheckFn | None = None,
    render_fn: RenderFn | None = None,
    progress: Callable[[BatchProgress], None] | None = None,
    report_format: str | None = "pdf",
    force: bool = False,
    defaults: Mapping[str, Any] | None = None,
    summary_pdf: bool = True,
    backend: str = "",
    max_pool_restarts: int = 2,
) -> BatchSummary:
    """Check every bridge of ``inventory``; write results, reports, manifests and the summary.

    Args:
        inventory: an :class:`Inventory` or the path of an inventory CSV.
        outdir: output folder (created).
        executor: any :class:`concurrent.futures.Executor`; None → a local process pool (every
            core, BLAS threads pinned to 1), owned and restarted if a worker dies.
        check_fn: ``check_fn(project, executor=...) -> CheckReport`` (default
            :func:`bridgecheck.check`); must be picklable for process pools (module level).
        render_fn: ``render_fn(report, path, fmt=...)`` writing the report (default
            :func:`bridgecheck.reporting.render.write_report`).
        progress: called after each bridge with a :class:`BatchProgress`.
        report_format: ``"pdf"``, ``"html"`` or None (no per-bridge report).
        force: redo every bridge even when complete.
        defaults: project tables applied to every row (only when ``inventory`` is a path).
        summary_pdf: also write ``summary.pdf`` (CSV is always written).
        max_pool_restarts: times in a row an owned process pool is restarted after a worker
            died without any bridge finishing in between; then the pending bridges are
            reported as errors.
    """
    from bridgecheck.runtime.executors import ExecutorSpec, open_executor

    t_start = time.perf_counter()
    started = datetime.now(UTC).isoformat(timespec="seconds")
    if report_format not in (None, "pdf", "html"):
        raise InputError("report format", report_format, "'pdf', 'html' or None")
    inv = (
        inventory
        if isinstance(inventory, Inventory)
        else load_inventory(inventory, defaults, check_fn=check_fn)
    )
    out = Path(outdir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            "output folder", str(out), "a folder that can be created", exc.strerror
        ) from None
    outcomes: dict[str, BridgeOutcome] = {}
    for err in inv.errors:
        outcomes[f"line{err.line}"] = BridgeOutcome(
            id=err.id, line=err.line, state="input_error", status="error", error=err.error
        )
    todo: list[BridgeRow] = []
    for row in inv.rows:
        folder = out / row.id
        _clean_temp(folder)
        if not force and _outputs_complete(row, folder, report_format, _fn_name(check_fn)):
            try:
                outcomes[row.id] = _outcome_from_result(row, folder, "skipped")
                continue
            except (OSError, ValueError):
                pass
        todo.append(row)
    total = sum(r.passages for r in todo)
    done_passages = 0
    spec = ExecutorSpec()
    backend = backend or ("process pool" if executor is None else type(executor).__name__)
    aborted = ""

    def report_progress(last: str) -> None:
        if progress is not None:
            progress(
                BatchProgress(
                    done_passages,
                    total,
                    len(todo) - len(pending_rows),
                    len(todo),
                    time.perf_counter() - t_start,
                    last,
                )
            )

    pending_rows: dict[str, BridgeRow] = {r.id: r for r in todo}
    restarts = 0
    suspects: list[str] = []  # bridges in flight when a worker died
    try:
        while pending_rows and not aborted:
            own = executor is None
            broken = False
            futures: dict[Future[Any], BridgeRow] = {}
            # after a worker died, the bridges that were in flight run one at a time first: a
            # bridge that kills its worker alone is reported, the others go on
            isolate = [pending_rows[i] for i in suspects if i in pending_rows]
            rest = [r for r in pending_rows.values() if r.id not in set(suspects)]
            suspects = []
            with open_executor(spec) if own else contextlib.nullcontext(executor) as ex:
                queue = deque(isolate + rest)
                iso_ids = {r.id for r in isolate}
                n_before = len(pending_rows)

                def limit() -> int:
                    busy = {r.id for r in futures.values()} | ({queue[0].id} if queue else set())
                    return 1 if busy & iso_ids else window

                window = _window(ex)
                report_progress("")
                while (queue or futures) and not aborted:
                    while queue and not broken and len(futures) < limit():
                        row = queue.popleft()
                        task = _Task(
                            row.id,
                            row.data,
                            row.project,
                            row.input_hash,
                            check_fn,
                            render_fn,
                            report_format,
                        )
                        try:
                            futures[ex.submit(_run_task, task)] = row
                        except BrokenProcessPool:
                            broken = True
                            queue.appendleft(row)
                    if not futures:
                        break
                    alone = len(futures) == 1 and next(iter(futures.values())).id in iso_ids
                    done, _ = wait(futures, return_when=FIRST_COMPLETED)
                    order = {id(f): i for i, f in enumerate(futures)}
                    for fut in sorted(done, key=lambda f: order[id(f)]):  # submission order
                        row = futures.pop(fut)
                        try:
                            payload = fut.result()
                        except BrokenProcessPool:
                            broken = True
                            if alone:
                                payload = {
                                    "ok": False,
                                    "error": (
                                        "the worker process died while checking this bridge "
                                        "alone (killed, out of memory or crashed)"
                                    ),
                                }
                            else:
                                suspects.append(row.id)
                                continue
                        except CancelledError:
                            continue
                        except Exception as exc:
                            payload = {
                                "ok": False,
                                "error": f"worker failed ({type(exc).__name__}: {exc})",
                            }
                        pending_rows.pop(row.id, None)
                        done_passages += row.passages
                        if not payload.get("ok"):
                            outcomes[row.id] = _row_outcome(
                                row, "error", payload.get("error", "unknown error")
                            )
                        else:
                            try:
                                outcomes[row.id] = _write_outputs(
                                    row,
                                    out / row.id,
                                    payload,
                                    report_format,
                                    backend,
                                    started,
                                    _fn_name(check_fn),
                                )
                            except OSError as exc:
                                outcomes[row.id] = _row_outcome(
                                    row, "error", f"cannot write outputs: {exc}"
                                )
                                if exc.errno in _FATAL_ERRNOS:
                                    aborted = f"stopped: cannot write to {out} ({exc.strerror})"
                        report_progress(row.id)
                        if aborted:
                            break
                    if broken:
                        suspects.extend(r.id for r in futures.values())
                        break
                for f in futures:
                    f.cancel()
            if broken:
                if len(pending_rows) < n_before:
                    restarts = 0  # progress since the last restart: count afresh
                if own and restarts < max_pool_restarts:
                    restarts += 1
                    continue
                for row in pending_rows.values():
                    outcomes[row.id] = _row_outcome(
                        row,
                        "error",
                        "a worker process died (killed, out of memory or crashed) "
                        "while this bridge was pending; in a script, call run_batch under "
                        "if __name__ == '__main__':",
                    )
                pending_rows.clear()
    except KeyboardInterrupt:
        for row in pending_rows.values():
            outcomes.setdefault(row.id, _row_outcome(row, "not_run", "interrupted"))
        _finish(inv, out, outcomes, summary_pdf, "interrupted", t_start)
        raise
    for row in pending_rows.values():
        outcomes.setdefault(row.id, _row_outcome(row, "not_run", aborted or "not run"))
    return _finish(inv, out, outcomes, summary_pdf, aborted, t_start, done_passages, backend)


def _finish(
    inv: Inventory,
    out: Path,
    outcomes: Mapping[str, BridgeOutcome],
    summary_pdf: bool,
    aborted: str,
    t_start: float,
    passages: int = 0,
    backend: str = "",
) -> BatchSummary:
    from bridgecheck.batch.summary import write_summary_csv, write_summary_pdf

    ordered = tuple(sorted(outcomes.values(), key=lambda o: (o.line, o.id)))
    summary = BatchSummary(
        outdir=str(out),
        outcomes=ordered,
        passages_run=passages,
        elapsed_s=time.perf_counter() - t_start,
        backend=backend,
        aborted=aborted,
    )
    try:
        write_summary_csv(summary, out / "summary.csv")
        if summary_pdf:
            write_summary_pdf(summary, out / "summary.pdf", inventory=inv.path)
    except OSError as exc:
        if not aborted:
            raise BridgecheckError(f"cannot write the summary in {out}: {exc}") from None
    return summary
