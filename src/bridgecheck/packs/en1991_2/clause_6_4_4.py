"""EN 1991-2 6.4.4: is a dynamic analysis required (Figure 6.9) and the n0 limits (Figure 6.10)."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.packs.en1991_2.continuous import DETERMINANT_LENGTH_KEYS, determinant_length
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.checks import frequency_band_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.units import ms_to_kmh

_OUTSIDE = "a dynamic analysis is required (EN 1991-2 Figure 6.9); bridgecheck performs one"


def _figure_length(ctx: CheckContext, p: Params) -> tuple[float, str]:
    """L of Figure 6.10: the span of a simple span (for a viaduct the deck of the lowest
    frequency, the longest), LΦ of a continuous deck (Table 6.2 case 5.2)."""
    b = ctx.bridge
    if b.is_continuous:
        l_phi, _ = determinant_length(p, b)
        return l_phi, "LΦ"
    return float(max(b.spans)), "span"


def _frequency(ctx: CheckContext, p: Params) -> CheckResult:
    L, what = _figure_length(ctx, p)
    lo_span, hi_span = F.frequency_span_range_from(p)
    if not lo_span <= L <= hi_span:
        return p.na(f"{what} {L:.4g} m outside the range {lo_span:g}–{hi_span:g} m of Figure 6.10")
    lower, upper = F.frequency_limits_from(p, L)
    res = frequency_band_check(ctx, p, lower, upper, _OUTSIDE)
    if ctx.bridge.is_single_span:
        return res
    return replace(
        res,
        inputs={**dict(res.inputs), "figure_length_m": L, "figure_length": what},
        note=res.note
        + f" (L = {what} = {L:.4g} m; n0 from the eigen-analysis of the "
        + ("girder)" if ctx.bridge.is_continuous else "decks)"),
    )


@rule(
    id="en1991-2:6.4.4-fig6.10",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.4", item="Figure 6.10"),
    title="First bending frequency within the limits of Figure 6.10",
    data=F.FREQUENCY_KEYS + DETERMINANT_LENGTH_KEYS,
    confidence="M",
    quantity=Q.FIRST_FREQUENCY,
)
def first_frequency_limits(ctx: CheckContext, p: Params) -> CheckResult:
    """n0,lower(L) ≤ n0 ≤ n0,upper(L) (EN 1991-2 6.4.4 Figure 6.10 [EN1991-2], M).

    Outside the limits is not a failure of the bridge but means a dynamic analysis is required:
    status WARN. demand = n0 [Hz], capacity = the nearer limit.
    """
    return _frequency(ctx, p)


@rule(
    id="en1991-2:6.4.4-fig6.9",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.4", item="Figure 6.9"),
    title="Is a dynamic analysis required? (flow chart)",
    data=F.FREQUENCY_KEYS
    + DETERMINANT_LENGTH_KEYS
    + keys("flow_chart", "speed_threshold", "long_span", "torsion_ratio"),
    confidence="M",
    quantity=Q.DYNAMIC_ANALYSIS_NEED,
)
def dynamic_analysis_required(ctx: CheckContext, p: Params) -> CheckResult:
    """Walk the Figure 6.9 flow chart for a simply supported line-beam span.

    EN 1991-2 6.4.4 Figure 6.9 [EN1991-2] (M; the branch above the speed threshold is
    reconstructed).
    bridgecheck models a simple structure (note 1: simply supported line beam; skew and support
    rigidity are the user's to confirm); a viaduct of simple spans is walked for its longest
    deck. A continuous deck takes the continuous branch (:func:`_continuous_branch`).
    Branches that need the first torsional frequency nT or
    the Annex F tables (not known / not implemented) give n/a with the reason. A decided branch
    gives PASS: the dynamic analysis, required or not, is performed by bridgecheck.
    """
    v_kmh = ctx.max_line_speed_kmh
    v_lim_kmh = float(ms_to_kmh(p.value("flow_chart.speed_threshold")))
    if ctx.bridge.is_continuous:
        return _continuous_branch(ctx, p, v_kmh, v_lim_kmh)
    L = float(max(ctx.bridge.spans))
    torsion = p.value("flow_chart.torsion_ratio")
    freq = replace(_frequency(ctx, p), quantity=Q.FIRST_FREQUENCY)
    subs = (freq,)
    path: list[str] = [
        f"V = {v_kmh:g} km/h "
        + ("≤" if v_kmh <= v_lim_kmh + 1e-9 else ">")
        + f" {v_lim_kmh:g} km/h",
        "simply supported (not continuous)"
        if ctx.bridge.is_single_span
        else f"viaduct of {ctx.bridge.n_spans} simple spans (each deck a simple structure)",
        "simple structure (note 1, assumed)",
    ]
    inputs = {
        "max_line_speed_kmh": v_kmh,
        "span_m": L,
        "n0_hz": ctx.bridge.first_frequency_hz,
        "torsion_ratio_required": torsion,
    }

    def decided(required: bool) -> CheckResult:
        text = (
            "dynamic analysis REQUIRED (6.4.6): performed by bridgecheck"
            if required
            else "dynamic analysis not required; Φ with static LM71 suffices "
            "(bridgecheck performs the dynamic analysis anyway)"
        )
        return p.result(
            Status.PASS,
            note=" → ".join(path) + " → " + text,
            sub_results=subs,
            inputs={**inputs, "dynamic_analysis_required": required, "path": path},
        )

    if freq.status is Status.NOT_APPLICABLE:
        return p.na("cannot walk Figure 6.9: " + freq.note, sub_results=subs, inputs=inputs)
    within = freq.status is Status.PASS
    path.append("n0 within Figure 6.10 limits" if within else "n0 outside Figure 6.10 limits")
    if v_kmh <= v_lim_kmh + 1e-9:
        return decided(not within)
    long_span = p.value("flow_chart.long_span")
    if long_span <= L:
        path.insert(3, f"L = {L:g} m ≥ {long_span:g} m")
        return decided(not within)
    path.insert(3, f"L = {L:g} m < {long_span:g} m")
    if not within:
        return decided(True)
    return p.na(
        " → ".join(path) + f" → needs nT > {torsion:g}·n0 (first torsional frequency, not an input "
        "of bridgecheck) and the Annex F (v/n0)lim tables (not implemented): undecidable; "
        "the dynamic analysis is performed regardless",
        sub_results=subs,
        inputs={**inputs, "path": path},
    )


def _continuous_branch(ctx: CheckContext, p: Params, v_kmh: float, v_lim_kmh: float) -> CheckResult:
    """Figure 6.9 for a continuous structure [EN1991-2] (M, reconstructed): at V ≤ the speed
    threshold a dynamic analysis may be skipped only under note 5 (the EN 1990 A2.4.4
    deformation and "very good" comfort limits met — not assessed here), the n0-in-Figure-6.10
    exemption being for simple structures; above it Annex F covers simple structures only, so a
    continuous deck needs a dynamic analysis. Either way bridgecheck performs it: PASS."""
    freq = replace(_frequency(ctx, p), quantity=Q.FIRST_FREQUENCY)
    low = v_kmh <= v_lim_kmh + 1e-9
    path = [
        f"V = {v_kmh:g} km/h " + ("≤" if low else ">") + f" {v_lim_kmh:g} km/h",
        f"continuous structure ({ctx.bridge.n_spans} spans)",
    ]
    if low:
        path.append(
            "dynamic analysis required unless note 5 applies (EN 1990 A2.4.4 deformation and "
            "very good comfort limits, not assessed by this rule)"
        )
    else:
        path.append("Annex F is for simple structures: dynamic analysis REQUIRED (6.4.6)")
    return p.result(
        Status.PASS,
        note=" → ".join(path) + " → performed by bridgecheck",
        sub_results=(freq,),
        inputs={
            "max_line_speed_kmh": v_kmh,
            "spans_m": list(ctx.bridge.spans),
            "n0_hz": ctx.bridge.first_frequency_hz,
            "dynamic_analysis_required": True,
            "path": path,
        },
    )
