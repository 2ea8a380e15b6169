"""The summary of a batch run: ``summary.csv`` (deterministic) and ``summary.pdf``.

Bridges are ranked by their governing utilisation (the largest demand/capacity of any rule with
a utilisation, status pass/fail/warn), highest first; ties by id. Bridges without a utilisation
(bad rows, errors, runs where every rule is n/a) follow in inventory order. The CSV holds no
timestamps and no per-run state (a rerun that skips every bridge writes the same bytes); floats
are written with ``repr`` (shortest round trip). The PDF adds the date, the backend and the
counts of this run, lists every failure and every bad row with its error.

The PDF is rendered from an in-module jinja2 template (autoescaped, StrictUndefined: bridge ids,
names and error texts from users never become markup) by weasyprint with a URL fetcher that
refuses every URL (the page has no external resources).
"""

from __future__ import annotations

import csv
import io
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bridgecheck import __version__

if TYPE_CHECKING:  # pragma: no cover
    from bridgecheck.batch.runner import BatchSummary, BridgeOutcome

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
    "span_m",
    "first_frequency_hz",
    "failing_rules",
    "warning_rules",
    "error_rules",
    "error",
)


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


def _state(o: BridgeOutcome) -> str:
    return "ok" if o.state in ("checked", "skipped") else o.state


def summary_rows(summary: BatchSummary) -> list[dict[str, str]]:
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
    from bridgecheck.batch.runner import atomic_write_bytes

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(summary_rows(summary))
    atomic_write_bytes(Path(path), buf.getvalue().encode("utf-8"))
    return Path(path)


_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Line check summary</title>
<style>
@page { size: A4 landscape; margin: 14mm 12mm 16mm 12mm;
  @bottom-right { content: "page " counter(page) " of " counter(pages); font-size: 8pt;
    font-family: sans-serif; }
  @bottom-left { content: "bridgecheck {{ version }} — batch summary"; font-size: 8pt;
    font-family: sans-serif; } }
body { font-family: sans-serif; font-size: 8.5pt; }
h1 { font-size: 15pt; margin: 0 0 2mm 0; } h2 { font-size: 11pt; margin: 5mm 0 2mm 0; }
table { border-collapse: collapse; width: 100%; }
th, td { border-bottom: 0.3pt solid #999; padding: 1mm 1.5mm; text-align: left; vertical-align: top; }
th { background: #eee; } td.nw { white-space: nowrap; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.bar { display: inline-block; height: 2.4mm; background: #4a7; }
.bar.over { background: #c33; }
.fail { color: #b00; font-weight: bold; } .warn { color: #a60; } .error { color: #b00; }
.meta td { border: none; padding: 0.3mm 3mm 0.3mm 0; }
</style></head><body>
<h1>Line check summary</h1>
<table class="meta">
<tr><td>Inventory</td><td>{{ inventory }}</td></tr>
<tr><td>Written</td><td>{{ created }}</td></tr>
<tr><td>Software</td><td>bridgecheck {{ version }}; backend: {{ backend }}</td></tr>
<tr><td>Bridges</td><td>{{ counts.total }} in the inventory: {{ counts.checked }} checked now,
{{ counts.skipped }} unchanged (skipped), {{ counts.input_error }} bad rows, {{ counts.error }} errors,
{{ counts.not_run }} not run</td></tr>
<tr><td>Results</td><td>{{ counts.fail }} failing, {{ counts.warn }} with warnings,
{{ counts.pass }} passing</td></tr>
{% if aborted %}<tr><td>Run</td><td class="error">{{ aborted }}</td></tr>{% endif %}
</table>

<h2>Spans ranked by governing utilisation</h2>
<table>
<thead><tr><th>#</th><th>id</th><th>span [m]</th><th>f1 [Hz]</th><th>status</th>
<th>utilisation</th><th></th><th>governing rule</th><th>clause</th><th>train</th><th>speed [km/h]</th></tr></thead>
<tbody>
{% for r in rows if r.rank %}
<tr><td class="num">{{ r.rank }}</td><td>{{ r.id }}</td><td class="num">{{ r.span }}</td>
<td class="num">{{ r.f1 }}</td><td class="{{ r.status }}">{{ r.status }}</td>
<td class="num">{{ r.util }}</td>
<td style="width:28mm"><span class="bar{{ ' over' if r.over else '' }}" style="width: {{ r.bar_mm }}mm"></span></td>
<td>{{ r.rule }}</td><td>{{ r.clause }}</td><td class="nw">{{ r.train }}</td><td class="num">{{ r.speed }}</td></tr>
{% else %}<tr><td colspan="11">No bridge has a utilisation.</td></tr>
{% endfor %}
</tbody></table>

<h2>Failures ({{ failures|length }})</h2>
{% if failures %}<table><thead><tr><th>id</th><th>row</th><th>failing rules</th><th>warnings</th></tr></thead><tbody>
{% for r in failures %}<tr><td>{{ r.id }}</td><td class="num">{{ r.line }}</td><td class="fail">{{ r.failing }}</td><td>{{ r.warning }}</td></tr>{% endfor %}
</tbody></table>{% else %}<p>No bridge fails a check.</p>{% endif %}

<h2>Bad rows and errors ({{ problems|length }})</h2>
{% if problems %}<table><thead><tr><th>id</th><th>row</th><th>state</th><th>error</th></tr></thead><tbody>
{% for r in problems %}<tr><td>{{ r.id }}</td><td class="num">{{ r.line }}</td><td>{{ r.state }}</td><td class="error">{{ r.error }}</td></tr>{% endfor %}
</tbody></table>{% else %}<p>Every row was read and checked.</p>{% endif %}
</body></html>
"""


def _num(x: Any, fmt: str) -> str:
    return "" if x is None else format(float(x), fmt)


def render_summary_html(summary: BatchSummary, inventory: str = "") -> str:
    import jinja2

    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    rows, failures, problems = [], [], []
    counts = {
        k: summary.count(k) for k in ("checked", "skipped", "input_error", "error", "not_run")
    }
    counts["total"] = len(summary.outcomes)
    for k in ("fail", "warn", "pass"):
        counts[k] = sum(o.status == k for o in summary.outcomes)
    for rank, o in ranked(summary):
        s = o.summary
        u = s.get("governing_utilisation")
        rows.append(
            {
                "rank": rank,
                "id": o.id,
                "span": _num(o.span_m, ".1f"),
                "f1": _num(o.first_frequency_hz, ".3f"),
                "status": o.status,
                "util": _num(u, ".3f"),
                "over": u is not None and u > 1.0,
                "bar_mm": 0.0 if u is None else round(min(float(u), 1.5) / 1.5 * 26.0, 2),
                "rule": s.get("governing_rule") or "",
                "clause": s.get("governing_clause") or "",
                "train": s.get("governing_train") or "",
                "speed": _num(s.get("governing_speed_kmh"), ".1f"),
            }
        )
        if s.get("failing_rules"):
            failures.append(
                {
                    "id": o.id,
                    "line": o.line,
                    "failing": ", ".join(s["failing_rules"]),
                    "warning": ", ".join(s.get("warning_rules", [])),
                }
            )
        if o.state in ("input_error", "error", "not_run"):
            problems.append(
                {"id": o.id or "(no id)", "line": o.line, "state": o.state, "error": o.error}
            )
    return env.from_string(_TEMPLATE).render(
        inventory=inventory,
        version=__version__,
        backend=summary.backend or "-",
        created=datetime.now(UTC).isoformat(timespec="seconds"),
        counts=counts,
        aborted=summary.aborted,
        rows=rows,
        failures=failures,
        problems=problems,
    )


def _refusing_fetcher() -> Any:
    from weasyprint.urls import URLFetcher

    class _Refuse(URLFetcher):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(fail_on_errors=False)

        def fetch(self, url: str, headers: Any = None) -> Any:
            raise ValueError(f"bridgecheck batch summary fetches nothing (asked for {url[:100]!r})")

    return _Refuse()


def write_summary_pdf(summary: BatchSummary, path: Path, inventory: str = "") -> Path | None:
    """Write ``summary.pdf`` atomically; None (and a warning on stderr) without weasyprint."""
    import sys

    from bridgecheck.batch.runner import atomic_write_bytes

    html = render_summary_html(summary, inventory)
    try:
        import weasyprint
    except (ImportError, OSError) as exc:
        print(
            f"bridgecheck batch: summary.pdf not written: weasyprint unavailable ({exc})",
            file=sys.stderr,
        )
        return None
    pdf = weasyprint.HTML(string=html, url_fetcher=_refusing_fetcher()).write_pdf()
    atomic_write_bytes(Path(path), pdf)
    return Path(path)
