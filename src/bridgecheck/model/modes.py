"""Exact bending modes of Euler–Bernoulli girders on rigid point supports.

A girder of N spans ``L_i`` (bending stiffness ``EI_i`` and mass ``m_i`` constant on each span)
rests on N + 1 rigid pinned supports. On span i, with ``β_i = (ω² m_i / EI_i)^(1/4)`` and the
local coordinate ``ξ ∈ [0, L_i]``, every mode is exactly

    φ(ξ) = A sin βξ + B cos βξ + C e^(−βξ) + D e^(−β(L_i − ξ))

(the exponential pair instead of sinh/cosh keeps long spans well conditioned: both are ≤ 1 on
the span). Frequencies are found by **Wittrick–Williams counting** (W. H. Wittrick
and F. W. Williams, a general algorithm for the natural frequencies of elastic structures,
Q. J. Mech. Appl. Math. 24, 1971: the number of natural frequencies of a structure below ω equals
Σ J0_i(ω) + s{K(ω)}): J0_i is the
number of clamped–clamped frequencies of span i below ω (cos λ cosh λ = 1, λ = β_i L_i) and
s{K} the number of negative pivots of the (N+1)×(N+1) tridiagonal dynamic stiffness matrix
of the support rotations (the Euler–Bernoulli member's dynamic stiffness, e.g. [Clough1993]):

    k_near = EI β (sin λ cosh λ − cos λ sinh λ) / (1 − cos λ cosh λ)
    k_far  = EI β (sinh λ − sin λ) / (1 − cos λ cosh λ)

(4EI/L and 2EI/L in the static limit). The count is exact through the poles of K and the
modes whose support rotations or moments vanish (commensurate spans), and it never drops a
root in a cluster: each frequency is bisected on the count itself. The shape of each mode is
the null vector of the 4N×4N coefficient matrix of the conditions (zero deflection at every
support, zero moment at the two ends, continuous slope and moment at every pier), normalised
to ``∫ m φ² dx = 1`` (repeated frequencies: a mass-orthonormal basis of the null space).

Equal spans have the closed-form frequency equation of the dynamic three-moment equation,
``(coth λ − cot λ) + cos(jπ/N)(csc λ − csch λ) = 0`` plus ``λ = nπ``; the tests check the
roots against it.

A viaduct of simple spans (``continuity = "simple"``) has the union of the spans' sine modes
(:func:`simple_span_modes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError

__all__ = [
    "GirderModes",
    "continuous_modes",
    "count_modes_below",
    "girder_modes",
    "simple_span_modes",
]

Array = NDArray[np.float64]

#: Bisection steps on the mode count (each halves the bracket: 2^-80 ≪ machine precision).
_BISECTION_STEPS = 80
#: Frequencies closer than this (relative) are treated as one repeated frequency.
_REPEATED = 1e-9
#: Gauss–Legendre points per sub-interval of length ≤ π/β in the mass integrals.
_GAUSS_POINTS = 16


# ------------------------------------------------------------------------------ the result
@dataclass(frozen=True, eq=False)
class GirderModes:
    """The lowest modes of a girder, mass-normalised (``∫ m φ_n φ_k dx = δ_nk``).

    Attributes:
        spans_m: (N,) span lengths.
        ei_nm2, mass_kg_per_m: (N,) per-span bending stiffness and mass per metre.
        omega: (n,) circular frequencies [rad/s], increasing.
        beta: (n, N) wavenumber β of each mode on each span [1/m].
        coef: (n, N, 4) the coefficients (A, B, C, D) of each mode on each span.
        continuity: ``"continuous"`` or ``"simple"``.
    """

    spans_m: Array
    ei_nm2: Array
    mass_kg_per_m: Array
    omega: Array
    beta: Array
    coef: Array
    continuity: str = "continuous"

    @property
    def n(self) -> int:
        return int(self.omega.size)

    @property
    def edges_m(self) -> Array:
        """Support positions from the entry support (x = 0)."""
        return np.concatenate([[0.0], np.cumsum(self.spans_m)])

    @property
    def frequencies_hz(self) -> Array:
        return self.omega / (2.0 * math.pi)

    def shape(self, x_m: ArrayLike, derivative: int = 0) -> Array:
        """φ_n(x) (or its first or second x-derivative) of every mode, shape ``x.shape + (n,)``;
        zero off the girder."""
        if derivative not in (0, 1, 2):
            raise SolverError(f"mode shape derivative {derivative} not available (0, 1 or 2)")
        x = np.asarray(x_m, dtype=float)
        flat = x.reshape(-1)
        edges = self.edges_m
        span = np.clip(np.searchsorted(edges, flat, side="right") - 1, 0, self.spans_m.size - 1)
        out = np.zeros((flat.size, self.n))
        for s in range(self.spans_m.size):
            pts = np.flatnonzero(span == s)
            if pts.size:
                xi = flat[pts] - edges[s]
                out[pts] = span_values(
                    xi, self.beta[:, s], self.coef[:, s], self.spans_m[s], derivative
                )
        inside = (flat >= 0.0) & (flat <= edges[-1])
        out[~inside] = 0.0
        return out.reshape(x.shape + (self.n,))

    def dominant_span(self) -> NDArray[np.int64]:
        """Per mode, the span (0-based) where |φ| is largest (sampled 64 points per span)."""
        best = np.zeros((self.n, self.spans_m.size))
        u = np.linspace(0.0, 1.0, 65)
        for s in range(self.spans_m.size):
            vals = span_values(
                u * self.spans_m[s], self.beta[:, s], self.coef[:, s], self.spans_m[s], 0
            )
            best[:, s] = np.abs(vals).max(axis=0)
        return np.asarray(np.argmax(best, axis=1), dtype=np.int64)

    def mass_matrix(self) -> Array:
        """``∫ m φ_i φ_j dx`` by composite Gauss–Legendre (the identity up to round-off)."""
        total = np.zeros((self.n, self.n))
        for s in range(self.spans_m.size):
            xi, w = _gauss_nodes(float(self.spans_m[s]), float(self.beta[:, s].max(initial=0.0)))
            vals = span_values(xi, self.beta[:, s], self.coef[:, s], self.spans_m[s], 0)
            total += self.mass_kg_per_m[s] * (vals * w[:, None]).T @ vals
        return total


def span_values(xi: Array, beta: Array, coef: Array, length: float, derivative: int = 0) -> Array:
    """φ (or φ′, φ″) on one span at local ``xi`` for modes with ``beta`` (n,), ``coef`` (n, 4);
    shape (len(xi), n)."""
    b = beta[None, :]
    z = np.asarray(xi, dtype=float)[:, None]
    a, bb, c, d = (coef[None, :, i] for i in range(4))
    sn, cs = np.sin(b * z), np.cos(b * z)
    el, er = np.exp(-b * z), np.exp(-b * (length - z))
    if derivative == 0:
        return a * sn + bb * cs + c * el + d * er
    if derivative == 1:
        return b * (a * cs - bb * sn - c * el + d * er)
    return b * b * (-a * sn - bb * cs + c * el + d * er)


def _gauss_nodes(length: float, beta_max: float) -> tuple[Array, Array]:
    """Composite Gauss–Legendre nodes and weights on [0, length], sub-intervals ≤ π/β."""
    n_sub = max(1, math.ceil(length * beta_max / math.pi))
    g, w = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
    h = length / n_sub
    starts = np.arange(n_sub) * h
    xi = (starts[:, None] + 0.5 * h * (g[None, :] + 1.0)).ravel()
    return xi, np.tile(0.5 * h * w, n_sub)


# ------------------------------------------------------------------------------ counting
def _betas(omega: Array, ei: Array, mass: Array) -> Array:
    """β = (ω² m / EI)^(1/4) per frequency and span, shape (n_ω, N)."""
    return np.sqrt(omega)[:, None] * (mass / ei)[None, :] ** 0.25


def _clamped_count(lam: Array) -> Array:
    """J0: clamped–clamped frequencies of a span below λ = βL (roots of cos λ cosh λ = 1).

    ``J0 = i − (1 − (−1)^i sgn(1 − cos λ cosh λ))/2`` with ``i = ⌊λ/π⌋`` (Wittrick–Williams for
    a clamped–clamped Euler–Bernoulli member); the sign is taken of ``2e^(−λ)(1 − cos λ cosh λ)``
    to avoid overflow.
    """
    i = np.floor(lam / math.pi)
    e1 = np.exp(-lam)
    sg = np.sign(2.0 * e1 - np.cos(lam) * (1.0 + e1 * e1))
    parity = np.where(np.mod(i, 2.0) == 0.0, 1.0, -1.0)
    return i - 0.5 * (1.0 - parity * sg)


def _member_stiffness(lam: Array, ei_beta: Array) -> tuple[Array, Array]:
    """Near and far rotational dynamic stiffness of pinned–pinned members (module docstring),
    numerator and denominator multiplied by 2e^(−λ) (no overflow for long spans)."""
    s, c = np.sin(lam), np.cos(lam)
    e1 = np.exp(-lam)
    e2 = e1 * e1
    den = 2.0 * e1 - c * (1.0 + e2)
    den = np.where(den == 0.0, 1e-300, den)
    near = ei_beta * (s * (1.0 + e2) - c * (1.0 - e2)) / den
    far = ei_beta * ((1.0 - e2) - 2.0 * e1 * s) / den
    return near, far


def _negative_pivots(diag: Array, off: Array) -> Array:
    """Negative pivots of the LDLᵀ factorisation of symmetric tridiagonal matrices
    (rows: one matrix per frequency; ``diag`` (n_ω, m), ``off`` (n_ω, m − 1))."""
    count = np.zeros(diag.shape[0])
    d = diag[:, 0].copy()
    tiny = 1e-300
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        for i in range(diag.shape[1]):
            if i > 0:
                # a pivot perturbed to −tiny makes the next one +∞: the Sturm count is unchanged
                d = diag[:, i] - off[:, i - 1] ** 2 / d
            d = np.where((d == 0.0) | np.isnan(d), -tiny, d)
            count += d < 0.0
    return count


def count_modes_below(
    spans_m: ArrayLike, ei_nm2: ArrayLike, mass_kg_per_m: ArrayLike, omega: ArrayLike
) -> NDArray[np.int64]:
    """Number of natural circular frequencies below each ``omega`` (Wittrick–Williams).

    Continuous girder on rigid pinned supports; the count is exact (module docstring).
    """
    spans = np.asarray(spans_m, dtype=float).ravel()
    ei = np.broadcast_to(np.asarray(ei_nm2, dtype=float), spans.shape)
    mass = np.broadcast_to(np.asarray(mass_kg_per_m, dtype=float), spans.shape)
    w = np.atleast_1d(np.asarray(omega, dtype=float)).ravel()
    beta = _betas(np.maximum(w, 0.0), ei, mass)
    lam = beta * spans[None, :]
    j0 = _clamped_count(lam).sum(axis=1)
    near, far = _member_stiffness(lam, ei[None, :] * beta)
    n = spans.size
    diag = np.zeros((w.size, n + 1))
    diag[:, :n] += near
    diag[:, 1:] += near
    total = j0 + _negative_pivots(diag, far)
    return np.asarray(np.where(w > 0, total, 0.0), dtype=np.int64)


def _frequencies(spans: Array, ei: Array, mass: Array, n_modes: int) -> Array:
    """The lowest ``n_modes`` circular frequencies, bisected on the Wittrick–Williams count."""

    def count(w: Array) -> NDArray[np.int64]:
        return count_modes_below(spans, ei, mass, w)

    # upper bracket: at least n_modes frequencies below it
    beta_guess = (n_modes + 1) * math.pi / float(spans.sum())
    hi = beta_guess**2 * float(np.sqrt(ei / mass).max())
    while int(count(np.array([hi]))[0]) < n_modes:
        hi *= 2.0
    k = np.arange(1, n_modes + 1)
    lo_b = np.zeros(n_modes)
    hi_b = np.full(n_modes, hi)
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo_b + hi_b)
        enough = count(mid) >= k
        hi_b = np.where(enough, mid, hi_b)
        lo_b = np.where(enough, lo_b, mid)
        if np.all(hi_b - lo_b <= 2e-16 * hi_b):
            break
    return 0.5 * (lo_b + hi_b)


# ------------------------------------------------------------------------------ shapes
def _coefficient_matrix(omega: float, spans: Array, ei: Array, mass: Array) -> Array:
    """The 4N×4N conditions on (A, B, C, D) of every span at ω (module docstring)."""
    n = spans.size
    beta = _betas(np.array([omega]), ei, mass)[0]
    lam = beta * spans
    rows = []

    def row() -> Array:
        r = np.zeros(4 * n)
        rows.append(r)
        return r

    def at_start(i: int, d: int) -> Array:  # φ^(d)(0) / β^d
        e = math.exp(-lam[i])
        return np.array([[0, 1, 1, e], [1, 0, -1, e], [0, -1, 1, e]][d], dtype=float)

    def at_end(i: int, d: int) -> Array:  # φ^(d)(L) / β^d
        s, c, e = math.sin(lam[i]), math.cos(lam[i]), math.exp(-lam[i])
        return np.array([[s, c, e, 1], [c, -s, -e, 1], [-s, -c, e, 1]][d], dtype=float)

    for i in range(n):
        row()[4 * i : 4 * i + 4] = at_start(i, 0)
        row()[4 * i : 4 * i + 4] = at_end(i, 0)
    row()[0:4] = at_start(0, 2)
    row()[4 * n - 4 :] = at_end(n - 1, 2)
    for i in range(n - 1):
        sl, sr = slice(4 * i, 4 * i + 4), slice(4 * i + 4, 4 * i + 8)
        bs = max(beta[i], beta[i + 1])
        r = row()
        r[sl] = beta[i] / bs * at_end(i, 1)
        r[sr] = -beta[i + 1] / bs * at_start(i + 1, 1)
        ms = max(ei[i] * beta[i] ** 2, ei[i + 1] * beta[i + 1] ** 2)
        r = row()
        r[sl] = ei[i] * beta[i] ** 2 / ms * at_end(i, 2)
        r[sr] = -ei[i + 1] * beta[i + 1] ** 2 / ms * at_start(i + 1, 2)
    return np.array(rows)


def _null_vectors(omega: float, spans: Array, ei: Array, mass: Array, m: int) -> Array:
    """The ``m`` right singular vectors of the smallest singular values, shape (m, 4N)."""
    a = _coefficient_matrix(omega, spans, ei, mass)
    _, sv, vt = np.linalg.svd(a)
    if sv[-m] > 1e-6 * sv[0]:
        raise SolverError(
            f"mode at {omega / (2 * math.pi):.6g} Hz: the support conditions are not singular "
            f"(σ_min/σ_max = {sv[-m] / sv[0]:.2e}); the frequency search did not converge"
        )
    return np.asarray(vt[-m:], dtype=float)


def _orient(modes: GirderModes) -> GirderModes:
    """Sign convention: the largest |φ| (sampled) of every mode is positive."""
    u = np.linspace(0.0, 1.0, 129)
    best_val = np.zeros(modes.n)
    best_abs = np.zeros(modes.n)
    for s in range(modes.spans_m.size):
        vals = span_values(
            u * modes.spans_m[s], modes.beta[:, s], modes.coef[:, s], modes.spans_m[s], 0
        )
        k = np.argmax(np.abs(vals), axis=0)
        v = vals[k, np.arange(modes.n)]
        better = np.abs(v) > best_abs + 1e-12 * np.maximum(best_abs, 1e-300)
        best_abs = np.where(better, np.abs(v), best_abs)
        best_val = np.where(better, v, best_val)
    sign = np.where(best_val < 0, -1.0, 1.0)
    return GirderModes(
        spans_m=modes.spans_m,
        ei_nm2=modes.ei_nm2,
        mass_kg_per_m=modes.mass_kg_per_m,
        omega=modes.omega,
        beta=modes.beta,
        coef=modes.coef * sign[:, None, None],
        continuity=modes.continuity,
    )


def _normalise(modes: GirderModes, groups: list[list[int]]) -> GirderModes:
    """Mass-orthonormalise each group of (nearly) repeated modes (Cholesky of its Gram matrix)."""
    gram = modes.mass_matrix()
    coef = modes.coef.copy()
    for g in groups:
        sub = gram[np.ix_(g, g)]
        low = np.linalg.cholesky(sub)
        t = np.linalg.inv(low)  # rows: new modes as combinations of the old
        flat = coef[g].reshape(len(g), -1)
        coef[g] = (t @ flat).reshape(len(g), *coef.shape[1:])
    return GirderModes(
        spans_m=modes.spans_m,
        ei_nm2=modes.ei_nm2,
        mass_kg_per_m=modes.mass_kg_per_m,
        omega=modes.omega,
        beta=modes.beta,
        coef=coef,
        continuity=modes.continuity,
    )


def _groups(omega: Array) -> list[list[int]]:
    """Consecutive modes whose frequencies agree within :data:`_REPEATED` (relative)."""
    out: list[list[int]] = [[0]]
    for k in range(1, omega.size):
        if omega[k] - omega[out[-1][-1]] <= _REPEATED * omega[k]:
            out[-1].append(k)
        else:
            out.append([k])
    return out


def continuous_modes(
    spans_m: ArrayLike, ei_nm2: ArrayLike, mass_kg_per_m: ArrayLike, n_modes: int
) -> GirderModes:
    """The lowest ``n_modes`` exact modes of a continuous girder (module docstring)."""
    spans, ei, mass = _girder_arrays(spans_m, ei_nm2, mass_kg_per_m)
    if not (isinstance(n_modes, int) and 1 <= n_modes <= 1000):
        raise InputError("n_modes", n_modes, "an integer in [1, 1000]")
    omega = _frequencies(spans, ei, mass, n_modes)
    groups = _groups(omega)
    n = spans.size
    coef = np.zeros((n_modes, n, 4))
    for g in groups:
        w = float(np.mean(omega[g]))
        vecs = _null_vectors(w, spans, ei, mass, len(g))
        for j, k in enumerate(g):
            coef[k] = vecs[j].reshape(n, 4)
    raw = GirderModes(
        spans_m=spans,
        ei_nm2=ei,
        mass_kg_per_m=mass,
        omega=omega,
        beta=_betas(omega, ei, mass),
        coef=coef,
    )
    return _orient(_normalise(raw, groups))


def simple_span_modes(
    spans_m: ArrayLike, ei_nm2: ArrayLike, mass_kg_per_m: ArrayLike, n_per_span: int
) -> GirderModes:
    """The sine modes of independent simple spans on one line, sorted by frequency:
    ``φ = √(2/(m L)) sin(kπξ/L)`` on its span and 0 elsewhere, k = 1 … ``n_per_span``."""
    spans, ei, mass = _girder_arrays(spans_m, ei_nm2, mass_kg_per_m)
    n = spans.size
    k = np.arange(1, n_per_span + 1, dtype=float)
    rows = []
    for s in range(n):
        beta = k * math.pi / spans[s]
        omega = beta**2 * math.sqrt(ei[s] / mass[s])
        rows += [(float(omega[j]), s, float(beta[j])) for j in range(k.size)]
    rows.sort(key=lambda r: (r[0], r[1]))
    m = len(rows)
    beta_arr = np.zeros((m, n))
    coef = np.zeros((m, n, 4))
    for i, (_, s, b) in enumerate(rows):
        beta_arr[i, :] = b  # β only matters on the span that carries the mode
        coef[i, s, 0] = math.sqrt(2.0 / (mass[s] * spans[s]))
    return GirderModes(
        spans_m=spans,
        ei_nm2=ei,
        mass_kg_per_m=mass,
        omega=np.array([r[0] for r in rows]),
        beta=beta_arr,
        coef=coef,
        continuity="simple",
    )


def girder_modes(
    spans_m: ArrayLike,
    ei_nm2: ArrayLike,
    mass_kg_per_m: ArrayLike,
    n_modes: int,
    continuity: Literal["continuous", "simple"] = "continuous",
) -> GirderModes:
    """The lowest ``n_modes`` modes of a continuous girder or of a viaduct of simple spans."""
    if continuity == "simple":
        all_modes = simple_span_modes(spans_m, ei_nm2, mass_kg_per_m, n_modes)
        keep = slice(0, n_modes)
        return GirderModes(
            spans_m=all_modes.spans_m,
            ei_nm2=all_modes.ei_nm2,
            mass_kg_per_m=all_modes.mass_kg_per_m,
            omega=all_modes.omega[keep],
            beta=all_modes.beta[keep],
            coef=all_modes.coef[keep],
            continuity="simple",
        )
    return continuous_modes(spans_m, ei_nm2, mass_kg_per_m, n_modes)


def _girder_arrays(
    spans_m: ArrayLike, ei_nm2: ArrayLike, mass_kg_per_m: ArrayLike
) -> tuple[Array, Array, Array]:
    spans = np.asarray(spans_m, dtype=float).ravel()
    if spans.size < 1 or not np.all(np.isfinite(spans)) or np.any(spans <= 0):
        raise InputError("spans_m", spans.tolist(), "one or more span lengths > 0 (m)")
    ei = np.array(np.broadcast_to(np.asarray(ei_nm2, dtype=float), spans.shape))
    mass = np.array(np.broadcast_to(np.asarray(mass_kg_per_m, dtype=float), spans.shape))
    if not (np.all(np.isfinite(ei)) and np.all(ei > 0)):
        raise InputError("EI_Nm2", ei.tolist(), "positive values (N·m²)")
    if not (np.all(np.isfinite(mass)) and np.all(mass > 0)):
        raise InputError("mass_kg_per_m", mass.tolist(), "positive values (kg/m)")
    return spans, ei, mass
