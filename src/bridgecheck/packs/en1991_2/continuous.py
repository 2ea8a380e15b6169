"""EN 1991-2 on bridges of several spans: the determinant length and LM71 on a continuous girder.

- :func:`determinant_length` — LΦ (EN 1991-2 6.4.5.2, Table 6.2 [EN1991-2]): one simple span
  or a deck of a viaduct, its span (case 5.1); a continuous deck of n spans,
  ``LΦ = k_n·L_m`` with L_m the mean span and k_n from ``[determinant_length]`` (1.2, 1.3, 1.4,
  1.5 for 2, 3, 4, ≥ 5 spans; case 5.2), and at least the longest span. A viaduct of unequal
  simple spans takes its shortest span (the largest Φ).
- :func:`lm71_girder_effects` — the classified LM71 (6.3.2) on the whole girder at every
  section checked: the four axles placed where they are most unfavourable and the distributed
  load on the parts of the influence line of the same sign (6.3.2(3): applied to the
  unfavourable parts only), for the deflection and sagging moment of every span and the hogging
  moment of every pier. Exact influence lines (three-moment equation); the distributed load is
  integrated on a 5 cm grid of the positive part of the influence line (midpoint rule, ≤ 1e-4 of
  the effect for spans ≥ 10 m) and the axle group is scanned in 5 cm steps.

One simple span keeps :func:`bridgecheck.packs.en1991_2.formulas.lm71_effects_from` (today's
numbers); :func:`lm71_girder_effects` is for several spans.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bridgecheck.model.bridge import Bridge
from bridgecheck.packs.en1991_2._keys import keys

if TYPE_CHECKING:
    from bridgecheck.model.train import Train
    from bridgecheck.rules.context import Params

__all__ = [
    "DETERMINANT_LENGTH_KEYS",
    "GirderLM71",
    "MomentEffect",
    "determinant_length",
    "kind_of",
    "lm71_girder_effects",
    "moment_effects",
    "section_points",
]

#: Data keys read by :func:`determinant_length` (Table 6.2 case 5.2).
DETERMINANT_LENGTH_KEYS = keys(
    "determinant_length", "two_spans", "three_spans", "four_spans", "five_or_more_spans"
)
_K_KEY = {2: "two_spans", 3: "three_spans", 4: "four_spans"}
_STEP_M = 0.05
#: Sections per span (as the solvers' envelopes: midspan included).
POINTS_PER_SPAN = 9


def kind_of(bridge: Bridge) -> str:
    """``"simple span"``, ``"continuous girder"`` or ``"viaduct of simple spans"``."""
    if bridge.is_single_span:
        return "simple span"
    return "continuous girder" if bridge.is_continuous else "viaduct of simple spans"


def determinant_length(p: Params, bridge: Bridge) -> tuple[float, str]:
    """(LΦ [m], how it was found) — module docstring (EN 1991-2 Table 6.2 cases 5.1, 5.2)."""
    spans = np.asarray(bridge.spans, dtype=float)
    if bridge.is_single_span:
        return float(spans[0]), "LΦ = L (Table 6.2 case 5.1)"
    if not bridge.is_continuous:
        return float(spans.min()), (
            f"LΦ = the shortest deck's span {spans.min():g} m (independent simple spans, "
            "Table 6.2 case 5.1)"
        )
    n = spans.size
    name = _K_KEY.get(n, "five_or_more_spans")
    k = p.value(f"determinant_length.{name}")
    lm = float(spans.mean())
    l_phi = max(k * lm, float(spans.max()))
    return l_phi, (
        f"LΦ = max({k:g} × L_m, L_max) = max({k:g} × {lm:.4g}, {spans.max():g}) = {l_phi:.4g} m "
        f"({n} continuous spans, Table 6.2 case 5.2)"
    )


@dataclass(frozen=True)
class GirderLM71:
    """Classified LM71 effects on a girder of several spans (magnitudes, α included).

    Attributes:
        span_deflection_m: (N,) max downward deflection over each span's points.
        span_sagging_nm: (N,) max sagging moment over each span's points.
        pier_hogging_nm: (N−1,) max hogging moment over each pier (empty for a viaduct).
        alpha: the classification factor applied.
    """

    span_deflection_m: NDArray[np.float64]
    span_sagging_nm: NDArray[np.float64]
    pier_hogging_nm: NDArray[np.float64]
    alpha: float


def _lm71_max(
    il: NDArray[np.float64],
    axles: NDArray[np.float64],
    grid: NDArray[np.float64],
    starts: NDArray[np.float64],
    n_axles: int,
    spacing: float,
    q: float,
    gap: float,
) -> float:
    """Max over axle-group positions of the axles' effect ``axles`` (one per start, exact)
    + the distributed load on the positive part of the influence line ``il`` sampled on
    ``grid`` (5 cm midpoints), outside the axle group and its clear gaps."""
    pos_part = np.maximum(il, 0.0) * _STEP_M
    cum = np.concatenate([[0.0], np.cumsum(pos_part)])
    lo = starts - gap
    hi = starts + (n_axles - 1) * spacing + gap
    i_lo = np.clip(np.searchsorted(grid, lo), 0, grid.size)
    i_hi = np.clip(np.searchsorted(grid, hi), 0, grid.size)
    udl = q * (cum[-1] - (cum[i_hi] - cum[i_lo]))
    return float(np.max(axles + udl))


def section_points(
    bridge: Bridge, per_span: int = POINTS_PER_SPAN
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """``per_span`` equally spaced interior points of every span (the points where the solvers
    take their maxima) and the span (0-based) of each."""
    u = np.arange(1, per_span + 1) / (per_span + 1)
    edges = bridge.support_x_m
    x = np.concatenate([edges[k] + u * L for k, L in enumerate(bridge.spans)])
    return x, np.repeat(np.arange(bridge.n_spans), per_span)


def lm71_girder_effects(p: Params, bridge: Bridge) -> GirderLM71:
    """Classified LM71 at every span point and pier of ``bridge`` (module docstring; the
    LM71 keys of :data:`bridgecheck.packs.en1991_2.formulas.LM71_KEYS`)."""
    axle = p.value("lm71.axle_load")
    n_ax = int(p.value("lm71.axle_count"))
    spacing = p.value("lm71.axle_spacing")
    q = p.value("lm71.distributed_load")
    gap = p.value("lm71.clear_gap")
    alpha = p.value("lm71.alpha")
    st = bridge.statics
    length = bridge.length_m
    grid = np.asarray((np.arange(int(np.ceil(length / _STEP_M))) + 0.5) * _STEP_M, dtype=float)
    grid = grid[grid < length]
    group = (n_ax - 1) * spacing
    starts = np.asarray(np.arange(-group, length + _STEP_M, _STEP_M), dtype=float)
    x, span_of = section_points(bridge)
    piers = bridge.pier_x_m if bridge.is_continuous else np.zeros(0)
    xm = np.concatenate([x, piers])
    pos = (starts[:, None] + spacing * np.arange(n_ax)).ravel()
    ax_d = axle * st.influence_deflection(x, pos).reshape(starts.size, n_ax, -1).sum(axis=1)
    ax_m = axle * st.influence_moment(xm, pos).reshape(starts.size, n_ax, -1).sum(axis=1)
    defl = st.influence_deflection(x, grid)  # (n_grid, n_x)
    mom = st.influence_moment(xm, grid)
    n = bridge.n_spans
    span_d, span_m = np.zeros(n), np.zeros(n)
    args = (grid, starts, n_ax, spacing, q, gap)
    for j, k in enumerate(span_of):
        span_d[k] = max(span_d[k], _lm71_max(defl[:, j], ax_d[:, j], *args))
        span_m[k] = max(span_m[k], _lm71_max(mom[:, j], ax_m[:, j], *args))
    hog = np.array([_lm71_max(-mom[:, j], -ax_m[:, j], *args) for j in range(x.size, xm.size)])
    return GirderLM71(
        span_deflection_m=alpha * span_d,
        span_sagging_nm=alpha * span_m,
        pier_hogging_nm=alpha * hog,
        alpha=alpha,
    )


@dataclass(frozen=True)
class MomentEffect:
    """One moment effect of a bridge of several spans checked by EN 1991-2 6.4.6.5 / Annex C.

    Attributes:
        label: e.g. ``"span 2 sagging"``, ``"pier 1 hogging"``.
        daf_column: the design-table column of its dynamic coefficient (``span_k_moment_daf``,
            ``pier_k_daf``); ``daf`` when the table has no such column.
        lm71_nm: classified LM71 effect (α included) [N·m].
        x_m: the sections (the span's points, or the pier).
        hogging: True for a pier.
    """

    label: str
    daf_column: str
    lm71_nm: float
    x_m: tuple[float, ...]
    hogging: bool

    def static_nm(self, bridge: Bridge, train: Train) -> float:
        """Max static effect of ``train`` over the sections (exact statics) [N·m]."""
        env = bridge.static_envelope(train, self.x_m)
        vals = env.hogging_nm if self.hogging else env.sagging_nm
        return float(np.max(vals))


def moment_effects(p: Params, bridge: Bridge) -> list[MomentEffect]:
    """The sagging moment of every span and the hogging moment over every pier, with their
    LM71 values (:func:`lm71_girder_effects`)."""
    lm = lm71_girder_effects(p, bridge)
    x, span_of = section_points(bridge)
    out = [
        MomentEffect(
            f"span {k + 1} sagging",
            f"span_{k + 1}_moment_daf",
            float(lm.span_sagging_nm[k]),
            tuple(float(v) for v in x[span_of == k]),
            False,
        )
        for k in range(bridge.n_spans)
    ]
    if bridge.is_continuous:
        out += [
            MomentEffect(
                f"pier {i + 1} hogging",
                f"pier_{i + 1}_daf",
                float(lm.pier_hogging_nm[i]),
                (float(xp),),
                True,
            )
            for i, xp in enumerate(bridge.pier_x_m)
        ]
    return out
