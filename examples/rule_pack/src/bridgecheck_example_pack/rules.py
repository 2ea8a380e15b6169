"""The rules of the example pack: one built from a bridgecheck check builder, one written out.

A rule is a pure function ``f(ctx, p) -> CheckResult``: ``ctx`` holds the bridge, the trains and
the sweep results, ``p`` reads the data values the rule declared and builds its result. Numbers
come from the data file (``standards/example-code/2024.toml``), never from the code.
"""

from __future__ import annotations

from bridgecheck.rules import (
    CheckContext,
    CheckResult,
    ClauseRef,
    Params,
    quantities,
    rule,
    to_unit,
)
from bridgecheck.rules.checks import deck_acceleration_check

DOC = "example-code"
CODE = "Example Railway Code"
EDITION = "2024"


def keys(group: str, *names: str) -> tuple[str, ...]:
    """Full data keys ``example-code/<group>.<name>``."""
    return tuple(f"{DOC}/{group}.{n}" for n in names)


@rule(
    id="example-code:5.1",
    clause=ClauseRef(CODE, EDITION, "5.1"),
    title="Peak vertical deck acceleration",
    data=keys("deck_acceleration", "ballasted", "ballastless"),
    quantity=quantities.DECK_ACCELERATION,
)
def deck_acceleration(ctx: CheckContext, p: Params) -> CheckResult:
    """max |a_deck| over every train and speed ≤ the limit of the bridge's track type (5.1)."""
    return deck_acceleration_check(
        ctx, p, "deck_acceleration.ballasted", "deck_acceleration.ballastless"
    )


@rule(
    id="example-code:5.2",
    clause=ClauseRef(CODE, EDITION, "5.2"),
    title="Static midspan deflection under the heaviest train",
    data=keys("deflection", "span_ratio"),
    quantity=quantities.DECK_DEFLECTION,
    needs=("trains",),
)
def static_deflection(ctx: CheckContext, p: Params) -> CheckResult:
    """max over the project's trains of the static midspan deflection ≤ L/n, n = span_ratio
    (5.2). demand and capacity in mm; governing = the train with the largest deflection."""
    if not ctx.trains:
        return p.na("no train to load the span with")
    span = ctx.bridge.span_m
    n = p.value("deflection.span_ratio")
    deflection_m, train = max((ctx.bridge.max_static_deflection(t)[0], t.name) for t in ctx.trains)
    limit_mm = to_unit(span / n, "mm")
    return p.check(
        demand=to_unit(deflection_m, "mm"),
        capacity=limit_mm,
        unit="mm",
        governing={"train": train, "x_m": span / 2},
        inputs={"span_m": span, "span_ratio": n},
        note=f"L/{n:g} = {limit_mm:.2f} mm",
    )
