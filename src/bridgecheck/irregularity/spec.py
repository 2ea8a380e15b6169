"""What rail a study runs on: a measured profile or samples of a spectrum (``[irregularity]``).

:class:`IrregularitySpec` is the project file's ``[irregularity]`` table, validated
(``project.irregularity``; docs/project-file.md) and usable from Python alike. It turns into
profiles (:meth:`IrregularitySpec.profile_for`) and into the approach each speed needs
(:meth:`IrregularitySpec.approach_for`).

**Approach.** The solvers start every car in the static state of its wheels on the local profile
(:mod:`bridgecheck.solvers.time_stepping`, "Start"); on a rough rail that leaves a transient
whose slowest part is the least damped car-body mode (bounce and pitch, 0.7–1.1 Hz). Its
amplitude decays as ``e^{−t/τ}`` with ``τ = 1/(ζω)`` of that mode (for the CRH3 car of the paper,
bounce at 0.91 Hz with ζ = 0.28: τ = 0.63 s). Unless ``approach_m`` is given, the train starts
``max(30 m, 4 τ v)`` before the entry support at speed v: the transient is down to e⁻⁴ ≈ 2 % of
its start when the first axle reaches the bridge, and every car has run the same time
(:data:`APPROACH_TIME_CONSTANTS`; 30 m is the shortest approach of the open VBI code [TTB-2D]).
Measured against a 12 τ approach (``tests/irregularity/test_statistics.py``): with 3 τ the
maxima of the body acceleration were off by up to 7 %, with 4 τ by at most 0.6 %.
τ comes from the eigenvalues of each car on rigid ground (:func:`settling_time_s`). The
vehicle figures are taken from t = 0 on (:mod:`bridgecheck.irregularity.metrics`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bridgecheck.errors import InputError
from bridgecheck.irregularity.profile import Profile
from bridgecheck.irregularity.sampling import check_seed, sample
from bridgecheck.irregularity.spectra import Spectrum, check_band
from bridgecheck.model.train import Train, Vehicle

__all__ = [
    "APPROACH_TIME_CONSTANTS",
    "DEFAULT_SAMPLES",
    "DEFAULT_WAVELENGTHS_M",
    "MIN_APPROACH_M",
    "IrregularitySpec",
    "settling_time_s",
]

#: Time constants of the slowest car-body mode the approach lasts (e⁻⁴ ≈ 2 % left).
APPROACH_TIME_CONSTANTS = 4.0
#: Shortest automatic approach [m].
MIN_APPROACH_M = 30.0
#: Longest approach accepted [m].
MAX_APPROACH_M = 5000.0
DEFAULT_WAVELENGTHS_M = (1.0, 120.0)
#: Samples of a spectrum by default: the standard error of a mean of maxima with a CoV of
#: about 17 % is then ≈ 4 % (17 %/√20).
DEFAULT_SAMPLES = 20
MAX_SAMPLES = 1000
#: Which speeds ``bridgecheck check`` runs on the rail (``[irregularity] check_speeds``): every VBI
#: cross-check speed, or only V_res,i of each cross-checked resonance order plus the highest
#: cross-check speed; a list of speeds in km/h is the third form.
SPEED_CHOICES: tuple[str, ...] = ("cross_check", "resonances")


def settling_time_s(train: Train) -> float:
    """The longest decay time ``τ = 1/(−Re λ)`` of the cars' modes on rigid ground [s] (the
    6 free DOFs of each distinct car, its damping included)."""
    return max(_car_settling_time_s(v) for v in set(train.vehicles))


@functools.lru_cache(maxsize=64)
def _car_settling_time_s(veh: Vehicle) -> float:
    from bridgecheck.solvers import vbi

    M, C, K = (m[:6, :6] for m in vbi.car_matrices(veh))
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-Minv @ K, -Minv @ C]])
    decay = -np.linalg.eigvals(A).real
    return float(1.0 / decay.min())


@dataclass(frozen=True)
class IrregularitySpec:
    """The rail of a study (module docstring).

    Attributes:
        spectrum: a preset name (:func:`bridgecheck.irregularity.spectra.preset_names`), or
        profile: a measured profile (exactly one of the two).
        wavelengths_m: the band (λ_min, λ_max) sampled from the spectrum [m] (None → 1–120 m);
            with a profile, the band it is taken to hold, or None (not stated).
        samples: samples of the spectrum (≥ 1, default 20); 1 with a profile.
        seed: seed of sample 0; sample i uses seed + i.
        approach_m: track before the entry support [m]; None → ``max(30 m, 4τv)`` per speed.
        origin: where the spec came from (e.g. the profile file), for reports.
        check_speeds: the speeds ``bridgecheck check`` runs on this rail: ``"cross_check"`` (every
            VBI cross-check speed), ``"resonances"`` (V_res,i of each cross-checked order and
            the highest cross-check speed) or a tuple of speeds [km/h] (:data:`SPEED_CHOICES`).
    """

    spectrum: str | None = None
    profile: Profile | None = None
    wavelengths_m: tuple[float, float] | None = None
    samples: int = DEFAULT_SAMPLES
    seed: int = 0
    approach_m: float | None = None
    origin: str = ""
    check_speeds: str | tuple[float, ...] = "cross_check"

    def __post_init__(self) -> None:
        f = "irregularity"
        if (self.spectrum is None) == (self.profile is None):
            raise InputError(
                f, "(both)" if self.spectrum else "(neither)", "either profile or spectrum"
            )
        band: tuple[float, float] | None = None
        if self.spectrum is not None:
            spec = Spectrum.preset(self.spectrum, field_name=f"{f}.spectrum")
            lam = DEFAULT_WAVELENGTHS_M if self.wavelengths_m is None else self.wavelengths_m
            band = check_band(spec, lam, f"{f}.wavelengths_m")
        elif self.wavelengths_m is not None:
            band = _band(self.wavelengths_m, f"{f}.wavelengths_m")
        object.__setattr__(self, "wavelengths_m", band)
        if isinstance(self.samples, bool) or not isinstance(self.samples, int):
            raise InputError(f"{f}.samples", self.samples, f"an integer in [1, {MAX_SAMPLES}]")
        if not 1 <= self.samples <= MAX_SAMPLES:
            raise InputError(f"{f}.samples", self.samples, f"an integer in [1, {MAX_SAMPLES}]")
        check_seed(self.seed, f"{f}.seed")
        if self.approach_m is not None:
            a = self.approach_m
            if not (isinstance(a, (int, float)) and math.isfinite(a) and 0 <= a <= MAX_APPROACH_M):
                raise InputError(f"{f}.approach_m", a, f"a distance in [0, {MAX_APPROACH_M:g}] m")
        _check_speeds(self.check_speeds, f"{f}.check_speeds")

    # ------------------------------------------------------------------ what it gives
    @property
    def n_samples(self) -> int:
        return self.samples if self.spectrum is not None else 1

    @property
    def seeds(self) -> tuple[int | None, ...]:
        if self.spectrum is None:
            return (None,)
        return tuple(self.seed + i for i in range(self.samples))

    def spectrum_preset(self) -> Spectrum | None:
        return None if self.spectrum is None else Spectrum.preset(self.spectrum)

    def profile_for(self, index: int, x_from_m: float, x_to_m: float) -> Profile:
        """Profile ``index`` (0 … n_samples−1) covering at least ``[x_from_m, x_to_m]``."""
        if not 0 <= index < self.n_samples:
            raise InputError("sample index", index, f"0 … {self.n_samples - 1}")
        if self.profile is not None:
            _check_cover(self.profile, x_from_m, x_to_m)
            return self.profile
        assert self.spectrum is not None and self.wavelengths_m is not None
        return sample(self.spectrum, x_from_m, x_to_m, self.wavelengths_m, self.seed + index)

    def approach_for(self, train: Train, speed_m_s: float) -> float:
        """Track before the entry support at ``speed_m_s`` [m] (module docstring)."""
        if self.approach_m is not None:
            return float(self.approach_m)
        if not train.has_vehicle_data:
            return MIN_APPROACH_M
        return max(MIN_APPROACH_M, APPROACH_TIME_CONSTANTS * settling_time_s(train) * speed_m_s)

    def describe(self) -> str:
        band = "" if self.wavelengths_m is None else "{:g}–{:g} m".format(*self.wavelengths_m)
        if self.spectrum is not None:
            return (
                f"{self.samples} sample(s) of {self.spectrum}, {band}, seeds "
                f"{self.seed}…{self.seed + self.samples - 1}"
            )
        assert self.profile is not None
        return f"profile {self.origin or self.profile.label}" + (f" ({band})" if band else "")


def _check_speeds(speeds: object, field_name: str) -> None:
    allowed = " or ".join(f'"{c}"' for c in SPEED_CHOICES) + " or a list of speeds in km/h"
    if isinstance(speeds, str):
        if speeds not in SPEED_CHOICES:
            raise InputError(field_name, speeds, allowed)
        return
    ok = isinstance(speeds, tuple) and len(speeds) > 0
    items: tuple[object, ...] = speeds if isinstance(speeds, tuple) else ()
    ok = ok and all(
        isinstance(s, (int, float)) and not isinstance(s, bool) and math.isfinite(s) and s > 0
        for s in items
    )
    if not ok:
        raise InputError(field_name, speeds, allowed)


def _band(wavelengths_m: Sequence[float], field_name: str) -> tuple[float, float]:
    try:
        lam = tuple(float(x) for x in wavelengths_m)
    except (TypeError, ValueError):
        raise InputError(field_name, wavelengths_m, "two wavelengths [min, max] in m") from None
    if len(lam) != 2 or not all(math.isfinite(x) and x > 0 for x in lam) or lam[0] >= lam[1]:
        raise InputError(field_name, list(wavelengths_m), "two wavelengths [min, max] in m")
    return lam[0], lam[1]


def _check_cover(profile: Profile, x_from_m: float, x_to_m: float) -> None:
    if profile.x_min_m > x_from_m + 1e-9 or profile.x_max_m < x_to_m - 1e-9:
        raise InputError(
            "irregularity.profile",
            f"a profile on [{profile.x_min_m:.6g}, {profile.x_max_m:.6g}] m",
            f"a profile covering the path of the wheels [{x_from_m:.6g}, {x_to_m:.6g}] m",
            "lengthen the profile or give a shorter approach_m",
        )
