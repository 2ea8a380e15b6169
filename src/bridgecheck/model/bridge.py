"""Simply supported uniform Euler–Bernoulli beam: the bridge model of bridgecheck.

Closed forms used here (all textbook, e.g. Frýba, *Vibration of Solids and Structures under
Moving Loads*, 1999, ch. 1; Clough & Penzien ch. 18):

- natural circular frequencies ``ω_n = (nπ/L)² √(EI/m)`` and mode shapes ``φ_n(x) = sin(nπx/L)``
  (the paper's §2.1 below eq. (3), generalised to mode n);
- static deflection under a point load P at ``a`` (``b = L − a``), downward positive:
  ``y(x) = P b x (L² − b² − x²) / (6 EI L)`` for ``x ≤ a`` and the mirror image for ``x > a``
  (exact, not modal-truncated); at midspan under a central load this is ``PL³/48EI``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v

if TYPE_CHECKING:
    from bridgecheck.model.train import Train
    from bridgecheck.rules.data import StandardsData, StandardValue

TrackType = Literal["ballasted", "ballastless"]
TRACK_TYPES: tuple[str, ...] = ("ballasted", "ballastless")

#: Relative tolerance allowed between a given mass per metre and a given first frequency.
MASS_FREQUENCY_TOLERANCE = 0.01

#: Standards keys of the frequency range of the deck-acceleration check (EN 1990 A2.4.4.2.1(4)P).
CUTOFF_KEYS = {
    "minimum_hz": "en1990-a2/deck_acceleration.cutoff_min",
    "f1_factor": "en1990-a2/deck_acceleration.cutoff_f1_factor",
    "mode": "en1990-a2/deck_acceleration.cutoff_mode",
}


@dataclass(frozen=True)
class AccelerationCutoff:
    """The highest frequency kept for deck acceleration, ``max(minimum_hz, f1_factor·f1, f_mode)``
    (EN 1990 A2.4.4.2.1(4)P [EN1990-A2]; the numbers live in standards/, :data:`CUTOFF_KEYS`).

    Attributes:
        minimum_hz: lower bound of the cut-off [Hz].
        f1_factor: multiple of the first frequency that must be covered [-].
        mode: the mode whose frequency must be covered (the third in EN 1990).
        clause: the clause the values come from (for report text).
    """

    minimum_hz: float
    f1_factor: float
    mode: int
    clause: str = ""

    @classmethod
    def from_values(cls, value: Callable[[str], StandardValue]) -> AccelerationCutoff:
        """From a lookup ``key -> StandardValue`` (e.g. ``StandardsData.get``)."""
        vals = {name: value(key) for name, key in CUTOFF_KEYS.items()}
        return cls(
            minimum_hz=float(vals["minimum_hz"].si),
            f1_factor=float(vals["f1_factor"].si),
            mode=int(vals["mode"].si),
            clause=vals["minimum_hz"].clause,
        )

    @classmethod
    def from_data(cls, data: StandardsData | None = None) -> AccelerationCutoff:
        """From loaded standards data when it holds EN 1990 A2 (a check's data, with its National
        Annex), else from the built-in standards file."""
        if data is not None and all(key in data for key in CUTOFF_KEYS.values()):
            return cls.from_values(data.get)
        from bridgecheck.rules.data import builtin_value

        return cls.from_values(builtin_value)

    def of(self, bridge: Bridge) -> float:
        """The cut-off frequency of ``bridge`` [Hz]."""
        return max(
            self.minimum_hz,
            self.f1_factor * bridge.first_frequency_hz,
            float(bridge.frequency_hz(self.mode)),
        )

    def formula(self) -> str:
        """The rule as text built from the values, e.g. ``max(30 Hz, 1.5·f₁, f₃)``."""
        sub = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
        return (
            f"max({self.minimum_hz:g} Hz, {self.f1_factor:g}·f₁, f{str(self.mode).translate(sub)})"
        )


@dataclass(frozen=True)
class Bridge:
    """A simply supported, uniform Euler–Bernoulli beam.

    Attributes:
        span_m: span L between bearings [m].
        ei_nm2: bending stiffness EI [N·m²].
        mass_kg_per_m: mass per metre m̄ including ballast and track [kg/m].
        damping_ratio: modal damping ratio ζ of every mode [-] (e.g. 0.02 for 2 %).
        track: ``"ballasted"`` or ``"ballastless"`` (direct fastening) — selects EN 1990 A2 limits.
        n_modes: number of bending modes kept by modal solvers.
        name: free text shown in reports (never interpreted as markup).
    """

    span_m: float
    ei_nm2: float
    mass_kg_per_m: float
    damping_ratio: float = 0.02
    track: TrackType = "ballasted"
    n_modes: int = 10
    name: str = "bridge"
    source: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        _span(self.span_m)
        v.positive("bridge.EI_Nm2", self.ei_nm2, unit="N·m²", minimum=1e3, maximum=1e16)
        v.positive(
            "bridge.mass_kg_per_m", self.mass_kg_per_m, unit="kg/m", minimum=1.0, maximum=1e7
        )
        v.in_range(
            "bridge.damping_ratio",
            self.damping_ratio,
            0.0,
            1.0,
            hi_open=True,
            unit="fraction of critical, e.g. 0.02 for 2 %",
        )
        if self.damping_ratio > 0.2:
            raise InputError(
                "bridge.damping_ratio",
                self.damping_ratio,
                "a fraction of critical in [0, 0.2]",
                "bridges have a few percent; 2 % is written 0.02",
            )
        v.string("bridge.track", self.track, choices=TRACK_TYPES)
        v.integer("bridge.n_modes", self.n_modes, 1, 200)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_parameters(
        cls,
        *,
        span_m: float,
        EI_Nm2: float | None = None,
        E_Pa: float | None = None,
        I_m4: float | None = None,
        mass_kg_per_m: float | None = None,
        first_frequency_hz: float | None = None,
        damping_ratio: float = 0.02,
        track: str = "ballasted",
        n_modes: int = 10,
        name: str = "bridge",
    ) -> Bridge:
        """Build a bridge from the quantities an engineer has at hand.

        Give either ``EI_Nm2`` or both ``E_Pa`` and ``I_m4``; give ``mass_kg_per_m`` or
        ``first_frequency_hz`` (the other follows from ``ω₁ = (π/L)²√(EI/m)``), or both if they
        agree within 1 %.
        """
        span = _span(span_m)
        ei = _stiffness(EI_Nm2, E_Pa, I_m4)
        m = _mass_per_metre(span, ei, mass_kg_per_m, first_frequency_hz)
        return cls(
            span_m=span,
            ei_nm2=ei,
            mass_kg_per_m=m,
            damping_ratio=damping_ratio,
            track=cast(TrackType, track),  # validated by __post_init__
            n_modes=n_modes,
            name=name,
        )

    # ------------------------------------------------------------------ modal properties
    def circular_frequency(self, mode: int | ArrayLike = 1) -> float | NDArray[np.float64]:
        """ω_n = (nπ/L)² √(EI/m̄) [rad/s] (paper §2.1, below eq. (3))."""
        n = np.asarray(mode, dtype=float)
        out = (n * np.pi / self.span_m) ** 2 * np.sqrt(self.ei_nm2 / self.mass_kg_per_m)
        return float(out) if out.ndim == 0 else out

    def frequency_hz(self, mode: int | ArrayLike = 1) -> float | NDArray[np.float64]:
        """f_n = ω_n / 2π [Hz]."""
        w = np.asarray(self.circular_frequency(mode)) / (2.0 * np.pi)
        return float(w) if w.ndim == 0 else w

    @property
    def first_frequency_hz(self) -> float:
        """First bending frequency n0 = f1 [Hz]."""
        return float(self.frequency_hz(1))

    def frequencies_hz(self, n_modes: int | None = None) -> NDArray[np.float64]:
        """Frequencies of modes 1 … n_modes [Hz]."""
        n = self.n_modes if n_modes is None else n_modes
        return np.asarray(self.frequency_hz(np.arange(1, n + 1)), dtype=float)

    def mode_shape(self, mode: int | ArrayLike, x_m: ArrayLike) -> NDArray[np.float64]:
        """φ_n(x) = sin(nπx/L); zero outside the span. Broadcasts ``mode`` against ``x_m``."""
        n = np.asarray(mode, dtype=float)
        x = np.asarray(x_m, dtype=float)
        inside = (x >= 0.0) & (x <= self.span_m)
        return np.where(inside, np.sin(n * np.pi * x / self.span_m), 0.0)

    @property
    def modal_mass_kg(self) -> float:
        """Generalised mass of every sine mode, m̄L/2 [kg]."""
        return 0.5 * self.mass_kg_per_m * self.span_m

    @property
    def total_mass_kg(self) -> float:
        """m̄L [kg]."""
        return self.mass_kg_per_m * self.span_m

    def acceleration_cutoff_hz(self) -> float:
        """Highest frequency to keep for deck acceleration: max(30 Hz, 1.5·f1, f3) with the
        built-in standards values (:class:`AccelerationCutoff`).

        EN 1990:2002+A1:2005 A2.4.4.2.1(4)P (frequency range of the acceleration check).
        """
        return AccelerationCutoff.from_data().of(self)

    def modes_below(self, cutoff_hz: float) -> int:
        """Number of modes with f_n ≤ cutoff_hz (at least 1); f_n = n² f1 for a uniform beam."""
        n = math.floor(math.sqrt(cutoff_hz / self.first_frequency_hz) + 1e-9)
        return max(1, n)

    # ------------------------------------------------------------------ statics (exact)
    def influence_deflection(self, x_m: float, load_positions_m: ArrayLike) -> NDArray[np.float64]:
        """Static deflection at ``x_m`` per newton of a point load at each position [m/N].

        Exact Euler–Bernoulli closed form; loads off the span (a < 0 or a > L) give zero.
        """
        L = self.span_m
        x = float(x_m)
        a = np.asarray(load_positions_m, dtype=float)
        b = L - a
        left = b * x * (L * L - b * b - x * x)  # x <= a
        xr = L - x
        right = a * xr * (L * L - a * a - xr * xr)  # x > a
        y = np.where(x <= a, left, right) / (6.0 * self.ei_nm2 * L)
        return np.where((a >= 0.0) & (a <= L), y, 0.0)

    def static_deflection(
        self, x_m: float, load_positions_m: ArrayLike, loads_n: ArrayLike
    ) -> float:
        """Static deflection at ``x_m`` under point loads (downward positive) [m]."""
        return float(
            np.dot(
                self.influence_deflection(x_m, load_positions_m), np.asarray(loads_n, dtype=float)
            )
        )

    def static_deflection_udl(
        self, x_m: float, q_n_per_m: float, start_m: float, end_m: float
    ) -> float:
        """Static deflection at ``x_m`` under a uniform load q on [start, end] ∩ [0, L] [m].

        The influence line is a cubic on each side of x, so 3-point Gauss–Legendre on each
        piece integrates it exactly.
        """
        lo = max(0.0, float(start_m))
        hi = min(self.span_m, float(end_m))
        if hi <= lo:
            return 0.0
        pts, wts = np.polynomial.legendre.leggauss(3)
        total = 0.0
        edges = sorted({lo, hi, min(max(float(x_m), lo), hi)})
        for a0, a1 in itertools.pairwise(edges):
            if a1 <= a0:
                continue
            s = 0.5 * (a1 - a0) * pts + 0.5 * (a1 + a0)
            total += 0.5 * (a1 - a0) * float(np.dot(wts, self.influence_deflection(x_m, s)))
        return q_n_per_m * total

    def influence_moment(self, x_m: float, load_positions_m: ArrayLike) -> NDArray[np.float64]:
        """Static bending moment at ``x_m`` per newton at each load position [N·m/N]."""
        L = self.span_m
        x = float(x_m)
        a = np.asarray(load_positions_m, dtype=float)
        m = np.where(x <= a, (L - a) * x / L, a * (L - x) / L)
        return np.where((a >= 0.0) & (a <= L), m, 0.0)

    def max_static_deflection(self, train: Train, x_m: float | None = None) -> tuple[float, float]:
        """Maximum static deflection at ``x_m`` (default midspan) over every train position.

        Returns ``(deflection_m, front_axle_position_m)``. Exact: the response is a cubic in the
        train position between the events where an axle enters, passes x or leaves, so each
        piece's maximum is found from the roots of its derivative.
        """
        return _max_over_positions(
            lambda a: self.influence_deflection(self.span_m / 2 if x_m is None else x_m, a),
            self.span_m,
            self.span_m / 2 if x_m is None else float(x_m),
            train,
        )

    def max_static_moment(self, train: Train, x_m: float | None = None) -> tuple[float, float]:
        """Maximum static bending moment at ``x_m`` (default midspan) over train positions [N·m]."""
        xx = self.span_m / 2 if x_m is None else float(x_m)
        return _max_over_positions(
            lambda a: self.influence_moment(xx, a), self.span_m, xx, train, degree=1
        )


def _stiffness(ei_nm2: float | None, e_pa: float | None, i_m4: float | None) -> float:
    """EI [N·m²] from ``EI_Nm2`` or from ``E_Pa`` × ``I_m4`` (exactly one of the two ways)."""
    if ei_nm2 is not None:
        if e_pa is not None or i_m4 is not None:
            raise InputError("bridge.EI_Nm2", ei_nm2, "either EI_Nm2 or E_Pa with I_m4, not both")
        return v.positive("bridge.EI_Nm2", ei_nm2, unit="N·m²", minimum=1e3, maximum=1e16)
    if e_pa is None or i_m4 is None:
        missing = "E_Pa" if e_pa is None else "I_m4"
        raise InputError(
            f"bridge.{missing}", None, "EI_Nm2, or both E_Pa and I_m4 (a positive number each)"
        )
    e = v.positive("bridge.E_Pa", e_pa, unit="Pa", maximum=1e13)
    if e < 1e8:
        raise InputError(
            "bridge.E_Pa",
            e_pa,
            "Young's modulus in Pa (concrete ≈ 3.5e10)",
            "is the value in MPa or GPa?",
        )
    return e * v.positive("bridge.I_m4", i_m4, unit="m⁴", minimum=1e-8, maximum=1e4)


def _given_mass(mass_kg_per_m: float | None) -> float:
    return v.positive("bridge.mass_kg_per_m", mass_kg_per_m, unit="kg/m", minimum=1.0, maximum=1e7)


def _mass_per_metre(
    span: float, ei: float, mass_kg_per_m: float | None, first_frequency_hz: float | None
) -> float:
    """m̄ [kg/m] as given, or from f1 through ω₁ = (π/L)²√(EI/m̄); both must agree within
    :data:`MASS_FREQUENCY_TOLERANCE` when both are given."""
    if mass_kg_per_m is None and first_frequency_hz is None:
        raise InputError(
            "bridge.mass_kg_per_m", None, "mass_kg_per_m or first_frequency_hz (a positive number)"
        )
    if first_frequency_hz is None:
        return _given_mass(mass_kg_per_m)
    f1 = v.positive(
        "bridge.first_frequency_hz",
        first_frequency_hz,
        unit="Hz",
        minimum=0.05,
        maximum=200.0,
        hint_min="is the value in rad/s or a period?",
    )
    m_from_f = ei * (math.pi / span) ** 4 / (2.0 * math.pi * f1) ** 2
    if mass_kg_per_m is None:
        return m_from_f
    m = _given_mass(mass_kg_per_m)
    if abs(m - m_from_f) > MASS_FREQUENCY_TOLERANCE * m_from_f:
        f_from_m = (math.pi / span) ** 2 * math.sqrt(ei / m) / (2.0 * math.pi)
        raise InputError(
            "bridge.mass_kg_per_m",
            mass_kg_per_m,
            f"a mass consistent with first_frequency_hz = {f1:g} within 1 % "
            f"(≈ {m_from_f:.6g} kg/m), or give only one of the two",
            f"this mass gives f1 = {f_from_m:.4g} Hz",
        )
    return m


def _span(value: object) -> float:
    return v.positive(
        "bridge.span_m",
        value,
        unit="m",
        minimum=1.0,
        maximum=300.0,
        hint_max="a simply supported railway span is at most a few hundred metres; "
        "is the value in mm?",
        hint_min="is the value in km?",
    )


def _max_over_positions(
    influence: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    span: float,
    x: float,
    train: Train,
    degree: int = 3,
) -> tuple[float, float]:
    p = train.positions_m
    loads = train.loads_n
    breaks = np.unique(np.concatenate([p, p + x, p + span]))

    def response(s: NDArray[np.float64]) -> NDArray[np.float64]:
        a = s[:, None] - p[None, :]
        return (influence(a.ravel()).reshape(a.shape) * loads[None, :]).sum(axis=1)

    best_val, best_s = 0.0, float(breaks[0])
    nodes = np.linspace(0.0, 1.0, degree + 1)
    for s0, s1 in itertools.pairwise(breaks):
        if s1 - s0 <= 1e-12:
            continue
        ss = s0 + (s1 - s0) * nodes
        coef = np.polyfit(nodes, response(ss), degree)
        cands = [0.0, 1.0]
        if degree > 1:
            for r in np.roots(np.polyder(coef)):
                if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0:
                    cands.append(float(r.real))
        cs = s0 + (s1 - s0) * np.asarray(cands)
        vals = response(cs)
        k = int(np.argmax(vals))
        if vals[k] > best_val:
            best_val, best_s = float(vals[k]), float(cs[k])
    return best_val, best_s
