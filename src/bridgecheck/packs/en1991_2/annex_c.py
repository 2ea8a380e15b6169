"""EN 1991-2 Annex C: dynamic increment 1 + φ′ + φ″ of real trains against Φ·LM71."""

from __future__ import annotations

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import ANNEX_C, DOCUMENT, EDITION, LM71, PHI, keys
from bridgecheck.packs.en1991_2._shared import annex_c, lm71, phi
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1991-2:annexC",
    clause=ClauseRef(DOCUMENT, EDITION, "Annex C", item="Eqs. (C.1)–(C.3)"),
    title="Real trains with Annex C dynamic increment enveloped by Φ·LM71 (midspan moment)",
    data=ANNEX_C + LM71 + PHI + keys("annex_c", "careful_phi2_share", "standard_phi2_share"),
)
def real_train_increment(ctx: CheckContext, p: Params) -> CheckResult:
    """(1 + φ′ + s·φ″)·M_RT ≤ Φ·α·M_LM71 at midspan, with K = v/(2·LΦ·n0), φ′ = K/(1 − K + K⁴)
    (K < 0.76, else 1.325), φ″ from Eq. (C.3), s = 0.5 (careful) or 1 (standard maintenance);
    v = maximum line speed, n0 = the bridge's first frequency. HSLM trains are not real trains
    (n/a). design-codes.md §2.4 (H). Governing = the real train with the largest ratio.
    """
    real = [t for t in ctx.trains if not t.kind.startswith("hslm")]
    if not real:
        return p.na("no real train (HSLM is used in dynamic analysis only)")
    L = F.determinant_length_simple_span(ctx.bridge.span_m)
    n0 = ctx.bridge.first_frequency_hz
    v = ctx.max_line_speed_kmh / 3.6
    c = annex_c(p, v, L, n0)
    share = p.value(
        "annex_c.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "annex_c.standard_phi2_share"
    )
    one_plus = 1.0 + c["phi1"] + share * c["phi2"]
    phi_val, phi_name = phi(p, L, ctx.track_maintenance)
    lm = lm71(p, ctx.bridge)
    cap = phi_val * lm["moment_nm"] / 1e3
    best = None
    for t in real:
        m_rt, _ = ctx.bridge.max_static_moment(t)
        d = one_plus * m_rt / 1e3
        if best is None or d > best[0]:
            best = (d, t.name, m_rt)
    assert best is not None
    return p.check(
        demand=best[0],
        capacity=cap,
        unit="kN·m",
        governing={"train": best[1], "speed_kmh": ctx.max_line_speed_kmh},
        inputs={
            "K": c["K"],
            "phi_prime": c["phi1"],
            "phi_double_prime": c["phi2"],
            "one_plus_phi": one_plus,
            "phi2_share": share,
            phi_name: phi_val,
            "M_RT_static_kNm": best[2] / 1e3,
            "M_LM71_kNm": lm["moment_nm"] / 1e3,
            "alpha": lm["alpha"],
        },
        note=f"1 + φ = {one_plus:.4f} (K = {c['K']:.4f}); {phi_name} = {phi_val:.4f}",
    )
