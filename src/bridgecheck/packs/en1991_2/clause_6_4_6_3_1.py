"""EN 1991-2 6.4.6.3.1: structural damping (Table 6.6) and the additional damping Δζ (Eq. 6.13)."""

from __future__ import annotations

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1991-2:6.4.6.3.1",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.3.1", item="Table 6.6, Eq. (6.13)"),
    title="Damping used in the dynamic analysis ≤ Table 6.6 lower bound (+ Δζ for L < 30 m)",
    data=keys(
        "damping",
        "steel_composite_base",
        "steel_composite_slope",
        "prestressed_base",
        "prestressed_slope",
        "reinforced_base",
        "reinforced_slope",
        "break_span",
    )
    + keys("additional_damping", "a1", "a2", "b1", "b2", "b3", "span_limit"),
)
def damping(ctx: CheckContext, p: Params) -> CheckResult:
    """ζ_used ≤ ζ_Table6.6(L, type) + Δζ(L) — more damping than the code's lower bound is
    unconservative. Table 6.6 (H): steel/composite 0.5 % + 0.125·(20 − L), prestressed 1.0 % +
    0.07·(20 − L), reinforced/filler beam 1.5 % + 0.07·(20 − L) for L < 20 m; Eq. (6.13) (M)
    Δζ for L < 30 m. demand = ζ_used, capacity = ζ_code (fractions). n/a without ``[bridge] type``.
    """
    if ctx.bridge_type is None:
        return p.na(
            "bridge.type is not given (steel, composite, prestressed_concrete, "
            "reinforced_concrete, filler_beam): Table 6.6 row unknown"
        )
    row = F.TABLE_6_6_ROWS[ctx.bridge_type]
    L = ctx.bridge.span_m
    zeta = F.damping_lower_bound(
        L,
        p.value(f"damping.{row}_base"),
        p.value(f"damping.{row}_slope"),
        p.value("damping.break_span"),
    )
    dz = F.additional_damping(
        L,
        p.value("additional_damping.a1"),
        p.value("additional_damping.a2"),
        p.value("additional_damping.b1"),
        p.value("additional_damping.b2"),
        p.value("additional_damping.b3"),
        p.value("additional_damping.span_limit"),
    )
    cap = zeta + dz
    res = p.check(
        demand=ctx.bridge.damping_ratio,
        capacity=cap,
        unit="-",
        inputs={
            "bridge_type": ctx.bridge_type,
            "span_m": L,
            "zeta_table_6_6": zeta,
            "delta_zeta_eq_6_13": dz,
        },
    )
    from dataclasses import replace

    msg = (
        f"ζ used {100 * ctx.bridge.damping_ratio:.3g} %; EN lower bound {100 * zeta:.3g} % "
        f"+ Δζ {100 * dz:.3g} % = {100 * cap:.3g} %"
    )
    if not res.passed:
        msg += " — the analysis uses more damping than EN 1991-2 allows (unconservative)"
    return replace(res, note=msg)
