"""Sperling's ride index (classical and continuous forms) and the car-body low-pass."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.irregularity.comfort import (
    constants,
    lowpass,
    sperling_classical,
    sperling_classical_combined,
    sperling_index,
    sperling_weighting,
)

DT = 1e-3


def _sine(f_hz: float, peak: float, periods: int = 40) -> np.ndarray:
    """A whole number of periods sampled at 1 ms (n·Δt = periods/f exactly when 1/f is a
    multiple of Δt: the frequencies below are)."""
    n = round(periods / f_hz / DT)
    return peak * np.sin(2 * math.pi * f_hz * DT * np.arange(n))


def test_classical_index_by_hand():
    """a = 0.5 m/s² = 50 cm/s²: f = 1 Hz, F = 0.325: 0.896·(50³·0.325/1)^0.1 = 0.896·40625^0.1
    = 2.58933; f = 8 Hz, F = 400/8² = 6.25: 0.896·97656.25^0.1 = 2.82669; f = 25 Hz, F = 1:
    0.896·5000^0.1 = 2.09993 (evaluated with a calculator)."""
    got = sperling_classical(0.5, [1.0, 8.0, 25.0])
    np.testing.assert_allclose(got, [2.58933, 2.82669, 2.09993], rtol=5e-6)


def test_classical_index_is_the_gb_form():
    """GB 5599 writes W = 7.08 (A³F/f)^0.1 with A in g: 0.896 · 981^0.3 = 7.0766, so the two
    agree within 0.06 % (7.08 is 7.0766 rounded up: 4.8e-4)."""
    a, f = 0.7, 3.0
    F = 0.325 * f * f
    gb = 7.08 * ((a / 9.81) ** 3 * F / f) ** 0.1
    assert float(sperling_classical(a, f)) == pytest.approx(gb, rel=6e-4)


@pytest.mark.parametrize("f_hz", [0.5, 1.0, 2.0, 4.0, 5.0, 8.0, 10.0, 20.0])
def test_continuous_index_of_a_sine_is_its_closed_form(f_hz):
    """A sine of peak A over whole periods: the discrete Fourier transform puts all of it in
    one bin, so the algorithm gives 4.42·(B_v(f)·A/√2)^0.3 to round-off (1e-12)."""
    a = _sine(f_hz, 0.4)
    expected = 4.42 * (float(sperling_weighting(f_hz)) * 0.4 / math.sqrt(2)) ** 0.3
    assert float(sperling_index(a, DT)) == pytest.approx(expected, rel=1e-12)


def test_continuous_and_classical_forms_agree():
    """The two forms for single sines (peak 0.5 m/s²): within 3.5 % over 0.5–10 Hz and 5.5 %
    over 0.5–20 Hz (measured 3.4 % at 0.5 Hz and 5.1 % at 20 Hz; B_v is a smooth fit of
    Sperling's piecewise F(f)), and for the sum of a 1 Hz and an 8 Hz sine within 5 %
    (classical combination (Σ Wz¹⁰)^0.1)."""
    f = np.linspace(0.5, 20.0, 391)
    cont = 4.42 * (sperling_weighting(f) * 0.5 / math.sqrt(2)) ** 0.3
    dev = np.abs(cont / sperling_classical(0.5, f) - 1)
    assert dev[f <= 10].max() < 0.035 and dev.max() < 0.055
    two = _sine(1.0, 0.5, 8) + _sine(8.0, 0.5, 64)
    combined = sperling_classical_combined([0.5, 0.5], [1.0, 8.0])
    assert float(sperling_index(two, DT)) == pytest.approx(combined, rel=0.05)


def test_weighting_shape():
    """B_v(0) = 0 (a constant acceleration is not felt), a peak near 5–6 Hz, falling beyond."""
    assert float(sperling_weighting(0.0)) == 0.0
    f = np.linspace(0.1, 30.0, 3000)
    b = sperling_weighting(f)
    assert 4.0 < f[np.argmax(b)] < 7.0 and b[-1] < 0.5 * b.max()


@settings(max_examples=40, deadline=None)
@given(scale=st.floats(0.01, 100.0), f=st.sampled_from([1.0, 2.0, 5.0, 10.0]))
def test_index_scales_with_the_power_0_3(scale, f):
    """Wz(c·a) = c^0.3 Wz(a) (both forms) and Wz is independent of the sign of a."""
    a = _sine(f, 0.3, 8)
    w0 = float(sperling_index(a, DT))
    assert float(sperling_index(scale * a, DT)) == pytest.approx(scale**0.3 * w0, rel=1e-10)
    assert float(sperling_index(-a, DT)) == pytest.approx(w0, rel=1e-12)
    c0 = float(sperling_classical(0.3, f))
    assert float(sperling_classical(0.3 * scale, f)) == pytest.approx(scale**0.3 * c0, rel=1e-10)


def test_classical_form_refuses_frequencies_below_its_range():
    with pytest.raises(InputError, match=r"0\.5 Hz"):
        sperling_classical(0.5, 0.3)


@pytest.mark.parametrize(
    "f_hz, gain, tol",
    [(5.0, 1.0, 1e-4), (10.0, 0.99611, 1e-3), (20.0, 0.5, 2e-3), (40.0, 0.00389, 0.15)],
)
def test_lowpass_is_the_squared_order_4_butterworth(f_hz, gain, tol):
    """Forward–backward order-4 Butterworth at 20 Hz: the amplitude gain is
    1/(1 + (f/20)⁸) (−6 dB at 20 Hz); measured on sines away from the ends. Tolerances:
    1e-4 and 1e-3 in the pass band, 2e-3 at the cut-off; 15 % relative at 40 Hz, where the
    digital filter (bilinear transform) departs from the analog formula."""
    a = _sine(f_hz, 1.0, 200)
    y = lowpass(a, DT)
    mid = slice(a.size // 4, 3 * a.size // 4)
    peak = float(np.abs(y[mid]).max())
    if tol < 0.1:
        assert peak == pytest.approx(gain, abs=tol)
    else:
        assert peak == pytest.approx(gain, rel=tol)
    assert constants().lowpass_hz == 20.0 and constants().lowpass_order == 4


def test_lowpass_keeps_the_time_of_a_peak():
    """Zero phase: the crest of a smooth pulse (0.1 s wide, content below 10 Hz) stays at the
    same sample (±1) and keeps its height within 1e-3."""
    t = DT * np.arange(4000)
    a = np.exp(-(((t - 2.0) / 0.1) ** 2))
    y = lowpass(a, DT)
    assert abs(int(np.argmax(y)) - int(np.argmax(a))) <= 1
    assert float(y.max()) == pytest.approx(1.0, abs=1e-3)


def test_lowpass_of_a_coarse_history_is_the_history():
    a = np.sin(np.arange(100.0))
    np.testing.assert_array_equal(lowpass(a, 0.05), a)  # Nyquist 10 Hz < 20 Hz
