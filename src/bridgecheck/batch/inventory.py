"""The inventory CSV: one row per bridge → validated projects, and one error per bad row.

Columns (the header names them, any order; ``#`` lines and blank lines are skipped; UTF-8,
comma-separated, cells with commas quoted):

==================== ========= ==========================================================
column               required  meaning
==================== ========= ==========================================================
id                   yes       folder name: letters, digits, ``.``, ``_``, ``-`` (≤ 100)
span_m               yes       span L [m] (or ``spans_m``)
spans_m              no        several spans instead of span_m, e.g. ``40+56+40`` [m]
continuity           no        with spans_m: continuous (default) | simple (a viaduct)
EI_Nm2               one of    bending stiffness [N·m²], or E_Pa [Pa] with I_m4 [m⁴]
E_Pa, I_m4
mass_kg_per_m        one of    mass per metre [kg/m], or first_frequency_hz [Hz]
first_frequency_hz             (both: they must agree within 1 %)
damping_ratio        yes       fraction of critical, e.g. 0.02
track                yes       ballasted | ballastless
max_line_speed_kmh   yes       maximum line speed [km/h]; checked up to the EN 1991-2
                               6.4.6.2 design speed (a factor × this speed)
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
mass_kg_per_m_lo,    no        lower and upper bound of each bounded input
mass_kg_per_m_hi,              (``[bridge.bounds]``, EN 1991-2 6.4.6.3): give both of a
EI_Nm2_lo, EI_Nm2_hi,          pair or neither; EI or E, not both
E_Pa_lo, E_Pa_hi,
damping_ratio_lo,
damping_ratio_hi
==================== ========= ==========================================================

Row numbers in messages are line numbers of the file (the header is row 1). A bad header or an
unreadable file raises :class:`~bridgecheck.errors.InputError` (nothing can be checked); a bad
row becomes a :class:`RowError` and the other rows still run.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bridgecheck.batch import hashing
from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.model import validate as v

__all__ = [
    "ALL_COLUMNS",
    "BOUNDS_COLUMNS",
    "REQUIRED_COLUMNS",
    "BridgeRow",
    "Inventory",
    "RowError",
    "default_speed_range_kmh",
    "load_defaults",
    "load_inventory",
    "parse_trains_cell",
]

REQUIRED_COLUMNS = ("id", "span_m", "damping_ratio", "track", "max_line_speed_kmh", "trains")
STIFFNESS_COLUMNS = ("EI_Nm2", "E_Pa", "I_m4")
MASS_COLUMNS = ("mass_kg_per_m", "first_frequency_hz")
OPTIONAL_COLUMNS = (
    "spans_m",
    "continuity",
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
#: ``[bridge.bounds]`` keys given as a pair of columns ``<key>_lo``, ``<key>_hi``.
BOUNDED_KEYS = ("mass_kg_per_m", "EI_Nm2", "E_Pa", "damping_ratio")
BOUNDS_COLUMNS = tuple(f"{k}_{end}" for k in BOUNDED_KEYS for end in ("lo", "hi"))
ALL_COLUMNS = (
    REQUIRED_COLUMNS[:2]
    + STIFFNESS_COLUMNS
    + MASS_COLUMNS
    + REQUIRED_COLUMNS[2:]
    + OPTIONAL_COLUMNS
    + BOUNDS_COLUMNS
)
#: Numeric columns and the unit named in their error messages.
_NUMERIC = {
    "span_m": "m",
    "spans_m": "m",
    "EI_Nm2": "N·m²",
    "E_Pa": "Pa",
    "I_m4": "m⁴",
    "mass_kg_per_m": "kg/m",
    "first_frequency_hz": "Hz",
    "damping_ratio": "fraction of critical, e.g. 0.02",
    "max_line_speed_kmh": "km/h",
    "speed_step_kmh": "km/h",
    "mass_kg_per_m_lo": "kg/m",
    "mass_kg_per_m_hi": "kg/m",
    "EI_Nm2_lo": "N·m²",
    "EI_Nm2_hi": "N·m²",
    "E_Pa_lo": "Pa",
    "E_Pa_hi": "Pa",
    "damping_ratio_lo": "fraction of critical, e.g. 0.02",
    "damping_ratio_hi": "fraction of critical, e.g. 0.02",
}
_BRIDGE_NUMBERS = (
    "span_m",
    "EI_Nm2",
    "E_Pa",
    "I_m4",
    "mass_kg_per_m",
    "first_frequency_hz",
    "damping_ratio",
)
_BRIDGE_COLUMNS = ("name", *_BRIDGE_NUMBERS, "track", "type", "n_modes", "spans_m", "continuity")
_ANALYSIS_TEXT = ("model", "cross_check", "track_maintenance")
_ANALYSIS_COLUMNS = ("max_line_speed_kmh", *_ANALYSIS_TEXT)
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
_MAX_RANGE = 100

CheckFn = Callable[..., Any]


# =========================================================================== the results
@dataclass(frozen=True)
class BridgeRow:
    """One valid inventory row.

    Attributes:
        id: the bridge id (output folder name).
        line: line number in the inventory file.
        data: the project mapping given to :func:`bridgecheck.model.project.project_from_mapping`.
        project: the validated project.
        input_hash: see :mod:`bridgecheck.batch.hashing`.
        passages: passages of the main sweep (trains × speeds × cases of the bounds).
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


# =========================================================================== cells
@dataclass(frozen=True)
class _Cells:
    """The cells of one row with the row's place in the file, for messages."""

    values: Mapping[str, str]
    line: int

    @property
    def id(self) -> str:
        return self.values.get("id", "").strip()

    def raw(self, column: str) -> str:
        return self.values.get(column, "")

    def text(self, column: str) -> str:
        return self.raw(column).strip()

    def where(self, column: str) -> str:
        return _where(self.line, self.id, column)

    def number(self, column: str) -> float:
        return _number(self.raw(column), self.where(column), column)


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


# =========================================================================== trains cell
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
            out.extend({"name": n} for n in _expand_range(tok, where))
        else:
            out.append(_train_table(tok, where))
    return out


def _train_table(tok: str, where: str) -> dict[str, Any]:
    """``NAME`` or ``NAME:CARS`` → a ``[[trains]]`` table (a Windows drive is not ``:CARS``)."""
    if ":" not in tok or re.match(r"^[A-Za-z]:[\\/]", tok):
        return {"name": tok}
    name, _, cars_txt = tok.rpartition(":")
    name = name.strip()
    try:
        cars = int(cars_txt.strip())
    except ValueError:
        cars = 0
    if not 1 <= cars <= 40:
        raise InputError(where, tok, "NAME:CARS with CARS an integer in [1, 40], e.g. 'CRH3:8'")
    if not name:
        raise InputError(where, tok, "NAME:CARS, e.g. 'CRH3:8'")
    return {"name": name, "cars": cars}


def _expand_range(tok: str, where: str) -> list[str]:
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


# =========================================================================== speeds cell
def default_speed_range_kmh(max_line_speed_kmh: float) -> tuple[float, float]:
    """(lowest, highest) checked speed [km/h] (EN 1991-2 6.4.6.2): from the minimum speed
    (40 m/s) to the design speed factor (1.2) × the maximum line speed, both from the
    standards data; the lowest is capped at the highest."""
    from bridgecheck.rules.data import builtin_value
    from bridgecheck.units import ms_to_kmh

    low = float(ms_to_kmh(builtin_value("en1991-2/speeds.min_speed").si))
    high = builtin_value("en1991-2/speeds.design_speed_factor").si * max_line_speed_kmh
    return min(low, high), high


def _speeds_cell(cells: _Cells, vmax: float) -> Any:
    """The ``speeds_kmh`` value of the project (None: the project's default range)."""
    step = _speed_step(cells)
    text = cells.text("speeds_kmh")
    if not text:
        if step is None or vmax <= 0:
            # no step: the project default (EN 1991-2 range at 1 km/h); a bad max line speed
            # raises its own error when the project is built
            return None
        low, high = default_speed_range_kmh(vmax)
        return {"from": low, "to": high, "step": step}
    if ".." in text:
        return _speed_range(cells, text, step)
    if step is not None:
        raise InputError(
            cells.where("speed_step_kmh"),
            cells.raw("speed_step_kmh"),
            "empty when speeds_kmh is a list of speeds",
            "a step only applies to a FROM..TO range or the default range",
        )
    where = cells.where("speeds_kmh")
    speeds = [_number(t, where, "speeds_kmh") for t in re.split(r"[;,]", text) if t.strip()]
    return speeds or None


def _speed_step(cells: _Cells) -> float | None:
    if not cells.text("speed_step_kmh"):
        return None
    step = cells.number("speed_step_kmh")
    if step <= 0:
        raise InputError(
            cells.where("speed_step_kmh"), cells.raw("speed_step_kmh"), "a number > 0 (km/h)"
        )
    return step


def _speed_range(cells: _Cells, text: str, step: float | None) -> dict[str, float]:
    where = cells.where("speeds_kmh")
    lo_t, _, hi_t = text.partition("..")
    lo = _number(lo_t, where, "speeds_kmh") if lo_t.strip() else None
    hi = _number(hi_t, where, "speeds_kmh") if hi_t.strip() else None
    if lo is None or hi is None:
        raise InputError(
            where, cells.raw("speeds_kmh"), "FROM..TO in km/h (e.g. 144..360) or v1;v2;..."
        )
    return {"from": lo, "to": hi, "step": 1.0 if step is None else step}


# =========================================================================== row → project data
def _row_mapping(cells: _Cells, base: Path) -> dict[str, Any]:
    """Cells → project mapping, every cell checked with a message naming row, column, value."""
    _check_id(cells)
    for col in REQUIRED_COLUMNS:
        if col == "span_m" and "spans_m" in cells.values and cells.text("spans_m"):
            continue  # several spans instead of one
        if not cells.text(col):
            raise InputError(cells.where(col), cells.raw(col), "a value (required column)")
    bridge = _bridge_table(cells)
    analysis = _analysis_table(cells)
    trains = _trains_tables(cells, base)
    return {
        "project": {"name": bridge["name"], "reference": cells.id},
        "bridge": bridge,
        "trains": trains,
        "analysis": analysis,
    }


def _check_id(cells: _Cells) -> None:
    if not _ID_RE.match(cells.id):
        raise InputError(
            cells.where("id"),
            cells.raw("id"),
            "letters, digits, '.', '_' or '-' (starting with a letter or digit, "
            "at most 100 characters)",
        )


def _spans_cell(cells: _Cells) -> list[float]:
    """``40+56+40`` → [40.0, 56.0, 40.0] (the project checks count and sizes)."""
    parts = cells.text("spans_m").split("+")
    where = cells.where("spans_m")
    if any(not p.strip() for p in parts):
        raise InputError(
            where, cells.raw("spans_m"), "span lengths in m joined by '+', e.g. 40+56+40"
        )
    return [_number(p.strip(), where, "spans_m") for p in parts]


def _bridge_table(cells: _Cells) -> dict[str, Any]:
    bridge: dict[str, Any] = {c: cells.number(c) for c in _BRIDGE_NUMBERS if cells.text(c)}
    if "spans_m" in cells.values and cells.text("spans_m"):
        if "span_m" in bridge:
            raise InputError(
                cells.where("span_m"), cells.raw("span_m"), "empty when spans_m is given"
            )
        bridge["spans_m"] = _spans_cell(cells)
    if "continuity" in cells.values and cells.text("continuity"):
        bridge["continuity"] = cells.text("continuity")
    _check_stiffness_and_mass(cells, bridge)
    bridge["track"] = cells.text("track")
    bridge["name"] = cells.text("name") or cells.id
    if cells.text("type"):
        bridge["type"] = cells.text("type")
    if cells.text("n_modes"):
        bridge["n_modes"] = _integer(cells.raw("n_modes"), cells.where("n_modes"), 1, 200)
    bounds = _bounds_cells(cells)
    if bounds:
        bridge["bounds"] = bounds
    return bridge


def _bounds_cells(cells: _Cells) -> dict[str, list[float]]:
    """``[bridge.bounds]`` from the ``<key>_lo`` / ``<key>_hi`` columns (both of a pair or
    neither; the project checks the rest)."""
    out: dict[str, list[float]] = {}
    for key in BOUNDED_KEYS:
        lo, hi = f"{key}_lo", f"{key}_hi"
        given = [c for c in (lo, hi) if cells.text(c)]
        if len(given) == 1:
            empty = hi if given[0] == lo else lo
            raise InputError(
                cells.where(empty), cells.raw(empty), f"a number, with {given[0]} (a bound pair)"
            )
        if given:
            out[key] = [cells.number(lo), cells.number(hi)]
    return out


def _check_stiffness_and_mass(cells: _Cells, bridge: Mapping[str, float]) -> None:
    if "EI_Nm2" not in bridge and not ("E_Pa" in bridge and "I_m4" in bridge):
        if "E_Pa" not in bridge and "I_m4" not in bridge:
            col = "EI_Nm2"
        else:
            col = "I_m4" if "E_Pa" in bridge else "E_Pa"
        raise InputError(
            cells.where(col), cells.raw(col), "EI_Nm2, or both E_Pa and I_m4 (numbers > 0)"
        )
    if not any(c in bridge for c in MASS_COLUMNS):
        col = "mass_kg_per_m" if "mass_kg_per_m" in cells.values else "first_frequency_hz"
        raise InputError(
            cells.where(col), cells.raw(col), "mass_kg_per_m or first_frequency_hz (> 0)"
        )


def _analysis_table(cells: _Cells) -> dict[str, Any]:
    vmax = cells.number("max_line_speed_kmh")
    analysis: dict[str, Any] = {"max_line_speed_kmh": vmax}
    speeds = _speeds_cell(cells, vmax)
    if speeds is not None:
        analysis["speeds_kmh"] = speeds
    for col in _ANALYSIS_TEXT:
        if cells.text(col):
            analysis[col] = cells.text(col)
    if cells.text("standards"):
        analysis["standards"] = _standards_cell(cells)
    return analysis


def _standards_cell(cells: _Cells) -> list[str]:
    packs = [s.strip() for s in re.split(r"[;,]", cells.raw("standards"))]
    if any(not s for s in packs):
        raise InputError(
            cells.where("standards"),
            cells.raw("standards"),
            "rule pack names separated by ';', e.g. 'EN1991-2;EN1990-A2'",
        )
    return packs


def _trains_tables(cells: _Cells, base: Path) -> list[dict[str, Any]]:
    trains = parse_trains_cell(cells.raw("trains"), cells.where("trains"))
    for t in trains:  # train files are relative to the inventory
        name = Path(t["name"])
        if name.suffix.lower() in (".toml", ".csv") and not name.is_absolute():
            t["name"] = str((base / name).resolve())
    return trains


# =========================================================================== row → project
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
    if field_name.startswith("bridge.bounds."):
        key = field_name.split(".")[2]
        return f"{key}_lo" if key in BOUNDED_KEYS else None
    if field_name.startswith("bridge."):
        return field_name.split(".", 1)[1].split("[", 1)[0]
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


def _project(merged: Mapping[str, Any], cells: _Cells, base: Path) -> Any:
    """The validated project; its InputError is re-raised naming the row and the column."""
    from bridgecheck.model.project import project_from_mapping

    try:
        return project_from_mapping(merged, base_dir=base)
    except InputError as exc:
        col = _column_of(exc.field, step_given=bool(cells.text("speed_step_kmh")))
        if col:
            where = cells.where(col)
        else:
            where = f"row {cells.line} (id {cells.id!r}), defaults file {exc.field}"
        value = exc.value  # the cell as written, except the single train named
        if col and col != "trains" and col in cells.values:
            value = cells.values[col]
        raise InputError(where, value, exc.allowed, exc.hint) from None


# =========================================================================== defaults file
def load_defaults(path: str | Path) -> dict[str, Any]:
    """A project-like TOML whose tables apply to every row unless the row overrides them."""
    import tomllib

    from bridgecheck.model.project import _TOP

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("--defaults", str(p), "an existing .toml file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("--defaults", str(p), "a readable UTF-8 file", str(exc)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError("--defaults", str(p), "valid TOML", str(exc)) from None
    v.known_keys("defaults", data, _TOP)
    return data


# =========================================================================== the file
@dataclass(frozen=True)
class _RowContext:
    """What every row of one inventory shares."""

    base: Path
    defaults: Mapping[str, Any]
    header: Sequence[str]
    standards_digest: str
    engine: str


def load_inventory(
    path: str | Path, defaults: Mapping[str, Any] | None = None, *, check_fn: CheckFn | None = None
) -> Inventory:
    """Read and validate the inventory: good rows become projects, bad rows RowErrors.

    A bad header (unknown or duplicate column, a required column missing) or an unreadable file
    raises :class:`InputError`: nothing can be checked. ``check_fn`` only enters the input hash.
    """
    p = Path(path)
    lines, records = _csv_records(_read_text(p), p)
    header = [h.strip() for h in records[0]]
    _check_header(header, p.name)
    ctx = _RowContext(
        base=p.parent,
        defaults=dict(defaults or {}),
        header=header,
        standards_digest=hashing.standards_digest(),
        engine=hashing.check_fn_name(check_fn),
    )
    rows: list[BridgeRow] = []
    errors: list[RowError] = []
    seen: dict[str, int] = {}  # lower-case id → line
    for line, rec in zip(lines[1:], records[1:], strict=True):
        cells = _Cells(dict(zip(header, rec, strict=False)), line)
        try:
            rows.append(_bridge_row(cells, len(rec), ctx, seen))
        except BridgecheckError as exc:
            errors.append(_row_error(exc, cells))
    return Inventory(path=str(p), rows=tuple(rows), errors=tuple(errors))


def _read_text(p: Path) -> str:
    try:
        return p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("inventory", str(p), "an existing CSV file") from None
    except UnicodeDecodeError:
        raise InputError("inventory", str(p), "UTF-8 text") from None
    except OSError as exc:
        raise InputError("inventory", str(p), "a readable file", exc.strerror) from None


def _csv_records(text: str, p: Path) -> tuple[list[int], list[list[str]]]:
    """(line numbers, CSV records) of the header and the bridge rows (comments skipped)."""
    numbered = [(i + 1, ln) for i, ln in enumerate(text.splitlines())]
    body = [(n, ln) for n, ln in numbered if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise InputError("inventory", str(p), "a header row and at least one bridge row")
    reader = csv.reader(io.StringIO("\n".join(ln for _, ln in body)), strict=True)
    try:
        records = list(reader)
    except csv.Error as exc:
        raise InputError("inventory", str(p), "well-formed CSV", str(exc)) from None
    if len(records) != len(body):
        raise InputError("inventory", str(p), "one bridge per line (no line breaks inside cells)")
    return [n for n, _ in body], records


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
    missing = [
        c
        for c in REQUIRED_COLUMNS
        if c not in header and not (c == "span_m" and "spans_m" in header)
    ]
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


def _bridge_row(cells: _Cells, n_cells: int, ctx: _RowContext, seen: dict[str, int]) -> BridgeRow:
    """One row → a validated :class:`BridgeRow` (raises BridgecheckError for a bad row)."""
    if n_cells != len(ctx.header):
        raise InputError(
            f"row {cells.line}", f"{n_cells} cells", f"{len(ctx.header)} cells, as the header"
        )
    data = _row_mapping(cells, ctx.base)
    rid = cells.id
    if rid.lower() in seen:
        raise InputError(
            cells.where("id"), rid, f"a unique id (already used on row {seen[rid.lower()]})"
        )
    merged = _merge(ctx.defaults, data)
    project = _project(merged, cells, ctx.base)
    seen[rid.lower()] = cells.line
    return BridgeRow(
        id=rid,
        line=cells.line,
        data=hashing.plain_json(merged),
        project=project,
        input_hash=hashing.input_hash(merged, project, ctx.base, ctx.standards_digest, ctx.engine),
        passages=len(project.trains) * len(project.analysis.speeds) * _cases(project),
    )


def _cases(project: Any) -> int:
    """Cases of the project's ``[bridge.bounds]`` (1 without), each a full set of passages."""
    if getattr(project, "bounds", None) is None:
        return 1
    from bridgecheck.analysis.bounds import plan_cases
    from bridgecheck.analysis.pipeline import MAX_RESONANCE_ORDERS

    return len(plan_cases(project, MAX_RESONANCE_ORDERS))


def _row_error(exc: BridgecheckError, cells: _Cells) -> RowError:
    column = ""
    if isinstance(exc, InputError):
        m = re.search(r"column (\S+)$", exc.field)
        column = m.group(1) if m else ""
    return RowError(id=cells.id, line=cells.line, error=str(exc), column=column)
