"""Passenger comfort from car-body acceleration: b_v (EN 1990 A2.4.4.3) and Sperling's Wz.

Constants live in ``standards/irregularity/comfort.toml`` (:func:`constants`).

**b_v** — the maximum |vertical acceleration| of the car body [EN1990-A2] A2.4.4.3, at the body
centre and above each bogie (``z̈ ± l_c θ̈``). EN 1990 states no filter or band, so bridgecheck
reports two figures: *unfiltered* (the history as integrated) and *low-passed* by a zero-phase
Butterworth filter (``car_body_lowpass``: order 4, 20 Hz, run forward and backward, so the
magnitude response is the square of the order-4 filter's, −6 dB at the cut-off, and peaks are
not shifted in time). The check value is the unfiltered maximum (the conservative reading of a
clause that names no filter); the low-passed one is for comparison with measurements, which
are normally filtered.

**Sperling Wz** — one algorithm, stated: the continuous vertical weighting ``B_v(f)``
[Forstberg2000] applied in the frequency domain to one window of the body acceleration: with
the discrete Fourier transform ``A_k`` of the N samples of the window (the window taken as one
period), ``a_w,rms² = (1/N²) Σ_k B_v(f_k)² |A_k|²`` over all N frequencies ``f_k = k/(NΔt)``
(Parseval; ``B_v(0) = 0``, so the mean drops out) and ``Wz = 4.42 · a_w,rms^0.3``
(``sperling_rms``). The window of a passage is stated by the caller
(:func:`bridgecheck.irregularity.metrics.vehicle_metrics`: from the first axle at the entry
support to the end of the run). The classical per-frequency form
``Wz = 0.896 (a³ F(f)/f)^{1/10}`` (a the peak in cm/s²) and its combination
``(Σ Wz_i¹⁰)^{1/10}`` [Sperling1956] are :func:`sperling_classical` and
:func:`sperling_classical_combined`; over 0.5–20 Hz the two forms agree within the bound
measured in ``tests/irregularity/test_comfort.py`` (docs/validation.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.irregularity.data import load_named

__all__ = [
    "ComfortConstants",
    "constants",
    "lowpass",
    "sperling_classical",
    "sperling_classical_combined",
    "sperling_frequency_factor",
    "sperling_index",
    "sperling_weighting",
]

Array = NDArray[np.float64]
DOCUMENT = "irregularity-comfort"


@dataclass(frozen=True)
class ComfortConstants:
    """The numbers of ``comfort.toml`` in SI (f in Hz; accelerations in m/s² unless stated)."""

    classical_factor: float
    classical_power: float
    classical_exponent: float
    f_min_hz: float
    low_coefficient: float
    break_low_hz: float
    mid_coefficient: float
    break_high_hz: float
    high_value: float
    gain: float
    n1: float
    n2: float
    d1: float
    d2: float
    d3: float
    rms_factor: float
    rms_exponent: float
    lowpass_hz: float
    lowpass_order: int
    data_keys: tuple[str, ...] = ()


def constants() -> ComfortConstants:
    """Read ``standards/irregularity/comfort.toml`` (cached per file content)."""
    d = load_named(DOCUMENT)
    sc, ff, w = "sperling_classical", "sperling_frequency_factor", "sperling_weighting"
    order = d.number("car_body_lowpass", "order", "-")
    if order != int(order) or order < 1:
        raise InputError(f"{d.path}: [car_body_lowpass] order", order, "an integer ≥ 1")
    keys = tuple(v.key for g in d.groups.values() for v in g.values())
    return ComfortConstants(
        classical_factor=d.number(sc, "factor", "-"),
        classical_power=d.number(sc, "amplitude_power", "-"),
        classical_exponent=d.number(sc, "exponent", "-"),
        f_min_hz=d.number(ff, "f_min", "Hz"),
        low_coefficient=d.number(ff, "low_coefficient", "1/Hz2"),
        break_low_hz=d.number(ff, "break_low", "Hz"),
        mid_coefficient=d.number(ff, "mid_coefficient", "Hz2"),
        break_high_hz=d.number(ff, "break_high", "Hz"),
        high_value=d.number(ff, "high_value", "-"),
        gain=d.number(w, "gain", "-"),
        n1=d.number(w, "n1", "1/Hz2"),
        n2=d.number(w, "n2", "1/Hz2"),
        d1=d.number(w, "d1", "1/Hz"),
        d2=d.number(w, "d2", "1/Hz2"),
        d3=d.number(w, "d3", "1/Hz3"),
        rms_factor=d.number("sperling_rms", "factor", "-"),
        rms_exponent=d.number("sperling_rms", "exponent", "-"),
        lowpass_hz=d.number("car_body_lowpass", "cutoff", "Hz"),
        lowpass_order=int(order),
        data_keys=keys,
    )


# ------------------------------------------------------------------------------ Sperling
def sperling_weighting(f_hz: ArrayLike, c: ComfortConstants | None = None) -> Array:
    """``B_v(f) = gain·√((n1 f² + (n2 f²)²) / ((1 − d2 f²)² + (d1 f − d3 f³)²))``
    [Forstberg2000]; f in Hz."""
    k = constants() if c is None else c
    f = np.abs(np.asarray(f_hz, dtype=float))
    f2 = f * f
    num = k.n1 * f2 + (k.n2 * f2) ** 2
    den = (1 - k.d2 * f2) ** 2 + (k.d1 * f - k.d3 * f2 * f) ** 2
    return np.asarray(k.gain * np.sqrt(num / den))


def sperling_frequency_factor(f_hz: ArrayLike, c: ComfortConstants | None = None) -> Array:
    """Sperling's vertical frequency correction F(f) [Sperling1956]: ``low·f²`` from f_min to
    break_low, ``mid/f²`` up to break_high, ``high_value`` beyond; f below f_min is refused."""
    k = constants() if c is None else c
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < k.f_min_hz):
        raise InputError(
            "f_hz", f.tolist(), f"frequencies ≥ {k.f_min_hz:g} Hz (the classical form's range)"
        )
    return np.where(
        f < k.break_low_hz,
        k.low_coefficient * f * f,
        np.where(f < k.break_high_hz, k.mid_coefficient / (f * f), k.high_value),
    )


def sperling_classical(
    peak_m_s2: ArrayLike, f_hz: ArrayLike, c: ComfortConstants | None = None
) -> Array:
    """Wz of single harmonic components: ``factor·(a^power F(f)/f)^exponent`` with the peak
    acceleration ``a`` in cm/s² [Sperling1956]."""
    k = constants() if c is None else c
    a_cm = 100.0 * np.abs(np.asarray(peak_m_s2, dtype=float))  # m/s² → cm/s²
    f = np.asarray(f_hz, dtype=float)
    F = sperling_frequency_factor(f, k)
    return np.asarray(
        k.classical_factor * (a_cm**k.classical_power * F / f) ** k.classical_exponent
    )


def sperling_classical_combined(
    peaks_m_s2: Sequence[float], f_hz: Sequence[float], c: ComfortConstants | None = None
) -> float:
    """Several components: ``(Σ Wz_i^{1/exponent})^{exponent}`` [Sperling1956]."""
    k = constants() if c is None else c
    wz = sperling_classical(peaks_m_s2, f_hz, k)
    p = 1.0 / k.classical_exponent
    return float(np.sum(wz**p) ** (1.0 / p))


def sperling_index(
    acceleration_m_s2: ArrayLike, dt_s: float, c: ComfortConstants | None = None
) -> Array:
    """Wz of one window (module docstring), along axis 0: a (n_t,) history gives a scalar
    array, (n_t, m) gives m values."""
    k = constants() if c is None else c
    a = np.asarray(acceleration_m_s2, dtype=float)
    n = a.shape[0]
    if n < 2 or not (math.isfinite(dt_s) and dt_s > 0):
        raise InputError("acceleration window", f"{n} samples, dt = {dt_s}", "≥ 2 samples, dt > 0")
    spec = np.fft.rfft(a, axis=0)  # the bins 0 … ⌊n/2⌋; the others are their conjugates
    f = np.fft.rfftfreq(n, d=dt_s)
    w2 = sperling_weighting(f, k) ** 2
    w2[1 : (n + 1) // 2] *= 2.0  # the mirrored bins (not 0, not the Nyquist bin of even n)
    w2 = w2.reshape((f.size,) + (1,) * (a.ndim - 1))
    ms = np.sum(w2 * np.abs(spec) ** 2, axis=0) / (n * n)
    return np.asarray(k.rms_factor * np.sqrt(ms) ** k.rms_exponent)


# -------------------------------------------------------------------------------- low-pass
def lowpass(acceleration_m_s2: ArrayLike, dt_s: float, c: ComfortConstants | None = None) -> Array:
    """Zero-phase Butterworth low-pass along axis 0 (``car_body_lowpass``; module docstring;
    :func:`bridgecheck.irregularity.filtering.zero_phase`, the numbers of
    ``scipy.signal.sosfiltfilt``). A sampling too coarse to hold the cut-off (Nyquist ≤
    cut-off) returns the history as is."""
    from bridgecheck.irregularity.filtering import zero_phase

    k = constants() if c is None else c
    a = np.asarray(acceleration_m_s2, dtype=float)
    fs = 1.0 / dt_s
    if k.lowpass_hz >= 0.5 * fs or a.shape[0] < 2:
        return a.copy()
    sos = _butterworth(k.lowpass_order, k.lowpass_hz, fs)
    pad = min(3 * (2 * sos.shape[0] + 1), a.shape[0] - 1)
    return zero_phase(sos, a, pad)


@lru_cache(maxsize=32)
def _butterworth(order: int, cutoff_hz: float, fs_hz: float) -> Array:
    """The low-pass sections, designed once per order, cut-off and sampling (read, not
    changed)."""
    from scipy.signal import butter

    return np.asarray(butter(order, cutoff_hz, btype="low", fs=fs_hz, output="sos"))
