"""Resonance and cancellation speeds of a simply supported span.

- Resonance (paper eq. (15) [SeedPaper]; EN 1991-2 6.4.6.2(3) [EN1991-2]):
  ``V_res,i = f_n · L_V / i`` with L_V the regular load spacing (car length; D for HSLM-A) and
  i = 1, 2, 3, … This module is the one implementation of eq. (15): the corrected model, the VBI
  cross-check, the check pipeline and the refined speed grids all call
  :func:`resonance_speed_kmh` or :func:`resonance_speeds_kmh`.
- Cancellation: the free vibration left by one load crossing the span (mode 1, undamped) vanishes
  at ``v = 2 f1 L / (2i − 1)``, i = 2, 3, … (K = v/(2 f1 L) = 1/3, 1/5, …). This follows from the
  closed-form single moving-load solution of the simply supported beam (Frýba 1999, ch. 1
  [Fryba1999], the textbook on moving loads) and is checked numerically by the tests.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bridgecheck.model import validate as v
from bridgecheck.units import ms_to_kmh

#: Highest resonance order a caller may ask for (a sanity limit, not a code number).
MAX_ORDER = 1000


def _eq15(frequency_hz: float, spacing_m: float, order: NDArray[np.float64]) -> NDArray[np.float64]:
    """V = f·L_V/i [m/s] (paper eq. (15)); the only place the formula is written."""
    return frequency_hz * spacing_m / order


def _inputs(frequency_hz: float, spacing_m: float) -> tuple[float, float]:
    f = v.positive("frequency_hz", frequency_hz, unit="Hz", maximum=500.0)
    d = v.positive("spacing_m", spacing_m, unit="m", maximum=1000.0)
    return f, d


def resonance_speed_m_s(frequency_hz: float, spacing_m: float, order: int = 1) -> float:
    """V_res,i = f·L_V/i [m/s] for one order i (paper eq. (15))."""
    f, d = _inputs(frequency_hz, spacing_m)
    i = v.integer("order", order, 1, MAX_ORDER)
    return float(_eq15(f, d, np.array(float(i))))


def resonance_speed_kmh(frequency_hz: float, spacing_m: float, order: int = 1) -> float:
    """Same as :func:`resonance_speed_m_s` in km/h."""
    return float(ms_to_kmh(resonance_speed_m_s(frequency_hz, spacing_m, order)))


def resonance_speeds_m_s(
    frequency_hz: float, spacing_m: float, orders: int = 5
) -> NDArray[np.float64]:
    """V_res,i = f·L_V/i [m/s] for i = 1 … orders (paper eq. (15))."""
    f, d = _inputs(frequency_hz, spacing_m)
    n = v.integer("orders", orders, 1, 100)
    return _eq15(f, d, np.arange(1, n + 1, dtype=float))


def resonance_speeds_kmh(
    frequency_hz: float, spacing_m: float, orders: int = 5
) -> NDArray[np.float64]:
    """Same as :func:`resonance_speeds_m_s` in km/h."""
    return np.asarray(ms_to_kmh(resonance_speeds_m_s(frequency_hz, spacing_m, orders)))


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
    return np.asarray(ms_to_kmh(cancellation_speeds_m_s(first_frequency_hz, span_m, orders)))


def residual_free_vibration_factor(k: float) -> float:
    """|2K/(1−K²)·cos(π/(2K))|: free-vibration amplitude after one load crossed the span, relative
    to 2P/(m̄Lω²) (undamped, mode 1; closed form of Frýba 1999 ch. 1 [Fryba1999]). Limit π/2 at
    K = 1."""
    kk = v.positive("K", k)
    if abs(kk - 1.0) < 1e-9:
        return float(np.pi / 2.0)
    return float(abs(2.0 * kk / (1.0 - kk * kk) * np.cos(np.pi / (2.0 * kk))))


def resonance_cancellation_ratios(orders: int = 4, resonance_order: int = 1) -> NDArray[np.float64]:
    """Span/spacing ratios L/d = (2i−1)/(2j) where resonance j is cancelled (the cancellation
    speeds above equal to the resonance speed of order j)."""
    i = np.arange(2, v.integer("orders", orders, 1, 100) + 2, dtype=float)
    j = v.integer("resonance_order", resonance_order, 1, 100)
    return (2.0 * i - 1.0) / (2.0 * j)
