"""Euler–Bernoulli beam elements: assembly and eigen-analysis of the FE beam.

Two-node Hermite beam elements with the consistent mass matrix (Przemieniecki; Cook et al.,
*Concepts and Applications of FEA*, ch. 2 and 11), nodal DOFs (w, θ) at every node (global
numbering ``2·node + {0: w, 1: θ}``), the vertical displacement fixed at every supported node
(pinned; rotations free). The modes Φ are mass-normalised (ΦᵀMΦ = I, ΦᵀKΦ = diag ω²).

*Damping*: modal damping, ζ on every FE mode, i.e. the nodal matrix ``C = MΦ·diag(2ζω)·ΦᵀM``.
Chosen over Rayleigh damping because the bridge data give one ζ for all modes and the modal
model applies it to every mode: the FE-vs-modal comparison then isolates the discretisation
error (Rayleigh fitted at modes 1 and 2 would give the 3rd mode ≈ 2.6 ζ and a very stiff
high-mode damping).

:func:`fe_beam` builds the simply supported span of a :class:`~bridgecheck.model.bridge.Bridge`
on equal elements; :func:`fe_beam_from_nodes` takes any node positions, per-element EI and
mass and any supported nodes (continuous girders).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.solvers.basis import hermite

__all__ = ["MAX_ELEMENTS", "MIN_ELEMENTS", "FEBeam", "fe_beam", "fe_beam_from_nodes"]

#: Fewest FE elements over the span (element_size_m ≤ span/4; the paper's coarsest is 8 m on 32 m).
MIN_ELEMENTS = 4
#: Most FE elements over one span (far beyond convergence).
MAX_ELEMENTS = 4000


@dataclass(frozen=True, eq=False)
class FEBeam:
    """Assembled FE beam (nodal DOFs, supported displacements removed).

    ``free`` lists the retained nodal DOFs (global numbering 2·node + {0: w, 1: θ}).
    ``element_m`` is the element length of a uniform mesh (0 for a non-uniform one);
    ``node_x_m`` the node positions.
    """

    span_m: float
    n_elements: int
    element_m: float
    mass: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    damping: NDArray[np.float64]
    free: NDArray[np.int64]
    omega: NDArray[np.float64]
    modes: NDArray[np.float64]  # (n_free, n_free) mass-normalised eigenvectors
    node_x_m: NDArray[np.float64] | None = None
    supported_nodes: NDArray[np.int64] | None = None

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        return self.omega / (2 * math.pi)

    @property
    def nodes_m(self) -> NDArray[np.float64]:
        """Node positions (uniform meshes: ``element_m`` apart from 0)."""
        if self.node_x_m is not None:
            return self.node_x_m
        return np.arange(self.n_elements + 1, dtype=float) * self.element_m

    def load_vector(self, x_m: float, load_n: float = 1.0) -> NDArray[np.float64]:
        """Consistent nodal load vector (free DOFs) of a point load at x."""
        full = np.zeros(2 * (self.n_elements + 1))
        if self.element_m > 0.0:
            h = self.element_m
            s = min(max(x_m, 0.0), self.span_m) / h
            e = min(math.floor(s), self.n_elements - 1)
            xi = s - e
        else:
            nodes = self.nodes_m
            xc = min(max(x_m, float(nodes[0])), float(nodes[-1]))
            e = min(max(int(np.searchsorted(nodes, xc, side="right")) - 1, 0), self.n_elements - 1)
            h = float(nodes[e + 1] - nodes[e])
            xi = (xc - float(nodes[e])) / h
        hh = hermite(np.asarray(xi), h)
        full[2 * e : 2 * e + 4] += load_n * np.array([float(a) for a in hh])
        return full[self.free]


def element_matrices(
    h: float, ei_nm2: float, mass_kg_per_m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and consistent mass of one Hermite beam element of length h.

    DOF order (w_i, θ_i, w_j, θ_j).
    """
    ke = (
        ei_nm2
        / h**3
        * np.array(
            [
                [12, 6 * h, -12, 6 * h],
                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                [-12, -6 * h, 12, -6 * h],
                [6 * h, 2 * h * h, -6 * h, 4 * h * h],
            ]
        )
    )
    me = (
        mass_kg_per_m
        * h
        / 420.0
        * np.array(
            [
                [156, 22 * h, 54, -13 * h],
                [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                [54, 13 * h, 156, -22 * h],
                [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
            ]
        )
    )
    return ke, me


def _assemble(
    lengths: NDArray[np.float64], ei: NDArray[np.float64], mass: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Global K and M of consecutive elements (all nodal DOFs)."""
    n_el = lengths.size
    nd = 2 * (n_el + 1)
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    same = bool(np.all(lengths == lengths[0]) and np.all(ei == ei[0]) and np.all(mass == mass[0]))
    if same:
        ke, me = element_matrices(float(lengths[0]), float(ei[0]), float(mass[0]))
    for e in range(n_el):
        if not same:
            ke, me = element_matrices(float(lengths[e]), float(ei[e]), float(mass[e]))
        sl = slice(2 * e, 2 * e + 4)
        K[sl, sl] += ke
        M[sl, sl] += me
    return K, M


def _eigen(
    K: NDArray[np.float64], M: NDArray[np.float64], damping_ratio: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Generalised symmetric eigenproblem K φ = ω² M φ (φᵀMφ = 1) and the modal damping matrix."""
    from scipy.linalg import eigh

    w2, phi = eigh(K, M)
    if np.any(w2 <= 0):
        raise SolverError("FE beam has a non-positive eigenvalue (check bridge data)")
    omega = np.sqrt(w2)
    Mphi = M @ phi
    C = Mphi @ np.diag(2.0 * damping_ratio * omega) @ Mphi.T
    return omega, phi, C


def _n_elements(bridge: Bridge, element_size_m: float) -> int:
    h = v.positive("settings.element_size_m", element_size_m, unit="m")
    if h > bridge.span_m / MIN_ELEMENTS * (1 + 1e-9):
        raise InputError(
            "settings.element_size_m",
            element_size_m,
            f"an element length in (0, span/{MIN_ELEMENTS} = {bridge.span_m / MIN_ELEMENTS:g}] m",
            f"fewer than {MIN_ELEMENTS} elements cannot represent the first modes; "
            "the paper uses 1 m",
        )
    n = math.ceil(bridge.span_m / h - 1e-9)
    if n > MAX_ELEMENTS:
        raise InputError(
            "settings.element_size_m",
            element_size_m,
            f"at least span/{MAX_ELEMENTS} = {bridge.span_m / MAX_ELEMENTS:g} m",
            f"more than {MAX_ELEMENTS} elements is far beyond convergence",
        )
    return n


def fe_beam(bridge: Bridge, element_size_m: float = 1.0) -> FEBeam:
    """The simply supported span of ``bridge`` on equal elements (consistent mass, modal ζ).

    The number of elements is ceil(L / element_size_m) (equal elements, so the actual length
    is ≤ the one asked for; e.g. 0.1, 0.5, 1, 2, 4, 8 m all divide 32 m exactly).
    """
    n_el = _n_elements(bridge, element_size_m)
    h = bridge.span_m / n_el
    K, M = _assemble(
        np.full(n_el, h), np.full(n_el, bridge.ei_nm2), np.full(n_el, bridge.mass_kg_per_m)
    )
    nd = 2 * (n_el + 1)
    free = np.array([i for i in range(nd) if i not in (0, 2 * n_el)], dtype=np.int64)
    K = K[np.ix_(free, free)]
    M = M[np.ix_(free, free)]
    omega, phi, C = _eigen(K, M, bridge.damping_ratio)
    return FEBeam(
        span_m=bridge.span_m,
        n_elements=n_el,
        element_m=h,
        mass=M,
        stiffness=K,
        damping=C,
        free=free,
        omega=omega,
        modes=phi,
        supported_nodes=np.array([0, n_el], dtype=np.int64),
    )


def fe_beam_from_nodes(
    node_x_m: ArrayLike,
    ei_nm2: ArrayLike,
    mass_kg_per_m: ArrayLike,
    supported_nodes: ArrayLike,
    damping_ratio: float,
) -> FEBeam:
    """FE beam on any nodes: per-element EI and mass, vertical supports at any nodes.

    Args:
        node_x_m: (n_nodes,) increasing node positions, the first at 0 (the entry support of
            a bridge is usually node 0).
        ei_nm2: EI per element, (n_nodes−1,) or a scalar [N·m²].
        mass_kg_per_m: mass per metre per element, (n_nodes−1,) or a scalar [kg/m].
        supported_nodes: indices of the nodes whose vertical displacement is fixed (at least
            two, so the beam cannot move as a rigid body).
        damping_ratio: ζ of every FE mode.
    """
    nodes = np.asarray(node_x_m, dtype=float).ravel()
    if nodes.size < 2 or nodes[0] != 0.0 or not np.all(np.diff(nodes) > 0):
        raise InputError("fe.node_x_m", nodes.tolist()[:6], "increasing node positions from 0 (m)")
    n_el = nodes.size - 1
    ei = _per_element("fe.ei_nm2", ei_nm2, n_el)
    mass = _per_element("fe.mass_kg_per_m", mass_kg_per_m, n_el)
    sup = np.unique(np.asarray(supported_nodes, dtype=np.int64).ravel())
    if sup.size < 2 or sup[0] < 0 or sup[-1] > n_el:
        raise InputError(
            "fe.supported_nodes", sup.tolist(), f"at least two node indices in [0, {n_el}]"
        )
    K, M = _assemble(np.diff(nodes), ei, mass)
    fixed = set((2 * sup).tolist())
    free = np.array([i for i in range(2 * (n_el + 1)) if i not in fixed], dtype=np.int64)
    K = K[np.ix_(free, free)]
    M = M[np.ix_(free, free)]
    zeta = v.in_range("fe.damping_ratio", damping_ratio, 0.0, 1.0, hi_open=True)
    omega, phi, C = _eigen(K, M, zeta)
    h = np.diff(nodes)
    uniform = bool(np.all(h == h[0]))
    return FEBeam(
        span_m=float(nodes[-1]),
        n_elements=n_el,
        element_m=float(h[0]) if uniform else 0.0,
        mass=M,
        stiffness=K,
        damping=C,
        free=free,
        omega=omega,
        modes=phi,
        node_x_m=nodes,
        supported_nodes=sup,
    )


def _per_element(name: str, value: ArrayLike, n_el: int) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n_el, float(a))
    a = a.ravel()
    if a.size != n_el or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise InputError(name, a.tolist()[:6], f"a positive number or one per element ({n_el})")
    return a
