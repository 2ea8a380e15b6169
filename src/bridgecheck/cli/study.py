"""``bridgecheck study paper``: rerun the seed paper's study and write the validation report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from bridgecheck.errors import InputError
from bridgecheck.runtime import interrupts


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "study",
        help="rerun a published study as a validation report",
        description="Rerun a published study with bridgecheck and write a validation report.",
    )
    p.add_argument("name", choices=("paper",), help="'paper': the seed paper's whole comparison")
    p.add_argument(
        "-o", "--output", default="paper_study.pdf", help="report file (default paper_study.pdf)"
    )
    p.add_argument("--html", action="store_true", help="write HTML instead of PDF")
    p.add_argument(
        "--csv", metavar="DIR", default=None, help="also write every table as CSV into DIR"
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a reduced study (fewer speeds and cases) for a preview",
    )
    p.add_argument("--serial", action="store_true", help="run in this process (no process pool)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bridgecheck.reporting.study import write_study_report, write_study_tables
    from bridgecheck.study.paper import StudyConfig, run_paper_study

    out = Path(args.output)
    if out.is_dir() or (str(out.parent) and not out.parent.is_dir()):
        raise InputError("--output", str(out), "a file path in an existing folder")
    interrupts.discard_on_interrupt(out, *([args.csv] if args.csv else []))
    cfg = StudyConfig.quick() if args.quick else StudyConfig()
    t0 = time.perf_counter()

    def progress(stage: str, done: int, total: int) -> None:
        if not args.quiet and sys.stderr.isatty():
            print(
                f"\r[{done}/{total}] {stage:<24} {time.perf_counter() - t0:6.1f} s",
                end="",
                file=sys.stderr,
                flush=True,
            )

    executor = "serial" if args.serial else None
    study = run_paper_study(cfg, executor=executor, progress=progress)
    if not args.quiet and sys.stderr.isatty():
        print(file=sys.stderr)
    if args.csv:
        write_study_tables(study, args.csv)
    path = write_study_report(study, out, fmt="html" if args.html else "pdf")
    counts = study.claims.verdict.value_counts().to_dict()
    print(
        f"paper study: {len(study.claims)} claims — {counts.get('agree', 0)} agree, "
        f"{counts.get('partly', 0)} partly, {counts.get('disagree', 0)} disagree; "
        f"{time.perf_counter() - t0:.1f} s; report {path}"
    )
    return 0
