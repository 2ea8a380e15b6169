"""``bridgecheck check PROJECT.toml``: every design check of a project, its report and JSON.

Exit status of ``check``: 0 when no check fails (warnings are printed but pass), 1 when any check
fails or errors, 2 on input errors (raised as BridgecheckError and handled by cli.main).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # imported when a command runs: the parser stays cheap to build
    from bridgecheck.analysis.report import CheckReport


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "check",
        help="run every design check of a project file",
        description="Sweep the project's trains, apply the corrected moving-load "
        "model, cross-check with VBI near resonance and run the rule packs.",
    )
    p.add_argument("project", help="project TOML file (see examples/crh3_32m.toml)")
    p.add_argument("--json", metavar="OUT", help="write the results as JSON ('-' = stdout)")
    p.add_argument("-o", "--output", metavar="REPORT.pdf", help="write the PDF report")
    p.add_argument("--html", metavar="OUT.html", help="write the HTML report")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary table")
    p.set_defaults(func=run)


# ------------------------------------------------------------------------------------ check
def _num(x: Any) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.4g}"


def summary_table(report: CheckReport) -> str:
    from bridgecheck.rules.results import Status

    rows = [("status", "rule", "demand", "capacity", "unit", "util", "note")]
    for r in report.results:
        util = "-" if r.utilisation is None else f"{100 * r.utilisation:.0f}%"
        flag = "*" if r.unverified else ""
        note = r.note if len(r.note) <= 70 else r.note[:67] + "..."
        rows.append(
            (
                str(r.status).upper() + flag,
                r.rule_id,
                _num(r.demand),
                _num(r.capacity),
                r.unit,
                util,
                note,
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(6)]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(row[:6], widths, strict=True)) + "  " + row[6]
        for row in rows
    ]
    lines.insert(1, "-" * (sum(widths) + 12))
    counts = {s: sum(1 for r in report.results if r.status is s) for s in Status}
    lines.append("")
    lines.append(
        "overall: "
        + str(report.status).upper()
        + "  ("
        + ", ".join(f"{n} {s}" for s, n in counts.items() if n)
        + "; * = unverified, "
        "uses L-tagged values)"
    )
    tot = report.timings.get("total_s")
    if tot is not None:
        lines.append(f"time: {tot:.1f} s")
    return "\n".join(lines)


def _jsonable(x: Any) -> Any:
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (str, int, bool)) or x is None:
        return x
    try:
        return _jsonable(float(x))
    except (TypeError, ValueError):
        return str(x)


def _records(df: Any) -> list[dict[str, Any]] | None:
    if df is None:
        return None
    return [_jsonable(r) for r in df.to_dict(orient="records")]


#: Run metadata left out of the JSON so that the same inputs give the same bytes on one process
#: or many: wall-clock date and timings, and how the sweeps were executed. The PDF/HTML report
#: and the summary table still show them.
RUN_SETTINGS = ("executor", "workers")


def report_as_dict(report: CheckReport) -> dict[str, Any]:
    """JSON-ready view of a CheckReport (sweep rows included); deterministic: no date, timings
    or executor (see :data:`RUN_SETTINGS`)."""
    return _jsonable(
        {
            "project": getattr(report.project, "name", ""),
            "input_hash": getattr(report.project, "input_hash", ""),
            "status": str(report.status),
            "cases": _cases(report),
            "results": _results(report),
            "governing": _records(report.governing),
            "resonance": _records(report.resonance),
            "cross_check": _records(report.cross_check),
            "sweeps": _records(report.sweeps),
            "packs": [p.__dict__ for p in report.packs],
            "data_values": [{**d.__dict__, "unverified": d.unverified} for d in report.data_values],
            "settings": {k: v for k, v in dict(report.settings).items() if k not in RUN_SETTINGS},
            "software": dict(report.software),
            **_bounds_tables(report),
        }
    )


def _with_case(d: dict[str, Any], levels: dict[str, str]) -> dict[str, Any]:
    """A result's dict with ``governing_case``, its sub-results' too (they share its case)."""
    d["governing_case"] = dict(levels)
    d["sub_results"] = [_with_case(s, levels) for s in d["sub_results"]]
    return d


def _results(report: CheckReport) -> list[dict[str, Any]]:
    """Every result's dict with ``governing_case``: each bounded input → ``"lower"``,
    ``"nominal"``, ``"upper"`` or ``"interior"`` in the case that governs it ({} without
    ``[bridge.bounds]``)."""
    b = report.bounds
    return [
        _with_case(r.as_dict(), b.governing_case(i) if b is not None else {})
        for i, r in enumerate(report.results)
    ]


def _cases(report: CheckReport) -> list[dict[str, Any]]:
    """The cases run: only ``nominal`` without ``[bridge.bounds]``."""
    b = report.bounds
    if b is None:
        f1 = float(report.project.bridge.first_frequency_hz)
        return [
            {
                "name": "nominal",
                "kind": "nominal",
                "levels": {},
                "values": {},
                "first_frequency_hz": f1,
                "reason": "",
            }
        ]
    freq = dict(zip(b.case_table["case"], b.case_table["first_frequency_hz"], strict=True))
    return [
        {
            "name": c.name,
            "kind": c.kind,
            "levels": dict(c.levels),
            "values": dict(c.values),
            "first_frequency_hz": float(freq[c.name]),
            "reason": c.reason,
        }
        for c in b.cases
    ]


def _bounds_tables(report: CheckReport) -> dict[str, Any]:
    """With ``[bridge.bounds]``: the envelope (design values per case, train and speed), its
    governing case per quantity and the sensitivity table; nothing without bounds."""
    b = report.bounds
    if b is None:
        return {}
    return {
        "envelope": _records(b.envelope),
        "envelope_governing": dict(b.governing),
        "sensitivity": _records(b.sensitivity),
    }


def exit_code(report: CheckReport) -> int:
    from bridgecheck.rules.results import Status

    return 1 if any(r.status in (Status.FAIL, Status.ERROR) for r in report.results) else 0


def _report_writer(args: argparse.Namespace) -> Callable[..., Any] | None:
    """``write_report`` when a report is asked for, imported before any work is done."""
    if not (args.output or args.html):
        return None
    from bridgecheck.reporting.render import write_report

    return write_report


def run(args: argparse.Namespace) -> int:
    from bridgecheck.analysis.pipeline import check
    from bridgecheck.model.project import load_project

    _check_targets(args)
    writer = _report_writer(args)
    project = load_project(args.project)
    progress = None
    if not args.quiet:
        from bridgecheck.runtime.progress import make_progress

        progress = make_progress("check", quiet=args.quiet)
    report = check(project, progress=progress)
    if args.json:
        _write_json(args.json, report)
    if writer is not None:
        if args.output:
            writer(report, args.output, fmt="pdf")
        if args.html:
            writer(report, args.html, fmt="html")
    if not args.quiet and args.json != "-":
        print(summary_table(report))
    return exit_code(report)


def _check_targets(args: argparse.Namespace) -> None:
    """Every output target is checked before any work: a bad path costs no solve, writes
    nothing; and is removed when the command is interrupted after writing it (the outputs of a
    check belong together)."""
    from bridgecheck.runtime import interrupts
    from bridgecheck.runtime.files import check_target

    if args.json and args.json != "-":
        check_target("--json", args.json)
        interrupts.discard_on_interrupt(args.json)
    if args.output:
        check_target("-o/--output", args.output)
        interrupts.discard_on_interrupt(args.output)
    if args.html:
        check_target("--html", args.html)
        interrupts.discard_on_interrupt(args.html)


def _write_json(target: str, report: CheckReport) -> None:
    """The results as JSON on stdout (``-``) or in a file (written atomically)."""
    from bridgecheck.runtime.files import write_text_atomic

    text = json.dumps(report_as_dict(report), indent=1, ensure_ascii=False)
    if target == "-":
        sys.stdout.write(text + "\n")
    else:
        write_text_atomic("--json", target, text + "\n")
