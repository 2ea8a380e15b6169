"""The bridge model of bridgecheck: Euler–Bernoulli girders on rigid pinned supports.

One span (``span_m=``) is the simply supported uniform beam of version 0.1, with the closed forms
(all textbook, e.g. Frýba, *Vibration of Solids and Structures under Moving Loads*, 1999, ch. 1;
Clough & Penzien ch. 18):

- natural circular frequencies ``ω_n = (nπ/L)² √(EI/m)`` and mode shapes ``φ_n(x) = sin(nπx/L)``
  (the paper's §2.1 below eq. (3), generalised to mode n);
- static deflection under a point load P at ``a`` (``b = L − a``), downward positive:
  ``y(x) = P b x (L² − b² − x²) / (6 EI L)`` for ``x ≤ a`` and the mirror image for ``x > a``
  (exact, not modal-truncated); at midspan under a central load this is ``PL³/48EI``.

Several spans (``spans_m=``) are a continuous girder (``continuity="continuous"``, the default)
or a viaduct of structurally independent simple spans on one line (``continuity="simple"``);
``EI`` and the mass per metre may differ from span to span (constant on each). Their exact modes
come from :mod:`bridgecheck.model.modes` (Wittrick–Williams counting, closed forms per span) and
their exact statics from :mod:`bridgecheck.model.statics` (three-moment equation). A one-span
girder is exactly the single span above (the same code and the same numbers).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.modes import GirderModes, count_modes_below, girder_modes
from bridgecheck.model.statics import GirderStatics, max_over_positions

if TYPE_CHECKING:
    from bridgecheck.model.train import Train
    from bridgecheck.rules.data import StandardsData, StandardValue

TrackType = Literal["ballasted", "ballastless"]
TRACK_TYPES: tuple[str, ...] = ("ballasted", "ballastless")
Continuity = Literal["continuous", "simple"]
#: ``continuity`` of a bridge of several spans: one continuous girder, or independent simple
#: spans (a viaduct).
CONTINUITIES: tuple[str, ...] = ("continuous", "simple")
#: Most spans of one bridge.
MAX_SPANS = 30
#: Most modes of one girder (``n_modes`` per span × spans).
MAX_GIRDER_MODES = 1000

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
        """The cut-off frequency of ``bridge`` [Hz]; a viaduct of simple spans: the highest of
        its decks' own cut-offs (each deck is its own structure)."""
        if bridge.n_spans > 1 and bridge.continuity == "simple":
            return max(self.of(deck) for deck in bridge.decks())
        return max(
            self.minimum_hz,
            self.f1_factor * bridge.first_frequency_hz,
            float(bridge.frequency_hz(self.mode)),
        )

    def of_simple_span(self, f1_hz: float) -> float:
        """The cut-off of one uniform simple span whose first frequency is ``f1_hz``
        (f_n = n²·f1) [Hz]."""
        return max(self.minimum_hz, self.f1_factor * f1_hz, self.mode**2 * f1_hz)

    def formula(self) -> str:
        """The rule as text built from the values, e.g. ``max(30 Hz, 1.5·f₁, f₃)``."""
        sub = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
        return (
            f"max({self.minimum_hz:g} Hz, {self.f1_factor:g}·f₁, f{str(self.mode).translate(sub)})"
        )


@dataclass(frozen=True)
class Bridge:
    """A railway bridge: one simply supported span, a continuous girder or a viaduct.

    Attributes:
        span_m: span L between bearings [m]; for several spans the longest one (the reference
            length ``L_ref`` of ``ω = λ²√(EI/(m L_ref⁴))``).
        ei_nm2: bending stiffness EI [N·m²]; for several spans, that of the (first) longest span.
        mass_kg_per_m: mass per metre m̄ including ballast and track [kg/m]; for several spans,
            that of the (first) longest span.
        damping_ratio: modal damping ratio ζ of every mode [-] (e.g. 0.02 for 2 %).
        track: ``"ballasted"`` or ``"ballastless"`` (direct fastening) — selects EN 1990 A2 limits.
        n_modes: bending modes kept by modal solvers *per span* (one span: the number of modes;
            a girder of N spans keeps N·n_modes modes, :attr:`n_modes_total`).
        name: free text shown in reports (never interpreted as markup).
        spans_m: the spans from the entry support, for a bridge of several spans (empty → one
            span, ``span_m``).
        span_ei_nm2, span_mass_kg_per_m: EI and m̄ per span when they differ between spans
            (empty → ``ei_nm2`` / ``mass_kg_per_m`` on every span).
        continuity: ``"continuous"`` (one girder over every support) or ``"simple"`` (a viaduct of
            independent simple spans); meaningless for one span.
    """

    span_m: float
    ei_nm2: float
    mass_kg_per_m: float
    damping_ratio: float = 0.02
    track: TrackType = "ballasted"
    n_modes: int = 10
    name: str = "bridge"
    source: dict[str, str] = field(default_factory=dict, compare=False, hash=False)
    spans_m: tuple[float, ...] = ()
    span_ei_nm2: tuple[float, ...] = ()
    span_mass_kg_per_m: tuple[float, ...] = ()
    continuity: Continuity = "continuous"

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
        v.string("bridge.continuity", self.continuity, choices=CONTINUITIES)
        if self.spans_m or self.span_ei_nm2 or self.span_mass_kg_per_m:
            _check_girder(self)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_parameters(
        cls,
        *,
        span_m: float | None = None,
        spans_m: Sequence[float] | None = None,
        EI_Nm2: float | Sequence[float] | None = None,
        E_Pa: float | Sequence[float] | None = None,
        I_m4: float | Sequence[float] | None = None,
        mass_kg_per_m: float | Sequence[float] | None = None,
        first_frequency_hz: float | None = None,
        damping_ratio: float = 0.02,
        track: str = "ballasted",
        n_modes: int = 10,
        name: str = "bridge",
        continuity: str = "continuous",
    ) -> Bridge:
        """Build a bridge from the quantities an engineer has at hand.

        Give ``span_m`` (one simply supported span) or ``spans_m`` (one or more spans from the
        entry support; a one-element list is the single span). Give either ``EI_Nm2`` or both
        ``E_Pa`` and ``I_m4``; give ``mass_kg_per_m`` or ``first_frequency_hz`` (the other
        follows from the first frequency — ``ω₁ = (π/L)²√(EI/m)`` for one span, the exact
        eigen-analysis with a uniform mass otherwise), or both if they agree within 1 %. For
        several spans ``EI_Nm2``, ``E_Pa``, ``I_m4`` and ``mass_kg_per_m`` are one value or one
        per span; ``continuity`` is ``"continuous"`` or ``"simple"``.
        """
        spans = _spans(span_m, spans_m)
        continuity = v.string("bridge.continuity", continuity, choices=CONTINUITIES)
        if len(spans) == 1:
            span = spans[0]
            ei = _stiffness(
                _scalar("bridge.EI_Nm2", EI_Nm2),
                _scalar("bridge.E_Pa", E_Pa),
                _scalar("bridge.I_m4", I_m4),
            )
            m = _mass_per_metre(
                span, ei, _scalar("bridge.mass_kg_per_m", mass_kg_per_m), first_frequency_hz
            )
            return cls(
                span_m=span,
                ei_nm2=ei,
                mass_kg_per_m=m,
                damping_ratio=damping_ratio,
                track=cast(TrackType, track),  # validated by __post_init__
                n_modes=n_modes,
                name=name,
                continuity=cast(Continuity, continuity),
            )
        ei_s = _per_span_stiffness(len(spans), EI_Nm2, E_Pa, I_m4)
        mass_s = _per_span_mass(spans, ei_s, mass_kg_per_m, first_frequency_hz, continuity, n_modes)
        ref = int(np.argmax(spans))
        return cls(
            span_m=spans[ref],
            ei_nm2=ei_s[ref],
            mass_kg_per_m=mass_s[ref],
            damping_ratio=damping_ratio,
            track=cast(TrackType, track),
            n_modes=n_modes,
            name=name,
            spans_m=spans,
            span_ei_nm2=ei_s if len(set(ei_s)) > 1 else (),
            span_mass_kg_per_m=mass_s if len(set(mass_s)) > 1 else (),
            continuity=cast(Continuity, continuity),
        )

    def scaled(self, *, ei_factor: float = 1.0, mass_factor: float = 1.0) -> Bridge:
        """The same bridge with every EI × ``ei_factor`` and every mass × ``mass_factor``."""
        fe = v.positive("ei_factor", ei_factor)
        fm = v.positive("mass_factor", mass_factor)
        return replace(
            self,
            ei_nm2=self.ei_nm2 * fe,
            mass_kg_per_m=self.mass_kg_per_m * fm,
            span_ei_nm2=tuple(x * fe for x in self.span_ei_nm2),
            span_mass_kg_per_m=tuple(x * fm for x in self.span_mass_kg_per_m),
        )

    # ------------------------------------------------------------------ geometry
    @property
    def n_spans(self) -> int:
        return max(1, len(self.spans_m))

    @property
    def spans(self) -> tuple[float, ...]:
        """The span lengths from the entry support [m] (one span: ``(span_m,)``)."""
        return self.spans_m if self.spans_m else (float(self.span_m),)

    @property
    def is_single_span(self) -> bool:
        return self.n_spans == 1

    @property
    def is_continuous(self) -> bool:
        """True for a continuous girder of two or more spans."""
        return self.n_spans > 1 and self.continuity == "continuous"

    @property
    def length_m(self) -> float:
        """Length of the deck line from the entry to the exit support [m]."""
        return float(sum(self.spans))

    @property
    def support_x_m(self) -> NDArray[np.float64]:
        """Support positions from the entry support (x = 0) [m]."""
        return np.concatenate([[0.0], np.cumsum(np.asarray(self.spans, dtype=float))])

    @property
    def pier_x_m(self) -> NDArray[np.float64]:
        """Positions of the intermediate supports (piers) [m] (empty for one span)."""
        return self.support_x_m[1:-1]

    @property
    def ei_per_span_nm2(self) -> NDArray[np.float64]:
        return np.asarray(self.span_ei_nm2 or (self.ei_nm2,) * self.n_spans, dtype=float)

    @property
    def mass_per_span_kg_per_m(self) -> NDArray[np.float64]:
        return np.asarray(
            self.span_mass_kg_per_m or (self.mass_kg_per_m,) * self.n_spans, dtype=float
        )

    @property
    def n_modes_total(self) -> int:
        """Modes kept by modal solvers: ``n_modes`` per span."""
        return self.n_modes * self.n_spans

    @property
    def reference_x_m(self) -> float:
        """The default point of maxima and static values: midspan of one span; for several
        spans the middle of the (first) longest span."""
        k = int(np.argmax(self.spans))
        return float(self.support_x_m[k] + 0.5 * self.spans[k])

    def span_index(self, x_m: ArrayLike) -> NDArray[np.int64]:
        """The span (0-based) holding each point (supports: the span on their right)."""
        edges = self.support_x_m
        x = np.asarray(x_m, dtype=float)
        return np.clip(np.searchsorted(edges, x, side="right") - 1, 0, self.n_spans - 1)

    # ------------------------------------------------------------------ modal properties
    def modes(self, n_modes: int | None = None) -> GirderModes:
        """The lowest ``n_modes`` (None → :attr:`n_modes_total`) exact modes, mass-normalised
        (``∫ m φ² dx = 1``), with their shapes and derivatives (:mod:`bridgecheck.model.modes`)."""
        n = self.n_modes_total if n_modes is None else int(n_modes)
        v.integer("n_modes", n, 1, MAX_GIRDER_MODES)
        return _girder_modes(self, n)

    def circular_frequency(self, mode: int | ArrayLike = 1) -> float | NDArray[np.float64]:
        """ω_n [rad/s]: one span (nπ/L)² √(EI/m̄) (paper §2.1, below eq. (3)); several spans
        from the exact eigen-analysis."""
        n = np.asarray(mode, dtype=float)
        if self.is_single_span:
            out = (n * np.pi / self.span_m) ** 2 * np.sqrt(self.ei_nm2 / self.mass_kg_per_m)
        else:
            k = np.asarray(mode, dtype=np.int64)
            top = int(k.max()) if k.size else 1
            if k.size and (int(k.min()) < 1 or np.any(k != n)):
                raise InputError("mode", mode, "mode numbers 1, 2, 3, …")
            omega = self.modes(max(top, 1)).omega
            out = omega[k - 1]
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
        """Frequencies of modes 1 … n_modes [Hz] (None → :attr:`n_modes_total`)."""
        n = self.n_modes_total if n_modes is None else n_modes
        return np.asarray(self.frequency_hz(np.arange(1, n + 1)), dtype=float)

    def mode_shape(self, mode: int | ArrayLike, x_m: ArrayLike) -> NDArray[np.float64]:
        """φ_n(x): one span sin(nπx/L); several spans the exact shape scaled to a peak of +1.
        Zero off the deck. Broadcasts ``mode`` against ``x_m``."""
        n = np.asarray(mode, dtype=float)
        x = np.asarray(x_m, dtype=float)
        if self.is_single_span:
            inside = (x >= 0.0) & (x <= self.span_m)
            return np.where(inside, np.sin(n * np.pi * x / self.span_m), 0.0)
        k = np.asarray(mode, dtype=np.int64)
        md = self.modes(max(int(k.max()), 1))
        peaks = _peaks(md)
        k_b, x_b = np.broadcast_arrays(k, x)
        rows = md.shape(x_b.ravel())
        vals = rows[np.arange(x_b.size), k_b.ravel() - 1] / peaks[k_b.ravel() - 1]
        return vals.reshape(x_b.shape)

    def generalised_mass_kg(self, mode: int = 1) -> float:
        """``∫ m φ_n² dx`` of :meth:`mode_shape` [kg] (one span: m̄L/2 for every mode)."""
        if self.is_single_span:
            return self.modal_mass_kg
        k = v.integer("mode", mode, 1, MAX_GIRDER_MODES)
        return float(1.0 / _peaks(self.modes(k))[k - 1] ** 2)

    @property
    def modal_mass_kg(self) -> float:
        """Generalised mass of every sine mode, m̄L/2 [kg] (several spans: of mode 1,
        :meth:`generalised_mass_kg`)."""
        if self.is_single_span:
            return 0.5 * self.mass_kg_per_m * self.span_m
        return self.generalised_mass_kg(1)

    @property
    def total_mass_kg(self) -> float:
        """Σ m̄ L over the spans [kg]."""
        if self.is_single_span:
            return self.mass_kg_per_m * self.span_m
        return float(np.dot(self.mass_per_span_kg_per_m, self.spans))

    def acceleration_cutoff_hz(self) -> float:
        """Highest frequency to keep for deck acceleration: max(30 Hz, 1.5·f1, f3) with the
        built-in standards values (:class:`AccelerationCutoff`); for a viaduct of simple spans
        the highest of the spans' own cut-offs (each deck is its own structure).

        EN 1990:2002+A1:2005 A2.4.4.2.1(4)P (frequency range of the acceleration check).
        """
        cut = AccelerationCutoff.from_data()
        if self.n_spans > 1 and self.continuity == "simple":
            return max(cut.of(deck) for deck in self.decks())
        return cut.of(self)

    def modes_below(self, cutoff_hz: float) -> int:
        """Number of modes with f_n ≤ cutoff_hz (at least 1); f_n = n² f1 for a uniform span,
        the Wittrick–Williams count (or the spans' sine modes) for several spans."""
        if self.is_single_span:
            n = math.floor(math.sqrt(cutoff_hz / self.first_frequency_hz) + 1e-9)
            return max(1, n)
        omega = 2.0 * math.pi * float(cutoff_hz) * (1.0 + 1e-9)
        if self.continuity == "simple":
            total = sum(
                deck.modes_below(cutoff_hz) if deck.first_frequency_hz <= cutoff_hz else 0
                for deck in self.decks()
            )
            return max(1, total)
        count = count_modes_below(
            self.spans, self.ei_per_span_nm2, self.mass_per_span_kg_per_m, omega
        )
        return max(1, int(count[0]))

    def decks(self) -> tuple[Bridge, ...]:
        """Each span as a single-span bridge (the decks of a viaduct; one span: itself)."""
        if self.is_single_span:
            return (self,)
        ei, mass = self.ei_per_span_nm2, self.mass_per_span_kg_per_m
        return tuple(
            Bridge(
                span_m=float(L),
                ei_nm2=float(ei[k]),
                mass_kg_per_m=float(mass[k]),
                damping_ratio=self.damping_ratio,
                track=self.track,
                n_modes=self.n_modes,
                name=f"{self.name} span {k + 1}",
            )
            for k, L in enumerate(self.spans)
        )

    # ------------------------------------------------------------------ statics (exact)
    @property
    def statics(self) -> GirderStatics:
        """Exact influence lines of the girder (:mod:`bridgecheck.model.statics`)."""
        return _girder_statics(self)

    def influence_deflection(self, x_m: float, load_positions_m: ArrayLike) -> NDArray[np.float64]:
        """Static deflection at ``x_m`` per newton of a point load at each position [m/N].

        Exact Euler–Bernoulli closed form; loads off the deck (a < 0 or a > length) give zero.
        """
        if not self.is_single_span:
            a = np.asarray(load_positions_m, dtype=float)
            return self.statics.influence_deflection(float(x_m), a.ravel())[:, 0].reshape(a.shape)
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
        """Static deflection at ``x_m`` under a uniform load q on [start, end] ∩ the deck [m].

        The influence line is a cubic between the supports and x, so 3-point Gauss–Legendre on
        each piece integrates it exactly.
        """
        lo = max(0.0, float(start_m))
        hi = min(self.length_m, float(end_m))
        if hi <= lo:
            return 0.0
        pts, wts = np.polynomial.legendre.leggauss(3)
        total = 0.0
        cuts = [c for c in self.support_x_m[1:-1] if lo < c < hi]
        edges = sorted({lo, hi, min(max(float(x_m), lo), hi), *cuts})
        for a0, a1 in itertools.pairwise(edges):
            if a1 <= a0:
                continue
            s = 0.5 * (a1 - a0) * pts + 0.5 * (a1 + a0)
            total += 0.5 * (a1 - a0) * float(np.dot(wts, self.influence_deflection(x_m, s)))
        return q_n_per_m * total

    def influence_moment(self, x_m: float, load_positions_m: ArrayLike) -> NDArray[np.float64]:
        """Static bending moment at ``x_m`` per newton at each load position [N·m/N]
        (sagging positive)."""
        if not self.is_single_span:
            a = np.asarray(load_positions_m, dtype=float)
            return self.statics.influence_moment(float(x_m), a.ravel())[:, 0].reshape(a.shape)
        L = self.span_m
        x = float(x_m)
        a = np.asarray(load_positions_m, dtype=float)
        m = np.where(x <= a, (L - a) * x / L, a * (L - x) / L)
        return np.where((a >= 0.0) & (a <= L), m, 0.0)

    def max_static_deflection(self, train: Train, x_m: float | None = None) -> tuple[float, float]:
        """Maximum static deflection at ``x_m`` (default :attr:`reference_x_m`, midspan of one
        span) over every train position.

        Returns ``(deflection_m, front_axle_position_m)``. Exact: the response is a cubic in the
        train position between the events where an axle enters, passes x, crosses a pier or
        leaves, so each piece's maximum is found from the roots of its derivative.
        """
        xx = self.reference_x_m if x_m is None else float(x_m)
        if not self.is_single_span:
            return self._max_static(train, xx, "deflection", 1.0)
        return _max_over_positions(
            lambda a: self.influence_deflection(xx, a), self.span_m, xx, train
        )

    def max_static_moment(self, train: Train, x_m: float | None = None) -> tuple[float, float]:
        """Maximum static (sagging) bending moment at ``x_m`` (default :attr:`reference_x_m`)
        over train positions [N·m]."""
        xx = self.reference_x_m if x_m is None else float(x_m)
        if not self.is_single_span:
            return self._max_static(train, xx, "moment", 1.0)
        return _max_over_positions(
            lambda a: self.influence_moment(xx, a), self.span_m, xx, train, degree=1
        )

    def max_static_hogging(self, train: Train, x_m: float) -> tuple[float, float]:
        """Maximum static hogging moment at ``x_m`` over train positions, as a positive
        magnitude [N·m] (zero where the train cannot hog the section, e.g. a simple span)."""
        if self.is_single_span:
            return 0.0, 0.0
        val, s = self._max_static(train, float(x_m), "moment", -1.0)
        return max(val, 0.0), s

    def _max_static(self, train: Train, x: float, what: str, sign: float) -> tuple[float, float]:
        st = self.statics
        infl = st.influence_deflection if what == "deflection" else st.influence_moment
        val, s = max_over_positions(
            lambda a: sign * infl(np.array([x]), a),
            st.breakpoints(x),
            train.positions_m,
            train.loads_n,
        )
        return float(val[0]), float(s[0])

    def static_envelope(self, train: Train, x_m: ArrayLike) -> StaticEnvelope:
        """Exact static maxima of ``train`` at each point over every train position
        (deflection down and up, sagging and hogging moment); cached per bridge and train."""
        xs = tuple(float(x) for x in np.atleast_1d(np.asarray(x_m, dtype=float)).ravel())
        for i, x in enumerate(xs):
            v.in_range(f"x_m[{i}]", x, 0.0, self.length_m, unit="m")
        return _static_envelope(self, train, xs)


@dataclass(frozen=True, eq=False)
class StaticEnvelope:
    """Static maxima of one train at points ``x_m`` over every train position (magnitudes ≥ 0;
    deflection downward positive, moments sagging positive).

    Attributes:
        x_m: (n,) the points.
        deflection_down_m, deflection_up_m: (n,) max downward and max upward deflection.
        sagging_nm, hogging_nm: (n,) max sagging and max hogging moment.
    """

    x_m: NDArray[np.float64]
    deflection_down_m: NDArray[np.float64]
    deflection_up_m: NDArray[np.float64]
    sagging_nm: NDArray[np.float64]
    hogging_nm: NDArray[np.float64]

    @property
    def deflection_m(self) -> NDArray[np.float64]:
        """Max |deflection| at each point."""
        return np.maximum(self.deflection_down_m, self.deflection_up_m)


@functools.lru_cache(maxsize=64)
def _static_envelope(bridge: Bridge, train: Train, xs: tuple[float, ...]) -> StaticEnvelope:
    x = np.asarray(xs, dtype=float)
    if bridge.is_single_span:
        st = GirderStatics(np.array([bridge.span_m]), np.array([bridge.ei_nm2]))
    else:
        st = bridge.statics
    p, loads = train.positions_m, train.loads_n
    out = {}
    for key, infl, sign in (
        ("deflection_down_m", st.influence_deflection, 1.0),
        ("deflection_up_m", st.influence_deflection, -1.0),
        ("sagging_nm", st.influence_moment, 1.0),
        ("hogging_nm", st.influence_moment, -1.0),
    ):
        vals = np.zeros(x.size)
        for j, xj in enumerate(x):
            val, _ = max_over_positions(
                _signed(infl, sign, float(xj)),
                st.breakpoints(float(xj)),
                p,
                loads,
            )
            vals[j] = max(float(val[0]), 0.0)
        out[key] = vals
    return StaticEnvelope(x_m=x, **out)


def _signed(
    influence: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]],
    sign: float,
    x: float,
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """``a ↦ sign · IL(x, a)`` (one point)."""
    xs = np.array([x])

    def f(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return sign * influence(xs, a)

    return f


@functools.lru_cache(maxsize=32)
def _girder_modes(bridge: Bridge, n: int) -> GirderModes:
    if bridge.is_single_span:
        return girder_modes(
            [bridge.span_m], bridge.ei_nm2, bridge.mass_kg_per_m, n, continuity="simple"
        )
    if bridge.continuity == "simple":
        # the lowest n of the union hold at most n modes of any one span
        return girder_modes(
            bridge.spans,
            bridge.ei_per_span_nm2,
            bridge.mass_per_span_kg_per_m,
            n,
            continuity="simple",
        )
    return girder_modes(bridge.spans, bridge.ei_per_span_nm2, bridge.mass_per_span_kg_per_m, n)


@functools.lru_cache(maxsize=32)
def _girder_statics(bridge: Bridge) -> GirderStatics:
    return GirderStatics(
        np.asarray(bridge.spans, dtype=float),
        bridge.ei_per_span_nm2,
        continuous=bridge.continuity == "continuous",
    )


def _peaks(modes: GirderModes) -> NDArray[np.float64]:
    """Signed peak of each mass-normalised mode (sampled 128 intervals per span)."""
    u = np.linspace(0.0, 1.0, 129)
    xs = np.concatenate([e + u * L for e, L in zip(modes.edges_m[:-1], modes.spans_m, strict=True)])
    vals = modes.shape(xs)
    k = np.argmax(np.abs(vals), axis=0)
    return vals[k, np.arange(modes.n)]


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


def _span(value: object, name: str = "bridge.span_m") -> float:
    return v.positive(
        name,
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
    """Maximum over front-axle positions s of the static response Σ P_j·influence(s − p_j):
    on each piece between breakpoints the response is a polynomial of ``degree`` (interpolated
    at degree + 1 equally spaced nodes); its maximum is at a piece end or at a real root of the
    derivative inside the piece. All pieces at once; returns (value, s) of the largest
    candidate, the first in s among equal ones (0.0 and the first breakpoint when the response
    is nowhere positive). Repeated vehicles reach the same maximum at several positions: which
    of them is returned is decided by round-off."""
    p = train.positions_m
    loads = train.loads_n
    breaks = np.unique(np.concatenate([p, p + x, p + span]))

    def response(s: NDArray[np.float64]) -> NDArray[np.float64]:
        a = s[:, None] - p[None, :]
        return (influence(a.ravel()).reshape(a.shape) * loads[None, :]).sum(axis=1)

    s0, s1 = breaks[:-1], breaks[1:]
    keep = s1 - s0 > 1e-12
    s0, width = s0[keep], (s1 - s0)[keep]
    if s0.size == 0:
        return 0.0, float(breaks[0])
    nodes = np.linspace(0.0, 1.0, degree + 1)
    ends = np.broadcast_to(np.array([0.0, 1.0]), (s0.size, 2))
    if degree > 1:
        at_nodes = response((s0[:, None] + width[:, None] * nodes[None, :]).ravel())
        coef = np.asarray(
            np.linalg.solve(np.vander(nodes), at_nodes.reshape(s0.size, -1).T).T, dtype=float
        )
        cands = np.concatenate([ends, _derivative_roots(coef)], axis=1)
    else:
        cands = ends
    cs = s0[:, None] + width[:, None] * cands
    flat = np.flatnonzero(np.isfinite(cs.ravel()))
    vals = response(cs.ravel()[flat])
    k = int(np.argmax(vals))
    if not vals[k] > 0.0:
        return 0.0, float(breaks[0])
    return float(vals[k]), float(cs.ravel()[flat[k]])


def _derivative_roots(coef: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per row of cubic coefficients (highest first): the real roots in (0, 1) of the
    derivative (imaginary part below 1e-12 counts as real), NaN where there is none; (P, 2)."""
    A, B, C = 3.0 * coef[:, 0], 2.0 * coef[:, 1], coef[:, 2]
    out = np.full((coef.shape[0], 2), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        quad = A != 0.0
        disc = B * B - 4.0 * A * C
        sq = np.sqrt(np.abs(disc))
        real = quad & (disc >= 0.0)
        q = -0.5 * (B + np.copysign(sq, B))  # stable pair q/A, C/q
        r1 = np.where(real, q / A, np.where(quad, -B / (2.0 * A), np.nan))
        r2 = np.where(real, C / q, np.nan)
        near = quad & (disc < 0.0) & (sq / (2.0 * np.abs(A)) < 1e-12)
        r1 = np.where(quad & (disc < 0.0) & ~near, np.nan, r1)
        lin = ~quad & (B != 0.0)
        r1 = np.where(lin, -C / B, r1)
    out[:, 0], out[:, 1] = r1, r2
    inside = (out > 0.0) & (out < 1.0)
    return np.where(inside, out, np.nan)


# ---------------------------------------------------------------------- several spans
def _spans(span_m: object, spans_m: object) -> tuple[float, ...]:
    """The span lengths from ``span_m`` (one span) or ``spans_m`` (a list), validated."""
    if span_m is not None and spans_m is not None:
        raise InputError("bridge.spans_m", spans_m, "either span_m or spans_m, not both")
    if spans_m is None:
        if span_m is None:
            raise InputError("bridge.span_m", None, "a number > 0 (metres), or spans_m = [...]")
        return (_span(span_m),)
    if isinstance(spans_m, str | bytes) or not isinstance(spans_m, Sequence | np.ndarray):
        raise InputError("bridge.spans_m", spans_m, "a list of span lengths in metres")
    items = list(spans_m)
    if not items:
        raise InputError("bridge.spans_m", [], f"1 to {MAX_SPANS} span lengths, each ≥ 1 m")
    if len(items) > MAX_SPANS:
        raise InputError("bridge.spans_m", f"{len(items)} spans", f"at most {MAX_SPANS} spans")
    return tuple(_span(x, f"bridge.spans_m[{i}]") for i, x in enumerate(items))


def _scalar(name: str, value: object) -> float | None:
    """One number (a one-element list counts) for a single span."""
    if value is None:
        return None
    if isinstance(value, Sequence | np.ndarray) and not isinstance(value, str | bytes):
        items = list(value)
        if len(items) != 1:
            raise InputError(name, items, "one value for a single span")
        value = items[0]
    return cast(float, value)


def _per_span(name: str, value: object, n: int) -> tuple[object, ...]:
    """One value repeated, or exactly one value per span."""
    if isinstance(value, Sequence | np.ndarray) and not isinstance(value, str | bytes):
        items = tuple(value)
        if len(items) == 1:
            return items * n
        if len(items) != n:
            raise InputError(name, list(items), f"one value, or one per span ({n} values)")
        return items
    return (value,) * n


def _per_span_stiffness(n: int, ei: object, e_pa: object, i_m4: object) -> tuple[float, ...]:
    eis = _per_span("bridge.EI_Nm2", ei, n) if ei is not None else (None,) * n
    es = _per_span("bridge.E_Pa", e_pa, n) if e_pa is not None else (None,) * n
    is_ = _per_span("bridge.I_m4", i_m4, n) if i_m4 is not None else (None,) * n
    out = []
    for k in range(n):
        try:
            out.append(
                _stiffness(
                    cast(float | None, eis[k]),
                    cast(float | None, es[k]),
                    cast(float | None, is_[k]),
                )
            )
        except InputError as exc:
            raise InputError(
                f"{exc.field}[{k}]" if n > 1 and exc.value is not None else exc.field,
                exc.value,
                exc.allowed,
                exc.hint,
            ) from None
    return tuple(out)


def _per_span_mass(
    spans: tuple[float, ...],
    ei: tuple[float, ...],
    mass_kg_per_m: object,
    first_frequency_hz: float | None,
    continuity: str,
    n_modes: int,
) -> tuple[float, ...]:
    """m̄ per span as given, or uniform from f1 by the exact eigen-analysis (ω ∝ 1/√m̄ for a
    uniform scaling of the mass); both must agree within :data:`MASS_FREQUENCY_TOLERANCE`."""
    n = len(spans)
    if mass_kg_per_m is None and first_frequency_hz is None:
        raise InputError(
            "bridge.mass_kg_per_m", None, "mass_kg_per_m or first_frequency_hz (a positive number)"
        )
    given = None
    if mass_kg_per_m is not None:
        items = _per_span("bridge.mass_kg_per_m", mass_kg_per_m, n)
        given = tuple(
            v.positive(
                f"bridge.mass_kg_per_m[{k}]" if n > 1 else "bridge.mass_kg_per_m",
                x,
                unit="kg/m",
                minimum=1.0,
                maximum=1e7,
            )
            for k, x in enumerate(items)
        )
    if first_frequency_hz is None:
        assert given is not None
        return given
    f1 = v.positive(
        "bridge.first_frequency_hz",
        first_frequency_hz,
        unit="Hz",
        minimum=0.05,
        maximum=200.0,
        hint_min="is the value in rad/s or a period?",
    )
    base = given if given is not None else (1.0,) * n
    probe = Bridge(
        span_m=max(spans),
        ei_nm2=ei[int(np.argmax(spans))],
        mass_kg_per_m=1.0e3,
        spans_m=spans,
        span_ei_nm2=ei if len(set(ei)) > 1 else (),
        span_mass_kg_per_m=tuple(1.0e3 * b / base[int(np.argmax(spans))] for b in base)
        if len(set(base)) > 1
        else (),
        continuity=cast(Continuity, continuity),
        n_modes=n_modes,
    )
    f_probe = probe.first_frequency_hz
    factor = (f_probe / f1) ** 2  # m̄ = factor × the probe's masses
    from_f = tuple(factor * float(m) for m in probe.mass_per_span_kg_per_m)
    if given is None:
        return from_f
    if any(abs(g - m) > MASS_FREQUENCY_TOLERANCE * m for g, m in zip(given, from_f, strict=True)):
        raise InputError(
            "bridge.mass_kg_per_m",
            mass_kg_per_m,
            f"masses consistent with first_frequency_hz = {f1:g} within 1 % "
            f"(≈ {', '.join(f'{m:.6g}' for m in from_f)} kg/m), or give only one of the two",
        )
    return given


def _check_girder(b: Bridge) -> None:
    """Consistency of the per-span fields of a bridge of several spans."""
    if len(b.spans_m) == 1 or (not b.spans_m and (b.span_ei_nm2 or b.span_mass_kg_per_m)):
        raise InputError(
            "bridge.spans_m", list(b.spans_m), "two or more spans (one span: span_m alone)"
        )
    if len(b.spans_m) > MAX_SPANS:
        raise InputError("bridge.spans_m", f"{len(b.spans_m)} spans", f"at most {MAX_SPANS} spans")
    for i, x in enumerate(b.spans_m):
        _span(x, f"bridge.spans_m[{i}]")
    n = len(b.spans_m)
    ref = int(np.argmax(b.spans_m))
    if b.span_m != b.spans_m[ref]:
        raise InputError("bridge.span_m", b.span_m, f"the longest span, {b.spans_m[ref]:g} m")
    for name, per, scalar, unit, lo, hi in (
        ("bridge.EI_Nm2", b.span_ei_nm2, b.ei_nm2, "N·m²", 1e3, 1e16),
        ("bridge.mass_kg_per_m", b.span_mass_kg_per_m, b.mass_kg_per_m, "kg/m", 1.0, 1e7),
    ):
        if not per:
            continue
        if len(per) != n:
            raise InputError(name, list(per), f"one value per span ({n} values)")
        for k, x in enumerate(per):
            v.positive(f"{name}[{k}]", x, unit=unit, minimum=lo, maximum=hi)
        if per[ref] != scalar:
            raise InputError(
                name,
                scalar,
                f"the value of the longest span, {per[ref]:g} {unit}",
                "scale a bridge with Bridge.scaled()",
            )
    if b.n_modes * n > MAX_GIRDER_MODES:
        raise InputError(
            "bridge.n_modes", b.n_modes, f"at most {MAX_GIRDER_MODES // n} per span for {n} spans"
        )
