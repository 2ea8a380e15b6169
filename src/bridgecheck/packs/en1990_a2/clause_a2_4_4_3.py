"""EN 1990 Annex A2, A2.4.4.3: passenger comfort from the vertical car-body acceleration."""

from __future__ import annotations

from dataclasses import replace

from bridgecheck.packs._common import vbi_maximum_check
from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef

LEVELS = ("very_good", "good", "acceptable")


@rule(
    id="en1990-a2:A2.4.4.3.1",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.3.1", item="Table A2.9"),
    title="Passenger comfort: vertical car-body acceleration b_v (VBI)",
    data=keys("comfort", *LEVELS),
)
def passenger_comfort(ctx: CheckContext, p: Params) -> CheckResult:
    """max car-body vertical acceleration (VBI model) ≤ b_v of the target level: very good
    1.0 / good 1.3 / acceptable 2.0 m/s² (H). Target: ``ctx.extra["comfort_level"]``, default
    ``very_good``. The note states the level reached.
    """
    level = str(ctx.extra.get("comfort_level", "very_good"))
    if level not in LEVELS:
        from bridgecheck.errors import InputError

        raise InputError("comfort_level", level, "one of " + ", ".join(LEVELS))
    res = vbi_maximum_check(
        ctx, p, "max_body_acceleration_ms2", f"comfort.{level}", "m/s2", "car-body acceleration"
    )
    if res.demand is None:
        return res
    reached = next(
        (lv for lv in LEVELS if res.demand <= p.value(f"comfort.{lv}") + 1e-12), "below acceptable"
    )
    return replace(
        res,
        inputs={**res.inputs, "target_level": level, "level_reached": reached},
        note=res.note + f"; target {level.replace('_', ' ')}, reached {reached.replace('_', ' ')}",
    )
