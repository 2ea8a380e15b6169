"""Checks of a whole line: an inventory CSV in, one folder of results per bridge out, resumable.

One module per step: ``inventory`` (CSV → validated rows, one error per bad row), ``hashing``
(input hash, canonical JSON), ``task`` (the work of one bridge in a worker), ``results`` (the
content of result.json), ``outputs`` (atomic writes, manifest, completeness), ``runner``
(scheduling: :func:`run_batch`), ``summary`` (ranking, summary.csv and summary.pdf),
``outcomes`` (what happened to each bridge) and ``layout`` (file names).

The public names below are imported on first use.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

#: public name -> module that defines it
_PUBLIC: dict[str, str] = {
    "run_batch": "bridgecheck.batch.runner",
    "load_inventory": "bridgecheck.batch.inventory",
    "load_defaults": "bridgecheck.batch.inventory",
    "parse_trains_cell": "bridgecheck.batch.inventory",
    "Inventory": "bridgecheck.batch.inventory",
    "BridgeRow": "bridgecheck.batch.inventory",
    "RowError": "bridgecheck.batch.inventory",
    "BatchProgress": "bridgecheck.batch.outcomes",
    "BatchSummary": "bridgecheck.batch.outcomes",
    "BridgeOutcome": "bridgecheck.batch.outcomes",
    "input_hash": "bridgecheck.batch.hashing",
    "canonical_json": "bridgecheck.batch.hashing",
    "result_document": "bridgecheck.batch.results",
    "atomic_write_bytes": "bridgecheck.batch.outputs",
    "RESULT_SCHEMA": "bridgecheck.batch.layout",
}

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
    "load_defaults",
    "load_inventory",
    "parse_trains_cell",
    "result_document",
    "run_batch",
]

if TYPE_CHECKING:
    from bridgecheck.batch.hashing import canonical_json, input_hash
    from bridgecheck.batch.inventory import (
        BridgeRow,
        Inventory,
        RowError,
        load_defaults,
        load_inventory,
        parse_trains_cell,
    )
    from bridgecheck.batch.layout import RESULT_SCHEMA
    from bridgecheck.batch.outcomes import BatchProgress, BatchSummary, BridgeOutcome
    from bridgecheck.batch.outputs import atomic_write_bytes
    from bridgecheck.batch.results import result_document
    from bridgecheck.batch.runner import run_batch


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'bridgecheck.batch' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value
