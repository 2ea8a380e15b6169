"""Figures of a bridge of several spans, drawn like every report figure
(:mod:`bridgecheck.reporting.figures`: matplotlib object API → sanitised SVG).

- :func:`girder_figure` — the girder: spans with their lengths, the supports (pinned: a
  triangle; the piers of a continuous girder filled, the joints of a viaduct open), the points
  where the deck maxima are taken (dots) and the piers where the hogging moment is checked.
- :func:`mode_shapes_figure` — the lowest mode shapes along the girder (each scaled to a peak
  of 1), with their frequencies; the significant modes (the ones whose resonance speeds count)
  drawn bold.
- :func:`envelope_figure` — the deflection and deck-acceleration maxima at every span point
  along the girder, one line per time history (each train at its governing speed);
- :func:`span_count_figure` — the car-body maximum of a viaduct against the number of spans it
  crosses (its convergence), with the viaduct's own count marked.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import numpy as np

from bridgecheck.reporting.figures import (
    _PALETTE,
    _RC,
    _mpl_text,
    _new_figure,
    _style_axes,
    _to_svg,
)

__all__ = ["envelope_figure", "girder_figure", "mode_shapes_figure", "span_count_figure"]


def girder_figure(
    supports_m: Sequence[float],
    continuous: bool,
    points_m: Sequence[float],
    piers_m: Sequence[float],
) -> str:
    """The girder with its supports, span lengths and check points (module docstring)."""
    edges = np.asarray(supports_m, dtype=float)
    total = float(edges[-1] - edges[0])
    with matplotlib.rc_context(_RC):
        fig = _new_figure(1.5)
        ax = fig.add_subplot(1, 1, 1)
        h = 0.05 * total
        ax.plot([edges[0], edges[-1]], [0.0, 0.0], color="#1f4e79", lw=3.0, solid_capstyle="butt")
        for i, x in enumerate(edges):
            inner = 0 < i < edges.size - 1
            filled = continuous or not inner
            ax.fill(
                [x - 0.35 * h, x + 0.35 * h, x],
                [-0.7 * h, -0.7 * h, -0.05 * h],
                facecolor="#404040" if filled else "white",
                edgecolor="#404040",
                lw=0.8,
            )
            if inner and not continuous:
                ax.plot([x, x], [-0.1 * h, 0.1 * h], color="white", lw=2.0)
        for k in range(edges.size - 1):
            mid = 0.5 * (edges[k] + edges[k + 1])
            ax.annotate(
                _mpl_text(f"span {k + 1}: {edges[k + 1] - edges[k]:g} m"),
                (mid, 0.45 * h),
                ha="center",
                va="bottom",
                fontsize=6.5,
            )
        ax.plot(
            points_m, np.zeros(len(points_m)), "o", ms=2.5, color="#c55a11", label="span points"
        )
        if len(piers_m):
            ax.plot(
                piers_m, np.full(len(piers_m), 0.25 * h), "v", ms=4, color="#a50021", label="piers"
            )
        ax.set_xlim(edges[0] - 0.03 * total, edges[-1] + 0.03 * total)
        ax.set_ylim(-1.2 * h, 1.5 * h)
        ax.set_aspect("auto")
        ax.set_yticks([])
        ax.set_xlabel("x from the entry support [m]")
        for side in ("left", "top", "right"):
            ax.spines[side].set_visible(False)
        ax.legend(loc="upper right", frameon=False, ncol=2, fontsize=6.0)
        return _to_svg(fig, "girder, supports and check points")


def mode_shapes_figure(
    x_m: Sequence[float],
    shapes: Sequence[Sequence[float]],
    frequencies_hz: Sequence[float],
    significant: Sequence[bool],
    supports_m: Sequence[float],
) -> str:
    """The mode shapes ``shapes[n]`` (each scaled to a peak of 1) along ``x_m``."""
    with matplotlib.rc_context(_RC):
        fig = _new_figure(2.4)
        ax = fig.add_subplot(1, 1, 1)
        for n, (phi, f, sig) in enumerate(zip(shapes, frequencies_hz, significant, strict=True)):
            y = np.asarray(phi, dtype=float)
            peak = float(np.max(np.abs(y))) or 1.0
            ax.plot(
                x_m,
                y / peak,
                color=_PALETTE[n % len(_PALETTE)],
                lw=1.6 if sig else 0.8,
                ls="-" if sig else "--",
                label=_mpl_text(f"mode {n + 1}: {f:.3f} Hz" + (" (significant)" if sig else "")),
            )
        for x in supports_m:
            ax.axvline(float(x), color="#808080", lw=0.5)
        ax.axhline(0.0, color="#404040", lw=0.5)
        ax.set_xlabel("x from the entry support [m]")
        ax.set_ylabel("mode shape (peak 1) [–]")
        _style_axes(ax)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
        return _to_svg(fig, "mode shapes")


def span_count_figure(
    n_spans: Sequence[int], body_ms2: Sequence[float], own_count: int, label: str
) -> str:
    """Car-body maximum against the number of spans crossed (module docstring)."""
    with matplotlib.rc_context(_RC):
        fig = _new_figure(2.2)
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(n_spans, body_ms2, "o-", color="#1f4e79", lw=1.2, ms=3.5, label=_mpl_text(label))
        ax.axvline(own_count, color="#c55a11", ls="--", lw=0.9, label="spans of this viaduct")
        ax.set_xlabel("number of spans crossed [–]")
        ax.set_ylabel("max car-body acceleration [m/s²]")
        ax.set_ylim(bottom=0.0)
        _style_axes(ax)
        ax.legend(loc="lower right", frameon=False)
        return _to_svg(fig, "car-body acceleration against the number of spans")


def envelope_figure(
    curves: Sequence[tuple[str, Sequence[float], Sequence[float], Sequence[float]]],
    supports_m: Sequence[float],
) -> str:
    """Deflection and deck-acceleration envelopes along the girder: per curve (label, x [m],
    max |w| [mm], max |a| [m/s²]) at the span points, one panel each."""
    with matplotlib.rc_context(_RC):
        fig = _new_figure(3.6)
        top, bottom = fig.subplots(2, 1, sharex=True)
        for n, (label, x, w, a) in enumerate(curves):
            style = dict(color=_PALETTE[n % len(_PALETTE)], lw=1.0, marker="o", ms=2.0)
            top.plot(x, w, label=_mpl_text(label), **style)
            bottom.plot(x, a, **style)
        for ax in (top, bottom):
            for s in supports_m:
                ax.axvline(float(s), color="#808080", lw=0.5)
            _style_axes(ax)
        top.set_ylabel("max deflection [mm]")
        bottom.set_ylabel("max deck acc. [m/s²]")
        bottom.set_xlabel("x from the entry support [m]")
        top.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, fontsize=6.0)
        return _to_svg(fig, "deflection and deck-acceleration envelopes along the girder")
