"""The irregularity data files ``standards/irregularity/*.toml``: values in their native units.

The files have the layout of every standards file (``[document]`` with ``id``, ``schema = 1`` and
a default ``source``; groups of values ``name = { value = ..., unit = ..., confidence = ... }``
with ``clause``, ``title``, ``source``, ``confidence`` on the group or the value). Unlike the rule
packs' documents, a spectrum keeps the unit its source gives (``m*rad``, ``cm2*rad/m``,
``mm2/(1/m)``, ...): :mod:`bridgecheck.irregularity.spectra` converts each one explicitly, and
:meth:`IrregularityDocument.number` refuses a value whose unit is not the one the conversion was
written for (a unit slip in a data file fails loudly, never silently).

Files are parsed once per content (the cache key is the path, its modification time and size),
so a changed copy under ``BRIDGECHECK_STANDARDS_PATH`` is read again.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bridgecheck.errors import StandardDataError
from bridgecheck.runtime.resources import standards_dir

__all__ = [
    "DOCUMENTS",
    "IrregularityDocument",
    "NativeValue",
    "load_document",
    "load_named",
]

#: The irregularity documents, by id → file name under ``standards/irregularity/``.
DOCUMENTS: Mapping[str, str] = {
    "irregularity-german": "german.toml",
    "irregularity-fra": "fra.toml",
    "irregularity-china": "china.toml",
    "irregularity-comfort": "comfort.toml",
}

_GROUP_META = ("clause", "title", "source", "confidence", "note")
_VALUE_KEYS = ("value", "unit", "confidence", "source", "clause", "note")
_CONFIDENCE = ("H", "M", "L")


@dataclass(frozen=True)
class NativeValue:
    """One value as its source gives it (number or list of numbers, or text), with provenance."""

    key: str  # "<document id>/<group>.<name>"
    value: Any
    unit: str
    clause: str
    source: str
    confidence: str
    note: str = ""


@dataclass(frozen=True)
class IrregularityDocument:
    """A parsed irregularity data file."""

    id: str
    title: str
    path: str
    groups: Mapping[str, Mapping[str, NativeValue]]
    group_titles: Mapping[str, str]

    def group(self, name: str) -> Mapping[str, NativeValue]:
        try:
            return self.groups[name]
        except KeyError:
            raise StandardDataError(f"{self.path}: no group [{name}]") from None

    def value(self, group: str, name: str) -> NativeValue:
        g = self.group(group)
        try:
            return g[name]
        except KeyError:
            raise StandardDataError(f"{self.path}: [{group}] has no value {name!r}") from None

    def number(self, group: str, name: str, unit: str) -> float:
        """A scalar value, refused unless it is stated in ``unit``."""
        v = self._checked(group, name, unit)
        if not isinstance(v.value, (int, float)) or isinstance(v.value, bool):
            raise StandardDataError(f"{self.path}: [{group}] {name} must be a number")
        return float(v.value)

    def numbers(self, group: str, name: str, unit: str) -> tuple[float, ...]:
        """A list of numbers, refused unless stated in ``unit``."""
        v = self._checked(group, name, unit)
        if not isinstance(v.value, list) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v.value
        ):
            raise StandardDataError(f"{self.path}: [{group}] {name} must be a list of numbers")
        return tuple(float(x) for x in v.value)

    def _checked(self, group: str, name: str, unit: str) -> NativeValue:
        v = self.value(group, name)
        if v.unit != unit:
            raise StandardDataError(
                f"{self.path}: [{group}] {name} is in {v.unit!r}; bridgecheck converts it from "
                f"{unit!r} only"
            )
        return v


def _finite(where: str, value: Any) -> None:
    if isinstance(value, bool):
        raise StandardDataError(f"{where}: booleans are not values")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise StandardDataError(f"{where}: {value!r} is not finite")
        return
    if isinstance(value, list) and value:
        for x in value:
            _finite(where, x)
        return
    if isinstance(value, str):
        return
    raise StandardDataError(f"{where}: a number, a non-empty list of numbers or a text")


def _value(
    where: str, key: str, raw: Any, meta: Mapping[str, Any], doc: Mapping[str, Any]
) -> NativeValue:
    if not isinstance(raw, Mapping):
        raise StandardDataError(f"{where}: must be a table {{ value = ..., unit = ... }}")
    extra = set(raw) - set(_VALUE_KEYS)
    if extra:
        raise StandardDataError(f"{where}: unknown keys {sorted(extra)}")
    for req in ("value", "unit"):
        if req not in raw:
            raise StandardDataError(f"{where}: missing {req!r}")
    _finite(where, raw["value"])
    conf = raw.get("confidence", meta.get("confidence", doc.get("confidence")))
    if conf not in _CONFIDENCE:
        raise StandardDataError(f"{where}: confidence must be H, M or L (got {conf!r})")
    source = str(raw.get("source", meta.get("source", doc.get("source", ""))))
    if not source:
        raise StandardDataError(f"{where}: no source")
    return NativeValue(
        key=key,
        value=raw["value"],
        unit=str(raw["unit"]),
        clause=str(raw.get("clause", meta.get("clause", ""))),
        source=source,
        confidence=str(conf),
        note=str(raw.get("note", "")),
    )


def _parse(path: Path) -> IrregularityDocument:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StandardDataError(f"standards file not found: {path}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise StandardDataError(f"{path}: not valid TOML ({exc})") from None
    doc = data.get("document")
    if not isinstance(doc, Mapping) or doc.get("schema") != 1 or not doc.get("id"):
        raise StandardDataError(f"{path}: needs a [document] table with id and schema = 1")
    groups: dict[str, dict[str, NativeValue]] = {}
    titles: dict[str, str] = {}
    for gname, body in data.items():
        if gname == "document":
            continue
        if not isinstance(body, Mapping):
            raise StandardDataError(f"{path}: top-level key {gname!r} must be a [table]")
        meta = {k: body[k] for k in _GROUP_META if k in body}
        names = [k for k in body if k not in _GROUP_META]
        if not names:
            raise StandardDataError(f"{path}: [{gname}] holds no values")
        groups[gname] = {
            n: _value(f"{path}: [{gname}] {n}", f"{doc['id']}/{gname}.{n}", body[n], meta, doc)
            for n in names
        }
        titles[gname] = str(meta.get("title", ""))
    return IrregularityDocument(
        id=str(doc["id"]),
        title=str(doc.get("title", "")),
        path=str(path),
        groups=groups,
        group_titles=titles,
    )


_CACHE: dict[tuple[str, int, int], IrregularityDocument] = {}


def load_document(path: str | Path) -> IrregularityDocument:
    """Parse one irregularity data file (cached per path, modification time and size)."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise StandardDataError(f"standards file not found: {p}") from None
    key = (str(p.resolve()), st.st_mtime_ns, st.st_size)
    doc = _CACHE.get(key)
    if doc is None:
        doc = _parse(p)
        _CACHE[key] = doc
    return doc


def load_named(doc_id: str) -> IrregularityDocument:
    """The built-in document ``doc_id`` (one of :data:`DOCUMENTS`)."""
    try:
        name = DOCUMENTS[doc_id]
    except KeyError:
        raise StandardDataError(
            f"no irregularity document {doc_id!r}; known: {', '.join(DOCUMENTS)}"
        ) from None
    doc = load_document(standards_dir() / "irregularity" / name)
    if doc.id != doc_id:
        raise StandardDataError(f"{doc.path}: [document] id = {doc.id!r}, expected {doc_id!r}")
    return doc
