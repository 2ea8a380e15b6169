"""The vehicle results of one passage: b_v, Sperling, ΔP/P and contact loss per car and wheel.

:func:`vehicle_metrics` reads a :class:`~bridgecheck.solvers.base.Response` of the VBI model
(on a bridge, or on plain track from ``run_on_track``) with its histories kept. The window is
``t_from_s ≤ t ≤ t_to_s``, by default from t = 0 — the first axle on the entry support; before
it the train runs on the approach, where the start on the profile leaves a transient — to the
end of the run. Every car is evaluated at three points of its body: above the front bogie
(``z̈ + l_c θ̈``), the centre (``z̈``) and above the rear bogie (``z̈ − l_c θ̈``), l_c half the
bogie spacing (:mod:`bridgecheck.solvers.vbi`). Figures (see :mod:`.comfort`, :mod:`.safety`):

- ``body_max_m_s2`` — max |a| unfiltered (the b_v check value); ``body_max_lowpass_m_s2`` —
  the same after the documented low-pass (applied to the whole run, then windowed, so the
  filter's start and end effects stay outside the window);
- ``sperling`` — Wz over the window, continuous B_v weighting;
- ``wheel_unloading`` — ΔP/P per axle over the window; ``contact_loss`` — F ≤ 0 anywhere in
  the run (the approach included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.irregularity.comfort import ComfortConstants, constants, lowpass, sperling_index
from bridgecheck.irregularity.safety import ContactLoss, contact_loss, wheel_unloading
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response

__all__ = ["BODY_POINTS", "VehicleMetrics", "vehicle_metrics"]

Array = NDArray[np.float64]

#: The body points evaluated per car (columns of the per-car arrays).
BODY_POINTS: tuple[str, ...] = ("front bogie", "centre", "rear bogie")


@dataclass(frozen=True, eq=False)
class VehicleMetrics:
    """Vehicle figures of one passage (module docstring). Arrays per car are (n_cars, 3) with
    the columns :data:`BODY_POINTS`; per axle (n_axles,).

    Attributes:
        speed_m_s: the speed. window_s: (t_from, t_to) evaluated. time_step_s: Δt.
        body_max_m_s2, body_max_lowpass_m_s2: max |car-body acceleration|.
        sperling: Wz.
        wheel_unloading: ΔP/P per axle. min_contact_force_n: per axle, over the window.
        contact: where the contact force reached zero (whole run).
    """

    speed_m_s: float
    window_s: tuple[float, float]
    time_step_s: float
    body_max_m_s2: Array
    body_max_lowpass_m_s2: Array
    sperling: Array
    wheel_unloading: Array
    min_contact_force_n: Array
    contact: ContactLoss

    @property
    def max_body_acceleration_m_s2(self) -> float:
        """b_v of the train: the largest unfiltered value over cars and points."""
        return float(self.body_max_m_s2.max())

    @property
    def max_body_acceleration_lowpass_m_s2(self) -> float:
        return float(self.body_max_lowpass_m_s2.max())

    @property
    def max_sperling(self) -> float:
        return float(self.sperling.max())

    @property
    def max_wheel_unloading(self) -> float:
        return float(self.wheel_unloading.max())

    @property
    def contact_lost(self) -> bool:
        return self.contact.lost

    def summary(self) -> dict[str, float]:
        """The train's governing figures (the quantities of the statistics)."""
        return {
            "body_acceleration_m_s2": self.max_body_acceleration_m_s2,
            "body_acceleration_lowpass_m_s2": self.max_body_acceleration_lowpass_m_s2,
            "sperling": self.max_sperling,
            "wheel_unloading": self.max_wheel_unloading,
            "contact_loss": float(self.contact_lost),
        }

    def as_dict(self) -> dict[str, Any]:
        return {
            "speed_m_s": self.speed_m_s,
            "window_s": list(self.window_s),
            "time_step_s": self.time_step_s,
            "body_points": list(BODY_POINTS),
            "body_max_m_s2": self.body_max_m_s2.tolist(),
            "body_max_lowpass_m_s2": self.body_max_lowpass_m_s2.tolist(),
            "sperling": self.sperling.tolist(),
            "wheel_unloading": self.wheel_unloading.tolist(),
            "min_contact_force_n": self.min_contact_force_n.tolist(),
            "contact_loss_axles": list(self.contact.axles),
            "first_contact_loss_s": self.contact.first_time_s,
        }


def _body_points(response: Response, train: Train) -> Array:
    """(n_t, n_cars, 3) accelerations above the front bogie, at the centre, above the rear."""
    veh = response.vehicle
    assert veh is not None
    z = np.asarray(veh.body_acceleration_m_s2)
    th = veh.body_pitch_acceleration_rad_s2
    if th is None or z.shape[1] != len(train.vehicles):
        raise InputError(
            "response",
            f"{response.model} response with {z.shape[1]} body columns",
            f"a VBI response of train {train.name} ({len(train.vehicles)} cars, with pitch)",
        )
    lc = np.array([0.5 * v.bogie_spacing_m for v in train.vehicles])
    pitch = np.asarray(th) * lc
    return np.stack([z + pitch, z, z - pitch], axis=2)


def _window(response: Response, t_from_s: float, t_to_s: float | None) -> NDArray[np.bool_]:
    t = response.time_s
    assert t is not None
    hi = math.inf if t_to_s is None else float(t_to_s)
    sel = (t >= float(t_from_s) - 1e-12) & (t <= hi + 1e-12)
    if int(sel.sum()) < 2:
        raise InputError(
            "window",
            f"[{t_from_s}, {t_to_s}] s",
            f"at least two samples of the run [{t[0]:.4g}, {t[-1]:.4g}] s",
        )
    return sel


def vehicle_metrics(
    response: Response,
    train: Train,
    *,
    t_from_s: float = 0.0,
    t_to_s: float | None = None,
    comfort: ComfortConstants | None = None,
) -> VehicleMetrics:
    """The vehicle figures of one VBI passage over the window (module docstring)."""
    if response.vehicle is None or response.time_s is None:
        raise InputError(
            "response", response.model, "a VBI response with histories (keep_histories=True)"
        )
    k = constants() if comfort is None else comfort
    sel = _window(response, t_from_s, t_to_s)
    t = response.time_s
    dt = float(t[1] - t[0])
    whole = _body_points(response, train)
    shape = whole.shape[1:]
    flat_all = whole.reshape(whole.shape[0], -1)
    flat = flat_all[sel]
    smooth = lowpass(flat_all, dt, k)[sel]  # filtered over the whole run, then windowed
    force = np.asarray(response.vehicle.contact_force_n)
    return VehicleMetrics(
        speed_m_s=float(response.speed_m_s),
        window_s=(float(t[sel][0]), float(t[sel][-1])),
        time_step_s=dt,
        body_max_m_s2=np.abs(flat).max(axis=0).reshape(shape),
        body_max_lowpass_m_s2=np.abs(smooth).max(axis=0).reshape(shape),
        sperling=sperling_index(flat, dt, k).reshape(shape),
        wheel_unloading=wheel_unloading(force[sel], train.loads_n),
        min_contact_force_n=force[sel].min(axis=0),
        contact=contact_loss(force, t),
    )
