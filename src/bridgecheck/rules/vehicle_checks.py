"""Vehicle checks (car-body acceleration, ride index, ΔP/P) on the irregular-track VBI.

:func:`vehicle_check` is the builder of every vehicle rule. Its demand comes from
``ctx.irregular`` — the statistics over the rail samples of the irregular-track VBI
(``[irregularity]``) — when the check ran on a rough rail:

- per train and speed the rule's **statistic** of the per-passage maxima on the bridge
  (:data:`STATISTICS`, named by the rule pack in ``standards/``: the mean of the maxima, their
  95th percentile or their largest value); the demand is the largest over trains and speeds and
  the result names the statistic, the number of samples, the CoV at the governing speed and the
  same statistic on plain track;
- ``contact_loss=True`` (ΔP/P): a passage whose wheel force reached zero (on the bridge or on
  its approach) FAILs, naming the speeds, the share of samples and whether plain track lost
  contact too, whatever the statistic.

Without a rough rail the smooth-track VBI (``ctx.vbi``) gives a lower bound only: a result
within the limit is **WARN** ("smooth track: lower bound"), never PASS; one over the limit stays
FAIL (the in-service value is larger still). A quantity the smooth VBI does not give (the ride
index) is WARN with no demand.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.errors import StandardDataError
from bridgecheck.rules.checks import SMOOTH_TRACK_NOTE, vbi_maximum_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.results import CheckResult, Status

__all__ = [
    "SMOOTH_WARNING",
    "STATISTICS",
    "graded_vehicle_check",
    "statistic_label",
    "vehicle_check",
]

#: Statistics over the samples a rule pack may name: column of ``ctx.irregular`` → wording.
STATISTICS: dict[str, str] = {
    "mean": "mean of the maxima",
    "p95": "95th percentile of the maxima",
    "max": "largest maximum",
}

#: Start of the note of a smooth-track vehicle check.
SMOOTH_WARNING = "smooth track: lower bound"


def statistic_label(stat: str, n: int) -> str:
    """``"mean of the maxima over 10 samples"`` (one sample: ``"one profile"``)."""
    if n <= 1:
        return "one profile (no statistic)"
    return f"{STATISTICS[stat]} over {n} samples"


def _statistic(p: Params, key: str) -> str:
    stat = str(p.value(key))
    if stat not in STATISTICS:
        raise StandardDataError(
            f"{p.get(key).key} = {stat!r}: the statistic must be one of " + ", ".join(STATISTICS)
        )
    return stat


def _rows(ctx: CheckContext, quantity: str, where: str = "bridge") -> pd.DataFrame | None:
    df = ctx.irregular
    if df is None or len(df) == 0:
        return None
    rows = df[(df["quantity"] == quantity) & (df["where"] == where)]
    return rows if len(rows) else None


def _plain_track(ctx: CheckContext, quantity: str, stat: str, train: str, v: float) -> float:
    rows = _rows(ctx, quantity, "track")
    if rows is None:
        return float("nan")
    sel = rows[(rows["train"] == train) & np.isclose(rows["speed_kmh"], v, rtol=0, atol=1e-6)]
    return float(sel[stat].iloc[0]) if len(sel) else float("nan")


def _lost_speeds(ctx: CheckContext, where: str) -> list[float]:
    rows = _rows(ctx, "contact_loss", where)
    if rows is None:
        return []
    return sorted(float(v) for v in rows[rows["max"] > 0]["speed_kmh"].unique())


def _contact_failure(ctx: CheckContext, p: Params, limit: float, unit: str) -> CheckResult | None:
    """FAIL when a passage lost wheel contact (F ≤ 0 in some sample, approach included): the
    results after it describe a wheel off the rail."""
    rows = _rows(ctx, "contact_loss")
    if rows is None:
        return None
    lost = rows[rows["max"] > 0].sort_values("speed_kmh")
    if not len(lost):
        return None
    first = lost.iloc[0]
    train, v = str(first["train"]), float(first["speed_kmh"])
    speeds = _lost_speeds(ctx, "bridge")
    track = _lost_speeds(ctx, "track")
    unloading = _rows(ctx, "wheel_unloading")
    demand = 1.0
    if unloading is not None:
        at = unloading[
            (unloading["train"] == train) & np.isclose(unloading["speed_kmh"], v, rtol=0, atol=1e-6)
        ]
        demand = max(1.0, float(at["max"].max())) if len(at) else 1.0
    also = (
        f"; on plain track at {', '.join(f'{x:g}' for x in track)} km/h as well (the rail "
        "and the vehicle, not only the bridge)"
        if track
        else "; not on plain track"
    )
    return p.result(
        Status.FAIL,
        demand=demand,
        capacity=limit,
        unit=unit,
        utilisation=demand / limit,
        governing={"train": train, "speed_kmh": v},
        inputs={
            "contact_loss_speeds_kmh": speeds,
            "contact_loss_plain_track_speeds_kmh": track,
            "samples_with_loss_at_first_speed": float(first["mean"]),
            "rail": ctx.irregular_rail,
        },
        note=f"wheel contact lost (force ≤ 0, approach included) at "
        f"{', '.join(f'{x:g}' for x in speeds)} km/h (train {train}; from {v:g} km/h, in "
        f"{100 * float(first['mean']):.0f} % of the samples there; largest ΔP/P {demand:.3g})"
        f"{also}; rail: {ctx.irregular_rail}",
    )


def _irregular(
    ctx: CheckContext,
    p: Params,
    rows: pd.DataFrame,
    *,
    quantity: str,
    limit: float,
    statistic_key: str,
    unit: str,
    what: str,
) -> CheckResult:
    stat = _statistic(p, statistic_key)
    k = int(np.argmax(rows[stat].to_numpy(dtype=float)))
    row = rows.iloc[k]
    train, v, n = str(row["train"]), float(row["speed_kmh"]), int(row["n"])
    track = _plain_track(ctx, quantity, stat, train, v)
    label = statistic_label(stat, n)
    inputs: dict[str, Any] = {
        "statistic": stat,
        "statistic_label": label,
        "n_samples": n,
        "mean": float(row["mean"]),
        "p95": float(row["p95"]),
        "max": float(row["max"]),
        "cov": float(row["cov"]),
        "plain_track": track,
        "irregular_speeds": int(rows["speed_kmh"].nunique()),
        "rail": ctx.irregular_rail,
    }
    cov = "" if n <= 1 else f", CoV {100 * float(row['cov']):.0f} %"
    return p.check(
        demand=float(row[stat]),
        capacity=limit,
        unit=unit,
        governing={"train": train, "speed_kmh": v, "statistic": stat},
        inputs=inputs,
        note=f"limit {limit:.4g} {unit}; {what} on the irregular track, {label}{cov} at "
        f"{v:g} km/h (plain track {track:.4g}); {inputs['irregular_speeds']} speeds; "
        f"rail: {ctx.irregular_rail}",
    )


def _smooth(
    ctx: CheckContext,
    p: Params,
    smooth_column: str | None,
    limit_key: str,
    unit: str,
    what: str,
) -> CheckResult:
    """The smooth-track VBI: a lower bound, WARN unless it already fails."""
    limit = p.value(limit_key)
    hint = "add [irregularity] to run the VBI on a rough rail"
    if smooth_column is None:
        if ctx.vbi is None or len(ctx.vbi) == 0:
            return p.na(f"{what} needs the irregular-track VBI ([irregularity])")
        return p.result(
            Status.WARN,
            capacity=limit,
            unit=unit,
            note=f"{SMOOTH_WARNING}: the smooth-track VBI gives no {what} (limit {limit:.4g} "
            f"{unit}); {hint}",
        )
    res = vbi_maximum_check(ctx, p, smooth_column, limit_key, unit, what)
    if res.status is not Status.PASS:
        return res
    return replace(
        res,
        status=Status.WARN,
        inputs={**dict(res.inputs), "track": "smooth"},
        note=f"{SMOOTH_WARNING} ({hint}); " + res.note.replace(SMOOTH_TRACK_NOTE, "").rstrip("; "),
    )


def vehicle_check(
    ctx: CheckContext,
    p: Params,
    *,
    quantity: str,
    smooth_column: str | None,
    limit_key: str,
    statistic_key: str,
    unit: str,
    what: str,
    contact_loss: bool = False,
) -> CheckResult:
    """A vehicle quantity ≤ the limit ``limit_key`` (module docstring).

    Args:
        quantity: the irregular-track quantity (``ctx.irregular["quantity"]``, e.g.
            ``body_acceleration_m_s2``, ``sperling``, ``wheel_unloading``).
        smooth_column: the smooth-track VBI column (``ctx.vbi``), or None when it has none.
        limit_key, statistic_key: the rule's data keys of the limit and of the statistic.
        unit, what: unit of the demand; the quantity's name in notes.
        contact_loss: FAIL on a loss of wheel contact on the bridge (wheel unloading).
    """
    rows = _rows(ctx, quantity)
    if rows is None:
        return _smooth(ctx, p, smooth_column, limit_key, unit, what)
    limit = p.value(limit_key)
    if contact_loss:
        failed = _contact_failure(ctx, p, limit, unit)
        if failed is not None:
            return failed
    return _irregular(
        ctx,
        p,
        rows,
        quantity=quantity,
        limit=limit,
        statistic_key=statistic_key,
        unit=unit,
        what=what,
    )


def graded_vehicle_check(
    ctx: CheckContext,
    p: Params,
    *,
    grades: tuple[str, ...],
    target: str,
    limit_group: str,
    names: tuple[str, str],
    below: str,
    unit_text: str = "",
    **check: Any,
) -> CheckResult:
    """:func:`vehicle_check` against the limit of the ``target`` grade of a graded scale
    (``grades`` from the best, limits ``<limit_group>.<grade>``), with the grade reached in the
    inputs (``names`` = the target's and the reached grade's input names) and the note; a
    demand above every limit reaches ``below``. ``check``: the other :func:`vehicle_check`
    arguments."""
    res = vehicle_check(ctx, p, limit_key=f"{limit_group}.{target}", **check)
    if res.demand is None:
        return res
    limits = {g: p.value(f"{limit_group}.{g}") for g in grades}
    reached = next((g for g in grades if res.demand <= limits[g] + 1e-12), below)

    def label(g: str) -> str:
        return g.replace("_", " ")

    scale = ", ".join(f"{label(g)} ≤ {limits[g]:.4g}{unit_text}" for g in grades)
    return replace(
        res,
        inputs={**res.inputs, names[0]: target, names[1]: reached},
        note=res.note + f"; target {label(target)}, reached {label(reached)} ({scale})",
    )
