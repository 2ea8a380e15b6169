"""Exact statics of girders on rigid pinned supports: influence lines and train maxima.

Continuous girder (spans ``L_k``, ``EI_k`` constant per span; supports 0 … N, sagging moments
positive, deflections downward positive). The support moments ``m_1 … m_{N−1}`` follow from the
three-moment (Clapeyron) equations, i.e. continuity of the slope at every pier
[Timoshenko & Young, *Theory of Structures*, ch. 9; Ghali & Neville ch. 4]:

    f_{i−1} m_{i−1} + 2 (f_{i−1} + f_i) m_i + f_i m_{i+1} = θR_{i−1} − θL_i,   f_k = L_k / (6 EI_k)

with ``θL_k = P a b (L + b) / (6 EI L)`` and ``θR_k = −P a b (L + a) / (6 EI L)`` the end
slopes of span k loaded by P at ``a`` (``b = L − a``) as a simple span. On span k the moment is
the simple-span moment plus ``m_k (1 − s) + m_{k+1} s`` (``s = ξ/L_k``) and the deflection the
simple-span deflection plus ``L²/(6EI) [m_k (2s − 3s² + s³) + m_{k+1} (s − s³)]``.

A viaduct of simple spans (``continuity = "simple"``) has every support moment zero.

:func:`max_over_positions` finds the exact maximum of a train's static response at a point
over every train position: between the positions where an axle crosses a support or the point
the response is a cubic in the train position, so each piece's maximum is at an end or a root
of its derivative.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GirderStatics", "max_over_positions"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GirderStatics:
    """Influence lines of a girder (see the module docstring).

    Attributes:
        spans_m: (N,) span lengths.
        ei_nm2: (N,) bending stiffness per span.
        continuous: False for independent simple spans (all support moments zero).
    """

    spans_m: Array
    ei_nm2: Array
    continuous: bool = True

    def __post_init__(self) -> None:
        n = self.spans_m.size
        f = self.spans_m / (6.0 * self.ei_nm2)
        t = np.zeros((max(n - 1, 0), max(n - 1, 0)))
        for i in range(n - 1):  # pier i+1 between spans i and i+1
            t[i, i] = 2.0 * (f[i] + f[i + 1])
            if i > 0:
                t[i, i - 1] = f[i]
            if i < n - 2:
                t[i, i + 1] = f[i + 1]
        inv = np.linalg.inv(t) if (n > 1 and self.continuous) else np.zeros_like(t)
        object.__setattr__(self, "_tinv", inv)

    @property
    def edges_m(self) -> Array:
        return np.concatenate([[0.0], np.cumsum(self.spans_m)])

    @property
    def length_m(self) -> float:
        return float(self.spans_m.sum())

    # ------------------------------------------------------------------ support moments
    def _locate(self, x: Array) -> tuple[NDArray[np.int64], Array, Array]:
        """Span index, local coordinate and span length at each x (clipped to the girder)."""
        edges = self.edges_m
        k = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, self.spans_m.size - 1)
        return k, x - edges[k], self.spans_m[k]

    def support_moments(self, load_positions_m: ArrayLike) -> Array:
        """Moments at supports 0 … N per newton at each load position, shape (n_a, N + 1)
        (zero at the two ends; hogging negative)."""
        a = np.asarray(load_positions_m, dtype=float).ravel()
        n = self.spans_m.size
        out = np.zeros((a.size, n + 1))
        on = (a >= 0.0) & (a <= self.length_m)
        if n == 1 or not self.continuous or not np.any(on):
            return out
        k, al, length = self._locate(a[on])
        b = length - al
        ei = self.ei_nm2[k]
        theta_l = al * b * (length + b) / (6.0 * ei * length)
        theta_r = -al * b * (length + al) / (6.0 * ei * length)
        rhs = np.zeros((al.size, n - 1))
        rows = np.arange(al.size)
        # span k contributes θR to pier k+1 (row k) and −θL to pier k (row k−1)
        right = k <= n - 2
        rhs[rows[right], k[right]] += theta_r[right]
        left = k >= 1
        rhs[rows[left], k[left] - 1] -= theta_l[left]
        tinv: Array = object.__getattribute__(self, "_tinv")
        out[np.flatnonzero(on), 1:n] = rhs @ tinv.T
        return out

    # ------------------------------------------------------------------ influence lines
    def influence_moment(self, x_m: ArrayLike, load_positions_m: ArrayLike) -> Array:
        """Bending moment at each ``x_m`` per newton at each load position, shape
        (n_a, n_x) [N·m/N]; sagging positive, loads off the girder give zero."""
        x = np.atleast_1d(np.asarray(x_m, dtype=float)).ravel()
        a = np.asarray(load_positions_m, dtype=float).ravel()
        kx, sx, lx = self._locate(x)
        ka, sa, _ = self._locate(a)
        on = (a >= 0.0) & (a <= self.length_m)
        same = (ka[:, None] == kx[None, :]) & on[:, None]
        simple = (
            np.where(
                sx[None, :] <= sa[:, None],
                (lx[None, :] - sa[:, None]) * sx[None, :],
                sa[:, None] * (lx[None, :] - sx[None, :]),
            )
            / lx[None, :]
        )
        m = np.where(same, simple, 0.0)
        if self.continuous and self.spans_m.size > 1:
            sm = self.support_moments(a)
            u = sx / lx
            m += sm[:, kx] * (1.0 - u)[None, :] + sm[:, kx + 1] * u[None, :]
        return m

    def influence_deflection(self, x_m: ArrayLike, load_positions_m: ArrayLike) -> Array:
        """Static deflection at each ``x_m`` per newton at each load position, shape
        (n_a, n_x) [m/N]; downward positive, loads off the girder give zero."""
        x = np.atleast_1d(np.asarray(x_m, dtype=float)).ravel()
        a = np.asarray(load_positions_m, dtype=float).ravel()
        kx, sx, lx = self._locate(x)
        ka, sa, _ = self._locate(a)
        on = (a >= 0.0) & (a <= self.length_m)
        ei_x = self.ei_nm2[kx]
        same = (ka[:, None] == kx[None, :]) & on[:, None]
        b = lx[None, :] - sa[:, None]
        xr = lx[None, :] - sx[None, :]
        ll = lx[None, :] ** 2
        left = b * sx[None, :] * (ll - b * b - sx[None, :] ** 2)
        right = sa[:, None] * xr * (ll - sa[:, None] ** 2 - xr * xr)
        simple = np.where(sx[None, :] <= sa[:, None], left, right) / (
            6.0 * ei_x[None, :] * lx[None, :]
        )
        w = np.where(same, simple, 0.0)
        if self.continuous and self.spans_m.size > 1:
            sm = self.support_moments(a)
            s = sx / lx
            shape_l = 2.0 * s - 3.0 * s * s + s**3
            shape_r = s - s**3
            w += (lx * lx / (6.0 * ei_x))[None, :] * (
                sm[:, kx] * shape_l[None, :] + sm[:, kx + 1] * shape_r[None, :]
            )
        return w

    def breakpoints(self, x_m: float) -> Array:
        """Load positions where an influence line at ``x_m`` changes its cubic: the supports
        and the point itself."""
        return np.unique(np.append(self.edges_m, float(x_m)))


def max_over_positions(
    influence: Callable[[Array], Array],
    breaks_m: ArrayLike,
    positions_m: ArrayLike,
    loads_n: ArrayLike,
) -> tuple[Array, Array]:
    """Exact maxima over every train position of ``Σ_j P_j IL(s − p_j)`` for several points.

    Args:
        influence: ``a ↦ IL(a)`` of shape (n_a, n_x): cubic in ``a`` between ``breaks_m``.
        breaks_m: the load positions where the influence lines change piece (supports, points).
        positions_m: (n_axles,) axle positions behind the first axle.
        loads_n: (n_axles,) axle loads.

    Returns ``(max value, front-axle position s of the max)`` per point, each (n_x,). The
    front-axle positions s cover every position with an axle on the girder.
    """
    p = np.asarray(positions_m, dtype=float).ravel()
    loads = np.asarray(loads_n, dtype=float).ravel()
    br = np.asarray(breaks_m, dtype=float).ravel()
    s_br = np.unique((p[:, None] + br[None, :]).ravel())
    s0, s1 = s_br[:-1], s_br[1:]
    keep = s1 - s0 > 1e-12
    s0, s1 = s0[keep], s1[keep]
    nodes = np.linspace(0.0, 1.0, 4)

    def response(s: Array) -> Array:
        a = s[:, None] - p[None, :]
        il = influence(a.ravel())  # (n_s·n_axles, n_x)
        return np.einsum("sjx,j->sx", il.reshape(s.size, p.size, -1), loads)

    samples = response((s0[:, None] + (s1 - s0)[:, None] * nodes[None, :]).ravel())
    n_x = samples.shape[1]
    samples = samples.reshape(s0.size, 4, n_x)
    # cubic through the 4 nodes: c0 + c1 u + c2 u² + c3 u³
    vander = np.vander(nodes, 4, increasing=True)
    c = np.einsum("ij,sjx->six", np.linalg.inv(vander), samples)
    qa, qb, qc = 3.0 * c[:, 3], 2.0 * c[:, 2], c[:, 1]
    disc = qb * qb - 4.0 * qa * qc
    sq = np.sqrt(np.maximum(disc, 0.0))
    # the roots of qa u² + qb u + qc without cancellation (q/qa and qc/q with
    # q = −(qb + sign(qb)·√disc)/2): a piece on which the response is a quadratic or a line
    # has qa at round-off level, and (−qb ± √disc)/(2qa) then loses every digit of the root
    # that matters (seen: 7e-9 on the maximum of HSLM-A10 at L/3); qa = 0 gives −qc/qb
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (qb + np.copysign(sq, qb))
        r1 = q / qa
        r2 = qc / q
    cand_u = [np.zeros_like(qa), np.ones_like(qa), r1, r2]
    best = np.full(n_x, -np.inf)
    best_s = np.zeros(n_x)
    for u in cand_u:
        ok = np.isfinite(u) & (u >= 0.0) & (u <= 1.0) & ((disc >= 0.0) | (u == 0) | (u == 1))
        uu = np.where(ok, u, 0.0)
        val = c[:, 0] + uu * (c[:, 1] + uu * (c[:, 2] + uu * c[:, 3]))
        val = np.where(ok, val, -np.inf)
        k = np.argmax(val, axis=0)
        v = val[k, np.arange(n_x)]
        better = v > best
        best = np.where(better, v, best)
        best_s = np.where(better, s0[k] + (s1 - s0)[k] * uu[k, np.arange(n_x)], best_s)
    # the reported maximum is a value of the response itself (the cubic fit is exact up to
    # round-off)
    return np.diagonal(response(best_s)).copy(), best_s
