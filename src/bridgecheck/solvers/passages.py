"""Settings → passages: basis, time step and durations; integrate; wrap into :class:`Response`.

A passage starts with the first axle at ``front_x0_m`` (0: on the entry support, < 0: on the
approach) and ends ``free_vibration_s`` (None → 2 periods of f1) after the last axle has
passed the end of the deck (``basis.length_m``). Time origin: t = 0 when the first axle is at
x = 0, so histories of a train starting on the approach begin at t = −approach/v.

Rail irregularity (``settings.irregularity``): used when ``use_irregularity`` (the models
with wheel inertia or suspension); its range must cover the wheels' whole path, from the last
axle at the start to the first axle at the end (:func:`bridgecheck.solvers.track.check_coverage`).
:func:`run_on_rigid_track` runs the same vehicles on rigid ground (the plain-track baseline).

Envelopes (several spans, or ``settings.envelopes``; :mod:`bridgecheck.solvers.envelopes`):
the core measures the maxima at every span point and pier and the bending moments
(:class:`~bridgecheck.solvers.time_stepping.EnvelopeRequest`, numpy path — the compiled kernel
does not form them, ``Response.info["kernel"]`` says so); the Response carries the per-span and
per-pier maxima with the exact static values of the same train and the governing scalars.

Time step (:func:`choose_time_step`): automatic ``min(1 ms, 1/(20 f_max))``
(:func:`bridgecheck.solvers.newmark.auto_time_step`), or the user's, refused below Nyquist for
the bridge and the loading and noted in ``Response.info["warnings"]`` below
:data:`~bridgecheck.solvers.newmark.MIN_STEPS_PER_PERIOD` steps per period.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as vd
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings, VehicleResponse
from bridgecheck.solvers.basis import BridgeBasis
from bridgecheck.solvers.discretisation import make_basis, rigid_basis
from bridgecheck.solvers.envelopes import (
    EnvelopePoints,
    envelope_points,
    governing,
    span_and_pier_maxima,
    wants_envelopes,
)
from bridgecheck.solvers.kernel import use_compiled
from bridgecheck.solvers.newmark import (
    MAX_STEPS,
    MIN_STEPS_PER_PERIOD,
    NYQUIST_STEPS_PER_PERIOD,
    auto_time_step,
    fastest_frequency_hz,
)
from bridgecheck.solvers.time_stepping import EnvelopeRequest, Passage, integrate
from bridgecheck.solvers.track import (
    RailProfile,
    check_coverage,
    check_irregularity,
    profile_frequency_hz,
)
from bridgecheck.solvers.vehicle_system import VehicleSystem
from bridgecheck.units import ms_to_kmh

__all__ = [
    "IGNORED_IRREGULARITY",
    "MAX_SPEED_M_S",
    "TimeStep",
    "check_speeds",
    "choose_time_step",
    "ignored_irregularity_notes",
    "run_on_rigid_track",
    "run_passages",
]

#: The one speed limit [m/s] (:data:`bridgecheck.model.validate.SPEED_LIMIT_M_S`).
MAX_SPEED_M_S = vd.SPEED_LIMIT_M_S


def check_speeds(speeds_m_s: ArrayLike) -> NDArray[np.float64]:
    """Validate speeds [m/s]: finite, > 0 and at most :data:`MAX_SPEED_M_S` (720 km/h)."""
    try:
        s = np.atleast_1d(np.asarray(speeds_m_s, dtype=float))
    except (TypeError, ValueError):
        raise InputError(
            "speed_m_s", speeds_m_s, "a number or a sequence of numbers (m/s)"
        ) from None
    if s.ndim != 1 or s.size == 0:
        raise InputError("speed_m_s", speeds_m_s, "a number or a non-empty 1-D sequence (m/s)")
    bad = ~np.isfinite(s) | (s <= 0) | (s > MAX_SPEED_M_S)
    if np.any(bad):
        raise InputError(
            "speed_m_s",
            float(s[np.argmax(bad)]),
            f"a finite speed in (0, {MAX_SPEED_M_S:g}] m/s",
            "is the value in km/h? use kmh_to_ms",
        )
    return s


@dataclass(frozen=True)
class TimeStep:
    """The step chosen for a set of passages and why (recorded in ``Response.info``)."""

    dt: float
    rule: str
    fastest_frequency_hz: float
    warnings: tuple[str, ...]


def choose_time_step(
    basis: BridgeBasis,
    speeds: NDArray[np.float64],
    axle_positions_m: NDArray[np.float64],
    settings: SolverSettings,
    vehicle_frequencies_hz: ArrayLike = (),
) -> TimeStep:
    """Automatic or user time step, checked against the fastest phenomenon (module docstring).

    ``vehicle_frequencies_hz`` may include the rail excitation ``v / shortest_wavelength``.
    """
    f_bridge = basis.highest_acceleration_frequency_hz
    f_fast, what = fastest_frequency_hz(f_bridge, speeds, axle_positions_m, vehicle_frequencies_hz)
    if settings.time_step_s is None:
        dt = auto_time_step(basis, vehicle_frequencies_hz)
        return TimeStep(dt, "auto: min(1 ms, 1/(20 f_max))", f_fast, ())
    dt = vd.positive("settings.time_step_s", settings.time_step_s, unit="s", maximum=0.1)
    # refusal: the bridge and the loading only (a stiff vehicle part, e.g. a vanishing sprung
    # mass in a limit study, is integrated stably by the average-acceleration rule)
    f_hard, what_hard = fastest_frequency_hz(f_bridge, speeds, axle_positions_m)
    if f_hard > 0 and dt > 1.0 / (NYQUIST_STEPS_PER_PERIOD * f_hard) * (1 + 1e-9):
        raise InputError(
            "settings.time_step_s",
            settings.time_step_s,
            f"at most {1.0 / (MIN_STEPS_PER_PERIOD * f_hard):.4g} s "
            f"({MIN_STEPS_PER_PERIOD} steps per period of the {what_hard}, "
            f"{f_hard:.4g} Hz; under {NYQUIST_STEPS_PER_PERIOD} it aliases)",
            "leave time_step_s unset for the automatic step",
        )
    notes: tuple[str, ...] = ()
    if f_fast > 0 and dt > 1.0 / (MIN_STEPS_PER_PERIOD * f_fast) * (1 + 1e-9):
        note = (
            f"time_step_s = {dt:g} s gives {1.0 / (dt * f_fast):.3g} steps per "
            f"period of the {what} ({f_fast:.4g} Hz), fewer than "
            f"{MIN_STEPS_PER_PERIOD}: under-resolved"
        )
        notes = (note,)
    return TimeStep(dt, "given", f_fast, notes)


def free_vibration_time(basis: BridgeBasis, settings: SolverSettings) -> float:
    """Time simulated after the last axle has left the deck [s] (None → 2 periods of f1)."""
    if settings.free_vibration_s is not None:
        return vd.non_negative("settings.free_vibration_s", settings.free_vibration_s, unit="s")
    f1 = basis.first_frequency_hz
    return 2.0 / f1 if f1 > 0 else 0.0


def passage_steps(
    travel_m: float, speeds: NDArray[np.float64], free_s: float, dt: float
) -> NDArray[np.int64]:
    """Steps per speed for ``travel_m`` of travel of the first axle plus ``free_s``."""
    duration = travel_m / speeds + free_s
    n_steps = np.ceil(duration / dt - 1e-9).astype(np.int64)
    if int(n_steps.max()) > MAX_STEPS:
        long_free = free_s > float(duration.max()) - free_s
        raise InputError(
            "settings.free_vibration_s" if long_free else "settings.time_step_s",
            free_s if long_free else dt,
            f"a passage of at most {MAX_STEPS} time steps (this one needs "
            f"{int(n_steps.max())}: {float(duration.max()):.4g} s at {dt:.3g} s)",
        )
    return n_steps


def output_points(
    basis: BridgeBasis, settings: SolverSettings, default_x_m: float | None = None
) -> NDArray[np.float64]:
    """Points of the histories: ``settings.output_x_m`` on the deck, or ``default_x_m`` (None →
    the basis' reference point, the middle of its first span)."""
    if settings.output_x_m:
        return np.array(
            [
                vd.in_range(f"settings.output_x_m[{i}]", x, 0.0, basis.length_m, unit="m")
                for i, x in enumerate(settings.output_x_m)
            ]
        )
    return np.array([basis.reference_x_m if default_x_m is None else default_x_m])


def envelope_request(bridge: Bridge, points: EnvelopePoints) -> EnvelopeRequest:
    """The core's envelope request for ``bridge``: its exact moment influence lines and EI."""
    if bridge.is_single_span:
        from bridgecheck.model.statics import GirderStatics

        statics = GirderStatics(np.array([bridge.span_m]), np.array([bridge.ei_nm2]))
    else:
        statics = bridge.statics
    ei = bridge.ei_per_span_nm2

    def ei_at(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return ei[bridge.span_index(x)]

    return EnvelopeRequest(x_m=points.x_m, influence_moment=statics.influence_moment, ei_at=ei_at)


def _check_finite(model: str, passages: list[Passage]) -> None:
    for ps in passages:
        if not (math.isfinite(ps.max_displacement_m) and math.isfinite(ps.max_acceleration_m_s2)):
            raise SolverError(
                f"{model}: non-finite response at {ms_to_kmh(ps.speed_m_s):.6g} km/h "
                "(the integration diverged)"
            )


def _vehicle_outputs(
    ps: Passage, system: VehicleSystem, info: dict[str, object]
) -> VehicleResponse | None:
    """Vehicle extremes into ``info`` and the vehicle histories (when kept)."""
    if ps.min_contact_force_n is None:
        return None
    P = system.static_loads_n
    info["min_contact_force_n"] = ps.min_contact_force_n
    info["max_contact_force_n"] = ps.max_contact_force_n
    info["max_wheel_unloading_ratio"] = float(np.max((P - ps.min_contact_force_n) / P))
    if ps.max_body_acceleration_m_s2 is not None:
        info["max_body_acceleration_m_s2"] = ps.max_body_acceleration_m_s2
    if ps.max_body_pitch_acceleration_rad_s2 is not None:
        info["max_body_pitch_acceleration_rad_s2"] = ps.max_body_pitch_acceleration_rad_s2
    if ps.contact_force_n is None:
        return None
    body = ps.body_acceleration_m_s2
    if body is None:
        body = np.zeros((ps.contact_force_n.shape[0], 0))
    return VehicleResponse(
        body_acceleration_m_s2=body,
        contact_force_n=ps.contact_force_n,
        body_pitch_acceleration_rad_s2=ps.body_pitch_acceleration_rad_s2,
    )


def _responses(
    model: str,
    train: Train,
    system: VehicleSystem,
    settings: SolverSettings,
    passages: list[Passage],
    x_out: NDArray[np.float64],
    static_m: float,
    base_info: dict[str, object],
    envelope: tuple[Bridge, EnvelopePoints] | None = None,
) -> list[Response]:
    out = []
    for ps in passages:
        info = dict(base_info)
        info["n_steps"] = ps.n_steps
        vehicle = _vehicle_outputs(ps, system, info)
        if envelope is not None and ps.envelope is not None:
            out.append(
                _envelope_response(model, train, settings, ps, x_out, info, vehicle, envelope)
            )
            continue
        out.append(
            Response(
                model=model,
                train=train.name,
                speed_m_s=ps.speed_m_s,
                x_m=x_out,
                time_s=ps.time_s,
                displacement_m=ps.displacement_m,
                velocity_m_s=ps.velocity_m_s,
                acceleration_m_s2=ps.acceleration_m_s2,
                max_displacement_m=ps.max_displacement_m,
                time_of_max_displacement_s=ps.time_of_max_displacement_s,
                max_acceleration_m_s2=ps.max_acceleration_m_s2,
                time_of_max_acceleration_s=ps.time_of_max_acceleration_s,
                static_displacement_m=static_m,
                vehicle=vehicle,
                settings=settings,
                info=info,
            )
        )
    return out


def _envelope_response(
    model: str,
    train: Train,
    settings: SolverSettings,
    ps: Passage,
    x_out: NDArray[np.float64],
    info: dict[str, object],
    vehicle: VehicleResponse | None,
    envelope: tuple[Bridge, EnvelopePoints],
) -> Response:
    """A Response whose maxima are the governing values of the per-span envelopes."""
    bridge, points = envelope
    assert ps.envelope is not None
    spans, piers = span_and_pier_maxima(bridge, train, points, ps.envelope)
    gov = governing(spans)
    info.update(gov.info)
    return Response(
        model=model,
        train=train.name,
        speed_m_s=ps.speed_m_s,
        x_m=x_out,
        time_s=ps.time_s,
        displacement_m=ps.displacement_m,
        velocity_m_s=ps.velocity_m_s,
        acceleration_m_s2=ps.acceleration_m_s2,
        max_displacement_m=gov.max_displacement_m,
        time_of_max_displacement_s=gov.time_of_max_displacement_s,
        max_acceleration_m_s2=gov.max_acceleration_m_s2,
        time_of_max_acceleration_s=gov.time_of_max_acceleration_s,
        static_displacement_m=gov.static_displacement_m,
        vehicle=vehicle,
        settings=settings,
        info=info,
        bending_moment_nm=ps.bending_moment_nm,
        spans=spans,
        piers=piers,
    )


IGNORED_IRREGULARITY = (
    "settings.irregularity is ignored by the moving_load model (a moving load does not feel "
    "the rail; use moving_mass, sprung_mass or vbi)"
)


def ignored_irregularity_notes(settings: SolverSettings) -> tuple[str, ...]:
    """For models that do not feel the rail: warn (``warnings.warn``) when a profile is set and
    return the note for ``Response.info["warnings"]``."""
    if settings.irregularity is None:
        return ()
    check_irregularity(settings.irregularity)
    warnings.warn(IGNORED_IRREGULARITY, UserWarning, stacklevel=3)
    return (IGNORED_IRREGULARITY,)


def approach_length(settings: SolverSettings) -> float:
    """``settings.approach_m`` validated: a finite distance ≥ 0 [m]."""
    return vd.non_negative("settings.approach_m", settings.approach_m, unit="m")


def _rail(
    settings: SolverSettings,
    use_irregularity: bool,
    speeds: NDArray[np.float64],
    vehicle_frequencies_hz: ArrayLike,
) -> tuple[RailProfile | None, NDArray[np.float64]]:
    """The profile the wheels feel (None: smooth or not felt) and the frequencies the time
    step must resolve (the vehicles' and the rail excitation's)."""
    profile = check_irregularity(settings.irregularity)
    freqs = np.asarray(vehicle_frequencies_hz, dtype=float).ravel()
    if profile is None or not use_irregularity:
        return None, freqs
    f_rail = profile_frequency_hz(profile, float(speeds.max()))
    return profile, (np.append(freqs, f_rail) if f_rail > 0 else freqs)


def _path_range(
    train: Train,
    front_x0_m: float,
    speeds: NDArray[np.float64],
    n_steps: NDArray[np.int64],
    dt: float,
) -> tuple[float, float]:
    """Range of x the wheels cover: the last axle at the start to the first axle at the end."""
    x_from = front_x0_m - float(np.max(train.positions_m))
    x_to = front_x0_m + float(np.max(speeds * (n_steps * dt)))
    return x_from, x_to


def run_passages(
    model: str,
    bridge: Bridge,
    train: Train,
    system: VehicleSystem,
    speeds_m_s: ArrayLike,
    settings: SolverSettings,
    *,
    vehicle_frequencies_hz: ArrayLike = (),
    info: dict[str, object] | None = None,
    front_x0_m: float = 0.0,
    basis: BridgeBasis | None = None,
    use_irregularity: bool = True,
    notes: tuple[str, ...] = (),
) -> list[Response]:
    """Passages of ``train`` (as ``system``) over ``bridge`` at each speed (module docstring).

    The first axle starts at ``front_x0_m − settings.approach_m``. ``basis`` overrides
    ``make_basis(bridge, settings)`` (e.g. a viaduct of simple spans); ``use_irregularity``
    False ignores ``settings.irregularity`` (moving loads); ``notes`` join
    ``info["warnings"]``.
    """
    speeds = check_speeds(speeds_m_s)
    own_basis = basis is None
    basis = make_basis(bridge, settings) if basis is None else basis
    x0 = front_x0_m - approach_length(settings)
    profile, freqs = _rail(settings, use_irregularity, speeds, vehicle_frequencies_hz)
    step = choose_time_step(basis, speeds, train.positions_m, settings, freqs)
    free = free_vibration_time(basis, settings)
    n_steps = passage_steps(basis.length_m + train.length_m - x0, speeds, free, step.dt)
    if profile is not None:
        check_coverage(profile, *_path_range(train, x0, speeds, n_steps, step.dt))
    x_mid = bridge.reference_x_m if (own_basis and not bridge.is_single_span) else None
    x_out = output_points(basis, settings, x_mid)
    static = bridge.max_static_deflection(train)[0]
    env_on = wants_envelopes(bridge, settings.envelopes)
    points = envelope_points(bridge, settings.envelope_points_per_span) if env_on else None
    request = envelope_request(bridge, points) if points is not None else None
    passages = _integrate(
        basis, system, speeds, step.dt, n_steps, x_out, x0, settings, profile, x_mid, request
    )
    _check_finite(model, passages)
    base_info = bridge_info(basis, step, free, settings, profile, info, notes, request is not None)
    env = (bridge, points) if points is not None else None
    return _responses(model, train, system, settings, passages, x_out, static, base_info, env)


def bridge_info(
    basis: BridgeBasis,
    step: TimeStep,
    free_s: float,
    settings: SolverSettings,
    profile: RailProfile | None,
    info: dict[str, object] | None,
    notes: tuple[str, ...] = (),
    envelopes: bool = False,
) -> dict[str, object]:
    """``Response.info`` of a passage over the bridge (before its per-passage entries)."""
    base_info: dict[str, object] = {
        "time_step_s": step.dt,
        "time_step_rule": step.rule,
        "fastest_frequency_hz": step.fastest_frequency_hz,
        "discretisation": basis.kind,
        "n_coordinates": basis.n,
        "acceleration_cutoff_hz": basis.cutoff_hz,
        "free_vibration_s": free_s,
        **basis.info,
    }
    if info:
        base_info.update(info)
    if profile is not None:
        base_info["irregularity"] = type(profile).__name__
    if step.warnings or notes:
        base_info["warnings"] = tuple(notes) + step.warnings
    base_info["kernel"] = _kernel_note(settings, envelopes)
    return base_info


def _kernel_note(settings: SolverSettings, envelopes: bool) -> str:
    """Which path integrated the passage (envelopes and moments: numpy only)."""
    if envelopes:
        return "numpy (envelopes and bending moments are formed on the numpy path only)"
    return "compiled" if use_compiled(settings.kernel) else "numpy"


def _integrate(
    basis: BridgeBasis,
    system: VehicleSystem,
    speeds: NDArray[np.float64],
    dt: float,
    n_steps: NDArray[np.int64],
    x_out: NDArray[np.float64],
    front_x0_m: float,
    settings: SolverSettings,
    profile: RailProfile | None,
    x_mid_m: float | None = None,
    envelope: EnvelopeRequest | None = None,
) -> list[Passage]:
    return integrate(
        basis,
        system,
        speeds,
        dt,
        n_steps,
        x_out_m=x_out,
        x_mid_m=x_mid_m,
        envelope=envelope,
        convective=bool(settings.convective_terms),
        keep_histories=settings.keep_histories,
        front_x0_m=front_x0_m,
        profile=profile,
        compiled=use_compiled(settings.kernel) and envelope is None,
    )


def run_on_rigid_track(
    model: str,
    train: Train,
    system: VehicleSystem,
    speed_m_s: float,
    distance_m: float,
    settings: SolverSettings,
    *,
    vehicle_frequencies_hz: ArrayLike = (),
    info: dict[str, object] | None = None,
) -> Response:
    """The vehicles on rigid ground (no bridge): the plain-track baseline.

    The first axle starts ``settings.approach_m`` before x = 0 and travels to x =
    ``distance_m`` (no free vibration is added); the rail is ``settings.irregularity`` (None →
    smooth: the vehicles stay in their static state). Histories are always kept
    (``time_s``, vehicle histories); the deck outputs are empty (``x_m`` has no points).
    """
    speeds = check_speeds([speed_m_s])
    dist = vd.positive("distance_m", distance_m, unit="m")
    basis = rigid_basis()
    x0 = -approach_length(settings)
    profile, freqs = _rail(settings, True, speeds, vehicle_frequencies_hz)
    step = choose_time_step(basis, speeds, train.positions_m, settings, freqs)
    n_steps = passage_steps(dist - x0, speeds, 0.0, step.dt)
    if profile is not None:
        check_coverage(profile, *_path_range(train, x0, speeds, n_steps, step.dt))
    st = replace(settings, keep_histories=True, output_x_m=())
    x_out = np.zeros(0)
    passages = _integrate(basis, system, speeds, step.dt, n_steps, x_out, x0, st, profile)
    base_info = track_info(step, dist, profile, info)
    return _responses(model, train, system, st, passages, x_out, math.nan, base_info)[0]


def track_info(
    step: TimeStep, distance_m: float, profile: RailProfile | None, info: dict[str, object] | None
) -> dict[str, object]:
    """``Response.info`` of a run on rigid ground (before its per-passage entries)."""
    base_info: dict[str, object] = {
        "time_step_s": step.dt,
        "time_step_rule": step.rule,
        "fastest_frequency_hz": step.fastest_frequency_hz,
        "discretisation": "rigid",
        "n_coordinates": 0,
        "distance_m": distance_m,
        **(info or {}),
    }
    if profile is not None:
        base_info["irregularity"] = type(profile).__name__
    if step.warnings:
        base_info["warnings"] = step.warnings
    return base_info
