"""Pure helper formulas of EN 1991-2 §6.4 and Annex C (quantities, no checks).

Every function takes its coefficients as arguments (the rules read them from
``standards/en1991-2/*.toml``); the defaults are the values of that file so the functions can be
used directly. SI units: metres, hertz, m/s; damping as a fraction of critical (0.01 = 1 %).
"""

from __future__ import annotations

import math

import numpy as np

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.model.bridge import Bridge


def _finite_positive(name: str, x: float) -> float:
    if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x) or x <= 0:
        raise InputError(name, x, "a finite number > 0")
    return float(x)


def dynamic_factor(
    l_phi_m: float,
    numerator: float,
    offset: float,
    lower: float,
    upper: float,
    root_offset: float = 0.2,
) -> float:
    """Φ = numerator/(√LΦ − root_offset) + offset, limited to [lower, upper].

    EN 1991-2:2003 6.4.5.2(2), Eqs. (6.4) Φ2 (1.44, 0.82, 1.00…1.67) and (6.5) Φ3 (2.16, 0.73,
    1.00…2.00); design-codes.md §2.3.
    """
    lp = _finite_positive("L_phi_m", l_phi_m)
    if not lower <= upper:
        raise StandardDataError(f"dynamic factor limits: lower {lower} > upper {upper}")
    root = math.sqrt(lp) - root_offset
    if root <= 0:
        raise InputError("L_phi_m", l_phi_m, f"a determinant length > {root_offset**2:g} m")
    return float(min(upper, max(lower, numerator / root + offset)))


def phi2(l_phi_m: float) -> float:
    """Φ2 (carefully maintained track), EN 1991-2 6.4.5.2 Eq. (6.4)."""
    return dynamic_factor(l_phi_m, 1.44, 0.82, 1.00, 1.67)


def phi3(l_phi_m: float) -> float:
    """Φ3 (standard maintenance), EN 1991-2 6.4.5.2 Eq. (6.5)."""
    return dynamic_factor(l_phi_m, 2.16, 0.73, 1.00, 2.00)


def determinant_length_simple_span(span_m: float) -> float:
    """LΦ of a simply supported girder = its span (EN 1991-2 Table 6.2, case 5.1)."""
    return _finite_positive("span_m", span_m)


def frequency_limits_hz(
    span_m: float,
    upper_coefficient: float = 94.76,
    upper_exponent: float = -0.748,
    lower_short_coefficient: float = 80.0,
    lower_long_coefficient: float = 23.58,
    lower_long_exponent: float = -0.592,
    lower_break_m: float = 20.0,
    span_min_m: float = 4.0,
    span_max_m: float = 100.0,
) -> tuple[float, float]:
    """(lower, upper) limits of the first bending frequency n0 [Hz] for span L [m].

    EN 1991-2 6.4.4, Figure 6.10: upper 94.76·L^-0.748; lower 80/L (4 ≤ L ≤ 20 m) and
    23.58·L^-0.592 (20 < L ≤ 100 m). design-codes.md §2.2. Outside [4, 100] m → InputError.
    """
    L = _finite_positive("span_m", span_m)
    if not span_min_m <= L <= span_max_m:
        raise InputError(
            "span_m",
            L,
            f"a span in [{span_min_m:g}, {span_max_m:g}] m (range of EN 1991-2 Figure 6.10)",
        )
    upper = upper_coefficient * L**upper_exponent
    lower = (
        lower_short_coefficient / L
        if lower_break_m >= L
        else lower_long_coefficient * L**lower_long_exponent
    )
    if not (math.isfinite(lower) and math.isfinite(upper) and 0.0 < lower < upper):
        raise StandardDataError(
            f"Figure 6.10 limits at L = {L:g} m are not 0 < lower ({lower:g}) "
            f"< upper ({upper:g}) Hz: check the frequency_limits data"
        )
    return float(lower), float(upper)


def damping_lower_bound(
    span_m: float, base: float, slope_per_m: float, break_span_m: float = 20.0
) -> float:
    """ζ = base + slope·(break − L) for L < break, else base (fractions of critical).

    EN 1991-2 6.4.6.3.1, Table 6.6 (e.g. prestressed concrete: 1.0 % + 0.07 %/m·(20 − L)).
    """
    L = _finite_positive("span_m", span_m)
    return float(base + slope_per_m * (break_span_m - L)) if break_span_m > L else float(base)


#: Table 6.6 rows by ``[bridge] type`` → data-key prefix.
TABLE_6_6_ROWS = {
    "steel": "steel_composite",
    "composite": "steel_composite",
    "prestressed_concrete": "prestressed",
    "reinforced_concrete": "reinforced",
    "filler_beam": "reinforced",
}


def additional_damping(
    span_m: float,
    a1: float = 0.0187,
    a2: float = 0.00064,
    b1: float = 0.0441,
    b2: float = 0.0044,
    b3: float = 0.000255,
    span_limit_m: float = 30.0,
) -> float:
    """Δζ = (a1·L − a2·L²)/(1 − b1·L − b2·L² + b3·L³) in PERCENT, 0 for L ≥ span_limit.

    EN 1991-2 6.4.6.3.1(3), Eq. (6.13) (coefficients M, design-codes.md §2.6). Returns a
    fraction of critical (the percentage / 100).
    """
    L = _finite_positive("span_m", span_m)
    if span_limit_m <= L:
        return 0.0
    den = 1.0 - b1 * L - b2 * L * L + b3 * L**3
    if den <= 0:
        raise StandardDataError(f"Eq. (6.13) denominator {den:g} ≤ 0 at L = {L:g} m")
    return float(max(0.0, (a1 * L - a2 * L * L) / den) / 100.0)


def annex_c_k(speed_m_s: float, l_phi_m: float, n0_hz: float) -> float:
    """K = v/(2·LΦ·n0) (EN 1991-2 Annex C)."""
    return _finite_positive("speed_m_s", speed_m_s) / (
        2.0 * _finite_positive("L_phi_m", l_phi_m) * _finite_positive("n0_hz", n0_hz)
    )


def annex_c_phi1(k: float, k_limit: float = 0.76, cap: float = 1.325) -> float:
    """φ′ = K/(1 − K + K⁴) for K < 0.76, 1.325 otherwise (EN 1991-2 Annex C, Eq. (C.2))."""
    kk = float(k)
    if not math.isfinite(kk) or kk < 0:
        raise InputError("K", k, "a finite number ≥ 0")
    return float(kk / (1.0 - kk + kk**4)) if kk < k_limit else float(cap)


def annex_c_phi2(
    speed_m_s: float,
    l_phi_m: float,
    n0_hz: float,
    alpha_speed_m_s: float = 22.0,
    c1: float = 56.0,
    c2: float = 50.0,
    l1_m: float = 10.0,
    l2_m: float = 20.0,
    ln_m_hz: float = 80.0,
) -> float:
    """φ″ = α/100·[56·e^{−(LΦ/10)²} + 50·(LΦ·n0/80 − 1)·e^{−(LΦ/20)²}] ≥ 0, α = min(v/22, 1).

    EN 1991-2 Annex C, Eq. (C.3) (design-codes.md §2.4).
    """
    v = _finite_positive("speed_m_s", speed_m_s)
    lp = _finite_positive("L_phi_m", l_phi_m)
    n0 = _finite_positive("n0_hz", n0_hz)
    alpha = v / alpha_speed_m_s if v <= alpha_speed_m_s else 1.0
    val = (
        alpha
        / 100.0
        * (
            c1 * math.exp(-((lp / l1_m) ** 2))
            + c2 * (lp * n0 / ln_m_hz - 1.0) * math.exp(-((lp / l2_m) ** 2))
        )
    )
    return float(max(0.0, val))


def _udl_moment(bridge: Bridge, x: float, q: float, lo: float, hi: float) -> float:
    """Midspan-type moment at x under q on [lo, hi] ∩ [0, L] (influence line is piecewise linear)."""
    lo, hi = max(0.0, lo), min(bridge.span_m, hi)
    if hi <= lo:
        return 0.0
    edges = sorted({lo, hi, min(max(x, lo), hi)})
    total = 0.0
    for a0, a1 in zip(edges[:-1], edges[1:]):
        if a1 > a0:  # trapezoid is exact on a linear piece
            m = bridge.influence_moment(x, np.array([a0, a1]))
            total += 0.5 * (a1 - a0) * float(m[0] + m[1])
    return q * total


def load_model_effects(
    bridge: Bridge,
    axle_load_n: float,
    axle_count: int,
    axle_spacing_m: float,
    distributed_n_per_m: float,
    clear_gap_m: float,
    alpha: float = 1.0,
    x_m: float | None = None,
    step_m: float = 0.02,
) -> dict[str, float]:
    """Maximum static deflection [m] and bending moment [N·m] at ``x_m`` (default midspan) under a
    Load-Model-71-type load: ``axle_count`` axles of ``axle_load_n`` at ``axle_spacing_m`` and a
    distributed load on both sides beyond ``clear_gap_m`` from the outer axles, all × ``alpha``.

    EN 1991-2 6.3.2 Figure 6.2 (LM71: 4 × 250 kN at 1.6 m, 80 kN/m, 0.8 m); TB 10621 ZK load
    (4 × 200 kN, 64 kN/m). Exact statics of :class:`~bridgecheck.model.bridge.Bridge`; the axle group is
    moved in ``step_m`` steps over the span (plus the position centred on x) and the distributed load
    fills the rest of the span (on a simple span every position is unfavourable).
    """
    L = bridge.span_m
    x = L / 2.0 if x_m is None else float(x_m)
    n = int(axle_count)
    if n < 1:
        raise StandardDataError(f"load model: axle_count {axle_count} < 1")
    group = (n - 1) * axle_spacing_m
    # The axle group outweighs the distributed load it displaces, so the maximum has the group
    # over x: scan first-axle positions in [x − group − gap, x + gap], plus the kinks (an axle or
    # a load edge at x) and the centred position.
    lo_s, hi_s = x - group - clear_gap_m, x + clear_gap_m
    starts = np.concatenate(
        [
            np.arange(lo_s, hi_s + step_m, step_m),
            x - axle_spacing_m * np.arange(n),
            [lo_s, hi_s, x - group / 2.0],
        ]
    )
    best_d, best_m, best_s = -math.inf, -math.inf, 0.0
    for s in starts:
        pos = s + axle_spacing_m * np.arange(n)
        loads = np.full(n, axle_load_n)
        d = bridge.static_deflection(x, pos, loads)
        m = float(np.dot(bridge.influence_moment(x, pos), loads))
        left_end, right_start = s - clear_gap_m, s + group + clear_gap_m
        d += bridge.static_deflection_udl(x, distributed_n_per_m, -math.inf, left_end)
        d += bridge.static_deflection_udl(x, distributed_n_per_m, right_start, math.inf)
        m += _udl_moment(bridge, x, distributed_n_per_m, -math.inf, left_end)
        m += _udl_moment(bridge, x, distributed_n_per_m, right_start, math.inf)
        if d > best_d:
            best_d, best_s = d, float(s)
        best_m = max(best_m, m)
    return {
        "deflection_m": alpha * best_d,
        "moment_nm": alpha * best_m,
        "first_axle_m": best_s,
        "alpha": alpha,
    }
