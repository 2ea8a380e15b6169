"""Hypothesis strategies for property-testing workflows built on bridgecheck.

    from hypothesis import given
    from bridgecheck.testing.strategies import bridges, trains, speeds_m_s

    @given(bridges(), trains(), speeds_m_s())
    def test_my_check(bridge, train, speed): ...

Ranges are physically sensible for simply supported railway bridges and kept small (few modes,
few axles) so that each example solves in milliseconds. Requires the ``hypothesis`` package
(``pip install bridgecheck[test]``).
"""

from __future__ import annotations

import math

try:
    from hypothesis import strategies as st
except ModuleNotFoundError as exc:  # pragma: no cover - depends on the environment
    raise ModuleNotFoundError(
        "bridgecheck.testing.strategies needs the 'hypothesis' package "
        "(pip install bridgecheck[test])",
        name=exc.name,
    ) from None

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train

__all__ = ["bridges", "speeds_kmh", "speeds_m_s", "trains"]


@st.composite
def bridges(
    draw: st.DrawFn,
    *,
    min_span_m: float = 8.0,
    max_span_m: float = 50.0,
    max_modes: int = 4,
    damping: tuple[float, float] = (0.0, 0.05),
) -> Bridge:
    """Simply supported bridges: span 8–50 m, f1 from the EN 1991-2 Fig. 6.10 band
    (roughly 80/L … 94.76·L^−0.748 Hz, clipped to 1.5–30 Hz), 5–40 t/m, ζ 0–5 %, 1–4 modes."""
    span = draw(st.floats(min_span_m, max_span_m, allow_nan=False, allow_infinity=False))
    lo = max(1.5, 80.0 / span if span <= 20.0 else 23.58 * span**-0.592)
    hi = max(min(30.0, 94.76 * span**-0.748), 1.1 * lo)
    f1 = draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))
    mass = draw(st.floats(5_000.0, 40_000.0, allow_nan=False, allow_infinity=False))
    zeta = draw(st.floats(damping[0], damping[1], allow_nan=False, allow_infinity=False))
    n_modes = draw(st.integers(1, max_modes))
    ei = mass * (2 * math.pi * f1) ** 2 * (span / math.pi) ** 4
    return Bridge(
        span_m=span,
        ei_nm2=ei,
        mass_kg_per_m=mass,
        damping_ratio=zeta,
        n_modes=n_modes,
        name="hypothesis bridge",
    )


@st.composite
def trains(
    draw: st.DrawFn, *, max_axles: int = 8, min_gap_m: float = 1.5, max_gap_m: float = 25.0
) -> Train:
    """Axle trains: 1–8 axles, gaps 1.5–25 m, axle loads 50–250 kN."""
    n = draw(st.integers(1, max_axles))
    gaps = draw(
        st.lists(
            st.floats(min_gap_m, max_gap_m, allow_nan=False, allow_infinity=False),
            min_size=n - 1,
            max_size=n - 1,
        )
    )
    loads = draw(
        st.lists(
            st.floats(50e3, 250e3, allow_nan=False, allow_infinity=False), min_size=n, max_size=n
        )
    )
    pos = [0.0]
    for g in gaps:
        pos.append(pos[-1] + g)
    return Train.from_axles("hypothesis train", pos, loads)


def speeds_m_s(min_m_s: float = 10.0, max_m_s: float = 120.0) -> st.SearchStrategy[float]:
    """Train speeds 10–120 m/s (36–432 km/h)."""
    return st.floats(min_m_s, max_m_s, allow_nan=False, allow_infinity=False)


def speeds_kmh(min_kmh: float = 36.0, max_kmh: float = 432.0) -> st.SearchStrategy[float]:
    """Train speeds in km/h."""
    return st.floats(min_kmh, max_kmh, allow_nan=False, allow_infinity=False)
