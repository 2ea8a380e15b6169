"""EN 1991-2 §6.4 and Annex C formulas — public, for this pack and for third-party packs.

Two layers, and no number of the standard written here:

- **pure formulas** (:func:`dynamic_factor`, :func:`frequency_limits_hz`,
  :func:`damping_lower_bound`, :func:`additional_damping`, :func:`annex_c_phi1`,
  :func:`annex_c_phi2`, :func:`load_model_effects`, …) take every coefficient as an argument. A
  coefficient left out (``None``) is the value of the built-in ``standards/en1991-2`` file, read
  through :func:`bridgecheck.rules.data.builtin_value`; the base edition, no National Annex.
- **data-driven helpers** (:func:`phi_from`, :func:`frequency_limits_from`,
  :func:`lm71_effects_from`, :func:`annex_c_from`) read the coefficients through a rule's
  :class:`~bridgecheck.rules.context.Params`, so a National Annex overlay applies and the engine
  records every value used (confidence, report appendix). List the matching data keys
  (:data:`PHI_KEYS`, :data:`FREQUENCY_KEYS`, :data:`LM71_KEYS`, :data:`ANNEX_C_KEYS`) in the
  rule's ``@rule(data=...)``.

SI units: metres, hertz, m/s, newtons; damping as a fraction of critical (0.01 = 1 %).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.model.bridge import Bridge
from bridgecheck.packs.en1991_2._keys import DOC, keys
from bridgecheck.rules.data import builtin_value

if TYPE_CHECKING:
    from bridgecheck.rules.context import Params

__all__ = [
    "ANNEX_C_KEYS",
    "DOC",
    "FREQUENCY_KEYS",
    "LM71_KEYS",
    "PHI_KEYS",
    "TABLE_6_6_ROWS",
    "additional_damping",
    "annex_c_from",
    "annex_c_k",
    "annex_c_phi1",
    "annex_c_phi2",
    "damping_lower_bound",
    "determinant_length_simple_span",
    "dynamic_factor",
    "frequency_limits_from",
    "frequency_limits_hz",
    "frequency_span_range_from",
    "lm71_effects_from",
    "load_model_effects",
    "phi2",
    "phi3",
    "phi_from",
]

#: Data keys read by :func:`frequency_limits_from` (Figure 6.10).
#: The names of the Figure 6.10 limits in a ``frequency_limits`` table (UIC 776-2 uses the
#: same form with its own numbers).
FREQUENCY_LIMIT_NAMES = (
    "upper_coefficient",
    "upper_exponent",
    "lower_short_coefficient",
    "lower_long_coefficient",
    "lower_long_exponent",
    "lower_break",
    "span_min",
    "span_max",
)
FREQUENCY_KEYS = keys("frequency_limits", *FREQUENCY_LIMIT_NAMES)
#: Data keys read by :func:`phi_from` (6.4.5.2, Φ2 and Φ3).
PHI_KEYS = keys(
    "dynamic_factor",
    "phi2_numerator",
    "phi2_offset",
    "phi2_min",
    "phi2_max",
    "phi3_numerator",
    "phi3_offset",
    "phi3_min",
    "phi3_max",
    "root_offset",
)
#: Data keys read by :func:`lm71_effects_from` (6.3.2, Load Model 71 and α).
LM71_KEYS = keys(
    "lm71", "axle_load", "axle_count", "axle_spacing", "distributed_load", "clear_gap", "alpha"
)
#: Data keys read by :func:`annex_c_from` (Annex C, φ′ and φ″).
ANNEX_C_KEYS = keys(
    "annex_c",
    "k_limit",
    "phi1_cap",
    "alpha_speed",
    "phi2_c1",
    "phi2_c2",
    "phi2_l1",
    "phi2_l2",
    "phi2_ln",
)

#: Table 6.6 rows by ``[bridge] type`` → data-key prefix of ``[damping]``.
TABLE_6_6_ROWS = {
    "steel": "steel_composite",
    "composite": "steel_composite",
    "prestressed_concrete": "prestressed",
    "reinforced_concrete": "reinforced",
    "filler_beam": "reinforced",
}


def _builtin(name: str, given: float | None) -> float:
    """``given``, or the value ``<group>.<name>`` of the built-in standards/en1991-2 file (SI)."""
    return float(builtin_value(f"{DOC}/{name}").si) if given is None else float(given)


def _finite_positive(name: str, x: float) -> float:
    if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x) or x <= 0:
        raise InputError(name, x, "a finite number > 0")
    return float(x)


# ------------------------------------------------------------------------- dynamic factor Φ
def dynamic_factor(
    l_phi_m: float,
    numerator: float,
    offset: float,
    lower: float,
    upper: float,
    root_offset: float | None = None,
) -> float:
    """Φ = numerator/(√LΦ − root_offset) + offset, limited to [lower, upper].

    EN 1991-2 6.4.5.2(2), Eqs. (6.4) (Φ2) and (6.5) (Φ3) [EN1991-2].
    """
    lp = _finite_positive("L_phi_m", l_phi_m)
    r0 = _builtin("dynamic_factor.root_offset", root_offset)
    if not lower <= upper:
        raise StandardDataError(f"dynamic factor limits: lower {lower} > upper {upper}")
    root = math.sqrt(lp) - r0
    if root <= 0:
        raise InputError("L_phi_m", l_phi_m, f"a determinant length > {r0**2:g} m")
    return float(min(upper, max(lower, numerator / root + offset)))


def _phi_builtin(l_phi_m: float, which: str) -> float:
    g = f"dynamic_factor.{which}"
    return dynamic_factor(
        l_phi_m,
        _builtin(f"{g}_numerator", None),
        _builtin(f"{g}_offset", None),
        _builtin(f"{g}_min", None),
        _builtin(f"{g}_max", None),
    )


def phi2(l_phi_m: float) -> float:
    """Φ2 (carefully maintained track), EN 1991-2 6.4.5.2 Eq. (6.4), built-in coefficients."""
    return _phi_builtin(l_phi_m, "phi2")


def phi3(l_phi_m: float) -> float:
    """Φ3 (standard maintenance), EN 1991-2 6.4.5.2 Eq. (6.5), built-in coefficients."""
    return _phi_builtin(l_phi_m, "phi3")


def determinant_length_simple_span(span_m: float) -> float:
    """LΦ of a simply supported girder = its span (EN 1991-2 Table 6.2, case 5.1)."""
    return _finite_positive("span_m", span_m)


def phi_from(p: Params, l_phi_m: float, maintenance: str) -> tuple[float, str]:
    """(Φ, ``"Φ2"`` | ``"Φ3"``) for the track maintenance, coefficients from the rule's data
    (:data:`PHI_KEYS`): Φ2 for ``"careful"``, Φ3 otherwise (EN 1991-2 6.4.5.2(3): Φ3 when the
    maintenance is not specified)."""
    k = "phi2" if maintenance == "careful" else "phi3"
    val = dynamic_factor(
        l_phi_m,
        p.value(f"dynamic_factor.{k}_numerator"),
        p.value(f"dynamic_factor.{k}_offset"),
        p.value(f"dynamic_factor.{k}_min"),
        p.value(f"dynamic_factor.{k}_max"),
        p.value("dynamic_factor.root_offset"),
    )
    return val, ("Φ2" if k == "phi2" else "Φ3")


# -------------------------------------------------------------------- frequency limits n0
def frequency_limits_hz(
    span_m: float,
    upper_coefficient: float | None = None,
    upper_exponent: float | None = None,
    lower_short_coefficient: float | None = None,
    lower_long_coefficient: float | None = None,
    lower_long_exponent: float | None = None,
    lower_break_m: float | None = None,
    span_min_m: float | None = None,
    span_max_m: float | None = None,
) -> tuple[float, float]:
    """(lower, upper) limits of the first bending frequency n0 [Hz] for span L [m].

    EN 1991-2 6.4.4, Figure 6.10 [EN1991-2]: upper = a·L^b; lower = c/L up to the break span and
    e·L^f beyond it. A span outside [span_min, span_max] → InputError.
    """
    g = "frequency_limits"
    lo_span = _builtin(f"{g}.span_min", span_min_m)
    hi_span = _builtin(f"{g}.span_max", span_max_m)
    L = _finite_positive("span_m", span_m)
    if not lo_span <= L <= hi_span:
        raise InputError(
            "span_m",
            L,
            f"a span in [{lo_span:g}, {hi_span:g}] m (range of EN 1991-2 Figure 6.10)",
        )
    upper = _builtin(f"{g}.upper_coefficient", upper_coefficient) * L ** _builtin(
        f"{g}.upper_exponent", upper_exponent
    )
    if _builtin(f"{g}.lower_break", lower_break_m) >= L:
        lower = _builtin(f"{g}.lower_short_coefficient", lower_short_coefficient) / L
    else:
        lower = _builtin(f"{g}.lower_long_coefficient", lower_long_coefficient) * L ** _builtin(
            f"{g}.lower_long_exponent", lower_long_exponent
        )
    if not (math.isfinite(lower) and math.isfinite(upper) and 0.0 < lower < upper):
        raise StandardDataError(
            f"Figure 6.10 limits at L = {L:g} m are not 0 < lower ({lower:g}) "
            f"< upper ({upper:g}) Hz: check the frequency_limits data"
        )
    return float(lower), float(upper)


def frequency_limits_from(
    p: Params, span_m: float, group: str = "frequency_limits"
) -> tuple[float, float]:
    """:func:`frequency_limits_hz` with the coefficients of ``[<group>]`` in the rule's data
    (:data:`FREQUENCY_KEYS` for EN 1991-2; another pack may use its own document's group)."""
    v = p.value
    return frequency_limits_hz(
        span_m,
        v(f"{group}.upper_coefficient"),
        v(f"{group}.upper_exponent"),
        v(f"{group}.lower_short_coefficient"),
        v(f"{group}.lower_long_coefficient"),
        v(f"{group}.lower_long_exponent"),
        v(f"{group}.lower_break"),
        v(f"{group}.span_min"),
        v(f"{group}.span_max"),
    )


def frequency_span_range_from(p: Params, group: str = "frequency_limits") -> tuple[float, float]:
    """(span_min, span_max) [m] of Figure 6.10 from ``[<group>]`` in the rule's data."""
    return p.value(f"{group}.span_min"), p.value(f"{group}.span_max")


# ------------------------------------------------------------------------------- damping
def damping_lower_bound(
    span_m: float, base: float, slope_per_m: float, break_span_m: float | None = None
) -> float:
    """ζ = base + slope·(break − L) for L < break, else base (fractions of critical).

    EN 1991-2 6.4.6.3.1, Table 6.6 [EN1991-2]; ``base`` and ``slope_per_m`` are the row of the
    bridge type (:data:`TABLE_6_6_ROWS`).
    """
    L = _finite_positive("span_m", span_m)
    brk = _builtin("damping.break_span", break_span_m)
    return float(base + slope_per_m * (brk - L)) if brk > L else float(base)


def additional_damping(
    span_m: float,
    a1: float | None = None,
    a2: float | None = None,
    b1: float | None = None,
    b2: float | None = None,
    b3: float | None = None,
    span_limit_m: float | None = None,
) -> float:
    """Δζ = (a1·L − a2·L²)/(1 − b1·L − b2·L² + b3·L³), 0 for L ≥ span_limit, never negative.

    EN 1991-2 6.4.6.3.1(3), Eq. (6.13) [EN1991-2]; the equation gives a percentage, this returns
    a fraction of critical (the percentage / 100).
    """
    g = "additional_damping"
    L = _finite_positive("span_m", span_m)
    if _builtin(f"{g}.span_limit", span_limit_m) <= L:
        return 0.0
    c1, c2 = _builtin(f"{g}.a1", a1), _builtin(f"{g}.a2", a2)
    d1, d2, d3 = _builtin(f"{g}.b1", b1), _builtin(f"{g}.b2", b2), _builtin(f"{g}.b3", b3)
    den = 1.0 - d1 * L - d2 * L * L + d3 * L**3
    if den <= 0:
        raise StandardDataError(f"Eq. (6.13) denominator {den:g} ≤ 0 at L = {L:g} m")
    return float(max(0.0, (c1 * L - c2 * L * L) / den) / 100.0)


# ------------------------------------------------------------------------------- Annex C
def annex_c_k(speed_m_s: float, l_phi_m: float, n0_hz: float) -> float:
    """K = v/(2·LΦ·n0) (EN 1991-2 Annex C [EN1991-2])."""
    return _finite_positive("speed_m_s", speed_m_s) / (
        2.0 * _finite_positive("L_phi_m", l_phi_m) * _finite_positive("n0_hz", n0_hz)
    )


def annex_c_phi1(k: float, k_limit: float | None = None, cap: float | None = None) -> float:
    """φ′ = K/(1 − K + K⁴) below ``k_limit``, ``cap`` from there on (EN 1991-2 Annex C,
    Eq. (C.2) [EN1991-2])."""
    kk = float(k)
    if not math.isfinite(kk) or kk < 0:
        raise InputError("K", k, "a finite number ≥ 0")
    if kk < _builtin("annex_c.k_limit", k_limit):
        return float(kk / (1.0 - kk + kk**4))
    return _builtin("annex_c.phi1_cap", cap)


def annex_c_phi2(
    speed_m_s: float,
    l_phi_m: float,
    n0_hz: float,
    alpha_speed_m_s: float | None = None,
    c1: float | None = None,
    c2: float | None = None,
    l1_m: float | None = None,
    l2_m: float | None = None,
    ln_m_hz: float | None = None,
) -> float:
    """φ″ = α/100·[c1·e^{−(LΦ/l1)²} + c2·(LΦ·n0/ln − 1)·e^{−(LΦ/l2)²}] ≥ 0 with
    α = min(v/α_speed, 1) (EN 1991-2 Annex C, Eq. (C.3) [EN1991-2])."""
    g = "annex_c"
    v = _finite_positive("speed_m_s", speed_m_s)
    lp = _finite_positive("L_phi_m", l_phi_m)
    n0 = _finite_positive("n0_hz", n0_hz)
    a_speed = _builtin(f"{g}.alpha_speed", alpha_speed_m_s)
    alpha = v / a_speed if v <= a_speed else 1.0
    val = (
        alpha
        / 100.0
        * (
            _builtin(f"{g}.phi2_c1", c1) * math.exp(-((lp / _builtin(f"{g}.phi2_l1", l1_m)) ** 2))
            + _builtin(f"{g}.phi2_c2", c2)
            * (lp * n0 / _builtin(f"{g}.phi2_ln", ln_m_hz) - 1.0)
            * math.exp(-((lp / _builtin(f"{g}.phi2_l2", l2_m)) ** 2))
        )
    )
    return float(max(0.0, val))


def annex_c_from(p: Params, speed_m_s: float, l_phi_m: float, n0_hz: float) -> dict[str, float]:
    """K, φ′ (``"phi1"``) and φ″ (``"phi2"``) of Annex C with the rule's data
    (:data:`ANNEX_C_KEYS`)."""
    v = p.value
    k = annex_c_k(speed_m_s, l_phi_m, n0_hz)
    phi1 = annex_c_phi1(k, v("annex_c.k_limit"), v("annex_c.phi1_cap"))
    phi2_ = annex_c_phi2(
        speed_m_s,
        l_phi_m,
        n0_hz,
        v("annex_c.alpha_speed"),
        v("annex_c.phi2_c1"),
        v("annex_c.phi2_c2"),
        v("annex_c.phi2_l1"),
        v("annex_c.phi2_l2"),
        v("annex_c.phi2_ln"),
    )
    return {"K": k, "phi1": phi1, "phi2": phi2_}


# ------------------------------------------------------------------- static load models
Influence = Callable[[float, NDArray[np.float64]], NDArray[np.float64]]


def _udl_effect(
    influence: Influence, x: float, span_m: float, lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> NDArray[np.float64]:
    """∫ influence(x, a) da over [lo, hi] ∩ [0, L], for arrays of intervals.

    The influence lines of deflection (cubic) and moment (linear) are polynomials on each side
    of x, so 3-point Gauss–Legendre on each side is exact.
    """
    pts, wts = np.polynomial.legendre.leggauss(3)
    lo_c, hi_c = np.clip(lo, 0.0, span_m), np.clip(hi, 0.0, span_m)
    total = np.zeros(np.shape(lo_c))
    for a0, a1 in ((lo_c, np.minimum(hi_c, x)), (np.maximum(lo_c, x), hi_c)):
        w = np.maximum(a1 - a0, 0.0)
        s = 0.5 * w[..., None] * pts + 0.5 * (a0 + a1)[..., None]
        total += 0.5 * w * (influence(x, s) @ wts)
    return total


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

    EN 1991-2 6.3.2 Figure 6.2 (LM71 [EN1991-2]); the same form gives the TB 10621 ZK load
    [TB10621]. Exact statics of :class:`~bridgecheck.model.bridge.Bridge`: the axle group is moved
    in ``step_m`` steps (plus the kinks and the centred position) and the distributed load fills
    the rest of the span (on a simple span every position is unfavourable).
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
    pos = starts[:, None] + axle_spacing_m * np.arange(n)
    left_end, right_start = starts - clear_gap_m, starts + group + clear_gap_m
    far_left, far_right = np.full_like(starts, -1.0), np.full_like(starts, L + 1.0)
    deflection = axle_load_n * bridge.influence_deflection(x, pos).sum(axis=1)
    moment = axle_load_n * bridge.influence_moment(x, pos).sum(axis=1)
    for infl, out in ((bridge.influence_deflection, deflection), (bridge.influence_moment, moment)):
        out += distributed_n_per_m * (
            _udl_effect(infl, x, L, far_left, left_end)
            + _udl_effect(infl, x, L, right_start, far_right)
        )
    k = int(np.argmax(deflection))
    return {
        "deflection_m": alpha * float(deflection[k]),
        "moment_nm": alpha * float(moment.max()),
        "first_axle_m": float(starts[k]),
        "alpha": alpha,
    }


def lm71_effects_from(p: Params, bridge: Bridge) -> dict[str, float]:
    """Midspan deflection and moment under classified LM71 (:data:`LM71_KEYS`, α included)."""
    return load_model_effects(
        bridge,
        p.value("lm71.axle_load"),
        int(p.value("lm71.axle_count")),
        p.value("lm71.axle_spacing"),
        p.value("lm71.distributed_load"),
        p.value("lm71.clear_gap"),
        alpha=p.value("lm71.alpha"),
    )
