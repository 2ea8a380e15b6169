"""EN 1990 Annex A2, A2.4.4.3.2: the span factor of the L/δ passenger-comfort limits."""

from __future__ import annotations

from bridgecheck.packs.en1990_a2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef


def span_arrangement(n_spans: int, continuous: bool) -> str:
    """The arrangement Figure A2.3's factors distinguish."""
    if n_spans == 1:
        return "one span"
    if n_spans == 2:
        return "two continuous spans" if continuous else "two successive simple spans"
    return f"{n_spans} continuous spans" if continuous else f"{n_spans} successive simple spans"


@rule(
    id="en1990-a2:A2.4.4.3.2-spans",
    clause=ClauseRef(DOCUMENT, EDITION, "A2.4.4.3.2", item="Figure A2.3"),
    title="Passenger comfort L/δ limits: factor for the number and kind of spans",
    data=keys("comfort_spans", "few_spans", "continuous_three_or_more"),
    quantity=Q.COMFORT_SPAN_FACTOR,
)
def comfort_span_factor(ctx: CheckContext, p: Params) -> CheckResult:
    """The Figure A2.3 limits of L/δ hold for three or more successive simple spans; for one
    span, two successive simple spans or two continuous spans they are multiplied by
    ``few_spans``, for three or more continuous spans by ``continuous_three_or_more``
    [EN1990-A2] (L: recalled). A computed value (status PASS, demand = the factor): the
    Figure A2.3 curves themselves are not implemented, so the L/δ comfort check is the
    engineer's; the car-body acceleration (A2.4.4.3.1) is checked where VBI runs.
    """
    n = ctx.bridge.n_spans
    cont = ctx.bridge.is_continuous
    arr = span_arrangement(n, cont)
    if n <= 2:
        factor = p.value("comfort_spans.few_spans")
    elif cont:
        factor = p.value("comfort_spans.continuous_three_or_more")
    else:
        factor = 1.0  # the arrangement Figure A2.3 is drawn for
    return p.info(
        value=factor,
        unit="-",
        note=f"{arr}: Figure A2.3 L/δ limits × {factor:g} (the L/δ curves are not implemented: "
        "apply the factor to the Figure A2.3 value)",
        inputs={"arrangement": arr, "n_spans": n, "continuous": cont},
    )
