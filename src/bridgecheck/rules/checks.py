"""Generic check builders for rule packs: limit checks on the sweep envelopes and on n0.

Each builder is called inside a rule, with the rule's ``ctx`` and ``p``, and returns the rule's
:class:`~bridgecheck.rules.results.CheckResult` (id, clause and title of the rule; the engine adds
the quantity, pack and confidence). Limits are read through ``p`` from the data keys the rule
declared, so the value used — and any National Annex overlay — shows in the result::

    from bridgecheck.rules import ClauseRef, quantities, rule
    from bridgecheck.rules.checks import deck_acceleration_check

    @rule(
        id="mycode:deck",
        clause=ClauseRef("My Code", "2024", "5.1"),
        title="Peak vertical deck acceleration",
        data=("mycode/deck.ballasted", "mycode/deck.ballastless"),
        quantity=quantities.DECK_ACCELERATION,
    )
    def deck(ctx, p):
        return deck_acceleration_check(ctx, p, "deck.ballasted", "deck.ballastless")

Every builder returns ``Status.NOT_APPLICABLE`` (with the reason) when the results it needs are
missing, and passes a demand exactly at the limit.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Literal

from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.results import CheckResult, Status

__all__ = [
    "ACCELERATION_NOTE",
    "SMOOTH_TRACK_NOTE",
    "deck_acceleration_check",
    "envelope_limit_check",
    "frequency_band_check",
    "vbi_maximum_check",
]

#: What every deck-acceleration result says about its demand.
ACCELERATION_NOTE = (
    "deck acceleration from the analysis model, not corrected; the seed paper [SeedPaper] "
    "(Conclusions (1)) finds simplified models reproduce it poorly — see the VBI cross-check"
)

#: The VBI model runs on a perfectly smooth track (no rail irregularity): in service the
#: irregularities dominate car-body acceleration and wheel unloading, so these are lower bounds.
SMOOTH_TRACK_NOTE = (
    "smooth track (no rail irregularity in the VBI model), so this is a lower "
    "bound of the in-service value"
)


def envelope_limit_check(
    ctx: CheckContext,
    p: Params,
    *,
    column: str,
    limit_key: str,
    unit: str,
    frame: Literal["design", "vbi", "sweeps"] = "design",
    note: str = "",
) -> CheckResult:
    """The maximum of ``column`` in the context table ``frame`` (over every train and speed) ≤ the
    limit ``limit_key`` (SI). ``governing`` = the train and speed of the maximum; n/a when the
    table or the column is missing."""
    env = ctx.envelope(column, frame=frame)
    if env is None:
        return p.na(f"no {column} in the {frame} results")
    value, gov = env
    return p.check(demand=value, capacity=p.value(limit_key), unit=unit, governing=gov, note=note)


def deck_acceleration_check(
    ctx: CheckContext,
    p: Params,
    ballasted_key: str,
    ballastless_key: str,
    required_cutoff_hz: float | None = None,
) -> CheckResult:
    """Peak deck acceleration over every train and speed ≤ the limit of the bridge's track type
    (``ballasted_key`` for ballasted track, ``ballastless_key`` otherwise).

    With ``required_cutoff_hz`` (the frequency up to which the code wants the modes, e.g. EN 1990
    A2.4.4.2.1(4)P), a PASS becomes WARN when the modes kept or the solver's acceleration
    cut-off stop below it. The note states the limit used.
    """
    env = ctx.envelope("max_acceleration_ms2")
    if env is None:
        return p.na("no deck acceleration in the sweep results")
    value, gov = env
    track = ctx.bridge.track
    limit = p.value(ballasted_key if track == "ballasted" else ballastless_key)
    inputs: dict[str, object] = {
        "track": track,
        "acceleration_cutoff_hz": ctx.acceleration_cutoff_hz,
    }
    note = f"limit {limit:.4g} m/s² for {track} track; " + ACCELERATION_NOTE
    if required_cutoff_hz is not None:
        inputs["required_cutoff_hz"] = required_cutoff_hz
    res = p.check(
        demand=value, capacity=limit, unit="m/s2", governing=gov, inputs=inputs, note=note
    )
    if required_cutoff_hz is None or res.status is not Status.PASS:
        return res
    return _cutoff_warning(ctx, res, required_cutoff_hz, note)


def _cutoff_warning(
    ctx: CheckContext, res: CheckResult, required_hz: float, note: str
) -> CheckResult:
    """WARN when the modes kept (``n_modes``; f_n = n²·f1) or the acceleration cut-off of the
    run stop below ``required_hz``. On several spans ``n_modes`` is per span: the girder keeps
    ``n_modes × spans`` modes, counted against the modes of the whole structure below
    ``required_hz``."""
    per = ctx.solver.n_modes if ctx.solver.n_modes is not None else ctx.bridge.n_modes
    n_used = per * ctx.bridge.n_spans
    n_need = ctx.bridge.modes_below(required_hz)
    if n_used < n_need:
        return replace(
            res,
            status=Status.WARN,
            inputs={**dict(res.inputs), "n_modes": per, "n_modes_required": n_need},
            note=f"only n_modes = {per} mode(s) kept (up to "
            f"{float(ctx.bridge.frequency_hz(n_used)):.4g} Hz), but the "
            f"{n_need} modes up to the required {required_hz:.4g} Hz "
            "are needed for deck acceleration: raise solver.n_modes; " + note,
        )
    cutoff = ctx.acceleration_cutoff_hz
    if cutoff is not None and cutoff < required_hz - 1e-9:
        return replace(
            res,
            status=Status.WARN,
            note=f"accelerations were computed with modes up to {cutoff:.4g} Hz, below the "
            f"required {required_hz:.4g} Hz; " + note,
        )
    return res


def vbi_maximum_check(
    ctx: CheckContext, p: Params, column: str, limit_key: str, unit: str, what: str
) -> CheckResult:
    """A VBI vehicle response (``column`` of ``ctx.vbi``: car-body acceleration, wheel
    unloading, …) ≤ the limit ``limit_key``. ``what`` names the response in notes. n/a without
    VBI results; the note says which speeds VBI covered and that the track is smooth."""
    if ctx.vbi is None or len(ctx.vbi) == 0:
        return p.na(
            f'{what} needs the VBI model (set analysis.cross_check = "vbi" or '
            'analysis.model = "vbi" with a train that has vehicle data)'
        )
    env = ctx.envelope(column, frame="vbi")
    if env is None:
        return p.na(f"the VBI results hold no {what} ({column})")
    value, gov = env
    n = len(ctx.vbi)
    coverage = (
        "every checked speed"
        if ctx.model == "vbi"
        else f"{n} speeds in the cross-check bands around resonance only"
    )
    limit = p.value(limit_key)
    return p.check(
        demand=value,
        capacity=limit,
        unit=unit,
        governing=gov,
        inputs={"vbi_speeds": n},
        note=f"limit {limit:.4g} {unit}; from the VBI model at {coverage}; " + SMOOTH_TRACK_NOTE,
    )


def frequency_band_check(
    ctx: CheckContext, p: Params, lower: float, upper: float, outside_note: str
) -> CheckResult:
    """lower ≤ n0 ≤ upper (``upper = math.inf`` for a minimum only). demand = n0, capacity = the
    nearer limit (in ratio). Outside the band → WARN with ``outside_note``: for the codes'
    frequency limits, outside means "a dynamic analysis is required", not "unsafe"."""
    n0 = ctx.bridge.first_frequency_hz
    inputs = {"n0_hz": n0, "lower_hz": lower, "span_m": ctx.bridge.span_m}
    if math.isfinite(upper):
        inputs["upper_hz"] = upper
    if lower / n0 >= n0 / upper:
        res = p.check(demand=n0, capacity=lower, unit="Hz", operator=">=", inputs=inputs)
    else:
        res = p.check(demand=n0, capacity=upper, unit="Hz", operator="<=", inputs=inputs)
    if res.status is Status.FAIL:
        side = "below the lower" if n0 < lower else "above the upper"
        return replace(
            res,
            status=Status.WARN,
            note=f"n0 = {n0:.4g} Hz is {side} limit ({lower:.4g}"
            + (f"–{upper:.4g}" if math.isfinite(upper) else "")
            + f" Hz): {outside_note}",
        )
    upper_txt = f" ≤ {upper:.4g} Hz" if math.isfinite(upper) else ""
    return replace(res, note=f"{lower:.4g} Hz ≤ n0 = {n0:.4g} Hz{upper_txt}")
