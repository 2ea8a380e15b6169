"""Moving-load model, modal discretisation: the exact solution of every modal equation.

Paper §2.1, eq. (1)–(3), generalised to N modes and every axle. For mode n (φ_n = sin nπx/L,
ω_n = (nπ/L)²√(EI/m̄), damping ratio ζ of the bridge for every mode) the generalised coordinate obeys

    q_n'' + 2ζω_n q_n' + ω_n² q_n = c Σ_j P_j sin(nπ x_j(t)/L) [0 ≤ x_j ≤ L],   c = 2/(m̄L),

with x_j(t) = v t − p_j (time origin: first axle on the left bearing). With Ω_n = nπv/L the force
of axle j while on the span is Im(c P_j e^{−iΩ_n t_j} e^{iΩ_n t}) (t_j = p_j/v), so between two
*events* (an axle entering at s = v t = p_j or leaving at s = p_j + L) the modal force of the whole
train is ``Im(S e^{iΩt}) = A sin Ωt + B cos Ωt`` with S constant. The response is then, exactly,

    q_n(t) = Im(H S_e e^{iΩt}) + Re(Y_e e^{λ(t − t_e)}),   H = 1/(ω² − Ω² + 2iζωΩ),
    λ = −ζω + iω√(1 − ζ²),

i.e. the steady (particular) part of eq. (3) plus a homogeneous part whose complex amplitude Y_e
is carried from event to event (it decays between events and receives at each event the free
vibration that keeps q and q' continuous). This includes the transient of eq. (3) and the free
vibration after the last axle has left. The ordering of the events in s does not depend on the
speed, which lets every quantity below be vectorised over speeds, events and modes.

Maxima (midspan) are found without missing peaks between samples: the response is sampled on a
uniform grid (plus the passage end and, for acceleration, the event times where the jerk jumps),
every interval whose samples could hide the maximum is found from a rigorous bound on the
interpolation error (|q_n''| ≤ Ω_n²|H S| + ω_n²|Y| per mode), and those intervals are re-sampled
finely with the exact solution and polished by a parabolic step. The remaining bound is reported
in ``Response.info`` (``max_displacement_error_bound_m``, ``max_acceleration_error_bound_m_s2``).

Static reference: ``bridge.max_static_deflection(train)`` (exact statics, not modal-truncated).

Several spans (continuous girders, viaducts) or ``settings.envelopes``: :func:`solve_many` and
:func:`maxima_many` hand over to the same exact solution on the girder's exact modes
(:mod:`bridgecheck.solvers.moving_load_segments`), which also gives the per-span and per-pier
maxima and the bending moments (:mod:`bridgecheck.solvers.envelopes`).

Two paths compute the same numbers (``settings.kernel``, as for the time-stepped models): this
module's vectorised numpy (the reference) and the compiled loops of
:mod:`bridgecheck.solvers.moving_load_kernel` (event tables, coarse pass, point values and
refinement speed by speed, without the samples × modes temporaries); they agree within 1e-12
relative (tests/solvers/test_moving_load_kernel.py). A sweep decides ``"auto"`` once
(:func:`bridgecheck.analysis.sweeps.sweep_many`: the compiled loops from 2,000 passages).

A moving load does not feel the rail: ``settings.irregularity`` is ignored with a warning, and
``settings.approach_m`` changes nothing (the bridge is at rest until the first axle arrives;
histories start at t = 0).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.envelopes import PierMaxima, SpanMaxima, wants_envelopes
from bridgecheck.solvers.passages import ignored_irregularity_notes

__all__ = ["MAX_SPEED_M_S", "ModalMaxima", "evaluate_history", "maxima_many", "solve", "solve_many"]

MODEL = "moving_load"
#: The one speed limit [m/s] (:data:`bridgecheck.model.validate.SPEED_LIMIT_M_S`).
MAX_SPEED_M_S = v.SPEED_LIMIT_M_S
#: Coarse sampling: samples per period of the highest mode kept in the coarse pass.
_COARSE_PER_PERIOD = 6.0
#: Fine re-sampling: samples per period of the highest mode of the quantity refined.
_FINE_PER_PERIOD = 8.0
#: Coarse samples per internal block (memory control: ~ block × modes × 16 B per array).
_BLOCK_SAMPLES = 400_000
#: Undamped resonance Ω_n = ω_n: the degenerate case is solved with this tiny damping ratio on
#: that mode only (relative change of the answer ~1e-7; the exact limit is continuous in ζ).
_ZETA_FLOOR = 1e-7
#: Coarse pass with every displacement mode (True) or only the acceleration modes (False,
#: the omitted modes are bounded and added exactly at the candidate points).
_COARSE_ALL_MODES = False


# ---------------------------------------------------------------------------- settings helpers
@dataclass(frozen=True)
class _Modes:
    """Mode bookkeeping for one bridge + settings."""

    n: NDArray[np.float64]  # retained modes 1..N (as floats)
    omega: NDArray[np.float64]  # ω_n
    acc: NDArray[np.bool_]  # modes in the deck-acceleration set
    phi_mid: NDArray[np.float64]  # φ_n(L/2), exact zeros for even n
    dt: float  # coarse sampling step [s]


def _modes(bridge: Bridge, settings: SolverSettings) -> _Modes:
    n_modes = (
        bridge.n_modes
        if settings.n_modes is None
        else v.integer("settings.n_modes", settings.n_modes, 1, 200)
    )
    n = np.arange(1, n_modes + 1, dtype=float)
    omega = np.asarray(bridge.circular_frequency(n), dtype=float).reshape(-1)
    cutoff = (
        bridge.acceleration_cutoff_hz()
        if settings.acceleration_cutoff_hz is None
        else v.positive(
            "settings.acceleration_cutoff_hz", settings.acceleration_cutoff_hz, unit="Hz"
        )
    )
    f = omega / (2 * np.pi)
    acc = f <= cutoff * (1 + 1e-12)
    acc[0] = True  # at least the first mode (modes_below convention)
    k = np.arange(1, n_modes + 1)
    phi = np.where(k % 2 == 1, np.where((k // 2) % 2 == 0, 1.0, -1.0), 0.0)  # sin(nπ/2)
    # coarse grid resolves the acceleration modes (all of which are evaluated exactly on it)
    f_top = float(f[acc & (phi != 0)].max()) if np.any(acc & (phi != 0)) else float(f[0])
    dt = 1.0 / (_COARSE_PER_PERIOD * f_top)
    if settings.time_step_s is not None:
        dt = v.positive("settings.time_step_s", settings.time_step_s, unit="s", maximum=1.0)
    return _Modes(n=n, omega=omega, acc=acc, phi_mid=phi, dt=dt)


def _free_time(bridge: Bridge, settings: SolverSettings) -> float:
    if settings.free_vibration_s is None:
        return 2.0 / bridge.first_frequency_hz
    return v.non_negative("settings.free_vibration_s", settings.free_vibration_s, unit="s")


def _speeds(speeds_m_s: ArrayLike) -> NDArray[np.float64]:
    """The speeds [m/s] as floats, each checked (:func:`bridgecheck.model.validate.speed_m_s`;
    a float array inside the limits is checked at once)."""
    if isinstance(speeds_m_s, np.ndarray) and speeds_m_s.dtype == np.float64:
        flat = np.atleast_1d(speeds_m_s)
        if flat.ndim == 1 and np.all((flat > 0.0) & (flat <= MAX_SPEED_M_S)):
            return flat.copy()
    arr = np.atleast_1d(np.asarray(speeds_m_s, dtype=object))
    out = np.empty(arr.shape[0], dtype=float)
    for i, s in enumerate(arr.ravel()):
        val = s.item() if isinstance(s, np.generic) else s
        out[i] = v.speed_m_s("speed_m_s", val)
    return out


# ---------------------------------------------------------------------------- event tables
@dataclass
class _Tables:
    """Exact modal state at every event, for a set of speeds (arrays (nv, E, M))."""

    speeds: NDArray[np.float64]  # (nv,)
    s_e: NDArray[np.float64]  # (E,) event positions of the front axle [m]
    t_end: NDArray[np.float64]  # (nv,) passage end [s]
    Omega: NDArray[np.float64]  # (nv, M)
    lam_v: NDArray[np.complex128]  # (nv, M) λ_n (per speed only differs on degenerate modes)
    C: NDArray[np.complex128]  # (nv, E, M) particular amplitude after event e
    Y: NDArray[np.complex128]  # (nv, E, M) homogeneous amplitude just after event e
    P_amp: NDArray[np.float64]  # (nv, M) max_e |C|
    Q_amp: NDArray[np.float64]  # (nv, M) max_e |Y|
    #: evaluate with the compiled loops (:mod:`bridgecheck.solvers.moving_load_kernel`)
    compiled: bool = False
    #: threads the compiled loops share the speeds between
    threads: int = 1

    def kernel_tables(self) -> tuple[NDArray[np.generic], ...]:
        """``(speeds, s_e, Omega, lam_v, C, Y)`` C-contiguous, the compiled loops' ``tb``."""
        return tuple(
            np.ascontiguousarray(a)
            for a in (self.speeds, self.s_e, self.Omega, self.lam_v, self.C, self.Y)
        )


def _tables(
    bridge: Bridge,
    train: Train,
    speeds: NDArray[np.float64],
    modes: _Modes,
    t_free: float,
    compiled: bool = False,
    threads: int = 1,
) -> _Tables:
    L = bridge.span_m
    p = train.positions_m
    P = train.loads_n
    na = p.size
    s_all = np.concatenate([p, p + L])
    order = np.argsort(s_all, kind="stable")
    s_e = s_all[order]
    entry = order < na
    axle = np.where(entry, order, order - na)
    n = modes.n
    c = 2.0 / (bridge.mass_kg_per_m * L)
    # g_e,n: jump of the modal force amplitude in the frame of the event (real)
    sign_exit = -np.cos(n * np.pi)  # −(−1)^n
    g = c * P[axle][:, None] * np.where(entry[:, None], 1.0, sign_exit[None, :])  # (E, M)
    dS = (np.where(entry, 1.0, -1.0) * c * P[axle])[:, None] * np.exp(
        -1j * n[None, :] * np.pi * p[axle][:, None] / L
    )
    S = np.cumsum(dS, axis=0)  # (E, M), speed independent
    # exact cancellation after the last exit (all axles off): the force is identically zero
    S[-1, :] = 0.0
    omega = modes.omega
    zeta = np.full_like(omega, float(bridge.damping_ratio))
    Omega = speeds[:, None] * n[None, :] * np.pi / L  # (nv, M)
    den = omega[None, :] ** 2 - Omega**2 + 2j * zeta[None, :] * omega[None, :] * Omega
    degenerate = np.abs(den) < 1e-9 * omega[None, :] ** 2
    if np.any(degenerate):
        zfix = np.where(degenerate, np.maximum(zeta[None, :], _ZETA_FLOOR), zeta[None, :])
        den = omega[None, :] ** 2 - Omega**2 + 2j * zfix * omega[None, :] * Omega
        zeta_v = zfix
    else:
        zeta_v = np.broadcast_to(zeta[None, :], Omega.shape)
    H = 1.0 / den  # (nv, M)
    lam_v = omega[None, :] * (-zeta_v + 1j * np.sqrt(1.0 - zeta_v**2))  # (nv, M)
    wd = lam_v.imag
    z = -H.imag + 1j * (Omega * H.real + zeta_v * omega[None, :] * H.imag) / wd
    t_e = s_e[None, :] / speeds[:, None]  # (nv, E)
    t_end = (s_e[-1] / speeds) + t_free
    if compiled:
        from bridgecheck.solvers import moving_load_kernel as mk

        lam_c = np.ascontiguousarray(np.broadcast_to(lam_v, Omega.shape))
        amplitudes = mk.event_amplitudes(
            np.ascontiguousarray(H), S, np.ascontiguousarray(g), z, lam_c, t_e, threads
        )
        return _Tables(speeds, s_e, t_end, Omega, lam_c, *amplitudes, True, threads)
    C = H[:, None, :] * S[None, :, :]
    Z = g[None, :, :] * z[:, None, :]
    Y: NDArray[np.complex128] = np.empty_like(Z, dtype=np.complex128)
    Y[:, 0, :] = Z[:, 0, :]
    decay = np.exp(lam_v[:, None, :] * np.diff(t_e, axis=1)[:, :, None])  # (nv, E-1, M)
    for e in range(1, s_e.size):
        Y[:, e, :] = Y[:, e - 1, :] * decay[:, e - 1, :] + Z[:, e, :]
    return _Tables(
        speeds=speeds,
        s_e=s_e,
        t_end=t_end,
        Omega=Omega,
        lam_v=lam_v,
        C=C,
        Y=Y,
        P_amp=np.abs(C).max(axis=1),
        Q_amp=np.abs(Y).max(axis=1),
    )


def _modal_at(
    tab: _Tables,
    iv: NDArray[np.intp],
    t: NDArray[np.float64],
    cols: NDArray[np.intp],
    derivs: tuple[int, ...] = (0,),
) -> list[NDArray[np.float64]]:
    """Exact modal q, q', q'' (as requested by ``derivs``) at points (speed index, time).

    Returns arrays (n_points, len(cols)). Zero for t < 0.
    """
    vel = tab.speeds[iv]
    g = np.searchsorted(tab.s_e, vel * t, side="right") - 1
    before = g < 0
    g = np.maximum(g, 0)
    tg = tab.s_e[g] / vel
    Om = tab.Omega[iv][:, cols]
    lam = tab.lam_v[iv][:, cols]
    Pp = tab.C[iv, g][:, cols] * np.exp(1j * Om * t[:, None])
    Qh = tab.Y[iv, g][:, cols] * np.exp(lam * (t - tg)[:, None])
    out = []
    for d in derivs:
        # d-th derivative: Im((iΩ)^d C e^{iΩt}) + Re(λ^d Y e^{λτ})
        r = ((1j * Om) ** d * Pp).imag + (lam**d * Qh).real
        r[before] = 0.0
        out.append(r)
    return out


# ---------------------------------------------------------------------------- bounds
def _interp_bound(
    tab: _Tables, h: float, cols: NDArray[np.intp], phi: NDArray[np.float64], order: int
) -> NDArray[np.float64]:
    """Per speed: bound on (value between two samples ≤ h apart) − (larger sample value).

    Linear-interpolation bound per mode: min(h²/8·max|q''|, 2·max|q|) with
    |q| ≤ |HS| + |Y| and |q''| ≤ Ω²|HS| + ω²|Y| (order 0); for acceleration (order 2) the same
    with one more factor Ω² / ω² (q'' is continuous; its kinks sit at the event samples).
    """
    Om2 = tab.Omega[:, cols] ** 2
    w2 = np.abs(tab.lam_v[:, cols]) ** 2
    Pm = tab.P_amp[:, cols]
    Qm = tab.Q_amp[:, cols]
    if order == 0:
        amp = Pm + Qm
        curv = Om2 * Pm + w2 * Qm
    else:
        amp = Om2 * Pm + w2 * Qm
        curv = Om2**2 * Pm + w2**2 * Qm
    per_mode = np.minimum(h * h / 8.0 * curv, 2.0 * amp)
    return per_mode @ np.abs(phi)


# ---------------------------------------------------------------------------- coarse pass
@dataclass(frozen=True)
class _CoarseGrid:
    """Flat layout of the coarse samples t = k·dt (k < n_samples[i]) of every speed i, each
    sample attributed to the last event before it ("owner" rows of the event tables)."""

    n_samples: NDArray[np.intp]  # (nv,) K_i
    offsets: NDArray[np.intp]  # (nv+1,) start of each speed in the flat arrays
    owner: NDArray[np.intp]  # flat (speed·E + event) index of the events owning samples
    owner_speed: NDArray[np.intp]  # speed of each owner
    owner_first_k: NDArray[np.intp]  # first sample index k of each owner
    owner_event_t: NDArray[np.float64]  # event time of each owner
    run: NDArray[np.intp]  # samples owned by each owner
    steps_after_event: NDArray[np.intp]  # per flat sample: k − owner_first_k
    sample_speed: NDArray[np.intp]  # per flat sample: its speed


def _coarse_grid(tab: _Tables, dt: float) -> _CoarseGrid:
    n_events = tab.s_e.size
    n_samples = np.floor(tab.t_end / dt + 1e-9).astype(np.intp) + 1
    offsets = np.concatenate([[0], np.cumsum(n_samples)])
    total = int(offsets[-1])
    t_event = tab.s_e[None, :] / tab.speeds[:, None]
    k_event = np.ceil(t_event / dt - 1e-12).astype(np.intp)  # first sample at or after it
    owner = np.flatnonzero((k_event < n_samples[:, None]).ravel())  # in time order
    first_flat = (offsets[:-1, None] + k_event).ravel()[owner]
    run = np.diff(np.append(first_flat, total))
    owner_speed = owner // n_events
    return _CoarseGrid(
        n_samples=n_samples,
        offsets=offsets,
        owner=owner,
        owner_speed=owner_speed,
        owner_first_k=k_event.ravel()[owner],
        owner_event_t=t_event.ravel()[owner],
        run=run,
        steps_after_event=np.arange(total, dtype=np.intp) - np.repeat(first_flat, run),
        sample_speed=np.repeat(owner_speed, run),
    )


def _coarse_modal_parts(
    tab: _Tables, grid: _CoarseGrid, dt: float, cols: NDArray[np.intp]
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Particular ``C e^{iΩt}`` and homogeneous ``Y e^{λ(t − t_e)}`` parts at every coarse
    sample (flat, modes ``cols``), by powers of e^{iΩdt} and e^{λdt} tabulated per speed."""
    n_speeds, n_events = tab.speeds.size, tab.s_e.size
    # per speed the longest run of samples after one event → tables of e^{iΩ m dt}, e^{λ m dt}
    longest = np.maximum.reduceat(grid.steps_after_event, grid.offsets[:-1])
    table_offsets = np.concatenate([[0], np.cumsum(longest + 1)])
    table_speed = np.repeat(np.arange(n_speeds), longest + 1)
    table_m = np.arange(int(table_offsets[-1])) - table_offsets[:-1][table_speed]
    Om = tab.Omega[:, cols]
    lam = tab.lam_v[:, cols]
    rotation = np.exp(1j * Om[table_speed] * (table_m * dt)[:, None])  # (T, M)
    decay = np.exp(lam[table_speed] * (table_m * dt)[:, None])  # (T, M)
    C_own = tab.C[:, :, cols].reshape(n_speeds * n_events, cols.size)[grid.owner]
    Y_own = tab.Y[:, :, cols].reshape(n_speeds * n_events, cols.size)[grid.owner]
    k_dt = grid.owner_first_k * dt
    sp = grid.owner_speed
    particular_0 = C_own * np.exp(1j * Om[sp] * k_dt[:, None])  # at each owner's first sample
    homogeneous_0 = Y_own * np.exp(lam[sp] * (k_dt - grid.owner_event_t)[:, None])
    table_index = grid.steps_after_event + np.repeat(table_offsets[:-1][sp], grid.run)
    particular = np.repeat(particular_0, grid.run, axis=0)
    particular *= np.take(rotation, table_index, axis=0)
    homogeneous = np.repeat(homogeneous_0, grid.run, axis=0)
    homogeneous *= np.take(decay, table_index, axis=0)
    return particular, homogeneous


def _coarse(
    tab: _Tables,
    dt: float,
    cols: NDArray[np.intp],
    phi_y: NDArray[np.float64],
    phi_a: NDArray[np.float64],
    n_squared: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp], NDArray[np.intp]]:
    """Sample |y| and |a| at t = k·dt (k < K_i) for every speed, from precomputed tables.

    ``y = Σ φ_n q_n`` and ``a = Σ φ_n q_n''`` with ``q'' = −Ω_n² Im(C e^{iΩt}) + Re(λ² Y e^{λτ})``
    and ``Ω_n² = n² Ω_1²``. Returns (abs_y, abs_a, offsets, K): flat arrays over (speed, k).
    """
    grid = _coarse_grid(tab, dt)
    particular, homogeneous = _coarse_modal_parts(tab, grid, dt, cols)
    p_im = particular.imag
    h_re = homogeneous.real
    y = p_im @ phi_y + h_re @ phi_y
    if np.any(phi_a != 0):
        omega1_sq = tab.Omega[:, 0] ** 2
        lam_sq = tab.lam_v[:, cols] ** 2  # λ² per speed (differs only on degenerate modes)
        a = -(omega1_sq[grid.sample_speed]) * (p_im @ (n_squared * phi_a))
        if np.all(lam_sq == lam_sq[:1]):
            a += h_re @ (lam_sq[0].real * phi_a) - homogeneous.imag @ (lam_sq[0].imag * phi_a)
        else:
            ls = lam_sq[grid.sample_speed]
            a += (ls.real * h_re - ls.imag * homogeneous.imag) @ phi_a
    else:
        a = np.zeros(grid.steps_after_event.size)
    return np.abs(y), np.abs(a), grid.offsets, grid.n_samples


# ---------------------------------------------------------------------------- maxima engine
@dataclass(frozen=True)
class ModalMaxima:
    """Array-level result of :func:`maxima_many` (one entry per speed, midspan, SI)."""

    speeds_m_s: NDArray[np.float64]
    max_displacement_m: NDArray[np.float64]
    time_of_max_displacement_s: NDArray[np.float64]
    max_acceleration_m_s2: NDArray[np.float64]
    time_of_max_acceleration_s: NDArray[np.float64]
    displacement_error_bound_m: NDArray[np.float64]
    acceleration_error_bound_m_s2: NDArray[np.float64]
    static_displacement_m: float
    n_windows_displacement: NDArray[np.float64]  # diagnostics: refined windows per speed
    n_stage1_points: NDArray[np.float64]  # diagnostics: stage-1 candidate points
    n_modes: int
    n_acceleration_modes: int
    time_step_s: float
    spans: tuple[tuple[SpanMaxima, ...], ...] = ()  # per speed (envelopes: several spans)
    piers: tuple[tuple[PierMaxima, ...], ...] = ()


def _group_best(
    iv: NDArray[np.intp], val: NDArray[np.float64], t: NDArray[np.float64], nv: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
    """Per speed index (``iv`` sorted, non-decreasing): max value, its time and its position
    in the input (first occurrence; −1 where a speed has no entry)."""
    best = np.full(nv, -np.inf)
    tb = np.zeros(nv)
    pos = np.full(nv, -1, dtype=np.intp)
    if val.size:
        flag = np.empty(iv.size, dtype=bool)
        flag[0] = True
        flag[1:] = iv[1:] != iv[:-1]
        starts = np.flatnonzero(flag)
        mx = np.maximum.reduceat(val, starts)
        grp = np.cumsum(flag) - 1
        hit = np.flatnonzero(val == mx[grp])
        gh = grp[hit]
        firsts = np.ones(hit.size, dtype=bool)
        firsts[1:] = gh[1:] != gh[:-1]
        sel = hit[firsts]
        ids = iv[sel]
        best[ids] = val[sel]
        tb[ids] = t[sel]
        pos[ids] = sel
    return best, tb, pos


def _refine(
    tab: _Tables,
    cols: NDArray[np.intp],
    phi: NDArray[np.float64],
    deriv: int,
    cand_iv: NDArray[np.intp],
    cand_t: NDArray[np.float64],
    half: float,
    h: float,
    best_in: NDArray[np.float64],
    t_in: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Fine exact re-sampling of windows [t−half, t+half] and a Newton polish of the best."""
    nv = tab.speeds.size
    if cand_iv.size == 0:
        return best_in, t_in
    n_fine = math.ceil(2 * half / h) + 1
    u = np.linspace(-1.0, 1.0, n_fine)
    if tab.compiled:
        from bridgecheck.solvers import moving_load_kernel as mk

        return mk.refine(
            tab.kernel_tables(), cols, tab.t_end, phi, deriv, cand_iv, cand_t, half, h, u,
            best_in, t_in,
        )  # fmt: skip
    lo = np.maximum(cand_t - half, 0.0)
    hi = np.minimum(cand_t + half, tab.t_end[cand_iv])
    centre = 0.5 * (lo + hi)
    radius = 0.5 * (hi - lo)
    fine_t = (centre[:, None] + radius[:, None] * u[None, :]).ravel()
    fine_iv = np.repeat(cand_iv, n_fine)
    best = best_in.copy()
    t_best = t_in.copy()
    values = _modal_sum(tab, fine_iv, fine_t, cols, phi, deriv)
    b, tb, pos = _group_best(fine_iv, np.abs(values), fine_t, nv)
    better = b > best
    best[better] = b[better]
    t_best[better] = tb[better]
    sel = np.flatnonzero(pos >= 0)
    if sel.size:
        pv, tv = _newton_polish(tab, cols, phi, deriv, sel, fine_t[pos[sel]], values[pos[sel]], h)
        better = pv > best[sel]
        best[sel[better]] = pv[better]
        t_best[sel[better]] = tv[better]
    return best, t_best


def _modal_sum(
    tab: _Tables,
    iv: NDArray[np.intp],
    t: NDArray[np.float64],
    cols: NDArray[np.intp],
    phi: NDArray[np.float64],
    deriv: int,
) -> NDArray[np.float64]:
    """``Σ_n φ_n q_n^(deriv)(t)`` at points (speed, t), in memory-bounded chunks (one
    compiled loop when ``tab.compiled``)."""
    if tab.compiled:
        from bridgecheck.solvers import moving_load_kernel as mk

        return mk.modal_sum(tab.kernel_tables(), cols, phi, deriv, iv, t)
    chunk = max(1, _BLOCK_SAMPLES // max(1, cols.size))
    values = np.empty(t.size)
    for s in range(0, t.size, chunk):
        (q,) = _modal_at(tab, iv[s : s + chunk], t[s : s + chunk], cols, (deriv,))
        values[s : s + chunk] = q @ phi
    return values


def _modal_sum_unique(
    tab: _Tables,
    iv: NDArray[np.intp],
    t: NDArray[np.float64],
    cols: NDArray[np.intp],
    phi: NDArray[np.float64],
    deriv: int,
) -> NDArray[np.float64]:
    """:func:`_modal_sum` evaluating each distinct (speed, t) point once (neighbouring grid
    points of adjacent candidates coincide); the same values."""
    if not tab.compiled or t.size < 2:
        return _modal_sum(tab, iv, t, cols, phi, deriv)
    order = np.lexsort((t, iv))
    iv_s, t_s = iv[order], t[order]
    new = np.ones(t.size, dtype=bool)
    new[1:] = (iv_s[1:] != iv_s[:-1]) | (t_s[1:] != t_s[:-1])
    first = np.flatnonzero(new)
    values = _modal_sum(tab, iv_s[first], t_s[first], cols, phi, deriv)
    out = np.empty(t.size)
    out[order] = values[np.cumsum(new) - 1]
    return out


def _newton_polish(
    tab: _Tables,
    cols: NDArray[np.intp],
    phi: NDArray[np.float64],
    deriv: int,
    speeds_idx: NDArray[np.intp],
    t0: NDArray[np.float64],
    v0: NDArray[np.float64],
    h: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Four Newton steps on f′ = 0 from each speed's best fine sample (kept within ±h of it);
    returns |f| and t at the polished points (the caller keeps them only where they improve)."""
    tv = t0.copy()
    sign = np.sign(v0)
    lo = np.maximum(t0 - h, 0.0)
    hi = np.minimum(t0 + h, tab.t_end[speeds_idx])
    iv = speeds_idx.astype(np.intp)
    for _ in range(4):
        d1, d2 = _modal_at(tab, iv, tv, cols, (deriv + 1, deriv + 2))
        f1 = (d1 @ phi) * sign
        f2 = (d2 @ phi) * sign
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(f2 < 0, -f1 / f2, 0.0)
        tv = np.clip(tv + np.nan_to_num(step), lo, hi)
    (q,) = _modal_at(tab, iv, tv, cols, (deriv,))
    return np.abs(q @ phi), tv


@dataclass(frozen=True)
class _ModeSets:
    """Which modes each stage of :func:`_maxima_tables` evaluates (midspan, φ ≠ 0 only)."""

    disp: NDArray[np.intp]  # every mode with φ(L/2) ≠ 0: the full displacement
    acc: NDArray[np.intp]  # those kept for deck acceleration
    coarse: NDArray[np.intp]  # the modes sampled on the coarse grid
    phi_disp: NDArray[np.float64]
    phi_acc: NDArray[np.float64]
    phi_coarse_disp: NDArray[np.float64]
    phi_coarse_acc: NDArray[np.float64]  # φ on the coarse modes that are acceleration modes
    n_squared_coarse: NDArray[np.float64]
    omitted: NDArray[np.intp]  # displacement modes left out of the coarse pass


def _mode_sets(modes: _Modes) -> _ModeSets:
    disp = np.flatnonzero(modes.phi_mid != 0)
    acc = np.flatnonzero((modes.phi_mid != 0) & modes.acc)
    if acc.size == 0:
        acc = disp[:1]
    coarse = disp if _COARSE_ALL_MODES else acc
    return _ModeSets(
        disp=disp,
        acc=acc,
        coarse=coarse,
        phi_disp=modes.phi_mid[disp],
        phi_acc=modes.phi_mid[acc],
        phi_coarse_disp=modes.phi_mid[coarse],
        phi_coarse_acc=np.where(np.isin(coarse, acc), modes.phi_mid[coarse], 0.0),
        n_squared_coarse=modes.n[coarse] ** 2,
        omitted=np.setdiff1d(disp, coarse),
    )


@dataclass(frozen=True)
class _Bounds:
    """Per speed: interpolation bounds on the coarse grid and the omitted-mode bound B."""

    coarse_disp: NDArray[np.float64]  # bound_C(dt): coarse-mode displacement
    full_disp: NDArray[np.float64]  # bound_full(dt): all-mode displacement
    acc: NDArray[np.float64]  # bound_a(dt)
    omitted: NDArray[np.float64]  # B = Σ_{n∉C} |φ_n| (|HS| + |Y|)


def _bounds(tab: _Tables, modes: _Modes, ms: _ModeSets) -> _Bounds:
    dt = modes.dt
    omitted = (
        (tab.P_amp[:, ms.omitted] + tab.Q_amp[:, ms.omitted]) @ np.abs(modes.phi_mid[ms.omitted])
        if ms.omitted.size
        else np.zeros(tab.speeds.size)
    )
    return _Bounds(
        coarse_disp=_interp_bound(tab, dt, ms.coarse, ms.phi_coarse_disp, 0),
        full_disp=_interp_bound(tab, dt, ms.disp, ms.phi_disp, 0),
        acc=_interp_bound(tab, dt, ms.acc, ms.phi_acc, 2),
        omitted=omitted,
    )


@dataclass(frozen=True)
class _ExtraPoints:
    """Acceleration at the event times (the jerk jumps there) and at the passage end, and the
    displacement at the passage end (these points are off the coarse grid)."""

    acc_speed: NDArray[np.intp]  # flat (speed, E+1) layout
    acc_t: NDArray[np.float64]
    acc_abs: NDArray[np.float64]  # (nv, E+1)
    end_disp: NDArray[np.float64]  # (nv,) all displacement modes
    end_coarse_disp: NDArray[np.float64]  # (nv,) coarse modes only


def _extra_points(tab: _Tables, ms: _ModeSets) -> _ExtraPoints:
    nv, n_events = tab.speeds.size, tab.s_e.size
    acc_speed = np.repeat(np.arange(nv), n_events + 1)
    acc_t = np.concatenate(
        [tab.s_e[None, :] / tab.speeds[:, None], tab.t_end[:, None]], axis=1
    ).ravel()
    acc_t = np.minimum(acc_t, np.repeat(tab.t_end, n_events + 1))
    # q'' just after each event from the event tables: e^{iΩ_n t_e} = e^{inπ s_e/L} does not
    # depend on the speed, and the homogeneous part is Y_e itself
    rot = np.exp(
        1j * np.pi * tab.s_e[:, None] * (tab.Omega[0, ms.acc] / (np.pi * tab.speeds[0]))[None, :]
    )
    all_speeds = np.arange(nv)
    if tab.compiled:
        from bridgecheck.solvers import moving_load_kernel as mk

        a_event = mk.event_accelerations(tab.kernel_tables(), ms.acc, rot, ms.phi_acc)
        a_end = _modal_sum(tab, all_speeds, tab.t_end, ms.acc, ms.phi_acc, 2)
        end_disp = _modal_sum(tab, all_speeds, tab.t_end, ms.disp, ms.phi_disp, 0)
        end_coarse = _modal_sum(tab, all_speeds, tab.t_end, ms.coarse, ms.phi_coarse_disp, 0)
    else:
        om2 = tab.Omega[:, ms.acc] ** 2
        lam2 = tab.lam_v[:, ms.acc] ** 2
        qdd_event = (
            -om2[:, None, :] * (tab.C[:, :, ms.acc] * rot[None, :, :]).imag
            + (lam2[:, None, :] * tab.Y[:, :, ms.acc]).real
        )
        a_event = qdd_event @ ms.phi_acc
        (qdd_end,) = _modal_at(tab, all_speeds, tab.t_end, ms.acc, (2,))
        a_end = qdd_end @ ms.phi_acc
        (q_end,) = _modal_at(tab, all_speeds, tab.t_end, ms.disp, (0,))
        end_disp = q_end @ ms.phi_disp
        end_coarse = q_end[:, np.searchsorted(ms.disp, ms.coarse)] @ ms.phi_coarse_disp
    acc_abs = np.abs(np.concatenate([a_event, a_end[:, None]], axis=1))
    return _ExtraPoints(
        acc_speed=acc_speed,
        acc_t=acc_t,
        acc_abs=acc_abs,
        end_disp=end_disp,
        end_coarse_disp=end_coarse,
    )


@dataclass
class _CoarseResult:
    """Outcome of the coarse pass: running bests and the candidate points of both stages."""

    best_coarse_disp: NDArray[np.float64]
    best_acc: NDArray[np.float64]
    t_best_acc: NDArray[np.float64]
    disp_speed: list[NDArray[np.intp]]  # stage-1 displacement candidates (speed, k)
    disp_k: list[NDArray[np.intp]]
    acc_speed: list[NDArray[np.intp]]  # acceleration candidates (speed, t)
    acc_t: list[NDArray[np.float64]]


def _speed_blocks(n_samples: NDArray[np.intp], capacity: int) -> list[slice]:
    """Consecutive speeds grouped so that each block holds ≤ ``capacity`` coarse samples."""
    blocks, start, nv = [], 0, n_samples.size
    while start < nv:
        stop, total = start, 0
        while stop < nv and (stop == start or total + n_samples[stop] <= capacity):
            total += int(n_samples[stop])
            stop += 1
        blocks.append(slice(start, stop))
        start = stop
    return blocks


def _coarse_pass(
    tab: _Tables, modes: _Modes, ms: _ModeSets, bd: _Bounds, ex: _ExtraPoints
) -> _CoarseResult:
    """Coarse samples of the coarse modes, block by block: running bests and candidates.

    Stage 1 displacement candidates: |y_C| ≥ best_C − bound_C − 2B. Acceleration candidates:
    |a| ≥ best_a − bound_a (|a| is exact on the grid: the coarse modes include the acceleration
    modes).
    """
    dt = modes.dt
    nv = tab.speeds.size
    n_samples = np.floor(tab.t_end / dt + 1e-9).astype(np.intp) + 1
    res = _CoarseResult(
        best_coarse_disp=np.abs(ex.end_coarse_disp),
        best_acc=np.zeros(nv),
        t_best_acc=np.zeros(nv),
        disp_speed=[],
        disp_k=[],
        acc_speed=[],
        acc_t=[],
    )
    if tab.compiled:
        return _coarse_pass_compiled(tab, modes, ms, bd, ex, res)
    capacity = max(1, _BLOCK_SAMPLES // max(1, ms.coarse.size))
    for blk in _speed_blocks(n_samples, capacity):
        first = blk.start
        sub = _subtables(tab, blk)
        abs_y, abs_a, off, counts = _coarse(
            sub, dt, ms.coarse, ms.phi_coarse_disp, ms.phi_coarse_acc, ms.n_squared_coarse
        )
        speed = np.repeat(np.arange(blk.stop - first), counts)
        k = np.arange(abs_y.size) - off[:-1][speed]
        best_y = np.maximum(np.maximum.reduceat(abs_y, off[:-1]), res.best_coarse_disp[blk])
        best_a = np.maximum(np.maximum.reduceat(abs_a, off[:-1]), ex.acc_abs[blk].max(axis=1))
        res.best_coarse_disp[blk] = best_y
        threshold_y = best_y - bd.coarse_disp[blk] - 2.0 * bd.omitted[blk]
        hit_y = np.flatnonzero(abs_y >= threshold_y[speed])
        res.disp_speed.append(speed[hit_y] + first)
        res.disp_k.append(k[hit_y])
        hit_a = np.flatnonzero(abs_a >= (best_a - bd.acc[blk])[speed])
        res.acc_speed.append(speed[hit_a] + first)
        res.acc_t.append(k[hit_a] * dt)
        grid_best_a, grid_t_a, _ = _group_best(speed, abs_a, k * dt, blk.stop - first)
        res.best_acc[blk] = grid_best_a
        res.t_best_acc[blk] = grid_t_a
    return res


def _coarse_pass_compiled(
    tab: _Tables, modes: _Modes, ms: _ModeSets, bd: _Bounds, ex: _ExtraPoints, res: _CoarseResult
) -> _CoarseResult:
    """:func:`_coarse_pass` in one compiled loop over the speeds (no blocks needed: nothing
    of size samples × modes is stored)."""
    from bridgecheck.solvers import moving_load_kernel as mk

    lam_sq = tab.lam_v[:, ms.coarse] ** 2
    phi_a = ms.phi_coarse_acc
    w = np.stack([ms.phi_coarse_disp, ms.n_squared_coarse * phi_a])
    w_h = np.ascontiguousarray(np.stack([lam_sq.real * phi_a, lam_sq.imag * phi_a], axis=1))
    bounds = np.stack([bd.coarse_disp, 2.0 * bd.omitted, bd.acc])
    best_y, best_a, t_best_a, dy_speed, dy_k, da_speed, da_k = mk.coarse_pass(
        tab.kernel_tables(), ms.coarse, tab.t_end, modes.dt, w, w_h,
        tab.Omega[:, 0] ** 2, res.best_coarse_disp, ex.acc_abs.max(axis=1), bounds,
        tab.threads,
    )  # fmt: skip
    res.best_coarse_disp = best_y
    res.best_acc = best_a
    res.t_best_acc = t_best_a
    res.disp_speed.append(dy_speed)
    res.disp_k.append(dy_k)
    res.acc_speed.append(da_speed)
    res.acc_t.append(da_k * modes.dt)
    return res


@dataclass(frozen=True)
class _DisplacementWindows:
    speed: NDArray[np.intp]  # window centres kept for the fine pass
    t: NDArray[np.float64]
    best: NDArray[np.float64]  # best full displacement found so far, per speed
    t_best: NDArray[np.float64]
    stage1_speed: NDArray[np.intp]  # all stage-1 points (diagnostics)


def _displacement_windows(
    tab: _Tables, modes: _Modes, ms: _ModeSets, bd: _Bounds, ex: _ExtraPoints, cr: _CoarseResult
) -> _DisplacementWindows:
    """Stage 2: the full displacement at each stage-1 point and its two grid neighbours; a
    window is kept only if max(|y| at p−, p, p+) + bound_full reaches the best full value."""
    dt = modes.dt
    n_samples = np.floor(tab.t_end / dt + 1e-9).astype(np.intp) + 1
    grid_speed = np.concatenate(cr.disp_speed)
    grid_k = np.concatenate(cr.disp_k)
    threshold = cr.best_coarse_disp - bd.coarse_disp - 2.0 * bd.omitted
    end_speed = np.flatnonzero(np.abs(ex.end_coarse_disp) >= threshold)
    t_p = np.concatenate([grid_k * dt, tab.t_end[end_speed]])
    speed_p = np.concatenate([grid_speed, end_speed]).astype(np.intp)
    is_end = np.concatenate([np.zeros(grid_k.size, bool), np.ones(end_speed.size, bool)])
    k_p = np.concatenate([grid_k, n_samples[end_speed]])  # the end sits after grid point K−1
    t_lo = np.where(k_p >= 1, (k_p - 1) * dt, t_p)
    t_lo = np.where(is_end, (n_samples[speed_p] - 1) * dt, t_lo)
    t_hi = np.where(
        is_end, t_p, np.where(k_p + 1 < n_samples[speed_p], (k_p + 1) * dt, tab.t_end[speed_p])
    )
    n_p = t_p.size
    pts_t = np.concatenate([t_p, t_lo, t_hi])
    pts_speed = np.concatenate([speed_p, speed_p, speed_p])
    values = np.abs(_modal_sum_unique(tab, pts_speed, pts_t, ms.disp, ms.phi_disp, 0))
    o = np.lexsort((pts_t, pts_speed))
    best, t_best, _ = _group_best(pts_speed[o], values[o], pts_t[o], tab.speeds.size)
    end_better = np.abs(ex.end_disp) > best
    best[end_better] = np.abs(ex.end_disp[end_better])
    t_best[end_better] = tab.t_end[end_better]
    upper = (
        np.maximum(np.maximum(values[:n_p], values[n_p : 2 * n_p]), values[2 * n_p :])
        + bd.full_disp[speed_p]
    )
    keep = upper >= best[speed_p]
    speed_w, t_w = _dedupe(speed_p[keep], t_p[keep], dt)
    return _DisplacementWindows(
        speed=speed_w, t=t_w, best=best, t_best=t_best, stage1_speed=speed_p
    )


def _acceleration_windows(
    tab: _Tables, modes: _Modes, bd: _Bounds, ex: _ExtraPoints, cr: _CoarseResult
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """The event and end points join the running best and, within bound_a of it, the
    candidates; returns the deduplicated window centres (speed, t)."""
    nv, n_events = tab.speeds.size, tab.s_e.size
    j = ex.acc_abs.argmax(axis=1)
    val = ex.acc_abs[np.arange(nv), j]
    better = val > cr.best_acc
    cr.best_acc[better] = val[better]
    cr.t_best_acc[better] = ex.acc_t.reshape(nv, n_events + 1)[np.arange(nv), j][better]
    hit = np.flatnonzero(ex.acc_abs.ravel() >= (cr.best_acc - bd.acc)[ex.acc_speed])
    cr.acc_speed.append(ex.acc_speed[hit])
    cr.acc_t.append(ex.acc_t[hit])
    return _dedupe(np.concatenate(cr.acc_speed), np.concatenate(cr.acc_t), modes.dt)


def _maxima_tables(tab: _Tables, modes: _Modes) -> dict[str, NDArray[np.float64]]:
    """Midspan maxima of |y| and |a| for every speed of ``tab`` (see the module docstring).

    Coarse pass on the grid t = k·dt with the acceleration modes C (so |a| is exact there) and
    the partial displacement y_C. Displacement candidates in two stages:
    (1) grid points with |y_C| ≥ best_C − bound_C(dt) − 2·B, B = Σ_{n∉C}|φ_n|(|HS|+|Y|) bounds
        the omitted modes; (2) at those points and their neighbours the full displacement is
        evaluated exactly and a window is kept only if max(|y| at p−, p, p+) + bound_full(dt)
        reaches the best full value. Kept windows [t_p − dt, t_p + dt] are re-sampled finely
        and polished by Newton steps (exact derivatives). Acceleration: candidates among grid
        points and event times (where the jerk jumps) within bound_a(dt) of the best.
    """
    nv = tab.speeds.size
    dt = modes.dt
    ms = _mode_sets(modes)
    bd = _bounds(tab, modes, ms)
    ex = _extra_points(tab, ms)
    cr = _coarse_pass(tab, modes, ms, bd, ex)
    dw = _displacement_windows(tab, modes, ms, bd, ex, cr)
    acc_speed, acc_t = _acceleration_windows(tab, modes, bd, ex, cr)
    # fine refinement: at least 8 samples per period of the highest mode of each quantity
    f_y = float(modes.omega[ms.disp].max() / (2 * np.pi))
    h_y = min(dt / 8.0, 1.0 / (_FINE_PER_PERIOD * f_y))
    f_a = float(modes.omega[ms.acc].max() / (2 * np.pi))
    h_a = min(dt / 8.0, 1.0 / (_FINE_PER_PERIOD * f_a))
    best_y, t_y = _refine(tab, ms.disp, ms.phi_disp, 0, dw.speed, dw.t, dt, h_y, dw.best, dw.t_best)
    best_a, t_a = _refine(
        tab, ms.acc, ms.phi_acc, 2, acc_speed, acc_t, dt, h_a, cr.best_acc, cr.t_best_acc
    )
    return {
        "max_displacement_m": best_y,
        "time_of_max_displacement_s": t_y,
        "max_acceleration_m_s2": best_a,
        "time_of_max_acceleration_s": t_a,
        "displacement_error_bound_m": _interp_bound(tab, h_y, ms.disp, ms.phi_disp, 0),
        "acceleration_error_bound_m_s2": _interp_bound(tab, h_a, ms.acc, ms.phi_acc, 2),
        "n_windows_displacement": np.bincount(dw.speed, minlength=nv).astype(float),
        "n_stage1_points": np.bincount(dw.stage1_speed, minlength=nv).astype(float),
    }


def _dedupe(
    iv: NDArray[np.intp], t: NDArray[np.float64], dt: float
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Sort candidate window centres by (speed, time) and drop exact duplicates."""
    if iv.size == 0:
        return iv, t
    order = np.lexsort((t, iv))
    iv, t = iv[order], t[order]
    keep = np.ones(iv.size, dtype=bool)
    keep[1:] = (iv[1:] != iv[:-1]) | (np.abs(t[1:] - t[:-1]) > 1e-12)
    return iv[keep], t[keep]


def _subtables(tab: _Tables, sl: slice) -> _Tables:
    return _Tables(
        speeds=tab.speeds[sl],
        s_e=tab.s_e,
        t_end=tab.t_end[sl],
        Omega=tab.Omega[sl],
        lam_v=tab.lam_v[sl],
        C=tab.C[sl],
        Y=tab.Y[sl],
        P_amp=tab.P_amp[sl],
        Q_amp=tab.Q_amp[sl],
        compiled=tab.compiled,
        threads=tab.threads,
    )


def maxima_many(
    bridge: Bridge, train: Train, speeds_m_s: ArrayLike, settings: SolverSettings | None = None
) -> ModalMaxima:
    """Midspan maxima (displacement, deck acceleration) for many speeds, exactly, vectorised.

    This is the engine of the (corrected) moving-load model: no time stepping, the exact modal
    solution evaluated on a coarse grid plus exact local refinement (see module docstring).
    """
    settings = SolverSettings() if settings is None else settings
    _check_settings(settings)
    speeds = _speeds(speeds_m_s)
    if wants_envelopes(bridge, settings.envelopes):
        return _girder_maxima(bridge, train, speeds, settings)
    modes = _modes(bridge, settings)
    t_free = _free_time(bridge, settings)
    static = _static(bridge, train)
    n_all, n_acc = int(modes.n.size), int(modes.acc.sum())
    keep = modes.phi_mid != 0  # even modes vanish at midspan: not needed for maxima
    modes = _Modes(
        n=modes.n[keep],
        omega=modes.omega[keep],
        acc=modes.acc[keep],
        phi_mid=modes.phi_mid[keep],
        dt=modes.dt,
    )
    out: dict[str, list[NDArray[np.float64]]] = {}
    compiled = _use_compiled(settings)
    threads = _threads(speeds.size) if compiled else 1
    # bound memory of the event tables: (speeds × events × modes) complex, a few arrays
    E = 2 * train.n_axles
    per = max(1, int(4_000_000 // max(1, E * modes.n.size)))
    for s in range(0, speeds.size, per):
        tab = _tables(bridge, train, speeds[s : s + per], modes, t_free, compiled, threads)
        res = _maxima_tables(tab, modes)
        for k, val in res.items():
            out.setdefault(k, []).append(val)
    cat = {k: np.concatenate(val) for k, val in out.items()}
    bad = ~(np.isfinite(cat["max_displacement_m"]) & np.isfinite(cat["max_acceleration_m_s2"]))
    if np.any(bad):
        raise SolverError(f"moving_load (modal): non-finite response; speeds {speeds[bad][:5]} m/s")
    return ModalMaxima(
        speeds_m_s=speeds,
        static_displacement_m=float(static),
        n_modes=n_all,
        n_acceleration_modes=n_acc,
        time_step_s=modes.dt,
        max_displacement_m=cat["max_displacement_m"],
        time_of_max_displacement_s=cat["time_of_max_displacement_s"],
        max_acceleration_m_s2=cat["max_acceleration_m_s2"],
        time_of_max_acceleration_s=cat["time_of_max_acceleration_s"],
        displacement_error_bound_m=cat["displacement_error_bound_m"],
        acceleration_error_bound_m_s2=cat["acceleration_error_bound_m_s2"],
        n_windows_displacement=cat["n_windows_displacement"],
        n_stage1_points=cat["n_stage1_points"],
    )


def _girder_maxima(
    bridge: Bridge, train: Train, speeds: NDArray[np.float64], settings: SolverSettings
) -> ModalMaxima:
    """:class:`ModalMaxima` of the envelope engine (several spans, or envelopes asked for):
    the governing values per speed and the per-span / per-pier maxima
    (:mod:`bridgecheck.solvers.envelopes`)."""
    from bridgecheck.solvers.moving_load_segments import girder_responses

    res = girder_responses(bridge, train, speeds, replace(settings, keep_histories=False))
    nan = np.full(speeds.size, np.nan)
    first = res[0].info

    def col(name: str) -> NDArray[np.float64]:
        return np.array([float(getattr(r, name)) for r in res])

    return ModalMaxima(
        speeds_m_s=speeds,
        max_displacement_m=col("max_displacement_m"),
        time_of_max_displacement_s=col("time_of_max_displacement_s"),
        max_acceleration_m_s2=col("max_acceleration_m_s2"),
        time_of_max_acceleration_s=col("time_of_max_acceleration_s"),
        displacement_error_bound_m=nan,
        acceleration_error_bound_m_s2=nan.copy(),
        static_displacement_m=float(res[0].static_displacement_m),
        n_windows_displacement=nan.copy(),
        n_stage1_points=nan.copy(),
        n_modes=int(cast(int, first["n_modes"])),
        n_acceleration_modes=int(cast(int, first["n_acceleration_modes"])),
        time_step_s=float(cast(float, first["coarse_time_step_s"])),
        spans=tuple(r.spans for r in res),
        piers=tuple(r.piers for r in res),
    )


def _use_compiled(settings: SolverSettings) -> bool:
    """``settings.kernel`` → the compiled loops (:mod:`bridgecheck.solvers.moving_load_kernel`)
    or the numpy path, as for the VBI (:func:`bridgecheck.solvers.kernel.use_compiled`)."""
    from bridgecheck.solvers.kernel import use_compiled

    return use_compiled(settings.kernel)


def _threads(n_speeds: int) -> int:
    """Threads the compiled loops share the speeds of one call between: one. (Two threads,
    :func:`bridgecheck.solvers.kernel.kernel_threads`, measured slower on the shared 2-core
    machine: HSLM-A1…A10 × 451 speeds 0.44 s against 0.36 s on one thread; the numbers are
    the same either way.)"""
    del n_speeds
    return 1


@functools.lru_cache(maxsize=64)
def _static(bridge: Bridge, train: Train) -> float:
    """Exact maximum static midspan deflection (cached: it does not depend on the speed)."""
    return float(bridge.max_static_deflection(train)[0])


def _check_settings(settings: SolverSettings) -> None:
    if not isinstance(settings, SolverSettings):
        raise InputError("settings", type(settings).__name__, "a SolverSettings instance")
    if settings.discretisation != "modal":
        raise InputError(
            "settings.discretisation",
            settings.discretisation,
            "'modal' for bridgecheck.solvers.moving_load (use model module "
            "moving_load_fe or solvers.solve(..., settings) for 'fe')",
        )


# ---------------------------------------------------------------------------- histories
def evaluate_history(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    time_s: ArrayLike,
    x_m: ArrayLike | None = None,
    settings: SolverSettings | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Exact displacement, velocity and acceleration at times ``time_s`` and points ``x_m``.

    Arrays (n_t, n_x). Displacement and velocity use all retained modes, acceleration the modes
    up to the acceleration cut-off. Zero before t = 0 (causality).
    """
    settings = SolverSettings() if settings is None else settings
    modes = _modes(bridge, settings)
    speed = _speeds([speed_m_s])
    tab = _tables(bridge, train, speed, modes, _free_time(bridge, settings))
    xs = np.atleast_1d(np.asarray([bridge.span_m / 2] if x_m is None else x_m, dtype=float))
    for j, x in enumerate(xs):
        v.in_range(f"settings.output_x_m[{j}]", float(x), 0.0, bridge.span_m, unit="m")
    t = np.asarray(time_s, dtype=float).ravel()
    phi = np.sin(modes.n[None, :] * np.pi * xs[:, None] / bridge.span_m)  # (n_x, M)
    cols = np.arange(modes.n.size)
    y = np.empty((t.size, xs.size))
    vel = np.empty_like(y)
    acc = np.empty_like(y)
    chunk = max(1, _BLOCK_SAMPLES // modes.n.size)
    phi_a = phi * modes.acc[None, :]
    for s in range(0, t.size, chunk):
        tt = t[s : s + chunk]
        q, qd, qdd = _modal_at(tab, np.zeros(tt.size, dtype=np.intp), tt, cols, (0, 1, 2))
        y[s : s + chunk] = q @ phi.T
        vel[s : s + chunk] = qd @ phi.T
        acc[s : s + chunk] = qdd @ phi_a.T
    return y, vel, acc


def _history_step(bridge: Bridge, settings: SolverSettings, modes: _Modes) -> float:
    if settings.time_step_s is not None:
        return modes.dt
    f_max = float(modes.omega.max() / (2 * np.pi))
    return min(1e-3, 1.0 / (10.0 * f_max))


# ---------------------------------------------------------------------------- public API
def solve_many(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float] | ArrayLike,
    settings: SolverSettings | None = None,
) -> list[Response]:
    """One :class:`Response` per speed; maxima from the vectorised exact engine.

    Histories are added per speed when ``settings.keep_histories`` is true.
    """
    settings = SolverSettings() if settings is None else settings
    notes = ignored_irregularity_notes(settings) if isinstance(settings, SolverSettings) else ()
    if isinstance(settings, SolverSettings) and wants_envelopes(bridge, settings.envelopes):
        _check_settings(settings)
        from bridgecheck.solvers.moving_load_segments import girder_responses

        return girder_responses(bridge, train, _speeds(speeds_m_s), settings, notes)
    mx = maxima_many(bridge, train, speeds_m_s, settings)
    out = []
    for i, sp in enumerate(mx.speeds_m_s):
        out.append(_response(bridge, train, float(sp), settings, mx, i, notes))
    return out


def solve(
    bridge: Bridge, train: Train, speed_m_s: float, settings: SolverSettings | None = None
) -> Response:
    """Passage of ``train`` at ``speed_m_s`` [m/s]: exact modal moving-load solution."""
    return solve_many(bridge, train, [speed_m_s], settings)[0]


def _response(
    bridge: Bridge,
    train: Train,
    speed: float,
    settings: SolverSettings,
    mx: ModalMaxima,
    i: int,
    notes: tuple[str, ...] = (),
) -> Response:
    modes = _modes(bridge, settings)
    xs = np.asarray(
        settings.output_x_m if settings.output_x_m else (bridge.span_m / 2,), dtype=float
    )
    t_hist: NDArray[np.float64] | None = None
    y = vel = acc = None
    if settings.keep_histories:
        dt = _history_step(bridge, settings, modes)
        t_end = (train.length_m + bridge.span_m) / speed + _free_time(bridge, settings)
        grid = np.arange(math.floor(t_end / dt + 1e-9) + 1) * dt
        if grid[-1] < t_end - 1e-12:
            grid = np.append(grid, t_end)
        t_hist = np.asarray(grid, dtype=float)
        y, vel, acc = evaluate_history(bridge, train, speed, t_hist, xs, settings)
    info: dict[str, object] = {
        "discretisation": "modal",
        "method": "exact modal solution, event propagation",
        "n_modes": mx.n_modes,
        "n_acceleration_modes": mx.n_acceleration_modes,
        "coarse_time_step_s": mx.time_step_s,
        "max_displacement_error_bound_m": float(mx.displacement_error_bound_m[i]),
        "max_acceleration_error_bound_m_s2": float(mx.acceleration_error_bound_m_s2[i]),
    }
    if notes:
        info["warnings"] = notes
    return Response(
        model=MODEL,
        train=train.name,
        speed_m_s=speed,
        x_m=xs,
        time_s=t_hist,
        displacement_m=y,
        velocity_m_s=vel,
        acceleration_m_s2=acc,
        max_displacement_m=float(mx.max_displacement_m[i]),
        time_of_max_displacement_s=float(mx.time_of_max_displacement_s[i]),
        max_acceleration_m_s2=float(mx.max_acceleration_m_s2[i]),
        time_of_max_acceleration_s=float(mx.time_of_max_acceleration_s[i]),
        static_displacement_m=mx.static_displacement_m,
        settings=settings,
        info=info,
    )
