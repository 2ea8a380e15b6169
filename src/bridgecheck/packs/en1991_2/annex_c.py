"""EN 1991-2 Annex C: dynamic increment 1 + φ′ + φ″ of real trains against Φ·LM71."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.decks import deck_for_checks
from bridgecheck.model.train import Train
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2.continuous import (
    DETERMINANT_LENGTH_KEYS,
    determinant_length,
    moment_effects,
)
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
    + keys("annex_c", "careful_phi2_share", "standard_phi2_share")
    + DETERMINANT_LENGTH_KEYS,
    quantity=Q.DYNAMIC_LOAD_EFFECT,
)
def real_train_increment(ctx: CheckContext, p: Params) -> CheckResult:
    """(1 + φ′ + s·φ″)·M_RT ≤ Φ·α·M_LM71 at midspan, with K = v/(2·LΦ·n0), φ′ from Eq. (C.2),
    φ″ from Eq. (C.3) and the share s of φ″ for careful or standard track maintenance; v = maximum
    line speed, n0 = the bridge's first frequency [EN1991-2]. HSLM trains are not real trains
    (n/a). Governing = the real train with the largest ratio.

    Several spans: LΦ of Table 6.2 case 5.2, and the same 1 + φ on every moment effect (sagging
    per span, hogging per pier, LM71 on the unfavourable parts), one sub-result each.
    """
    real = [t for t in ctx.trains if not t.kind.startswith("hslm")]
    if not real:
        return p.na("no real train (HSLM is used in dynamic analysis only)")
    bridge = deck_for_checks(ctx.bridge)
    L, _ = determinant_length(p, bridge)
    n0 = bridge.first_frequency_hz
    c = F.annex_c_from(p, float(kmh_to_ms(ctx.max_line_speed_kmh)), L, n0)
    share = p.value(
        "annex_c.careful_phi2_share"
        if ctx.track_maintenance == "careful"
        else "annex_c.standard_phi2_share"
    )
    one_plus = 1.0 + c["phi1"] + share * c["phi2"]
    phi_val, phi_name = F.phi_from(p, L, ctx.track_maintenance)
    if not bridge.is_single_span:
        return _per_effect(p, bridge, real, one_plus, (phi_val, phi_name), c, share)
    lm = F.lm71_effects_from(p, bridge)
    cap = phi_val * n_to_kn(lm["moment_nm"])
    best: tuple[float, str, float] | None = None
    for t in real:
        m_rt, _ = bridge.max_static_moment(t)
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
            **_factor_inputs(c, one_plus, share, phi_name, phi_val),
            "M_RT_static_kNm": n_to_kn(best[2]),
            "M_LM71_kNm": n_to_kn(lm["moment_nm"]),
            "alpha": lm["alpha"],
        },
        note=f"1 + φ = 1 + φ′ + {share:g}·φ″ = {one_plus:.4f} (K = {c['K']:.4f}); "
        f"{phi_name} = {phi_val:.4f}",
    )


def _factor_inputs(
    c: dict[str, float], one_plus: float, share: float, phi_name: str, phi_val: float
) -> dict[str, float]:
    """The Annex C factors of a result's inputs: K, φ′, φ″, 1 + φ, the φ″ share and Φ."""
    return {
        "K": c["K"],
        "phi_prime": c["phi1"],
        "phi_double_prime": c["phi2"],
        "one_plus_phi": one_plus,
        "phi2_share": share,
        phi_name: phi_val,
    }


def _per_effect(
    p: Params,
    bridge: Bridge,
    real: list[Train],
    one_plus: float,
    phi: tuple[float, str],
    c: dict[str, float],
    share: float,
) -> CheckResult:
    subs = []
    for eff in moment_effects(p, bridge):
        vals = [(one_plus * n_to_kn(eff.static_nm(bridge, t)), t.name) for t in real]
        d, name = max(vals)
        cap = phi[0] * n_to_kn(eff.lm71_nm)
        subs.append(
            p.check(
                demand=d,
                capacity=cap,
                unit="kN·m",
                governing={"train": name, "effect": eff.label},
                inputs={"effect": eff.label, "M_LM71_kNm": n_to_kn(eff.lm71_nm)},
                note=f"{eff.label}: (1 + φ)·{name} = {d:.0f} kN·m vs Φ·LM71 = {cap:.0f} kN·m",
            )
        )
    worst = max(subs, key=lambda r: r.utilisation or 0.0)
    return replace(
        worst,
        sub_results=tuple(subs),
        inputs={**dict(worst.inputs), **_factor_inputs(c, one_plus, share, phi[1], phi[0])},
        note=f"governing {worst.note}; 1 + φ = {one_plus:.4f} (K = {c['K']:.4f}); "
        f"{phi[1]} = {phi[0]:.4f}",
    )
