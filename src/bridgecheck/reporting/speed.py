"""How reports are rendered fast: the settings that trade nothing an engineer reads for speed.

The PDF of a design check is mostly weasyprint drawing the figures' SVG, node by node, and laying
out the text. Six settings remove most of that work without changing a number, a table or the
vector nature of a figure:

- ``figure_text="text"``: figure labels are SVG ``<text>`` (drawn with the report's own embedded
  fonts, selectable and searchable) instead of one path per glyph (``"path"``, matplotlib's
  ``svg.fonttype = "path"``), which made every label dozens of SVG nodes for weasyprint to draw.
- ``embed_figures="image"``: in the PDF, each figure is an ``<img>`` with a ``data:`` SVG URL, so
  weasyprint parses it with its XML parser and never runs the HTML cascade over thousands of SVG
  nodes (``"inline"``: the SVG markup inside the HTML tree). The HTML report keeps inline SVG.
- ``decimate=True``: long polylines (time histories) keep, per column of the page 1/200 inch wide,
  the first, last, smallest and largest point (:mod:`bridgecheck.reporting.decimate`): every
  extreme stays exactly where it was, nothing the page can resolve is lost.
- ``flatten_svg=True``: the groups matplotlib wraps around every tick, line and label, which
  carry nothing but an unused id, are dissolved (:func:`bridgecheck.reporting.figures.flatten_svg`):
  the same drawing in fewer nodes.
- ``grid_layout="fixed"``: the small-multiples grid (HSLM-A1 … A10 DAF panels) is placed with
  fixed margins in inches instead of matplotlib's constrained layout, whose repeated passes over
  every panel's ticks cost more than drawing them.
- ``reuse=True``: what does not depend on the bridge is made once per process and reused by the
  next report: weasyprint's font configuration (fontconfig and Pango font maps), the jinja2
  environment, and the axle diagrams of trains already drawn (a line's bridges share trains).

:data:`PREVIOUS` reproduces the rendering before these settings existed; ``benchmarks/`` use it
to measure old against new in one run, and the tests compare the two reports' text.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

__all__ = ["CURRENT", "PREVIOUS", "RenderSettings", "active", "using"]


@dataclass(frozen=True)
class RenderSettings:
    """How figures are written and embedded (see the module docstring)."""

    figure_text: Literal["text", "path"] = "text"
    embed_figures: Literal["image", "inline"] = "image"
    decimate: bool = True
    reuse: bool = True
    flatten_svg: bool = True
    grid_layout: Literal["fixed", "constrained"] = "fixed"


#: The default: every speed-up on.
CURRENT = RenderSettings()
#: The rendering of the reports before the speed-ups (glyph paths, inline SVG, every point,
#: nothing reused between reports).
PREVIOUS = RenderSettings(
    figure_text="path",
    embed_figures="inline",
    decimate=False,
    reuse=False,
    flatten_svg=False,
    grid_layout="constrained",
)

#: The stack of settings in force: the default at the bottom, one entry per ``using`` block.
_active: list[RenderSettings] = []


def active() -> RenderSettings:
    """The settings in force (:data:`CURRENT` unless inside :func:`using`)."""
    return _active[-1] if _active else CURRENT


@contextlib.contextmanager
def using(settings: RenderSettings) -> Iterator[RenderSettings]:
    """Render with ``settings`` inside the ``with`` block (restored afterwards, also on error)."""
    _active.append(settings)
    try:
        yield settings
    finally:
        _active.pop()
