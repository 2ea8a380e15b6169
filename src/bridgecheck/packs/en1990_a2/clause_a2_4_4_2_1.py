"""EN 1990 Annex A2, A2.4.4.2.1: peak vertical deck acceleration."""

from __future__ import annotations

from bridgecheck.packs._common import deck_acceleration_check
from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


def required_cutoff_hz(
    f1_hz: float, f3_hz: float, cutoff_min_hz: float = 30.0, f1_factor: float = 1.5
) -> float:
    """Modes up to max(30 Hz, 1.5·f1, f3) (EN 1990 A2.4.4.2.1(4)P, design-codes.md §3.1, H)."""
    return max(cutoff_min_hz, f1_factor * f1_hz, f3_hz)


@rule(
    id="en1990-a2:A2.4.4.2.1",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.2.1", "(4)P"),
    title="Peak vertical deck acceleration ≤ 3.5 m/s² (ballasted) / 5 m/s² (direct fastening)",
    data=keys(
        "deck_acceleration",
        "ballasted",
        "ballastless",
        "cutoff_min",
        "cutoff_f1_factor",
        "cutoff_mode",
    ),
)
def peak_deck_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max |a_deck| over trains and speeds ≤ γ (3.5 ballasted / 5.0 m/s² ballastless, H), with
    modes up to max(30 Hz, 1.5·f1, f3). The acceleration is the analysis model's (moving load by
    default, not corrected), or the VBI value where it was run and is larger. WARN when the
    solver's cut-off was below the required one.
    """
    mode = int(p.value("deck_acceleration.cutoff_mode"))
    need = required_cutoff_hz(
        ctx.bridge.first_frequency_hz,
        float(ctx.bridge.frequency_hz(mode)),
        p.value("deck_acceleration.cutoff_min"),
        p.value("deck_acceleration.cutoff_f1_factor"),
    )
    return deck_acceleration_check(
        ctx,
        p,
        "deck_acceleration.ballasted",
        "deck_acceleration.ballastless",
        required_cutoff_hz=need,
    )
