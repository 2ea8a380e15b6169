"""EN 1991-2 6.4.6.2: speeds to consider in the dynamic analysis."""

from __future__ import annotations

import numpy as np

from bridgecheck.packs.en1991_2._keys import DOCUMENT, EDITION, keys
from bridgecheck.rules.context import CheckContext, Params
from bridgecheck.rules.registry import rule
from bridgecheck.rules.results import CheckResult, ClauseRef, Status


@rule(
    id="en1991-2:6.4.6.2",
    clause=ClauseRef(DOCUMENT, EDITION, "6.4.6.2"),
    title="Speed range: from 40 m/s up to 1.2 × the maximum line speed, resonances inside",
    data=keys("speeds", "design_speed_factor", "min_speed", "max_resonance_order"),
    confidence="M",
)
def speed_range(ctx: CheckContext, p: Params) -> CheckResult:
    """The checked speeds reach the maximum design speed 1.2·V_line (demand = required maximum
    [km/h] ≤ capacity = highest checked speed), start at or below 40 m/s (sub-result), and contain
    every resonance v_i = n0·d/i, i ≤ 4, of each train inside that range (sub-result).
    EN 1991-2 6.4.6.2(1), (3) (design-codes.md §2.5, M-H).
    """
    if not ctx.speeds_kmh:
        return p.na("no speeds were checked")
    sp = np.asarray(ctx.speeds_kmh, dtype=float)
    lo, hi = float(sp.min()), float(sp.max())
    need_hi = p.value("speeds.design_speed_factor") * ctx.max_line_speed_kmh
    need_lo = p.value("speeds.min_speed") * 3.6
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
    orders = int(p.value("speeds.max_resonance_order"))
    missing: list[str] = []
    f1 = ctx.bridge.first_frequency_hz
    for t in ctx.trains:
        if t.characteristic_length_m is None:
            continue
        for i in range(1, orders + 1):
            v = 3.6 * f1 * t.characteristic_length_m / i
            if need_lo <= v <= need_hi and not lo <= v <= hi:
                missing.append(f"{t.name} i={i} {v:.1f} km/h")
    res_cov = p.result(
        Status.FAIL if missing else Status.PASS,
        note=("resonance speeds outside the checked range: " + "; ".join(missing))
        if missing
        else f"every resonance v_i (i ≤ {orders}) in range is checked",
    )
    subs = (low, res_cov)
    worst = Status.FAIL if any(s.status is Status.FAIL for s in (main, *subs)) else Status.PASS
    from dataclasses import replace

    note = f"checked {lo:g}–{hi:g} km/h; required up to {need_hi:g} km/h (1.2 × {ctx.max_line_speed_kmh:g})"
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
