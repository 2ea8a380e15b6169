"""Shared contracts of every solver: settings in, a frozen :class:`Response` out.

Models (paper §2.1–2.4): ``moving_load``, ``moving_mass``, ``sprung_mass``, ``vbi``.
Bridge discretisations: ``modal`` (sine modes of the simply supported beam) or ``fe``
(Euler–Bernoulli beam elements, consistent mass).

Time origin: t = 0 when the first axle is on the entry bearing (x = 0); axle j is at
``x_j(t) = v·t − positions_m[j]``. A passage ends ``free_vibration_s`` after the last axle has
left the deck (x > length of the deck). With ``approach_m`` > 0 the first axle starts that far
before the entry support and the histories start at t = −approach/v.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from bridgecheck.solvers.track import RailProfile
from bridgecheck.units import ms_to_kmh

if TYPE_CHECKING:
    from bridgecheck.solvers.envelopes import PierMaxima, SpanMaxima

MODELS: tuple[str, ...] = ("moving_load", "moving_mass", "sprung_mass", "vbi")
DISCRETISATIONS: tuple[str, ...] = ("modal", "fe")
FE_LOAD_MODELS: tuple[str, ...] = ("consistent", "nodal")

ModelName = Literal["moving_load", "moving_mass", "sprung_mass", "vbi"]


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings shared by all models.

    Attributes:
        n_modes: modes kept for displacement (None → ``bridge.n_modes``).
        acceleration_cutoff_hz: modes above this are left out of deck acceleration
            (None → EN 1990 A2.4.4.2.1: max(30 Hz, 1.5·f1, f3)).
        discretisation: ``"modal"`` or ``"fe"``.
        element_size_m: FE element length (paper §3.2 uses 1 m).
        time_step_s: integration / sampling step (None → automatic, ≤ 1 ms and resolving the
            highest retained frequency).
        free_vibration_s: time simulated after the last axle leaves (None → 2 periods of f1).
        output_x_m: points where histories are kept, anywhere along the whole deck line
            ``[0, bridge.length_m]`` (empty → midspan of one span; the middle of the first
            span of several).
        convective_terms: moving-mass model keeps the 2v∂²y/∂x∂t + v²∂²y/∂x² terms of paper
            eq. (4) (default False, as the paper).
        keep_histories: store the time histories in the Response (False → maxima only, faster).
        fe_load_model: how the FE model takes a point load between nodes: ``"consistent"``
            (through the element's Hermite shape functions — exact for a point load, default) or
            ``"nodal"`` (split between the element's two nodes in proportion to distance,
            translations only — a common simplification that makes results depend on the
            element size, as in the paper's Fig. 5).
        irregularity: rail profile (:class:`~bridgecheck.solvers.track.RailProfile`, elevation
            positive upward, x = 0 at the entry support) felt by moving_mass, sprung_mass and
            vbi; None → smooth track. Moving loads ignore it (with a warning).
        approach_m: track before the entry support where the first axle starts [m] (≥ 0); the
            time origin stays t = 0 with the first axle at x = 0.
        kernel: ``"auto"`` (the compiled kernel when numba is installed, unless the environment
            variable ``BRIDGECHECK_KERNEL=numpy``; its values: auto, compiled, numpy, any other
            is refused with an InputError), ``"compiled"`` or ``"numpy"`` (the
            reference path) for the time-stepped models and the exact modal moving load
            (:mod:`bridgecheck.solvers.moving_load_kernel`); the numbers agree within 1e-12.
            Requests the compiled kernel does not produce (``envelopes``, bending moments) run
            on the numpy path (``Response.info["kernel"]`` says which path ran).
        envelopes: maxima per span and per pier (``Response.spans``, ``Response.piers``) and
            bending-moment histories (``Response.bending_moment_nm``); None → on for a bridge
            of several spans, off for one span (:mod:`bridgecheck.solvers.envelopes`).
        envelope_points_per_span: interior points per span where the maxima are taken.
    """

    n_modes: int | None = None
    acceleration_cutoff_hz: float | None = None
    discretisation: Literal["modal", "fe"] = "modal"
    element_size_m: float = 1.0
    time_step_s: float | None = None
    free_vibration_s: float | None = None
    output_x_m: tuple[float, ...] = ()
    convective_terms: bool = False
    keep_histories: bool = True
    fe_load_model: Literal["consistent", "nodal"] = "consistent"
    irregularity: RailProfile | None = None
    approach_m: float = 0.0
    kernel: Literal["auto", "compiled", "numpy"] = "auto"
    envelopes: bool | None = None
    envelope_points_per_span: int = 9


@dataclass(frozen=True)
class VehicleResponse:
    """Vehicle outputs of the VBI (and sprung-mass) models.

    Attributes:
        body_acceleration_m_s2: (n_t, n_cars) vertical car-body acceleration at the body centre
            (downward positive, like every displacement of the core).
        contact_force_n: (n_t, n_axles) wheel–rail contact force, compression positive; the
            static value is the axle load.
        body_pitch_acceleration_rad_s2: (n_t, n_cars) car-body pitch acceleration θ̈ (VBI; None
            for models without pitch). A point at forward offset ξ from the body centre
            accelerates ``z̈ + ξ θ̈``: above the front bogie ``z̈ + l_c θ̈``, above the rear one
            ``z̈ − l_c θ̈`` (l_c = half the bogie spacing).
    """

    body_acceleration_m_s2: NDArray[np.float64]
    contact_force_n: NDArray[np.float64]
    body_pitch_acceleration_rad_s2: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class Response:
    """Result of one passage of one train at one speed.

    Histories have shape (n_t, n_x) for the output points ``x_m``. ``max_*`` are absolute maxima
    over the whole passage (including free vibration): at midspan of one span, or — with
    envelopes (several spans, :mod:`bridgecheck.solvers.envelopes`) — the governing values over
    every span point (``info`` names the span and point).

    With envelopes: ``bending_moment_nm`` (n_t, n_x) histories of the bending moment at ``x_m``
    (sagging positive, N·m; mode-acceleration form: exact statics of the instantaneous contact
    forces plus the dynamic part of the retained modes); ``spans`` the maxima of every span and
    ``piers`` the hogging moment of every pier, each with the static value of the same train.
    """

    model: str
    train: str
    speed_m_s: float
    x_m: NDArray[np.float64]
    time_s: NDArray[np.float64] | None
    displacement_m: NDArray[np.float64] | None
    velocity_m_s: NDArray[np.float64] | None
    acceleration_m_s2: NDArray[np.float64] | None
    max_displacement_m: float
    time_of_max_displacement_s: float
    max_acceleration_m_s2: float
    time_of_max_acceleration_s: float
    static_displacement_m: float
    vehicle: VehicleResponse | None = None
    settings: SolverSettings = field(default_factory=SolverSettings)
    info: dict[str, object] = field(default_factory=dict, compare=False, hash=False)
    bending_moment_nm: NDArray[np.float64] | None = None
    spans: tuple[SpanMaxima, ...] = ()
    piers: tuple[PierMaxima, ...] = ()

    @property
    def daf(self) -> float:
        """Dynamic coefficient: max dynamic / max static displacement (midspan of one span;
        the governing span of several)."""
        return self.max_displacement_m / self.static_displacement_m

    @property
    def speed_kmh(self) -> float:
        return float(ms_to_kmh(self.speed_m_s))


def deviation_rate(
    d_model: float | NDArray[np.float64], d_reference: float | NDArray[np.float64]
) -> float | NDArray[np.float64]:
    """Deviation rate D = (D_i − D_VBI) / D_VBI (paper eq. (16)); the reference is usually VBI."""
    return (np.asarray(d_model) - np.asarray(d_reference)) / np.asarray(d_reference)
