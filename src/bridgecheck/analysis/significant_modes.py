"""Which modes of a bridge of several spans give resonance speeds that count.

On one simply supported span the first mode governs and its resonance speeds
``V_i = f1·L_V/i`` (paper eq. (15); EN 1991-2 6.4.6.2(3) [EN1991-2]) are the only ones the
corrected moving-load model and the VBI cross-check need. On a continuous girder or a viaduct of
unequal spans several modes can resonate with a train: on 40+56+40 m the first mode is the
centre span's and the next two are the side spans'. Each mode n resonates at
``V_{n,i} = f_n·L_V/i``.

A mode counts ("significant") when

1. its frequency is not above the deck-acceleration cut-off (EN 1990 A2.4.4.2.1(4)P
   [EN1990-A2]: the modes the deck checks keep), and
2. its static participation ``s_n = max_x φ_n(x)² / ω_n²`` (mass-normalised shapes: the
   largest deflection a unit load standing anywhere on the girder produces in mode n, at the
   point where it is largest) is at least :data:`PARTICIPATION_SHARE` of the largest ``s_n``.

Resonant amplification multiplies a mode's static response by roughly the same factor whatever
the mode (≈ 1/(2ζ) per train period), so a mode whose static share is small stays small at its
resonance; 10 % keeps on one span only mode 1 (``s_2/s_1 = 1/16``), today's model, and on
40+56+40 m the three modes of the first family (centre span, side spans in and out of phase).
Modes of equal frequency (identical decks of a viaduct) give one resonance speed.

:data:`PARTICIPATION_SHARE` is a numerical choice of bridgecheck, not a code value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bridgecheck.model.bridge import Bridge

__all__ = ["PARTICIPATION_SHARE", "SignificantMode", "significant_modes"]

#: Smallest static participation, relative to the largest mode's, of a mode that counts.
PARTICIPATION_SHARE = 0.10
#: Frequencies closer than this (relative) are one resonance (identical decks).
_SAME_FREQUENCY = 1e-6
#: Sampling points per span for max φ² (the shapes are smooth; the max is the peak).
_POINTS_PER_SPAN = 200


@dataclass(frozen=True)
class SignificantMode:
    """One mode that counts: number (1 = lowest), frequency [Hz], the span (1-based) whose
    displacement dominates, and its static participation relative to the largest."""

    mode: int
    frequency_hz: float
    span: int
    participation: float


def significant_modes(
    bridge: Bridge, cutoff_hz: float | None = None
) -> tuple[SignificantMode, ...]:
    """The significant modes of ``bridge`` (module docstring), ascending in frequency.

    One span: ``(mode 1,)`` exactly (the corrected model and the cross-check of one span are
    unchanged). ``cutoff_hz`` None → :meth:`Bridge.acceleration_cutoff_hz`.
    """
    f1 = bridge.first_frequency_hz
    if bridge.is_single_span:
        return (SignificantMode(1, f1, 1, 1.0),)
    cut = bridge.acceleration_cutoff_hz() if cutoff_hz is None else float(cutoff_hz)
    n = max(1, min(bridge.modes_below(cut), bridge.n_modes_total))
    md = bridge.modes(n)
    edges = bridge.support_x_m
    u = (np.arange(_POINTS_PER_SPAN) + 0.5) / _POINTS_PER_SPAN
    x = np.concatenate([edges[k] + u * L for k, L in enumerate(bridge.spans)])
    phi = md.shape(x)  # (n_x, n) mass-normalised
    peak2 = np.max(phi**2, axis=0)
    s = peak2 / md.omega[:n] ** 2
    rel = s / s.max()
    span_of = bridge.span_index(x[np.argmax(np.abs(phi), axis=0)])
    out: list[SignificantMode] = []
    for k in range(n):
        f = float(md.omega[k] / (2.0 * np.pi))
        if rel[k] < PARTICIPATION_SHARE or f > cut * (1.0 + 1e-12):
            continue
        if out and abs(f - out[-1].frequency_hz) <= _SAME_FREQUENCY * f:
            continue
        out.append(SignificantMode(k + 1, f, int(span_of[k]) + 1, float(rel[k])))
    return tuple(out)
