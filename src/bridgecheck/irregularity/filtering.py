"""Zero-phase filtering of many histories with second-order sections, compiled.

:func:`zero_phase` is the forward–backward scheme of ``scipy.signal.sosfiltfilt`` with odd
padding, on the columns of a (n_t, m) array: extend each column at both ends by ``pad`` samples
reflected through its end values, run the cascade forward from the steady state of its first
value, backward from the steady state of the last output, and cut the padding off. Each
section is the transposed direct form II,

    y[n] = b0 x[n] + s1,   s1 ← b1 x[n] − a1 y[n] + s2,   s2 ← b2 x[n] − a2 y[n],

with the same operations in the same order as scipy's, so the results are the same numbers
(tested bit for bit against ``sosfiltfilt``); the loop over samples is compiled (numba), where
scipy spends most of an irregular-track passage's low-pass on moving and copying the columns.
Without numba, ``sosfiltfilt`` itself is used.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = ["zero_phase"]

Array = NDArray[np.float64]

try:  # numba is a dependency; scipy's own filter stays usable without it
    import numba

    _HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    _HAVE_NUMBA = False


def _cascade(sos: Array, x: Array, state: Array, backward: bool) -> None:
    """Filter every column of ``x`` (n_t, m) in place through the sections ``sos`` (n_sec, 6),
    starting from ``state`` (n_sec, 2, m), which ends as the final state; ``backward`` runs
    from the last sample to the first. Sample by sample, the columns side by side (independent,
    so the compiler runs them in parallel lanes); in each column the sections one after the
    other, as in the module docstring."""
    n_t = x.shape[0]
    for k in range(n_t):
        n = n_t - 1 - k if backward else k
        for s in range(sos.shape[0]):
            b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
            for i in range(x.shape[1]):
                xn = x[n, i]
                yn = b0 * xn + state[s, 0, i]
                x[n, i] = yn
                state[s, 0, i] = b1 * xn - a1 * yn + state[s, 1, i]
                state[s, 1, i] = b2 * xn - a2 * yn


if _HAVE_NUMBA:
    _cascade = numba.njit(cache=True, nogil=True)(_cascade)


@lru_cache(maxsize=32)
def _steady_state(sos_bytes: bytes, n_sections: int) -> Array:
    """``sosfilt_zi``: the sections' state for a unit step input (cached per filter)."""
    from scipy.signal import sosfilt_zi

    sos = np.frombuffer(sos_bytes, dtype=np.float64).reshape(n_sections, 6)
    return np.asarray(sosfilt_zi(sos))


def zero_phase(sos: Array, a: Array, pad: int) -> Array:
    """Forward–backward ``sos`` filter of the columns of ``a`` (n_t, m), odd padding of
    ``pad`` samples (0 ≤ pad < n_t); the module docstring."""
    sos = np.ascontiguousarray(sos, dtype=np.float64)
    a = np.asarray(a, dtype=np.float64)
    if not _HAVE_NUMBA:  # pragma: no cover
        from scipy.signal import sosfiltfilt

        return np.asarray(sosfiltfilt(sos, a, axis=0, padlen=pad))
    x = a.reshape(a.shape[0], -1)  # (n_t, m): one history per column
    n = x.shape[0]
    work = np.empty((n + 2 * pad, x.shape[1]))  # the padded histories, filtered in place
    work[pad : pad + n] = x
    if pad > 0:
        work[:pad] = 2.0 * x[:1] - x[pad:0:-1]
        work[pad + n :] = 2.0 * x[-1:] - x[-2 : -(pad + 2) : -1]
    zi = _steady_state(sos.tobytes(), sos.shape[0])  # (n_sec, 2)
    _cascade(sos, work, zi[:, :, None] * work[:1, None, :], False)
    _cascade(sos, work, zi[:, :, None] * work[-1:, None, :], True)
    return work[pad : pad + n].reshape(a.shape)
