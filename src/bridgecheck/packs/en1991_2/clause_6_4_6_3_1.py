"""EN 1991-2 6.4.6.3.1: structural damping (Table 6.6) and the additional damping Δζ (Eq. 6.13)."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import to_unit
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1991-2:6.4.6.3.1",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.3.1", item="Table 6.6, Eq. (6.13)"),
    title="Damping used in the dynamic analysis against the Table 6.6 lower bound (+ Δζ)",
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
    quantity=Q.DAMPING,
)
def damping(ctx: CheckContext, p: Params) -> CheckResult:
    """ζ_used ≤ ζ_Table6.6(L, type) + Δζ(L) — more damping than the code's lower bound is
    unconservative. Table 6.6 (H): a base value per bridge type plus a slope·(break − L) below the
    break span; Eq. (6.13) (M): the additional damping Δζ below its span limit [EN1991-2].
    demand = ζ_used, capacity = ζ_code (fractions). n/a without ``[bridge] type``.

    Several spans: Table 6.6 gives ζ per "span L" and says nothing of continuous decks;
    bridgecheck takes L = the longest span (of a continuous girder or of a viaduct's decks).
    Table 6.6 does not increase with L, so this is its smallest lower bound over the spans (the
    strictest check of the damping used); Eq. (6.13) is taken with the same L.
    """
    if ctx.bridge_type is None:
        return p.na(
            "bridge.type is not given (steel, composite, prestressed_concrete, "
            "reinforced_concrete, filler_beam): Table 6.6 row unknown"
        )
    row = F.TABLE_6_6_ROWS[ctx.bridge_type]
    L = float(max(ctx.bridge.spans))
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
            "damping_length": "span" if ctx.bridge.is_single_span else "longest span",
            "zeta_table_6_6": zeta,
            "delta_zeta_eq_6_13": dz,
        },
    )
    msg = (
        f"ζ used {to_unit(ctx.bridge.damping_ratio, '%'):.3g} %; EN lower bound "
        f"{to_unit(zeta, '%'):.3g} % + Δζ {to_unit(dz, '%'):.3g} % = {to_unit(cap, '%'):.3g} %"
    )
    if not ctx.bridge.is_single_span:
        msg += f" (Table 6.6 with L = the longest span, {L:g} m)"
    if not res.passed:
        msg += " — the analysis uses more damping than EN 1991-2 allows (unconservative)"
    return replace(res, note=msg)
