"""EN 1990 Annex A2, A2.4.4.2.3: vertical deflection of the deck under LM71·Φ."""

from __future__ import annotations

from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import to_unit
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1990-a2:A2.4.4.2.3",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.2.3", "(1)"),
    title="Vertical deflection under classified LM71 with the dynamic factor Φ",
    data=keys("deflection", "span_ratio") + F.LM71_KEYS + F.PHI_KEYS,
    quantity=Q.DECK_DEFLECTION,
)
def vertical_deflection(ctx: CheckContext, p: Params) -> CheckResult:
    """δ = Φ·α·δ_LM71 (midspan, exact statics of the beam; LM71 of EN 1991-2 6.3.2 [EN1991-2])
    ≤ L/n with n = ``deflection.span_ratio``. demand and capacity in mm.
    """
    L = ctx.bridge.span_m
    phi_val, phi_name = F.phi_from(p, F.determinant_length_simple_span(L), ctx.track_maintenance)
    lm = F.lm71_effects_from(p, ctx.bridge)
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
