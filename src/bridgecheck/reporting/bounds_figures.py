"""Figures of the mass, stiffness and damping bounds (EN 1991-2 6.4.6.3), drawn like every
report figure (:mod:`bridgecheck.reporting.figures`: matplotlib object API → sanitised SVG).

- :func:`cases_figure` — design DAF and deck acceleration against speed, one line per case and
  the envelope over every case, with the resonance speeds of every case (paper eq. (15)) as
  ticks on the speed axis and the deck-acceleration limits;
- :func:`tornado_figure` — per governing quantity, its maximum with each bounded input at its
  lower and at its upper bound (the others nominal), around the nominal value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import matplotlib
import numpy as np

from bridgecheck.reporting.figures import (
    _PALETTE,
    _RC,
    LimitLine,
    _draw_limits,
    _mpl_text,
    _new_figure,
    _speed_limits,
    _style_axes,
    _to_svg,
)

__all__ = ["CaseCurve", "cases_figure", "tornado_figure"]

#: Resonance orders marked on the speed axis (as on the DAF figures; all are tabled).
_MARKED_ORDERS = 4
_LOWER_COLOUR, _UPPER_COLOUR = "#2e75b6", "#c55a11"


@dataclass(frozen=True)
class CaseCurve:
    """One case on :func:`cases_figure`: its legend label, design values against speed (max
    over the trains) and its resonance speeds (order, V_res,i [km/h]) inside the checked range."""

    name: str
    speeds_kmh: Sequence[float]
    daf: Sequence[float]
    acceleration_ms2: Sequence[float]
    resonance_kmh: Sequence[tuple[int, float]] = ()


def _envelope(curves: Sequence[CaseCurve], attr: str) -> tuple[np.ndarray, np.ndarray]:
    env: dict[float, float] = {}
    for c in curves:
        for v, y in zip(c.speeds_kmh, getattr(c, attr), strict=True):
            env[float(v)] = max(env.get(float(v), -math.inf), float(y))
    speeds = np.array(sorted(env))
    return speeds, np.array([env[v] for v in speeds])


def _draw_cases(ax: Any, curves: Sequence[CaseCurve], attr: str) -> None:
    for k, c in enumerate(curves):
        v = np.asarray(c.speeds_kmh, dtype=float)
        y = np.asarray(getattr(c, attr), dtype=float)
        idx = np.argsort(v)
        ax.plot(
            v[idx],
            y[idx],
            color=_PALETTE[k % len(_PALETTE)],
            lw=0.7,
            alpha=0.9,
            label=_mpl_text(c.name),
        )
    sv, env = _envelope(curves, attr)
    ax.plot(sv, env, color="#111111", lw=1.6, label="envelope of the cases", zorder=4)


def _draw_resonance_ticks(ax: Any, curves: Sequence[CaseCurve], xlim: tuple[float, float]) -> None:
    """The resonance speeds of each case as ticks in a row of its own above the speed axis."""
    trans = ax.get_xaxis_transform()  # x in data, y in axes fraction
    n = max(len(curves), 1)
    for k, c in enumerate(curves):
        vs = [v for i, v in c.resonance_kmh if i <= _MARKED_ORDERS and xlim[0] <= v <= xlim[1]]
        if not vs:
            continue
        y = 0.02 + 0.1 * k / n
        ax.plot(
            vs,
            [y] * len(vs),
            transform=trans,
            ls="none",
            marker="|",
            ms=5,
            mew=1.0,
            color=_PALETTE[k % len(_PALETTE)],
            zorder=5,
        )


def cases_figure(curves: Sequence[CaseCurve], limits: Sequence[LimitLine] = ()) -> str:
    """Design DAF (top) and peak deck acceleration (bottom) against speed for every case of the
    bounds, with the envelope over the cases (bold), the resonance speeds V_res,1…4 of each case
    as ticks in its colour along the speed axis, and one line per deck-acceleration limit."""
    with matplotlib.rc_context(_RC):
        fig = _new_figure(4.3)
        axes = fig.subplots(2, 1, sharex=True, squeeze=True)
        all_v = np.concatenate([np.asarray(c.speeds_kmh, dtype=float) for c in curves])
        xlim = _speed_limits(all_v)
        _draw_cases(axes[0], curves, "daf")
        _draw_cases(axes[1], curves, "acceleration_ms2")
        _draw_limits(axes[1], limits)
        for ax in axes:
            ax.set_xlim(*xlim)
            _draw_resonance_ticks(ax, curves, xlim)
            _style_axes(ax)
        axes[1].set_ylim(bottom=0)
        axes[0].set_ylabel("design DAF [-]")
        axes[1].set_ylabel("deck acceleration [m/s²]")
        axes[1].set_xlabel("speed [km/h]")
        axes[0].set_title("Every case of the bounds and their envelope", loc="left")
        handles, labels = axes[0].get_legend_handles_labels()
        more, more_labels = axes[1].get_legend_handles_labels()
        extra = [(h, lab) for h, lab in zip(more, more_labels, strict=True) if lab not in labels]
        fig.legend(
            [*handles, *(h for h, _ in extra)],
            [*labels, *(lab for _, lab in extra)],
            loc="outside lower center",
            ncol=4,
            frameon=False,
        )
        return _to_svg(fig, "design DAF and deck acceleration of every case against speed")


def _tornado_panel(ax: Any, rows: Sequence[Mapping[str, Any]], title: str) -> None:
    """Bars from the nominal value to the value with each input at its lower / upper bound."""
    nominal = float(rows[0]["nominal"])
    labels = [str(r["label"]) for r in rows]
    ys = np.arange(len(rows))[::-1]
    for y, r in zip(ys, rows, strict=True):
        bars = [
            (level, colour, float(r[level]))
            for level, colour in (("lower", _LOWER_COLOUR), ("upper", _UPPER_COLOUR))
            if r.get(level) is not None and math.isfinite(float(r[level]))
        ]
        bars.sort(key=lambda b: -abs(b[2] - nominal))  # the longer first: both stay visible
        for level, colour, value in bars:
            ax.barh(
                y,
                value - nominal,
                left=nominal,
                height=0.55,
                color=colour,
                label=f"{level} bound",
            )
    ax.axvline(nominal, color="#111111", lw=0.8)
    ax.set_yticks(ys, [_mpl_text(x) for x in labels])
    ax.set_title(_mpl_text(title), loc="left", fontsize=7.5)
    _style_axes(ax)
    ax.grid(False, axis="y")


def tornado_figure(panels: Sequence[tuple[str, Sequence[Mapping[str, Any]]]]) -> str:
    """A sensitivity ("tornado") chart: one panel per governing quantity (title, rows); each row
    (``label``, ``nominal``, ``lower``, ``upper``; NaN where that case was not run) is a bar from
    the nominal maximum to the maximum with one input at its lower (blue) or upper (orange)
    bound, the others nominal."""
    with matplotlib.rc_context(_RC):
        n = len(panels)
        rows_max = max((len(r) for _, r in panels), default=1)
        fig = _new_figure(0.55 + 0.3 * rows_max * n)
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for ax, (title, rows) in zip(axes, panels, strict=True):
            if rows:
                _tornado_panel(ax, rows, title)
        unique: dict[str, Any] = {}
        for ax in axes:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                unique.setdefault(lab, h)
        if unique:
            labels = sorted(unique)  # "lower bound" before "upper bound"
            fig.legend(
                [unique[x] for x in labels],
                labels,
                loc="outside lower center",
                ncol=2,
                frameon=False,
            )
        return _to_svg(fig, "sensitivity of the governing quantities to each bounded input")
