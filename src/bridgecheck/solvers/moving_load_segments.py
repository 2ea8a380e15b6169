"""Exact moving-load solution on a ``"segments"`` basis: continuous girders and viaducts.

The modal equation of coordinate n (mass m_n, ω_n, ζ_n; :mod:`bridgecheck.solvers.basis`) under
constant axle loads P_j at ``x_j(t) = v t − p_j`` is

    q'' + 2ζω q' + ω² q = Σ_j P_j φ_n(x_j(t)) / m_n .

On segment s (local ξ, length ℓ) every term of φ_n is ``A sin βξ + B cos βξ + C e^(−βξ) +
D e^(−β(ℓ−ξ))``, and ξ = ξ₀ + vτ moves linearly: the force of one axle is a sum of
exponentials ``e^(σ t)`` with σ = ±iβv, −βv, +βv. Each has the exact particular response
``F e^(σt) H(σ)``, ``H(σ) = 1/(σ² + 2ζωσ + ω²)``, so the particular part of q at any time is a
*shape function of the axle positions*:

    q_p(t) = Σ_j P_j ψ_n(x_j(t)) / m_n,
    ψ = Im((A + iB) H(iβv) e^(iβξ)) + C H(−βv) e^(−βξ) + D H(βv) e^(−β(ℓ−ξ))

(q_p' and q_p'' follow with ∂/∂t = v ∂/∂ξ). ψ jumps where an axle crosses a segment edge; the
homogeneous part ``Re(Y_e e^(λ(t − t_e)))`` (λ = −ζω + iω√(1−ζ²)) takes up the jump so that q
and q' stay continuous, and is carried from event to event exactly: ``Y_e = Y_{e−1}
e^(λ(t_e − t_{e−1})) + Z_e`` (the same event propagation as the sine-mode solution of
:mod:`.moving_load`, which this generalises; with one span and φ = sin nπx/L it is that
solution). The undamped resonance βv = ω uses the tiny damping of :mod:`.moving_load`.

Outputs, at any set of points:

- displacement ``Σ φ_n q_n``, velocity, acceleration ``Σ_{f_n ≤ cut-off} φ_n q_n''``;
- bending moment in the mode-acceleration form ``M(x) = Σ_j P_j IL_M(x, x_j) − EI(x) Σ_n
  φ_n''(x) (q_n − q_n^qs)`` with the exact influence line of the girder
  (:mod:`bridgecheck.model.statics`) and ``q_n^qs = Σ_j P_j φ_n(x_j)/(m_n ω_n²)``: the
  truncated modal sum of the moment converges like 1/N, this form like 1/N³.

Maxima at the envelope points (:mod:`.envelopes`): a coarse grid (10 samples per period of the
highest acceleration mode and ≤ 0.5 m of travel per sample), then every local maximum within
15 % of the best of any point and quantity is re-sampled on [t − Δt, t + Δt] at Δt/20 plus the
instants when an axle is over a point (the kinks of the static moment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from bridgecheck.model import validate as vd
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.statics import GirderStatics
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.solvers.basis import BridgeBasis
from bridgecheck.solvers.discretisation import make_basis, simple_spans_basis
from bridgecheck.solvers.envelopes import (
    RawEnvelope,
    envelope_points,
    governing,
    span_and_pier_maxima,
)

__all__ = [
    "SegmentModel",
    "SegmentPassage",
    "evaluate",
    "girder_model",
    "girder_responses",
    "segment_model",
    "segment_passages",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: Undamped resonance βv = ω: damping ratio used on that term only (as :mod:`.moving_load`).
_ZETA_FLOOR = 1e-7
#: Coarse samples per period of the highest acceleration mode.
_COARSE_PER_PERIOD = 10.0
#: Longest travel of the train between two coarse samples [m].
_COARSE_TRAVEL_M = 0.5
#: Local maxima within this fraction of the best are re-sampled finely.
_CANDIDATE_MARGIN = 0.15
#: Windows kept per point and quantity (the highest local maxima).
_WINDOWS_PER_SERIES = 3
#: Fine samples per half window.
_FINE_PER_HALF = 20
#: Evaluation block (pairs of sample × axle) for memory control.
_BLOCK_PAIRS = 200_000


@dataclass(frozen=True, eq=False)
class _Segment:
    start: float
    length: float
    coords: NDArray[np.int64]
    beta: Array
    abcd: Array  # (n_terms, 4)


@dataclass(frozen=True, eq=False)
class SegmentModel:
    """Everything the exact solution needs that does not depend on the train or speed."""

    basis: BridgeBasis
    segments: tuple[_Segment, ...]
    mass: Array
    omega: Array
    zeta: Array
    acc: NDArray[np.bool_]
    statics: GirderStatics
    ei_per_segment: Array

    @property
    def n(self) -> int:
        return int(self.omega.size)

    @property
    def edges(self) -> Array:
        return self.basis.edges_m

    def ei_at(self, x: Array) -> Array:
        """EI of the segment holding each x (a support: the segment on its right)."""
        e = self.edges
        k = np.clip(np.searchsorted(e, x, side="right") - 1, 0, e.size - 2)
        return self.ei_per_segment[k]


def segment_model(basis: BridgeBasis, statics: GirderStatics) -> SegmentModel:
    """Pre-computations of a ``"segments"`` basis whose segments are the spans of ``statics``."""
    segs = []
    for s in range(basis.edges_m.size - 1):
        lo, hi = int(basis.seg_ptr[s]), int(basis.seg_ptr[s + 1])
        segs.append(
            _Segment(
                start=float(basis.edges_m[s]),
                length=float(basis.edges_m[s + 1] - basis.edges_m[s]),
                coords=basis.seg_coord[lo:hi].astype(np.int64),
                beta=basis.seg_terms[lo:hi, 0].copy(),
                abcd=basis.seg_terms[lo:hi, 1:5].copy(),
            )
        )
    omega = np.sqrt(basis.stiffness / basis.mass)
    zeta = basis.damping / (2.0 * basis.mass * omega)
    return SegmentModel(
        basis=basis,
        segments=tuple(segs),
        mass=basis.mass.copy(),
        omega=omega,
        zeta=zeta,
        acc=basis.accel_mask.copy(),
        statics=statics,
        ei_per_segment=np.asarray(statics.ei_nm2, dtype=float),
    )


# ------------------------------------------------------------------------- one speed
@dataclass(frozen=True, eq=False)
class _SpeedTables:
    """The particular-shape coefficients and the event tables of one speed."""

    v: float
    lam: CArray  # (n,) λ per coordinate
    z_sin: tuple[CArray, ...]  # per segment: (A + iB) H(iβv) / m
    c_exp: tuple[Array, ...]  # per segment: C H(−βv) / m
    d_exp: tuple[Array, ...]  # per segment: D H(βv) / m
    qs: tuple[Array, ...]  # per segment: 1 / (m ω²) of each term's coordinate
    bounds: Array  # (n_axles, n_seg + 1): front-axle travel s at which axle j reaches edge k
    s_e: Array  # (E,) sorted event positions
    Y: CArray  # (E, n) homogeneous amplitude just after each event
    t_end: float


def _h(sigma: CArray | Array, omega: Array, zeta: Array) -> CArray:
    return 1.0 / (sigma * sigma + 2.0 * zeta * omega * sigma + omega * omega)


def _speed_tables(model: SegmentModel, train: Train, v: float, t_free: float) -> _SpeedTables:
    omega, zeta = model.omega, model.zeta
    z_sin, c_exp, d_exp, qs = [], [], [], []
    for seg in model.segments:
        w, z, m = omega[seg.coords], zeta[seg.coords], model.mass[seg.coords]
        bv = seg.beta * v
        den = w * w - bv * bv + 2j * z * w * bv
        degenerate = np.abs(den) < 1e-9 * w * w
        zz = np.where(degenerate, np.maximum(z, _ZETA_FLOOR), z)
        h_sin = _h(1j * bv, w, zz)
        a, b, c, d = seg.abcd.T
        z_sin.append((a + 1j * b) * h_sin / m)
        c_exp.append(c * np.real(_h(-bv + 0j, w, z)) / m)
        d_exp.append(d * np.real(_h(bv + 0j, w, z)) / m)
        qs.append(1.0 / (m * w * w))
    zeta_eff = np.maximum(zeta, 0.0)
    lam = omega * (-zeta_eff + 1j * np.sqrt(1.0 - zeta_eff**2))
    bounds = train.positions_m[:, None] + model.edges[None, :]
    tabs = _SpeedTables(
        v=v,
        lam=lam,
        z_sin=tuple(z_sin),
        c_exp=tuple(c_exp),
        d_exp=tuple(d_exp),
        qs=tuple(qs),
        bounds=bounds,
        s_e=np.zeros(0),
        Y=np.zeros((0, model.n), dtype=complex),
        t_end=0.0,
    )
    s_e, Y = _events(model, train, tabs)
    return _SpeedTables(
        v=v,
        lam=lam,
        z_sin=tabs.z_sin,
        c_exp=tabs.c_exp,
        d_exp=tabs.d_exp,
        qs=tabs.qs,
        bounds=bounds,
        s_e=s_e,
        Y=Y,
        t_end=float(s_e[-1] / v + t_free),
    )


def _edge_jumps(model: SegmentModel, tab: _SpeedTables) -> tuple[Array, Array]:
    """Per edge k: jump of ψ and of dψ/dξ (per coordinate) when an axle crosses it, (N+1, n)."""
    n_seg = len(model.segments)
    jump = np.zeros((n_seg + 1, model.n))
    jump_d = np.zeros((n_seg + 1, model.n))
    for s, seg in enumerate(model.segments):
        for xi, edge, sign in ((0.0, s, 1.0), (seg.length, s + 1, -1.0)):
            val, der = _psi_terms(model, tab, s, np.array([xi]), (0, 1))
            jump[edge, seg.coords] += sign * val[0]
            jump_d[edge, seg.coords] += sign * der[0]
    return jump, jump_d


def _events(model: SegmentModel, train: Train, tab: _SpeedTables) -> tuple[Array, CArray]:
    """Event positions (front-axle travel) and the homogeneous amplitudes after each."""
    flat = tab.bounds.ravel()
    order = np.argsort(flat, kind="stable")
    s_e = flat[order]
    n_edges = tab.bounds.shape[1]
    axle, edge = np.divmod(order, n_edges)
    jump, jump_d = _edge_jumps(model, tab)
    P = train.loads_n[axle][:, None]
    d0 = P * jump[edge]
    d1 = tab.v * P * jump_d[edge]
    lam = tab.lam
    Z = -d0 + 1j * (d1 - lam.real * d0) / lam.imag
    Y = np.empty_like(Z)
    Y[0] = Z[0]
    decay = np.exp(lam[None, :] * (np.diff(s_e) / tab.v)[:, None])
    for e in range(1, s_e.size):
        Y[e] = Y[e - 1] * decay[e - 1] + Z[e]
    return s_e, Y


def _psi_terms(
    model: SegmentModel,
    tab: _SpeedTables,
    s: int,
    xi: Array,
    derivs: tuple[int, ...],
    with_qs: bool = False,
) -> list[Array]:
    """ψ (d = 0), dψ/dξ (1), d²ψ/dξ² (2) of segment s's terms at local ``xi``, each (n_xi,
    n_terms); with ``with_qs`` also φ/(m ω²) last."""
    seg = model.segments[s]
    b = seg.beta[None, :]
    z = xi[:, None]
    e_sin = np.exp(1j * b * z)
    e_l = np.exp(-b * z)
    e_r = np.exp(-b * (seg.length - z))
    zs, cs, ds = tab.z_sin[s][None, :], tab.c_exp[s][None, :], tab.d_exp[s][None, :]
    out = []
    for d in derivs:
        if d == 0:
            out.append((zs * e_sin).imag + cs * e_l + ds * e_r)
        elif d == 1:
            out.append(b * ((1j * zs * e_sin).imag - cs * e_l + ds * e_r))
        else:
            out.append(b * b * (-(zs * e_sin).imag + cs * e_l + ds * e_r))
    if with_qs:
        a, bb, c, d4 = (seg.abcd[None, :, i] for i in range(4))
        phi = a * e_sin.imag + bb * e_sin.real + c * e_l + d4 * e_r
        out.append(phi * tab.qs[s][None, :])
    return out


@dataclass
class _State:
    """Modal quantities at a set of times (each (n_t, n)) and the static moment at points."""

    q: Array | None = None
    qd: Array | None = None
    qdd: Array | None = None
    dyn: Array | None = None  # q − q^qs
    static_moment: Array | None = None  # (n_t, n_x)


def _state(
    model: SegmentModel,
    train: Train,
    tab: _SpeedTables,
    t: Array,
    want: tuple[int, ...],
    moment_x: Array | None = None,
) -> _State:
    """Exact q, q', q'' (as in ``want``), q − q^qs and the static moment at ``moment_x``."""
    n_t, n = t.size, model.n
    vt = tab.v * t
    # homogeneous part
    g = np.searchsorted(tab.s_e, vt, side="right") - 1
    before = g < 0
    gg = np.maximum(g, 0)
    tau = t - tab.s_e[gg] / tab.v
    h = tab.Y[gg] * np.exp(tab.lam[None, :] * tau[:, None])
    h[before] = 0.0
    parts = {d: np.zeros((n_t, n)) for d in want}
    dyn = np.zeros((n_t, n)) if moment_x is not None else None
    for d in want:
        parts[d] += (tab.lam[None, :] ** d * h).real
    if dyn is not None:
        dyn += h.real
    mom = np.zeros((n_t, moment_x.size)) if moment_x is not None else None
    P = train.loads_n
    block = max(1, _BLOCK_PAIRS // max(1, P.size))
    for s, seg in enumerate(model.segments):
        lo, hi = tab.bounds[:, s], tab.bounds[:, s + 1]
        for t0 in range(0, n_t, block):
            blk = slice(t0, min(n_t, t0 + block))
            on = (lo[None, :] <= vt[blk, None]) & (vt[blk, None] < hi[None, :])
            ti, j = np.nonzero(on)
            if ti.size == 0:
                continue
            xi = vt[blk][ti] - lo[j]
            terms = _psi_terms(model, tab, s, xi, want, with_qs=dyn is not None)
            w = P[j][:, None]
            starts = np.flatnonzero(np.r_[True, ti[1:] != ti[:-1]])
            rows = ti[starts] + t0
            for k, d in enumerate(want):
                fac = tab.v**d
                parts[d][rows[:, None], seg.coords[None, :]] += fac * np.add.reduceat(
                    terms[k] * w, starts, axis=0
                )
            if dyn is not None:
                psi0 = terms[want.index(0)] if 0 in want else _psi_terms(model, tab, s, xi, (0,))[0]
                dyn[rows[:, None], seg.coords[None, :]] += np.add.reduceat(
                    (psi0 - terms[-1]) * w, starts, axis=0
                )
            if mom is not None and moment_x is not None:
                il = model.statics.influence_moment(moment_x, seg.start + xi)
                mom[rows] += np.add.reduceat(il * w, starts, axis=0)
    return _State(q=parts.get(0), qd=parts.get(1), qdd=parts.get(2), dyn=dyn, static_moment=mom)


# ------------------------------------------------------------------------- outputs
@dataclass(frozen=True, eq=False)
class _Rows:
    """Shape rows at the envelope points: displacement, acceleration, −EI φ″."""

    phi: Array  # (n_x, n)
    phi_acc: Array
    curv: Array  # −EI(x) φ″(x)


def _rows(model: SegmentModel, x: Array) -> _Rows:
    phi = model.basis.shape(x)
    return _Rows(
        phi=phi,
        phi_acc=phi * model.acc[None, :],
        curv=-model.ei_at(x)[:, None] * model.basis.shape(x, 2),
    )


def _series(
    model: SegmentModel, train: Train, tab: _SpeedTables, t: Array, x: Array, rows: _Rows
) -> tuple[Array, Array, Array]:
    """w, a and M (each (n_t, n_x)) at points x."""
    st = _state(model, train, tab, t, (0, 2), moment_x=x)
    assert st.q is not None and st.qdd is not None and st.dyn is not None
    assert st.static_moment is not None
    w = st.q @ rows.phi.T
    a = st.qdd @ rows.phi_acc.T
    m = st.static_moment + st.dyn @ rows.curv.T
    return w, a, m


def _coarse_step(model: SegmentModel, v: float) -> float:
    f_top = float(model.omega[model.acc].max() / (2 * math.pi))
    return min(1.0 / (_COARSE_PER_PERIOD * f_top), _COARSE_TRAVEL_M / v)


def _candidates(values: Array, best: Array) -> Array:
    """Indices of the coarse samples to refine: per column (values ≥ 0) the highest local
    maxima within the margin of its best."""
    n_t = values.shape[0]
    if n_t < 3:
        return np.arange(n_t)
    ones = np.ones((1, values.shape[1]), dtype=bool)
    up = np.vstack([ones, values[1:] >= values[:-1]])
    down = np.vstack([values[:-1] >= values[1:], ones])
    near = values >= (1.0 - _CANDIDATE_MARGIN) * best[None, :]
    peak = up & down & near & (best[None, :] > 0)
    picks = []
    for col in range(values.shape[1]):
        idx = np.flatnonzero(peak[:, col])
        if idx.size > _WINDOWS_PER_SERIES:
            idx = idx[np.argsort(values[idx, col])[-_WINDOWS_PER_SERIES:]]
        picks.append(idx)
    return np.unique(np.concatenate(picks))


def _parabola_peak(win: Array, h: float, t_win: Array) -> tuple[Array, Array]:
    """Best of uniform window samples ``win`` (n_win, n_u, n_x) per point, lifted to the vertex
    of the parabola through the best sample and its two neighbours (when it is inside a window
    and the three are concave)."""
    n_win, n_u, n_x = win.shape
    flat = win.reshape(n_win * n_u, n_x)
    k = np.argmax(flat, axis=0)
    cols = np.arange(n_x)
    best = flat[k, cols]
    iw, iu = np.divmod(k, n_u)
    t_best = t_win[iw] + h * (iu - (n_u - 1) / 2)
    inner = (iu > 0) & (iu < n_u - 1)
    y0 = np.where(inner, win[iw, np.clip(iu - 1, 0, n_u - 1), cols], best)
    y2 = np.where(inner, win[iw, np.clip(iu + 1, 0, n_u - 1), cols], best)
    den = y0 - 2.0 * best + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(inner & (den < 0), 0.5 * (y0 - y2) / den, 0.0)
    delta = np.clip(delta, -1.0, 1.0)
    vertex = best - 0.25 * (y0 - y2) * delta
    lift = vertex > best
    return np.where(lift, vertex, best), np.where(lift, t_best + delta * h, t_best)


def _envelope(model: SegmentModel, train: Train, tab: _SpeedTables, x: Array) -> RawEnvelope:
    """Maxima of |w|, |a|, M and −M at points ``x`` over the passage (module docstring)."""
    rows = _rows(model, x)
    dt = _coarse_step(model, tab.v)
    t = np.arange(math.floor(tab.t_end / dt) + 1) * dt
    if t[-1] < tab.t_end:
        t = np.append(t, tab.t_end)
    w, a, m = _series(model, train, tab, t, x, rows)
    coarse = [np.abs(w), np.abs(a), m, -m]
    picks = np.unique(np.concatenate([_candidates(c, c.max(axis=0)) for c in coarse]))
    t_win = t[picks]
    u = np.linspace(-1.0, 1.0, 2 * _FINE_PER_HALF + 1)
    h = dt / _FINE_PER_HALF
    tf = np.clip(t_win[:, None] + dt * u[None, :], 0.0, tab.t_end)
    wf, af, mf = _series(model, train, tab, tf.ravel(), x, rows)
    shape = (t_win.size, u.size, x.size)
    # kinks of the static moment: an axle over a point, inside a window
    kinks = ((x[None, :] + train.positions_m[:, None]) / tab.v).ravel()
    near = np.abs(kinks[:, None] - t_win[None, :]).min(axis=1) <= dt if t_win.size else kinks < 0
    tk = np.unique(kinks[near & (kinks >= 0) & (kinks <= tab.t_end)])
    if tk.size:
        _, _, mk = _series(model, train, tab, tk, x, rows)
    else:
        mk = np.zeros((0, x.size))
    out = []
    for i, (c, f) in enumerate(zip(coarse, [np.abs(wf), np.abs(af), mf, -mf], strict=True)):
        kc = np.argmax(c, axis=0)
        val, when = c[kc, np.arange(x.size)], t[kc]
        if t_win.size:
            fv, ft = _parabola_peak(f.reshape(shape), h, t_win)
            better = fv > val
            val, when = np.where(better, fv, val), np.where(better, ft, when)
        if i >= 2 and tk.size:
            kv = mk if i == 2 else -mk
            kk = np.argmax(kv, axis=0)
            better = kv[kk, np.arange(x.size)] > val
            val = np.where(better, kv[kk, np.arange(x.size)], val)
            when = np.where(better, tk[kk], when)
        out.append((val, when))
    return RawEnvelope(
        max_abs_displacement_m=out[0][0],
        max_abs_acceleration_m_s2=out[1][0],
        max_moment_nm=out[2][0],
        min_moment_nm=-out[3][0],
        time_of_max_displacement_s=out[0][1],
        time_of_max_acceleration_s=out[1][1],
    )


@dataclass(frozen=True, eq=False)
class SegmentPassage:
    """One speed: the envelope at the points and the histories at the output points."""

    speed_m_s: float
    envelope: RawEnvelope
    time_s: Array | None = None
    displacement_m: Array | None = None
    velocity_m_s: Array | None = None
    acceleration_m_s2: Array | None = None
    bending_moment_nm: Array | None = None
    coarse_time_step_s: float = 0.0


def history_step(model: SegmentModel) -> float:
    """Sampling step of the histories: min(1 ms, 1/(10 f_max)) (as :mod:`.moving_load`)."""
    return min(1e-3, 1.0 / (10.0 * float(model.omega.max() / (2 * math.pi))))


def _histories(
    model: SegmentModel, train: Train, tab: _SpeedTables, x_out: Array, dt: float
) -> tuple[Array, Array, Array, Array, Array]:
    t = np.arange(math.floor(tab.t_end / dt + 1e-9) + 1) * dt
    if t[-1] < tab.t_end - 1e-12:
        t = np.append(t, tab.t_end)
    rows = _rows(model, x_out)
    st = _state(model, train, tab, t, (0, 1, 2), moment_x=x_out)
    assert st.q is not None and st.qd is not None and st.qdd is not None
    assert st.dyn is not None and st.static_moment is not None
    return (
        t,
        st.q @ rows.phi.T,
        st.qd @ rows.phi.T,
        st.qdd @ rows.phi_acc.T,
        st.static_moment + st.dyn @ rows.curv.T,
    )


def segment_passages(
    model: SegmentModel,
    train: Train,
    speeds_m_s: Array,
    t_free: float,
    envelope_x_m: Array,
    x_out_m: Array | None = None,
    history_dt: float | None = None,
) -> list[SegmentPassage]:
    """Exact passages at every speed: envelopes at ``envelope_x_m`` and, when ``x_out_m`` is
    given, histories there (sampled every ``history_dt``, None → :func:`history_step`)."""
    out = []
    for v in np.asarray(speeds_m_s, dtype=float):
        tab = _speed_tables(model, train, float(v), t_free)
        env = _envelope(model, train, tab, envelope_x_m)
        hist: tuple[Array | None, ...] = (None,) * 5
        if x_out_m is not None:
            dt = history_step(model) if history_dt is None else history_dt
            hist = _histories(model, train, tab, x_out_m, dt)
        out.append(
            SegmentPassage(
                speed_m_s=float(v),
                envelope=env,
                time_s=hist[0],
                displacement_m=hist[1],
                velocity_m_s=hist[2],
                acceleration_m_s2=hist[3],
                bending_moment_nm=hist[4],
                coarse_time_step_s=_coarse_step(model, float(v)),
            )
        )
    return out


def evaluate(
    model: SegmentModel, train: Train, speed_m_s: float, t_free: float, time_s: Array, x_m: Array
) -> tuple[Array, Array, Array, Array]:
    """Exact displacement, velocity, acceleration and bending moment (n_t, n_x) at any times
    and points (tests, figures)."""
    tab = _speed_tables(model, train, float(speed_m_s), t_free)
    rows = _rows(model, x_m)
    st = _state(model, train, tab, np.asarray(time_s, dtype=float), (0, 1, 2), moment_x=x_m)
    assert st.q is not None and st.qd is not None and st.qdd is not None
    assert st.dyn is not None and st.static_moment is not None
    return (
        st.q @ rows.phi.T,
        st.qd @ rows.phi.T,
        st.qdd @ rows.phi_acc.T,
        st.static_moment + st.dyn @ rows.curv.T,
    )


# ------------------------------------------------------------------------- bridges → Responses
def girder_model(bridge: Bridge, settings: SolverSettings) -> SegmentModel:
    """The exact-solution model of ``bridge``: its continuous or viaduct basis
    (:func:`~.discretisation.make_basis`), or one span as a one-deck viaduct."""
    if bridge.is_single_span:
        basis = simple_spans_basis(
            [bridge.span_m],
            bridge.ei_nm2,
            bridge.mass_kg_per_m,
            bridge.damping_ratio,
            bridge.n_modes if settings.n_modes is None else settings.n_modes,
            bridge.acceleration_cutoff_hz()
            if settings.acceleration_cutoff_hz is None
            else settings.acceleration_cutoff_hz,
        )
    else:
        basis = make_basis(bridge, replace(settings, discretisation="modal"))
    return segment_model(
        basis,
        bridge.statics
        if not bridge.is_single_span
        else GirderStatics(np.array([bridge.span_m]), np.array([bridge.ei_nm2])),
    )


def _free_time(model: SegmentModel, settings: SolverSettings) -> float:
    if settings.free_vibration_s is None:
        return 2.0 / model.basis.first_frequency_hz
    return vd.non_negative("settings.free_vibration_s", settings.free_vibration_s, unit="s")


def _output_x(bridge: Bridge, settings: SolverSettings) -> Array:
    if not settings.output_x_m:
        return np.array([bridge.reference_x_m])
    return np.array(
        [
            vd.in_range(f"settings.output_x_m[{i}]", x, 0.0, bridge.length_m, unit="m")
            for i, x in enumerate(settings.output_x_m)
        ]
    )


def girder_responses(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Array,
    settings: SolverSettings,
    notes: tuple[str, ...] = (),
) -> list[Response]:
    """Exact moving-load passages with envelopes (several spans, or ``settings.envelopes``):
    per-span and per-pier maxima, governing scalars, histories when kept."""
    model = girder_model(bridge, settings)
    t_free = _free_time(model, settings)
    points = envelope_points(bridge, settings.envelope_points_per_span)
    x_out = _output_x(bridge, settings)
    hist_dt = settings.time_step_s if settings.time_step_s is not None else None
    passages = segment_passages(
        model,
        train,
        speeds_m_s,
        t_free,
        points.x_m,
        x_out if settings.keep_histories else None,
        hist_dt,
    )
    base_info: dict[str, object] = {
        "discretisation": "modal",
        "method": "exact modal solution on the girder's modes, event propagation",
        "free_vibration_s": t_free,
        "acceleration_cutoff_hz": model.basis.cutoff_hz,
        "envelope_points_per_span": settings.envelope_points_per_span,
        **model.basis.info,
    }
    if notes:
        base_info["warnings"] = notes
    out = []
    for ps in passages:
        spans, piers = span_and_pier_maxima(bridge, train, points, ps.envelope)
        gov = governing(spans)
        info = {**base_info, **gov.info, "coarse_time_step_s": ps.coarse_time_step_s}
        out.append(
            Response(
                model="moving_load",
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
                settings=settings,
                info=info,
                bending_moment_nm=ps.bending_moment_nm,
                spans=spans,
                piers=piers,
            )
        )
    return out
