"""What a profile holds: its PSD (Welch) and σ over wavelength bands, in the spectra's units.

Both work on the profile resampled on a uniform grid (``Profile.elevation_m`` at spacing
``dx``, by default the finest point spacing, at most λ_min/8) after a linear trend is removed.

- :func:`welch_psd` — one-sided ``S(Ω)`` in m²/(rad/m): scipy's Welch estimate in m²/(1/m) at
  n cycles/m, divided by 2π at Ω = 2πn (the convention of :mod:`.spectra`). Hann segments of
  ``segment_m`` (default a quarter of the length, at most 1024 m) with 50 % overlap.
- :func:`band_rms_m` — σ of the waves with ``λ_min ≤ λ ≤ λ_max``: the periodogram of the whole
  profile under a Hann window, summed over the band's one-sided bins,
  ``σ² = 2 Σ |X_k|² / (N² · mean(w²))`` (the window's power loss restored). A band is only
  meaningful if the profile is several λ_max long and the spacing well below λ_min/2:
  :func:`resolvable` says which bands are.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.irregularity.profile import Profile

__all__ = ["band_rms_m", "resolvable", "uniform", "welch_psd"]

Array = NDArray[np.float64]


def uniform(profile: Profile, dx_m: float | None = None) -> tuple[Array, Array]:
    """The profile at uniform spacing ``dx_m`` (default: the finest point spacing, at most
    λ_min/8), linear trend removed."""
    if dx_m is None:
        dx_m = min(float(np.min(np.diff(profile.x_m))), profile.shortest_wavelength_m / 8)
    n = math.floor((profile.x_max_m - profile.x_min_m) / dx_m) + 1
    x = profile.x_min_m + dx_m * np.arange(n, dtype=np.float64)
    r = profile.elevation_m(x)
    trend = np.polyfit(x - x.mean(), r, 1)
    return x, r - np.polyval(trend, x - x.mean())


def welch_psd(
    profile: Profile, segment_m: float | None = None, dx_m: float | None = None
) -> tuple[Array, Array]:
    """(Ω [rad/m], one-sided S(Ω) [m²/(rad/m)]) of the profile (module docstring)."""
    from scipy.signal import welch

    x, r = uniform(profile, dx_m)
    dx = float(x[1] - x[0])
    length = x[-1] - x[0]
    seg = min(length / 4, 1024.0) if segment_m is None else float(segment_m)
    nper = max(8, min(r.size, round(seg / dx)))
    n_cyc, g = welch(r, fs=1.0 / dx, window="hann", nperseg=nper, detrend="constant")
    keep = n_cyc > 0
    return 2 * math.pi * n_cyc[keep], g[keep] / (2 * math.pi)


def band_rms_m(
    profile: Profile, wavelengths_m: Sequence[float], dx_m: float | None = None
) -> float:
    """σ [m] of the profile's waves in ``[λ_min, λ_max]`` (module docstring)."""
    lo, hi = (float(w) for w in wavelengths_m)
    if not (0 < lo < hi):
        raise InputError("band", list(wavelengths_m), "[λ_min, λ_max] with 0 < λ_min < λ_max")
    x, r = uniform(profile, dx_m)
    dx = float(x[1] - x[0])
    w = np.hanning(r.size)
    spec = np.fft.rfft(r * w)
    n_cyc = np.fft.rfftfreq(r.size, d=dx)
    sel = (n_cyc >= 1.0 / hi) & (n_cyc <= 1.0 / lo) & (n_cyc > 0) & (n_cyc < 0.5 / dx)
    power = 2.0 * np.sum(np.abs(spec[sel]) ** 2) / (r.size**2 * np.mean(w * w))
    return math.sqrt(power)


def resolvable(profile: Profile, wavelengths_m: Sequence[float]) -> tuple[bool, str]:
    """(True, "") when the profile is ≥ 4 λ_max long and its spacing ≤ λ_min/4, else (False,
    why)."""
    lo, hi = (float(w) for w in wavelengths_m)
    length = profile.x_max_m - profile.x_min_m
    spacing = float(np.max(np.diff(profile.x_m)))
    if length < 4 * hi:
        return False, f"profile {length:.0f} m long, shorter than 4 × {hi:g} m"
    if spacing > lo / 4:
        return False, f"point spacing {spacing:g} m, coarser than {lo:g} m / 4"
    return True, ""
