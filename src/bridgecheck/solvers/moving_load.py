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
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings

__all__ = ["MAX_SPEED_M_S", "ModalMaxima", "evaluate_history", "maxima_many", "solve", "solve_many"]

MODEL = "moving_load"
#: Sanity limit of the speed [m/s] (900 km/h): beyond it the input is certainly a unit error.
MAX_SPEED_M_S = 250.0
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
    arr = np.atleast_1d(np.asarray(speeds_m_s, dtype=object))
    out = np.empty(arr.shape[0], dtype=float)
    for i, s in enumerate(arr.ravel()):
        val = s.item() if isinstance(s, np.generic) else s
        out[i] = v.positive(
            "speed_m_s",
            val,
            unit="m/s",
            maximum=MAX_SPEED_M_S,
            hint_max="900 km/h; is the speed in km/h where m/s was meant?",
        )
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


def _tables(
    bridge: Bridge, train: Train, speeds: NDArray[np.float64], modes: _Modes, t_free: float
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
    C = H[:, None, :] * S[None, :, :]
    Z = g[None, :, :] * z[:, None, :]
    t_e = s_e[None, :] / speeds[:, None]  # (nv, E)
    Y = np.empty_like(Z)
    Y[:, 0, :] = Z[:, 0, :]
    decay = np.exp(lam_v[:, None, :] * np.diff(t_e, axis=1)[:, :, None])  # (nv, E-1, M)
    for e in range(1, s_e.size):
        Y[:, e, :] = Y[:, e - 1, :] * decay[:, e - 1, :] + Z[:, e, :]
    t_end = (s_e[-1] / speeds) + t_free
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
def _coarse(
    tab: _Tables,
    dt: float,
    cols: NDArray[np.intp],
    phi_y: NDArray[np.float64],
    phi_a: NDArray[np.float64],
    nsq: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp], NDArray[np.intp]]:
    """Sample |y| and |a| at t = k·dt (k < K_i) for every speed, from precomputed tables.

    Returns (abs_y, abs_a, offsets, K): flat arrays over (speed, k).
    """
    nv = tab.speeds.size
    E = tab.s_e.size
    K = np.floor(tab.t_end / dt + 1e-9).astype(np.intp) + 1
    off = np.concatenate([[0], np.cumsum(K)])
    N = int(off[-1])
    t_e = tab.s_e[None, :] / tab.speeds[:, None]
    k_e = np.ceil(t_e / dt - 1e-12).astype(np.intp)
    valid = k_e < K[:, None]
    rows = np.flatnonzero(valid.ravel())  # events that own samples, in order
    kabs = (off[:-1, None] + k_e).ravel()[rows]  # first flat sample of each
    seg = np.diff(np.append(kabs, N))  # samples owned by each event row
    iv_r = rows // E
    m = np.arange(N, dtype=np.intp) - np.repeat(kabs, seg)
    iv_s = np.repeat(iv_r, seg)
    # per speed the longest run of samples after one event → per-speed tables ρ^m, r^m
    mmax = np.maximum.reduceat(m, off[:-1])
    roff = np.concatenate([[0], np.cumsum(mmax + 1)])
    T = int(roff[-1])
    iv_tab = np.repeat(np.arange(nv), mmax + 1)
    m_tab = np.arange(T) - roff[:-1][iv_tab]
    Om = tab.Omega[:, cols]
    lam = tab.lam_v[:, cols]
    rho = np.exp(1j * Om[iv_tab] * (m_tab * dt)[:, None])  # (T, M)
    rdec = np.exp(lam[iv_tab] * (m_tab * dt)[:, None])  # (T, M)
    Cf = tab.C[:, :, cols].reshape(nv * E, cols.size)[rows]
    Yf = tab.Y[:, :, cols].reshape(nv * E, cols.size)[rows]
    ke_f = k_e.ravel()[rows]
    te_f = t_e.ravel()[rows]
    Cp = Cf * np.exp(1j * Om[iv_r] * (ke_f * dt)[:, None])  # particular, at sample k_e
    Wh = Yf * np.exp(lam[iv_r] * (ke_f * dt - te_f)[:, None])  # homogeneous, at sample k_e
    ti = m + np.repeat(roff[:-1][iv_r], seg)
    Pp = np.repeat(Cp, seg, axis=0)
    Pp *= np.take(rho, ti, axis=0)
    Qh = np.repeat(Wh, seg, axis=0)
    Qh *= np.take(rdec, ti, axis=0)
    Pim = Pp.imag
    Qre = Qh.real
    y = Pim @ phi_y + Qre @ phi_y
    if np.any(phi_a != 0):
        Om1sq = tab.Omega[:, 0] ** 2
        l2 = lam**2  # λ² per speed (differs only on degenerate modes)
        a = -(Om1sq[iv_s]) * (Pim @ (nsq * phi_a))
        if np.all(l2 == l2[:1]):
            a += Qre @ (l2[0].real * phi_a) - Qh.imag @ (l2[0].imag * phi_a)
        else:
            ls = l2[iv_s]
            a += (ls.real * Qre - ls.imag * Qh.imag) @ phi_a
    else:
        a = np.zeros(N)
    return np.abs(y), np.abs(a), off, K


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
    """Fine exact re-sampling of windows [t−half, t+half] and a parabolic polish."""
    nv = tab.speeds.size
    if cand_iv.size == 0:
        return best_in, t_in
    nf = int(math.ceil(2 * half / h)) + 1
    u = np.linspace(-1.0, 1.0, nf)
    lo = np.maximum(cand_t - half, 0.0)
    hi = np.minimum(cand_t + half, tab.t_end[cand_iv])
    mid = 0.5 * (lo + hi)
    rad = 0.5 * (hi - lo)
    tt = (mid[:, None] + rad[:, None] * u[None, :]).ravel()
    ii = np.repeat(cand_iv, nf)
    best = best_in.copy()
    tb = t_in.copy()
    chunk = max(1, _BLOCK_SAMPLES // max(1, cols.size))
    vals = np.empty(tt.size)
    for s in range(0, tt.size, chunk):
        (q,) = _modal_at(tab, ii[s : s + chunk], tt[s : s + chunk], cols, (deriv,))
        vals[s : s + chunk] = q @ phi
    av = np.abs(vals)
    b, tbest, pos = _group_best(ii, av, tt, nv)
    better = b > best
    best[better] = b[better]
    tb[better] = tbest[better]
    # Newton polish (f' = 0) from each speed's best fine sample, kept only where it improves
    sel = np.flatnonzero(pos >= 0)
    if sel.size:
        pp = pos[sel]
        t0 = tt[pp]
        tv = t0.copy()
        sgn = np.sign(vals[pp])
        lo_w = np.maximum(t0 - h, 0.0)
        hi_w = np.minimum(t0 + h, tab.t_end[sel])
        isel = sel.astype(np.intp)
        for _ in range(4):
            d1, d2 = _modal_at(tab, isel, tv, cols, (deriv + 1, deriv + 2))
            f1 = (d1 @ phi) * sgn
            f2 = (d2 @ phi) * sgn
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(f2 < 0, -f1 / f2, 0.0)
            tv = np.clip(tv + np.nan_to_num(step), lo_w, hi_w)
        (q,) = _modal_at(tab, isel, tv, cols, (deriv,))
        pv = np.abs(q @ phi)
        better = pv > best[sel]
        best[sel[better]] = pv[better]
        tb[sel[better]] = tv[better]
    return best, tb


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
    E = tab.s_e.size
    mid_cols = np.flatnonzero(modes.phi_mid != 0)
    acc_cols = np.flatnonzero((modes.phi_mid != 0) & modes.acc)
    if acc_cols.size == 0:
        acc_cols = mid_cols[:1]
    phi_y = modes.phi_mid[mid_cols]
    phi_acc = modes.phi_mid[acc_cols]
    cols = mid_cols if _COARSE_ALL_MODES else acc_cols
    phi_yc = modes.phi_mid[cols]
    phi_ac = np.where(np.isin(cols, acc_cols), modes.phi_mid[cols], 0.0)
    nsq = modes.n[cols] ** 2
    omitted = np.setdiff1d(mid_cols, cols)
    B = (
        (tab.P_amp[:, omitted] + tab.Q_amp[:, omitted]) @ np.abs(modes.phi_mid[omitted])
        if omitted.size
        else np.zeros(nv)
    )
    margin_c = _interp_bound(tab, dt, cols, phi_yc, 0)
    margin_full = _interp_bound(tab, dt, mid_cols, phi_y, 0)
    margin_a = _interp_bound(tab, dt, acc_cols, phi_acc, 2)
    # extra points: event times (acceleration kinks) and the passage end
    ex_iv = np.repeat(np.arange(nv), E + 1)
    ex_t = np.concatenate(
        [tab.s_e[None, :] / tab.speeds[:, None], tab.t_end[:, None]], axis=1
    ).ravel()
    ex_t = np.minimum(ex_t, np.repeat(tab.t_end, E + 1))
    # q'' just after each event from the event tables: e^{iΩ_n t_e} = e^{inπ s_e/L} does not
    # depend on the speed, and the homogeneous part is Y_e itself
    rot = np.exp(
        1j * np.pi * tab.s_e[:, None] * (tab.Omega[0, acc_cols] / (np.pi * tab.speeds[0]))[None, :]
    )
    Om2 = tab.Omega[:, acc_cols] ** 2
    l2 = tab.lam_v[:, acc_cols] ** 2
    Ca = tab.C[:, :, acc_cols]
    Ya = tab.Y[:, :, acc_cols]
    qdd_e = -Om2[:, None, :] * (Ca * rot[None, :, :]).imag + (l2[:, None, :] * Ya).real
    (qa_end,) = _modal_at(tab, np.arange(nv), tab.t_end, acc_cols, (2,))
    ex_a = np.abs(np.concatenate([qdd_e @ phi_acc, (qa_end @ phi_acc)[:, None]], axis=1))
    (qe,) = _modal_at(tab, np.arange(nv), tab.t_end, mid_cols, (0,))
    end_full = qe @ phi_y
    end_c = qe[:, np.searchsorted(mid_cols, cols)] @ phi_yc
    K = np.floor(tab.t_end / dt + 1e-9).astype(np.intp) + 1
    best_c = np.abs(end_c)
    best_a = np.zeros(nv)
    ta = np.zeros(nv)
    s1_iv: list[NDArray[np.intp]] = []
    s1_k: list[NDArray[np.intp]] = []
    ca_iv: list[NDArray[np.intp]] = []
    ca_t: list[NDArray[np.float64]] = []
    cap = max(1, _BLOCK_SAMPLES // max(1, cols.size))
    start = 0
    while start < nv:
        stop, tot = start, 0
        while stop < nv and (stop == start or tot + K[stop] <= cap):
            tot += int(K[stop])
            stop += 1
        sub = _subtables(tab, slice(start, stop))
        ay, aa, off, Ks = _coarse(sub, dt, cols, phi_yc, phi_ac, nsq)
        iv_s = np.repeat(np.arange(stop - start), Ks)
        k_s = np.arange(ay.size) - off[:-1][iv_s]
        by = np.maximum(np.maximum.reduceat(ay, off[:-1]), best_c[start:stop])
        ba = np.maximum(np.maximum.reduceat(aa, off[:-1]), ex_a[start:stop].max(axis=1))
        best_c[start:stop] = by
        thr1 = by - margin_c[start:stop] - 2.0 * B[start:stop]
        sy = np.flatnonzero(ay >= thr1[iv_s])
        s1_iv.append(iv_s[sy] + start)
        s1_k.append(k_s[sy])
        sa = np.flatnonzero(aa >= (ba - margin_a[start:stop])[iv_s])
        ca_iv.append(iv_s[sa] + start)
        ca_t.append(k_s[sa] * dt)
        ga, tga, _ = _group_best(iv_s, aa, k_s * dt, stop - start)
        best_a[start:stop] = ga
        ta[start:stop] = tga
        start = stop
    # ---- displacement, stage 2: full modes at stage-1 points and their neighbours
    iv1 = np.concatenate(s1_iv)
    k1 = np.concatenate(s1_k)
    t1 = k1 * dt
    end_cand = np.flatnonzero(np.abs(end_c) >= best_c - margin_c - 2.0 * B)
    tp = np.concatenate([t1, tab.t_end[end_cand]])
    ivp = np.concatenate([iv1, end_cand]).astype(np.intp)
    is_end = np.concatenate([np.zeros(t1.size, bool), np.ones(end_cand.size, bool)])
    kp = np.concatenate([k1, K[end_cand]])  # the end point sits after grid point K−1
    t_lo = np.where(kp >= 1, (kp - 1) * dt, tp)
    t_lo = np.where(is_end, (K[ivp] - 1) * dt, t_lo)
    t_hi = np.where(is_end, tp, np.where(kp + 1 < K[ivp], (kp + 1) * dt, tab.t_end[ivp]))
    n1 = tp.size
    pts_t = np.concatenate([tp, t_lo, t_hi])
    pts_iv = np.concatenate([ivp, ivp, ivp])
    vals = np.empty(pts_t.size)
    chunk = max(1, _BLOCK_SAMPLES // max(1, mid_cols.size))
    for s0 in range(0, pts_t.size, chunk):
        (q,) = _modal_at(tab, pts_iv[s0 : s0 + chunk], pts_t[s0 : s0 + chunk], mid_cols, (0,))
        vals[s0 : s0 + chunk] = np.abs(q @ phi_y)
    o = np.lexsort((pts_t, pts_iv))
    bests_y, ty, _ = _group_best(pts_iv[o], vals[o], pts_t[o], nv)
    upd = np.abs(end_full) > bests_y
    bests_y[upd] = np.abs(end_full[upd])
    ty[upd] = tab.t_end[upd]
    ub = np.maximum(np.maximum(vals[:n1], vals[n1 : 2 * n1]), vals[2 * n1 :]) + margin_full[ivp]
    keep = ub >= bests_y[ivp]
    civ, ct = _dedupe(ivp[keep], tp[keep], dt)
    # acceleration extras (events, end) as candidates and in the running best
    jb = ex_a.argmax(axis=1)
    va = ex_a[np.arange(nv), jb]
    upd = va > best_a
    best_a[upd] = va[upd]
    ta[upd] = ex_t.reshape(nv, E + 1)[np.arange(nv), jb][upd]
    ea = np.flatnonzero(ex_a.ravel() >= (best_a - margin_a)[ex_iv])
    ca_iv.append(ex_iv[ea])
    ca_t.append(ex_t[ea])
    aiv, at = _dedupe(np.concatenate(ca_iv), np.concatenate(ca_t), dt)
    # ---- fine refinement
    f_y = float(modes.omega[mid_cols].max() / (2 * np.pi))
    h_y = min(dt / 8.0, 1.0 / (_FINE_PER_PERIOD * f_y))
    f_a = float(modes.omega[acc_cols].max() / (2 * np.pi))
    h_a = min(dt / 8.0, 1.0 / (_FINE_PER_PERIOD * f_a))
    bests_y, ty = _refine(tab, mid_cols, phi_y, 0, civ, ct, dt, h_y, bests_y, ty)
    best_a, ta = _refine(tab, acc_cols, phi_acc, 2, aiv, at, dt, h_a, best_a, ta)
    return {
        "max_displacement_m": bests_y,
        "time_of_max_displacement_s": ty,
        "max_acceleration_m_s2": best_a,
        "time_of_max_acceleration_s": ta,
        "displacement_error_bound_m": _interp_bound(tab, h_y, mid_cols, phi_y, 0),
        "acceleration_error_bound_m_s2": _interp_bound(tab, h_a, acc_cols, phi_acc, 2),
        "n_windows_displacement": np.bincount(civ, minlength=nv).astype(float),
        "n_stage1_points": np.bincount(ivp, minlength=nv).astype(float),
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
    # bound memory of the event tables: (speeds × events × modes) complex, a few arrays
    E = 2 * train.n_axles
    per = max(1, int(4_000_000 // max(1, E * modes.n.size)))
    for s in range(0, speeds.size, per):
        tab = _tables(bridge, train, speeds[s : s + per], modes, t_free)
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
        **cat,
    )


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
    mx = maxima_many(bridge, train, speeds_m_s, settings)
    out = []
    for i, sp in enumerate(mx.speeds_m_s):
        out.append(_response(bridge, train, float(sp), settings, mx, i))
    return out


def solve(
    bridge: Bridge, train: Train, speed_m_s: float, settings: SolverSettings | None = None
) -> Response:
    """Passage of ``train`` at ``speed_m_s`` [m/s]: exact modal moving-load solution."""
    return solve_many(bridge, train, [speed_m_s], settings)[0]


def _response(
    bridge: Bridge, train: Train, speed: float, settings: SolverSettings, mx: ModalMaxima, i: int
) -> Response:
    modes = _modes(bridge, settings)
    xs = np.asarray(
        settings.output_x_m if settings.output_x_m else (bridge.span_m / 2,), dtype=float
    )
    t_hist = y = vel = acc = None
    if settings.keep_histories:
        dt = _history_step(bridge, settings, modes)
        t_end = (train.length_m + bridge.span_m) / speed + _free_time(bridge, settings)
        t_hist = np.arange(int(math.floor(t_end / dt + 1e-9)) + 1) * dt
        if t_hist[-1] < t_end - 1e-12:
            t_hist = np.append(t_hist, t_end)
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
