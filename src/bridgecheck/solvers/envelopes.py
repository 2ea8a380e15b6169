"""Maxima per span and per pier: where they are taken and how they are reported.

A passage over a bridge of several spans is checked effect by effect and section by section
(EN 1991-2 6.4.6.5 [EN1991-2]: the dynamic enhancement φ′dyn of each effect with the static
value of the same train): the deflection and the deck acceleration along every span (not at
midspan only: on a continuous girder the maximum need not be there), the sagging moment in every
span and the hogging moment over every pier.

:func:`envelope_points` lays out the points: ``per_span`` equally spaced interior points of each
span (``x = e_k + j L_k / (per_span + 1)``, j = 1 … per_span; the default 9 includes midspan)
followed by the piers. A solver fills a :class:`RawEnvelope` (max |w|, max |a|, max and min M at
every point over the whole passage); :func:`span_and_pier_maxima` adds the exact static values
of the same train at the same points (:meth:`bridgecheck.model.bridge.Bridge.static_envelope`)
and returns the :class:`SpanMaxima` and :class:`PierMaxima` a :class:`~.base.Response` carries.

Governing values (the scalar fields a Response kept from version 0.1, :func:`governing`):
``max_displacement_m`` is the largest |w| of every span point, ``static_displacement_m`` the
largest static |w| of the same train over the same points (so ``daf`` is the envelope DAF of
the whole deck, independent of the speed's governing span; the DAF of each span is
``SpanMaxima.daf``), ``max_acceleration_m_s2`` the largest |a| of every span point;
``Response.info`` names the spans and the points (``governing_span``,
``governing_displacement_x_m``, ``static_governing_span``, ``governing_acceleration_span``,
``governing_acceleration_x_m``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train

__all__ = [
    "DEFAULT_POINTS_PER_SPAN",
    "EnvelopePoints",
    "PierMaxima",
    "RawEnvelope",
    "SpanMaxima",
    "envelope_points",
    "governing",
    "span_and_pier_maxima",
    "wants_envelopes",
]

Array = NDArray[np.float64]

#: Interior points per span where maxima are taken (odd: midspan is one of them).
DEFAULT_POINTS_PER_SPAN = 9


def wants_envelopes(bridge: Bridge, envelopes: bool | None) -> bool:
    """``SolverSettings.envelopes``: None → on for a bridge of several spans, off for one."""
    return (bridge.n_spans > 1) if envelopes is None else bool(envelopes)


@dataclass(frozen=True, eq=False)
class EnvelopePoints:
    """Where maxima are taken: span points first, then the piers.

    Attributes:
        x_m: (n,) every point.
        span: (n,) span (0-based) of each span point; −1 for a pier.
        pier: (n,) pier (0-based) of each pier point; −1 for a span point.
        supports_m: (N+1,) the support positions.
    """

    x_m: Array
    span: NDArray[np.int64]
    pier: NDArray[np.int64]
    supports_m: Array

    @property
    def n_spans(self) -> int:
        return int(self.supports_m.size - 1)

    @property
    def span_points(self) -> NDArray[np.int64]:
        return np.flatnonzero(self.span >= 0)

    @property
    def pier_points(self) -> NDArray[np.int64]:
        return np.flatnonzero(self.pier >= 0)


def envelope_points(
    bridge: Bridge, per_span: int = DEFAULT_POINTS_PER_SPAN, with_piers: bool | None = None
) -> EnvelopePoints:
    """``per_span`` interior points of every span, then the piers (module docstring).

    ``with_piers`` None → the piers of a continuous girder (a viaduct's supports carry no
    moment).
    """
    if not (isinstance(per_span, int) and 1 <= per_span <= 99):
        raise InputError("settings.envelope_points_per_span", per_span, "an integer in [1, 99]")
    edges = bridge.support_x_m
    u = np.arange(1, per_span + 1) / (per_span + 1)
    xs = [edges[k] + u * L for k, L in enumerate(bridge.spans)]
    span = np.repeat(np.arange(bridge.n_spans), per_span)
    piers = (
        bridge.pier_x_m
        if (with_piers if with_piers is not None else bridge.is_continuous)
        else np.zeros(0)
    )
    x = np.concatenate([*xs, piers]) if xs else piers
    return EnvelopePoints(
        x_m=np.asarray(x, dtype=float),
        span=np.concatenate([span, np.full(piers.size, -1)]).astype(np.int64),
        pier=np.concatenate([np.full(span.size, -1), np.arange(piers.size)]).astype(np.int64),
        supports_m=np.asarray(edges, dtype=float),
    )


@dataclass(frozen=True, eq=False)
class RawEnvelope:
    """What a solver measured at every :class:`EnvelopePoints` point over one passage.

    Attributes:
        max_abs_displacement_m, max_abs_acceleration_m_s2: (n,) max |w| and max |a|.
        max_moment_nm, min_moment_nm: (n,) largest and smallest bending moment (sagging
            positive); NaN where the solver forms no moments.
        time_of_max_displacement_s, time_of_max_acceleration_s: (n,) when.
    """

    max_abs_displacement_m: Array
    max_abs_acceleration_m_s2: Array
    max_moment_nm: Array
    min_moment_nm: Array
    time_of_max_displacement_s: Array
    time_of_max_acceleration_s: Array


@dataclass(frozen=True)
class SpanMaxima:
    """Maxima of one passage on one span, with the static values of the same train.

    Displacements downward positive, moments sagging positive; every "max" is over the whole
    passage (free vibration included) and over the span's points ``x_m``.

    Attributes:
        span: span number, 1 = the entry span.
        start_m, end_m: the span's supports.
        x_m: the points of the span where maxima are taken.
        max_displacement_m: max |w| over the points; ``x_of_max_displacement_m`` where.
        static_displacement_m: max static |w| of the same train over the same points.
        max_acceleration_m_s2: max |a| (modes up to the cut-off); ``x_of_max_acceleration_m``.
        max_sagging_moment_nm: max M over the points (NaN when not formed);
            ``static_sagging_moment_nm`` its static value over the same points.
        point_*: the same per point (arrays aligned with ``x_m``).
    """

    span: int
    start_m: float
    end_m: float
    x_m: tuple[float, ...]
    max_displacement_m: float
    x_of_max_displacement_m: float
    time_of_max_displacement_s: float
    static_displacement_m: float
    max_acceleration_m_s2: float
    x_of_max_acceleration_m: float
    time_of_max_acceleration_s: float
    max_sagging_moment_nm: float
    static_sagging_moment_nm: float
    point_max_displacement_m: tuple[float, ...]
    point_static_displacement_m: tuple[float, ...]
    point_max_acceleration_m_s2: tuple[float, ...]
    point_max_sagging_moment_nm: tuple[float, ...]
    point_static_sagging_moment_nm: tuple[float, ...]

    @property
    def daf(self) -> float:
        """Deflection DAF of the span: max dynamic / max static |w| over its points."""
        return self.max_displacement_m / self.static_displacement_m

    @property
    def moment_daf(self) -> float:
        """Sagging-moment DAF of the span (max dynamic / max static sagging moment)."""
        return self.max_sagging_moment_nm / self.static_sagging_moment_nm


@dataclass(frozen=True)
class PierMaxima:
    """Hogging moment over one pier (magnitudes, N·m), with the static value of the train.

    Attributes:
        pier: pier number, 1 = between spans 1 and 2.
        x_m: its position.
        max_hogging_moment_nm: max of −M over the passage.
        static_hogging_moment_nm: max static hogging of the same train.
    """

    pier: int
    x_m: float
    max_hogging_moment_nm: float
    static_hogging_moment_nm: float

    @property
    def daf(self) -> float:
        """Hogging-moment DAF (can be below 1 on continuous decks)."""
        return self.max_hogging_moment_nm / self.static_hogging_moment_nm


def _tup(a: Array) -> tuple[float, ...]:
    return tuple(float(x) for x in a)


def span_and_pier_maxima(
    bridge: Bridge, train: Train, points: EnvelopePoints, raw: RawEnvelope
) -> tuple[tuple[SpanMaxima, ...], tuple[PierMaxima, ...]]:
    """Per-span and per-pier maxima with the exact static values of ``train`` (module
    docstring)."""
    static = bridge.static_envelope(train, points.x_m)
    spans = []
    for k in range(points.n_spans):
        idx = np.flatnonzero(points.span == k)
        if idx.size == 0:
            continue
        w, a = raw.max_abs_displacement_m[idx], raw.max_abs_acceleration_m_s2[idx]
        m = raw.max_moment_nm[idx]
        iw, ia = int(np.argmax(w)), int(np.argmax(a))
        sw, sm = static.deflection_m[idx], static.sagging_nm[idx]
        spans.append(
            SpanMaxima(
                span=k + 1,
                start_m=float(points.supports_m[k]),
                end_m=float(points.supports_m[k + 1]),
                x_m=_tup(points.x_m[idx]),
                max_displacement_m=float(w[iw]),
                x_of_max_displacement_m=float(points.x_m[idx][iw]),
                time_of_max_displacement_s=float(raw.time_of_max_displacement_s[idx][iw]),
                static_displacement_m=float(sw.max()),
                max_acceleration_m_s2=float(a[ia]),
                x_of_max_acceleration_m=float(points.x_m[idx][ia]),
                time_of_max_acceleration_s=float(raw.time_of_max_acceleration_s[idx][ia]),
                max_sagging_moment_nm=float(np.max(m)) if np.all(np.isfinite(m)) else math.nan,
                static_sagging_moment_nm=float(sm.max()),
                point_max_displacement_m=_tup(w),
                point_static_displacement_m=_tup(sw),
                point_max_acceleration_m_s2=_tup(a),
                point_max_sagging_moment_nm=_tup(m),
                point_static_sagging_moment_nm=_tup(sm),
            )
        )
    piers = []
    for j in points.pier_points:
        hog = -float(raw.min_moment_nm[j])
        piers.append(
            PierMaxima(
                pier=int(points.pier[j]) + 1,
                x_m=float(points.x_m[j]),
                max_hogging_moment_nm=hog if math.isfinite(hog) else math.nan,
                static_hogging_moment_nm=float(static.hogging_nm[j]),
            )
        )
    return tuple(spans), tuple(piers)


@dataclass(frozen=True)
class Governing:
    """The governing scalar values of a passage (module docstring)."""

    max_displacement_m: float
    time_of_max_displacement_s: float
    static_displacement_m: float
    max_acceleration_m_s2: float
    time_of_max_acceleration_s: float
    info: dict[str, object]


def governing(spans: tuple[SpanMaxima, ...]) -> Governing:
    """The span of the largest deflection (with its static value) and the largest
    acceleration of every span."""
    d = max(spans, key=lambda s: s.max_displacement_m)
    a = max(spans, key=lambda s: s.max_acceleration_m_s2)
    st = max(spans, key=lambda s: s.static_displacement_m)
    return Governing(
        max_displacement_m=d.max_displacement_m,
        time_of_max_displacement_s=d.time_of_max_displacement_s,
        static_displacement_m=st.static_displacement_m,
        max_acceleration_m_s2=a.max_acceleration_m_s2,
        time_of_max_acceleration_s=a.time_of_max_acceleration_s,
        info={
            "governing_span": d.span,
            "governing_displacement_x_m": d.x_of_max_displacement_m,
            "governing_acceleration_span": a.span,
            "governing_acceleration_x_m": a.x_of_max_acceleration_m,
            "static_governing_span": st.span,
            "maxima": "over every span point (bridgecheck.solvers.envelopes)",
        },
    )
