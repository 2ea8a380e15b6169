"""Moving-mass model (paper §2.2, eq. (4)–(7)).

Each axle is a mass ``M = P/g`` rigidly following the deck (never separating), so the load on
the beam is ``M (g − d²y/dt²)`` (eq. (5)). The paper drops the convective terms
``2v ∂²y/∂x∂t + v² ∂²y/∂x²`` of eq. (4); so does the default here, and
``settings.convective_terms=True`` keeps them. The time-varying system (eq. (7)) is integrated
by the Newmark core with the mass matrix ``M_b + Gᵀ M G`` updated every step.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.passages import run_passages
from bridgecheck.solvers.vehicle_system import VehicleSystem

__all__ = ["MODEL", "solve", "solve_many", "system"]

MODEL = "moving_mass"


def system(train: Train, masses_kg: ArrayLike | None = None) -> VehicleSystem:
    """Core description: static loads from the train, masses P/g unless given."""
    n = train.n_axles
    if masses_kg is None:
        m = train.masses_kg
    else:
        if not (np.ndim(masses_kg) == 0 or np.size(masses_kg) == n):
            raise InputError(
                "masses_kg", np.shape(masses_kg), f"one mass per axle ({n}) or a scalar"
            )
        m = np.broadcast_to(np.asarray(masses_kg, dtype=float), (n,)).copy()
        for j, x in enumerate(m):
            v.non_negative(f"masses_kg[{j}]", float(x), unit="kg")
    return VehicleSystem(
        axle_positions_m=train.positions_m, static_loads_n=train.loads_n, wheel_mass_kg=m, n_w=1
    )


def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | np.ndarray,
    settings: SolverSettings | None = None,
    *,
    masses_kg: ArrayLike | None = None,
) -> list[Response]:
    """Passages at many speeds (one batch). ``masses_kg`` overrides the axle masses (the
    gravity loads stay the train's axle loads)."""
    st = SolverSettings() if settings is None else settings
    return run_passages(
        MODEL,
        bridge,
        train,
        system(train, masses_kg),
        speeds_m_s,
        st,
        info={"convective_terms": bool(st.convective_terms)},
    )


def solve(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    settings: SolverSettings | None = None,
    *,
    masses_kg: ArrayLike | None = None,
) -> Response:
    """One passage (paper eq. (5)–(7))."""
    return solve_many(bridge, train, [speed_m_s], settings, masses_kg=masses_kg)[0]
