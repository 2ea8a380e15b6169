"""What happened to each bridge of a run, the run's progress and its summary (plain records)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from bridgecheck.batch.inventory import BridgeRow

__all__ = ["BatchProgress", "BatchSummary", "BridgeOutcome", "row_outcome"]


@dataclass(frozen=True)
class BatchProgress:
    """Progress of a batch run (passages of the bridges to do in this run).

    ``passages_done`` counts the passages of the bridges finished, plus — on the local process
    pool, with the real check — the estimated part of each bridge in flight (the share of its
    sweep tasks done, reported by its worker; below 1 until the bridge is finished).
    """

    passages_done: int
    passages_total: int
    bridges_done: int
    bridges_total: int
    elapsed_s: float
    last_id: str = ""
    #: seconds the last finished bridge took in its worker: ``check_s`` and ``report_s``
    last_timings: Mapping[str, float] = field(default_factory=dict)

    @property
    def rate_passages_per_s(self) -> float:
        return self.passages_done / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def eta_s(self) -> float | None:
        r = self.rate_passages_per_s
        return (self.passages_total - self.passages_done) / r if r > 0 else None


@dataclass(frozen=True)
class BridgeOutcome:
    """What happened to one bridge.

    ``state``: ``checked`` (ran now), ``skipped`` (complete and unchanged), ``input_error``
    (bad row), ``error`` (the check, the report or writing failed), ``not_run`` (interrupted).
    """

    id: str
    line: int
    state: str
    status: str = ""
    summary: Mapping[str, Any] = field(default_factory=dict)
    error: str = ""
    passages: int = 0
    span_m: float | None = None
    first_frequency_hz: float | None = None


@dataclass(frozen=True)
class BatchSummary:
    outdir: str
    outcomes: tuple[BridgeOutcome, ...]
    passages_run: int
    elapsed_s: float
    backend: str
    aborted: str = ""

    def count(self, state: str) -> int:
        return sum(o.state == state for o in self.outcomes)

    @property
    def rate_passages_per_s(self) -> float:
        return self.passages_run / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def exit_code(self) -> int:
        """0 every bridge checked and none fails; 1 a failure, an error or a bad row; 3 aborted."""
        if self.aborted:
            return 3
        bad = any(
            o.state in ("input_error", "error", "not_run") or o.status in ("fail", "error")
            for o in self.outcomes
        )
        return 1 if bad else 0


def row_outcome(row: BridgeRow, state: str, error: str) -> BridgeOutcome:
    """The outcome of a valid row that produced no result (``error`` or ``not_run``)."""
    b = row.project.bridge
    return BridgeOutcome(
        id=row.id,
        line=row.line,
        state=state,
        status="error" if state == "error" else "",
        error=error,
        passages=row.passages,
        span_m=b.span_m,
        first_frequency_hz=float(b.frequency_hz(1)),
    )
