"""Line-scale batch checking: schedule one task per bridge on any executor, resumably.

``bridgecheck batch INVENTORY.csv -o OUTDIR`` (see :mod:`bridgecheck.cli.batch`) or
:func:`run_batch` checks every bridge of a line with :func:`bridgecheck.check` and writes, per
bridge, ``result.json`` (:mod:`~bridgecheck.batch.results`), the report and ``manifest.json``
(:mod:`~bridgecheck.batch.outputs`), then ``summary.csv`` and ``summary.pdf``
(:mod:`~bridgecheck.batch.summary`). The inventory is read by :mod:`~bridgecheck.batch.inventory`;
a rerun skips the bridges whose outputs are complete and whose input hash
(:mod:`~bridgecheck.batch.hashing`) has not changed.

Scheduling: at most a window of tasks is in flight (twice the workers). When a worker process
dies, the bridges that were in flight are suspects: on the restarted pool they run one at a
time first, so a bridge that kills its worker alone is reported and the others go on.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bridgecheck.batch import outputs
from bridgecheck.batch.hashing import check_fn_name
from bridgecheck.batch.inventory import BridgeRow, Inventory, load_inventory
from bridgecheck.batch.layout import SUMMARY_CSV, SUMMARY_PDF
from bridgecheck.batch.outcomes import BatchProgress, BatchSummary, BridgeOutcome, row_outcome
from bridgecheck.batch.summary import write_summary_csv, write_summary_pdf
from bridgecheck.batch.task import BridgeTask, CheckFn, Payload, RenderFn, run_task
from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.runtime import interrupts
from bridgecheck.runtime.locks import folder_lock

__all__ = ["PROGRESS_POLL_S", "run_batch"]

#: How often the parent passes on the workers' progress of the bridges in flight [s].
PROGRESS_POLL_S = 0.25
#: A bridge in flight counts at most this fraction of its passages until it is recorded.
_IN_FLIGHT_CAP = 0.99

_DIED_ALONE = (
    "the worker process died while checking this bridge alone (killed, out of memory or crashed)"
)
_DIED_PENDING = (
    "a worker process died (killed, out of memory or crashed) while this bridge was pending; "
    "in a script, call run_batch under if __name__ == '__main__':"
)


def run_batch(
    inventory: Inventory | str | Path,
    outdir: str | Path,
    *,
    executor: Executor | None = None,
    check_fn: CheckFn | None = None,
    render_fn: RenderFn | None = None,
    progress: Callable[[BatchProgress], None] | None = None,
    report_format: str | None = "pdf",
    force: bool = False,
    defaults: Mapping[str, Any] | None = None,
    summary_pdf: bool = True,
    backend: str = "",
    max_pool_restarts: int = 2,
    notice: Callable[[str], None] | None = None,
) -> BatchSummary:
    """Check every bridge of ``inventory``; write results, reports, manifests and the summary.

    Args:
        inventory: an :class:`Inventory` or the path of an inventory CSV.
        outdir: output folder (created).
        executor: any :class:`concurrent.futures.Executor`; None → a local process pool
            (:func:`bridgecheck.runtime.executors.process_pool`: every core, BLAS threads pinned
            to 1), owned and restarted if a worker dies.
        check_fn: ``check_fn(project, executor=...) -> CheckReport`` (default
            :func:`bridgecheck.check`); must be picklable for process pools (module level).
        render_fn: ``render_fn(report, path, fmt=...)`` writing the report (default
            :func:`bridgecheck.reporting.render.write_report`).
        progress: called after each bridge with a :class:`BatchProgress`.
        report_format: ``"pdf"``, ``"html"`` or None (no per-bridge report).
        force: redo every bridge even when complete.
        defaults: project tables applied to every row (only when ``inventory`` is a path).
        summary_pdf: also write ``summary.pdf`` (CSV is always written).
        backend: how the run is described in the manifests and the summary.
        max_pool_restarts: times in a row an owned process pool is restarted after a worker
            died without any bridge finishing in between; then the pending bridges are
            reported as errors.
        notice: receives one-line notices (a stale lock of the output folder taken over);
            default: printed on stderr.

    The output folder is locked for the run (:func:`bridgecheck.runtime.locks.folder_lock`):
    a second run on the same folder raises :class:`InputError` naming the folder and the pid
    of the run that holds it. Interrupted (Ctrl-C, SIGTERM), the finished bridges are kept and
    ``summary.csv`` is written (not ``summary.pdf``, which would take longer than a stop may);
    the same call again resumes.
    """
    clock = _Clock()
    if report_format not in (None, "pdf", "html"):
        raise InputError("report format", report_format, "'pdf', 'html' or None")
    inv = (
        inventory
        if isinstance(inventory, Inventory)
        else load_inventory(inventory, defaults, check_fn=check_fn)
    )
    out = _output_folder(outdir)
    options = _Options(
        check_fn=check_fn,
        render_fn=render_fn,
        report_format=report_format,
        engine=check_fn_name(check_fn),
        backend=backend or ("process pool" if executor is None else type(executor).__name__),
        started=clock.started_utc,
    )
    with folder_lock(out, "bridgecheck batch") as lock:
        if lock.took_over:
            (notice or _print_notice)(lock.took_over)
        run = _Run(out, options, clock, progress)
        run.outcomes.update(_bad_row_outcomes(inv))
        run.plan(_rows_to_check(inv, out, options, force, run.outcomes))
        return _execute(inv, run, executor, max_pool_restarts, summary_pdf)


def _execute(
    inv: Inventory, run: _Run, executor: Executor | None, max_pool_restarts: int, summary_pdf: bool
) -> BatchSummary:
    """Check the pending bridges, then write the summary (also when interrupted)."""
    try:
        _check_pending(run, executor, max_pool_restarts)
    except KeyboardInterrupt:
        run.mark_pending("interrupted")
        _finish(inv, run.out, run.outcomes, False, "interrupted", run.clock)
        raise
    run.mark_pending(run.aborted or "not run")
    return _finish(
        inv, run.out, run.outcomes, summary_pdf, run.aborted, run.clock, run.done, run.backend
    )


def _print_notice(message: str) -> None:
    print(f"bridgecheck batch: {message}", file=sys.stderr)


# =========================================================================== set-up
@dataclass(frozen=True)
class _Clock:
    t_start: float = field(default_factory=time.perf_counter)
    started_utc: str = field(default_factory=outputs.utc_now)

    def elapsed_s(self) -> float:
        return time.perf_counter() - self.t_start


@dataclass(frozen=True)
class _Options:
    """How every bridge of the run is checked and written."""

    check_fn: CheckFn | None
    render_fn: RenderFn | None
    report_format: str | None
    engine: str
    backend: str
    started: str

    def task(self, row: BridgeRow) -> BridgeTask:
        return BridgeTask(
            row.id,
            row.data,
            row.project,
            row.input_hash,
            self.check_fn,
            self.render_fn,
            self.report_format,
        )


def _output_folder(outdir: str | Path) -> Path:
    out = Path(outdir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            "output folder", str(out), "a folder that can be created", exc.strerror
        ) from None
    return out


def _bad_row_outcomes(inv: Inventory) -> dict[str, BridgeOutcome]:
    return {
        f"line{err.line}": BridgeOutcome(
            id=err.id, line=err.line, state="input_error", status="error", error=err.error
        )
        for err in inv.errors
    }


def _rows_to_check(
    inv: Inventory,
    out: Path,
    options: _Options,
    force: bool,
    outcomes: dict[str, BridgeOutcome],
) -> list[BridgeRow]:
    """The rows to check now; complete, unchanged bridges go into ``outcomes`` as skipped."""
    todo: list[BridgeRow] = []
    for row in inv.rows:
        folder = out / row.id
        outputs.clean_temp(folder)
        if not force and outputs.outputs_complete(
            row, folder, options.report_format, options.engine
        ):
            try:
                outcomes[row.id] = outputs.outcome_from_result(row, folder, "skipped")
                continue
            except (OSError, ValueError):
                pass
        todo.append(row)
    return todo


# =========================================================================== the run's state
class _Run:
    """The state of one run: pending rows, outcomes, passages done, why it stopped early."""

    def __init__(
        self,
        out: Path,
        options: _Options,
        clock: _Clock,
        progress: Callable[[BatchProgress], None] | None,
    ) -> None:
        self.out = out
        self.options = options
        self.clock = clock
        self.progress = progress
        self.outcomes: dict[str, BridgeOutcome] = {}
        self.pending: dict[str, BridgeRow] = {}
        self.n_todo = 0
        self.total = 0
        self.done = 0  # passages of the bridges finished in this run
        #: bridge id → the fraction done of a bridge in flight (its worker's estimate)
        self.partial: dict[str, float] = {}
        self.aborted = ""

    @property
    def backend(self) -> str:
        return self.options.backend

    def plan(self, todo: list[BridgeRow]) -> None:
        self.pending = {r.id: r for r in todo}
        self.n_todo = len(todo)
        self.total = sum(r.passages for r in todo)

    def report_progress(self, last_id: str, timings: Mapping[str, float] | None = None) -> None:
        """A progress record: passages of the finished bridges plus the estimated part of the
        bridges in flight."""
        if self.progress is not None:
            in_flight = sum(
                self.pending[i].passages * f for i, f in self.partial.items() if i in self.pending
            )
            self.progress(
                BatchProgress(
                    self.done + int(in_flight),
                    self.total,
                    self.n_todo - len(self.pending),
                    self.n_todo,
                    self.clock.elapsed_s(),
                    last_id,
                    dict(timings or {}),
                )
            )

    def in_flight(self, fractions: Mapping[str, float]) -> None:
        """Fractions done reported by the workers of bridges still pending: kept (never
        decreasing, below 1 until the bridge is recorded) and reported."""
        changed = False
        for i, f in fractions.items():
            if i in self.pending:
                f = min(max(f, self.partial.get(i, 0.0)), _IN_FLIGHT_CAP)
                changed = changed or f != self.partial.get(i)
                self.partial[i] = f
        if changed:
            self.report_progress("")

    def record(self, row: BridgeRow, payload: Payload) -> None:
        """A finished task: write its outputs (or record its error) and report progress."""
        self.partial.pop(row.id, None)
        self.pending.pop(row.id, None)
        self.done += row.passages
        if not payload.get("ok"):
            self.outcomes[row.id] = row_outcome(row, "error", payload.get("error", "unknown error"))
        else:
            self.outcomes[row.id] = self._write(row, payload)
        self.report_progress(row.id, payload.get("timings"))

    def _write(self, row: BridgeRow, payload: Payload) -> BridgeOutcome:
        o = self.options
        try:
            return outputs.write_outputs(
                row, self.out / row.id, payload, o.report_format, o.backend, o.started, o.engine
            )
        except OSError as exc:
            if exc.errno in outputs.FATAL_ERRNOS:
                self.aborted = f"stopped: cannot write to {self.out} ({exc.strerror})"
            return row_outcome(row, "error", f"cannot write outputs: {exc}")

    def fail_pending(self, error: str) -> None:
        for row in self.pending.values():
            self.outcomes[row.id] = row_outcome(row, "error", error)
        self.pending.clear()

    def mark_pending(self, why: str) -> None:
        """Every bridge still pending did not run (``why``: interrupted, stopped, ...)."""
        for row in self.pending.values():
            self.outcomes.setdefault(row.id, row_outcome(row, "not_run", why))


# =========================================================================== scheduling
def _check_pending(run: _Run, executor: Executor | None, max_pool_restarts: int) -> None:
    """Rounds of :class:`_Round` until no bridge is pending; an owned pool whose worker died
    is restarted (at most ``max_pool_restarts`` times without progress in between)."""
    own = executor is None
    restarts = 0
    suspects: list[str] = []
    while run.pending and not run.aborted:
        n_before = len(run.pending)
        with _executor(executor) as ex:
            rnd = _Round(run, ex, suspects)
            rnd.run()
        suspects = rnd.suspects
        run.partial.clear()  # the bridges still pending start again in the next round
        if not rnd.broken:
            continue
        if len(run.pending) < n_before:
            restarts = 0  # progress since the last restart: count afresh
        if own and restarts < max_pool_restarts:
            restarts += 1
            continue
        run.fail_pending(_DIED_PENDING)


@contextlib.contextmanager
def _executor(executor: Executor | None) -> Iterator[Executor]:
    """The caller's executor, or a fresh owned process pool (one per round)."""
    if executor is not None:
        yield executor
        return
    from bridgecheck.runtime.executors import owned_pool

    with owned_pool(progress_channel=True) as pool:
        yield pool


def _window(ex: Executor) -> int:
    """Tasks in flight: one for the serial executor, twice the workers otherwise (keeps workers
    busy while bounding memory and what a Ctrl-C throws away)."""
    from bridgecheck.runtime.executors import SerialExecutor

    if isinstance(ex, SerialExecutor):
        return 1
    n = getattr(ex, "_max_workers", None)
    if n is None:
        client = getattr(ex, "_client", None)
        try:
            n = sum(client.nthreads().values()) if client is not None else None
        except Exception:
            n = None
    return max(2 * int(n or 8), 2)


class _Round:
    """One pass over the pending bridges on one executor, until they are done, the run is
    aborted or a worker dies (``broken``; the bridges then in flight become ``suspects``).

    The suspects of the previous round run first and one at a time (``isolated``).
    """

    def __init__(self, run: _Run, ex: Executor, suspects: list[str]) -> None:
        isolate = [run.pending[i] for i in suspects if i in run.pending]
        rest = [r for r in run.pending.values() if r.id not in set(suspects)]
        self.run_state = run
        self.ex = ex
        self.queue = deque(isolate + rest)
        self.isolated = {r.id for r in isolate}
        self.window = _window(ex)
        self.futures: dict[Future[Payload], BridgeRow] = {}
        self.broken = False
        self.suspects: list[str] = []

    def run(self) -> None:
        run = self.run_state
        run.report_progress("")
        try:
            while (self.queue or self.futures) and not run.aborted:
                self._submit()
                if not self.futures:
                    break
                self._collect()
                if self.broken:
                    self.suspects.extend(r.id for r in self.futures.values())
                    break
        finally:
            for f in self.futures:
                f.cancel()

    def _limit(self) -> int:
        """One task at a time while an isolated bridge runs or is next, else the window."""
        busy = {r.id for r in self.futures.values()}
        if self.queue:
            busy.add(self.queue[0].id)
        return 1 if busy & self.isolated else self.window

    def _submit(self) -> None:
        while self.queue and not self.broken and len(self.futures) < self._limit():
            row = self.queue.popleft()
            try:
                fut = self.ex.submit(run_task, self.run_state.options.task(row))
            except BrokenProcessPool:
                self.broken = True
                self.queue.appendleft(row)
                return
            self.futures[fut] = row

    def _collect(self) -> None:
        """Wait for at least one task (passing on the workers' progress meanwhile); record the
        finished ones in submission order."""
        alone = len(self.futures) == 1 and next(iter(self.futures.values())).id in self.isolated
        channel = getattr(self.ex, "progress_channel", None)
        while True:
            timeout = PROGRESS_POLL_S if channel is not None else None
            done, _ = wait(self.futures, timeout=timeout, return_when=FIRST_COMPLETED)
            if channel is not None:
                self.run_state.in_flight(channel.drain())
            if done:
                break
        order = {id(f): i for i, f in enumerate(self.futures)}
        for fut in sorted(done, key=lambda f: order[id(f)]):
            row = self.futures.pop(fut)
            payload = self._payload(fut, row, alone)
            if payload is None:
                continue
            self.run_state.record(row, payload)
            if self.run_state.aborted:
                return

    def _payload(self, fut: Future[Payload], row: BridgeRow, alone: bool) -> Payload | None:
        """The task's payload; None when the bridge stays pending (cancelled, or a suspect)."""
        try:
            return fut.result()
        except BrokenProcessPool:
            signum = interrupts.requested()
            if signum is not None:  # the stop killed the workers: not the bridge's fault
                raise interrupts.Interrupted(signum) from None
            self.broken = True
            if alone:
                return {"ok": False, "error": _DIED_ALONE}
            self.suspects.append(row.id)
            return None
        except CancelledError:
            return None
        except Exception as exc:
            return {"ok": False, "error": f"worker failed ({type(exc).__name__}: {exc})"}


# =========================================================================== the summary
def _finish(
    inv: Inventory,
    out: Path,
    outcomes: Mapping[str, BridgeOutcome],
    summary_pdf: bool,
    aborted: str,
    clock: _Clock,
    passages: int = 0,
    backend: str = "",
) -> BatchSummary:
    """The run's :class:`BatchSummary`, written as ``summary.csv`` (and ``summary.pdf``)."""
    summary = BatchSummary(
        outdir=str(out),
        outcomes=tuple(sorted(outcomes.values(), key=lambda o: (o.line, o.id))),
        passages_run=passages,
        elapsed_s=clock.elapsed_s(),
        backend=backend,
        aborted=aborted,
    )
    try:
        write_summary_csv(summary, out / SUMMARY_CSV)
        if summary_pdf:
            write_summary_pdf(summary, out / SUMMARY_PDF, inventory=inv.path)
    except OSError as exc:
        if not aborted:
            raise BridgecheckError(f"cannot write the summary in {out}: {exc}") from None
    return summary
