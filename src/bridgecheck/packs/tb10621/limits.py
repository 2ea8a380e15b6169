"""TB 10621-2014 checks [TB10621] (clause numbers not verified; values L unless stated)."""

from __future__ import annotations

import bisect
import math
from dataclasses import replace

from bridgecheck.errors import InputError
from bridgecheck.model.decks import deck_for_checks
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.checks import deck_acceleration_check, frequency_band_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import to_unit
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef
from bridgecheck.rules.vehicle_checks import graded_vehicle_check, vehicle_check
from bridgecheck.units import ms_to_kmh

DOC = "tb10621"


#: Why the span tables of this pack give n/a on a continuous girder or unequal viaduct decks.
_SIMPLE_ONLY = (
    "the recalled TB 10621 tables are for simple spans; a continuous girder (or a viaduct of "
    "unequal decks) is not covered by this pack"
)


def _c(clause: str = "") -> ClauseRef:
    return ClauseRef("TB 10621", "2014", clause, item="clause not verified")


def _k(group: str, *names: str) -> tuple[str, ...]:
    return tuple(f"{DOC}/{group}.{n}" for n in names)


def deflection_ratio(
    design_speed_kmh: float,
    span_m: float,
    speeds_kmh: tuple[float, ...],
    span_breaks_m: tuple[float, ...],
    ratios: tuple[tuple[float, ...], ...],
) -> float | None:
    """n of the L/n deflection limit: row = the smallest tabulated design speed ≥ the line's,
    column by span (L ≤ first break, …, L > last break). None when the speed is outside the
    table."""
    if design_speed_kmh > speeds_kmh[-1] + 1e-9 or design_speed_kmh < speeds_kmh[0] - 1e-9:
        return None
    row = next(i for i, s in enumerate(speeds_kmh) if design_speed_kmh <= s + 1e-9)
    col = bisect.bisect_left(list(span_breaks_m), span_m - 1e-9)
    return float(ratios[row][col])


@rule(
    id="tb10621:deck-acceleration",
    clause=_c(),
    title="Deck vertical acceleration (TB 10621)",
    data=_k("deck_acceleration", "ballasted", "ballastless"),
    confidence="L",
    quantity=Q.DECK_ACCELERATION,
)
def deck_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max |a_deck| ≤ the ballasted or ballastless limit (L)."""
    return deck_acceleration_check(
        ctx, p, "deck_acceleration.ballasted", "deck_acceleration.ballastless"
    )


@rule(
    id="tb10621:car-body-acceleration",
    clause=_c(),
    title="Car-body vertical acceleration (TB 10621, VBI)",
    data=_k("car_body", "vertical_acceleration") + _k("irregular_track", "comfort_statistic"),
    confidence="L",
    quantity=Q.CAR_BODY_ACCELERATION,
)
def car_body_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max vertical car-body acceleration (body centre and above each bogie, unfiltered) from
    the VBI model ≤ the limit (L); on the irregular track the statistic
    ``irregular_track.comfort_statistic`` over the samples, on a smooth track a lower bound
    (WARN)."""
    return vehicle_check(
        ctx,
        p,
        quantity="body_acceleration_m_s2",
        smooth_column="max_body_acceleration_ms2",
        limit_key="car_body.vertical_acceleration",
        statistic_key="irregular_track.comfort_statistic",
        unit="m/s2",
        what="car-body acceleration",
    )


@rule(
    id="tb10621:wheel-unloading",
    clause=_c(),
    title="Wheel-load reduction rate ΔP/P (TB 10621, VBI)",
    data=_k("wheel_unloading", "ratio_limit") + _k("irregular_track", "safety_statistic"),
    confidence="L",
    quantity=Q.WHEEL_UNLOADING,
)
def wheel_unloading(ctx: CheckContext, p: Params) -> CheckResult:
    """max ΔP/P = (P_static − P_min)/P_static over axles, from the VBI contact forces (the
    wheel's inertia on the profile included) ≤ the limit (L); on the irregular track the
    statistic ``irregular_track.safety_statistic`` over the samples, and a loss of contact on
    the bridge FAILs; on a smooth track a lower bound (WARN)."""
    return vehicle_check(
        ctx,
        p,
        quantity="wheel_unloading",
        smooth_column="max_wheel_unloading",
        limit_key="wheel_unloading.ratio_limit",
        statistic_key="irregular_track.safety_statistic",
        unit="-",
        what="wheel unloading ΔP/P",
        contact_loss=True,
    )


SPERLING_GRADES = ("excellent", "good", "acceptable")


@rule(
    id="tb10621:sperling",
    clause=_c(),
    title="Vertical Sperling ride index Wz (TB 10621 / GB 5599 scale, VBI)",
    data=_k("sperling", *SPERLING_GRADES) + _k("irregular_track", "comfort_statistic"),
    confidence="L",
    quantity=Q.RIDE_INDEX,
)
def sperling(ctx: CheckContext, p: Params) -> CheckResult:
    """Wz (continuous B_v weighting, :mod:`bridgecheck.irregularity.comfort`) of every car at
    the body centre and above each bogie ≤ the grade's limit (L; GB 5599 scale: excellent,
    good, acceptable). Target: ``ctx.extra["sperling_grade"]``, default ``acceptable`` (the
    pass mark of the scale); the note states the grade reached. Needs the irregular-track VBI:
    the smooth-track VBI gives no ride index (WARN)."""
    grade = str(ctx.extra.get("sperling_grade", "acceptable"))
    if grade not in SPERLING_GRADES:
        raise InputError("sperling_grade", grade, "one of " + ", ".join(SPERLING_GRADES))
    return graded_vehicle_check(
        ctx,
        p,
        grades=SPERLING_GRADES,
        target=grade,
        limit_group="sperling",
        names=("target_grade", "grade_reached"),
        below="below",
        quantity="sperling",
        smooth_column=None,
        statistic_key="irregular_track.comfort_statistic",
        unit="-",
        what="Sperling ride index Wz",
    )


@rule(
    id="tb10621:deflection",
    clause=_c("7.3"),
    title="Vertical deflection under static ZK load ≤ L/n (TB 10621 table)",
    data=_k("zk_load", "axle_load", "axle_count", "axle_spacing", "distributed_load", "clear_gap")
    + _k("deflection", "design_speeds", "span_breaks", "span_ratios"),
    confidence="L",
    quantity=Q.DECK_DEFLECTION,
)
def vertical_deflection(ctx: CheckContext, p: Params) -> CheckResult:
    """δ_ZK (midspan, static ZK standard live load, M) ≤ L/n with n from the recalled table by
    design speed (= maximum line speed) and span (L). The table is for several simple
    double-track spans; the span-arrangement multipliers are not applied (stated).
    """
    bridge = deck_for_checks(ctx.bridge)
    if not bridge.is_single_span:
        return p.na(_SIMPLE_ONLY)
    speeds = tuple(float(ms_to_kmh(s)) for s in p.value("deflection.design_speeds"))
    n = deflection_ratio(
        ctx.max_line_speed_kmh,
        bridge.span_m,
        speeds,
        p.value("deflection.span_breaks"),
        p.value("deflection.span_ratios"),
    )
    if n is None:
        return p.na(
            f"design speed {ctx.max_line_speed_kmh:g} km/h outside the recalled table "
            f"({speeds[0]:.0f}–{speeds[-1]:.0f} km/h)"
        )
    zk = F.load_model_effects(
        bridge,
        p.value("zk_load.axle_load"),
        int(p.value("zk_load.axle_count")),
        p.value("zk_load.axle_spacing"),
        p.value("zk_load.distributed_load"),
        p.value("zk_load.clear_gap"),
    )
    L = bridge.span_m
    limit_mm = to_unit(L / n, "mm")
    res = p.check(
        demand=to_unit(zk["deflection_m"], "mm"),
        capacity=limit_mm,
        unit="mm",
        governing={"train": "ZK", "x_m": L / 2},
        inputs={"span_ratio_n": n, "design_speed_kmh": ctx.max_line_speed_kmh},
    )
    return replace(
        res,
        note=f"L/{n:g} = {limit_mm:.2f} mm; multipliers for the span "
        "arrangement (single span, continuous) not applied",
    )


@rule(
    id="tb10621:frequency",
    clause=_c(),
    title="First vertical frequency n0 ≥ C/L (TB 10621)",
    data=_k("frequency", "design_speeds", "spans", "coefficients", "span_tolerance"),
    confidence="L",
    quantity=Q.FIRST_FREQUENCY,
)
def first_frequency(ctx: CheckContext, p: Params) -> CheckResult:
    """n0 ≥ C/L for the common spans of the recalled table (L). Below the limit → WARN: a
    train–bridge coupling analysis is needed (bridgecheck runs one).
    """
    if not deck_for_checks(ctx.bridge).is_single_span:
        return p.na(_SIMPLE_ONLY)
    speeds = [float(ms_to_kmh(s)) for s in p.value("frequency.design_speeds")]
    spans = list(p.value("frequency.spans"))
    tol = p.value("frequency.span_tolerance")
    v = ctx.max_line_speed_kmh
    L = ctx.bridge.span_m
    col = next((j for j, s in enumerate(spans) if abs(s - L) <= tol), None)
    row = next((i for i, s in enumerate(speeds) if v <= s + 1e-9), None)
    if col is None or row is None:
        return p.na(
            f"no recalled value for span {L:g} m at {v:g} km/h (only "
            + ", ".join(f"{s:g} m" for s in spans)
            + " up to "
            + ", ".join(f"{s:.0f} km/h" for s in speeds)
            + "); check the printed table"
        )
    c = p.value("frequency.coefficients")[row][col]
    n0_min = c / L
    res = frequency_band_check(
        ctx,
        p,
        n0_min,
        math.inf,
        "a train–bridge coupling analysis is required (bridgecheck performs one)",
    )
    return replace(res, inputs={**res.inputs, "C_m_hz": c}, note=f"C = {c:g} m·Hz; " + res.note)
