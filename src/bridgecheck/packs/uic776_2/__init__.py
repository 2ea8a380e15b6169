"""UIC 776-2 (2009) rule pack [UIC776-2]. EN 1991-2 §6.4 derives from UIC 776-2 / ERRI D214; the
numbers are the EN ones and their clause attribution in UIC 776-2 is NOT verified (all tagged L)."""

from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.checks import deck_acceleration_check, frequency_band_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import BUILTIN_DOCUMENTS
from bridgecheck.rules.registry import RulePack, rule
from bridgecheck.rules.results import CheckResult, ClauseRef

DOC = "uic776-2"
CLAUSE = ClauseRef("UIC 776-2", "2009", "", item="clause not verified")


def _k(group: str, *names: str) -> tuple[str, ...]:
    return tuple(f"{DOC}/{group}.{n}" for n in names)


@rule(
    id="uic776-2:deck-acceleration",
    clause=CLAUSE,
    title="Peak vertical deck acceleration (UIC 776-2 limits, unverified)",
    data=_k("deck_acceleration", "ballasted", "ballastless"),
    confidence="L",
    quantity=Q.DECK_ACCELERATION,
)
def deck_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max |a_deck| ≤ the ballasted or ballastless limit (values assumed equal to EN 1990
    A2.4.4.2.1; L)."""
    return deck_acceleration_check(
        ctx, p, "deck_acceleration.ballasted", "deck_acceleration.ballastless"
    )


@rule(
    id="uic776-2:frequency-limits",
    clause=CLAUSE,
    title="First bending frequency within the n0 limits (UIC 776-2, unverified)",
    data=_k("frequency_limits", *F.FREQUENCY_LIMIT_NAMES),
    confidence="L",
    quantity=Q.FIRST_FREQUENCY,
)
def frequency_limits_rule(ctx: CheckContext, p: Params) -> CheckResult:
    """Same form as EN 1991-2 Figure 6.10 (ERRI D214 origin; L), with this document's numbers.
    Outside → WARN (dynamic analysis required; bridgecheck performs one). Simple spans only
    (the limits of a continuous deck are EN 1991-2's, with LΦ): n/a on a continuous girder."""
    if ctx.bridge.is_continuous:
        return p.na("limits for simple spans; a continuous girder is checked by EN 1991-2 (LΦ)")
    L = float(max(ctx.bridge.spans))
    lo, hi = F.frequency_span_range_from(p)
    if not lo <= L <= hi:
        return p.na(f"span {L:g} m outside {lo:g}–{hi:g} m")
    lower, upper = F.frequency_limits_from(p, L)
    return frequency_band_check(ctx, p, lower, upper, "dynamic analysis required (performed)")


PACK = RulePack(
    name="uic776-2",
    title="UIC 776-2 (2009) — interaction train/track/bridge (unverified attribution)",
    rules=(deck_acceleration, frequency_limits_rule),
    data_files={DOC: BUILTIN_DOCUMENTS[DOC]},
    aliases=("UIC776-2", "UIC 776-2", "UIC776"),
)
