"""Building blocks shared by the built-in packs (limit checks on sweep envelopes)."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.results import CheckResult, Status

ACCELERATION_NOTE = (
    "deck acceleration from the analysis model, not corrected; the paper "
    "(Conclusions (1)) finds simplified models reproduce it poorly — see the VBI "
    "cross-check"
)


def deck_acceleration_check(
    ctx: CheckContext,
    p: Params,
    ballasted_key: str,
    ballastless_key: str,
    required_cutoff_hz: float | None = None,
) -> CheckResult:
    """Peak deck acceleration over every train and speed ≤ the limit of the track type."""
    env = ctx.envelope("max_acceleration_ms2")
    if env is None:
        return p.na("no deck acceleration in the sweep results")
    value, gov = env
    limit = p.value(ballasted_key if ctx.bridge.track == "ballasted" else ballastless_key)
    inputs = {"track": ctx.bridge.track, "acceleration_cutoff_hz": ctx.acceleration_cutoff_hz}
    note = ACCELERATION_NOTE
    if required_cutoff_hz is not None:
        inputs["required_cutoff_hz"] = required_cutoff_hz
    res = p.check(
        demand=value, capacity=limit, unit="m/s2", governing=gov, inputs=inputs, note=note
    )
    if required_cutoff_hz is not None and res.status is Status.PASS:
        # the modes actually kept: n_modes may stop below the cut-off (f_n = n²·f1)
        n_used = ctx.solver.n_modes if ctx.solver.n_modes is not None else ctx.bridge.n_modes
        n_need = ctx.bridge.modes_below(required_cutoff_hz)
        if n_used < n_need:
            inputs["n_modes"] = n_used
            inputs["n_modes_required"] = n_need
            return replace(
                res,
                status=Status.WARN,
                inputs={**dict(res.inputs), **inputs},
                note=f"only n_modes = {n_used} mode(s) kept (up to "
                f"{float(ctx.bridge.frequency_hz(n_used)):.4g} Hz), but the "
                f"{n_need} modes up to the required {required_cutoff_hz:.4g} Hz "
                "are needed for deck acceleration: raise solver.n_modes; " + note,
            )
    if (
        required_cutoff_hz is not None
        and ctx.acceleration_cutoff_hz is not None
        and ctx.acceleration_cutoff_hz < required_cutoff_hz - 1e-9
        and res.status is Status.PASS
    ):
        res = replace(
            res,
            status=Status.WARN,
            note=f"accelerations were computed with modes up to "
            f"{ctx.acceleration_cutoff_hz:.4g} Hz, below the required "
            f"{required_cutoff_hz:.4g} Hz; " + note,
        )
    return res


#: The VBI model runs on a perfectly smooth track (no rail irregularity): in service the
#: irregularities dominate car-body acceleration and wheel unloading, so these are lower bounds.
SMOOTH_TRACK_NOTE = (
    "smooth track (no rail irregularity in the VBI model), so this is a lower "
    "bound of the in-service value"
)


def vbi_maximum_check(
    ctx: CheckContext, p: Params, column: str, limit_key: str, unit: str, what: str
) -> CheckResult:
    """A VBI vehicle response (car-body acceleration, wheel unloading) ≤ a limit."""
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
    return p.check(
        demand=value,
        capacity=p.value(limit_key),
        unit=unit,
        governing=gov,
        inputs={"vbi_speeds": n},
        note=f"from the VBI model at {coverage}; " + SMOOTH_TRACK_NOTE,
    )


def frequency_band_check(
    ctx: CheckContext, p: Params, lower: float, upper: float, outside_note: str
) -> CheckResult:
    """n0 within [lower, upper]; outside → WARN (means 'dynamic analysis required')."""
    n0 = ctx.bridge.first_frequency_hz
    inputs = {"n0_hz": n0, "lower_hz": lower, "span_m": ctx.bridge.span_m}
    if upper != float("inf"):
        inputs["upper_hz"] = upper
    if lower / n0 >= n0 / upper:
        res = p.check(demand=n0, capacity=lower, unit="Hz", operator=">=", inputs=inputs)
    else:
        res = p.check(demand=n0, capacity=upper, unit="Hz", operator="<=", inputs=inputs)
    if res.status is Status.FAIL:
        side = "below the lower" if n0 < lower else "above the upper"
        return replace(
            res, status=Status.WARN, note=f"n0 = {n0:.4g} Hz is {side} limit: {outside_note}"
        )
    upper_txt = f" ≤ {upper:.4g} Hz" if upper != float("inf") else ""
    return replace(res, note=f"{lower:.4g} Hz ≤ n0 = {n0:.4g} Hz{upper_txt}")
