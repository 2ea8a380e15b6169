"""Sprung-mass ("spring–damper–mass") model (paper §2.3, eq. (8)–(12)).

Per axle: an unsprung mass M1 on the deck (never separating), a sprung mass M2 on a spring k1
and a damper c1. Eq. (8): ``M2 Z̈ + k1 (Z − y) + c1 (Ż − ẏ) = 0``; the beam carries
``P − M1 ÿ + k1 (Z − y) + c1 (Ż − ẏ)`` at the axle (eq. (9), written in static-equilibrium
coordinates so that P is the static axle load). Defaults (``Train.suspension()``):
M1 = wheelset, M2 = car mass/4 − wheelset, k1, c1 = the primary suspension of one wheelset
(both sides). The gravity load P is always the train's axle load (the masses only add inertia),
so masses → 0 gives the moving-load model with the same loads.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.passages import run_on_rigid_track, run_passages
from bridgecheck.solvers.vehicle_system import VehicleSystem

__all__ = ["MODEL", "SprungMassParameters", "run_on_track", "solve", "solve_many", "system"]

MODEL = "sprung_mass"


@dataclass(frozen=True, eq=False)
class SprungMassParameters:
    """Per-axle overrides (scalars broadcast to every axle; None → the train's default).

    Attributes:
        unsprung_kg: M1.  sprung_kg: M2.  stiffness_n_per_m: k1.  damping_ns_per_m: c1.
    """

    unsprung_kg: ArrayLike | None = None
    sprung_kg: ArrayLike | None = None
    stiffness_n_per_m: ArrayLike | None = None
    damping_ns_per_m: ArrayLike | None = None

    def resolve(self, train: Train) -> tuple[NDArray[np.float64], ...]:
        n = train.n_axles
        need_default = any(
            x is None
            for x in (
                self.unsprung_kg,
                self.sprung_kg,
                self.stiffness_n_per_m,
                self.damping_ns_per_m,
            )
        )
        d = train.suspension() if need_default else None
        out = []
        for name, val, dflt, pos in (
            ("unsprung_kg", self.unsprung_kg, d and d.unsprung_kg, False),
            ("sprung_kg", self.sprung_kg, d and d.sprung_kg, False),
            ("stiffness_n_per_m", self.stiffness_n_per_m, d and d.stiffness_n_per_m, True),
            ("damping_ns_per_m", self.damping_ns_per_m, d and d.damping_ns_per_m, False),
        ):
            if val is None:
                arr = np.asarray(dflt, dtype=float)
            else:
                a = np.asarray(val, dtype=float)
                if a.ndim not in (0, 1) or (a.ndim == 1 and a.size != n):
                    raise InputError(
                        f"sprung_mass.{name}",
                        np.shape(val),
                        f"a scalar or one value per axle ({n})",
                    )
                arr = np.broadcast_to(a, (n,)).copy()
            for j, x in enumerate(arr):
                if pos:
                    v.positive(f"sprung_mass.{name}[{j}]", float(x))
                else:
                    v.non_negative(f"sprung_mass.{name}[{j}]", float(x))
            out.append(arr)
        if np.any(out[1] <= 0):
            j = int(np.argmax(out[1] <= 0))
            raise InputError(
                f"sprung_mass.sprung_kg[{j}]",
                float(out[1][j]),
                "a sprung mass > 0 kg (use moving_mass for a rigid axle)",
            )
        return tuple(out)


def system(train: Train, params: SprungMassParameters | None = None) -> VehicleSystem:
    """Core description: one unit per axle, u = [Z] (sprung mass), one wheel (M1)."""
    m1, m2, k1, c1 = (params or SprungMassParameters()).resolve(train)
    n = train.n_axles
    one = np.ones((n, 1, 1))
    return VehicleSystem(
        axle_positions_m=train.positions_m,
        static_loads_n=train.loads_n,
        wheel_mass_kg=m1,
        n_w=1,
        m_uu=m2[:, None, None] * one,
        c_uu=c1[:, None, None] * one,
        k_uu=k1[:, None, None] * one,
        c_uw=-c1[:, None, None] * one,
        k_uw=-k1[:, None, None] * one,
        c_ww=c1[:, None, None] * one,
        k_ww=k1[:, None, None] * one,
        body_dof=0,
    )


def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | np.ndarray,
    settings: SolverSettings | None = None,
    params: SprungMassParameters | None = None,
) -> list[Response]:
    """Passages at many speeds (one batch). ``Response.vehicle.body_acceleration_m_s2`` holds
    the sprung-mass accelerations, one column per axle."""
    st = SolverSettings() if settings is None else settings
    sysm = system(train, params)
    return run_passages(
        MODEL,
        bridge,
        train,
        sysm,
        speeds_m_s,
        st,
        vehicle_frequencies_hz=sysm.static_frequencies_hz(),
        info={"convective_terms": bool(st.convective_terms)},
    )


def run_on_track(
    train: Train,
    speed_m_s: float,
    distance_m: float,
    settings: SolverSettings | None = None,
    params: SprungMassParameters | None = None,
) -> Response:
    """The sprung masses on rigid ground for ``distance_m`` of travel (see
    :func:`bridgecheck.solvers.vbi.run_on_track`)."""
    st = SolverSettings() if settings is None else settings
    sysm = system(train, params)
    return run_on_rigid_track(
        MODEL,
        train,
        sysm,
        speed_m_s,
        distance_m,
        st,
        vehicle_frequencies_hz=sysm.static_frequencies_hz(),
    )


def solve(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    settings: SolverSettings | None = None,
    params: SprungMassParameters | None = None,
) -> Response:
    """One passage (paper eq. (8)–(12))."""
    return solve_many(bridge, train, [speed_m_s], settings, params)[0]
