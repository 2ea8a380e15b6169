"""Standards data: the numbers rules use, read from ``standards/<document>/*.toml``.

Logic lives in code, numbers live in data: a code or paper number has exactly one home, a
standards file. A data file holds numbers, units, clause references, one-line paraphrased titles,
a source and a confidence tag per value; never clause text. Confidence tags:

- ``H`` — the value appears in at least two independent sources, or in one that matches
  well-established standard text;
- ``M`` — one source, or a strong recollection with a consistency check;
- ``L`` — recollection only (the standard's text was not reached): results that use it are
  shown as *unverified*.

Sources are cited by the keys of the bibliography ``docs/sources.md`` (e.g. ``[EN1991-2]``).

File format (``schema = 1``)::

    [document]
    id = "en1990-a2"                 # referenced by rule data keys "en1990-a2/<group>.<name>"
    document = "EN 1990"             # as cited
    edition = "2002+A1:2005"
    title = "..."                    # paraphrase
    schema = 1
    source = "[EN1990-A2]"           # default source of every value

    [deck_acceleration]              # a group of values (one clause, usually)
    clause = "A2.4.4.2.1(4)P"
    title = "peak deck acceleration limits"
    na_overridable = ["ballasted", "ballastless"]
    ballasted = { value = 3.5, unit = "m/s2", confidence = "H", source = "..." }

``confidence`` and ``source`` may be given on the group (inherited by its values) or on the
document. Values are numbers, lists (of lists) of numbers, or strings (unit ``"text"``). Units are
converted to SI at this boundary (:data:`UNITS`); :attr:`StandardValue.si` is the SI value, the
original value and unit are kept for reports.

National Annex overlays live in ``standards/<document>/na/<name>.toml`` with
``[document] base = "<id>"`` and ``national_annex = "<name>"`` and may only change keys listed in
the group's ``na_overridable``.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.rules.results import DataValue
from bridgecheck.units import KMH_PER_MS, kn_to_n

SCHEMA_VERSION = 1
CONFIDENCE_ORDER = {"H": 2, "M": 1, "L": 0}

#: Known units and their factor to SI.
UNITS: dict[str, tuple[float, str]] = {
    "-": (1.0, "-"),
    "m": (1.0, "m"),
    "mm": (1e-3, "m"),
    "Hz": (1.0, "Hz"),
    "s": (1.0, "s"),
    "m/s": (1.0, "m/s"),
    "km/h": (1.0 / KMH_PER_MS, "m/s"),
    "m/s2": (1.0, "m/s2"),
    "N": (1.0, "N"),
    "kN": (kn_to_n(1.0), "N"),
    "N/m": (1.0, "N/m"),
    "kN/m": (kn_to_n(1.0), "N/m"),
    "kN/m3": (kn_to_n(1.0), "N/m3"),
    "%": (0.01, "-"),
    "%/m": (0.01, "1/m"),
    "rad": (1.0, "rad"),
    "m*Hz": (1.0, "m*Hz"),
    "text": (1.0, "text"),
}

_GROUP_RESERVED = ("clause", "title", "na_overridable", "source", "confidence", "note")
_VALUE_KEYS = ("value", "unit", "confidence", "source", "clause", "note")
_DOC_KEYS = ("id", "document", "edition", "title", "schema", "source", "confidence", "note")
_NA_DOC_KEYS = ("base", "national_annex", "schema", "source", "title", "note")


def to_unit(value_si: float, unit: str) -> float:
    """An SI value expressed in ``unit`` of :data:`UNITS` (e.g. ``to_unit(0.0036, "mm")`` → 3.6).

    Results report their numbers in the unit the code states them in; this is the conversion
    from SI at that boundary.
    """
    if unit not in UNITS or unit == "text":
        raise StandardDataError(f"unknown unit {unit!r}; known: {', '.join(UNITS)}")
    return float(value_si) / UNITS[unit][0]


def weakest(tags: Iterable[str]) -> str:
    """The weakest confidence tag (L < M < H); H for an empty input."""
    out = "H"
    for t in tags:
        if CONFIDENCE_ORDER[t] < CONFIDENCE_ORDER[out]:
            out = t
    return out


@dataclass(frozen=True)
class StandardValue:
    """One value of a standards file, with its provenance."""

    key: str  # "<doc>/<group>.<name>"
    value: Any  # as written in the file
    unit: str  # as written in the file
    si: Any  # converted to SI
    si_unit: str
    clause: str
    source: str
    confidence: str
    note: str = ""
    overridden_by: str = ""

    @property
    def unverified(self) -> bool:
        return self.confidence == "L"

    def data_value(self) -> DataValue:
        """The report's view (results.DataValue)."""
        return DataValue(
            key=self.key,
            value=self.value,
            unit=self.unit,
            clause=self.clause,
            source=self.source,
            confidence=self.confidence,
            overridden_by=self.overridden_by,
        )


@dataclass(frozen=True)
class StandardDocument:
    """A parsed standards file (possibly with an NA overlay applied)."""

    id: str
    document: str
    edition: str
    title: str
    path: str
    values: Mapping[str, StandardValue]  # keyed by "<group>.<name>"
    groups: Mapping[str, Mapping[str, Any]]  # group metadata (clause, title, na_overridable)
    national_annex: str = ""

    def keys(self) -> list[str]:
        """Full keys ``<doc>/<group>.<name>`` of every value."""
        return [f"{self.id}/{k}" for k in self.values]


@dataclass(frozen=True)
class StandardsData:
    """Every loaded document, by id."""

    documents: Mapping[str, StandardDocument] = field(default_factory=dict)

    def get(self, key: str) -> StandardValue:
        """A value by full key ``<doc>/<group>.<name>``."""
        doc_id, _, rest = key.partition("/")
        if not rest:
            raise StandardDataError(
                f"data key {key!r} is not of the form '<document>/<group>.<name>'"
            )
        doc = self.documents.get(doc_id)
        if doc is None:
            raise StandardDataError(
                f"data key {key!r}: no standards document {doc_id!r} loaded "
                f"(loaded: {', '.join(sorted(self.documents)) or 'none'})"
            )
        try:
            return doc.values[rest]
        except KeyError:
            raise StandardDataError(f"data key {key!r}: no value {rest!r} in {doc.path}") from None

    def __contains__(self, key: str) -> bool:
        try:
            self.get(key)
        except StandardDataError:
            return False
        return True

    def all_keys(self) -> list[str]:
        """Full keys of every value of every document."""
        out: list[str] = []
        for d in self.documents.values():
            out.extend(d.keys())
        return out

    def merged(self, other: StandardsData) -> StandardsData:
        docs = dict(self.documents)
        for k, d in other.documents.items():
            if k in docs and docs[k].path != d.path:
                raise StandardDataError(
                    f"standards document {k!r} is defined twice: {docs[k].path} and {d.path}"
                )
            docs[k] = d
        return StandardsData(docs)


# ---------------------------------------------------------------------------------------- loading
def _read(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StandardDataError(f"standards file not found: {path}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise StandardDataError(f"{path}: not valid TOML ({exc})") from None


def _to_si(where: str, value: Any, factor: float) -> Any:
    if isinstance(value, bool):
        raise StandardDataError(f"{where}: booleans are not allowed as values")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise StandardDataError(f"{where}: value {value!r} is not finite")
        return float(value) * factor
    if isinstance(value, list):
        if not value:
            raise StandardDataError(f"{where}: empty list")
        return tuple(_to_si(where, x, factor) for x in value)
    raise StandardDataError(f"{where}: value {value!r} must be a number or a list of numbers")


def _value(
    path: Path,
    doc_id: str,
    group: str,
    name: str,
    raw: Any,
    gmeta: Mapping[str, Any],
    doc_source: str,
) -> StandardValue:
    where = f"{path}: [{group}] {name}"
    if not isinstance(raw, Mapping):
        raise StandardDataError(
            f"{where}: must be a table {{ value = ..., unit = ..., confidence = ... }}}}"
        )
    extra = set(raw) - set(_VALUE_KEYS)
    if extra:
        raise StandardDataError(
            f"{where}: unknown keys {sorted(extra)}; allowed {list(_VALUE_KEYS)}"
        )
    for req in ("value", "unit"):
        if req not in raw:
            raise StandardDataError(f"{where}: missing '{req}'")
    unit = raw["unit"]
    if unit not in UNITS:
        raise StandardDataError(f"{where}: unknown unit {unit!r}; known: {', '.join(UNITS)}")
    conf = raw.get("confidence", gmeta.get("confidence"))
    if conf not in CONFIDENCE_ORDER:
        raise StandardDataError(f"{where}: confidence must be one of H, M, L (got {conf!r})")
    source = str(raw.get("source", gmeta.get("source", doc_source)))
    if not source:
        raise StandardDataError(f"{where}: no source (give it on the value, group or document)")
    factor, si_unit = UNITS[unit]
    if unit == "text":
        if not isinstance(raw["value"], str):
            raise StandardDataError(f"{where}: unit 'text' needs a string value")
        si: Any = raw["value"]
    else:
        si = _to_si(where, raw["value"], factor)
    clause = str(raw.get("clause", gmeta.get("clause", "")))
    return StandardValue(
        key=f"{doc_id}/{group}.{name}",
        value=raw["value"],
        unit=unit,
        si=si,
        si_unit=si_unit,
        clause=clause,
        source=source,
        confidence=conf,
        note=str(raw.get("note", "")),
    )


def _check_header(p: Path, data: Mapping[str, Any], allowed: Any) -> Mapping[str, Any]:
    """The [document] table of a standards file (base or National Annex overlay), checked:
    present, only ``allowed`` keys, this bridgecheck's schema version."""
    doc = data.get("document")
    if not isinstance(doc, Mapping):
        raise StandardDataError(f"{p}: missing [document] table")
    extra = set(doc) - set(allowed)
    if extra:
        raise StandardDataError(f"{p}: [document] has unknown keys {sorted(extra)}")
    if doc.get("schema") != SCHEMA_VERSION:
        raise StandardDataError(
            f"{p}: [document] schema = {doc.get('schema')!r}; this bridgecheck "
            f"reads schema {SCHEMA_VERSION}"
        )
    return doc


def _read_with_header(p: Path, allowed: Any) -> tuple[dict[str, Any], Mapping[str, Any]]:
    data = _read(p)
    return data, _check_header(p, data, allowed)


def load_document(path: str | Path) -> StandardDocument:
    """Read and validate one standards file."""
    p = Path(path)
    data, doc = _read_with_header(p, _DOC_KEYS)
    for req in ("id", "document"):
        if not isinstance(doc.get(req), str) or not doc[req]:
            raise StandardDataError(f"{p}: [document] needs '{req}' (a string)")
    doc_id = doc["id"]
    values: dict[str, StandardValue] = {}
    groups: dict[str, Mapping[str, Any]] = {}
    for group, body in data.items():
        if group == "document":
            continue
        if not isinstance(body, Mapping):
            raise StandardDataError(f"{p}: top-level key {group!r} must be a [table] of values")
        gmeta = {k: body[k] for k in _GROUP_RESERVED if k in body}
        if "confidence" not in gmeta and "confidence" in doc:
            gmeta["confidence"] = doc["confidence"]
        na = gmeta.get("na_overridable", [])
        if not isinstance(na, list) or not all(isinstance(x, str) for x in na):
            raise StandardDataError(f"{p}: [{group}] na_overridable must be a list of value names")
        names = [k for k in body if k not in _GROUP_RESERVED]
        if not names:
            raise StandardDataError(f"{p}: [{group}] holds no values")
        for bad in set(na) - set(names):
            raise StandardDataError(
                f"{p}: [{group}] na_overridable names {bad!r}, not a value here"
            )
        groups[group] = gmeta
        for name in names:
            values[f"{group}.{name}"] = _value(
                p, doc_id, group, name, body[name], gmeta, str(doc.get("source", ""))
            )
    return StandardDocument(
        id=doc_id,
        document=doc["document"],
        edition=str(doc.get("edition", "")),
        title=str(doc.get("title", "")),
        path=str(p),
        values=values,
        groups=groups,
    )


def apply_overlay(base: StandardDocument, path: str | Path) -> StandardDocument:
    """Apply the National Annex overlay file ``path``; only ``na_overridable`` keys may change."""
    p = Path(path)
    return apply_overlay_data(base, _read(p), p)


def apply_overlay_data(
    base: StandardDocument, data: Mapping[str, Any], origin: str | Path = "overlay"
) -> StandardDocument:
    """Apply a parsed National Annex overlay (the TOML of an ``na/<name>.toml`` file as a mapping,
    ``[document]`` table included); ``origin`` names it in messages and ``overridden_by``."""
    p = Path(origin)
    doc = _check_header(p, data, _NA_DOC_KEYS)
    if doc.get("base") != base.id:
        raise StandardDataError(
            f"{p}: overlay base = {doc.get('base')!r} but it is applied to {base.id!r}"
        )
    na_name = str(doc.get("national_annex", p.stem))
    values = dict(base.values)
    for group, body in data.items():
        if group == "document":
            continue
        if group not in base.groups:
            raise StandardDataError(f"{p}: [{group}] is not a group of {base.path}")
        if not isinstance(body, Mapping):
            raise StandardDataError(f"{p}: [{group}] must be a table")
        allowed = list(base.groups[group].get("na_overridable", []))
        for name, raw in body.items():
            if name not in allowed:
                raise StandardDataError(
                    f"{p}: [{group}] {name} may not be changed by a National Annex "
                    f"(overridable here: {', '.join(allowed) or 'none'})"
                )
            old = base.values[f"{group}.{name}"]
            new = _value(
                p,
                base.id,
                group,
                name,
                raw,
                {"clause": old.clause},
                str(doc.get("source", f"National Annex {na_name}")),
            )
            if UNITS[new.unit][1] != old.si_unit:
                raise StandardDataError(
                    f"{p}: [{group}] {name} unit {new.unit!r} is not compatible with {old.unit!r}"
                )
            values[f"{group}.{name}"] = replace(new, overridden_by=f"NA {na_name} ({p.name})")
    return replace(base, values=values, national_annex=na_name)


def overlay_path(base_path: str | Path, national_annex: str) -> Path:
    """``<folder of the base file>/na/<national_annex>.toml``."""
    return Path(base_path).parent / "na" / f"{national_annex.lower()}.toml"


def load_standards(files: Mapping[str, Path], national_annex: str | None = None) -> StandardsData:
    """Load documents ``{doc_id: path}``; apply the NA overlay ``national_annex`` where one exists.

    Raises InputError when a National Annex is asked for and no selected document has one.
    """
    docs: dict[str, StandardDocument] = {}
    applied = False
    for doc_id, path in files.items():
        d = load_document(path)
        if d.id != doc_id:
            raise StandardDataError(f"{path}: [document] id = {d.id!r}, expected {doc_id!r}")
        if national_annex:
            op = overlay_path(path, national_annex)
            if op.is_file():
                d = apply_overlay(d, op)
                applied = True
        docs[doc_id] = d
    if national_annex and not applied:
        avail = sorted(
            {q.stem for pth in files.values() for q in (Path(pth).parent / "na").glob("*.toml")}
        )
        raise InputError(
            "analysis.national_annex",
            national_annex,
            "a National Annex overlay present in standards/<document>/na/ "
            f"(available: {', '.join(avail) or 'none'})",
        )
    return StandardsData(docs)


# ---------------------------------------------------------------- built-in documents
#: The standards files bridgecheck ships, by document id (paths relative to ``standards/``).
#: The built-in packs name their data files from here, and code outside a check (project
#: defaults, the solver's default acceleration cut-off, batch defaults) reads its numbers through
#: :func:`builtin_value`, so that every code or paper number has one home.
BUILTIN_DOCUMENTS: Mapping[str, str] = {
    "en1991-2": "en1991-2/2003+AC-2010.toml",
    "en1990-a2": "en1990-a2/2002+A1-2005.toml",
    "uic776-2": "uic776-2/2009.toml",
    "tb10621": "tb10621/2014.toml",
    "paper": "paper/corrected_model.toml",
}


def _builtin_path(doc_id: str) -> Path:
    from bridgecheck.runtime.resources import standards_dir

    rel = BUILTIN_DOCUMENTS.get(doc_id)
    if rel is None:
        raise StandardDataError(
            f"no built-in standards document {doc_id!r} "
            f"(built-in: {', '.join(sorted(BUILTIN_DOCUMENTS))})"
        )
    return standards_dir() / rel


_BUILTIN_CACHE: dict[Path, StandardDocument] = {}


def builtin_document(doc_id: str) -> StandardDocument:
    """A built-in standards document (base edition, no National Annex), parsed once per path."""
    path = _builtin_path(doc_id)
    doc = _BUILTIN_CACHE.get(path)
    if doc is None:
        doc = load_document(path)
        _BUILTIN_CACHE[path] = doc
    return doc


def builtin_value(key: str) -> StandardValue:
    """A value of a built-in document by full key ``<doc>/<group>.<name>`` (``.si`` is SI)."""
    doc_id, _, rest = key.partition("/")
    return StandardsData({doc_id: builtin_document(doc_id)}).get(f"{doc_id}/{rest}")


def clear_caches() -> None:
    """Forget parsed built-in documents, the train library's parsed files and the located data
    folders: call it after changing ``BRIDGECHECK_STANDARDS_PATH`` or editing a copy of
    ``standards/`` (tests)."""
    from bridgecheck.model import train_library
    from bridgecheck.runtime.resources import data_dir

    _BUILTIN_CACHE.clear()
    train_library.clear_caches()
    data_dir.cache_clear()
