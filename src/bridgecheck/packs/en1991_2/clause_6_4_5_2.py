"""EN 1991-2 6.4.5.2: dynamic factor Φ2 / Φ3 for the static load models."""

from __future__ import annotations

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION
from bridgecheck.packs.en1991_2.continuous import DETERMINANT_LENGTH_KEYS, determinant_length
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


@rule(
    id="en1991-2:6.4.5.2",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.5.2", "(2)", item="Eqs. (6.4), (6.5)"),
    title="Dynamic factor Φ for LM71 (computed)",
    data=F.PHI_KEYS + DETERMINANT_LENGTH_KEYS,
    quantity=Q.DYNAMIC_FACTOR,
)
def dynamic_factor(ctx: CheckContext, p: Params) -> CheckResult:
    """Φ2 = a2/(√LΦ − r) + b2 within [Φ2,min, Φ2,max] (careful maintenance) or
    Φ3 = a3/(√LΦ − r) + b3 within [Φ3,min, Φ3,max] (standard maintenance, the default);
    LΦ = span (Table 6.2 case 5.1), or k·L_m of a continuous deck (case 5.2,
    :func:`bridgecheck.packs.en1991_2.continuous.determinant_length`) [EN1991-2]. A computed
    value: status PASS, demand = Φ, no capacity. Φ covers dynamic magnification but not
    resonance.
    """
    l_phi, how = determinant_length(p, ctx.bridge)
    val, name = F.phi_from(p, l_phi, ctx.track_maintenance)
    return p.info(
        value=val,
        unit="-",
        note=f"{name} = {val:.4f} with LΦ = {l_phi:.4g} m "
        f"({ctx.track_maintenance} track maintenance); does not cover resonance"
        + ("" if ctx.bridge.is_single_span else f"; {how}"),
        inputs={"L_phi_m": l_phi, "track_maintenance": ctx.track_maintenance, "factor": name},
    )
