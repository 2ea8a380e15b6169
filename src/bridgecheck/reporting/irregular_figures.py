"""Figures of the irregular-track VBI, drawn like every report figure
(:mod:`bridgecheck.reporting.figures`: matplotlib object API → sanitised SVG).

- :func:`rail_figure` — the rail of sample 0 (or the measured profile) along the track, with
  the entry and exit supports marked;
- :func:`statistics_figure` — per vehicle quantity (car-body acceleration b_v, Sperling Wz,
  ΔP/P) against speed: on the bridge the mean of the per-passage maxima with a band of ± one
  standard deviation and the min–max range over the samples, the same mean on plain track, and
  the limits of every result of that quantity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from bridgecheck.reporting.figures import (
    _PALETTE,
    LimitLine,
    _draw_limits,
    _legend_right,
    _mpl_text,
    _new_figure,
    _style_axes,
    _to_svg,
)

__all__ = ["Panel", "Series", "rail_figure", "statistics_figure"]

_TRACK_COLOUR = "#7f7f7f"


@dataclass(frozen=True)
class Series:
    """One train's statistics of one quantity against speed (arrays over its speeds)."""

    train: str
    speeds_kmh: ArrayLike
    mean: ArrayLike
    std: ArrayLike
    low: ArrayLike
    high: ArrayLike
    track_mean: ArrayLike | None = None


@dataclass(frozen=True)
class Panel:
    """One quantity: axis label, its series per train and the limit lines."""

    label: str
    series: Sequence[Series]
    limits: Sequence[LimitLine] = ()


def rail_figure(x_m: ArrayLike, elevation_mm: ArrayLike, deck_m: float, title: str) -> str:
    """SVG of the rail elevation [mm] along x [m] (0 = entry support), the deck shaded."""
    fig = _new_figure(1.9)
    ax = fig.add_subplot(1, 1, 1)
    ax.axvspan(0.0, deck_m, color="#e8eef5", lw=0, label="bridge deck")
    ax.plot(np.asarray(x_m), np.asarray(elevation_mm), color=_PALETTE[0], lw=0.5, label="rail")
    ax.set_xlabel("x [m] (0 = entry support)")
    ax.set_ylabel("r [mm] (up +)")
    ax.set_xlim(float(np.min(x_m)), float(np.max(x_m)))
    _style_axes(ax)
    _legend_right(ax)
    return _to_svg(fig, title)


def _draw_series(ax: Any, k: int, s: Series, many: bool) -> None:
    v = np.asarray(s.speeds_kmh, dtype=float)
    idx = np.argsort(v)
    v = v[idx]
    mean = np.asarray(s.mean, dtype=float)[idx]
    std = np.nan_to_num(np.asarray(s.std, dtype=float)[idx])
    colour = _PALETTE[k % len(_PALETTE)]
    name = "" if not many else f"{s.train}: "
    ax.fill_between(
        v,
        np.asarray(s.low, dtype=float)[idx],
        np.asarray(s.high, dtype=float)[idx],
        color=colour,
        alpha=0.12,
        lw=0,
        label=_mpl_text(f"{name}min–max of the samples"),
    )
    ax.fill_between(
        v, mean - std, mean + std, color=colour, alpha=0.25, lw=0, label=_mpl_text(f"{name}± 1 σ")
    )
    ax.plot(
        v, mean, color=colour, lw=1.2, marker="o", ms=2.5, label=_mpl_text(f"{name}bridge: mean")
    )
    if s.track_mean is not None:
        ax.plot(
            v,
            np.asarray(s.track_mean, dtype=float)[idx],
            color=_TRACK_COLOUR if not many else colour,
            lw=0.9,
            ls="--",
            marker="s",
            ms=2.0,
            label=_mpl_text(f"{name}plain track: mean"),
        )


def statistics_figure(panels: Sequence[Panel], title: str) -> str:
    """SVG with one row per quantity (module docstring)."""
    fig = _new_figure(1.75 * len(panels) + 0.3)
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        many = len(panel.series) > 1
        for k, s in enumerate(panel.series):
            _draw_series(ax, k, s, many)
        _draw_limits(ax, panel.limits)
        ax.set_ylabel(_mpl_text(panel.label))
        ax.set_ylim(bottom=0.0)
        _style_axes(ax)
        _legend_right(ax)
    axes[-1].set_xlabel("speed [km/h]")
    return _to_svg(fig, title)
