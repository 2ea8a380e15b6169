"""The rail as the solvers see it: the :class:`RailProfile` protocol (rail irregularities).

Conventions (fixed: other code and tests depend on them):

- elevation ``r(x)`` of the rail, **positive upward** [m]; ``x`` along the track with
  ``x = 0`` at the bridge's entry support (negative x is the approach);
- ``evaluate(x_m)`` returns ``(r, r′, r″)`` as arrays of the shape of ``x_m`` (r′ in m/m,
  r″ in 1/m); a wheelset rigidly on the rail feels ``m_w v² r″``, so r″ must be right (no
  linear interpolation);
- ``x_min_m``, ``x_max_m``: the range where the profile is defined; a passage whose wheels
  leave it is refused with an :class:`~bridgecheck.errors.InputError` naming
  ``settings.irregularity`` (:func:`check_coverage`);
- optional ``shortest_wavelength_m``: when a profile has it, the automatic time step also
  resolves the excitation frequency ``v / shortest_wavelength_m`` (20 steps per period).

The core convention is downward-positive displacement, so the wheel displacement is
``z = w(x) − r(x)`` and the contact condition brings ``−v r′`` into ż and ``−v² r″`` into z̈
(:mod:`bridgecheck.solvers.time_stepping`). Moving loads do not feel the rail.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError

__all__ = ["RailProfile", "check_coverage", "check_irregularity", "profile_frequency_hz"]


@runtime_checkable
class RailProfile(Protocol):
    """A rail elevation profile (module docstring for the conventions)."""

    x_min_m: float
    x_max_m: float

    def evaluate(
        self, x_m: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(r, r′, r″)`` at ``x_m`` (elevation positive upward [m], slope, curvature [1/m])."""
        ...


def check_irregularity(value: object) -> RailProfile | None:
    """``settings.irregularity``: None or a :class:`RailProfile` with a finite range."""
    if value is None:
        return None
    if not isinstance(value, RailProfile):
        raise InputError(
            "settings.irregularity",
            type(value).__name__,
            "None or a rail profile with evaluate(x) -> (r, r', r'') and x_min_m, x_max_m",
        )
    lo, hi = float(value.x_min_m), float(value.x_max_m)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(
            "settings.irregularity", f"[{lo}, {hi}] m", "a profile range x_min_m < x_max_m"
        )
    return value


def check_coverage(profile: RailProfile, x_from_m: float, x_to_m: float) -> None:
    """InputError unless the profile is defined over the wheels' path [x_from, x_to]."""
    lo, hi = float(profile.x_min_m), float(profile.x_max_m)
    if lo > x_from_m + 1e-9 or hi < x_to_m - 1e-9:
        raise InputError(
            "settings.irregularity",
            f"a profile on [{lo:.6g}, {hi:.6g}] m",
            f"a profile covering the wheels' path [{x_from_m:.6g}, {x_to_m:.6g}] m",
            "lengthen the profile, or shorten approach_m / free_vibration_s",
        )


def profile_frequency_hz(profile: RailProfile | None, speed_m_s: float) -> float:
    """Excitation frequency ``v / shortest_wavelength_m`` when the profile states it, else 0."""
    if profile is None:
        return 0.0
    lam = getattr(profile, "shortest_wavelength_m", None)
    if lam is None or not (isinstance(lam, (int, float)) and lam > 0):
        return 0.0
    return float(speed_m_s) / float(lam)
