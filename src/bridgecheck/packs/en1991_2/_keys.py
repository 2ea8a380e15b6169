"""Data keys of standards/en1991-2/2003+AC-2010.toml used by the rules."""

DOC = "en1991-2"
DOCUMENT = "EN 1991-2"
EDITION = "2003+AC:2010"


def keys(group: str, *names: str) -> tuple[str, ...]:
    return tuple(f"{DOC}/{group}.{n}" for n in names)


FREQ = keys(
    "frequency_limits",
    "upper_coefficient",
    "upper_exponent",
    "lower_short_coefficient",
    "lower_long_coefficient",
    "lower_long_exponent",
    "lower_break",
    "span_min",
    "span_max",
)
PHI = keys(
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
LM71 = keys(
    "lm71", "axle_load", "axle_count", "axle_spacing", "distributed_load", "clear_gap", "alpha"
)
ANNEX_C = keys(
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
