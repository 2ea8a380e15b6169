"""The bridge as the time-stepping core sees it: generalised coordinates and shape functions.

A :class:`BridgeBasis` holds ``n`` generalised coordinates ``q`` with *diagonal* mass, damping
and stiffness, and the shape-function row ``N(x)`` (and its first and second x-derivatives)
that gives the deck displacement at a contact point, ``w(x) = N(x)·q`` (downward positive).
The deck line is ``x ∈ [0, length_m]`` with ``x = 0`` at the entry support; ``N(x) = 0``
outside it (an axle off the deck rides on rigid ground).

Kinds (contract shared with the multi-span and irregularity work):

``"modal"``
    ``φ_n(x) = sin(nπx/L)`` of one simply supported span, ``mode_numbers`` = n.
``"fe"``
    Hermite beam elements; ``N(x) = H(x)·Φ`` with the nodal rows ``phi_w`` (displacement) and
    ``phi_t`` (rotation) of the retained FE modes Φ at the nodes ``node_x_m``. Uniform meshes
    keep ``element_m`` > 0 (the element is found by division); non-uniform meshes set
    ``element_m`` = 0 and the element is found by search. ``load_model`` = ``"nodal"`` splits
    a point load linearly between the element's two nodes (no derivatives).
``"segments"``
    Piecewise closed forms. On segment ``s`` (``edges_m[s] ≤ x < edges_m[s+1]``, the last one
    closed) with local ``ξ = x − edges_m[s]`` and ``ℓ = edges_m[s+1] − edges_m[s]``, every
    term ``k`` in ``seg_ptr[s] … seg_ptr[s+1]−1`` adds to coordinate ``j = seg_coord[k]``::

        φ_j(x) = A sin βξ + B cos βξ + C e^(−βξ) + D e^(−β(ℓ−ξ)),  (β, A, B, C, D) = seg_terms[k]
        φ_j'(x) = β (A cos βξ − B sin βξ − C e^(−βξ) + D e^(−β(ℓ−ξ)))
        φ_j''(x) = β² (−A sin βξ − B cos βξ + C e^(−βξ) + D e^(−β(ℓ−ξ)))

    and ``φ_j = 0`` on segments that list no term for ``j``. The exponential pair (instead of
    sinh/cosh) keeps long spans well conditioned: both exponentials are ≤ 1 on the segment.
    Built by :func:`segments_basis` (validated); the compiled kernel evaluates this form.
``"rigid"``
    No coordinates (``n = 0``): vehicles on rigid ground, the plain-track baseline.

Deck acceleration (EN 1990:2002+A1 A2.4.4.2.1(4)P) uses the coordinates flagged in
``accel_mask`` (frequency ≤ ``cutoff_hz``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError

__all__ = [
    "BASIS_KINDS",
    "BridgeBasis",
    "hermite",
    "segments_basis",
]

#: The kinds of basis the core integrates (see the module docstring).
BASIS_KINDS: tuple[str, ...] = ("modal", "fe", "segments", "rigid")


def _empty(dtype: type = float) -> NDArray[Any]:
    return np.zeros(0, dtype=dtype)


@dataclass(frozen=True, eq=False)
class BridgeBasis:
    """Generalised coordinates of the bridge with diagonal M, C, K.

    Attributes:
        kind: one of :data:`BASIS_KINDS`.
        span_m: L of a single span (for several spans: the deck length, ``length_m``).
        mass, damping, stiffness: (n,) generalised mass, damping coefficient and stiffness.
        frequencies_hz: (n,) natural frequencies of the coordinates.
        accel_mask: (n,) True for the coordinates used for deck acceleration (f ≤ cutoff).
        cutoff_hz: the acceleration cut-off frequency used.
        mode_numbers: modal only, (n,) the n of sin(nπx/L).
        element_m: FE on a uniform mesh, the element length (0 on a non-uniform mesh).
        phi_w, phi_t: FE only, (n_nodes, n) nodal displacement and rotation rows of Φ.
        info: description (element size, number of elements ...).
        load_model: FE only, ``"consistent"`` or ``"nodal"`` (see SolverSettings.fe_load_model).
        length_m: length of the deck line, x ∈ [0, length_m] (0 → ``span_m``).
        support_x_m: positions of the supports (empty → ``(0, span_m)``).
        node_x_m: FE only, node positions (empty → uniform, ``element_m`` apart).
        edges_m, seg_ptr, seg_coord, seg_terms: segments only (module docstring).
        first_frequency_hz: f1 of the structure (free-vibration default 2/f1); 0 → lowest
            coordinate frequency.
    """

    kind: str
    span_m: float
    mass: NDArray[np.float64]
    damping: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    frequencies_hz: NDArray[np.float64]
    accel_mask: NDArray[np.bool_]
    cutoff_hz: float
    mode_numbers: NDArray[np.float64] | None = None
    element_m: float = 0.0
    phi_w: NDArray[np.float64] | None = None
    phi_t: NDArray[np.float64] | None = None
    info: dict[str, object] = field(default_factory=dict)
    load_model: str = "consistent"
    length_m: float = 0.0
    support_x_m: NDArray[np.float64] = field(default_factory=_empty)
    node_x_m: NDArray[np.float64] = field(default_factory=_empty)
    edges_m: NDArray[np.float64] = field(default_factory=_empty)
    seg_ptr: NDArray[np.int64] = field(default_factory=lambda: _empty(np.int64))
    seg_coord: NDArray[np.int64] = field(default_factory=lambda: _empty(np.int64))
    seg_terms: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 5)))
    first_frequency_hz: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in BASIS_KINDS:
            raise SolverError(f"unknown basis kind {self.kind!r} (one of {', '.join(BASIS_KINDS)})")
        if self.length_m <= 0.0:
            object.__setattr__(self, "length_m", float(self.span_m))
        if self.support_x_m.size == 0:
            object.__setattr__(self, "support_x_m", np.array([0.0, float(self.span_m)]))
        if self.kind == "fe" and self.node_x_m.size == 0 and self.phi_w is not None:
            nodes = np.arange(self.phi_w.shape[0], dtype=float) * self.element_m
            object.__setattr__(self, "node_x_m", nodes)
        if self.first_frequency_hz <= 0.0 and self.frequencies_hz.size:
            object.__setattr__(self, "first_frequency_hz", float(self.frequencies_hz.min()))

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])

    @property
    def highest_acceleration_frequency_hz(self) -> float:
        """Frequency of the highest coordinate kept for acceleration (0 without coordinates)."""
        if self.n == 0:
            return 0.0
        f = self.frequencies_hz[self.accel_mask]
        return float(f.max()) if f.size else float(self.frequencies_hz[0])

    @property
    def reference_x_m(self) -> float:
        """Where the maxima of a passage are taken by default: the middle of the first span."""
        return 0.5 * float(self.support_x_m[0] + self.support_x_m[1])

    # ---------------------------------------------------------------- shape functions
    def shape(self, x_m: ArrayLike, derivative: int = 0) -> NDArray[np.float64]:
        """Row(s) ``N(x)`` (``derivative`` = 0), ``N'(x)`` (1) or ``N''(x)`` (2).

        Shape ``x.shape + (n,)``. Zero outside the deck line [0, length_m] (an axle off the
        bridge rides on rigid ground).
        """
        if derivative not in (0, 1, 2):
            raise SolverError(f"shape derivative {derivative} not available (0, 1 or 2)")
        x = np.asarray(x_m, dtype=float)
        if self.kind == "modal":
            out = _sine_rows(x, self.span_m, self.mode_numbers, derivative)
        elif self.kind == "fe":
            out = self._fe_rows(x, derivative)
        elif self.kind == "segments":
            out = _segment_rows(x, self, derivative)
        else:
            return np.zeros(x.shape + (0,))
        out *= ((x >= 0.0) & (x <= self.length_m))[..., None]
        return out

    def _fe_rows(self, x: NDArray[np.float64], derivative: int) -> NDArray[np.float64]:
        """FE rows: Hermite cubic (or the linear 'nodal' split) on the element containing x."""
        assert self.phi_w is not None and self.phi_t is not None
        element, xi, h = self._fe_element(x)
        if self.load_model == "nodal":
            if derivative != 0:
                raise SolverError(
                    "the 'nodal' FE load model has no shape derivatives "
                    "(convective terms need fe_load_model = 'consistent')"
                )
            return (1.0 - xi)[..., None] * self.phi_w[element] + xi[..., None] * self.phi_w[
                element + 1
            ]
        h1, h2, h3, h4 = hermite(xi, h, derivative)
        return (
            h1[..., None] * self.phi_w[element]
            + h2[..., None] * self.phi_t[element]
            + h3[..., None] * self.phi_w[element + 1]
            + h4[..., None] * self.phi_t[element + 1]
        )

    def _fe_element(
        self, x: NDArray[np.float64]
    ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64] | float]:
        """Element index, local coordinate ξ ∈ [0, 1] and element length at each x."""
        assert self.phi_w is not None
        n_el = self.phi_w.shape[0] - 1
        if self.element_m > 0.0:  # uniform mesh: element by division
            h = self.element_m
            s = np.clip(x, 0.0, self.length_m) / h
            element = np.minimum(np.floor(s).astype(np.int64), n_el - 1)
            return element, s - element, h
        nodes = self.node_x_m
        xc = np.clip(x, nodes[0], nodes[-1])
        element = np.clip(np.searchsorted(nodes, xc, side="right") - 1, 0, n_el - 1)
        length = nodes[element + 1] - nodes[element]
        return element, (xc - nodes[element]) / length, length

    def displacement(self, q: ArrayLike, x_m: ArrayLike) -> NDArray[np.float64]:
        """Deck displacement ``N(x)·q`` (downward positive)."""
        return self.shape(x_m) @ np.asarray(q, dtype=float)


def _sine_rows(
    x: NDArray[np.float64], span_m: float, mode_numbers: NDArray[np.float64] | None, derivative: int
) -> NDArray[np.float64]:
    """Rows of sin(nπx/L) (or its derivatives) for n = 1 … N.

    sin(nθ), cos(nθ) by the Chebyshev recurrence f_{n+1} = 2cosθ·f_n − f_{n−1} (one sin and one
    cos per point instead of N; the error grows like n·ε).
    """
    assert mode_numbers is not None
    n = mode_numbers.size
    k = mode_numbers * (math.pi / span_m)
    th = x * (math.pi / span_m)
    s1 = np.sin(th)
    c1 = np.cos(th)
    out = np.empty(x.shape + (n,))
    prev = np.zeros_like(th) if derivative != 1 else np.ones_like(th)
    cur = s1 if derivative != 1 else c1
    two_c = 2.0 * c1
    for i in range(n):
        out[..., i] = cur
        prev, cur = cur, two_c * cur - prev
    if derivative == 1:
        out *= k
    elif derivative == 2:
        out *= -(k * k)
    return out


def _segment_rows(x: NDArray[np.float64], b: BridgeBasis, derivative: int) -> NDArray[np.float64]:
    """Rows of the piecewise closed forms of a ``"segments"`` basis (module docstring)."""
    edges = b.edges_m
    n_seg = edges.size - 1
    flat = x.reshape(-1)
    out = np.zeros((flat.size, b.n))
    seg = np.clip(np.searchsorted(edges, flat, side="right") - 1, 0, n_seg - 1)
    for s in range(n_seg):
        lo, hi = int(b.seg_ptr[s]), int(b.seg_ptr[s + 1])
        pts = np.flatnonzero(seg == s)
        if hi == lo or pts.size == 0:
            continue
        ell = edges[s + 1] - edges[s]
        xi = (flat[pts] - edges[s])[:, None]
        beta, a, bb, c, d = (b.seg_terms[lo:hi, i][None, :] for i in range(5))
        sn, cs = np.sin(beta * xi), np.cos(beta * xi)
        e_left, e_right = np.exp(-beta * xi), np.exp(-beta * (ell - xi))
        if derivative == 0:
            val = a * sn + bb * cs + c * e_left + d * e_right
        elif derivative == 1:
            val = beta * (a * cs - bb * sn - c * e_left + d * e_right)
        else:
            val = beta * beta * (-a * sn - bb * cs + c * e_left + d * e_right)
        out[pts[:, None], b.seg_coord[lo:hi][None, :]] = val
    return out.reshape(x.shape + (b.n,))


def hermite(
    xi: NDArray[np.float64], h: float | NDArray[np.float64], derivative: int = 0
) -> tuple[NDArray[np.float64], ...]:
    """Cubic Hermite functions of a beam element of length h at local ξ = (x − x_e)/h.

    Ordering (w_i, θ_i, w_j, θ_j); the rotation functions carry the factor h. ``derivative``
    gives d/dx (1) or d²/dx² (2).
    """
    xi2 = xi * xi
    if derivative == 0:
        return (
            1 - 3 * xi2 + 2 * xi2 * xi,
            h * (xi - 2 * xi2 + xi2 * xi),
            3 * xi2 - 2 * xi2 * xi,
            h * (xi2 * xi - xi2),
        )
    if derivative == 1:
        return (
            (-6 * xi + 6 * xi2) / h,
            1 - 4 * xi + 3 * xi2,
            (6 * xi - 6 * xi2) / h,
            3 * xi2 - 2 * xi,
        )
    if derivative == 2:
        return ((-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h)
    raise SolverError(f"shape derivative {derivative} not available (0, 1 or 2)")


# ------------------------------------------------------------------------- segments basis
def _check_generalised(
    m: NDArray[np.float64], c: NDArray[np.float64], k: NDArray[np.float64]
) -> None:
    """Diagonal generalised matrices of one size: mass > 0, stiffness > 0, damping ≥ 0."""
    n = m.size
    if c.shape != (n,) or k.shape != (n,):
        raise InputError("segments_basis.damping/stiffness", (c.shape, k.shape), f"shape ({n},)")
    if not (np.all(np.isfinite(m)) and np.all(m > 0)):
        raise InputError("segments_basis.mass", m.tolist(), "finite generalised masses > 0")
    if not (np.all(np.isfinite(c)) and np.all(c >= 0) and np.all(np.isfinite(k)) and np.all(k > 0)):
        raise InputError(
            "segments_basis.stiffness", k.tolist(), "finite, stiffness > 0, damping ≥ 0"
        )


def _acceleration_mask(
    f: NDArray[np.float64], cutoff_hz: float, accel_mask: ArrayLike | None
) -> NDArray[np.bool_]:
    """The coordinates of the deck acceleration: the given mask, or f ≤ cut-off (the lowest
    coordinate always counts)."""
    n = f.size
    if accel_mask is None:
        mask = f <= cutoff_hz * (1 + 1e-12)
        if n:
            mask[int(np.argmin(f))] = True
        return mask
    mask = np.asarray(accel_mask, dtype=bool).ravel()
    if mask.shape != (n,):
        raise InputError("segments_basis.accel_mask", mask.shape, f"shape ({n},)")
    return mask


def segments_basis(
    *,
    edges_m: ArrayLike,
    seg_ptr: ArrayLike,
    seg_coord: ArrayLike,
    seg_terms: ArrayLike,
    mass: ArrayLike,
    damping: ArrayLike,
    stiffness: ArrayLike,
    cutoff_hz: float,
    support_x_m: ArrayLike | None = None,
    accel_mask: ArrayLike | None = None,
    first_frequency_hz: float = 0.0,
    info: dict[str, object] | None = None,
) -> BridgeBasis:
    """A validated ``"segments"`` basis (closed forms per segment, module docstring).

    Args:
        edges_m: (n_seg+1,) increasing segment edges, ``edges_m[0] = 0``; the last edge is
            the deck length.
        seg_ptr: (n_seg+1,) term ranges per segment (``seg_ptr[0] = 0``, non-decreasing,
            ``seg_ptr[-1] = nnz``).
        seg_coord: (nnz,) coordinate of each term (each coordinate at most once per segment).
        seg_terms: (nnz, 5) ``(β, A, B, C, D)`` per term, β ≥ 0 [1/m].
        mass, damping, stiffness: (n,) diagonal generalised matrices (mass > 0, others ≥ 0).
        cutoff_hz: acceleration cut-off; ``accel_mask`` defaults to f ≤ cutoff (the lowest
            coordinate always counts).
        support_x_m: support positions (default: the segment edges).
        first_frequency_hz: f1 of the structure (default: the lowest coordinate frequency).
    """
    edges = np.asarray(edges_m, dtype=float).ravel()
    ptr = np.asarray(seg_ptr).ravel()
    coord = np.asarray(seg_coord).ravel()
    terms = np.asarray(seg_terms, dtype=float)
    m = np.asarray(mass, dtype=float).ravel()
    c = np.asarray(damping, dtype=float).ravel()
    k = np.asarray(stiffness, dtype=float).ravel()
    n = m.size
    _check_segment_arrays(edges, ptr, coord, terms, n)
    _check_generalised(m, c, k)
    f = np.sqrt(k / m) / (2 * math.pi)
    mask = _acceleration_mask(f, cutoff_hz, accel_mask)
    supports = edges.copy() if support_x_m is None else np.asarray(support_x_m, dtype=float)
    return BridgeBasis(
        kind="segments",
        span_m=float(edges[-1]),
        mass=m,
        damping=c,
        stiffness=k,
        frequencies_hz=f,
        accel_mask=mask,
        cutoff_hz=float(cutoff_hz),
        info=dict(info or {}),
        length_m=float(edges[-1]),
        support_x_m=supports,
        edges_m=edges,
        seg_ptr=ptr.astype(np.int64),
        seg_coord=coord.astype(np.int64),
        seg_terms=np.ascontiguousarray(terms),
        first_frequency_hz=float(first_frequency_hz),
    )


def _check_segment_arrays(
    edges: NDArray[np.float64],
    ptr: NDArray[np.int64],
    coord: NDArray[np.int64],
    terms: NDArray[np.float64],
    n: int,
) -> None:
    """One-line InputErrors for inconsistent segment arrays."""
    if edges.size < 2 or edges[0] != 0.0 or not np.all(np.diff(edges) > 0):
        raise InputError(
            "segments_basis.edges_m", edges.tolist(), "increasing edges starting at 0 (m)"
        )
    nnz = coord.size
    if ptr.size != edges.size or ptr[0] != 0 or ptr[-1] != nnz or np.any(np.diff(ptr) < 0):
        raise InputError(
            "segments_basis.seg_ptr",
            ptr.tolist(),
            f"{edges.size} non-decreasing offsets from 0 to nnz = {nnz}",
        )
    if terms.shape != (nnz, 5) or not np.all(np.isfinite(terms)) or np.any(terms[:, 0] < 0):
        raise InputError(
            "segments_basis.seg_terms", terms.shape, f"({nnz}, 5) finite (β ≥ 0, A, B, C, D)"
        )
    if nnz and (np.any(coord < 0) or np.any(coord >= n)):
        raise InputError("segments_basis.seg_coord", coord.tolist(), f"indices in [0, {n})")
    for s in range(edges.size - 1):
        cs = coord[ptr[s] : ptr[s + 1]]
        if np.unique(cs).size != cs.size:
            raise InputError(
                f"segments_basis.seg_coord[segment {s}]",
                cs.tolist(),
                "each coordinate at most once per segment",
            )
