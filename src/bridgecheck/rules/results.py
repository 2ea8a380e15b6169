"""Frozen results of design checks: what every rule returns and what reports render.

A :class:`CheckResult` is the outcome of one rule (statuses: pass / fail / warn / n/a / error);
:class:`DataValue` is one standards number with its provenance and :class:`PackInfo` a rule pack
that took part. The run as a whole is :class:`bridgecheck.analysis.report.CheckReport`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Literal

from bridgecheck.errors import InputError


class Status(StrEnum):
    """Outcome of a rule: ``pass`` (demand within the limit, exactly at the limit included),
    ``fail``, ``warn`` (a criterion whose breach means "analyse further", or a pass with a caveat),
    ``n/a`` (the check does not apply or its inputs are missing; the note says why) and ``error``
    (the rule raised; the note names the pack and the line)."""

    PASS = "pass"
    FAIL = "fail"
    WARN = "warn"
    NOT_APPLICABLE = "n/a"
    ERROR = "error"


@dataclass(frozen=True)
class ClauseRef:
    """Where a rule comes from: document, edition, clause, paragraph, equation/table/figure."""

    document: str
    edition: str = ""
    clause: str = ""
    paragraph: str = ""
    item: str = ""  # e.g. "Eq. (6.13)", "Table 6.6", "Figure 6.10"

    def __str__(self) -> str:
        doc = f"{self.document}:{self.edition}" if self.edition else self.document
        s = f"{doc} {self.clause}{self.paragraph}".strip()
        return f"{s}, {self.item}" if self.item else s


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one rule.

    Attributes:
        rule_id: stable id ``<pack>:<clause>[-<paragraph>]``.
        clause: the clause reference.
        title: short paraphrase of what is checked (never copied code text).
        status: pass / fail / warn / n/a / error.
        demand, capacity, unit: the compared quantities (None when not applicable).
        utilisation: demand/capacity for "<=" checks, capacity/demand for ">=" checks.
        governing: the governing case (train, speed_kmh, x_m, model, ...).
        inputs: every parameter used, for traceability.
        note: one-line explanation (reason for n/a, error text, ...).
        pack: rule pack name; confidence: weakest H/M/L tag of the data used; unverified: True when
            any value used is tagged L (shown as unverified in reports).
        sub_results: results of a composite check (e.g. the EN 1991-2 Figure 6.9 flow chart).
        quantity: what was checked (:mod:`bridgecheck.rules.quantities`), copied from the rule by
            the engine; the report finds limits by it.
    """

    rule_id: str
    clause: ClauseRef
    title: str
    status: Status
    demand: float | None = None
    capacity: float | None = None
    unit: str = ""
    utilisation: float | None = None
    governing: Mapping[str, Any] = field(default_factory=dict)
    inputs: Mapping[str, Any] = field(default_factory=dict)
    note: str = ""
    pack: str = ""
    confidence: str = "H"
    unverified: bool = False
    sub_results: tuple[CheckResult, ...] = ()
    quantity: str = ""

    def __post_init__(self) -> None:
        for name in ("demand", "capacity", "utilisation"):
            val = getattr(self, name)
            if val is not None and not math.isfinite(val):
                raise InputError(f"{self.rule_id}.{name}", val, "a finite number or None")
        if self.status in (Status.PASS, Status.FAIL) and self.utilisation is not None:
            ok = self.utilisation <= 1.0 + 1e-12
            if ok != (self.status is Status.PASS):
                raise InputError(
                    f"{self.rule_id}.status",
                    str(self.status),
                    f"consistent with utilisation {self.utilisation:.4g}",
                )

    @classmethod
    def from_demand_capacity(
        cls,
        *,
        rule_id: str,
        clause: ClauseRef,
        title: str,
        demand: float,
        capacity: float,
        unit: str,
        operator: Literal["<=", ">="] = "<=",
        **kw: Any,
    ) -> CheckResult:
        """PASS when demand ≤ capacity (or ≥ for ``operator=">="``); exactly at the limit passes."""
        if capacity <= 0 or not math.isfinite(capacity):
            raise InputError(f"{rule_id}.capacity", capacity, "a finite number > 0")
        if operator == "<=":
            util = demand / capacity
        else:
            util = capacity / demand if demand > 0 else math.inf
        if not math.isfinite(util):
            return cls(
                rule_id=rule_id,
                clause=clause,
                title=title,
                status=Status.FAIL,
                demand=demand,
                capacity=capacity,
                unit=unit,
                utilisation=None,
                note="demand is zero for a '>=' check",
                **kw,
            )
        status = Status.PASS if util <= 1.0 + 1e-12 else Status.FAIL
        return cls(
            rule_id=rule_id,
            clause=clause,
            title=title,
            status=status,
            demand=demand,
            capacity=capacity,
            unit=unit,
            utilisation=util,
            **kw,
        )

    @classmethod
    def not_applicable(
        cls, *, rule_id: str, clause: ClauseRef, title: str, reason: str, **kw: Any
    ) -> CheckResult:
        return cls(
            rule_id=rule_id,
            clause=clause,
            title=title,
            status=Status.NOT_APPLICABLE,
            note=reason,
            **kw,
        )

    @property
    def passed(self) -> bool:
        return self.status is Status.PASS

    def _repr_html_(self) -> str:
        """Jupyter display: one row, user text escaped."""
        return html_table([self])

    def as_dict(self) -> dict[str, Any]:
        """Plain, JSON-serialisable view."""
        return {
            "rule_id": self.rule_id,
            "clause": str(self.clause),
            "title": self.title,
            "status": str(self.status),
            "demand": self.demand,
            "capacity": self.capacity,
            "unit": self.unit,
            "utilisation": self.utilisation,
            "governing": dict(self.governing),
            "inputs": {k: _plain(x) for k, x in self.inputs.items()},
            "note": self.note,
            "pack": self.pack,
            "confidence": self.confidence,
            "unverified": self.unverified,
            "sub_results": [s.as_dict() for s in self.sub_results],
            "quantity": self.quantity,
        }


def _plain(x: Any) -> Any:
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)


@dataclass(frozen=True)
class PackInfo:
    """A rule pack that took part in a run (for the report's software appendix)."""

    name: str
    title: str
    distribution: str
    version: str
    api_version: int = 1
    rules: int = 0


@dataclass(frozen=True)
class DataValue:
    """One number taken from ``standards/`` (or a project override), with its provenance."""

    key: str
    value: Any
    unit: str
    clause: str
    source: str
    confidence: str  # H / M / L; L is shown as unverified
    overridden_by: str = ""

    @property
    def unverified(self) -> bool:
        return self.confidence == "L"


def walk_results(
    results: tuple[CheckResult, ...] | list[CheckResult], depth: int = 0
) -> list[tuple[CheckResult, int]]:
    """Every result with its depth, sub-results after their parent (depth-first)."""
    out: list[tuple[CheckResult, int]] = []
    for r in results:
        out.append((r, depth))
        out.extend(walk_results(r.sub_results, depth + 1))
    return out


_STATUS_COLOUR = {
    "pass": "#2e7d32",
    "fail": "#c62828",
    "warn": "#e69500",
    "n/a": "#9e9e9e",
    "error": "#6a1b9a",
}


def html_table(results: list[CheckResult]) -> str:
    """The results as an HTML table (every cell escaped), for Jupyter displays."""
    import html

    def num(x: float | None) -> str:
        return "–" if x is None else f"{x:.4g}"

    rows = []
    for r in results:
        st = str(r.status)
        util = "–" if r.utilisation is None else f"{100 * r.utilisation:.0f} %"
        flag = " (unverified)" if r.unverified else ""
        rows.append(
            "<tr>"
            + "".join(f"<td>{html.escape(c)}</td>" for c in (r.rule_id, str(r.clause), r.title))
            + f"<td style='text-align:right'>{num(r.demand)}</td>"
            f"<td style='text-align:right'>{num(r.capacity)}</td><td>{html.escape(r.unit)}</td>"
            f"<td style='text-align:right'>{util}</td>"
            f"<td style='color:{_STATUS_COLOUR.get(st, '#000')};font-weight:bold'>{html.escape(st)}"
            f"{html.escape(flag)}</td></tr>"
        )
    head = "".join(
        f"<th>{h}</th>"
        for h in ("rule", "clause", "check", "demand", "capacity", "unit", "utilisation", "status")
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
