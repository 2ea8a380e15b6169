"""Vehicles on viaducts of simple spans: the car-body response against the number of spans.

The decks of a viaduct of simple spans are structurally independent, so each deck's response is
the single-span response (a moving-force analysis of one span is exact for the deck checks). The
vehicle is different: repeated span deflections excite its suspension (at v = f_v·L/i:
H. Xia, N. Zhang and W. W. Guo on the resonance conditions of train–bridge systems, J. Sound
Vib. 297, 2006), so the car-body acceleration builds up over the spans
and comfort checks need the train run over enough of them. :func:`body_acceleration_against_spans`
runs the train over 1, 2, … spans in a row (the vehicle state carried from deck to deck by the
time-stepping core) and reports the car-body maximum for each count, so that its convergence is
visible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import MAX_SPANS, Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import SolverSettings

__all__ = ["SpanCountStudy", "body_acceleration_against_spans"]

#: Models with a car body.
BODY_MODELS = ("sprung_mass", "vbi")


@dataclass(frozen=True)
class SpanCountStudy:
    """Maxima of one train at one speed over viaducts of 1, 2, … spans.

    Attributes:
        n_spans: the span counts run.
        max_body_acceleration_m_s2: per count, the largest car-body acceleration of any car.
        max_deck_displacement_m, max_deck_acceleration_m_s2: per count, the largest deck
            response of any span (equal to the single-span value: independent decks).
        speed_m_s, model, train: what was run.
    """

    n_spans: tuple[int, ...]
    max_body_acceleration_m_s2: tuple[float, ...]
    max_deck_displacement_m: tuple[float, ...]
    max_deck_acceleration_m_s2: tuple[float, ...]
    speed_m_s: float
    model: str
    train: str

    @property
    def last_change(self) -> float:
        """Relative change of the car-body maximum between the last two counts."""
        a = self.max_body_acceleration_m_s2
        return abs(a[-1] - a[-2]) / a[-1] if len(a) > 1 and a[-1] > 0 else float("nan")


def body_acceleration_against_spans(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    model: str = "sprung_mass",
    counts: Sequence[int] = (1, 2, 4, 8, 16),
    settings: SolverSettings | None = None,
) -> SpanCountStudy:
    """Run ``train`` over viaducts of ``counts`` spans (the spans of ``bridge`` repeated in
    order: a single span gives identical decks) and collect the car-body maxima."""
    from bridgecheck.solvers import solve

    model = v.string("model", model, choices=BODY_MODELS)
    ns = [v.integer(f"counts[{i}]", c, 1, MAX_SPANS) for i, c in enumerate(counts)]
    if not ns:
        raise InputError("counts", list(counts), "one or more span counts in [1, 30]")
    st = SolverSettings() if settings is None else settings
    st = replace(st, keep_histories=False, envelopes=False)
    body, disp, acc = [], [], []
    for k in ns:
        deck = _viaduct(bridge, k)
        r = solve(deck, train, speed_m_s, model, st)
        body.append(float(np.max(np.asarray(r.info["max_body_acceleration_m_s2"]))))
        disp.append(r.max_displacement_m)
        acc.append(r.max_acceleration_m_s2)
    return SpanCountStudy(
        n_spans=tuple(ns),
        max_body_acceleration_m_s2=tuple(body),
        max_deck_displacement_m=tuple(disp),
        max_deck_acceleration_m_s2=tuple(acc),
        speed_m_s=float(speed_m_s),
        model=model,
        train=train.name,
    )


def _viaduct(bridge: Bridge, n: int) -> Bridge:
    """``n`` simple spans: the spans (and per-span data) of ``bridge`` repeated in order."""
    spans = [bridge.spans[i % bridge.n_spans] for i in range(n)]
    ei = [float(bridge.ei_per_span_nm2[i % bridge.n_spans]) for i in range(n)]
    mass = [float(bridge.mass_per_span_kg_per_m[i % bridge.n_spans]) for i in range(n)]
    if n == 1:
        return bridge.decks()[0]
    return Bridge.from_parameters(
        spans_m=spans,
        EI_Nm2=ei,
        mass_kg_per_m=mass,
        damping_ratio=bridge.damping_ratio,
        track=bridge.track,
        n_modes=bridge.n_modes,
        name=f"{bridge.name} ({n} simple spans)",
        continuity="simple",
    )
