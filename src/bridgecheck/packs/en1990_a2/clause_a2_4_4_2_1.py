"""EN 1990 Annex A2, A2.4.4.2.1: peak vertical deck acceleration."""

from __future__ import annotations

from bridgecheck.packs.en1990_a2._keys import DOC, DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.checks import deck_acceleration_check
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.data import builtin_value
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


def required_cutoff_hz(
    f1_hz: float, f3_hz: float, cutoff_min_hz: float | None = None, f1_factor: float | None = None
) -> float:
    """Modes up to max(f_min, k·f1, f3) (EN 1990 A2.4.4.2.1(4)P [EN1990-A2]); f_min and k default
    to the built-in ``deck_acceleration.cutoff_min`` and ``cutoff_f1_factor``."""
    if cutoff_min_hz is None:
        cutoff_min_hz = float(builtin_value(f"{DOC}/deck_acceleration.cutoff_min").si)
    if f1_factor is None:
        f1_factor = float(builtin_value(f"{DOC}/deck_acceleration.cutoff_f1_factor").si)
    return max(cutoff_min_hz, f1_factor * f1_hz, f3_hz)


@rule(
    id="en1990-a2:A2.4.4.2.1",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.2.1", "(4)P"),
    title="Peak vertical deck acceleration",
    data=keys(
        "deck_acceleration",
        "ballasted",
        "ballastless",
        "cutoff_min",
        "cutoff_f1_factor",
        "cutoff_mode",
    ),
    quantity=Q.DECK_ACCELERATION,
)
def peak_deck_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max |a_deck| over trains and speeds ≤ γ_bt (ballasted) or γ_df (direct fastening), with
    the modes up to max(f_min, k·f1, f_m) (m = ``cutoff_mode``). The acceleration is the analysis
    model's (moving load by default, not corrected), or the VBI value where it was run and is
    larger. WARN when the solver's cut-off or the modes kept stop below the required frequency.
    """
    mode = int(p.value("deck_acceleration.cutoff_mode"))
    # a viaduct's decks are separate structures: each deck's own cut-off, the highest governs;
    # a continuous girder: the whole structure's modes
    structures = (
        ctx.bridge.decks()
        if ctx.bridge.n_spans > 1 and not ctx.bridge.is_continuous
        else (ctx.bridge,)
    )
    need = max(
        required_cutoff_hz(
            b.first_frequency_hz,
            float(b.frequency_hz(mode)),
            p.value("deck_acceleration.cutoff_min"),
            p.value("deck_acceleration.cutoff_f1_factor"),
        )
        for b in structures
    )
    return deck_acceleration_check(
        ctx,
        p,
        "deck_acceleration.ballasted",
        "deck_acceleration.ballastless",
        required_cutoff_hz=need,
    )
