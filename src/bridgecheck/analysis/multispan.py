"""What the check pipeline does differently on a bridge of several spans.

- **Viaduct of identical simple spans** (``continuity = "simple"``, every span with the same
  length, EI and mass): the decks are structurally independent, so a moving-load analysis of one
  deck is exact for every deck (validation §9, viaducts); the deck checks run once, on
  :func:`deck_for_checks`. The VBI cross-check (and a VBI or sprung-mass analysis) still runs
  the train over every span in a row, carrying the vehicle state from deck to deck.
- **Resonance speeds from each significant mode**
  (:mod:`bridgecheck.analysis.significant_modes`): the corrected moving-load model takes its
  in-band factor near the first resonance of every significant mode, and the VBI cross-check is
  run near the resonances of every significant mode (:func:`cross_check_speeds`,
  :func:`compare`).

One span: :func:`deck_for_checks` is the bridge itself and the significant modes are mode 1
only, so the pipeline is today's.

On a viaduct of simple spans the check also runs :func:`span_count_study`: the car-body
maximum against the number of spans, so the report shows whether the vehicle response has
converged over the viaduct's spans.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from bridgecheck.analysis import cross_check as xc
from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.analysis.significant_modes import SignificantMode, significant_modes
from bridgecheck.model.bridge import MAX_SPANS, Bridge
from bridgecheck.model.decks import deck_for_checks, identical_decks
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.units import kmh_to_ms

if TYPE_CHECKING:
    from bridgecheck.solvers.viaduct import SpanCountStudy

__all__ = [
    "compare",
    "cross_check_speeds",
    "deck_for_checks",
    "identical_decks",
    "other_resonances_kmh",
    "resonance_frequencies_hz",
    "span_count_study",
    "study_counts",
]


def resonance_frequencies_hz(bridge: Bridge, cutoff_hz: float | None = None) -> list[float]:
    """Frequencies of the significant modes [Hz] (one span: [f1])."""
    return [m.frequency_hz for m in significant_modes(bridge, cutoff_hz)]


def other_resonances_kmh(
    train: Train, bridge: Bridge, cutoff_hz: float | None = None
) -> list[float]:
    """First resonance speeds f_n·L_V [km/h] of the significant modes above the first (empty
    for one span or a train without a characteristic length)."""
    lv = train.characteristic_length_m
    if lv is None:
        return []
    return [resonance_speed_kmh(f, lv, 1) for f in resonance_frequencies_hz(bridge, cutoff_hz)[1:]]


def cross_check_speeds(
    train: Train,
    frequencies_hz: list[float],
    range_kmh: tuple[float, float],
    settings: xc.CrossCheckSettings,
) -> NDArray[np.float64]:
    """VBI speeds near the resonances of every significant mode (the union of
    :func:`bridgecheck.analysis.cross_check.plan_speeds` per mode frequency)."""
    parts = [xc.plan_speeds(train, f, range_kmh, settings) for f in frequencies_hz]
    parts = [p for p in parts if p.size]
    if not parts:
        return np.array([], dtype=float)
    return np.unique(np.round(np.concatenate(parts), 6))


def _nearest_mode(speed_kmh: float, bands: dict[int, list[xc.Band]]) -> tuple[int, float]:
    best, key = math.inf, 0
    for k, bl in bands.items():
        for b in bl:
            r = abs(speed_kmh / b.v_res_kmh - 1.0)
            if r < best:
                best, key = r, k
    return key, best


def compare(
    train: Train,
    modes: tuple[SignificantMode, ...],
    model_rows: pd.DataFrame,
    vbi_rows: pd.DataFrame,
    settings: xc.CrossCheckSettings,
    range_kmh: tuple[float, float],
) -> pd.DataFrame:
    """The cross-check table of one train over every significant mode: each VBI speed is
    assigned to the nearest resonance of any mode and compared there
    (:func:`bridgecheck.analysis.cross_check.compare`); with several modes the note names the
    mode and its frequency."""
    if len(modes) <= 1:
        f = modes[0].frequency_hz if modes else float("nan")
        return xc.compare(train, f, model_rows, vbi_rows, settings, range_kmh)
    bands = {
        k: [b for b in xc.bands(train, m.frequency_hz, range_kmh, settings) if b.included]
        for k, m in enumerate(modes)
    }
    speeds = vbi_rows["speed_kmh"].to_numpy(dtype=float)
    owner = np.array([_nearest_mode(float(s), bands)[0] for s in speeds], dtype=int)
    parts = []
    for k, m in enumerate(modes):
        sub = vbi_rows[owner == k]
        if len(sub) == 0:
            continue
        tab = xc.compare(train, m.frequency_hz, model_rows, sub, settings, range_kmh)
        tab["note"] = f"mode {m.mode} (f = {m.frequency_hz:.3f} Hz, span {m.span})"
        parts.append(tab)
    if not parts:
        return pd.DataFrame(columns=list(xc.TABLE_COLUMNS))
    out = pd.concat(parts, ignore_index=True)
    return out.sort_values(["speed_kmh"], kind="stable").reset_index(drop=True)


#: Largest span count of the car-body convergence study beyond the viaduct's own.
_STUDY_FACTOR = 2


def study_counts(n_spans: int) -> tuple[int, ...]:
    """Span counts of the car-body study: 1 … N, then 2N (at most the 30 spans of one bridge),
    so the figure shows whether the viaduct's own count has converged."""
    top = min(MAX_SPANS, _STUDY_FACTOR * n_spans)
    return tuple(sorted({*range(1, n_spans + 1), top}))


def span_count_study(
    bridge: Bridge,
    trains: Sequence[Train],
    governing: pd.DataFrame,
    settings: SolverSettings,
    vbi_ran: bool,
) -> SpanCountStudy | None:
    """Car-body maximum against the number of spans of a viaduct of simple spans
    (:func:`bridgecheck.solvers.viaduct.body_acceleration_against_spans`): the train with the
    largest car-body acceleration at the speed where it occurred (VBI when the check ran it,
    else the sprung-mass model at the governing DAF speed of the first train with vehicle data).
    None for a continuous girder, one span, or no train with vehicle data."""
    from bridgecheck.solvers.viaduct import body_acceleration_against_spans

    if bridge.n_spans < 2 or bridge.continuity != "simple":
        return None
    by_name = {t.name: t for t in trains if t.has_vehicle_data}
    if not by_name or governing is None or len(governing) == 0:
        return None
    col = "max_body_acceleration_ms2"
    rows = governing[governing["train"].isin(list(by_name))]
    if len(rows) == 0:
        return None
    if vbi_ran and col in rows and rows[col].notna().any():
        row = rows.iloc[int(np.nanargmax(rows[col].to_numpy(dtype=float)))]
        speed_kmh, model = float(row[f"speed_at_{col}_kmh"]), "vbi"
    else:
        row = rows.iloc[0]
        speed_kmh, model = float(row["speed_at_max_daf_kmh"]), "sprung_mass"
    return body_acceleration_against_spans(
        bridge,
        by_name[str(row["train"])],
        float(kmh_to_ms(speed_kmh)),
        model,
        study_counts(bridge.n_spans),
        replace(settings, output_x_m=()),
    )
