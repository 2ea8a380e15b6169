"""EN 1990 Annex A2, A2.4.4.2.3: vertical deflection of the deck under LM71·Φ."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.decks import deck_for_checks
from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2.continuous import (
    DETERMINANT_LENGTH_KEYS,
    determinant_length,
    lm71_girder_effects,
)
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import to_unit
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1990-a2:A2.4.4.2.3",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.2.3", "(1)"),
    title="Vertical deflection under classified LM71 with the dynamic factor Φ",
    data=keys("deflection", "span_ratio") + F.LM71_KEYS + F.PHI_KEYS + DETERMINANT_LENGTH_KEYS,
    quantity=Q.DECK_DEFLECTION,
)
def vertical_deflection(ctx: CheckContext, p: Params) -> CheckResult:
    """δ = Φ·α·δ_LM71 (midspan, exact statics of the beam; LM71 of EN 1991-2 6.3.2 [EN1991-2])
    ≤ L/n with n = ``deflection.span_ratio``. demand and capacity in mm.

    Several spans: every span k, δ_k = Φ·α·(max LM71 deflection over its points, LM71 on the
    unfavourable parts of the girder) ≤ L_k/n, Φ from LΦ of Table 6.2 case 5.2; one sub-result
    per span, the headline is the span of the largest utilisation. A viaduct of identical decks
    is checked on one deck.
    """
    bridge = deck_for_checks(ctx.bridge)
    if not bridge.is_single_span:
        return _per_span(ctx, p, bridge)
    L = bridge.span_m
    phi_val, phi_name = F.phi_from(p, F.determinant_length_simple_span(L), ctx.track_maintenance)
    lm = F.lm71_effects_from(p, bridge)
    ratio = p.value("deflection.span_ratio")
    limit_mm = to_unit(L / ratio, "mm")
    return p.check(
        demand=phi_val * to_unit(lm["deflection_m"], "mm"),
        capacity=limit_mm,
        unit="mm",
        governing={"train": "LM71", "x_m": L / 2, "first_axle_m": lm["first_axle_m"]},
        inputs={
            phi_name: phi_val,
            "alpha": lm["alpha"],
            "delta_LM71_static_mm": to_unit(lm["deflection_m"], "mm"),
            "span_m": L,
        },
        note=f"{phi_name} = {phi_val:.4f}, α = {lm['alpha']:g}; L/{ratio:g} = {limit_mm:.2f} mm",
    )


def _per_span(ctx: CheckContext, p: Params, bridge: Bridge) -> CheckResult:
    l_phi, how = determinant_length(p, bridge)
    phi_val, phi_name = F.phi_from(p, l_phi, ctx.track_maintenance)
    lm = lm71_girder_effects(p, bridge)
    ratio = p.value("deflection.span_ratio")
    subs = []
    for k, L in enumerate(bridge.spans):
        limit_mm = to_unit(L / ratio, "mm")
        d_mm = phi_val * to_unit(float(lm.span_deflection_m[k]), "mm")
        subs.append(
            p.check(
                demand=d_mm,
                capacity=limit_mm,
                unit="mm",
                governing={"train": "LM71", "span": k + 1},
                inputs={"span": k + 1, "span_m": L, "delta_LM71_static_mm": d_mm / phi_val},
                note=f"span {k + 1} ({L:g} m): {d_mm:.2f} mm ≤ L/{ratio:g} = {limit_mm:.2f} mm",
            )
        )
    worst = max(subs, key=lambda r: r.utilisation or 0.0)
    return replace(
        worst,
        sub_results=tuple(subs),
        inputs={**dict(worst.inputs), phi_name: phi_val, "alpha": lm.alpha, "L_phi_m": l_phi},
        note=f"governing {worst.note}; {phi_name} = {phi_val:.4f} ({how}), α = {lm.alpha:g}",
    )
