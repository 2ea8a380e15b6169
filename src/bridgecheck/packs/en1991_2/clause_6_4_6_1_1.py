"""EN 1991-2 6.4.6.1.1 Table 6.4: which HSLM trains a structure is checked with."""

from __future__ import annotations

from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION
from bridgecheck.packs.en1991_2.continuous import kind_of
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status

#: The ten universal trains of HSLM-A (EN 1991-2 6.4.6.1.1, Table 6.3).
HSLM_A = tuple(f"HSLM-A{i}" for i in range(1, 11))


@rule(
    id="en1991-2:6.4.6.1.1-table6.4",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.1.1", item="Table 6.4"),
    title="HSLM trains of the dynamic analysis for the kind of structure (Table 6.4)",
    confidence="M",
    quantity=Q.TRAIN_SELECTION,
)
def hslm_selection(ctx: CheckContext, p: Params) -> CheckResult:
    """Table 6.4 [EN1991-2] (M): a continuous structure (and any structure that is not a
    simple span) is checked with every one of HSLM-A1 … A10; a simple span may use the one
    critical universal train of Annex E instead (Annex E is not implemented: bridgecheck runs
    the HSLM-A trains the project names). A viaduct of simple spans is a row of simple
    structures. n/a when the project checks no HSLM-A train (real trains only).

    Continuous: PASS with all ten, WARN naming the missing ones.
    """
    names = {t.name for t in ctx.trains}
    used = [n for n in HSLM_A if n in names]
    if not used:
        return p.na("no HSLM-A train in the project (real trains only)")
    kind = kind_of(ctx.bridge)
    if not ctx.bridge.is_continuous:
        return p.result(
            Status.PASS,
            note=f"{kind}: Table 6.4 allows HSLM-A1…A10 or the critical train of Annex E; "
            f"checked with {len(used)} of HSLM-A1…A10",
            inputs={"structure": kind, "hslm_a_checked": used},
        )
    missing = [n for n in HSLM_A if n not in names]
    if missing:
        return p.result(
            Status.WARN,
            note=f"{kind}: Table 6.4 requires every one of HSLM-A1…A10; missing "
            + ", ".join(missing),
            inputs={"structure": kind, "hslm_a_checked": used, "missing": missing},
        )
    return p.result(
        Status.PASS,
        note=f"{kind}: every one of HSLM-A1…A10 checked (Table 6.4)",
        inputs={"structure": kind, "hslm_a_checked": used},
    )
