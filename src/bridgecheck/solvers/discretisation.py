"""Bridge discretisations shared by every time-stepping solver: modal (sine modes) and FE.

Both are returned as a :class:`BridgeBasis`: ``n`` generalised coordinates ``q`` with
*diagonal* mass, damping and stiffness, and the shape-function row ``N(x)`` (plus its
x-derivatives) that gives the deck displacement at a contact point, ``w(x) = N(x)·q``.

Modal (paper §2.1–2.3, eq. (2), (6), (10))
    ``q_n`` are the amplitudes of ``φ_n(x) = sin(nπx/L)``; ``M = m̄L/2·I``,
    ``K = ω_n²·M`` with ``ω_n = (nπ/L)²√(EI/m̄)``, ``C = 2ζω_n·M``.

FE (paper §3.2: Euler–Bernoulli beam elements, 1 m by default)
    Two-node Hermite beam elements with the consistent mass matrix (Przemieniecki; Cook et al.,
    *Concepts and Applications of FEA*, ch. 2 and 11), nodal DOFs (w, θ) at every node, the
    two bearing displacements fixed (pinned–roller; rotations free). The generalised coordinates
    are the mass-normalised FE eigenvectors Φ (ΦᵀMΦ = I, ΦᵀKΦ = diag ω²), so
    ``N(x) = H(x)·Φ`` with ``H`` the Hermite row. *Damping*: modal damping, ζ of the bridge on
    every FE mode, i.e. the nodal matrix ``C = MΦ·diag(2ζω)·ΦᵀM``. Chosen over Rayleigh
    damping because the bridge data give one ζ for all modes and the modal model applies it to
    every mode: the FE-vs-modal comparison then isolates the discretisation error (Rayleigh
    fitted at modes 1 and 2 would give the 3rd mode ≈ 2.6 ζ and a very stiff high-mode
    damping). Integrating Newmark in this full eigenbasis is algebraically identical to
    integrating the nodal system (Newmark is linear and the basis is complete); a test checks
    this against a nodal integration. With ``n_modes`` given the FE basis is truncated to its
    lowest ``n_modes`` modes.

Deck acceleration (EN 1990:2002+A1 A2.4.4.2.1(4)P) is taken from the modes with
``f ≤ cutoff`` (default ``bridge.acceleration_cutoff_hz()`` = max(30 Hz, 1.5 f1, f3)); for FE
this is a modal projection onto the FE modes below the cutoff.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.solvers.base import SolverSettings

#: Relative allowance on the acceleration cut-off for FE frequencies (see :func:`fe_basis`).
FE_CUTOFF_TOLERANCE = 1.01
#: Fewest FE elements over the span (element_size_m ≤ span/4; the paper's coarsest is 8 m on 32 m).
MIN_ELEMENTS = 4

__all__ = [
    "BridgeBasis",
    "FEBeam",
    "fe_basis",
    "fe_beam",
    "hermite",
    "make_basis",
    "modal_basis",
]


@dataclass(frozen=True, eq=False)
class BridgeBasis:
    """Generalised coordinates of the bridge with diagonal M, C, K.

    Attributes:
        kind: ``"modal"`` or ``"fe"``.
        span_m: L.
        mass: (n,) generalised masses.
        damping: (n,) generalised damping coefficients.
        stiffness: (n,) generalised stiffnesses.
        frequencies_hz: (n,) natural frequencies of the coordinates.
        accel_mask: (n,) True for the coordinates used for deck acceleration (f ≤ cutoff).
        cutoff_hz: the acceleration cut-off frequency used.
        info: description (element size, number of elements ...).
    """

    kind: str
    span_m: float
    mass: NDArray[np.float64]
    damping: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    frequencies_hz: NDArray[np.float64]
    accel_mask: NDArray[np.bool_]
    cutoff_hz: float
    # modal: mode numbers; fe: element length, nodal rows of Φ (displacement and rotation)
    mode_numbers: NDArray[np.float64] | None = None
    element_m: float = 0.0
    phi_w: NDArray[np.float64] | None = None
    phi_t: NDArray[np.float64] | None = None
    info: dict[str, object] = field(default_factory=dict)
    #: FE only: "consistent" (Hermite shape functions) or "nodal" (linear split to the two
    #: nodes, translations only) for N(x); see SolverSettings.fe_load_model.
    load_model: str = "consistent"

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])

    @property
    def highest_acceleration_frequency_hz(self) -> float:
        """Frequency of the highest coordinate kept for acceleration."""
        f = self.frequencies_hz[self.accel_mask]
        return float(f.max()) if f.size else float(self.frequencies_hz[0])

    # ---------------------------------------------------------------- shape functions
    def shape(self, x_m: ArrayLike, derivative: int = 0) -> NDArray[np.float64]:
        """Row(s) ``N(x)`` (``derivative`` = 0), ``N'(x)`` (1) or ``N''(x)`` (2), shape x.shape+(n,).

        Zero outside the span (an axle off the bridge rides on rigid ground).
        """
        x = np.asarray(x_m, dtype=float)
        L = self.span_m
        inside = (x >= 0.0) & (x <= L)
        if self.kind == "modal":
            if derivative not in (0, 1, 2):
                raise SolverError(f"shape derivative {derivative} not available (0, 1 or 2)")
            k = self.mode_numbers * (math.pi / L)  # (n,) = 1..n · π/L
            th = x * (math.pi / L)
            s1 = np.sin(th)
            c1 = np.cos(th)
            out = np.empty(x.shape + (self.n,))
            # sin(nθ), cos(nθ) by the Chebyshev recurrence f_{n+1} = 2cosθ·f_n − f_{n−1}
            # (one sin and one cos per point instead of n; error grows like n·ε)
            prev = np.zeros_like(th) if derivative != 1 else np.ones_like(th)
            cur = s1 if derivative != 1 else c1
            two_c = 2.0 * c1
            for i in range(self.n):
                out[..., i] = cur
                prev, cur = cur, two_c * cur - prev
            if derivative == 1:
                out *= k
            elif derivative == 2:
                out *= -(k * k)
            out *= inside[..., None]
            return out
        # FE: Hermite cubic on the element containing x
        h = self.element_m
        n_el = self.phi_w.shape[0] - 1
        s = np.clip(x, 0.0, L) / h
        e = np.minimum(np.floor(s).astype(np.int64), n_el - 1)
        xi = s - e
        if self.load_model == "nodal":
            if derivative != 0:
                raise SolverError(
                    "the 'nodal' FE load model has no shape derivatives "
                    "(convective terms need fe_load_model = 'consistent')"
                )
            out = (1.0 - xi)[..., None] * self.phi_w[e] + xi[..., None] * self.phi_w[e + 1]
            out *= inside[..., None]
            return out
        h1, h2, h3, h4 = hermite(xi, h, derivative)
        out = (
            h1[..., None] * self.phi_w[e]
            + h2[..., None] * self.phi_t[e]
            + h3[..., None] * self.phi_w[e + 1]
            + h4[..., None] * self.phi_t[e + 1]
        )
        out *= inside[..., None]
        return out

    def displacement(self, q: ArrayLike, x_m: ArrayLike) -> NDArray[np.float64]:
        """Deck displacement ``N(x)·q`` (downward positive)."""
        return self.shape(x_m) @ np.asarray(q, dtype=float)


def hermite(
    xi: NDArray[np.float64], h: float, derivative: int = 0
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


# -------------------------------------------------------------------------------- FE beam
@dataclass(frozen=True, eq=False)
class FEBeam:
    """Assembled FE model of the simply supported beam (nodal DOFs, supports removed).

    ``free`` lists the retained nodal DOFs (global numbering 2·node + {0: w, 1: θ}).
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

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        return self.omega / (2 * math.pi)

    def load_vector(self, x_m: float, load_n: float = 1.0) -> NDArray[np.float64]:
        """Consistent nodal load vector (free DOFs) of a point load at x."""
        full = np.zeros(2 * (self.n_elements + 1))
        h = self.element_m
        s = min(max(x_m, 0.0), self.span_m) / h
        e = min(int(math.floor(s)), self.n_elements - 1)
        hh = hermite(np.asarray(s - e), h)
        full[2 * e : 2 * e + 4] += load_n * np.array([float(a) for a in hh])
        return full[self.free]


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
    n = int(math.ceil(bridge.span_m / h - 1e-9))
    if n > 4000:
        raise InputError(
            "settings.element_size_m",
            element_size_m,
            f"at least span/4000 = {bridge.span_m / 4000:g} m",
            "more than 4000 elements is far beyond convergence",
        )
    return n


def fe_beam(bridge: Bridge, element_size_m: float = 1.0) -> FEBeam:
    """Assemble the Euler–Bernoulli FE beam: consistent mass, modal damping ζ on every mode.

    The number of elements is ceil(L / element_size_m) (equal elements, so the actual length
    is ≤ the one asked for; e.g. 0.1, 0.5, 1, 2, 4, 8 m all divide 32 m exactly).
    """
    n_el = _n_elements(bridge, element_size_m)
    h = bridge.span_m / n_el
    ei, m = bridge.ei_nm2, bridge.mass_kg_per_m
    ke = (
        ei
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
        m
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
    nd = 2 * (n_el + 1)
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    for e in range(n_el):
        sl = slice(2 * e, 2 * e + 4)
        K[sl, sl] += ke
        M[sl, sl] += me
    free = np.array([i for i in range(nd) if i not in (0, 2 * n_el)], dtype=np.int64)
    K = K[np.ix_(free, free)]
    M = M[np.ix_(free, free)]
    # generalised symmetric eigenproblem K φ = ω² M φ, φᵀMφ = 1
    from scipy.linalg import eigh

    w2, phi = eigh(K, M)
    if np.any(w2 <= 0):
        raise SolverError("FE beam has a non-positive eigenvalue (check bridge data)")
    omega = np.sqrt(w2)
    Mphi = M @ phi
    C = Mphi @ np.diag(2.0 * bridge.damping_ratio * omega) @ Mphi.T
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
    )


# -------------------------------------------------------------------------------- bases
def _cutoff(bridge: Bridge, cutoff_hz: float | None) -> float:
    if cutoff_hz is None:
        return bridge.acceleration_cutoff_hz()
    return v.positive("settings.acceleration_cutoff_hz", cutoff_hz, unit="Hz")


def modal_basis(
    bridge: Bridge, n_modes: int | None = None, cutoff_hz: float | None = None
) -> BridgeBasis:
    """Sine modes 1…n_modes (None → ``bridge.n_modes``)."""
    n = bridge.n_modes if n_modes is None else v.integer("settings.n_modes", n_modes, 1, 200)
    nums = np.arange(1, n + 1, dtype=float)
    omega = np.asarray(bridge.circular_frequency(nums), dtype=float).reshape(n)
    mass = np.full(n, bridge.modal_mass_kg)
    fc = _cutoff(bridge, cutoff_hz)
    f = omega / (2 * math.pi)
    mask = f <= fc * (1 + 1e-12)
    mask[0] = True  # the first mode always counts
    return BridgeBasis(
        kind="modal",
        span_m=bridge.span_m,
        mass=mass,
        damping=2.0 * bridge.damping_ratio * omega * mass,
        stiffness=omega**2 * mass,
        frequencies_hz=f,
        accel_mask=mask,
        cutoff_hz=fc,
        mode_numbers=nums,
        info={"n_modes": n, "n_acceleration_modes": int(mask.sum())},
    )


def fe_basis(
    bridge: Bridge,
    element_size_m: float = 1.0,
    n_modes: int | None = None,
    cutoff_hz: float | None = None,
    load_model: str = "consistent",
) -> BridgeBasis:
    """FE beam in its mass-normalised eigenbasis (all modes, or the lowest ``n_modes``).

    ``load_model``: ``"consistent"`` (Hermite) or ``"nodal"`` point-load distribution.
    """
    v.string("settings.fe_load_model", load_model, choices=("consistent", "nodal"))
    beam = fe_beam(bridge, element_size_m)
    nfree = beam.free.size
    n = nfree if n_modes is None else min(v.integer("settings.n_modes", n_modes, 1, 100000), nfree)
    phi = beam.modes[:, :n]
    full = np.zeros((2 * (beam.n_elements + 1), n))
    full[beam.free] = phi
    phi_w = full[0::2].copy()
    phi_t = full[1::2].copy()
    omega = beam.omega[:n]
    fc = _cutoff(bridge, cutoff_hz)
    f = omega / (2 * math.pi)
    # FE frequencies lie slightly above the exact ones (consistent mass is an upper bound), so
    # a mode is kept for acceleration when f_FE ≤ 1.01·cutoff: otherwise the default cutoff
    # (= the exact f3 when f3 governs) would drop the FE 3rd mode by a discretisation error.
    mask = f <= fc * FE_CUTOFF_TOLERANCE
    mask[0] = True
    return BridgeBasis(
        kind="fe",
        span_m=bridge.span_m,
        mass=np.ones(n),
        damping=2.0 * bridge.damping_ratio * omega,
        stiffness=omega**2,
        frequencies_hz=f,
        accel_mask=mask,
        cutoff_hz=fc,
        element_m=beam.element_m,
        phi_w=phi_w,
        phi_t=phi_t,
        info={
            "n_elements": beam.n_elements,
            "element_m": beam.element_m,
            "n_fe_dofs": int(nfree),
            "n_modes": n,
            "n_acceleration_modes": int(mask.sum()),
            "damping": "modal, ζ on every FE mode",
            "load_model": load_model,
        },
        load_model=load_model,
    )


def make_basis(bridge: Bridge, settings: SolverSettings) -> BridgeBasis:
    """The basis asked for by ``settings.discretisation``."""
    d = v.string("settings.discretisation", settings.discretisation, choices=("modal", "fe"))
    if d == "modal":
        return modal_basis(bridge, settings.n_modes, settings.acceleration_cutoff_hz)
    return fe_basis(
        bridge,
        settings.element_size_m,
        settings.n_modes,
        settings.acceleration_cutoff_hz,
        settings.fe_load_model,
    )
