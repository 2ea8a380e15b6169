"""Rail irregularities: profiles, spectra, random samples and the vehicle results on them.

The fixed API (docs/irregularity.md is the user guide; conventions of
:mod:`bridgecheck.solvers.track`: elevation positive upward, x = 0 at the entry support):

- :class:`Profile` — ``Profile(x_m, elevation_m)``, :meth:`Profile.from_csv` (columns
  ``x_m,elevation_mm``), :meth:`Profile.sine`, ``profile.elevation_m(x)`` and
  ``profile.evaluate(x) -> (r, r′, r″)`` (the solvers' ``RailProfile``);
- :class:`Spectrum` — ``Spectrum.preset(name)`` (:func:`preset_names`), ``spectrum.psd(Ω)``
  one-sided in m²/(rad/m), ``spectrum.rms_m(wavelengths_m)``;
- :func:`sample` — ``sample(spectrum, x_from_m, x_to_m, wavelengths_m=(1.0, 120.0), seed=0)``;
- :class:`IrregularitySpec` — the project's ``[irregularity]`` (``project.irregularity``);
- :func:`vehicle_metrics` — b_v, Sperling, ΔP/P and contact loss of one VBI passage;
- :func:`run_samples` — every sample × speed on the bridge and on plain track, through an
  Executor, with :class:`SampleStatistics` (mean, CoV, 95th percentile per speed).

Every number (spectra, Sperling weighting, the b_v low-pass) is read from
``standards/irregularity/``.
"""

from __future__ import annotations

from bridgecheck.irregularity.comfort import (
    lowpass,
    sperling_classical,
    sperling_classical_combined,
    sperling_index,
    sperling_weighting,
)
from bridgecheck.irregularity.metrics import BODY_POINTS, VehicleMetrics, vehicle_metrics
from bridgecheck.irregularity.profile import (
    HarmonicProfile,
    HarmonicSeries,
    Profile,
    as_rail_profile,
)
from bridgecheck.irregularity.safety import ContactLoss, contact_loss, wheel_unloading
from bridgecheck.irregularity.sampling import sample
from bridgecheck.irregularity.spec import IrregularitySpec, settling_time_s
from bridgecheck.irregularity.spectra import Spectrum, check_band, preset_names
from bridgecheck.irregularity.statistics import (
    PERCENTILE,
    QUANTITIES,
    PassageResult,
    SampleStatistics,
    path_range,
    run_passage,
    run_samples,
)

__all__ = [
    "BODY_POINTS",
    "PERCENTILE",
    "QUANTITIES",
    "ContactLoss",
    "HarmonicProfile",
    "HarmonicSeries",
    "IrregularitySpec",
    "PassageResult",
    "Profile",
    "SampleStatistics",
    "Spectrum",
    "VehicleMetrics",
    "as_rail_profile",
    "check_band",
    "contact_loss",
    "lowpass",
    "path_range",
    "preset_names",
    "run_passage",
    "run_samples",
    "sample",
    "settling_time_s",
    "sperling_classical",
    "sperling_classical_combined",
    "sperling_index",
    "sperling_weighting",
    "vehicle_metrics",
    "wheel_unloading",
]
