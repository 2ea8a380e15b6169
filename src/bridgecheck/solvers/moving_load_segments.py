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
highest acceleration mode and ≤ 0.5 m of travel per sample), then the local maxima near the
best (:data:`_CANDIDATE_MARGINS`, up to 8 per point and quantity) are re-sampled on [t − Δt, t + Δt]
at Δt/5 and lifted to the vertex of the parabola through the best sample and its neighbours;
the moments are also evaluated at the instants when an axle is over a point (the kinks of the
static moment).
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
#: Local maxima within this fraction of the best are re-sampled finely, per quantity (|w|,
#: |a|, M, −M): at 10 samples per period of the highest acceleration mode a sampled peak of
#: that mode is at most 1 − cos(π/10) = 4.9 % low (×3 kept); displacements and moments are
#: dominated by lower modes and the quasi-static part (≤ 2e-4 low at the coarse step), the
#: moments' kinks under an axle are caught by the kink instants.
_CANDIDATE_MARGINS = (1e-2, 0.15, 2e-2, 2e-2)
#: Windows kept per point and quantity (the highest local maxima within the margin).
_WINDOWS_PER_SERIES = 8
#: Fine samples per half window.
_FINE_PER_HALF = 5
#: Evaluation block (values per array) for memory control.
_BLOCK_VALUES = 400_000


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
class _Terms:
    """Every (segment, coordinate) term of the basis, flattened, and the event geometry."""

    seg: NDArray[np.int64]  # (T,) segment of each term
    coord: NDArray[np.int64]  # (T,) coordinate of each term
    beta: Array  # (T,)
    abcd: Array  # (T, 4)
    length: Array  # (T,) length of the term's segment
    gather: Array  # (T, n) 0/1: term → coordinate
    piece_edges: Array  # edges plus sub-edges (no segment longer than _MAX_BETA_L / β)
    piece_is_edge: NDArray[np.bool_]  # which piece edges are segment edges
    piece_edge_index: NDArray[np.int64]  # the segment edge of each piece edge (−1: sub-edge)


#: Event sub-edges keep β·(piece length) ≤ this, so that e^(−βℓ) never underflows.
_MAX_BETA_L = 300.0


def _model_terms(model: SegmentModel) -> _Terms:
    """The flattened terms of ``model`` (computed once per model)."""
    cached = model.__dict__.get("_terms")
    if cached is None:
        cached = _terms(model)
        model.__dict__["_terms"] = cached
    return cached


def _terms(model: SegmentModel) -> _Terms:
    seg, coord, beta, abcd, length = [], [], [], [], []
    # piece edges after the entry support (which is segment edge 0)
    pieces: list[float] = []
    is_edge: list[bool] = []
    edge_index: list[int] = []
    for s, sg in enumerate(model.segments):
        seg.append(np.full(sg.coords.size, s))
        coord.append(sg.coords)
        beta.append(sg.beta)
        abcd.append(sg.abcd)
        length.append(np.full(sg.coords.size, sg.length))
        n_sub = max(1, math.ceil(float(sg.beta.max(initial=0.0)) * sg.length / _MAX_BETA_L))
        for i in range(1, n_sub + 1):
            pieces.append(sg.start + sg.length * i / n_sub)
            is_edge.append(i == n_sub)
            edge_index.append(s + 1 if i == n_sub else -1)
    pieces[-1] = float(model.edges[-1])
    pieces.insert(0, 0.0)
    is_edge.insert(0, True)
    edge_index.insert(0, 0)
    c = np.concatenate(coord).astype(np.int64)
    gather = np.zeros((c.size, model.n))
    gather[np.arange(c.size), c] = 1.0
    return _Terms(
        seg=np.concatenate(seg).astype(np.int64),
        coord=c,
        beta=np.concatenate(beta),
        abcd=np.concatenate(abcd),
        length=np.concatenate(length),
        gather=gather,
        piece_edges=np.array(pieces),
        piece_is_edge=np.array(is_edge),
        piece_edge_index=np.array(edge_index, dtype=np.int64),
    )


@dataclass(frozen=True, eq=False)
class _SpeedTables:
    """Per term the transfer factors, per event the axle sums and the homogeneous state."""

    v: float
    lam: CArray  # (n,) λ per coordinate
    h_sin: CArray  # (T,) H(iβv) / m
    h_minus: Array  # (T,) H(−βv) / m
    h_plus: Array  # (T,) H(βv) / m
    qs: Array  # (T,) 1 / (m ω²)
    seg_bounds: Array  # (n_axles, n_seg + 1): travel s at which axle j reaches edge k
    s_e: Array  # (E,) sorted event positions (front-axle travel)
    z_amp: CArray  # (E, T) Σ_j P_j (A + iB) e^(iβξ_j) over the axles on the term's segment
    x_amp: Array  # (E, T) Σ_j P_j C e^(−βξ_j)
    w_amp: Array  # (E, T) Σ_j P_j D e^(−β(ℓ−ξ_j))
    Y: CArray  # (E, n) homogeneous amplitude just after each event
    t_end: float


def _h(sigma: NDArray[np.complexfloating], omega: Array, zeta: Array) -> CArray:
    """H(σ) = 1/(σ² + 2ζωσ + ω²)."""
    return np.asarray(
        1.0 / (sigma * sigma + 2.0 * zeta * omega * sigma + omega * omega), dtype=complex
    )


def _term_values(tm: _Terms, g: NDArray[np.int64], xi: Array) -> tuple[CArray, Array, Array]:
    """``(A + iB) e^(iβξ)``, ``C e^(−βξ)``, ``D e^(−β(ℓ−ξ))`` of terms ``g`` at local ``xi``
    (arrays of the same shape)."""
    b = tm.beta[g]
    bz = b * xi
    a, bb, c, d = (tm.abcd[g, i] for i in range(4))
    return (
        (a + 1j * bb) * (np.cos(bz) + 1j * np.sin(bz)),
        c * np.exp(-bz),
        d * np.exp(bz - b * tm.length[g]),
    )


def _speed_tables(model: SegmentModel, train: Train, v: float, t_free: float) -> _SpeedTables:
    tm = _model_terms(model)
    w = model.omega[tm.coord]
    z = model.zeta[tm.coord]
    m = model.mass[tm.coord]
    bv = tm.beta * v
    den = w * w - bv * bv + 2j * z * w * bv
    zz = np.where(np.abs(den) < 1e-9 * w * w, np.maximum(z, _ZETA_FLOOR), z)
    zeta = np.maximum(model.zeta, 0.0)
    lam = model.omega * (-zeta + 1j * np.sqrt(1.0 - zeta**2))
    seg_bounds = train.positions_m[:, None] + model.edges[None, :]
    piece_bounds = train.positions_m[:, None] + tm.piece_edges[None, :]
    order = np.argsort(piece_bounds.ravel(), kind="stable")
    s_e = piece_bounds.ravel()[order]
    z_amp, x_amp, w_amp = _amplitudes(tm, train, seg_bounds, s_e)
    tab = _SpeedTables(
        v=v,
        lam=lam,
        h_sin=_h(1j * bv, w, zz) / m,
        h_minus=np.real(_h(-bv + 0j, w, z)) / m,
        h_plus=np.real(_h(bv + 0j, w, z)) / m,
        qs=1.0 / (m * w * w),
        seg_bounds=seg_bounds,
        s_e=s_e,
        z_amp=z_amp,
        x_amp=x_amp,
        w_amp=w_amp,
        Y=np.zeros((0, model.n), dtype=complex),
        t_end=float(s_e[-1] / v + t_free),
    )
    axle, piece = np.divmod(order, tm.piece_edges.size)
    Y = _homogeneous(model, tm, train, tab, axle, tm.piece_edge_index[piece])
    return replace(tab, Y=Y)


def _amplitudes(
    tm: _Terms, train: Train, seg_bounds: Array, s_e: Array
) -> tuple[CArray, Array, Array]:
    """The axle sums of every term just after every event (the axles then on its segment)."""
    n_e, n_t = s_e.size, tm.coord.size
    z_amp = np.zeros((n_e, n_t), dtype=complex)
    x_amp = np.zeros((n_e, n_t))
    w_amp = np.zeros((n_e, n_t))
    P = train.loads_n
    for s in range(seg_bounds.shape[1] - 1):
        g = np.flatnonzero(tm.seg == s)
        if g.size == 0:
            continue
        on = (seg_bounds[None, :, s] <= s_e[:, None]) & (s_e[:, None] < seg_bounds[None, :, s + 1])
        ei, j = np.nonzero(on)
        if ei.size == 0:
            continue
        xi = (s_e[ei] - seg_bounds[j, s])[:, None]
        zt, xt, wt = _term_values(tm, g[None, :], xi)
        starts = np.flatnonzero(np.r_[True, ei[1:] != ei[:-1]])
        rows = ei[starts]
        pw = P[j][:, None]
        z_amp[rows[:, None], g[None, :]] = np.add.reduceat(zt * pw, starts, axis=0)
        x_amp[rows[:, None], g[None, :]] = np.add.reduceat(xt * pw, starts, axis=0)
        w_amp[rows[:, None], g[None, :]] = np.add.reduceat(wt * pw, starts, axis=0)
    return z_amp, x_amp, w_amp


def _psi_at(tm: _Terms, tab: _SpeedTables, xi: Array, derivative: int) -> Array:
    """dψ^d/dξ^d of every term at local ξ (broadcast (…, T)), ψ per unit load."""
    g = np.arange(tm.coord.size)
    zt, xt, wt = _term_values(tm, g, xi)
    b = tm.beta
    if derivative == 0:
        return (tab.h_sin * zt).imag + tab.h_minus * xt + tab.h_plus * wt
    return b * ((1j * tab.h_sin * zt).imag - tab.h_minus * xt + tab.h_plus * wt)


def _homogeneous(
    model: SegmentModel,
    tm: _Terms,
    train: Train,
    tab: _SpeedTables,
    axle: NDArray[np.int64],
    edge: NDArray[np.int64],
) -> CArray:
    """Y after every event: the decayed previous state plus the free vibration that keeps q and
    q' continuous where ψ jumps (an axle crossing a segment edge; sub-edges: no jump)."""
    n_seg = len(model.segments)
    jump = np.zeros((n_seg + 1, model.n))
    jump_d = np.zeros((n_seg + 1, model.n))
    for d, out in ((0, jump), (1, jump_d)):
        start = _psi_at(tm, tab, np.zeros(tm.coord.size), d)  # entering the term's segment
        end = _psi_at(tm, tab, tm.length, d)  # leaving it
        np.add.at(out, (tm.seg, tm.coord), start)
        np.add.at(out, (tm.seg + 1, tm.coord), -end)
    real = edge >= 0
    P = np.where(real, train.loads_n[axle], 0.0)[:, None]
    e_idx = np.maximum(edge, 0)
    d0 = P * jump[e_idx]
    d1 = tab.v * P * jump_d[e_idx]
    lam = tab.lam
    Z = -d0 + 1j * (d1 - lam.real * d0) / lam.imag
    Y = np.empty_like(Z)
    Y[0] = Z[0]
    decay = np.exp(lam[None, :] * (np.diff(tab.s_e) / tab.v)[:, None])
    for e in range(1, tab.s_e.size):
        Y[e] = Y[e - 1] * decay[e - 1] + Z[e]
    return Y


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
    tm = _model_terms(model)
    n_t = t.size
    parts: dict[int, Array] = {d: np.zeros((n_t, model.n)) for d in want}
    dyn = np.zeros((n_t, model.n)) if moment_x is not None else None
    block = max(1, _BLOCK_VALUES // max(1, tm.coord.size))
    for t0 in range(0, n_t, block):
        blk = slice(t0, min(n_t, t0 + block))
        _state_block(model, tm, tab, t[blk], blk, want, parts, dyn)
    mom = _static_moment(model, train, tab, t, moment_x) if moment_x is not None else None
    return _State(q=parts.get(0), qd=parts.get(1), qdd=parts.get(2), dyn=dyn, static_moment=mom)


def _state_block(
    model: SegmentModel,
    tm: _Terms,
    tab: _SpeedTables,
    t: Array,
    blk: slice,
    want: tuple[int, ...],
    parts: dict[int, Array],
    dyn: Array | None,
) -> None:
    """One block of times: particular part from the event amplitudes, homogeneous part."""
    vt = tab.v * t
    g = np.searchsorted(tab.s_e, vt, side="right") - 1
    before = g < 0
    gg = np.maximum(g, 0)
    tau = (t - tab.s_e[gg] / tab.v)[:, None]
    bv = tm.beta[None, :] * tab.v
    ph = bv * tau
    zr = tab.z_amp[gg] * (np.cos(ph) + 1j * np.sin(ph))  # Σ P (A+iB) e^{iβξ(t)}
    xr = tab.x_amp[gg] * np.exp(-bv * tau)
    wr = tab.w_amp[gg] * np.exp(bv * tau)
    hz, hx, hw = (tab.h_sin * zr).imag, tab.h_minus * xr, tab.h_plus * wr
    lt = tab.lam[None, :] * tau
    h = tab.Y[gg] * (np.exp(lt.real) * (np.cos(lt.imag) + 1j * np.sin(lt.imag)))
    for d in want:
        if d == 0:
            per_term = hz + hx + hw
        elif d == 1:
            per_term = bv * ((1j * tab.h_sin * zr).imag - hx + hw)
        else:
            per_term = bv * bv * (-hz + hx + hw)
        val = per_term @ tm.gather + (tab.lam[None, :] ** d * h).real
        val[before] = 0.0
        parts[d][blk] = val
    if dyn is not None:
        qs = tab.qs * (zr.imag + xr + wr)
        val = (hz + hx + hw - qs) @ tm.gather + h.real
        val[before] = 0.0
        dyn[blk] = val


def _static_moment(
    model: SegmentModel, train: Train, tab: _SpeedTables, t: Array, x: Array
) -> Array:
    """``Σ_j P_j IL_M(x, x_j(t))`` at every time and point (exact influence lines).

    The influence line is split as in :mod:`bridgecheck.model.statics`: the support moments
    (one three-moment solve per axle position, then linear between the supports of x's span)
    plus the simple-span moment ``min(a, ξ)(L − max(a, ξ))/L`` of the axles on x's own span,
    summed per time with ``bincount``; the same numbers as ``statics.influence_moment`` summed
    over the axles, without its (axles × points) intermediates."""
    st = model.statics
    edges = model.edges
    n_sp = edges.size - 1
    spans = np.diff(edges)
    kx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_sp - 1)
    sx = x - edges[kx]
    u = sx / spans[kx]
    out = np.zeros((t.size, x.size))
    a = tab.v * t[:, None] - train.positions_m[None, :]
    ti, j = np.nonzero((a >= 0.0) & (a <= float(edges[-1])))
    if ti.size == 0:
        return out
    ap, load = a[ti, j], train.loads_n[j]
    if st.continuous and n_sp > 1:
        sm = st.support_moments(ap) * load[:, None]  # (pairs, N + 1)
        smt = np.zeros((t.size, n_sp + 1))
        for c in range(1, n_sp):
            smt[:, c] = np.bincount(ti, weights=sm[:, c], minlength=t.size)
        out += smt[:, kx] * (1.0 - u)[None, :] + smt[:, kx + 1] * u[None, :]
    ka = np.clip(np.searchsorted(edges, ap, side="right") - 1, 0, n_sp - 1)
    for k in range(n_sp):
        cols = np.flatnonzero(kx == k)
        sel = np.flatnonzero(ka == k)
        if cols.size == 0 or sel.size == 0:
            continue
        sa, w, tk, L = ap[sel] - edges[k], load[sel] / spans[k], ti[sel], spans[k]
        for col in cols:
            g = w * np.minimum(sa, sx[col]) * (L - np.maximum(sa, sx[col]))
            out[:, col] += np.bincount(tk, weights=g, minlength=t.size)
    return out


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


def _candidates(values: Array, best: Array, margin: float) -> NDArray[np.int64]:
    """Indices of the coarse samples to refine: per column the highest local maxima within
    ``margin`` (relative) of its best."""
    n_t = values.shape[0]
    if n_t < 3:
        return np.arange(n_t, dtype=np.int64)
    ones = np.ones((1, values.shape[1]), dtype=bool)
    up = np.vstack([ones, values[1:] >= values[:-1]])
    down = np.vstack([values[:-1] >= values[1:], ones])
    near = values >= best[None, :] - margin * np.abs(best[None, :])
    peak = up & down & near
    picks = []
    for col in range(values.shape[1]):
        idx = np.flatnonzero(peak[:, col])
        if idx.size > _WINDOWS_PER_SERIES:
            idx = idx[np.argsort(values[idx, col])[-_WINDOWS_PER_SERIES:]]
        picks.append(idx)
    return np.unique(np.concatenate(picks)).astype(np.int64)


def _parabola_peak(win: Array, h: float, t_win: Array) -> tuple[Array, Array]:
    """Best of uniform window samples ``win`` (n_win, n_u, n_x) per point, lifted to the vertex
    of the parabola through the best sample and its two neighbours (when it is inside a window
    and the three are concave)."""
    n_win, n_u, n_x = win.shape
    inner_only = win.copy()
    # the window edges are coarse samples (already counted) or inner samples of the
    # neighbouring window: leave them out so that the best sample always has two neighbours
    inner_only[:, 0, :] = -np.inf
    inner_only[:, -1, :] = -np.inf
    flat = inner_only.reshape(n_win * n_u, n_x)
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
    t = np.arange(math.floor(tab.t_end / dt) + 1, dtype=float) * dt
    if t[-1] < tab.t_end:
        t = np.append(t, tab.t_end)
    w, a, m = _series(model, train, tab, t, x, rows)
    coarse = [np.abs(w), np.abs(a), m, -m]
    picks = np.unique(
        np.concatenate(
            [
                _candidates(c, c.max(axis=0), margin)
                for c, margin in zip(coarse, _CANDIDATE_MARGINS, strict=True)
            ]
        )
    )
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
    t = np.arange(math.floor(tab.t_end / dt + 1e-9) + 1, dtype=float) * dt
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
