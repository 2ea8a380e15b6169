"""Resonance and cancellation speeds."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.analysis.resonance import (
    cancellation_speeds_kmh,
    residual_free_vibration_factor,
    resonance_cancellation_ratios,
    resonance_speed_kmh,
    resonance_speed_m_s,
    resonance_speeds_kmh,
    resonance_speeds_m_s,
)
from bridgecheck.errors import InputError


def test_paper_table3_exactly():
    # Paper Table 3, printed to 2 decimals: f = 4.898 Hz, L_V = 26.3 m
    got = np.round(resonance_speeds_kmh(4.898, 26.3, 5), 2)
    np.testing.assert_array_equal(got, [463.74, 231.87, 154.58, 115.94, 92.75])


def test_cancellation_zero_residual():
    # v = 2 f1 L/(2i−1) ↔ K = 1/(2i−1): residual free vibration vanishes (single-load closed form)
    f1, L = 4.898, 32.0
    for i, v in enumerate(cancellation_speeds_kmh(f1, L, 4), start=2):
        K = (v / 3.6) / (2 * f1 * L)
        assert pytest.approx(1 / (2 * i - 1), rel=1e-12) == K
        assert residual_free_vibration_factor(K) == pytest.approx(0.0, abs=1e-12)


def test_residual_values_from_reference():
    # hand values of |2K/(1−K²)·cos(π/(2K))|: K = 0.5 → 4/3, K = 1 → π/2 (the limit)
    assert residual_free_vibration_factor(0.5) == pytest.approx(4 / 3, rel=1e-12)
    assert residual_free_vibration_factor(1.0) == pytest.approx(np.pi / 2, rel=1e-12)
    # continuity through K = 1 (removable singularity)
    assert residual_free_vibration_factor(1.0 + 1e-6) == pytest.approx(np.pi / 2, rel=1e-5)


def test_resonance_disappearance_ratios():
    np.testing.assert_allclose(resonance_cancellation_ratios(3, 1), [1.5, 2.5, 3.5])


@pytest.mark.parametrize("args", [(-1, 26.3), (4.9, 0), (4.9, float("inf"))])
def test_bad_inputs(args):
    with pytest.raises(InputError):
        resonance_speeds_kmh(*args)


@settings(max_examples=200, deadline=None)
@given(
    f=st.floats(min_value=0.1, max_value=100.0),
    lv=st.floats(min_value=1.0, max_value=400.0),
    n=st.integers(min_value=1, max_value=20),
)
def test_one_order_and_all_orders_agree(f, lv, n):
    # the scalar and vector forms are the same eq. (15): bit-identical, and i·V_i = f·L_V
    all_kmh = resonance_speeds_kmh(f, lv, n)
    all_ms = resonance_speeds_m_s(f, lv, n)
    for i in range(1, n + 1):
        assert resonance_speed_kmh(f, lv, i) == all_kmh[i - 1]
        assert resonance_speed_m_s(f, lv, i) == all_ms[i - 1]
        assert i * all_ms[i - 1] == pytest.approx(f * lv, rel=1e-15)
    np.testing.assert_allclose(all_kmh, all_ms * 3.6, rtol=1e-15)  # km/h = 3.6 m/s, exact units


@pytest.mark.parametrize("order", [0, -1, 1.5, 1001])
def test_bad_order(order):
    with pytest.raises(InputError, match="order"):
        resonance_speed_kmh(4.9, 26.3, order)
