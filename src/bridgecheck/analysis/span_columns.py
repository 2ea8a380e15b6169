"""Per-span and per-pier columns of a sweep on a bridge of several spans.

A passage over a continuous girder or a viaduct is checked effect by effect and section by
section (EN 1991-2 6.4.6.5 [EN1991-2]: φ′dyn of each effect with the static value of the same
train). The solvers give the maxima of every span and pier
(:class:`~bridgecheck.solvers.envelopes.SpanMaxima`,
:class:`~bridgecheck.solvers.envelopes.PierMaxima`); this module turns them into sweep
columns, one row per speed, numbered from the entry support (span 1, pier 1 = between spans 1
and 2):

- ``span_k_max_displacement_mm``, ``span_k_static_displacement_mm``, ``span_k_daf`` (deflection
  DAF of the span: max dynamic / max static |w| over its points), ``span_k_max_acceleration_ms2``;
- ``span_k_max_sagging_moment_knm``, ``span_k_static_sagging_moment_knm``, ``span_k_moment_daf``;
- ``pier_k_max_moment_knm`` (hogging magnitude), ``pier_k_static_moment_knm``, ``pier_k_daf``.

Today's columns (``max_displacement_mm``, ``daf``, ``max_acceleration_ms2``) stay as the
governing values: the largest displacement and acceleration of every span point, and the
envelope DAF (largest dynamic over largest static |w|, which is never above the largest
``span_k_daf``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bridgecheck.solvers.envelopes import PierMaxima, SpanMaxima

__all__ = [
    "CORRECTED_SPAN_COLUMN",
    "PIER_COLUMN",
    "SPAN_COLUMN",
    "corrected_columns",
    "pier_numbers",
    "span_columns",
    "span_numbers",
]

#: ``span_<k>_<quantity>``, ``pier_<k>_<quantity>``.
SPAN_COLUMN = re.compile(r"^span_(\d+)_(\w+)$")
PIER_COLUMN = re.compile(r"^pier_(\d+)_(\w+)$")
#: Columns derived from the dynamic coefficient, multiplied by the corrected model's factor
#: (like ``daf`` and ``max_displacement_mm``); static values and accelerations are not.
CORRECTED_SPAN_COLUMN = re.compile(
    r"^(span_\d+_(daf|max_displacement_mm|max_sagging_moment_knm|moment_daf)"
    r"|pier_\d+_(daf|max_moment_knm))$"
)


def _span_row(s: SpanMaxima) -> dict[str, float]:
    k = s.span
    return {
        f"span_{k}_max_displacement_mm": s.max_displacement_m * 1e3,
        f"span_{k}_static_displacement_mm": s.static_displacement_m * 1e3,
        f"span_{k}_daf": s.daf,
        f"span_{k}_max_acceleration_ms2": s.max_acceleration_m_s2,
        f"span_{k}_max_sagging_moment_knm": s.max_sagging_moment_nm * 1e-3,
        f"span_{k}_static_sagging_moment_knm": s.static_sagging_moment_nm * 1e-3,
        f"span_{k}_moment_daf": s.moment_daf if s.static_sagging_moment_nm > 0 else np.nan,
    }


def _pier_row(p: PierMaxima) -> dict[str, float]:
    k = p.pier
    return {
        f"pier_{k}_max_moment_knm": p.max_hogging_moment_nm * 1e-3,
        f"pier_{k}_static_moment_knm": p.static_hogging_moment_nm * 1e-3,
        f"pier_{k}_daf": p.daf if p.static_hogging_moment_nm > 0 else np.nan,
    }


def span_columns(
    spans: Sequence[Sequence[SpanMaxima]], piers: Sequence[Sequence[PierMaxima]]
) -> dict[str, NDArray[np.float64]]:
    """Columns (name → one value per speed) from the per-speed maxima; empty when the solver
    gave none (one span without envelopes)."""
    rows: list[dict[str, float]] = []
    for sp, pr in zip(spans, piers, strict=True):
        row: dict[str, float] = {}
        for s in sp:
            row.update(_span_row(s))
        for p in pr:
            row.update(_pier_row(p))
        rows.append(row)
    if not rows or not rows[0]:
        return {}
    names = list(rows[0])
    return {n: np.array([r.get(n, np.nan) for r in rows], dtype=float) for n in names}


def span_numbers(columns: Sequence[str]) -> list[int]:
    """The span numbers present in sweep columns, ascending."""
    return sorted({int(m.group(1)) for c in columns if (m := SPAN_COLUMN.match(c))})


def pier_numbers(columns: Sequence[str]) -> list[int]:
    """The pier numbers present in sweep columns, ascending."""
    return sorted({int(m.group(1)) for c in columns if (m := PIER_COLUMN.match(c))})


def corrected_columns(columns: Sequence[str]) -> list[str]:
    """The per-span / per-pier columns the corrected model multiplies by its factor."""
    return [c for c in columns if CORRECTED_SPAN_COLUMN.match(c)]
