"""Running safety from the wheel–rail contact force: wheel-load reduction ΔP/P and contact loss.

The contact force of the solvers is the force between wheel and rail including the wheel's own
inertia on the profile (``F = P − m_w z̈ − suspension forces``, :mod:`bridgecheck.solvers.
time_stepping` eq. (2)); in the planar models one force stands for the two wheels of an axle,
so the ratio per axle is the ratio per wheel of a symmetric axle.

- ``ΔP/P = (P − F_min)/P`` per axle over the window, P the static axle load.
- Contact loss: ``F ≤ 0`` at some time. The solvers keep the wheels on the rail (a linear
  contact that also pulls), so past that instant the results describe a vehicle that would have
  left the rail: the loss is reported — with the axles and the first time — never passed over.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ContactLoss", "contact_loss", "wheel_unloading"]

Array = NDArray[np.float64]


def wheel_unloading(contact_force_n: ArrayLike, static_loads_n: ArrayLike) -> Array:
    """``(P − min F)/P`` per axle: ``contact_force_n`` (n_t, n_axles), ``static_loads_n``
    (n_axles,)."""
    F = np.asarray(contact_force_n, dtype=float)
    P = np.asarray(static_loads_n, dtype=float)
    return np.asarray((P - F.min(axis=0)) / P)


@dataclass(frozen=True)
class ContactLoss:
    """Where and when a contact force reached zero (``axles`` empty: never)."""

    axles: tuple[int, ...]
    first_time_s: float | None

    @property
    def lost(self) -> bool:
        return bool(self.axles)

    def describe(self) -> str:
        if not self.lost:
            return "no contact loss"
        return (
            f"contact lost (F ≤ 0) at axle(s) {', '.join(str(a + 1) for a in self.axles)}, "
            f"first at t = {self.first_time_s:.4g} s: results after it describe a wheel that "
            "would have left the rail"
        )


def contact_loss(contact_force_n: ArrayLike, time_s: ArrayLike) -> ContactLoss:
    """The axles whose force reaches ``F ≤ 0`` in the history, and the first such time."""
    F = np.asarray(contact_force_n, dtype=float)
    t = np.asarray(time_s, dtype=float)
    lost = F <= 0.0
    axles = tuple(int(a) for a in np.flatnonzero(lost.any(axis=0)))
    if not axles:
        return ContactLoss((), None)
    first = int(np.argmax(lost.any(axis=1)))
    return ContactLoss(axles, float(t[first]))
