"""EN 1990 Annex A2, A2.4.4.2.3: vertical deflection of the deck under LM71·Φ."""

from __future__ import annotations

from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import LM71, PHI
from bridgecheck.packs.en1991_2._shared import lm71, phi
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1990-a2:A2.4.4.2.3",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.2.3", "(1)"),
    title="Vertical deflection under classified LM71 with Φ ≤ L/600",
    data=keys("deflection", "span_ratio") + LM71 + PHI,
)
def vertical_deflection(ctx: CheckContext, p: Params) -> CheckResult:
    """δ = Φ·α·δ_LM71 (midspan, exact statics of the beam; LM71 = 4 × 250 kN at 1.6 m + 80 kN/m
    beyond 0.8 m, EN 1991-2 6.3.2) ≤ L/600 (H). demand and capacity in mm.
    """
    L = ctx.bridge.span_m
    phi_val, phi_name = phi(p, F.determinant_length_simple_span(L), ctx.track_maintenance)
    lm = lm71(p, ctx.bridge)
    ratio = p.value("deflection.span_ratio")
    return p.check(
        demand=phi_val * lm["deflection_m"] * 1e3,
        capacity=L / ratio * 1e3,
        unit="mm",
        governing={"train": "LM71", "x_m": L / 2, "first_axle_m": lm["first_axle_m"]},
        inputs={
            phi_name: phi_val,
            "alpha": lm["alpha"],
            "delta_LM71_static_mm": lm["deflection_m"] * 1e3,
            "span_m": L,
        },
        note=f"{phi_name} = {phi_val:.4f}, α = {lm['alpha']:g}; L/{ratio:g} = {L / ratio * 1e3:.2f} mm",
    )
