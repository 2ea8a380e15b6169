"""EN 1991-2 Annex C: dynamic increment 1 + φ′ + φ″ of real trains against Φ·LM71."""

from __future__ import annotations

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef
from bridgecheck.units import kmh_to_ms, n_to_kn


@rule(
    id="en1991-2:annexC",
    clause=ClauseRef(DOCUMENT, EDITION, "Annex C", item="Eqs. (C.1)–(C.3)"),
    title="Real trains with Annex C dynamic increment enveloped by Φ·LM71 (midspan moment)",
    data=F.ANNEX_C_KEYS
    + F.LM71_KEYS
    + F.PHI_KEYS
    + keys("annex_c", "careful_phi2_share", "standard_phi2_share"),
    quantity=Q.DYNAMIC_LOAD_EFFECT,
)
def real_train_increment(ctx: CheckContext, p: Params) -> CheckResult:
    """(1 + φ′ + s·φ″)·M_RT ≤ Φ·α·M_LM71 at midspan, with K = v/(2·LΦ·n0), φ′ from Eq. (C.2),
    φ″ from Eq. (C.3) and the share s of φ″ for careful or standard track maintenance; v = maximum
    line speed, n0 = the bridge's first frequency [EN1991-2]. HSLM trains are not real trains
    (n/a). Governing = the real train with the largest ratio.
    """
    real = [t for t in ctx.trains if not t.kind.startswith("hslm")]
    if not real:
        return p.na("no real train (HSLM is used in dynamic analysis only)")
    L = F.determinant_length_simple_span(ctx.bridge.span_m)
    n0 = ctx.bridge.first_frequency_hz
    c = F.annex_c_from(p, float(kmh_to_ms(ctx.max_line_speed_kmh)), L, n0)
    share = p.value(
        "annex_c.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "annex_c.standard_phi2_share"
    )
    one_plus = 1.0 + c["phi1"] + share * c["phi2"]
    phi_val, phi_name = F.phi_from(p, L, ctx.track_maintenance)
    lm = F.lm71_effects_from(p, ctx.bridge)
    cap = phi_val * n_to_kn(lm["moment_nm"])
    best: tuple[float, str, float] | None = None
    for t in real:
        m_rt, _ = ctx.bridge.max_static_moment(t)
        d = one_plus * n_to_kn(m_rt)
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
            "M_RT_static_kNm": n_to_kn(best[2]),
            "M_LM71_kNm": n_to_kn(lm["moment_nm"]),
            "alpha": lm["alpha"],
        },
        note=f"1 + φ = 1 + φ′ + {share:g}·φ″ = {one_plus:.4f} (K = {c['K']:.4f}); "
        f"{phi_name} = {phi_val:.4f}",
    )
