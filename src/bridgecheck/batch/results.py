"""The content of a bridge's ``result.json``: every check result and the governing values.

No timestamps: the file is compared byte for byte between runs and backends.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from bridgecheck import __version__
from bridgecheck.batch.hashing import plain_json
from bridgecheck.batch.layout import RESULT_SCHEMA

__all__ = ["result_document", "summarise_report"]


def _status_str(s: Any) -> str:
    return str(getattr(s, "value", s))


def summarise_report(report: Any) -> dict[str, Any]:
    """Governing utilisation and the failures of one CheckReport (top-level results).

    The governing result is the one with the largest utilisation among the results that pass,
    fail or warn.
    """
    results = list(getattr(report, "results", ()))
    rated = [
        r
        for r in results
        if r.utilisation is not None and _status_str(r.status) in ("pass", "fail", "warn")
    ]
    gov = max(rated, key=lambda r: r.utilisation) if rated else None
    g = dict(gov.governing) if gov is not None else {}

    def rule_ids(status: str) -> list[str]:
        return [r.rule_id for r in results if _status_str(r.status) == status]

    return plain_json(
        {
            "status": _status_str(report.status),
            "governing_utilisation": gov.utilisation if gov else None,
            "governing_rule": gov.rule_id if gov else None,
            "governing_clause": str(gov.clause) if gov else None,
            "governing_train": g.get("train"),
            "governing_speed_kmh": g.get("speed_kmh"),
            "governing_case": g.get("case"),  # with [bridge.bounds]: the case that governs
            "failing_rules": rule_ids("fail"),
            "warning_rules": rule_ids("warn"),
            "error_rules": rule_ids("error"),
            "n_results": len(results),
        }
    )


def _table_records(table: Any) -> Any:
    if table is None:
        return None
    if hasattr(table, "to_dict"):
        try:
            return plain_json(table.to_dict(orient="records"))
        except TypeError:
            return plain_json(table.to_dict())
    return plain_json(table)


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
        "input": plain_json(data),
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
