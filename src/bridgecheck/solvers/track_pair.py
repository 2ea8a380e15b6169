"""One rough-rail passage over the bridge and its plain-track twin, sharing their approach.

The vehicle checks on an irregular rail compare each passage over the bridge with the same cars
on rigid ground over the same rail (same speed, start, time step and end:
:func:`bridgecheck.solvers.passages.run_on_rigid_track`). Until the first axle reaches the
entry support the two runs are the same problem — the bridge is at rest and no wheel is on it —
so :func:`run_bridge_and_track` integrates that part once:

1. the plain-track run over the whole path, keeping the units' states;
2. the bridge run from the last step n₀ before the first axle is on the deck (x < 0), every
   unit starting in the plain-track state of that step (:class:`~.time_stepping.UnitStart`:
   u and u̇ as integrated, ü from the units' equation of motion on the rail, eq. (4)), the
   bridge at rest;
3. the bridge run's histories prefixed with the plain-track rows before n₀ (the deck at rest:
   zeros), its vehicle extremes taken over both parts.

Same time grid, steps and records as two separate runs; the numbers agree with them to
round-off (tested on both kernels: the shared part is integrated by the rigid-ground instead
of the modal code path). About half the bridge run's steps at high speed, where the approach
(several settling times of the car body) is longest.

Not shared (two separate runs, as before): envelopes (several spans: the numpy path), a smooth
rail, and an approach shorter than one step.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.discretisation import make_basis, rigid_basis
from bridgecheck.solvers.envelopes import wants_envelopes
from bridgecheck.solvers.kernel import use_compiled
from bridgecheck.solvers.passages import (
    _check_finite,
    _path_range,
    _rail,
    _responses,
    approach_length,
    bridge_info,
    check_speeds,
    choose_time_step,
    free_vibration_time,
    output_points,
    passage_steps,
    run_on_rigid_track,
    run_passages,
    track_info,
)
from bridgecheck.solvers.time_stepping import Passage, UnitStart, integrate
from bridgecheck.solvers.track import RailProfile, check_coverage
from bridgecheck.solvers.vehicle_system import VehicleSystem

__all__ = ["last_row_off_deck", "run_bridge_and_track", "unit_accelerations"]

Array = NDArray[np.float64]


def run_bridge_and_track(
    model: str,
    bridge: Bridge,
    train: Train,
    system: VehicleSystem,
    speed_m_s: float,
    settings: SolverSettings,
    *,
    vehicle_frequencies_hz: ArrayLike = (),
    info: dict[str, object] | None = None,
    track_note: dict[str, object] | None = None,
) -> tuple[Response, Response]:
    """(over the bridge, on plain track) at ``speed_m_s`` (module docstring); histories kept.

    ``info`` joins the bridge run's ``Response.info``, ``track_note`` the plain-track run's;
    the bridge run's ``info["shared_approach_steps"]`` is n₀ (0: two separate runs)."""
    st = replace(settings, keep_histories=True)
    speeds = check_speeds([speed_m_s])
    v = float(speeds[0])
    basis = make_basis(bridge, st)
    x0 = -approach_length(st)
    profile, freqs = _rail(st, True, speeds, vehicle_frequencies_hz)
    step = choose_time_step(basis, speeds, train.positions_m, st, freqs)
    free = free_vibration_time(basis, st)
    n_total = passage_steps(basis.length_m + train.length_m - x0, speeds, free, step.dt)
    n0 = last_row_off_deck(x0, v, step.dt) if profile is not None else 0
    if n0 < 1 or wants_envelopes(bridge, st.envelopes) or not bridge.is_single_span:
        return _separate(
            model, bridge, train, system, v, st, vehicle_frequencies_hz, info, track_note
        )
    assert profile is not None
    check_coverage(profile, *_path_range(train, x0, speeds, n_total, step.dt))
    run = functools.partial(  # what the two runs share
        integrate,
        system=system,
        speeds_m_s=speeds,
        dt=step.dt,
        convective=bool(st.convective_terms),
        keep_histories=True,
        profile=profile,
        compiled=use_compiled(st.kernel),
    )
    plain = run(
        rigid_basis(), n_steps=n_total, x_out_m=np.zeros(0), front_x0_m=x0, keep_states=True
    )[0]
    start = _plain_state(plain, system, profile, x0, v, step.dt, n0)
    x_out = output_points(basis, st, None)
    x_split = x0 + v * (n0 * step.dt)
    rest = run(basis, n_steps=n_total - n0, x_out_m=x_out, front_x0_m=x_split, unit_start=start)[0]
    on = _joined(plain, rest, n0, x_out.size)
    plain = replace(plain, states={})
    _check_finite(model, [on])
    static = bridge.max_static_deflection(train)[0]
    b_info = bridge_info(basis, step, free, st, profile, info)
    b_info["shared_approach_steps"] = n0
    on_r = _responses(model, train, system, st, [on], x_out, static, b_info)[0]
    distance = v * float(on.time_s[-1]) if on.time_s is not None else math.nan
    t_st = replace(st, output_x_m=())
    t_info = track_info(step, distance, profile, track_note)
    off_r = _responses(model, train, system, t_st, [plain], np.zeros(0), math.nan, t_info)[0]
    return on_r, off_r


def last_row_off_deck(front_x0_m: float, speed_m_s: float, dt: float) -> int:
    """The last step n with the first axle still before the entry support,
    ``v·(n·Δt) + x₀ < 0`` (the kernel's position of row n); 0 when it starts on the deck."""
    if front_x0_m >= 0 or speed_m_s <= 0:
        return 0
    n = max(0, math.ceil(-front_x0_m / (speed_m_s * dt)) - 1)
    while n > 0 and speed_m_s * (n * dt) + front_x0_m >= 0:
        n -= 1
    while speed_m_s * ((n + 1) * dt) + front_x0_m < 0:
        n += 1
    return n


def unit_accelerations(system: VehicleSystem, u: Array, ud: Array, z: Array, zd: Array) -> Array:
    """ü of every unit from its equation of motion with the wheels prescribed (eq. (4)):
    M_uu ü = −(C_uu u̇ + K_uu u + C_uw ż + K_uw z); u, u̇ (n_units, n_u), z, ż (n_units, n_w)."""
    assert system.m_uu is not None and system.c_uu is not None and system.k_uu is not None
    assert system.c_uw is not None and system.k_uw is not None
    rhs = (
        np.einsum("kij,kj->ki", system.c_uu, ud)
        + np.einsum("kij,kj->ki", system.k_uu, u)
        + np.einsum("kij,kj->ki", system.c_uw, zd)
        + np.einsum("kij,kj->ki", system.k_uw, z)
    )
    return -np.linalg.solve(system.m_uu, rhs[..., None])[..., 0]


def _plain_state(
    plain: Passage,
    system: VehicleSystem,
    profile: RailProfile,
    x0: float,
    v: float,
    dt: float,
    n0: int,
) -> UnitStart:
    """The units' state at row n₀ of the plain-track run: u, u̇ as integrated, ü from eq. (4)
    with the wheels on the rail (z = −r, ż = −v r′ at the kernel's positions of row n₀)."""
    u = plain.states["u"][n0]
    ud = plain.states["ud"][n0]
    x = v * (n0 * dt) + (x0 - system.axle_positions_m)
    r, r1, _ = (np.broadcast_to(np.asarray(a, dtype=float), x.shape) for a in profile.evaluate(x))
    nun, nw = system.n_units, system.n_w
    z = -np.asarray(r).reshape(nun, nw)
    zd = -v * np.asarray(r1).reshape(nun, nw)
    udd = unit_accelerations(system, u, ud, z, zd)
    return UnitStart(u=u[None].copy(), ud=ud[None].copy(), udd=udd[None])


def _joined(plain: Passage, rest: Passage, n0: int, n_x: int) -> Passage:
    """The bridge passage: plain-track rows 0 … n₀−1 (deck at rest), then the bridge run."""

    def veh(a: Array | None, b: Array | None) -> Array | None:
        return None if a is None or b is None else np.concatenate([a[:n0], b])

    def top(a: Array | None, b: Array | None) -> Array | None:
        """The larger of |a| over the shared rows and the bridge run's maxima ``b``."""
        return b if a is None or b is None else np.maximum(np.abs(a[:n0]).max(axis=0), b)

    force = plain.contact_force_n
    assert force is not None and plain.time_s is not None and rest.time_s is not None
    deck = np.zeros((n0, n_x))
    return replace(
        rest,
        time_s=np.concatenate([plain.time_s[:n0], rest.time_s]),
        displacement_m=None
        if rest.displacement_m is None
        else np.vstack([deck, rest.displacement_m]),
        velocity_m_s=None if rest.velocity_m_s is None else np.vstack([deck, rest.velocity_m_s]),
        acceleration_m_s2=None
        if rest.acceleration_m_s2 is None
        else np.vstack([deck, rest.acceleration_m_s2]),
        n_steps=n0 + rest.n_steps,
        body_acceleration_m_s2=veh(plain.body_acceleration_m_s2, rest.body_acceleration_m_s2),
        contact_force_n=veh(force, rest.contact_force_n),
        body_pitch_acceleration_rad_s2=veh(
            plain.body_pitch_acceleration_rad_s2, rest.body_pitch_acceleration_rad_s2
        ),
        max_body_acceleration_m_s2=top(
            plain.body_acceleration_m_s2, rest.max_body_acceleration_m_s2
        ),
        max_body_pitch_acceleration_rad_s2=top(
            plain.body_pitch_acceleration_rad_s2,
            rest.max_body_pitch_acceleration_rad_s2,
        ),
        min_contact_force_n=None
        if rest.min_contact_force_n is None
        else np.minimum(force[:n0].min(axis=0), rest.min_contact_force_n),
        max_contact_force_n=None
        if rest.max_contact_force_n is None
        else np.maximum(force[:n0].max(axis=0), rest.max_contact_force_n),
    )


def _separate(
    model: str,
    bridge: Bridge,
    train: Train,
    system: VehicleSystem,
    v: float,
    st: SolverSettings,
    vehicle_frequencies_hz: ArrayLike,
    info: dict[str, object] | None,
    track_note: dict[str, object] | None,
) -> tuple[Response, Response]:
    """The two runs one after the other (what is not shared, module docstring)."""
    on = run_passages(
        model,
        bridge,
        train,
        system,
        [v],
        st,
        vehicle_frequencies_hz=vehicle_frequencies_hz,
        info=info,
    )[0]
    on.info["shared_approach_steps"] = 0
    assert on.time_s is not None
    dt = float(on.info["time_step_s"])  # type: ignore[arg-type]  # a float from the solvers
    distance = v * float(on.time_s[-1])
    off = run_on_rigid_track(
        model,
        train,
        system,
        v,
        distance,
        replace(st, time_step_s=dt),
        vehicle_frequencies_hz=vehicle_frequencies_hz,
        info=track_note,
    )
    return on, off
