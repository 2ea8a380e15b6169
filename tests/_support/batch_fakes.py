"""Stand-ins for ``bridgecheck.check`` and ``write_report`` for the batch machinery tests.

They must be module-level (picklable by reference) so pool workers and Dask workers can run
them; pytest puts ``tests/`` on ``sys.path`` (pyproject ``pythonpath``) and workers inherit it.

``fake_check`` computes real, cheap numbers (exact static midspan deflection of every train,
EN 1990 A2 L/600 limit) with a NumPy reduction, so the bit-identity tests across backends compare
floating-point work done in different processes. Bridge names steer failures:
``boom`` → SolverError; ``bug`` → ZeroDivisionError; ``crash-once`` → the worker process dies
(``os._exit``) the first time (marker file in $BRIDGECHECK_TEST_CRASH_DIR), then succeeds;
``crash-always`` → the worker dies every time.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.report import CheckReport
from bridgecheck.errors import SolverError
from bridgecheck.rules.results import CheckResult, ClauseRef

CALLS_DIR_ENV = "BRIDGECHECK_TEST_CALLS_DIR"


def _record_call(project: Any) -> None:
    d = os.environ.get(CALLS_DIR_ENV)
    if d:
        Path(
            d,
            f"{project.meta.get('reference', project.name)}.{os.getpid()}."
            f"{len(list(Path(d).iterdir()))}",
        ).touch()


def fake_check(project: Any, executor: Any = None, progress: Any = None) -> CheckReport:
    _record_call(project)
    name = project.bridge.name
    if "boom" in name:
        raise SolverError(f"fake solver diverged for {name}")
    if "bug" in name:
        raise ZeroDivisionError("division by zero (a bug in the check)")
    if "crash-always" in name:
        os._exit(3)
    if "crash-once" in name:
        marker = Path(os.environ["BRIDGECHECK_TEST_CRASH_DIR"]) / f"{project.meta['reference']}"
        if not marker.exists():
            marker.touch()
            os._exit(3)
    b = project.bridge
    speeds = project.analysis.speeds_kmh
    rows, results = [], []
    limit = b.span_m / 600.0
    worst = None
    for tr in project.trains:
        w, _ = b.max_static_deflection(tr)
        # a speed-dependent "DAF" that exercises vectorised floating point
        daf = 1.0 + 0.3 * np.abs(np.sin(speeds / (10.0 * b.frequency_hz(1)))) / (
            1.0 + b.damping_ratio * 50
        )
        i = int(np.argmax(daf))
        d = float(w * daf[i])
        rows.append(
            {
                "train": tr.name,
                "speed_kmh": float(speeds[i]),
                "daf": float(daf[i]),
                "max_displacement_mm": d * 1e3,
                "static_mm": float(w) * 1e3,
            }
        )
        if worst is None or d > worst[0]:
            worst = (d, tr.name, float(speeds[i]))
    assert worst is not None
    results.append(
        CheckResult.from_demand_capacity(
            rule_id="FAKE:deflection",
            clause=ClauseRef("EN 1990", "2002", "A2.4.4.2.3"),
            title="midspan deflection (fake)",
            demand=worst[0],
            capacity=limit,
            unit="m",
            governing={"train": worst[1], "speed_kmh": worst[2]},
            pack="fake",
        )
    )
    results.append(
        CheckResult.from_demand_capacity(
            rule_id="FAKE:frequency",
            clause=ClauseRef("EN 1991-2", "2003", "6.4.4"),
            title="first frequency above 80/L (fake)",
            demand=float(b.frequency_hz(1)),
            capacity=80.0 / b.span_m,
            unit="Hz",
            operator=">=",
            pack="fake",
        )
    )
    return CheckReport(
        project=project,
        results=tuple(results),
        sweeps=pd.DataFrame(rows),
        resonance=None,
        cross_check=None,
        governing=pd.DataFrame(rows),
        created="2026-01-01T00:00:00",
    )


def fake_render(report: Any, path: Path, fmt: str = "pdf") -> Path:
    if "badreport" in report.project.bridge.name:
        raise RuntimeError("fake renderer broke")
    Path(path).write_bytes(f"%FAKE-{fmt} {report.project.bridge.name} {report.status}\n".encode())
    return Path(path)


def where_render(report: Any, path: Path, fmt: str = "pdf") -> Path:
    """A renderer that writes which process rendered the report, and where its temporary files
    go (the report of a batch is rendered by a pool worker, in the pool's temporary folder)."""
    import tempfile

    Path(path).write_text(f"pid={os.getpid()} tmp={tempfile.gettempdir()} at={path}\n")
    return Path(path)
