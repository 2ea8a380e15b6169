"""EN 1990 Annex A2, A2.4.4.3: passenger comfort from the vertical car-body acceleration."""

from __future__ import annotations

from bridgecheck.errors import InputError
from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef
from bridgecheck.rules.vehicle_checks import graded_vehicle_check

LEVELS = ("very_good", "good", "acceptable")


@rule(
    id="en1990-a2:A2.4.4.3.1",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.3.1", item="Table A2.9"),
    title="Passenger comfort: vertical car-body acceleration b_v (VBI)",
    data=keys("comfort", *LEVELS) + keys("irregular_track", "statistic"),
    quantity=Q.CAR_BODY_ACCELERATION,
)
def passenger_comfort(ctx: CheckContext, p: Params) -> CheckResult:
    """max car-body vertical acceleration (VBI model; body centre and above each bogie,
    unfiltered) ≤ b_v of the target comfort level (Table A2.9: very good, good, acceptable).
    Target: ``ctx.extra["comfort_level"]``, default ``very_good``. The note states the level
    reached. On the irregular-track VBI the demand is the statistic
    ``irregular_track.statistic`` of the per-passage maxima over the rail samples; on a smooth
    track only it is a lower bound and the result WARNs
    (:func:`bridgecheck.rules.vehicle_checks.vehicle_check`).
    """
    level = str(ctx.extra.get("comfort_level", "very_good"))
    if level not in LEVELS:
        raise InputError("comfort_level", level, "one of " + ", ".join(LEVELS))
    return graded_vehicle_check(
        ctx,
        p,
        grades=LEVELS,
        target=level,
        limit_group="comfort",
        names=("target_level", "level_reached"),
        below="below acceptable",
        unit_text=" m/s²",
        quantity="body_acceleration_m_s2",
        smooth_column="max_body_acceleration_ms2",
        statistic_key="irregular_track.statistic",
        unit="m/s2",
        what="car-body acceleration",
    )
