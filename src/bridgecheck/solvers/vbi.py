"""Vehicle–bridge interaction with 10-DOF cars (paper §2.4, eq. (13)–(14), Fig. 4, Table 2).

Each car: body bounce ``z_c`` and pitch ``θ_c``, two bogies (``z_t1, θ_t1``, ``z_t2, θ_t2``)
and four wheelsets (bounce ``z_w1…z_w4``); the secondary suspension (k_s, c_s per bogie, both
sides) joins the body to the bogie pivots at ±l_c = ±(bogie spacing)/2 and the primary
suspension (k_p, c_p per wheelset, both sides) joins each bogie to its wheelsets at
±l_w = ±wheelbase/2. A point at forward offset ξ from a centre moves ``z + ξθ``.
Wheels stay in close contact with the rail (``z_w = deck displacement − rail elevation`` at the
contact point; ``settings.irregularity`` gives the rail, None a smooth track), so each car has 6
free DOFs and its four wheelset masses ride on the deck.

Bridge and cars are solved as ONE monolithic time-varying system at every Newmark step
(:func:`bridgecheck.solvers.time_stepping.integrate`: the constant per-car blocks are condensed onto
the bridge coordinates), not by the paper's iteration between subsystems, so there is no
convergence loop to check. Coordinates are measured from the static state under gravity on a
rigid track, so the cars start exactly in static equilibrium: contact force = static axle load,
body acceleration = 0 until the first axle reaches the bridge (tested).

Outputs: bridge response; per car the body-centre vertical acceleration and the body pitch
acceleration (the acceleration above a bogie is z̈ ± l_c θ̈); per axle the wheel–rail contact
force (compression positive, static value = axle load) — for ΔP/P and passenger comfort.
:func:`run_on_track` runs the same cars on rigid ground (the plain-track baseline).
Default bridge: the sine modes of ``settings`` (``n_modes`` None →
``bridge.n_modes``); ``discretisation="fe"`` works too (slower: an n×n solve per step).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train, Vehicle
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.passages import run_on_rigid_track, run_passages
from bridgecheck.solvers.vehicle_system import VehicleSystem
from bridgecheck.units import GRAVITY_M_S2

__all__ = [
    "MODEL",
    "car_matrices",
    "run_on_track",
    "solve",
    "solve_many",
    "solve_with_track",
    "static_contact_forces",
    "system",
]

MODEL = "vbi"

#: DOF order of a car: 6 free DOFs, then the 4 wheelsets.
DOF_NAMES = (
    "z_body",
    "pitch_body",
    "z_bogie1",
    "pitch_bogie1",
    "z_bogie2",
    "pitch_bogie2",
    "z_wheel1",
    "z_wheel2",
    "z_wheel3",
    "z_wheel4",
)


def car_matrices(
    veh: Vehicle,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """10×10 mass, damping and stiffness of one car (DOF order :data:`DOF_NAMES`).

    Built from the elongations of the eight springs: secondary ``d = z_c + ξ_iθ_c − z_ti``
    (ξ = +l_c front bogie, −l_c rear) and primary ``d = z_ti + η_jθ_ti − z_wj`` (η = ±l_w);
    ``K = Σ k·aaᵀ`` with ``a = ∂d/∂DOF`` (and C alike).
    """
    lc = 0.5 * veh.bogie_spacing_m
    lw = 0.5 * veh.wheelbase_m
    M = np.diag(
        [
            veh.body_mass_kg,
            veh.body_pitch_inertia_kgm2,
            veh.bogie_mass_kg,
            veh.bogie_pitch_inertia_kgm2,
            veh.bogie_mass_kg,
            veh.bogie_pitch_inertia_kgm2,
        ]
        + [veh.wheelset_mass_kg] * 4
    )
    K = np.zeros((10, 10))
    C = np.zeros((10, 10))
    for i, xi in enumerate((lc, -lc)):
        a = np.zeros(10)
        a[0], a[1], a[2 + 2 * i] = 1.0, xi, -1.0
        K += veh.secondary_stiffness_n_per_m * np.outer(a, a)
        C += veh.secondary_damping_ns_per_m * np.outer(a, a)
        for j, eta in enumerate((lw, -lw)):
            b = np.zeros(10)
            b[2 + 2 * i], b[3 + 2 * i], b[6 + 2 * i + j] = 1.0, eta, -1.0
            K += veh.primary_stiffness_n_per_m * np.outer(b, b)
            C += veh.primary_damping_ns_per_m * np.outer(b, b)
    return M, C, K


def static_contact_forces(veh: Vehicle, g: float = GRAVITY_M_S2) -> NDArray[np.float64]:
    """Static wheel–rail forces of one car on a rigid level track [N] (front to back).

    Solves the 6 free DOFs under gravity with the wheels fixed and returns the wheel reactions
    (gravity of the wheelset plus the primary spring force) — the car's own static state.
    """
    M, _, K = car_matrices(veh)
    grav = g * np.diag(M) * np.array([1, 0, 1, 0, 1, 0, 1, 1, 1, 1.0])  # no weight on pitch DOFs
    u = np.linalg.solve(K[:6, :6], grav[:6])
    return grav[6:] - K[6:, :6] @ u


def system(train: Train) -> VehicleSystem:
    """Core description: one unit per car (6 free DOFs, 4 wheels)."""
    if not train.has_vehicle_data:
        raise InputError(
            f"train[{train.name}].vehicles",
            "(none)",
            "a train built from 10-DOF vehicles (Train.from_vehicles or the library)",
            "HSLM and axle-list trains carry loads only",
        )
    nc = len(train.vehicles)
    for k in range(nc):
        ax = train.car_axles(k)
        if ax.size != 4 or not np.array_equal(ax, np.arange(4 * k, 4 * k + 4)):
            raise InputError(
                f"train[{train.name}].axle_car",
                list(train.axle_car),
                "four consecutive axles per car, cars front to back",
            )
    mats = [car_matrices(veh) for veh in train.vehicles]
    f = slice(0, 6)
    w = slice(6, 10)
    Ms = np.stack([m for m, _, _ in mats])
    Cs = np.stack([c for _, c, _ in mats])
    Ks = np.stack([k for _, _, k in mats])
    mw = np.concatenate([np.diag(m)[6:] for m, _, _ in mats])
    return VehicleSystem(
        axle_positions_m=train.positions_m,
        static_loads_n=train.loads_n,
        wheel_mass_kg=mw,
        n_w=4,
        m_uu=Ms[:, f, f],
        c_uu=Cs[:, f, f],
        k_uu=Ks[:, f, f],
        c_uw=Cs[:, f, w],
        k_uw=Ks[:, f, w],
        c_ww=Cs[:, w, w],
        k_ww=Ks[:, w, w],
        body_dof=0,
        pitch_dof=1,
    )


def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | np.ndarray,
    settings: SolverSettings | None = None,
    *,
    lead_in_m: float = 0.0,
) -> list[Response]:
    """Passages at many speeds, integrated as one batch.

    ``lead_in_m`` ≥ 0 starts the train that far before the bridge, in addition to
    ``settings.approach_m`` (times then start at −(lead_in + approach)/v); on a smooth track
    the response before t = 0 is exactly the static state (tested).
    The static contact forces are the train's axle loads; for a train built from its cars they
    equal the cars' own static wheel reactions (``info["static_load_mismatch"]`` reports the
    largest relative difference).
    """
    st = SolverSettings() if settings is None else settings
    sysm = system(train)
    if lead_in_m < 0 or not np.isfinite(lead_in_m):
        raise InputError("lead_in_m", lead_in_m, "a finite distance >= 0 (m)")
    return run_passages(
        MODEL,
        bridge,
        train,
        sysm,
        speeds_m_s,
        st,
        vehicle_frequencies_hz=sysm.static_frequencies_hz(),
        info=_coupled_info(train),
        front_x0_m=-float(lead_in_m),
    )


def _coupled_info(train: Train) -> dict[str, object]:
    """``Response.info`` entries of a coupled run: the coupling and the largest relative
    difference between the cars' own static wheel reactions and the train's axle loads."""
    own = np.concatenate([static_contact_forces(veh) for veh in train.vehicles])
    mism = float(np.max(np.abs(own - train.loads_n) / train.loads_n))
    return {"static_load_mismatch": mism, "coupling": "monolithic Newmark"}


def run_on_track(
    train: Train, speed_m_s: float, distance_m: float, settings: SolverSettings | None = None
) -> Response:
    """The same cars on rigid ground for ``distance_m`` of travel of the first axle (after
    ``settings.approach_m``), on ``settings.irregularity`` (None → smooth).

    Returns a :class:`Response` with ``time_s`` and the vehicle histories kept (body and pitch
    acceleration per car, contact force per axle); no deck outputs.
    """
    st = SolverSettings() if settings is None else settings
    sysm = system(train)
    return run_on_rigid_track(
        MODEL,
        train,
        sysm,
        speed_m_s,
        distance_m,
        st,
        vehicle_frequencies_hz=sysm.static_frequencies_hz(),
        info={"coupling": "rigid ground"},
    )


def solve_with_track(
    bridge: Bridge, train: Train, speed_m_s: float, settings: SolverSettings | None = None
) -> tuple[Response, Response]:
    """One passage on ``settings.irregularity`` over the bridge and the same cars on plain
    track over the same rail (same speed, approach, time step and end), histories kept; the
    approach, the same in both, is integrated once
    (:func:`bridgecheck.solvers.track_pair.run_bridge_and_track`). Equal, to round-off, to
    :func:`solve` followed by :func:`run_on_track` to the bridge run's end."""
    from bridgecheck.solvers.track_pair import run_bridge_and_track

    st = SolverSettings() if settings is None else settings
    sysm = system(train)
    return run_bridge_and_track(
        MODEL,
        bridge,
        train,
        sysm,
        speed_m_s,
        st,
        vehicle_frequencies_hz=sysm.static_frequencies_hz(),
        info=_coupled_info(train),
        track_note={"coupling": "rigid ground"},
    )


def solve(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    settings: SolverSettings | None = None,
    *,
    lead_in_m: float = 0.0,
) -> Response:
    """One passage of a train of 10-DOF cars (paper §2.4)."""
    return solve_many(bridge, train, [speed_m_s], settings, lead_in_m=lead_in_m)[0]
