"""Random rail profiles from a spectrum: harmonic superposition [Zhang2001].

``r(x) = Σ a_k cos(Ω_k x + φ_k)`` over the band's wavenumbers ``[2π/λ_max, 2π/λ_min]`` cut into
N equal intervals ``ΔΩ`` with midpoints ``Ω_k``; ``a_k = √(2 S(Ω_k) ΔΩ)`` for the one-sided S
(a cosine of amplitude a has mean square a²/2, so Σ a_k²/2 = Σ S ΔΩ → ∫ S dΩ); phases ``φ_k``
uniform on [0, 2π). r′ and r″ come from the series (the profile's tabulation interpolates
their exact values, :mod:`bridgecheck.irregularity.profile`).

- **Period.** The terms are ΔΩ apart, so the sample repeats (with a sign change: the midpoints
  are odd multiples of ΔΩ/2 from Ω_lo + ΔΩ/2) after ``P = 2π/ΔΩ``. bridgecheck fixes
  ``P ≥ 4096 m`` (:data:`PERIOD_M`, doubled until it is at least the sampled range), so the
  same spectrum, band and seed give the same rail at every x whatever range is sampled
  (``sample(..., -300, 400)`` and ``sample(..., -500, 900)`` agree where both exist), and no
  path of a passage sees the profile repeat. N ≈ (Ω_hi − Ω_lo) P/2π (≈ 4060 terms for
  1–120 m).
- **Seed.** The phases are the first N outputs of numpy's PCG64 bit generator seeded with
  ``seed``, turned into [0, 1) as ``(u >> 11)·2⁻⁵³``: the raw PCG64 stream is fixed by its
  algorithm (numpy keeps it stable across versions and platforms), and no platform-dependent
  call is made. Sample i of a project with seed s uses seed s + i.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bridgecheck.errors import InputError
from bridgecheck.irregularity.profile import HarmonicProfile, HarmonicSeries
from bridgecheck.irregularity.spectra import Spectrum, check_band

__all__ = ["MAX_SEED", "PERIOD_M", "phases", "sample", "series"]

#: Shortest period of a sample [m] (doubled while shorter than the sampled range).
PERIOD_M = 4096.0
#: Largest seed accepted (PCG64 takes any non-negative integer; this keeps seeds printable).
MAX_SEED = 2**63 - 1


def phases(seed: int, n: int) -> np.ndarray:
    """``n`` phases uniform on [0, 2π) from PCG64(seed) (module docstring)."""
    raw = np.random.PCG64(seed).random_raw(n)
    u = (np.asarray(raw, dtype=np.uint64) >> np.uint64(11)).astype(np.float64) * 2.0**-53
    return np.asarray(2 * math.pi * u)


def check_seed(seed: object, field_name: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InputError(field_name, seed, f"an integer in [0, {MAX_SEED}]")
    s = int(seed)
    if not 0 <= s <= MAX_SEED:
        raise InputError(field_name, seed, f"an integer in [0, {MAX_SEED}]")
    return s


def period_for(length_m: float) -> float:
    """:data:`PERIOD_M`, doubled until it is at least ``length_m``."""
    p = PERIOD_M
    while p < length_m:
        p *= 2
    return p


def series(
    spectrum: Spectrum,
    wavelengths_m: Sequence[float],
    seed: int,
    period_m: float = PERIOD_M,
    field_name: str = "wavelengths_m",
) -> HarmonicSeries:
    """The harmonic series of one sample (module docstring): N midpoints, ``√(2 S ΔΩ)``."""
    lam = check_band(spectrum, wavelengths_m, field_name)
    lo, hi = 2 * math.pi / lam[1], 2 * math.pi / lam[0]
    n = math.ceil((hi - lo) * period_m / (2 * math.pi) - 1e-9)
    d_om = (hi - lo) / n
    om = lo + (np.arange(n, dtype=np.float64) + 0.5) * d_om
    amp = np.sqrt(2.0 * spectrum.psd(om) * d_om)
    return HarmonicSeries(om, amp, phases(seed, n))


def sample(
    spectrum: Spectrum | str,
    x_from_m: float,
    x_to_m: float,
    wavelengths_m: Sequence[float] = (1.0, 120.0),
    seed: int = 0,
) -> HarmonicProfile:
    """A random profile of ``spectrum`` (a :class:`Spectrum` or a preset name) on
    ``[x_from_m, x_to_m]``, waves of ``wavelengths_m`` = (λ_min, λ_max) only, reproducible for
    ``seed`` (module docstring). Its ``info`` records spectrum, band, seed, terms, period and
    the target σ (``spectrum.rms_m(wavelengths_m)``)."""
    spec = Spectrum.preset(spectrum) if isinstance(spectrum, str) else spectrum
    s = check_seed(seed)
    lo, hi = float(x_from_m), float(x_to_m)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("x_from_m, x_to_m", [x_from_m, x_to_m], "finite, from < to (m)")
    ser = series(spec, wavelengths_m, s, period_for(hi - lo))
    lam = check_band(spec, wavelengths_m)
    info = {
        "spectrum": spec.name,
        "wavelengths_m": lam,
        "seed": s,
        "n_terms": ser.n_terms,
        "period_m": 2 * math.pi / float(ser.wavenumbers_rad_m[1] - ser.wavenumbers_rad_m[0]),
        "target_rms_m": spec.rms_m(lam),
    }
    label = f"{spec.name}, {lam[0]:g}–{lam[1]:g} m, seed {s}"
    return HarmonicProfile(ser, lo, hi, label=label, info=info)
