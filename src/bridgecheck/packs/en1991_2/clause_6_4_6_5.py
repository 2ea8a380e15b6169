"""EN 1991-2 6.4.6.5: design dynamic effect, Eq. (6.15)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.units import kmh_to_ms, n_to_kn


@rule(
    id="en1991-2:6.4.6.5-eq6.15",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.5", "(3)", item="Eq. (6.15)"),
    title="Design dynamic effect of the trains (φ′dyn, φ″) against Φ·LM71 (midspan moment)",
    data=F.ANNEX_C_KEYS
    + F.LM71_KEYS
    + F.PHI_KEYS
    + keys("design_effect", "careful_phi2_share", "standard_phi2_share"),
    confidence="M",
    quantity=Q.DYNAMIC_LOAD_EFFECT,
)
def design_dynamic_effect(ctx: CheckContext, p: Params) -> CheckResult:
    """φ′dyn = max over speeds of the design DAF − 1 (corrected moving-load model, or VBI where the
    cross-check found it larger), per train; φ″ from Annex C (v = maximum line speed) with the
    share s for careful (M) or standard maintenance (L) [EN1991-2]. demand = max over trains of
    (1 + φ′dyn + s·φ″)·M_train,static, capacity = Φ·α·M_LM71 (midspan moments, kN·m).
    PASS when Φ·LM71 governs; WARN when the train's dynamic effect governs (design for it).
    The DAF is the displacement ratio, applied to the moment (stated in inputs).
    """
    if ctx.design is None or len(ctx.design) == 0:
        return p.na("no dynamic analysis results")
    L = F.determinant_length_simple_span(ctx.bridge.span_m)
    n0 = ctx.bridge.first_frequency_hz
    c = F.annex_c_from(p, float(kmh_to_ms(ctx.max_line_speed_kmh)), L, n0)
    share = p.value(
        "design_effect.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "design_effect.standard_phi2_share"
    )
    phi_val, phi_name = F.phi_from(p, L, ctx.track_maintenance)
    lm = F.lm71_effects_from(p, ctx.bridge)
    cap = phi_val * n_to_kn(lm["moment_nm"])
    best: tuple[float, str, float, float, float, str] | None = None
    for t in ctx.trains:
        rows = ctx.design[ctx.design["train"] == t.name]
        if len(rows) == 0:
            continue
        dafs = rows["daf"].to_numpy(dtype=float)
        k = int(np.nanargmax(dafs))
        phi_dyn = max(0.0, float(dafs[k]) - 1.0)
        m_t, _ = ctx.bridge.max_static_moment(t)
        eff = (1.0 + phi_dyn + share * c["phi2"]) * n_to_kn(m_t)
        if best is None or eff > best[0]:
            best = (
                eff,
                t.name,
                float(rows["speed_kmh"].iloc[k]),
                phi_dyn,
                m_t,
                str(rows["daf_source"].iloc[k]) if "daf_source" in rows else "",
            )
    if best is None:
        return p.na("no design rows for the trains")
    res = p.check(
        demand=best[0],
        capacity=cap,
        unit="kN·m",
        governing={"train": best[1], "speed_kmh": best[2], "daf_source": best[5]},
        inputs={
            "phi_prime_dyn": best[3],
            "phi_double_prime": c["phi2"],
            "phi2_share": share,
            phi_name: phi_val,
            "M_train_static_kNm": n_to_kn(best[4]),
            "M_LM71_kNm": n_to_kn(lm["moment_nm"]),
            "alpha": lm["alpha"],
            "daf_basis": "midspan displacement ratio",
        },
    )
    share_txt = f"(1 + φ′dyn + {share:g}·φ″)"
    if res.status is Status.FAIL:
        return replace(
            res,
            status=Status.WARN,
            note=f"the dynamic effect {share_txt} of {best[1]} ({best[0]:.0f} kN·m) exceeds "
            f"{phi_name}·LM71 ({cap:.0f} kN·m): design for the dynamic effect",
        )
    return replace(
        res,
        note=f"{phi_name}·LM71 governs ({cap:.0f} kN·m ≥ {share_txt}·{best[1]} = "
        f"{best[0]:.0f} kN·m, φ′dyn = {best[3]:.4f})",
    )
