"""Compiled loops (numba) of the exact modal moving-load engine.

:mod:`bridgecheck.solvers.moving_load` is the reference: vectorised numpy over speeds, events
and samples. The functions here compute the same quantities speed by speed and sample by sample
in compiled loops, without the flat (samples × modes) temporaries of the numpy path:

- :func:`event_amplitudes`: the particular amplitudes ``C = H S`` and the homogeneous
  amplitudes ``Y_e = Y_{e−1} e^{λ(t_e − t_{e−1})} + Z_e`` carried from event to event, and
  their maxima over the events;
- :func:`coarse_pass`: the coarse samples t = k·dt of the coarse modes (``C e^{iΩ k0 dt}`` and
  ``Y e^{λ(k0 dt − t_e)}`` at an event's first sample, times the per-speed tables of
  e^{iΩ m dt} and e^{λ m dt}, as the numpy path), the running maxima and the candidate points
  of both stages;
- :func:`event_accelerations`, :func:`modal_sum`: ``Σ φ_n q_n^(d)`` at the events and at
  (speed, t) points;
- :func:`refine`: the fine re-sampling of the candidate windows and the Newton polish.

Every product and every exponential is formed as in the numpy path (same operands, same order
within a mode); the sums over modes (numpy: ``@``, BLAS) are added mode by mode, so these values
agree with the numpy path to a few units in the last place. One step differs: the fine nodes of
a window are first evaluated by the constant step of the nodes (e^{iΩh}, e^{λh}; exact where
the window starts or crosses an event), and only the nodes within :data:`_NEAR_BEST` of a
speed's best are evaluated again exactly and compared in node order, as the numpy path compares
them. Agreement with the numpy path is tested to 1e-12 relative (``tests/solvers/
test_moving_load_kernel.py``).

Arguments: ``tb = (speeds, s_e, Omega, lam, C, Y)`` are the event tables of
``moving_load._Tables`` (all modes, C-contiguous) and ``cols`` the modes a function sums over.

``cache=True`` (:func:`bridgecheck.solvers.kernel._njit`): compiled once per install, loaded from
the cache by later processes. Every compiled function and every helper it inlines lives in this
file (numba checks a cached function against its own source file only).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bridgecheck.solvers.kernel import _njit

__all__ = [
    "coarse_pass",
    "event_accelerations",
    "event_amplitudes",
    "modal_sum",
    "refine",
    "warm_up",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]
IArray = NDArray[np.int64]
Tables = tuple[Any, ...]  # (speeds, s_e, Omega, lam, C, Y)

#: Fine nodes whose stepped value is within this fraction of a speed's best are evaluated
#: exactly (the stepped values are accurate to ~1e-14 of the modal amplitudes).
_NEAR_BEST = 1e-10


# --------------------------------------------------------------------------- event tables
@_njit(nogil=True)
def _event_amplitudes(
    H: CArray, S: CArray, g: Array, z: CArray, lam: CArray, t_e: Array, C: CArray, Y: CArray,
    P_amp: Array, Q_amp: Array, i0: int, i1: int,
) -> None:  # fmt: skip
    """:func:`event_amplitudes` for the speeds i0 ≤ i < i1, into C, Y and |C|², |Y|² maxima
    (P_amp, Q_amp zero on entry)."""
    M = H.shape[1]
    E = S.shape[0]
    for i in range(i0, i1):
        for e in range(E):
            dte = t_e[i, e] - t_e[i, e - 1] if e > 0 else 0.0
            for m in range(M):
                c = H[i, m] * S[e, m]
                C[i, e, m] = c
                zz = g[e, m] * z[i, m]
                y = zz if e == 0 else Y[i, e - 1, m] * np.exp(lam[i, m] * dte) + zz
                Y[i, e, m] = y
                P_amp[i, m] = max(P_amp[i, m], c.real * c.real + c.imag * c.imag)
                Q_amp[i, m] = max(Q_amp[i, m], y.real * y.real + y.imag * y.imag)


def event_amplitudes(
    H: CArray, S: CArray, g: Array, z: CArray, lam: CArray, t_e: Array, threads: int = 1
) -> tuple[CArray, CArray, Array, Array]:
    """``C = H S``, ``Y_e = Y_{e−1} e^{λ(t_e − t_{e−1})} + g z`` and ``max_e |C|``,
    ``max_e |Y|`` per speed and mode.

    Shapes: H, z, lam (nv, M); S, g (E, M); t_e (nv, E). Returns C, Y (nv, E, M) and the two
    maxima (nv, M) (taken over |·|², one square root at the end). ``threads`` > 1 shares the
    speeds between threads (the same numbers: every speed is independent).
    """
    nv, M = H.shape
    E = S.shape[0]
    C = np.empty((nv, E, M), dtype=np.complex128)
    Y = np.empty((nv, E, M), dtype=np.complex128)
    P_amp = np.zeros((nv, M))
    Q_amp = np.zeros((nv, M))
    cuts = _cuts(np.ones(nv), threads)
    _in_threads(
        [(_event_amplitudes, (H, S, g, z, lam, t_e, C, Y, P_amp, Q_amp, a, b)) for a, b in cuts]
    )
    return C, Y, np.sqrt(P_amp), np.sqrt(Q_amp)


def _cuts(weight: Array, parts: int) -> list[tuple[int, int]]:
    """Consecutive index ranges [a, b) of about equal total ``weight`` (at most ``parts``)."""
    n = weight.size
    parts = max(1, min(parts, n))
    if parts == 1:
        return [(0, n)]
    edges = np.searchsorted(np.cumsum(weight), np.sum(weight) * np.arange(1, parts) / parts)
    bounds = [0, *sorted({int(e) + 1 for e in edges if 0 < int(e) + 1 < n}), n]
    return list(itertools.pairwise(bounds))


def _in_threads(jobs: list[tuple[Callable[..., Any], tuple[Any, ...]]]) -> list[Any]:
    """Run compiled (nogil) jobs, one per thread when there are several; results in order."""
    if len(jobs) == 1:
        fn, args = jobs[0]
        return [fn(*args)]
    with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
        futures = [pool.submit(fn, *args) for fn, args in jobs]
        return [f.result() for f in futures]


# --------------------------------------------------------------------------- coarse pass
@_njit(inline="always")
def _sample_count(t_end: float, dt: float) -> int:
    """Coarse samples of one speed: floor(t_end/dt + 1e-9) + 1."""
    return math.floor(t_end / dt + 1e-9) + 1


@_njit(inline="always")
def _first_sample(t_event: float, dt: float) -> int:
    """First coarse sample at or after an event: ceil(t_event/dt − 1e-12)."""
    return math.ceil(t_event / dt - 1e-12)


@_njit(inline="always")
def _event_samples(speed: float, s_e: Array, K: int, dt: float, k_first: IArray) -> int:
    """First coarse sample of every event (into k_first, at most K); returns the longest run of
    samples owned by one event (an event owns the samples up to the next event's first)."""
    E = s_e.size
    for e in range(E):
        k_first[e] = min(K, _first_sample(s_e[e] / speed, dt))
    longest = 0
    for e in range(E):
        stop = k_first[e + 1] if e + 1 < E else K
        longest = max(longest, stop - k_first[e])
    return longest


@_njit(inline="always")
def _cis(theta: float) -> complex:
    """e^{iθ} as numpy's complex exp forms it for a zero real part (exp(0) = 1 exactly)."""
    return complex(math.cos(theta), math.sin(theta))


@_njit(inline="always")
def _step_tables(
    i: int, tb: Tables, cols: IArray, n: int, dt: float, rot: CArray, dec: CArray
) -> None:
    """``rot[m, c] = e^{iΩ m dt}``, ``dec[m, c] = e^{λ m dt}`` for m < n."""
    Om, lam = tb[2], tb[3]
    for m in range(n):
        x = m * dt
        for c in range(cols.size):
            rot[m, c] = _cis(Om[i, cols[c]] * x)
            dec[m, c] = np.exp(lam[i, cols[c]] * x)


@_njit(inline="always")
def _two_mode_run(
    k0: int, run: int, p0: CArray, h0: CArray, rot: CArray, dec: CArray, w: Array,
    w_h: Array, om1_sq: float, abs_y: Array, abs_a: Array,
) -> None:  # fmt: skip
    """The samples k0 … k0 + run − 1 of :func:`_speed_samples` for two coarse modes."""
    pr0, pi0, hr0, hi0 = p0[0].real, p0[0].imag, h0[0].real, h0[0].imag
    pr1, pi1, hr1, hi1 = p0[1].real, p0[1].imag, h0[1].real, h0[1].imag
    wy0, wy1, wp0, wp1 = w[0, 0], w[0, 1], w[1, 0], w[1, 1]
    wr0, wr1, wi0, wi1 = w_h[0, 0], w_h[0, 1], w_h[1, 0], w_h[1, 1]
    for m in range(run):
        r0, q0, r1, q1 = rot[m, 0], dec[m, 0], rot[m, 1], dec[m, 1]
        p_im0 = pr0 * r0.imag + pi0 * r0.real
        h_re0 = hr0 * q0.real - hi0 * q0.imag
        h_im0 = hr0 * q0.imag + hi0 * q0.real
        p_im1 = pr1 * r1.imag + pi1 * r1.real
        h_re1 = hr1 * q1.real - hi1 * q1.imag
        h_im1 = hr1 * q1.imag + hi1 * q1.real
        y = (p_im0 * wy0 + p_im1 * wy1) + (h_re0 * wy0 + h_re1 * wy1)
        a_p = p_im0 * wp0 + p_im1 * wp1
        a_h = (h_re0 * wr0 + h_re1 * wr1) - (h_im0 * wi0 + h_im1 * wi1)
        abs_y[k0 + m] = abs(y)
        abs_a[k0 + m] = abs(-om1_sq * a_p + a_h)


@_njit(inline="always")
def _speed_samples(
    i: int,
    tb: Tables,
    cols: IArray,
    K: int,
    dt: float,
    w: Array,
    w_h: Array,
    om1_sq: float,
    abs_y: Array,
    abs_a: Array,
    rot: CArray,
    dec: CArray,
    k_first: IArray,
) -> None:
    """|y| and |a| at the K coarse samples of speed i (into abs_y, abs_a).

    Sample k0 + m of the event owning it is ``p = (C e^{iΩ k0 dt}) e^{iΩ m dt}``,
    ``h = (Y e^{λ(k0 dt − t_e)}) e^{λ m dt}`` (products written out as numpy's complex
    product). ``w`` rows φ_y, n² φ_a; ``w_h[i]`` rows Re(λ²) φ_a, Im(λ²) φ_a; each of the five
    sums over the modes is added mode by mode.
    """
    speed, s_e, Om, lam, C, Y = tb
    E = s_e.size
    Mc = cols.size
    longest = _event_samples(speed[i], s_e, K, dt, k_first)
    _step_tables(i, tb, cols, longest, dt, rot, dec)
    for k in range(min(K, k_first[0])):  # before the first event: at rest
        abs_y[k] = 0.0
        abs_a[k] = 0.0
    p0 = np.empty(Mc, dtype=np.complex128)
    h0 = np.empty(Mc, dtype=np.complex128)
    for e in range(E):
        k0 = k_first[e]
        if k0 >= K:
            break
        run = (k_first[e + 1] if e + 1 < E else K) - k0
        if run <= 0:
            continue
        k_dt = k0 * dt
        t_ev = s_e[e] / speed[i]
        for c in range(Mc):
            mc = cols[c]
            p0[c] = C[i, e, mc] * _cis(Om[i, mc] * k_dt)
            h0[c] = Y[i, e, mc] * np.exp(lam[i, mc] * (k_dt - t_ev))
        if Mc == 2:  # the usual case (modes 1 and 3): the same sums, written out
            _two_mode_run(k0, run, p0, h0, rot, dec, w, w_h[i], om1_sq, abs_y, abs_a)
            continue
        for m in range(run):
            y_p = 0.0
            y_h = 0.0
            a_p = 0.0
            a_hr = 0.0
            a_hi = 0.0
            for c in range(Mc):
                r = rot[m, c]
                q = dec[m, c]
                p_im = p0[c].real * r.imag + p0[c].imag * r.real
                h_re = h0[c].real * q.real - h0[c].imag * q.imag
                h_im = h0[c].real * q.imag + h0[c].imag * q.real
                y_p += p_im * w[0, c]
                y_h += h_re * w[0, c]
                a_p += p_im * w[1, c]
                a_hr += h_re * w_h[i, 0, c]
                a_hi += h_im * w_h[i, 1, c]
            abs_y[k0 + m] = abs(y_p + y_h)
            abs_a[k0 + m] = abs(-om1_sq * a_p + (a_hr - a_hi))


@_njit(nogil=True)
def _coarse_pass(
    tb: Tables,
    cols: IArray,
    t_end: Array,
    dt: float,
    w: Array,
    w_h: Array,
    om1_sq: Array,
    best_y_in: Array,
    best_a_extra: Array,
    bounds: Array,
    i0: int,
    i1: int,
) -> tuple[Array, Array, Array, IArray, IArray, IArray, IArray]:
    """:func:`coarse_pass` for the speeds i0 ≤ i < i1 (outputs indexed i − i0, candidates by
    speed i)."""
    nv = i1 - i0
    K_max = 0
    total = 0
    for i in range(i0, i1):
        K = _sample_count(t_end[i], dt)
        K_max = max(K_max, K)
        total += K
    abs_y = np.empty(K_max)
    abs_a = np.empty(K_max)
    rot = np.empty((K_max, cols.size), dtype=np.complex128)
    dec = np.empty((K_max, cols.size), dtype=np.complex128)
    k_first = np.empty(tb[1].size, dtype=np.int64)
    best_y = np.empty(nv)
    best_a = np.empty(nv)
    t_best_a = np.empty(nv)
    dy_speed = np.empty(total, dtype=np.int64)
    dy_k = np.empty(total, dtype=np.int64)
    da_speed = np.empty(total, dtype=np.int64)
    da_k = np.empty(total, dtype=np.int64)
    ny = 0
    na = 0
    for i in range(i0, i1):
        K = _sample_count(t_end[i], dt)
        _speed_samples(i, tb, cols, K, dt, w, w_h, om1_sq[i], abs_y, abs_a, rot, dec, k_first)
        by = best_y_in[i]
        ba = -np.inf
        ka = 0
        for k in range(K):
            by = max(by, abs_y[k])
            if abs_a[k] > ba:
                ba = abs_a[k]
                ka = k
        best_y[i - i0] = by
        best_a[i - i0] = ba
        t_best_a[i - i0] = ka * dt
        thr_y = (by - bounds[0, i]) - bounds[1, i]
        thr_a = max(ba, best_a_extra[i]) - bounds[2, i]
        for k in range(K):
            if abs_y[k] >= thr_y:
                dy_speed[ny] = i
                dy_k[ny] = k
                ny += 1
            if abs_a[k] >= thr_a:
                da_speed[na] = i
                da_k[na] = k
                na += 1
    return best_y, best_a, t_best_a, dy_speed[:ny], dy_k[:ny], da_speed[:na], da_k[:na]


def coarse_pass(
    tb: Tables,
    cols: IArray,
    t_end: Array,
    dt: float,
    w: Array,
    w_h: Array,
    om1_sq: Array,
    best_y_in: Array,
    best_a_extra: Array,
    bounds: Array,
    threads: int = 1,
) -> tuple[Any, ...]:
    """The coarse pass of every speed on the coarse modes ``cols`` (``moving_load._coarse_pass``).

    ``w = [φ_y, n² φ_a]`` and ``w_h[i] = [Re(λ²) φ_a, Im(λ²) φ_a]`` give
    ``y = Σ φ_y Im p + Σ φ_y Re h`` and
    ``a = −Ω_1² Σ n²φ_a Im p + (Σ Re(λ²)φ_a Re h − Σ Im(λ²)φ_a Im h)``. Candidates:
    |y| ≥ (best_y − bounds[0]) − bounds[1] with best_y = max(best_y_in, max |y|), and
    |a| ≥ max(best_a_extra, max |a|) − bounds[2]. Returns the best coarse |y|, the best grid
    |a| and its time (first occurrence), and the candidates (speed, k) of both kinds.
    ``threads`` > 1 shares the speeds (by their samples) between threads; the same numbers.
    """
    args = (tb, cols, t_end, dt, w, w_h, om1_sq, best_y_in, best_a_extra, bounds)
    cuts = _cuts(t_end, threads)
    parts = _in_threads([(_coarse_pass, (*args, a, b)) for a, b in cuts])
    return tuple(np.concatenate([p[j] for p in parts]) for j in range(7))


# --------------------------------------------------------------------------- point values
@_njit(inline="always")
def _combine(om: float, la: complex, pp: complex, qh: complex, d: int) -> float:
    """``Im((iΩ)^d C e^{iΩt}) + Re(λ^d Y e^{λτ})`` from pp = C e^{iΩt}, qh = Y e^{λτ}; the
    powers formed as numpy forms them (d = 0…4)."""
    if d == 0:
        return pp.imag + qh.real
    if d == 1:
        return om * pp.real + (la * qh).real
    if d == 2:
        return -(om * om) * pp.imag + ((la * la) * qh).real
    if d == 3:
        return -(om * (om * om)) * pp.real + ((la * (la * la)) * qh).real
    l2 = la * la
    return ((om * om) * (om * om)) * pp.imag + ((l2 * l2) * qh).real


@_njit(inline="always")
def _event_at(s_e: Array, s: float) -> int:
    """Index of the last event at or before front-axle position s (−1 before the first)."""
    return int(np.searchsorted(s_e, s, side="right")) - 1


@_njit(inline="always")
def _point(iv: int, t: float, tb: Tables, cols: IArray, phi: Array, d: int) -> float:
    """``Σ_c φ_c q_c^(d)(t)`` at speed iv (0 before the first event); d = 0…4."""
    speeds, s_e, Om, lam, C, Y = tb
    vel = speeds[iv]
    g = _event_at(s_e, vel * t)
    if g < 0:
        return 0.0
    tg = s_e[g] / vel
    out = 0.0
    for c in range(cols.size):
        mc = cols[c]
        pp = C[iv, g, mc] * np.exp(1j * Om[iv, mc] * t)
        qh = Y[iv, g, mc] * np.exp(lam[iv, mc] * (t - tg))
        out += _combine(Om[iv, mc], lam[iv, mc], pp, qh, d) * phi[c]
    return out


@_njit(inline="always")
def _point2(iv: int, t: float, tb: Tables, cols: IArray, phi: Array, d: int) -> tuple[float, float]:
    """:func:`_point` for the derivatives d and d + 1 from one evaluation of the modal parts."""
    speeds, s_e, Om, lam, C, Y = tb
    vel = speeds[iv]
    g = _event_at(s_e, vel * t)
    if g < 0:
        return 0.0, 0.0
    tg = s_e[g] / vel
    out1 = 0.0
    out2 = 0.0
    for c in range(cols.size):
        mc = cols[c]
        pp = C[iv, g, mc] * np.exp(1j * Om[iv, mc] * t)
        qh = Y[iv, g, mc] * np.exp(lam[iv, mc] * (t - tg))
        out1 += _combine(Om[iv, mc], lam[iv, mc], pp, qh, d) * phi[c]
        out2 += _combine(Om[iv, mc], lam[iv, mc], pp, qh, d + 1) * phi[c]
    return out1, out2


@_njit()
def modal_sum(tb: Tables, cols: IArray, phi: Array, d: int, iv: IArray, t: Array) -> Array:
    """``Σ_n φ_n q_n^(d)(t)`` over the modes ``cols`` at the points (iv[j], t[j])."""
    out = np.empty(t.size)
    for j in range(t.size):
        out[j] = _point(iv[j], t[j], tb, cols, phi, d)
    return out


@_njit()
def event_accelerations(tb: Tables, cols: IArray, rot: CArray, phi: Array) -> Array:
    """``Σ_c φ_c q_c''`` just after every event (nv, E): ``−Ω² Im(C e^{iΩ t_e}) + Re(λ² Y)``
    with ``rot[e, c] = e^{iΩ_c t_e}`` (speed independent)."""
    speeds, s_e, Om, lam, C, Y = tb
    nv, E = speeds.size, s_e.size
    out = np.zeros((nv, E))
    for i in range(nv):
        for e in range(E):
            a = 0.0
            for c in range(cols.size):
                mc = cols[c]
                om2 = Om[i, mc] * Om[i, mc]
                l2 = lam[i, mc] * lam[i, mc]
                a += (-om2 * (C[i, e, mc] * rot[e, c]).imag + (l2 * Y[i, e, mc]).real) * phi[c]
            out[i, e] = a
    return out


# --------------------------------------------------------------------------- refinement
@_njit(inline="always")
def _polish(
    iv: int, t0: float, v0: float, h: float, t_end: float, tb: Tables, cols: IArray,
    phi: Array, d: int,
) -> tuple[float, float]:  # fmt: skip
    """Four Newton steps on f′ = 0 from (t0, v0), kept in [t0 − h, t0 + h] ∩ [0, t_end];
    returns |f| and t at the polished point."""
    sign = 1.0 if v0 > 0 else (-1.0 if v0 < 0 else 0.0)
    lo = max(t0 - h, 0.0)
    hi = min(t0 + h, t_end)
    tv = t0
    for _ in range(4):
        f1, f2 = _point2(iv, tv, tb, cols, phi, d + 1)
        f1 *= sign
        f2 *= sign
        step = -f1 / f2 if f2 < 0 else 0.0
        if math.isnan(step):
            step = 0.0
        tv = min(max(tv + step, lo), hi)
    return abs(_point(iv, tv, tb, cols, phi, d)), tv


@_njit(inline="always")
def _window(t: float, half: float, t_end: float) -> tuple[float, float]:
    """Window [t − half, t + half] ∩ [0, t_end] as (centre, radius)."""
    lo = max(t - half, 0.0)
    hi = min(t + half, t_end)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


@_njit()
def _fine_values(
    tb: Tables, cols: IArray, t_end: Array, phi: Array, d: int, cand_iv: IArray,
    cand_t: Array, half: float, u: Array,
) -> Array:  # fmt: skip
    """``Σ φ q^(d)`` at the nodes ``centre + radius·u`` of every window (flat, window by
    window): exact where a window starts or crosses an event, in between by the constant step
    of the nodes (e^{iΩh}, e^{λh})."""
    speeds, s_e, Om, lam, C, Y = tb
    Mc = cols.size
    n_u = u.size
    out = np.zeros(cand_iv.size * n_u)
    pp = np.empty(Mc, dtype=np.complex128)
    qh = np.empty(Mc, dtype=np.complex128)
    rp = np.empty(Mc, dtype=np.complex128)
    rq = np.empty(Mc, dtype=np.complex128)
    step_u = u[1] - u[0] if n_u > 1 else 0.0
    E = s_e.size
    iv_step, h_step = -1, np.nan  # the step factors are those of the last window alike
    for w in range(cand_iv.size):
        iv = cand_iv[w]
        vel = speeds[iv]
        centre, radius = _window(cand_t[w], half, t_end[iv])
        h_w = radius * step_u
        if iv != iv_step or h_w != h_step:
            for c in range(Mc):
                rp[c] = np.exp(1j * Om[iv, cols[c]] * h_w)
                rq[c] = np.exp(lam[iv, cols[c]] * h_w)
            iv_step, h_step = iv, h_w
        g_prev = -2
        g = _event_at(s_e, vel * (centre + radius * u[0]))
        for j in range(n_u):
            t = centre + radius * u[j]
            # the nodes increase: the last event at or before v·t, advanced from the last node
            while g + 1 < E and s_e[g + 1] <= vel * t:
                g += 1
            if g < 0:
                g_prev = g
                continue
            if g != g_prev:
                tg = s_e[g] / vel
                for c in range(Mc):
                    mc = cols[c]
                    pp[c] = C[iv, g, mc] * np.exp(1j * Om[iv, mc] * t)
                    qh[c] = Y[iv, g, mc] * np.exp(lam[iv, mc] * (t - tg))
            else:
                for c in range(Mc):
                    pp[c] = pp[c] * rp[c]
                    qh[c] = qh[c] * rq[c]
            val = 0.0
            for c in range(Mc):
                mc = cols[c]
                val += _combine(Om[iv, mc], lam[iv, mc], pp[c], qh[c], d) * phi[c]
            out[w * n_u + j] = val
            g_prev = g
    return out


@_njit()
def refine(
    tb: Tables, cols: IArray, t_end: Array, phi: Array, d: int, cand_iv: IArray,
    cand_t: Array, half: float, h: float, u: Array, best_in: Array, t_in: Array,
) -> tuple[Array, Array]:  # fmt: skip
    """Fine re-sampling of the windows [t − half, t + half] ∩ [0, t_end] at the nodes
    ``centre + radius·u`` and a Newton polish of each speed's best fine node
    (``moving_load._refine``); windows sorted by speed. The nodes that can be a speed's best
    (stepped value within :data:`_NEAR_BEST`) are evaluated exactly and compared in order."""
    nv = tb[0].size
    best = best_in.copy()
    t_best = t_in.copy()
    n_u = u.size
    values = _fine_values(tb, cols, t_end, phi, d, cand_iv, cand_t, half, u)
    approx = np.full(nv, -np.inf)
    for w in range(cand_iv.size):
        for j in range(n_u):
            approx[cand_iv[w]] = max(approx[cand_iv[w]], abs(values[w * n_u + j]))
    fb = np.full(nv, -np.inf)
    ft = np.zeros(nv)
    fv = np.zeros(nv)
    for w in range(cand_iv.size):
        iv = cand_iv[w]
        centre, radius = _window(cand_t[w], half, t_end[iv])
        for j in range(n_u):
            if abs(values[w * n_u + j]) < approx[iv] * (1.0 - _NEAR_BEST):
                continue
            t = centre + radius * u[j]
            val = _point(iv, t, tb, cols, phi, d)
            if abs(val) > fb[iv]:
                fb[iv] = abs(val)
                ft[iv] = t
                fv[iv] = val
    for iv in range(nv):
        if fb[iv] == -np.inf:
            continue
        if fb[iv] > best[iv]:
            best[iv] = fb[iv]
            t_best[iv] = ft[iv]
        pv, tv = _polish(iv, ft[iv], fv[iv], h, t_end[iv], tb, cols, phi, d)
        if pv > best[iv]:
            best[iv] = pv
            t_best[iv] = tv
    return best, t_best


def warm_up() -> float:
    """Compile (or load from the cache) every function of this module on a tiny case; returns
    the seconds taken."""
    t0 = time.perf_counter()
    one = np.ones(1)
    r2 = np.ones((1, 1))
    c2 = np.full((1, 1), -1.0 + 1j)
    c3 = np.ones((1, 1, 1), dtype=np.complex128)
    cols = np.zeros(1, dtype=np.int64)
    tb = (one, np.zeros(1), r2, c2, c3, c3)
    event_amplitudes(c2, c2, r2, c2, c2, np.zeros((1, 1)))
    coarse_pass(tb, cols, one, 0.5, np.ones((2, 1)), np.ones((1, 2, 1)), one, one, one,
                np.ones((3, 1)))  # fmt: skip
    modal_sum(tb, cols, one, 0, cols, one)
    event_accelerations(tb, cols, c2, one)
    refine(tb, cols, one, one, 0, cols, one, 0.1, 0.05, np.linspace(-1, 1, 3), one, one)
    return time.perf_counter() - t0
