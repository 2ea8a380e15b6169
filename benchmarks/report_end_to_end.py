"""Cold end-to-end time of the bundled example: load → check() → write_report (PDF).

Run:  .venv/bin/python benchmarks/report_end_to_end.py [examples/crh3_32m.toml] [out.pdf]
Prints seconds per stage. Goal (issue 5): ≤ 30 s on the 2-core development machine.
"""

from __future__ import annotations

import sys
import time

t_start = time.perf_counter()
from bridgecheck import check  # noqa: E402
from bridgecheck.model.project import load_project  # noqa: E402
from bridgecheck.reporting import write_report  # noqa: E402

t_import = time.perf_counter()
src = sys.argv[1] if len(sys.argv) > 1 else "examples/crh3_32m.toml"
out = sys.argv[2] if len(sys.argv) > 2 else "out/crh3_32m_report.pdf"
project = load_project(src)
t0 = time.perf_counter()
report = check(project)
t1 = time.perf_counter()
stages: dict[str, float] = {}
write_report(report, out, timings=stages)
t2 = time.perf_counter()
print(f"imports            {t_import - t_start:7.2f} s")
stage_s = {k: round(v, 2) for k, v in report.timings.items()}
print(f"check()            {t1 - t0:7.2f} s   {stage_s}")
print(f"report html        {stages['html_s']:7.2f} s")
print(f"report pdf         {stages['pdf_s']:7.2f} s")
print(f"write_report total {t2 - t1:7.2f} s")
print(f"end to end         {t2 - t_start:7.2f} s   -> {out}")
