"""Newmark's average-acceleration method: the scheme, its coefficients and time-step rules.

Scheme (Newmark 1959; Bathe, *Finite Element Procedures*, §9.2.4): γ = 1/2, β = 1/4,
equilibrium enforced at t_{n+1}; unconditionally stable, second-order accurate, no numerical
damping, and it conserves the energy of an undamped linear time-invariant system exactly.
With ``a₀ = 1/(βΔt²)``, ``a₁ = γ/(βΔt)``, ``a₂ = 1/(βΔt)`` (and 1/(2β) − 1 = 1) the update is

    ẍ_{n+1} = a₀ (x_{n+1} − x_n) − a₂ ẋ_n − ẍ_n,    ẋ_{n+1} = ẋ_n + Δt/2 (ẍ_n + ẍ_{n+1}),

so at t_{n+1} the equation of motion ``M ẍ + C ẋ + K x = F`` becomes
``(K + a₀M + a₁C) x_{n+1} = F_{n+1} + M (a₀x_n + a₂ẋ_n + ẍ_n) + C (a₁x_n + ẋ_n)``.

This module holds the scheme and the rules that choose Δt; :func:`newmark_linear` is the dense
reference integrator (tests). The coupled bridge–vehicle integration is
:mod:`bridgecheck.solvers.time_stepping`; settings → passages is
:mod:`bridgecheck.solvers.passages`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.solvers.basis import BridgeBasis

__all__ = [
    "BETA",
    "GAMMA",
    "HISTORY_BUDGET_BYTES",
    "MAX_STEPS",
    "MAX_TIME_STEP_S",
    "MIN_STEPS_PER_PERIOD",
    "NYQUIST_STEPS_PER_PERIOD",
    "STEPS_PER_PERIOD",
    "NewmarkCoefficients",
    "auto_time_step",
    "fastest_frequency_hz",
    "newmark_linear",
]

GAMMA = 0.5
BETA = 0.25
#: Hard ceiling of the automatic time step [s] (the project requires ≤ 1 ms).
MAX_TIME_STEP_S = 1.0e-3
#: Steps per period of the highest frequency that must be resolved.
STEPS_PER_PERIOD = 20
#: A user time step must give at least this many steps per period of the fastest phenomenon
#: (highest acceleration frequency, axle passing frequency v/d_min) in a project file
#: (:func:`bridgecheck.model.project.load_project` refuses fewer); the Python API accepts fewer for
#: numerical studies and records a warning in ``Response.info["warnings"]`` (vehicle
#: frequencies included).
MIN_STEPS_PER_PERIOD = 10
#: Below this many steps per period (Nyquist: 2) the response aliases: refused everywhere.
NYQUIST_STEPS_PER_PERIOD = 2
#: Most time steps one passage may take (memory and time sanity limit).
MAX_STEPS = 5_000_000
#: Histories kept in memory by one batch at most (bytes); larger batches are split.
HISTORY_BUDGET_BYTES = 256 * 2**20


@dataclass(frozen=True)
class NewmarkCoefficients:
    """The constants of one step size: ``a₀ = 1/(βΔt²)``, ``a₁ = γ/(βΔt)``, ``a₂ = 1/(βΔt)``."""

    dt: float
    a0: float
    a1: float
    a2: float

    @classmethod
    def for_step(cls, dt: float) -> NewmarkCoefficients:
        return cls(dt=dt, a0=1.0 / (BETA * dt * dt), a1=GAMMA / (BETA * dt), a2=1.0 / (BETA * dt))


def auto_time_step(basis: BridgeBasis, vehicle_frequencies_hz: ArrayLike = ()) -> float:
    """Automatic time step: ``dt = min(1 ms, 1 / (20·f_max))``.

    ``f_max`` = the highest of (a) the bridge coordinates used for deck acceleration
    (f ≤ the EN 1990 A2.4.4.2.1 cut-off) and (b) the given vehicle frequencies. Bridge modes
    above the cut-off only contribute their (quasi-static) displacement, which the
    unconditionally stable average-acceleration rule reproduces without resolving their
    period; 20 steps per period give a period error (ωΔt)²/12 ≈ 0.8 % for the highest resolved
    frequency and ≈ 1e-4 for f1 of a typical bridge.
    """
    f = [basis.highest_acceleration_frequency_hz]
    vf = np.asarray(vehicle_frequencies_hz, dtype=float).ravel()
    if vf.size:
        f.append(float(vf.max()))
    f_max = max(f)
    return MAX_TIME_STEP_S if f_max <= 0 else min(MAX_TIME_STEP_S, 1.0 / (STEPS_PER_PERIOD * f_max))


def fastest_frequency_hz(
    acceleration_frequency_hz: float,
    speeds_m_s: ArrayLike,
    axle_positions_m: ArrayLike,
    vehicle_frequencies_hz: ArrayLike = (),
) -> tuple[float, str]:
    """The fastest phenomenon a time step must resolve: (frequency [Hz], what it is).

    Candidates: the highest bridge frequency kept for deck acceleration, the vehicles'
    frequencies and the axle passing frequency ``v_max / d_min`` (closest axles).
    """
    cands = [
        (float(acceleration_frequency_hz), "highest bridge frequency kept for deck acceleration")
    ]
    vf = np.asarray(vehicle_frequencies_hz, dtype=float).ravel()
    if vf.size:
        cands.append((float(vf.max()), "highest vehicle frequency"))
    p = np.asarray(axle_positions_m, dtype=float).ravel()
    sp = np.asarray(speeds_m_s, dtype=float).ravel()
    if p.size > 1 and sp.size:
        d_min = float(np.min(np.diff(np.sort(p))))
        if d_min > 0:
            cands.append(
                (
                    float(sp.max()) / d_min,
                    f"axle passing frequency v/d = {float(sp.max()):.4g} m/s / {d_min:.4g} m",
                )
            )
    return max(cands, key=lambda c: c[0])


def newmark_linear(
    M: ArrayLike,
    C: ArrayLike,
    K: ArrayLike,
    F: ArrayLike,
    dt: float,
    x0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Reference dense Newmark (γ=1/2, β=1/4) for ``M ẍ + C ẋ + K x = F(t)``.

    ``F`` has shape (n_t, n) at t = 0, dt, …; returns x, ẋ, ẍ of shape (n_t, n). Used by the
    tests (SDOF closed forms, FE nodal check); the solvers use :func:`integrate`.
    """
    M = np.atleast_2d(np.asarray(M, dtype=float))
    C = np.atleast_2d(np.asarray(C, dtype=float))
    K = np.atleast_2d(np.asarray(K, dtype=float))
    F = np.asarray(F, dtype=float)
    if F.ndim == 1:
        F = F[:, None]
    n_t, n = F.shape
    x = np.zeros((n_t, n))
    xd = np.zeros((n_t, n))
    xdd = np.zeros((n_t, n))
    if x0 is not None:
        x[0] = x0
    if v0 is not None:
        xd[0] = v0
    xdd[0] = np.linalg.solve(M, F[0] - C @ xd[0] - K @ x[0])
    a0, a1, a2 = 1 / (BETA * dt * dt), GAMMA / (BETA * dt), 1 / (BETA * dt)
    a3 = 1 / (2 * BETA) - 1
    Khat = K + a0 * M + a1 * C
    from scipy.linalg import lu_factor, lu_solve

    lu = lu_factor(Khat)
    for i in range(n_t - 1):
        r = F[i + 1] + M @ (a0 * x[i] + a2 * xd[i] + a3 * xdd[i]) + C @ (a1 * x[i] + xd[i])
        x[i + 1] = lu_solve(lu, r)
        xdd[i + 1] = a0 * (x[i + 1] - x[i]) - a2 * xd[i] - a3 * xdd[i]
        xd[i + 1] = xd[i] + dt * ((1 - GAMMA) * xdd[i] + GAMMA * xdd[i + 1])
    return x, xd, xdd
