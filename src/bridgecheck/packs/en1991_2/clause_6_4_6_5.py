"""EN 1991-2 6.4.6.5: design dynamic effect, Eq. (6.15)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.decks import deck_for_checks
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2.continuous import (
    DETERMINANT_LENGTH_KEYS,
    MomentEffect,
    determinant_length,
    moment_effects,
)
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
    + keys("design_effect", "careful_phi2_share", "standard_phi2_share")
    + DETERMINANT_LENGTH_KEYS,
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

    Several spans (a continuous girder, a viaduct of unequal decks): per effect and section
    (6.4.6.5(3)), the sagging moment of every span and the hogging moment over every pier, each
    with its own φ′dyn (the moment DAF of that span or pier from the dynamic analysis) and its
    own static value of the same train (exact statics), against Φ·α·LM71 of the same effect
    (LΦ of Table 6.2 case 5.2, LM71 on the unfavourable parts of the influence line); one
    sub-result per effect, the headline is the effect of the largest utilisation. A viaduct of
    identical decks is checked on one deck, as one span.
    """
    if ctx.design is None or len(ctx.design) == 0:
        return p.na("no dynamic analysis results")
    bridge = deck_for_checks(ctx.bridge)
    if not bridge.is_single_span:
        return _per_effect(ctx, p, bridge)
    L = F.determinant_length_simple_span(bridge.span_m)
    n0 = bridge.first_frequency_hz
    c = F.annex_c_from(p, float(kmh_to_ms(ctx.max_line_speed_kmh)), L, n0)
    share = _share(ctx, p)
    phi_val, phi_name = F.phi_from(p, L, ctx.track_maintenance)
    lm = F.lm71_effects_from(p, bridge)
    cap = phi_val * n_to_kn(lm["moment_nm"])
    best: tuple[float, str, float, float, float, str] | None = None
    for t in ctx.trains:
        rows = ctx.design[ctx.design["train"] == t.name]
        if len(rows) == 0:
            continue
        dafs = rows["daf"].to_numpy(dtype=float)
        k = int(np.nanargmax(dafs))
        phi_dyn = max(0.0, float(dafs[k]) - 1.0)
        m_t, _ = bridge.max_static_moment(t)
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


def _share(ctx: CheckContext, p: Params) -> float:
    return p.value(
        "design_effect.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "design_effect.standard_phi2_share"
    )


def _effect_result(
    ctx: CheckContext, p: Params, bridge: Bridge, eff: MomentEffect, one: dict[str, float]
) -> CheckResult | None:
    """One effect: max over trains of (1 + φ′dyn + s·φ″)·M_static against Φ·LM71."""
    assert ctx.design is not None
    col = eff.daf_column if eff.daf_column in ctx.design.columns else "daf"
    best: tuple[float, str, float, float, float] | None = None
    for t in ctx.trains:
        rows = ctx.design[ctx.design["train"] == t.name]
        dafs = rows[col].to_numpy(dtype=float) if len(rows) else np.array([])
        if dafs.size == 0 or not np.any(np.isfinite(dafs)):
            continue
        k = int(np.nanargmax(dafs))
        phi_dyn = max(0.0, float(dafs[k]) - 1.0)
        m_t = eff.static_nm(bridge, t)
        val = (1.0 + phi_dyn + one["share"] * one["phi2"]) * n_to_kn(m_t)
        if best is None or val > best[0]:
            best = (val, t.name, float(rows["speed_kmh"].iloc[k]), phi_dyn, m_t)
    if best is None:
        return None
    cap = one["phi"] * n_to_kn(eff.lm71_nm)
    res = p.check(
        demand=best[0],
        capacity=cap,
        unit="kN·m",
        governing={"train": best[1], "speed_kmh": best[2], "effect": eff.label},
        inputs={
            "effect": eff.label,
            "phi_prime_dyn": best[3],
            "M_train_static_kNm": n_to_kn(best[4]),
            "M_LM71_kNm": n_to_kn(eff.lm71_nm),
            "daf_basis": col,
        },
        note=f"{eff.label}: (1 + φ′dyn + s·φ″)·{best[1]} = {best[0]:.0f} kN·m "
        f"(φ′dyn = {best[3]:.4f} at {best[2]:g} km/h) vs Φ·LM71 = {cap:.0f} kN·m",
    )
    return replace(res, status=Status.WARN) if res.status is Status.FAIL else res


def _per_effect(ctx: CheckContext, p: Params, bridge: Bridge) -> CheckResult:
    """Several spans: one sub-result per effect (sagging per span, hogging per pier)."""
    l_phi, how = determinant_length(p, bridge)
    c = F.annex_c_from(
        p, float(kmh_to_ms(ctx.max_line_speed_kmh)), l_phi, bridge.first_frequency_hz
    )
    phi_val, phi_name = F.phi_from(p, l_phi, ctx.track_maintenance)
    one = {"share": _share(ctx, p), "phi2": c["phi2"], "phi": phi_val}
    subs = [r for e in moment_effects(p, bridge) if (r := _effect_result(ctx, p, bridge, e, one))]
    if not subs:
        return p.na("no design rows for the trains")
    worst = max(subs, key=lambda r: r.utilisation or 0.0)
    status = Status.WARN if any(r.status is Status.WARN for r in subs) else Status.PASS
    n_warn = sum(r.status is Status.WARN for r in subs)
    head = (
        f"{n_warn} of {len(subs)} effects exceed {phi_name}·LM71: design for the dynamic effect"
        if n_warn
        else f"{phi_name}·LM71 governs every effect ({len(subs)} checked)"
    )
    return replace(
        worst,
        status=status,
        sub_results=tuple(subs),
        inputs={
            **dict(worst.inputs),
            "phi_double_prime": c["phi2"],
            "phi2_share": one["share"],
            phi_name: phi_val,
            "L_phi_m": l_phi,
            "alpha": p.value("lm71.alpha"),
        },
        note=f"{head}; governing {worst.note}; {phi_name} = {phi_val:.4f}, {how}",
    )
