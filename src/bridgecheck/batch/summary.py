"""The summary of a batch run: ``summary.csv`` (deterministic) and ``summary.pdf``.

With ``[bridge.bounds]`` (inventory columns ``<key>_lo`` / ``<key>_hi``), ``governing_case``
names the case of the bounds (e.g. ``lower-bound mass``) that governs the governing check.

Bridges are ranked by their governing utilisation (the largest demand/capacity of any rule with
a utilisation, status pass/fail/warn), highest first; ties by id. Bridges without a utilisation
(bad rows, errors, runs where every rule is n/a) follow in inventory order. The CSV holds no
timestamps and no per-run state (a rerun that skips every bridge writes the same bytes); floats
are written with ``repr`` (shortest round trip). The PDF adds the date, the backend and the
counts of this run, lists every failure and every bad row with its error.

The PDF is rendered by :mod:`bridgecheck.reporting.render` from ``templates/batch/summary.html``
(autoescaped, StrictUndefined: bridge ids, names and error texts from users never become markup;
weasyprint fetches nothing outside the templates folder).
"""

from __future__ import annotations

import csv
import io
import sys
from pathlib import Path
from typing import Any

from bridgecheck import __version__
from bridgecheck.batch.outcomes import BatchSummary, BridgeOutcome
from bridgecheck.batch.outputs import atomic_write_bytes, utc_now

__all__ = [
    "CSV_COLUMNS",
    "TEMPLATE",
    "ranked",
    "render_summary_html",
    "summary_context",
    "summary_rows",
    "write_summary_csv",
    "write_summary_pdf",
]

#: The summary's template, under ``templates/``.
TEMPLATE = "batch/summary.html"
CSV_COLUMNS = (
    "rank",
    "id",
    "row",
    "state",
    "status",
    "governing_utilisation",
    "governing_rule",
    "governing_clause",
    "governing_train",
    "governing_speed_kmh",
    "governing_case",
    "span_m",
    "first_frequency_hz",
    "failing_rules",
    "warning_rules",
    "error_rules",
    "error",
)
#: Utilisation bars: full length at this utilisation, this long [mm].
_BAR_FULL_UTILISATION = 1.5
_BAR_MM = 26.0


def ranked(summary: BatchSummary) -> list[tuple[int | None, BridgeOutcome]]:
    """(rank, outcome), ranked by governing utilisation, then the rest in inventory order."""
    with_u = [
        o
        for o in summary.outcomes
        if o.state in ("checked", "skipped") and o.summary.get("governing_utilisation") is not None
    ]
    rest = [o for o in summary.outcomes if o not in with_u]
    with_u.sort(key=lambda o: (-float(o.summary["governing_utilisation"]), o.id))
    rest.sort(key=lambda o: (o.line, o.id))
    return [(i + 1, o) for i, o in enumerate(with_u)] + [(None, o) for o in rest]


# =========================================================================== CSV
def _fmt(x: Any) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float):
        return repr(x)
    if isinstance(x, (list, tuple)):
        return ";".join(str(i) for i in x)
    return " ".join(str(x).split())  # one line


def _state(o: BridgeOutcome) -> str:
    return "ok" if o.state in ("checked", "skipped") else o.state


def summary_rows(summary: BatchSummary) -> list[dict[str, str]]:
    """The rows of ``summary.csv`` (see :data:`CSV_COLUMNS`), ranked."""
    rows = []
    for rank, o in ranked(summary):
        s = o.summary
        rows.append(
            {
                "rank": "" if rank is None else str(rank),
                "id": o.id,
                "row": str(o.line),
                "state": _state(o),
                "status": o.status,
                "governing_utilisation": _fmt(s.get("governing_utilisation")),
                "governing_rule": _fmt(s.get("governing_rule")),
                "governing_clause": _fmt(s.get("governing_clause")),
                "governing_train": _fmt(s.get("governing_train")),
                "governing_speed_kmh": _fmt(s.get("governing_speed_kmh")),
                "governing_case": _governing_case(s),
                "span_m": _fmt(o.span_m),
                "first_frequency_hz": _fmt(o.first_frequency_hz),
                "failing_rules": _fmt(s.get("failing_rules", [])),
                "warning_rules": _fmt(s.get("warning_rules", [])),
                "error_rules": _fmt(s.get("error_rules", [])),
                "error": _fmt(o.error),
            }
        )
    return rows


def write_summary_csv(summary: BatchSummary, path: Path) -> Path:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(summary_rows(summary))
    atomic_write_bytes(Path(path), buf.getvalue().encode("utf-8"))
    return Path(path)


# =========================================================================== PDF
def _num(x: Any, fmt: str) -> str:
    return "" if x is None else format(float(x), fmt)


def _counts(summary: BatchSummary) -> dict[str, int]:
    counts = {
        k: summary.count(k) for k in ("checked", "skipped", "input_error", "error", "not_run")
    }
    counts["total"] = len(summary.outcomes)
    for k in ("fail", "warn", "pass"):
        counts[k] = sum(o.status == k for o in summary.outcomes)
    return counts


def _ranked_row(rank: int | None, o: BridgeOutcome) -> dict[str, Any]:
    s = o.summary
    u = s.get("governing_utilisation")
    bar = 0.0 if u is None else min(float(u), _BAR_FULL_UTILISATION) / _BAR_FULL_UTILISATION
    return {
        "rank": rank,
        "id": o.id,
        "span": _num(o.span_m, ".1f"),
        "f1": _num(o.first_frequency_hz, ".3f"),
        "status": o.status,
        "util": _num(u, ".3f"),
        "over": u is not None and u > 1.0,
        "bar_mm": round(bar * _BAR_MM, 2),
        "rule": s.get("governing_rule") or "",
        "clause": s.get("governing_clause") or "",
        "train": s.get("governing_train") or "",
        "speed": _num(s.get("governing_speed_kmh"), ".1f"),
        "case": _governing_case(s),
    }


def _governing_case(s: Any) -> str:
    """The case of the bounds that governs the bridge's governing check (``[bridge.bounds]``);
    "" for a bridge without bounds."""
    return _fmt(s.get("governing_case"))


def _failure(o: BridgeOutcome) -> dict[str, Any]:
    s = o.summary
    return {
        "id": o.id,
        "line": o.line,
        "failing": ", ".join(s["failing_rules"]),
        "warning": ", ".join(s.get("warning_rules", [])),
    }


def _problem(o: BridgeOutcome) -> dict[str, Any]:
    return {"id": o.id or "(no id)", "line": o.line, "state": o.state, "error": o.error}


def summary_context(summary: BatchSummary, inventory: str = "") -> dict[str, Any]:
    """The context of ``templates/batch/summary.html`` (plain values only)."""
    order = ranked(summary)
    return {
        "inventory": inventory,
        "version": __version__,
        "backend": summary.backend or "-",
        "created": utc_now(),
        "counts": _counts(summary),
        "aborted": summary.aborted,
        "rows": [_ranked_row(rank, o) for rank, o in order],
        "failures": [_failure(o) for _, o in order if o.summary.get("failing_rules")],
        "problems": [
            _problem(o) for _, o in order if o.state in ("input_error", "error", "not_run")
        ],
    }


def render_summary_html(summary: BatchSummary, inventory: str = "") -> str:
    from bridgecheck.reporting.render import render_html

    return render_html(summary_context(summary, inventory), TEMPLATE)


def write_summary_pdf(summary: BatchSummary, path: Path, inventory: str = "") -> Path | None:
    """Write ``summary.pdf`` atomically; None (and a warning on stderr) without weasyprint."""
    from bridgecheck.reporting.render import PDFUnavailableError, render_pdf

    context = summary_context(summary, inventory)
    try:
        pdf = render_pdf(context, TEMPLATE)
    except PDFUnavailableError as exc:
        print(f"bridgecheck batch: summary.pdf not written: {exc}", file=sys.stderr)
        return None
    atomic_write_bytes(Path(path), pdf)
    return Path(path)
