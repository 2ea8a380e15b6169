"""What a rule receives: the frozen :class:`CheckContext` and its :class:`Params` (data access).

A rule is ``f(ctx, p) -> CheckResult``:

- ``ctx`` holds the bridge, the trains, the analysis settings and the sweep tables (DataFrames
  that rules must treat as read-only);
- ``p`` gives the standards values the rule declared (``p.value("deck_acceleration.ballasted")``
  → SI float), records which ones were read (the engine turns their weakest confidence tag into
  the result's ``confidence`` / ``unverified``) and builds results carrying the rule's id,
  clause and title (``p.check(...)``, ``p.na(reason)``, ``p.info(...)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import pandas as pd

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.rules.data import StandardsData, StandardValue
from bridgecheck.rules.registry import Rule
from bridgecheck.rules.results import CheckResult, Status
from bridgecheck.solvers.base import SolverSettings

#: Columns of :attr:`CheckContext.design` (one row per train and speed).
DESIGN_COLUMNS = (
    "train",
    "speed_kmh",
    "daf",
    "daf_source",
    "max_displacement_mm",
    "static_displacement_mm",
    "max_acceleration_ms2",
    "acceleration_source",
)


@dataclass(frozen=True)
class CheckContext:
    """Frozen inputs of every rule.

    Attributes:
        bridge, trains: the structure and the trains checked.
        bridge_type: ``[bridge] type`` (EN 1991-2 Table 6.6 material), or None.
        speeds_kmh: the checked speed grid [km/h].
        max_line_speed_kmh: maximum line speed at the site [km/h].
        track_maintenance: ``"careful"`` or ``"standard"``.
        model: the analysis model (``corrected_moving_load`` by default).
        design: per train and speed, the design values: ``daf`` (the corrected moving-load DAF,
            or the VBI DAF where the cross-check found VBI larger; ``daf_source`` says which),
            ``max_displacement_mm``, ``static_displacement_mm``, ``max_acceleration_ms2`` (deck,
            the larger of the analysis model and VBI where VBI was run; ``acceleration_source``).
        vbi: VBI rows (train, speed_kmh, daf, max_acceleration_ms2, max_body_acceleration_ms2,
            max_wheel_unloading) or None when VBI was not run.
        sweeps: every sweep row (raw, corrected, VBI).
        cross_check: the cross-check table or None.
        resonance: resonance speeds per train.
        solver: solver settings used (acceleration cut-off in particular).
        acceleration_cutoff_hz: the cut-off frequency the deck accelerations were computed with.
        irregular: the irregular-track VBI statistics, one row per train, speed, quantity
            and place (columns of :data:`bridgecheck.analysis.irregular_track.TABLE_COLUMNS`:
            train, speed_kmh, quantity, where = bridge/track/ratio, n, mean, std, cov,
            std_error, p95, min, max over the rail samples), or None without
            ``[irregularity]`` (the vehicle checks then see the smooth-track VBI only).
        irregular_rail: what rail ``irregular`` was run on (spectrum, band, samples, seeds).
        extra: anything else a third-party pack may need (plain values).
    """

    bridge: Bridge
    trains: tuple[Train, ...]
    max_line_speed_kmh: float
    speeds_kmh: tuple[float, ...] = ()
    bridge_type: str | None = None
    track_maintenance: str = "standard"
    model: str = "corrected_moving_load"
    design: pd.DataFrame | None = None
    vbi: pd.DataFrame | None = None
    sweeps: pd.DataFrame | None = None
    cross_check: pd.DataFrame | None = None
    resonance: pd.DataFrame | None = None
    solver: SolverSettings = field(default_factory=SolverSettings)
    acceleration_cutoff_hz: float | None = None
    project: Any = None
    irregular: pd.DataFrame | None = None
    irregular_rail: str = ""
    extra: Mapping[str, Any] = field(default_factory=dict)

    # -------------------------------------------------------------------------------- helpers
    def train(self, name: str) -> Train:
        for t in self.trains:
            if t.name == name:
                return t
        raise InputError("train", name, "one of " + ", ".join(t.name for t in self.trains))

    def envelope(self, column: str, frame: str = "design") -> tuple[float, dict[str, Any]] | None:
        """Maximum of ``column`` in ``design``/``vbi``/``sweeps`` with its governing row, or None
        when the table or the column is missing or holds no finite value."""
        df = getattr(self, frame)
        if df is None or column not in df.columns or len(df) == 0:
            return None
        vals = pd.to_numeric(df[column], errors="coerce").to_numpy(dtype=float)
        if not np.isfinite(vals).any():
            return None
        k = int(np.nanargmax(np.where(np.isfinite(vals), vals, -np.inf)))
        row = df.iloc[k]
        gov: dict[str, Any] = {
            "train": str(row.get("train", "")),
            "speed_kmh": float(row.get("speed_kmh", math.nan)),
        }
        for extra in ("daf_source", "acceleration_source", "model"):
            if extra in df.columns:
                gov[extra] = str(row[extra])
        return float(vals[k]), gov


class Params:
    """Data access of one rule run (records what was read) and result builders."""

    def __init__(self, spec: Rule, data: StandardsData, pack: str = "") -> None:
        self.spec = spec
        self._data = data
        self.pack = pack
        self.used: dict[str, StandardValue] = {}

    # ---------------------------------------------------------------------------------- data
    def _full_key(self, key: str) -> str:
        if "/" in key:
            if key not in self.spec.data:
                raise StandardDataError(
                    f"rule {self.spec.id} reads {key!r}, which it did not "
                    "declare in @rule(data=...)"
                )
            return key
        matches = [k for k in self.spec.data if k.split("/", 1)[1] == key]
        if len(matches) != 1:
            raise StandardDataError(
                f"rule {self.spec.id}: data key {key!r} "
                + (
                    "is not declared in @rule(data=...)"
                    if not matches
                    else f"is ambiguous ({', '.join(matches)}); use the full key"
                )
            )
        return matches[0]

    def get(self, key: str) -> StandardValue:
        """The standards value (declared key, full ``doc/group.name`` or unique ``group.name``)."""
        full = self._full_key(key)
        val = self._data.get(full)
        self.used[full] = val
        return val

    def value(self, key: str) -> Any:
        """The SI value (float, tuple, or str)."""
        return self.get(key).si

    # ------------------------------------------------------------------------------ results
    def _kw(self, kw: dict[str, Any]) -> dict[str, Any]:
        return {"rule_id": self.spec.id, "clause": self.spec.clause, "title": self.spec.title, **kw}

    def check(
        self,
        *,
        demand: float,
        capacity: float,
        unit: str,
        operator: Literal["<=", ">="] = "<=",
        **kw: Any,
    ) -> CheckResult:
        """PASS when demand ≤ capacity (≥ for ``operator=">="``); exactly at the limit passes."""
        return CheckResult.from_demand_capacity(
            demand=float(demand),
            capacity=float(capacity),
            unit=unit,
            operator=operator,
            **self._kw(kw),
        )

    def na(self, reason: str, **kw: Any) -> CheckResult:
        """Not applicable, with the reason."""
        return CheckResult.not_applicable(reason=reason, **self._kw(kw))

    def info(
        self, *, value: float, unit: str, note: str, status: Status = Status.PASS, **kw: Any
    ) -> CheckResult:
        """A computed quantity (no limit compared): ``demand`` = value, no capacity."""
        return CheckResult(status=status, demand=float(value), unit=unit, note=note, **self._kw(kw))

    def result(self, status: Status, **kw: Any) -> CheckResult:
        return CheckResult(status=status, **self._kw(kw))

    def warn_if_over(self, res: CheckResult, note: str) -> CheckResult:
        """Turn a FAIL of ``res`` into WARN (criteria whose violation means 'more analysis needed',
        not 'unsafe'), with ``note``."""
        if res.status is Status.FAIL:
            from dataclasses import replace

            return replace(res, status=Status.WARN, note=note)
        return res
