"""Min–max decimation of figure polylines (reporting/decimate.py): what a page column shows is kept
exactly.

The invariants are exact (no tolerance): decimation only selects samples, so every column's
maximum and minimum, and the first and last sample, are the original floats; the kept indices are
strictly increasing (the line is drawn in its original order); a line short enough to need no
decimation, or with a gap (NaN), is returned whole.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from bridgecheck.reporting.decimate import decimate_minmax, kept_indices

_FLOATS = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def _lines(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, int]:
    n = draw(st.integers(1, 3000))
    steps = draw(arrays(np.float64, n, elements=st.floats(0.0, 10.0)))
    x = np.cumsum(steps) + draw(st.floats(-100.0, 100.0))
    y = draw(arrays(np.float64, n, elements=_FLOATS))
    columns = draw(st.integers(1, 400))
    return x, y, columns


def _column_of(x: np.ndarray, columns: int) -> np.ndarray:
    span = x[-1] - x[0]
    if span <= 0:
        return np.zeros(x.size, dtype=np.int64)
    return np.minimum(((x - x[0]) / span * columns).astype(np.int64), columns - 1)


@settings(max_examples=150, deadline=None)
@given(_lines())
def test_every_column_keeps_its_extremes_first_and_last(line) -> None:
    """Per column: max and min of the kept samples equal those of all samples (exactly)."""
    x, y, columns = line
    keep = kept_indices(x, y, columns)
    assert np.all(np.diff(keep) > 0)
    assert keep[0] == 0 and keep[-1] == x.size - 1
    col = _column_of(x, columns)
    for c in np.unique(col):
        mine = col == c
        kept = mine[keep]
        assert y[keep][kept].max() == y[mine].max()
        assert y[keep][kept].min() == y[mine].min()
    if x.size > 4 * columns:
        assert keep.size <= 4 * columns
    else:
        assert keep.size == x.size


@settings(max_examples=50, deadline=None)
@given(_lines())
def test_decimated_points_are_original_samples(line) -> None:
    x, y, columns = line
    xd, yd = decimate_minmax(x, y, columns)
    keep = kept_indices(x, y, columns)
    assert np.array_equal(xd, x[keep]) and np.array_equal(yd, y[keep])
    assert yd.max() == y.max() and yd.min() == y.min()


def test_a_long_history_is_reduced_and_keeps_its_peaks() -> None:
    """A 20,000-sample decaying oscillation on 1,000 columns: at most 4,000 points, same peaks."""
    t = np.linspace(0.0, 4.0, 20_001)
    y = np.exp(-0.5 * t) * np.sin(2 * np.pi * 30.0 * t)
    xd, yd = decimate_minmax(t, y, 1000)
    assert xd.size <= 4000
    assert yd.max() == y.max() and yd.min() == y.min()
    assert xd[np.argmax(yd)] == t[np.argmax(y)]


def test_gaps_and_short_lines_are_left_whole() -> None:
    t = np.arange(100.0)
    y = np.sin(t)
    y[50] = np.nan
    assert kept_indices(t, y, 5).size == 100
    assert kept_indices(t[:20], y[:20], 5).size == 20


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="non-decreasing"):
        kept_indices(np.arange(100.0)[::-1], np.zeros(100), 5)
    with pytest.raises(ValueError, match="differ in length"):
        kept_indices(np.arange(10.0), np.zeros(9), 1)
