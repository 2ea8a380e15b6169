"""Moving-load model by time stepping (paper §2.1, eq. (1)), on the FE beam or the sine modes.

Constant axle forces ``P_a`` at ``x_a = v t − p_a`` (paper eq. (1)); the bridge is the
discretisation of ``settings.discretisation`` (``"fe"``: Euler–Bernoulli elements, 1 m by
default as the paper's §3.2; ``"modal"``: sine modes) integrated by the Newmark core
(:mod:`bridgecheck.solvers.time_stepping`). This is the second method, checked against the
exact modal solution of :mod:`bridgecheck.solvers.moving_load`. A moving load does not feel
the rail: ``settings.irregularity`` is ignored with a warning.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.passages import ignored_irregularity_notes, run_passages
from bridgecheck.solvers.vehicle_system import VehicleSystem

__all__ = ["MODEL", "solve", "solve_many"]

MODEL = "moving_load"


def _system(train: Train) -> VehicleSystem:
    n = train.n_axles
    return VehicleSystem(
        axle_positions_m=train.positions_m,
        static_loads_n=train.loads_n,
        wheel_mass_kg=np.zeros(n),
        n_w=1,
    )


def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | np.ndarray,
    settings: SolverSettings | None = None,
) -> list[Response]:
    """One passage per speed, integrated together as a batch (common time step)."""
    st = SolverSettings(discretisation="fe") if settings is None else settings
    return run_passages(
        MODEL,
        bridge,
        train,
        _system(train),
        speeds_m_s,
        st,
        info={"method": f"newmark-{st.discretisation}"},
        use_irregularity=False,
        notes=ignored_irregularity_notes(st),
    )


def solve(
    bridge: Bridge, train: Train, speed_m_s: float, settings: SolverSettings | None = None
) -> Response:
    """One passage of ``train`` at ``speed_m_s`` (default discretisation: FE, 1 m elements)."""
    return solve_many(bridge, train, [speed_m_s], settings)[0]
