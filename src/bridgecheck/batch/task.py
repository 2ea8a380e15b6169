"""The work of one bridge, run in a worker: check it and return the outputs' bytes.

A :class:`BridgeTask` carries the validated project (pickled to the worker); :func:`run_task`
never raises for a bridge's own problem, so one bad bridge cannot stop the others and no
exception has to be picklable. The client writes the files (:mod:`bridgecheck.batch.outputs`):
workers of a remote cluster never see the output folder.
"""

from __future__ import annotations

import tempfile
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bridgecheck.batch.hashing import canonical_json
from bridgecheck.batch.layout import report_file
from bridgecheck.batch.results import result_document
from bridgecheck.errors import BridgecheckError, InputError

__all__ = ["BridgeTask", "CheckFn", "Payload", "RenderFn", "run_task"]

#: ``check_fn(project, executor=...) -> CheckReport``
CheckFn = Callable[..., Any]
#: ``render_fn(report, path, fmt=...)`` writes the report to ``path``
RenderFn = Callable[..., Any]
#: What a task returns: ``ok``; with ok: ``json`` (bytes of result.json), ``status``, ``report``
#: (bytes or None), ``report_error``, ``timings``; without: ``error`` (and ``traceback``).
Payload = dict[str, Any]


@dataclass(frozen=True)
class BridgeTask:
    id: str
    data: Mapping[str, Any]
    project: Any
    input_hash: str
    check_fn: CheckFn | None
    render_fn: RenderFn | None
    report_format: str | None


def _default_check(project: Any, executor: Any = None, progress_key: str = "") -> Any:
    """:func:`bridgecheck.check`; with ``progress_key`` its sweep progress goes to the pool's
    progress channel (:mod:`bridgecheck.runtime.task_progress`) under that key."""
    from bridgecheck.analysis.pipeline import check

    if not progress_key:
        return check(project, executor=executor)
    from bridgecheck.runtime import task_progress

    def progress(done: int, total: int) -> None:
        if total > 0:
            task_progress.report(progress_key, done / total)

    return check(project, executor=executor, progress=progress)


def _default_render(report: Any, path: Path, fmt: str = "pdf") -> Any:
    from bridgecheck.reporting.render import write_report

    if fmt == "html":
        return write_report(report, path, fmt="html")
    if fmt == "pdf":
        return write_report(report, path, fmt="pdf")
    raise InputError("report format", fmt, "'pdf' or 'html'")


def run_task(task: BridgeTask) -> Payload:
    """Check one bridge (serially inside the worker) and render its report; see :data:`Payload`."""
    t0 = time.perf_counter()
    try:
        if task.check_fn is None:  # the real check: its progress is reported as it goes
            report = _default_check(task.project, executor="serial", progress_key=task.id)
        else:
            report = task.check_fn(task.project, executor="serial")
        doc = result_document(task.id, task.data, task.input_hash, task.project, report)
        payload: Payload = {
            "ok": True,
            "json": canonical_json(doc).encode("utf-8"),
            "status": doc["status"],
            "report": None,
            "report_error": None,
        }
        t1 = time.perf_counter()
        if task.report_format:
            _render_into(payload, report, task, task.report_format)
        payload["timings"] = {"check_s": t1 - t0, "report_s": time.perf_counter() - t1}
        return payload
    except BridgecheckError as exc:
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}", "traceback": ""}
    except Exception as exc:
        return {
            "ok": False,
            "error": f"internal error ({type(exc).__name__}: {exc})",
            "traceback": traceback.format_exc(),
        }


def _render_into(payload: Payload, report: Any, task: BridgeTask, fmt: str) -> None:
    """The report's bytes into ``payload["report"]``, or its error into ``report_error``."""
    render = task.render_fn or _default_render
    try:
        with tempfile.TemporaryDirectory(prefix="bridgecheck-batch-") as d:
            out = Path(d) / report_file(fmt)
            render(report, out, fmt=fmt)
            payload["report"] = out.read_bytes()
    except Exception as exc:
        payload["report_error"] = f"report: {type(exc).__name__}: {exc}"
