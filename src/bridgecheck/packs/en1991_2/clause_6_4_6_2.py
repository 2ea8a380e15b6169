"""EN 1991-2 6.4.6.2: speeds to consider in the dynamic analysis."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from bridgecheck.analysis.resonance import resonance_speeds_kmh
from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.units import ms_to_kmh


@rule(
    id="en1991-2:6.4.6.2",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.2"),
    title="Speed range of the dynamic analysis, with every resonance speed inside",
    data=keys("speeds", "design_speed_factor", "min_speed", "max_resonance_order"),
    confidence="M",
    quantity=Q.SPEED_RANGE,
)
def speed_range(ctx: CheckContext, p: Params) -> CheckResult:
    """The checked speeds reach the maximum design speed k·V_line (k = ``design_speed_factor``;
    demand = required maximum [km/h] ≤ capacity = highest checked speed), start at or below
    ``min_speed`` (sub-result), and contain every resonance speed v_i = n0·d/i (paper eq. (15)),
    i ≤ ``max_resonance_order``, of each train inside that range (sub-result).
    EN 1991-2 6.4.6.2(1), (3) [EN1991-2] (M).
    """
    if not ctx.speeds_kmh:
        return p.na("no speeds were checked")
    sp = np.asarray(ctx.speeds_kmh, dtype=float)
    lo, hi = float(sp.min()), float(sp.max())
    factor = p.value("speeds.design_speed_factor")
    need_hi = factor * ctx.max_line_speed_kmh
    need_lo = float(ms_to_kmh(p.value("speeds.min_speed")))
    main = p.check(
        demand=need_hi,
        capacity=hi,
        unit="km/h",
        inputs={
            "max_line_speed_kmh": ctx.max_line_speed_kmh,
            "checked_from_kmh": lo,
            "checked_to_kmh": hi,
            "max_step_kmh": float(np.diff(sp).max()) if sp.size > 1 else 0.0,
        },
    )
    low = p.result(
        Status.PASS if lo <= need_lo + 1e-9 else Status.FAIL,
        demand=lo,
        capacity=need_lo,
        unit="km/h",
        note=f"lowest checked speed {lo:g} km/h; the series starts at {need_lo:g} km/h",
    )
    res_cov = _resonance_coverage(ctx, p, (need_lo, need_hi), (lo, hi))
    subs = (low, res_cov)
    worst = Status.FAIL if any(s.status is Status.FAIL for s in (main, *subs)) else Status.PASS
    note = (
        f"checked {lo:g}–{hi:g} km/h; required up to {need_hi:g} km/h "
        f"({factor:g} × {ctx.max_line_speed_kmh:g})"
    )
    if worst is Status.FAIL and main.status is Status.PASS:
        # keep utilisation consistent: a sub-check failed, the headline ratio passed
        return replace(
            main,
            status=Status.FAIL,
            utilisation=None,
            sub_results=subs,
            note=note + "; " + "; ".join(s.note for s in subs if s.status is Status.FAIL),
        )
    return replace(main, sub_results=subs, note=note)


def _resonance_coverage(
    ctx: CheckContext,
    p: Params,
    required_kmh: tuple[float, float],
    checked_kmh: tuple[float, float],
) -> CheckResult:
    """PASS when every resonance speed inside the required range lies in the checked range."""
    orders = int(p.value("speeds.max_resonance_order"))
    missing: list[str] = []
    for t in ctx.trains:
        if t.characteristic_length_m is None:
            continue
        speeds = resonance_speeds_kmh(
            ctx.bridge.first_frequency_hz, t.characteristic_length_m, orders
        )
        for i, v in enumerate(speeds, start=1):
            inside = required_kmh[0] <= v <= required_kmh[1]
            if inside and not checked_kmh[0] <= v <= checked_kmh[1]:
                missing.append(f"{t.name} i={i} {v:.1f} km/h")
    return p.result(
        Status.FAIL if missing else Status.PASS,
        note=("resonance speeds outside the checked range: " + "; ".join(missing))
        if missing
        else f"every resonance v_i (i ≤ {orders}) in range is checked",
    )
