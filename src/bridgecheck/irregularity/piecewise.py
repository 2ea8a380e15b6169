"""Piecewise polynomials with their first two derivatives: the fast evaluation of a profile.

``p(x) = Σ_k c[i, k] t^k`` on ``[x_i, x_{i+1}]`` with ``t = (x − x_i)/h_i`` (powers ascending),
built from a cubic spline (degree 3, :func:`spline_table`) or a quintic Hermite table (degree 5,
:func:`quintic_table`). The solvers evaluate a profile at every axle of every step (a few
hundred thousand points per passage), so :meth:`PiecewisePolynomial.evaluate` runs as one
compiled loop (numba, ``cache=True``; compiled once per install, ≈ 1 s) when the compiled
kernel is in use (:func:`bridgecheck.solvers.kernel.use_compiled`), else as numpy array
operations. Both do the same operations in the same order: the tests hold them to 1e-15.
On uniform nodes the interval is found by division, otherwise by binary search.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

__all__ = ["PiecewisePolynomial", "quintic_table", "spline_table"]

Array = NDArray[np.float64]
Triple = tuple[Array, Array, Array]

#: Points handled at once by the numpy path (bounds the temporaries).
_CHUNK = 1 << 18

try:  # numba is a dependency; the numpy path stays usable without it
    import numba

    _njit: Callable[[Any], Any] = numba.njit(cache=True, nogil=True)
except ImportError:  # pragma: no cover - exercised only in installs without numba

    def _njit(f: Any) -> Any:
        return f


@_njit
def _evaluate_loop(  # type: ignore[no-untyped-def]  # numba infers the argument types
    nodes, coef, uniform, x, r, r1, r2
):
    """The compiled loop: interval, local t, Horner for p, p′, p″ (the numpy path's order)."""
    n_int = coef.shape[0]
    deg = coef.shape[1] - 1
    x0 = nodes[0]
    h0 = (nodes[n_int] - x0) / n_int
    for j in range(x.size):
        xj = x[j]
        if uniform:
            i = int((xj - x0) / h0)
        else:
            lo, hi = 0, n_int + 1
            while hi - lo > 1:  # last node ≤ xj (searchsorted side="right" − 1)
                mid = (lo + hi) // 2
                if nodes[mid] <= xj:
                    lo = mid
                else:
                    hi = mid
            i = lo
        i = min(max(i, 0), n_int - 1)
        left = nodes[i]
        h = nodes[i + 1] - left
        t = (xj - left) / h
        p = coef[i, deg]
        d1 = deg * coef[i, deg]
        d2 = (deg * (deg - 1)) * coef[i, deg]
        for k in range(deg - 1, -1, -1):
            p = p * t + coef[i, k]
            if k >= 1:
                d1 = d1 * t + k * coef[i, k]
            if k >= 2:
                d2 = d2 * t + (k * (k - 1)) * coef[i, k]
        r[j] = p
        r1[j] = d1 / h
        r2[j] = d2 / (h * h)


def _compiled() -> bool:
    from bridgecheck.solvers.kernel import use_compiled

    return use_compiled("auto")


@dataclass(frozen=True, eq=False)
class PiecewisePolynomial:
    """Coefficients per interval (module docstring).

    Attributes:
        nodes: (n + 1,) strictly increasing. coefficients: (n, degree + 1), powers of t
        ascending. uniform: the nodes are equally spaced (interval found by division).
    """

    nodes: Array
    coefficients: Array
    uniform: bool

    def evaluate(self, x: Array, compiled: bool | None = None) -> Triple:
        """(p, p′, p″) at ``x`` (any shape); ``compiled`` None → as the solvers' kernel."""
        flat = np.ascontiguousarray(x, dtype=np.float64).ravel()
        r, r1, r2 = (np.empty(flat.size) for _ in range(3))
        if _compiled() if compiled is None else compiled:
            nodes = np.ascontiguousarray(self.nodes)
            coef = np.ascontiguousarray(self.coefficients)
            _evaluate_loop(nodes, coef, self.uniform, flat, r, r1, r2)
        else:
            for lo in range(0, flat.size, _CHUNK):
                sl = slice(lo, lo + _CHUNK)
                r[sl], r1[sl], r2[sl] = self._chunk(flat[sl])
        shape = np.shape(x)
        return r.reshape(shape), r1.reshape(shape), r2.reshape(shape)

    def _chunk(self, x: Array) -> Triple:
        nodes, c = self.nodes, self.coefficients
        n_int = c.shape[0]
        if self.uniform:
            h0 = (nodes[-1] - nodes[0]) / n_int
            i = np.clip(((x - nodes[0]) / h0).astype(np.int64), 0, n_int - 1)
        else:
            i = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, n_int - 1)
        left = nodes[i]
        h = nodes[i + 1] - left
        t = (x - left) / h
        ci = c[i].T  # (degree + 1, n): one gather of each point's row
        deg = ci.shape[0] - 1
        p = ci[deg].copy()
        d1 = deg * ci[deg]
        d2 = (deg * (deg - 1)) * ci[deg]
        for k in range(deg - 1, -1, -1):
            p *= t
            p += ci[k]
            if k >= 1:
                d1 *= t
                d1 += k * ci[k]
            if k >= 2:
                d2 *= t
                d2 += (k * (k - 1)) * ci[k]
        return p, d1 / h, d2 / (h * h)


def _is_uniform(x: Array) -> bool:
    d = np.diff(x)
    return bool(np.max(np.abs(d - d.mean())) <= 1e-9 * d.mean())


def spline_table(x: Array, r: Array) -> PiecewisePolynomial:
    """The not-a-knot cubic spline through ``(x, r)`` as local-t polynomials (C²)."""
    from scipy.interpolate import CubicSpline

    cs = CubicSpline(x, r, bc_type="not-a-knot")
    h = np.diff(x)
    c = cs.c  # (4, n−1): powers of (x − x_i), descending
    coef = np.stack([c[3], c[2] * h, c[1] * h**2, c[0] * h**3], axis=1)
    return PiecewisePolynomial(x, cast(Array, coef), _is_uniform(x))


def quintic_table(x: Array, r: Array, r1: Array, r2: Array) -> PiecewisePolynomial:
    """The quintic Hermite interpolant matching r, r′, r″ at every node (C²).

    On ``[x_i, x_i + h]`` with ``t ∈ [0, 1]``: ``c₀ = r_i, c₁ = h r′_i, c₂ = h² r″_i/2`` and,
    with ``A = r_{i+1} − (c₀+c₁+c₂)``, ``B = h r′_{i+1} − (c₁+2c₂)``, ``C = h² r″_{i+1} − 2c₂``:
    ``c₃ = 10A − 4B + C/2``, ``c₄ = −15A + 7B − C``, ``c₅ = 6A − 3B + C/2``.
    """
    h = np.diff(x)
    c0, c1, c2 = r[:-1], h * r1[:-1], 0.5 * h * h * r2[:-1]
    A = r[1:] - (c0 + c1 + c2)
    B = h * r1[1:] - (c1 + 2 * c2)
    C = h * h * r2[1:] - 2 * c2
    coef = np.stack(
        [c0, c1, c2, 10 * A - 4 * B + C / 2, -15 * A + 7 * B - C, 6 * A - 3 * B + C / 2], axis=1
    )
    return PiecewisePolynomial(x, coef, _is_uniform(x))
