"""Check time of the two multi-span examples: a continuous girder and a viaduct.

Run:  .venv/bin/python benchmarks/bench_spans.py [--pdf]
Prints, per example, the check() time next to its target (about a minute on the 2-core
development machine) and their ratio, the stage timings, and with --pdf the report time.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from bridgecheck import check
from bridgecheck.model.project import load_project
from bridgecheck.reporting import write_report

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("examples/continuous_40_56_40.toml", "examples/viaduct_5x32.toml")
TARGET_S = 60.0


def main() -> None:
    pdf = "--pdf" in sys.argv[1:]
    print(f"{'example':40s} {'check [s]':>10s} {'target [s]':>10s} {'ratio':>6s}  stages")
    for rel in EXAMPLES:
        project = load_project(ROOT / rel)
        t0 = time.perf_counter()
        report = check(project)
        dt = time.perf_counter() - t0
        stages = {k: round(v, 1) for k, v in report.timings.items() if k.endswith("_s")}
        print(f"{rel:40s} {dt:10.1f} {TARGET_S:10.0f} {dt / TARGET_S:6.2f}  {stages}")
        if pdf:
            with tempfile.TemporaryDirectory() as tmp:
                t1 = time.perf_counter()
                write_report(report, Path(tmp) / "r.pdf")
                print(f"{'  report (PDF)':40s} {time.perf_counter() - t1:10.1f}")


if __name__ == "__main__":
    main()
