"""The compiled zero-phase filter (bridgecheck.irregularity.filtering) against
``scipy.signal.sosfiltfilt``: the same operations in the same order, so the same numbers, bit
for bit, for any shape, padding and Butterworth design; the input is never changed."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import butter, sosfiltfilt

from bridgecheck.irregularity.filtering import zero_phase


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(2, 400),
    m=st.integers(1, 5),
    pad_share=st.floats(0.0, 1.0),
    order=st.integers(1, 6),
    cutoff=st.floats(0.01, 0.45),
    seed=st.integers(0, 2**31 - 1),
)
def test_the_same_numbers_as_sosfiltfilt(n, m, pad_share, order, cutoff, seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, m)) * 10.0 ** rng.uniform(-3, 3)
    sos = butter(order, cutoff, btype="low", fs=1.0, output="sos")
    pad = min(int(pad_share * (n - 1)), n - 1)
    before = a.copy()
    got = zero_phase(sos, a, pad)
    np.testing.assert_array_equal(got, sosfiltfilt(sos, a, axis=0, padlen=pad))
    np.testing.assert_array_equal(a, before)


def test_one_and_three_dimensional_histories_filter_along_the_first_axis():
    rng = np.random.default_rng(3)
    sos = butter(4, 20.0, btype="low", fs=1000.0, output="sos")
    one = rng.standard_normal(300)
    np.testing.assert_array_equal(zero_phase(sos, one, 15), sosfiltfilt(sos, one, padlen=15))
    three = rng.standard_normal((300, 4, 3))
    want = sosfiltfilt(sos, three, axis=0, padlen=15)
    got = zero_phase(sos, three, 15)
    assert got.shape == three.shape
    np.testing.assert_array_equal(got, want)
