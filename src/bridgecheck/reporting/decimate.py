"""Min–max decimation of a polyline for a figure: keep what a page column can show, exactly.

A time history of a few thousand samples drawn 150 mm wide puts several samples into every
column the printed line can resolve. :func:`decimate_minmax` splits the x range into ``columns``
equal columns and keeps, in each, the first and the last sample and the samples where y is
smallest and largest (in their original order). The drawn envelope is unchanged: every column's
maximum and minimum are kept exactly (values and positions, never interpolated), the first and
last points are kept, and a column with at most four samples keeps them all. Any non-finite
value (a gap) switches decimation off for that line.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["COLUMNS_PER_INCH", "decimate_minmax", "kept_indices"]

#: Columns per inch of the axes width: 200 (0.127 mm), under half the width of the thinnest
#: figure line (0.6 pt = 0.21 mm), so the printed line covers every dropped sample.
COLUMNS_PER_INCH = 200


def kept_indices(x: ArrayLike, y: ArrayLike, columns: int) -> np.ndarray:
    """Indices (ascending) of the samples :func:`decimate_minmax` keeps; ``x`` non-decreasing."""
    xa = np.asarray(x, dtype=float).ravel()
    ya = np.asarray(y, dtype=float).ravel()
    n = xa.size
    if xa.shape != ya.shape:
        raise ValueError(f"x and y differ in length ({xa.size} and {ya.size})")
    if columns < 1 or n <= 4 * columns or not (np.isfinite(xa).all() and np.isfinite(ya).all()):
        return np.arange(n)
    if np.any(np.diff(xa) < 0):
        raise ValueError("x must be non-decreasing")
    span = xa[-1] - xa[0]
    if span <= 0:
        col = np.zeros(n, dtype=np.int64)
    else:
        col = np.minimum(((xa - xa[0]) / span * columns).astype(np.int64), columns - 1)
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    ends = np.r_[starts[1:], n] - 1
    lo = np.minimum.reduceat(ya, starts)
    hi = np.maximum.reduceat(ya, starts)
    seg = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, n]))
    is_lo = ya == lo[seg]
    is_hi = ya == hi[seg]
    # the first sample of each column that reaches its minimum / maximum
    first_lo = _first_true_per_segment(is_lo, starts, n)
    first_hi = _first_true_per_segment(is_hi, starts, n)
    return np.unique(np.concatenate([starts, ends, first_lo, first_hi]))


def _first_true_per_segment(mask: np.ndarray, starts: np.ndarray, n: int) -> np.ndarray:
    """Index of the first True of ``mask`` in every segment [starts[k], starts[k+1])."""
    idx = np.where(mask, np.arange(n), n)
    return np.minimum.reduceat(idx, starts)


def decimate_minmax(x: ArrayLike, y: ArrayLike, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) keeping per column the first, last, minimum and maximum sample (module docstring).

    Args:
        x: non-decreasing abscissae (time, sorted speeds).
        y: ordinates, as many as ``x``.
        columns: number of equal columns the x range is split into (the drawn width in columns
            of :data:`COLUMNS_PER_INCH`).
    """
    keep = kept_indices(x, y, columns)
    return np.asarray(x, dtype=float).ravel()[keep], np.asarray(y, dtype=float).ravel()[keep]
