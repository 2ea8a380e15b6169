"""Report figures: matplotlib (object API, Agg/SVG canvases, no pyplot state) → inline SVG markup.

Every function takes plain arrays / DataFrames and returns an SVG string that is safe to embed in
the report's HTML: matplotlib escapes text, glyphs are drawn as paths (``svg.fonttype = "path"``)
and :func:`sanitise_svg` refuses any element or link outside a small allow-list, so a train name
cannot smuggle markup or a fetchable URL into the page.

Figures:

- :func:`daf_figure` — dynamic coefficient against speed for one train, one line per model, the
  corrected moving-load envelope in bold, the resonance speeds of paper eq. (15) and the
  correction band [band_low, band_high]·V_res,1 marked, VBI cross-check points when they exist.
- :func:`acceleration_figure` — peak deck acceleration against speed with one limit line per
  deck-acceleration result (the caller finds them by quantity, for any rule pack).
- :func:`deviation_figure` — deviation rate (paper eq. (16)) against speed with the band of the
  paper's accuracy index.
- :func:`history_figure` — midspan displacement and acceleration against time at the governing
  speed, with the same limit lines (±).
- :func:`axle_figure` — axle loads against axle position (an axle diagram).
"""

from __future__ import annotations

import functools
import io
import itertools
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from bridgecheck.reporting import speed
from bridgecheck.reporting.decimate import COLUMNS_PER_INCH, decimate_minmax

__all__ = [
    "MODEL_LABELS",
    "acceleration_figure",
    "axle_figure",
    "daf_figure",
    "daf_grid_figure",
    "deviation_figure",
    "history_figure",
    "sanitise_svg",
]

#: Full text width of the A4 report (170 mm) in inches.
TEXT_WIDTH_IN = 170 / 25.4
#: Half width of the shaded band of the deviation figure: the paper's accuracy index (a deviation
#: rate within ±5 % is accurate enough, §3.2). Not yet a standards/ value.
DEVIATION_BAND = 0.05
#: Line styles of successive limit lines (one per result), so coinciding limits stay legible.
_LIMIT_STYLES = (
    dict(color="#c00000", ls="--"),
    dict(color="#7030a0", ls="-."),
    dict(color="#c55a11", ls=":"),
    dict(color="#00847e", ls=(0, (5, 2, 1, 2))),
)

#: A limit line: (value, legend label).
LimitLine = tuple[float, str]

MODEL_LABELS = {
    "corrected_moving_load": "corrected moving load",
    "moving_load": "moving load",
    "moving_mass": "moving mass",
    "sprung_mass": "sprung mass",
    "vbi": "VBI (10-DOF car)",
}
_MODEL_STYLE = {
    "moving_load": dict(color="#7f7f7f", lw=1.0, ls="-"),
    "moving_mass": dict(color="#1f77b4", lw=1.0, ls="--"),
    "sprung_mass": dict(color="#2ca02c", lw=1.0, ls="-."),
    "vbi": dict(color="#d62728", lw=1.2, ls="-"),
    "corrected_moving_load": dict(color="#111111", lw=1.8, ls="-"),
}
_MODEL_ORDER = ("moving_load", "moving_mass", "sprung_mass", "vbi", "corrected_moving_load")
_PALETTE = (
    "#1f4e79",
    "#c55a11",
    "#548235",
    "#7030a0",
    "#bf9000",
    "#2e75b6",
    "#a50021",
    "#00847e",
    "#7f6000",
    "#595959",
)

_RC: dict[Any, Any] = {
    "svg.fonttype": "none",  # overridden per figure by the render settings (_svg_markup)
    "font.family": "DejaVu Sans",
    "font.size": 7.5,
    "axes.titlesize": 8.0,
    "axes.labelsize": 7.5,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "grid.color": "#d0d0d0",
    "lines.linewidth": 1.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.image_inline": True,
}
_counter = itertools.count(1)


def reset_ids() -> None:
    """Restart the figure numbering (SVG id prefixes and hash salts) for a new document, so a
    report's bytes depend only on its content, not on how many figures this process drew
    before (the same inputs give the same report, apart from the date)."""
    global _counter
    _counter = itertools.count(1)


# ---------------------------------------------------------------------------------- SVG safety
_SVG_NS = "http://www.w3.org/2000/svg"
_XLINK = "{http://www.w3.org/1999/xlink}href"
_XLINK_NS = "http://www.w3.org/1999/xlink"
_G = f"{{{_SVG_NS}}}g"
_ALLOWED_TAGS = {
    "svg",
    "g",
    "path",
    "defs",
    "use",
    "clipPath",
    "rect",
    "circle",
    "ellipse",
    "line",
    "polyline",
    "polygon",
    "style",
    "metadata",
    "title",
    "desc",
    "text",
    "tspan",
    "linearGradient",
    "radialGradient",
    "stop",
    "pattern",
    "mask",
    "image",
    # metadata block written by matplotlib (RDF / Dublin Core)
    "RDF",
    "Work",
    "type",
    "date",
    "format",
    "creator",
    "Agent",
}
_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.S)
_URL_IN_STYLE = re.compile(r"url\(\s*(?!['\"]?#)", re.I)


class UnsafeSVGError(ValueError):
    """An SVG contained an element or link that the report does not embed."""


def sanitise_svg(svg: str) -> str:
    """Return the ``<svg>`` element of ``svg`` (prolog and DOCTYPE removed) after checking that it
    has only drawing elements and only internal (``#id``) or ``data:`` links.

    Raises :class:`UnsafeSVGError` otherwise (e.g. ``<script>``, ``<foreignObject>``, an
    ``href="file:..."``). This guards the one place where report HTML is not autoescaped.
    """
    start = svg.find("<svg")
    if start < 0:
        raise UnsafeSVGError("no <svg> element")
    body = svg[start:]
    try:
        root = ET.fromstring(body)
    except ET.ParseError as exc:
        raise UnsafeSVGError(f"not well-formed SVG: {exc}") from None
    for el in root.iter():
        tag = el.tag.rsplit("}", 1)[-1]
        if tag not in _ALLOWED_TAGS:
            raise UnsafeSVGError(f"element <{tag}> is not allowed in report figures")
        for name, value in el.attrib.items():
            local = name.rsplit("}", 1)[-1].lower()
            if local.startswith("on"):
                raise UnsafeSVGError(f"event attribute {local!r} is not allowed")
            is_link = local == "href" or name == _XLINK
            if is_link and not value.startswith(("#", "data:image/png;base64,")):
                raise UnsafeSVGError(f"link {value[:40]!r} is not allowed")
            if local == "style" and _URL_IN_STYLE.search(value):
                raise UnsafeSVGError("external url() in a style attribute")
        if tag == "style" and el.text and (_URL_IN_STYLE.search(el.text) or "@import" in el.text):
            raise UnsafeSVGError("external url() or @import in <style>")
    return body.strip()


def _prefix_ids(svg: str, prefix: str) -> str:
    """Make every id (and every internal reference to it) unique to this figure, so several
    inline SVGs in one HTML document never share ids (matplotlib numbers them per figure)."""
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', svg)
    svg = re.sub(r'href="#([^"]+)"', lambda m: f'href="#{prefix}{m.group(1)}"', svg)
    return re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{prefix}{m.group(1)})", svg)


def _mpl_text(s: Any) -> str:
    """User text for matplotlib: escape ``$`` so names are never parsed as mathtext."""
    return str(s).replace("\\", "\\\\").replace("$", r"\$")


def _new_figure(height_in: float, width_in: float = TEXT_WIDTH_IN, **kw: Any) -> Figure:
    fig = Figure(figsize=(width_in, height_in), **{"layout": "constrained", **kw})
    FigureCanvasSVG(fig)
    return fig


def _svg_markup(fig: Figure, salt: str) -> str:
    """The sanitised ``<svg>`` of ``fig`` (no metadata); labels as text or glyph paths as the
    active :class:`~bridgecheck.reporting.speed.RenderSettings` say."""
    buf = io.StringIO()
    fonttype = "none" if speed.active().figure_text == "text" else "path"
    with matplotlib.rc_context({**_RC, "svg.fonttype": fonttype, "svg.hashsalt": salt}):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "bridgecheck"})
    svg = _METADATA.sub("", sanitise_svg(buf.getvalue()), count=1)
    return flatten_svg(svg) if speed.active().flatten_svg else svg


_REF = re.compile(r'(?:href="#|url\(#)([^")]+)')


def flatten_svg(svg: str) -> str:
    """The same drawing with fewer nodes: every ``<g>`` that carries nothing but an id nobody
    refers to is replaced by its children, and unreferenced ids are dropped (matplotlib wraps
    every tick, line and label in such groups; weasyprint saves and restores the graphics state
    for each node it draws)."""
    root = ET.fromstring(svg)
    used = set(_REF.findall(svg))
    _flatten_children(root, used)
    for el in root.iter():
        if el.get("id") is not None and el.get("id") not in used:
            del el.attrib["id"]
    # the prefix registry is global (other libraries register their own): set ours each time
    ET.register_namespace("", _SVG_NS)
    ET.register_namespace("xlink", _XLINK_NS)
    out = ET.tostring(root, encoding="unicode")
    if not out.startswith("<svg "):
        raise UnsafeSVGError("flattened SVG lost its namespace prefixes")
    return out


def _flatten_children(parent: ET.Element, used: set[str]) -> None:
    out: list[ET.Element] = []
    for child in list(parent):
        _flatten_children(child, used)
        bare = child.tag == _G and set(child.attrib) <= {"id"} and child.get("id") not in used
        out.extend(list(child) if bare else [child])
    parent[:] = out


def _finish_svg(svg: str, title: str) -> str:
    """Ids unique to this figure in its document, and an accessible name."""
    svg = _prefix_ids(svg, f"f{next(_counter)}-")
    # an accessible name; the title text is escaped by ElementTree-free string building
    safe = (
        title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
    )
    return svg.replace("<svg ", f'<svg role="img" aria-label="{safe}" class="figure-svg" ', 1)


def _to_svg(fig: Figure, title: str) -> str:
    # a unique salt per figure keeps matplotlib's element ids distinct between inline SVGs
    return _finish_svg(_svg_markup(fig, f"bcfig{next(_counter)}"), title)


def _line_points(x: np.ndarray, y: np.ndarray, width_in: float) -> tuple[np.ndarray, np.ndarray]:
    """The points of a polyline drawn ``width_in`` wide: min–max decimated
    (:func:`~bridgecheck.reporting.decimate.decimate_minmax`) when the settings say so."""
    if not speed.active().decimate:
        return x, y
    return decimate_minmax(x, y, max(1, round(width_in * COLUMNS_PER_INCH)))


def _style_axes(ax: Any) -> None:
    ax.grid(True, which="major")
    ax.tick_params(width=0.5, length=2.5)


def _legend_right(ax: Any) -> None:
    """Legend outside the axes on the right, so it never hides a curve."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(
            handles,
            labels,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            frameon=False,
            borderaxespad=0.0,
            handlelength=1.8,
            ncol=2 if len(handles) > 7 else 1,
            columnspacing=0.8,
        )


def _speed_limits(speeds: np.ndarray) -> tuple[float, float]:
    lo, hi = float(np.nanmin(speeds)), float(np.nanmax(speeds))
    pad = 0.01 * max(hi - lo, 1.0)
    return lo - pad, hi + pad


# ---------------------------------------------------------------------------------- figures
#: Resonance orders marked on DAF figures (higher orders crowd the low speeds; all are tabled).
_MARKED_ORDERS = 4


def _plot_daf_curves(
    ax: Any, curves: Mapping[str, tuple[Sequence[float], Sequence[float]]]
) -> list[float]:
    """One line per model in the order of :data:`_MODEL_ORDER`; returns the speeds drawn."""
    all_v: list[float] = []
    order = sorted(curves, key=lambda m: _MODEL_ORDER.index(m) if m in _MODEL_ORDER else 99)
    for model in order:
        v, d = (np.asarray(a, dtype=float) for a in curves[model])
        if v.size == 0:
            continue
        idx = np.argsort(v)
        all_v.extend(v.tolist())
        st = _MODEL_STYLE.get(model, dict(color="#555555", lw=1.0, ls=":"))
        ax.plot(
            v[idx],
            d[idx],
            label=_mpl_text(MODEL_LABELS.get(model, model)),
            zorder=3 if model == "corrected_moving_load" else 2,
            **st,
        )
    return all_v


def _plot_vbi_points(
    ax: Any, vbi_points: tuple[Sequence[float], Sequence[float]] | None
) -> list[float]:
    """The VBI cross-check as open circles; returns their speeds."""
    if vbi_points is None or not len(vbi_points[0]):
        return []
    ax.plot(
        np.asarray(vbi_points[0]),
        np.asarray(vbi_points[1]),
        ls="none",
        marker="o",
        ms=2.2,
        mfc="none",
        mec="#d62728",
        mew=0.6,
        label="VBI cross-check",
        zorder=4,
    )
    return [float(x) for x in vbi_points[0]]


def _mark_band_and_resonances(
    ax: Any,
    xlim: tuple[float, float],
    band_kmh: tuple[float, float] | None,
    resonance_kmh: Sequence[tuple[int, float]],
) -> None:
    """The correction band (shaded) and the resonance speeds V1 … V4 (dotted) inside ``xlim``."""
    xlo, xhi = xlim
    if band_kmh is not None and band_kmh[1] > xlo and band_kmh[0] < xhi:
        ax.axvspan(
            band_kmh[0],
            band_kmh[1],
            color="#f4e3c1",
            alpha=0.7,
            lw=0,
            zorder=0,
            label="correction band",
        )
    for i, vr in resonance_kmh:
        if xlo <= vr <= xhi and i <= _MARKED_ORDERS:
            ax.axvline(vr, color="#8c564b", ls=":", lw=0.8, zorder=1)
            ax.annotate(
                f"V{i}",
                xy=(vr, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(2, -2),
                textcoords="offset points",
                va="top",
                fontsize=6.5,
                color="#8c564b",
            )


def _draw_daf(
    ax: Any,
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    resonance_kmh: Sequence[tuple[int, float]],
    band_kmh: tuple[float, float] | None,
    vbi_points: tuple[Sequence[float], Sequence[float]] | None,
) -> None:
    all_v = _plot_daf_curves(ax, curves) + _plot_vbi_points(ax, vbi_points)
    if not all_v:
        ax.text(0.5, 0.5, "no sweep data", transform=ax.transAxes, ha="center")
        return
    xlim = _speed_limits(np.asarray(all_v))
    ax.set_xlim(*xlim)
    _mark_band_and_resonances(ax, xlim, band_kmh, resonance_kmh)
    _style_axes(ax)


def daf_figure(
    train: str,
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    resonance_kmh: Sequence[tuple[int, float]] = (),
    band_kmh: tuple[float, float] | None = None,
    vbi_points: tuple[Sequence[float], Sequence[float]] | None = None,
) -> str:
    """DAF against speed for one train.

    Args:
        curves: model → (speeds_kmh, daf), plotted in the order moving load, moving mass, sprung
            mass, VBI, corrected moving load (bold).
        resonance_kmh: (order i, V_res,i) pairs (paper eq. (15)); orders 1–4 inside the plotted
            range are drawn as dotted verticals labelled V1 … V4 (all orders are in the table).
        band_kmh: the speed band where the in-band correction factor applies (paper §3.3).
        vbi_points: (speeds_kmh, daf_vbi) of the VBI cross-check.
    """
    with matplotlib.rc_context(_RC):
        fig = _new_figure(2.55)
        ax = fig.add_subplot()
        _draw_daf(ax, curves, resonance_kmh, band_kmh, vbi_points)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("dynamic coefficient DAF [-]")
        ax.set_title(_mpl_text(f"{train}: dynamic coefficient at midspan"), loc="left")
        _legend_right(ax)
        return _to_svg(fig, f"DAF against speed, {train}")


def daf_grid_figure(panels: Sequence[dict[str, Any]], columns: int = 2) -> str:
    """Small multiples of :func:`daf_figure` for a family of trains (e.g. HSLM-A1 … A10) in one
    figure with shared axes; each panel dict has keys train, curves, resonance_kmh, band_kmh,
    vbi_points."""
    n = len(panels)
    rows = max(1, -(-n // columns))
    with matplotlib.rc_context(_RC):
        height = 1.45 * rows + 0.6
        # fixed margins in inches instead of constrained layout: the panels are uniform, and the
        # layout engine's repeated tight-box passes over every panel's ticks cost more than
        # drawing them
        fixed = speed.active().grid_layout == "fixed"
        fig = _new_figure(height, layout=None if fixed else "constrained")
        axes = fig.subplots(
            rows,
            columns,
            sharex=True,
            sharey=True,
            squeeze=False,
            gridspec_kw=_grid_margins(TEXT_WIDTH_IN, height, rows, columns) if fixed else None,
        )
        for k, ax in enumerate(axes.flat):
            if k >= n:
                ax.set_visible(False)
                continue
            p = panels[k]
            _draw_daf(
                ax, p["curves"], p.get("resonance_kmh", ()), p.get("band_kmh"), p.get("vbi_points")
            )
            ax.set_title(_mpl_text(p["train"]), loc="left", fontsize=7.5)
            if k % columns == 0:
                ax.set_ylabel("DAF [-]")
            if k >= n - columns:
                ax.set_xlabel("speed [km/h]")
            ax.tick_params(labelbottom=True)
        handles, labels = axes.flat[0].get_legend_handles_labels()
        if handles:
            fig.legend(
                handles,
                labels,
                loc="lower center" if fixed else "outside lower center",
                bbox_to_anchor=(0.5, 0.0) if fixed else None,
                ncol=len(handles),
                frameon=False,
                borderaxespad=0.2 if fixed else 0.5,
            )
        return _to_svg(fig, "DAF against speed, all trains")


#: Margins of the small-multiples grid [in]: y label and tick labels on the left; x tick labels,
#: x label and the legend below; a panel title above each row; gaps between panels.
_GRID_IN = dict(left=0.48, right=0.1, top=0.2, bottom=0.62, wgap=0.16, hgap=0.48)


def _grid_margins(width_in: float, height_in: float, rows: int, columns: int) -> dict[str, float]:
    """``gridspec_kw`` placing ``rows`` × ``columns`` panels with the margins of
    :data:`_GRID_IN` (gaps as fractions of the mean panel size, as matplotlib wants them)."""
    m = _GRID_IN
    inner_w = width_in - m["left"] - m["right"]
    inner_h = height_in - m["top"] - m["bottom"]
    panel_w = (inner_w - (columns - 1) * m["wgap"]) / columns
    panel_h = (inner_h - (rows - 1) * m["hgap"]) / rows
    return dict(
        left=m["left"] / width_in,
        right=1.0 - m["right"] / width_in,
        bottom=m["bottom"] / height_in,
        top=1.0 - m["top"] / height_in,
        wspace=m["wgap"] / panel_w,
        hspace=m["hgap"] / panel_h,
    )


def _limit_lines(
    limit_ms2: float | None, limit_label: str, limits: Sequence[LimitLine]
) -> list[LimitLine]:
    """The limit lines to draw: ``limits``, plus the single ``limit_ms2`` when given."""
    out = list(limits)
    if limit_ms2 is not None:
        out.insert(0, (float(limit_ms2), limit_label or f"limit {limit_ms2:g} m/s²"))
    return out


def _draw_limits(
    ax: Any, lines: Sequence[LimitLine], both_signs: bool = False, lw: float = 1.0
) -> None:
    """One horizontal line per limit (also at −limit for a signed history), each its own style."""
    for k, (value, label) in enumerate(lines):
        style = _LIMIT_STYLES[k % len(_LIMIT_STYLES)]
        ax.axhline(value, lw=lw, label=_mpl_text(label), **style)
        if both_signs:
            ax.axhline(-value, lw=lw, **style)


def _draw_acceleration_curves(
    ax: Any, curves: Mapping[str, tuple[Sequence[float], Sequence[float]]], envelope: bool
) -> list[np.ndarray]:
    """One line per train (and the envelope over all trains); returns the speeds drawn."""
    all_v: list[np.ndarray] = []
    env: dict[float, float] = {}
    many = len(curves) > 4
    for k, (train, (v_in, a_in)) in enumerate(curves.items()):
        v, a = np.asarray(v_in, dtype=float), np.asarray(a_in, dtype=float)
        idx = np.argsort(v)
        all_v.append(v)
        ax.plot(
            v[idx],
            a[idx],
            color=_PALETTE[k % len(_PALETTE)],
            lw=0.7 if many else 1.1,
            alpha=0.8 if many else 1.0,
            label=_mpl_text(train),
        )
        for v_kmh, x in zip(v.tolist(), a.tolist(), strict=True):
            env[v_kmh] = max(env.get(v_kmh, -np.inf), x)
    if envelope and env:
        sv = np.array(sorted(env))
        ax.plot(sv, [env[v_kmh] for v_kmh in sv], color="#111111", lw=1.6, label="envelope")
    return all_v


def acceleration_figure(
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    limit_ms2: float | None = None,
    limit_label: str = "",
    envelope: bool = False,
    *,
    limits: Sequence[LimitLine] = (),
) -> str:
    """Peak deck acceleration against speed, one line per train, with the limit lines.

    Args:
        curves: train → (speeds_kmh, max_acceleration_m_s2).
        limit_ms2, limit_label: one acceptance limit (None: none) and its legend text.
        envelope: also draw the envelope over all trains (used for the HSLM family).
        limits: further limits as (value [m/s²], label), one line each (e.g. one per
            deck-acceleration result of every rule pack).
    """
    with matplotlib.rc_context(_RC):
        fig = _new_figure(2.55)
        ax = fig.add_subplot()
        all_v = _draw_acceleration_curves(ax, curves, envelope)
        _draw_limits(ax, _limit_lines(limit_ms2, limit_label, limits))
        if all_v:
            ax.set_xlim(*_speed_limits(np.concatenate(all_v)))
        ax.set_ylim(bottom=0)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("peak deck acceleration [m/s²]")
        ax.set_title("Deck acceleration at midspan (moving-load model)", loc="left")
        _style_axes(ax)
        _legend_right(ax)
        return _to_svg(fig, "deck acceleration against speed")


def deviation_figure(
    curves: Mapping[str, tuple[Sequence[float], Sequence[float], Sequence[bool]]],
    band: float = DEVIATION_BAND,
) -> str:
    """Deviation rate D = (DAF_corrected − DAF_VBI)/DAF_VBI (paper eq. (16)) in % against speed.

    Args:
        curves: label → (speeds_kmh, deviation_rate [-], envelops [bool]); points where the
            corrected model does not envelop VBI are marked with a red cross.
        band: half width of the shaded band (default :data:`DEVIATION_BAND`).
    """
    with matplotlib.rc_context(_RC):
        fig = _new_figure(2.3)
        ax = fig.add_subplot()
        all_v: list[np.ndarray] = []
        for k, (label, (v_in, d_in, ok_in)) in enumerate(curves.items()):
            v, d = np.asarray(v_in, dtype=float), 100.0 * np.asarray(d_in, dtype=float)
            ok = np.asarray(ok_in, dtype=bool)
            idx = np.argsort(v)
            all_v.append(v)
            ax.plot(
                v[idx],
                d[idx],
                color=_PALETTE[k % len(_PALETTE)],
                lw=1.0,
                marker="o",
                ms=1.8,
                label=_mpl_text(label),
            )
            if (~ok).any():
                ax.plot(
                    v[~ok],
                    d[~ok],
                    ls="none",
                    marker="x",
                    ms=4,
                    color="#c00000",
                    mew=0.9,
                    label="not enveloped" if k == 0 else None,
                )
        if all_v:
            ax.set_xlim(*_speed_limits(np.concatenate(all_v)))
        ax.axhspan(
            -100 * band,
            100 * band,
            color="#dfe9f5",
            lw=0,
            zorder=0,
            label=f"±{100 * band:g} % band",
        )
        ax.axhline(0.0, color="#333333", lw=0.6)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("deviation rate [%]")
        ax.set_title(
            "Corrected moving load against VBI (eq. 16, positive = conservative)", loc="left"
        )
        _style_axes(ax)
        _legend_right(ax)
        return _to_svg(fig, "deviation rate against speed")


def history_figure(
    label: str,
    time_s: ArrayLike,
    displacement_mm: ArrayLike,
    acceleration_ms2: ArrayLike | None,
    limit_ms2: float | None = None,
    *,
    limits: Sequence[LimitLine] = (),
) -> str:
    """Midspan displacement (and acceleration, with ± every limit line) against time at the
    governing speed. ``limit_ms2`` and ``limits`` as in :func:`acceleration_figure`."""
    with matplotlib.rc_context(_RC):
        n = 2 if acceleration_ms2 is not None else 1
        fig = _new_figure(1.45 * n + 0.5)
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        t = np.asarray(time_s, dtype=float)
        axes[0].plot(
            *_line_points(t, np.asarray(displacement_mm, dtype=float), TEXT_WIDTH_IN),
            color="#1f4e79",
            lw=0.8,
        )
        axes[0].set_ylabel("displacement [mm]")
        axes[0].set_title(_mpl_text(f"Midspan time history: {label}"), loc="left")
        if acceleration_ms2 is not None:
            axes[1].plot(
                *_line_points(t, np.asarray(acceleration_ms2, dtype=float), TEXT_WIDTH_IN),
                color="#c55a11",
                lw=0.6,
            )
            axes[1].set_ylabel("acceleration [m/s²]")
            lines = _limit_lines(limit_ms2, "", limits)
            _draw_limits(axes[1], lines, both_signs=True, lw=0.8)
            if len(lines) > 1:
                _legend_right(axes[1])
        axes[-1].set_xlabel("time [s]  (t = 0: first axle on the left bearing)")
        for ax in axes:
            _style_axes(ax)
            ax.set_xlim(float(t.min()), float(t.max()))
        return _to_svg(fig, f"time history, {label}")


def axle_figure(
    train: str,
    positions_m: Iterable[float],
    loads_kn: Iterable[float],
    characteristic_length_m: float | None = None,
    compact: bool = False,
) -> str:
    """Axle diagram: each axle as a downward arrow whose length is its static load [kN].

    A train's diagram does not depend on the bridge: with ``reuse`` on (the render settings),
    it is drawn once per process and reused by every later report (a line's bridges share their
    trains); the figure and its bytes are the same either way.
    """
    key = (
        str(train),
        tuple(float(x) for x in positions_m),
        tuple(float(x) for x in loads_kn),
        None if characteristic_length_m is None else float(characteristic_length_m),
        bool(compact),
        speed.active().figure_text,
    )
    draw = _cached_axle_svg if speed.active().reuse else _axle_svg
    return _finish_svg(draw(*key), f"axle diagram, {train}")


def _axle_svg(
    train: str,
    pos_t: tuple[float, ...],
    load_t: tuple[float, ...],
    characteristic_length_m: float | None,
    compact: bool,
    figure_text: str,
) -> str:
    """The sanitised SVG of one axle diagram (``figure_text`` is part of the cache key only)."""
    pos = np.asarray(pos_t, dtype=float)
    load = np.asarray(load_t, dtype=float)
    with matplotlib.rc_context(_RC):
        fig = _new_figure(
            1.0 if compact else 1.25,
            width_in=TEXT_WIDTH_IN / 2 - 0.05 if compact else TEXT_WIDTH_IN,
        )
        ax = fig.add_subplot()
        top = float(load.max()) if load.size else 1.0
        _stems(ax, pos, load, color="#1f4e79", lw=0.7)
        ax.plot(pos, np.zeros_like(pos), ls="none", marker="v", ms=2.6, color="#1f4e79")
        ax.axhline(0.0, color="#333333", lw=0.8)
        span = float(pos.max() - pos.min()) if pos.size > 1 else 1.0
        ax.set_xlim(float(pos.min()) - 0.02 * span, float(pos.max()) + 0.02 * span)
        ax.set_ylim(-0.08 * top, 1.25 * top)
        ax.set_xlabel("position behind the first axle [m]")
        ax.set_ylabel("axle load [kN]")
        note = f"{pos.size} axles, {float(load.sum()):,.0f} kN in total"
        if compact:
            ax.set_xlabel("position [m]")
            note = f"{pos.size} axles, L_V = {characteristic_length_m:g} m"
        elif characteristic_length_m:
            note += f", characteristic length L_V = {characteristic_length_m:g} m"
        ax.set_title(_mpl_text(f"{train}: {note}"), loc="left")
        _style_axes(ax)
        ax.grid(False, axis="x")
        # a fixed salt: the diagram's bytes do not depend on the figures drawn before it
        return _svg_markup(fig, "bcaxle")


_cached_axle_svg = functools.lru_cache(maxsize=64)(_axle_svg)


def _stems(ax: Any, x: np.ndarray, top: np.ndarray, **style: Any) -> None:
    """Vertical lines from 0 to ``top`` at ``x``, drawn as one path (segments separated by
    NaN): one SVG node for every axle instead of one each, the same lines on the page."""
    xs = np.repeat(np.asarray(x, dtype=float), 3)
    ys = np.column_stack([np.zeros_like(top), top, np.full_like(top, np.nan)]).ravel()
    xs[2::3] = np.nan
    ax.plot(xs, ys, solid_capstyle="butt", **style)
