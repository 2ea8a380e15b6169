"""``CheckReport``: everything one ``bridgecheck.check(project)`` run produced.

The report gathers every :class:`~bridgecheck.rules.results.CheckResult` of a run with the tables
(DataFrames) behind them; ``summary()`` gives one row per check and Jupyter shows it as a table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from bridgecheck.rules.results import (
    CheckResult,
    DataValue,
    PackInfo,
    Status,
    html_table,
    walk_results,
)


@dataclass(frozen=True)
class CheckReport:
    """Everything one ``bridgecheck.check(project)`` run produced.

    Attributes:
        project: the validated input.
        results: every CheckResult, in registry order.
        sweeps: all sweep rows (pandas DataFrame). Columns at least: train, model, speed_kmh,
            daf, max_displacement_mm, max_acceleration_ms2; corrected rows carry
            model = "corrected_moving_load", daf_raw, correction_factor.
        resonance: table of resonance speeds (train, order, speed_kmh, characteristic_length_m).
        cross_check: VBI cross-check table or None (train, order, speed_kmh, daf_corrected,
            daf_vbi, deviation_rate, envelops).
        governing: per train maxima with the governing speed.
        histories: time-history Responses at the governing speed, keyed by a label.
        packs: the rule packs used.
        data_values: every standards value used, with clause, source and confidence.
        settings: corrected-model factors and band with their source, cross-check and solver
            settings (plain dict).
        software: versions of bridgecheck and key dependencies.
        created: ISO timestamp of the run; timings: seconds per stage.
        bounds: with ``[bridge.bounds]``, the
            :class:`~bridgecheck.analysis.bounds.BoundsOutcome` (cases, envelope, the governing
            case of every result); None without bounds. With bounds, ``results`` hold each
            check at its governing case (``governing["case"]`` and the note name it),
            ``governing`` the per-train maxima over every case (with ``daf_case``,
            ``acceleration_case``, …), ``histories`` the governing case's; ``sweeps``,
            ``resonance`` and ``cross_check`` are the nominal bridge's (every case's are in
            ``bounds``).
        irregular: with ``[irregularity]``, the
            :class:`~bridgecheck.analysis.irregular_track.IrregularTrack` (the samples × speeds
            on the bridge and on plain track, with their statistics; the nominal bridge's
            with bounds); None without.
        span_study: on a viaduct of simple spans with a train that has vehicle data, the
            car-body maximum against the number of spans
            (:class:`~bridgecheck.solvers.viaduct.SpanCountStudy`, from
            :func:`bridgecheck.analysis.multispan.span_count_study`); None otherwise.
    """

    project: Any
    results: tuple[CheckResult, ...]
    sweeps: Any
    resonance: Any
    cross_check: Any | None
    governing: Any
    histories: Mapping[str, Any] = field(default_factory=dict)
    packs: tuple[PackInfo, ...] = ()
    data_values: tuple[DataValue, ...] = ()
    settings: Mapping[str, Any] = field(default_factory=dict)
    software: Mapping[str, str] = field(default_factory=dict)
    created: str = ""
    timings: Mapping[str, float] = field(default_factory=dict)
    bounds: Any | None = None
    irregular: Any | None = None
    span_study: Any | None = None

    def summary(self) -> Any:
        """Every result (sub-results indented in ``rule_id``) as a pandas DataFrame."""
        import pandas as pd

        rows = []
        for r, depth in walk_results(self.results):
            rows.append(
                {
                    "rule_id": "  " * depth + r.rule_id,
                    "clause": str(r.clause),
                    "title": r.title,
                    "status": str(r.status),
                    "demand": r.demand,
                    "capacity": r.capacity,
                    "unit": r.unit,
                    "utilisation": r.utilisation,
                    "governing": ", ".join(f"{k}={x}" for k, x in r.governing.items()),
                    "confidence": r.confidence,
                    "unverified": r.unverified,
                    "note": r.note,
                }
            )
        return pd.DataFrame(rows)

    def __repr__(self) -> str:
        counts: dict[str, int] = {}
        for r in self.results:
            counts[str(r.status)] = counts.get(str(r.status), 0) + 1
        parts = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        name = getattr(self.project, "name", "?")
        return f"<CheckReport {name!r}: {str(self.status).upper()} ({parts})>"

    def _repr_html_(self) -> str:
        """Jupyter display: overall status and the table of every check (user text escaped)."""
        import html

        name = html.escape(str(getattr(self.project, "name", "")))
        return (
            f"<p><b>{name}</b>: overall <b>{html.escape(str(self.status).upper())}</b></p>"
            + html_table([r for r, _ in walk_results(self.results)])
        )

    @property
    def status(self) -> Status:
        """Overall: error > fail > warn > pass (n/a ignored)."""
        states = {r.status for r in self.results}
        for s in (Status.ERROR, Status.FAIL, Status.WARN):
            if s in states:
                return s
        return Status.PASS
