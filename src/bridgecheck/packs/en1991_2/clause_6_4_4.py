"""EN 1991-2 6.4.4: is a dynamic analysis required (Figure 6.9) and the n0 limits (Figure 6.10)."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.checks import frequency_band_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.units import ms_to_kmh

_OUTSIDE = "a dynamic analysis is required (EN 1991-2 Figure 6.9); bridgecheck performs one"


def _frequency(ctx: CheckContext, p: Params) -> CheckResult:
    L = ctx.bridge.span_m
    lo_span, hi_span = F.frequency_span_range_from(p)
    if not lo_span <= L <= hi_span:
        return p.na(f"span {L:g} m outside the range {lo_span:g}–{hi_span:g} m of Figure 6.10")
    lower, upper = F.frequency_limits_from(p, L)
    return frequency_band_check(ctx, p, lower, upper, _OUTSIDE)


@rule(
    id="en1991-2:6.4.4-fig6.10",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.4", item="Figure 6.10"),
    title="First bending frequency within the limits of Figure 6.10",
    data=F.FREQUENCY_KEYS,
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
    data=F.FREQUENCY_KEYS + keys("flow_chart", "speed_threshold", "long_span", "torsion_ratio"),
    confidence="M",
    quantity=Q.DYNAMIC_ANALYSIS_NEED,
)
def dynamic_analysis_required(ctx: CheckContext, p: Params) -> CheckResult:
    """Walk the Figure 6.9 flow chart for a simply supported line-beam span.

    EN 1991-2 6.4.4 Figure 6.9 [EN1991-2] (M; the branch above the speed threshold is
    reconstructed).
    bridgecheck models a simple structure (note 1: simply supported line beam; skew and support
    rigidity are the user's to confirm). Branches that need the first torsional frequency nT or
    the Annex F tables (not known / not implemented) give n/a with the reason. A decided branch
    gives PASS: the dynamic analysis, required or not, is performed by bridgecheck.
    """
    v_kmh = ctx.max_line_speed_kmh
    v_lim_kmh = float(ms_to_kmh(p.value("flow_chart.speed_threshold")))
    L = ctx.bridge.span_m
    torsion = p.value("flow_chart.torsion_ratio")
    freq = replace(_frequency(ctx, p), quantity=Q.FIRST_FREQUENCY)
    subs = (freq,)
    path: list[str] = [
        f"V = {v_kmh:g} km/h "
        + ("≤" if v_kmh <= v_lim_kmh + 1e-9 else ">")
        + f" {v_lim_kmh:g} km/h",
        "simply supported (not continuous)",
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
