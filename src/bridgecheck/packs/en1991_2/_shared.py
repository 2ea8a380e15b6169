"""Data-driven wrappers of the formulas (read the coefficients through the rule's Params)."""

from __future__ import annotations

from bridgecheck.model.bridge import Bridge
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules.context import Params


def frequency_limits(
    p: Params, span_m: float, group: str = "frequency_limits"
) -> tuple[float, float]:
    v = p.value
    return F.frequency_limits_hz(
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


def frequency_range_m(p: Params, group: str = "frequency_limits") -> tuple[float, float]:
    return p.value(f"{group}.span_min"), p.value(f"{group}.span_max")


def phi(p: Params, l_phi_m: float, maintenance: str) -> tuple[float, str]:
    """(Φ, "Φ2"|"Φ3") for the track maintenance (EN 1991-2 6.4.5.2(3): Φ3 when not specified)."""
    k = "phi2" if maintenance == "careful" else "phi3"
    val = F.dynamic_factor(
        l_phi_m,
        p.value(f"dynamic_factor.{k}_numerator"),
        p.value(f"dynamic_factor.{k}_offset"),
        p.value(f"dynamic_factor.{k}_min"),
        p.value(f"dynamic_factor.{k}_max"),
        p.value("dynamic_factor.root_offset"),
    )
    return val, ("Φ2" if k == "phi2" else "Φ3")


def lm71(p: Params, bridge: Bridge) -> dict[str, float]:
    """Midspan deflection and moment under classified LM71 (α from the data)."""
    return F.load_model_effects(
        bridge,
        p.value("lm71.axle_load"),
        int(p.value("lm71.axle_count")),
        p.value("lm71.axle_spacing"),
        p.value("lm71.distributed_load"),
        p.value("lm71.clear_gap"),
        alpha=p.value("lm71.alpha"),
    )


def annex_c(p: Params, speed_m_s: float, l_phi_m: float, n0_hz: float) -> dict[str, float]:
    v = p.value
    k = F.annex_c_k(speed_m_s, l_phi_m, n0_hz)
    phi1 = F.annex_c_phi1(k, v("annex_c.k_limit"), v("annex_c.phi1_cap"))
    phi2 = F.annex_c_phi2(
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
    return {"K": k, "phi1": phi1, "phi2": phi2}
