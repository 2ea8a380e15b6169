"""Resonance and cancellation speeds of a simply supported span.

- Resonance (paper eq. (15); EN 1991-2 6.4.6.2(3)): ``V_res,i = f_n · L_V / i`` with L_V the
  regular load spacing (car length; D for HSLM-A) and i = 1, 2, 3, …
- Cancellation (design-codes.md §5.2, derived there and checked numerically): the free vibration
  left by one load crossing the span vanishes at ``v = 2 f1 L / (2i − 1)``, i = 2, 3, …
  (K = v/(2 f1 L) = 1/3, 1/5, …).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bridgecheck.model import validate as v
from bridgecheck.units import KMH_PER_MS


def resonance_speeds_m_s(
    frequency_hz: float, spacing_m: float, orders: int = 5
) -> NDArray[np.float64]:
    """V_res,i = f·L_V/i [m/s] for i = 1 … orders (paper eq. (15))."""
    f = v.positive("frequency_hz", frequency_hz, unit="Hz", maximum=500.0)
    d = v.positive("spacing_m", spacing_m, unit="m", maximum=1000.0)
    n = v.integer("orders", orders, 1, 100)
    return f * d / np.arange(1, n + 1, dtype=float)


def resonance_speeds_kmh(
    frequency_hz: float, spacing_m: float, orders: int = 5
) -> NDArray[np.float64]:
    """Same as :func:`resonance_speeds_m_s` in km/h (V = 3.6·f·L_V/i)."""
    return resonance_speeds_m_s(frequency_hz, spacing_m, orders) * KMH_PER_MS


def cancellation_speeds_m_s(
    first_frequency_hz: float, span_m: float, orders: int = 4
) -> NDArray[np.float64]:
    """Single-load cancellation speeds v = 2·f1·L/(2i − 1), i = 2 … orders+1 [m/s]."""
    f = v.positive("first_frequency_hz", first_frequency_hz, unit="Hz", maximum=500.0)
    L = v.positive("span_m", span_m, unit="m", maximum=1000.0)
    n = v.integer("orders", orders, 1, 100)
    i = np.arange(2, n + 2, dtype=float)
    return 2.0 * f * L / (2.0 * i - 1.0)


def cancellation_speeds_kmh(
    first_frequency_hz: float, span_m: float, orders: int = 4
) -> NDArray[np.float64]:
    """Same as :func:`cancellation_speeds_m_s` in km/h."""
    return cancellation_speeds_m_s(first_frequency_hz, span_m, orders) * KMH_PER_MS


def residual_free_vibration_factor(k: float) -> float:
    """|2K/(1−K²)·cos(π/(2K))|: free-vibration amplitude after one load crossed the span, relative
    to 2P/(m̄Lω²) (undamped, mode 1; design-codes.md §5.2). Limit π/2 at K = 1."""
    kk = v.positive("K", k)
    if abs(kk - 1.0) < 1e-9:
        return float(np.pi / 2.0)
    return float(abs(2.0 * kk / (1.0 - kk * kk) * np.cos(np.pi / (2.0 * kk))))


def resonance_cancellation_ratios(orders: int = 4, resonance_order: int = 1) -> NDArray[np.float64]:
    """Span/spacing ratios L/d = (2i−1)/(2j) where resonance j is cancelled (design-codes.md §5.2)."""
    i = np.arange(2, v.integer("orders", orders, 1, 100) + 2, dtype=float)
    j = v.integer("resonance_order", resonance_order, 1, 100)
    return (2.0 * i - 1.0) / (2.0 * j)
