"""EN 1991-2 6.4.6.5: design dynamic effect, Eq. (6.15)."""

from __future__ import annotations

import numpy as np

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import ANNEX_C, DOCUMENT, EDITION, LM71, PHI, keys
from bridgecheck.packs.en1991_2._shared import annex_c, lm71, phi
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status


@rule(
    id="en1991-2:6.4.6.5-eq6.15",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.5", "(3)", item="Eq. (6.15)"),
    title="Design dynamic effect: max((1 + φ′dyn + φ″/2)·train, Φ·LM71) (midspan moment)",
    data=ANNEX_C + LM71 + PHI + keys("design_effect", "careful_phi2_share", "standard_phi2_share"),
    confidence="M",
)
def design_dynamic_effect(ctx: CheckContext, p: Params) -> CheckResult:
    """φ′dyn = max over speeds of the design DAF − 1 (corrected moving-load model, or VBI where the
    cross-check found it larger), per train; φ″ from Annex C (v = maximum line speed) with share
    0.5 (careful, M) or 1.0 (standard maintenance, L). demand = max over trains of
    (1 + φ′dyn + s·φ″)·M_train,static, capacity = Φ·α·M_LM71 (midspan moments, kN·m).
    PASS when Φ·LM71 governs; WARN when the train's dynamic effect governs (design for it).
    The DAF is the displacement ratio, applied to the moment (stated in inputs).
    """
    if ctx.design is None or len(ctx.design) == 0:
        return p.na("no dynamic analysis results")
    L = F.determinant_length_simple_span(ctx.bridge.span_m)
    n0 = ctx.bridge.first_frequency_hz
    c = annex_c(p, ctx.max_line_speed_kmh / 3.6, L, n0)
    share = p.value(
        "design_effect.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "design_effect.standard_phi2_share"
    )
    phi_val, phi_name = phi(p, L, ctx.track_maintenance)
    lm = lm71(p, ctx.bridge)
    cap = phi_val * lm["moment_nm"] / 1e3
    best = None
    for t in ctx.trains:
        rows = ctx.design[ctx.design["train"] == t.name]
        if len(rows) == 0:
            continue
        dafs = rows["daf"].to_numpy(dtype=float)
        k = int(np.nanargmax(dafs))
        phi_dyn = max(0.0, float(dafs[k]) - 1.0)
        m_t, _ = ctx.bridge.max_static_moment(t)
        eff = (1.0 + phi_dyn + share * c["phi2"]) * m_t / 1e3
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
            "M_train_static_kNm": best[4] / 1e3,
            "M_LM71_kNm": lm["moment_nm"] / 1e3,
            "alpha": lm["alpha"],
            "daf_basis": "midspan displacement ratio",
        },
    )
    from dataclasses import replace

    if res.status is Status.FAIL:
        return replace(
            res,
            status=Status.WARN,
            note=f"the dynamic effect of {best[1]} ({best[0]:.0f} kN·m) exceeds "
            f"{phi_name}·LM71 ({cap:.0f} kN·m): design for the dynamic effect",
        )
    return replace(
        res,
        note=f"{phi_name}·LM71 governs ({cap:.0f} kN·m ≥ {best[0]:.0f} kN·m, "
        f"{best[1]}, φ′dyn = {best[3]:.4f})",
    )
