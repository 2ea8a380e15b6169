"""Bridge discretisations: a :class:`~bridgecheck.solvers.basis.BridgeBasis` from bridge data.

Modal (paper §2.1–2.3, eq. (2), (6), (10))
    ``q_n`` are the amplitudes of ``φ_n(x) = sin(nπx/L)``; ``M = m̄L/2·I``,
    ``K = ω_n²·M`` with ``ω_n = (nπ/L)²√(EI/m̄)``, ``C = 2ζω_n·M``.

FE (paper §3.2: Euler–Bernoulli beam elements, 1 m by default; :mod:`.fe_beam`)
    The generalised coordinates are the mass-normalised FE eigenvectors Φ, so
    ``N(x) = H(x)·Φ`` with ``H`` the Hermite row. Integrating Newmark in this full eigenbasis
    is algebraically identical to integrating the nodal system (Newmark is linear and the
    basis is complete); a test checks this against a nodal integration. With ``n_modes`` given
    the FE basis is truncated to its lowest ``n_modes`` modes. :func:`fe_basis_from_beam`
    turns any :class:`~bridgecheck.solvers.fe_beam.FEBeam` (non-uniform nodes, several
    supports) into a basis.

Continuous girder (:func:`continuous_basis`)
    The exact modes of :mod:`bridgecheck.model.modes` (mass-normalised, ``M = I``,
    ``K = diag ω²``, ``C = diag 2ζω``) as a ``"segments"`` basis: on every span each mode is
    ``A sin βξ + B cos βξ + C e^(−βξ) + D e^(−β(ℓ−ξ))``. The FE path of a girder
    (:func:`fe_basis`) puts nodes at every support (:func:`~.fe_beam.fe_beam_from_nodes`).

Simple spans (:func:`simple_spans_basis`)
    A viaduct of structurally independent simply supported spans on one line, each with its
    own sine modes, as a ``"segments"`` basis (span-major coordinates).

Rigid (:func:`rigid_basis`)
    No coordinates: the vehicles run on rigid ground.

Deck acceleration (EN 1990:2002+A1 A2.4.4.2.1(4)P) is taken from the modes with
``f ≤ cutoff`` (default ``bridge.acceleration_cutoff_hz()`` = max(30 Hz, 1.5 f1, f3)); for FE
this is a modal projection onto the FE modes below the cutoff.

:func:`make_basis` is the entry point of the solvers (``settings.discretisation``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import AccelerationCutoff, Bridge
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.basis import BridgeBasis, hermite, segments_basis
from bridgecheck.solvers.fe_beam import MAX_ELEMENTS, FEBeam, fe_beam, fe_beam_from_nodes

#: Relative allowance on the acceleration cut-off for FE frequencies (see :func:`fe_basis`).
FE_CUTOFF_TOLERANCE = 1.01
#: Most spans of a viaduct of simple spans.
MAX_SPANS = 30
#: Fewest FE elements over any one span of a girder.
MIN_ELEMENTS_PER_SPAN = 4

__all__ = [
    "BridgeBasis",
    "FEBeam",
    "continuous_basis",
    "fe_basis",
    "fe_basis_from_beam",
    "fe_beam",
    "fe_girder",
    "hermite",
    "make_basis",
    "modal_basis",
    "rigid_basis",
    "simple_spans_basis",
    "viaduct_basis",
]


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
        first_frequency_hz=bridge.first_frequency_hz,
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
    beam = (
        fe_beam(bridge, element_size_m)
        if bridge.is_single_span
        else fe_girder(bridge, element_size_m)
    )
    basis = fe_basis_from_beam(
        beam,
        damping_ratio=bridge.damping_ratio,
        cutoff_hz=_cutoff(bridge, cutoff_hz),
        n_modes=n_modes,
        load_model=load_model,
        first_frequency_hz=bridge.first_frequency_hz,
    )
    return basis


def fe_basis_from_beam(
    beam: FEBeam,
    *,
    damping_ratio: float,
    cutoff_hz: float,
    n_modes: int | None = None,
    load_model: str = "consistent",
    first_frequency_hz: float = 0.0,
) -> BridgeBasis:
    """Basis of an assembled FE beam: its lowest ``n_modes`` mass-normalised modes (None → all).

    FE frequencies lie slightly above the exact ones (consistent mass is an upper bound), so
    a mode is kept for acceleration when f_FE ≤ 1.01·cutoff: otherwise the default cutoff
    (= the exact f3 when f3 governs) would drop the FE 3rd mode by a discretisation error.
    """
    v.string("settings.fe_load_model", load_model, choices=("consistent", "nodal"))
    nfree = beam.free.size
    n = nfree if n_modes is None else min(v.integer("settings.n_modes", n_modes, 1, 100000), nfree)
    phi = beam.modes[:, :n]
    full = np.zeros((2 * (beam.n_elements + 1), n))
    full[beam.free] = phi
    omega = beam.omega[:n]
    f = omega / (2 * math.pi)
    mask = f <= cutoff_hz * FE_CUTOFF_TOLERANCE
    mask[0] = True
    nodes = beam.nodes_m
    supports = (
        nodes[beam.supported_nodes]
        if beam.supported_nodes is not None
        else np.array([0.0, beam.span_m])
    )
    return BridgeBasis(
        kind="fe",
        span_m=beam.span_m,
        mass=np.ones(n),
        damping=2.0 * damping_ratio * omega,
        stiffness=omega**2,
        frequencies_hz=f,
        accel_mask=mask,
        cutoff_hz=cutoff_hz,
        element_m=beam.element_m,
        phi_w=full[0::2].copy(),
        phi_t=full[1::2].copy(),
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
        length_m=float(nodes[-1]),
        support_x_m=supports,
        node_x_m=nodes,
        first_frequency_hz=first_frequency_hz,
    )


def fe_girder(bridge: Bridge, element_size_m: float = 1.0) -> FEBeam:
    """The FE beam of a continuous girder: every span on ceil(L_k / h) equal elements, nodes
    (pinned) at every support, EI and mass of each span (consistent mass, modal ζ)."""
    if bridge.n_spans > 1 and bridge.continuity == "simple":
        raise InputError(
            "settings.discretisation",
            "fe",
            "'modal' for a viaduct of simple spans (each deck is its own simple span; check one "
            "deck with the FE path as a single span)",
        )
    h = v.positive("settings.element_size_m", element_size_m, unit="m")
    shortest = min(bridge.spans)
    if h > shortest / MIN_ELEMENTS_PER_SPAN * (1 + 1e-9):
        raise InputError(
            "settings.element_size_m",
            element_size_m,
            f"an element length in (0, shortest span/{MIN_ELEMENTS_PER_SPAN} = "
            f"{shortest / MIN_ELEMENTS_PER_SPAN:g}] m",
        )
    counts = [math.ceil(L / h - 1e-9) for L in bridge.spans]
    if sum(counts) > MAX_ELEMENTS * 4:
        raise InputError(
            "settings.element_size_m",
            element_size_m,
            f"at most {MAX_ELEMENTS * 4} elements over the girder (this gives {sum(counts)})",
        )
    edges = bridge.support_x_m
    nodes = [np.array([0.0])]
    ei, mass, supported = [], [], [0]
    for k, n_el in enumerate(counts):
        local = edges[k] + np.arange(1, n_el + 1) * (bridge.spans[k] / n_el)
        local[-1] = edges[k + 1]
        nodes.append(local)
        ei.append(np.full(n_el, bridge.ei_per_span_nm2[k]))
        mass.append(np.full(n_el, bridge.mass_per_span_kg_per_m[k]))
        supported.append(supported[-1] + n_el)
    return fe_beam_from_nodes(
        np.concatenate(nodes),
        np.concatenate(ei),
        np.concatenate(mass),
        np.array(supported),
        bridge.damping_ratio,
    )


def continuous_basis(
    bridge: Bridge, n_modes: int | None = None, cutoff_hz: float | None = None
) -> BridgeBasis:
    """The exact modes of a continuous girder as a ``"segments"`` basis (module docstring).

    ``n_modes`` per span (None → ``bridge.n_modes``): the girder keeps the lowest
    ``n_modes × n_spans`` modes. Deck acceleration uses the modes with f ≤ cutoff (None →
    ``bridge.acceleration_cutoff_hz()``, EN 1990 A2.4.4.2.1(4)P over the whole structure).
    """
    per = bridge.n_modes if n_modes is None else v.integer("settings.n_modes", n_modes, 1, 200)
    n_sp = bridge.n_spans
    md = bridge.modes(per * n_sp)
    fc = _cutoff(bridge, cutoff_hz)
    omega = md.omega
    f = omega / (2 * math.pi)
    mask = f <= fc * (1 + 1e-12)
    mask[0] = True
    n = omega.size
    terms = np.concatenate(
        [np.column_stack([md.beta[:, s], md.coef[:, s, :]]) for s in range(n_sp)]
    )
    return segments_basis(
        edges_m=bridge.support_x_m,
        seg_ptr=np.arange(n_sp + 1) * n,
        seg_coord=np.tile(np.arange(n), n_sp),
        seg_terms=terms,
        mass=np.ones(n),
        damping=2.0 * bridge.damping_ratio * omega,
        stiffness=omega**2,
        cutoff_hz=fc,
        support_x_m=bridge.support_x_m,
        accel_mask=mask,
        first_frequency_hz=float(f[0]),
        info={
            "n_spans": n_sp,
            "n_modes": n,
            "n_modes_per_span": per,
            "n_acceleration_modes": int(mask.sum()),
            "acceleration_cutoff_covered": bool(f[-1] >= fc),
            "continuity": "continuous",
            "modes": "exact (Wittrick–Williams count, closed forms per span)",
        },
    )


def _per_span(name: str, value: float | Sequence[float], n: int) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=float).ravel()
    if a.size == 1:
        a = np.full(n, float(a[0]))
    if a.size != n or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise InputError(name, a.tolist(), f"a positive number or one per span ({n})")
    return a


def _per_span_damping(damping_ratio: float | Sequence[float], n_sp: int) -> NDArray[np.float64]:
    """ζ of each span from one value or one per span, each in [0, 1)."""
    zeta = np.asarray(damping_ratio, dtype=float).ravel()
    zeta = np.full(n_sp, float(zeta[0])) if zeta.size == 1 else zeta
    if zeta.size != n_sp or np.any(zeta < 0) or np.any(zeta >= 1):
        raise InputError("damping_ratio", zeta.tolist(), "one value in [0, 1) or one per span")
    return zeta


def _simple_span_modes(
    span: float,
    ei: float,
    mass: float,
    zeta: float,
    nums: NDArray[np.float64],
    cutoff_hz: float | None,
) -> tuple[NDArray[Any], ...]:
    """One simple span's sine modes: generalised mass, damping, stiffness, the acceleration
    mask (modes ≤ the cut-off; None → EN 1990 A2.4.4.2.1(4)P with the standards values,
    :class:`~bridgecheck.model.bridge.AccelerationCutoff`) and the
    segment terms (β, a = 1, b = c = d = 0) of :func:`segments_basis`."""
    nm = nums.size
    omega = (nums * math.pi / span) ** 2 * math.sqrt(ei / mass)
    f = omega / (2 * math.pi)
    if cutoff_hz is None:
        f1 = (math.pi / span) ** 2 * math.sqrt(ei / mass) / (2 * math.pi)
        fc = AccelerationCutoff.from_data().of_simple_span(f1)
    else:
        fc = v.positive("settings.acceleration_cutoff_hz", cutoff_hz, unit="Hz")
    mask = f <= fc * (1 + 1e-12)
    mask[0] = True
    mk = np.full(nm, 0.5 * mass * span)
    beta = nums * math.pi / span
    terms = np.column_stack([beta, np.ones(nm), np.zeros((nm, 3))])
    return mk, 2.0 * zeta * omega * mk, omega**2 * mk, mask, terms


def simple_spans_basis(
    spans_m: Sequence[float],
    ei_nm2: float | Sequence[float],
    mass_kg_per_m: float | Sequence[float],
    damping_ratio: float | Sequence[float],
    n_modes: int,
    cutoff_hz: float | None = None,
) -> BridgeBasis:
    """A viaduct of structurally independent simple spans on one line (a ``"segments"`` basis).

    Span k occupies ``[Σ_{i<k} L_i, Σ_{i≤k} L_i]`` and has its own sine modes 1 … ``n_modes``
    (φ = sin(nπξ/L_k), generalised mass m̄_k L_k/2, exactly as :func:`modal_basis`), numbered
    span-major: coordinate ``k·n_modes + (n − 1)``. ``EI``, mass and ζ are one value or one
    per span. ``cutoff_hz`` None → per span max(30 Hz, 1.5 f1, f3) (EN 1990 A2.4.4.2.1(4)P: each
    deck is its own structure); a given value applies to every span.
    """
    spans = np.asarray(spans_m, dtype=float).ravel()
    n_sp = spans.size
    if n_sp < 1 or n_sp > MAX_SPANS or not np.all(np.isfinite(spans)) or np.any(spans < 1.0):
        raise InputError("spans_m", spans.tolist(), f"1 to {MAX_SPANS} spans, each ≥ 1 m")
    ei = _per_span("EI_Nm2", ei_nm2, n_sp)
    mass = _per_span("mass_kg_per_m", mass_kg_per_m, n_sp)
    zeta = _per_span_damping(damping_ratio, n_sp)
    nm = v.integer("settings.n_modes", n_modes, 1, 200)
    nums = np.arange(1, nm + 1, dtype=float)
    edges = np.concatenate([[0.0], np.cumsum(spans)])
    per_span = [
        _simple_span_modes(spans[k], ei[k], mass[k], zeta[k], nums, cutoff_hz) for k in range(n_sp)
    ]
    m_gen, c_gen, k_gen, masks, terms = (list(a) for a in zip(*per_span, strict=True))
    f1 = [
        (math.pi / spans[k]) ** 2 * math.sqrt(ei[k] / mass[k]) / (2 * math.pi) for k in range(n_sp)
    ]
    return segments_basis(
        edges_m=edges,
        seg_ptr=np.arange(n_sp + 1) * nm,
        seg_coord=np.arange(n_sp * nm),
        seg_terms=np.concatenate(terms),
        mass=np.concatenate(m_gen),
        damping=np.concatenate(c_gen),
        stiffness=np.concatenate(k_gen),
        cutoff_hz=float(cutoff_hz) if cutoff_hz is not None else float("nan"),
        support_x_m=edges,
        accel_mask=np.concatenate(masks),
        first_frequency_hz=float(min(f1)),
        info={
            "n_spans": n_sp,
            "n_modes": nm,
            "n_modes_per_span": nm,
            "n_acceleration_modes": int(np.concatenate(masks).sum()),
            "continuity": "simple",
        },
    )


def rigid_basis() -> BridgeBasis:
    """No bridge: the vehicles run on rigid ground (the plain-track baseline)."""
    return BridgeBasis(
        kind="rigid",
        span_m=0.0,
        mass=np.zeros(0),
        damping=np.zeros(0),
        stiffness=np.zeros(0),
        frequencies_hz=np.zeros(0),
        accel_mask=np.zeros(0, dtype=bool),
        cutoff_hz=0.0,
        info={"n_modes": 0},
        length_m=0.0,
        support_x_m=np.zeros(2),
    )


def viaduct_basis(
    bridge: Bridge, n_modes: int | None = None, cutoff_hz: float | None = None
) -> BridgeBasis:
    """The decks of a viaduct of simple spans (:func:`simple_spans_basis`), ``n_modes`` per
    span (None → ``bridge.n_modes``)."""
    return simple_spans_basis(
        bridge.spans,
        [float(x) for x in bridge.ei_per_span_nm2],
        [float(x) for x in bridge.mass_per_span_kg_per_m],
        bridge.damping_ratio,
        bridge.n_modes if n_modes is None else n_modes,
        cutoff_hz,
    )


def make_basis(bridge: Bridge, settings: SolverSettings) -> BridgeBasis:
    """The basis asked for by ``settings.discretisation``: one span — sine modes or FE; a
    continuous girder — :func:`continuous_basis` or FE with nodes at every support; a viaduct —
    :func:`viaduct_basis`."""
    d = v.string("settings.discretisation", settings.discretisation, choices=("modal", "fe"))
    if not bridge.is_single_span:
        if d == "modal" and bridge.continuity == "simple":
            return viaduct_basis(bridge, settings.n_modes, settings.acceleration_cutoff_hz)
        if d == "modal":
            return continuous_basis(bridge, settings.n_modes, settings.acceleration_cutoff_hz)
    if d == "modal":
        return modal_basis(bridge, settings.n_modes, settings.acceleration_cutoff_hz)
    return fe_basis(
        bridge,
        settings.element_size_m,
        settings.n_modes,
        settings.acceleration_cutoff_hz,
        settings.fe_load_model,
    )
