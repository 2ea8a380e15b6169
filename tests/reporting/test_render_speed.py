"""The faster rendering (reporting/speed.py) changes how the report is drawn, never what it says.

- The text of the PDF rendered with the previous settings (glyph-path labels, inline SVG, every
  point, nothing reused) is kept word for word, in order and on the same pages, by the current
  one; the current PDF only adds words, and those are the figures' labels (now real text).
- Figures embedded as ``data:`` images are the same SVG as the inline ones.
- Flattening dissolves only groups that carry nothing: every drawn element, its attributes and
  its order are unchanged, and every internal reference still resolves.
- The min–max decimation of a time history keeps the drawn extremes exactly (same SVG
  coordinates of the highest and lowest point as without decimation).
- A reused axle diagram is byte-identical to a freshly drawn one.
- Labels drawn as text use fonts that have their glyphs (CJK train names included).
Comparisons are exact (words, strings, coordinates): no tolerance.
"""

from __future__ import annotations

import base64
import difflib
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pypdf
import pytest

from bridgecheck.reporting import figures as figs
from bridgecheck.reporting import speed
from bridgecheck.reporting.render import render_html, svg_image_tag, write_report

from _support.pdf_glyphs import missing_glyphs

_NS = "{http://www.w3.org/2000/svg}"


def _page_words(pdf: Path) -> list[list[str]]:
    return [p.extract_text().split() for p in pypdf.PdfReader(str(pdf)).pages]


@pytest.fixture(scope="module")
def previous_pdf(crh3_report, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("previous") / "crh3_previous.pdf"
    with speed.using(speed.PREVIOUS):
        write_report(crh3_report, out)
    return out


def test_current_pdf_keeps_every_word_of_the_previous_one(previous_pdf, crh3_pdf) -> None:
    old, new = _page_words(previous_pdf), _page_words(crh3_pdf)
    assert len(old) == len(new)  # same pagination
    added: list[str] = []
    for k, (a, b) in enumerate(zip(old, new, strict=True)):
        ops = difflib.SequenceMatcher(a=a, b=b, autojunk=False).get_opcodes()
        assert {op[0] for op in ops} <= {"equal", "insert"}, (
            k,
            [o for o in ops if o[0] != "equal"],
        )
        added += [w for op in ops if op[0] == "insert" for w in b[op[3] : op[4]]]
    text = " ".join(added)
    # what was added is the figures' labels
    for label in ("speed [km/h]", "dynamic coefficient DAF [-]", "time [s]", "axle load [kN]"):
        assert label in text, label


def test_figures_as_images_are_the_inline_svg(crh3_report) -> None:
    figs.reset_ids()
    inline = render_html(crh3_report)
    images = render_html(crh3_report, for_pdf=True)
    svgs = re.findall(r"<svg .*?</svg>", inline, re.S)
    data = re.findall(
        r'<img class="figure-svg" alt="[^"]*" src="data:image/svg\+xml;base64,([^"]+)"', images
    )
    assert svgs and len(svgs) == len(data)
    decoded = [base64.b64decode(d).decode("utf-8") for d in data]
    strip = lambda s: re.sub(r"\bf\d+-", "", s)  # noqa: E731  # per-figure id prefixes
    assert [strip(s) for s in svgs] == [strip(s) for s in decoded]
    assert "<svg " not in images


def _drawn(svg: str) -> list[tuple[str, dict[str, str], str]]:
    """Every element but groups, in document order, with its attributes (ids dropped)."""
    out = []
    for el in ET.fromstring(svg).iter():
        if el.tag == f"{_NS}g" and set(el.attrib) <= {"id"}:
            continue
        attrs = {k: v for k, v in el.attrib.items() if k != "id"}
        out.append((el.tag, attrs, (el.text or "").strip()))
    return out


def test_flattening_keeps_every_drawn_element_and_reference() -> None:
    curves = {"moving_load": ([100.0, 200.0, 300.0], [1.0, 1.4, 1.1])}
    with speed.using(speed.RenderSettings(flatten_svg=False)):
        plain = figs.daf_figure("T", curves, [(1, 200.0)], (180.0, 210.0))
    flat = figs.flatten_svg(plain)
    assert _drawn(flat) == _drawn(plain)
    assert len(list(ET.fromstring(flat).iter())) < 0.8 * len(list(ET.fromstring(plain).iter()))
    ids = {el.get("id") for el in ET.fromstring(flat).iter()}
    for ref in re.findall(r'(?:href="#|url\(#)([^")]+)', flat):
        assert ref in ids, ref
    assert not [
        el for el in ET.fromstring(flat).iter() if el.tag == f"{_NS}g" and set(el.attrib) <= {"id"}
    ]


def _extreme_y(svg: str) -> tuple[float, float]:
    """(min, max) SVG y coordinate of the longest path (the displacement line)."""
    paths = [el.get("d", "") for el in ET.fromstring(svg).iter() if el.tag == f"{_NS}path"]
    longest = max(paths, key=len)
    ys = [float(v) for v in re.findall(r"[ML] [-\d.e]+ ([-\d.e]+)", longest)]
    return min(ys), max(ys)


def test_decimated_history_draws_the_same_extremes() -> None:
    t = np.linspace(0.0, 4.0, 12_001)
    disp = -2.5 * np.exp(-0.3 * t) * np.sin(2 * np.pi * 7.3 * t) ** 2
    both = {}
    for decimate in (False, True):
        st = speed.RenderSettings(decimate=decimate)
        with speed.using(st):
            both[decimate] = figs.history_figure("T", t, disp, None)
    assert _extreme_y(both[True]) == _extreme_y(both[False])
    assert len(both[True]) < len(both[False])


def test_reused_axle_diagram_is_byte_identical() -> None:
    args = ("HSLM-A1", [0.0, 3.0, 21.0, 24.0], [170.0, 170.0, 170.0, 170.0], 18.0)
    figs.reset_ids()
    with speed.using(speed.RenderSettings(reuse=False)):
        fresh = figs.axle_figure(*args)
    figs.reset_ids()
    first = figs.axle_figure(*args)
    figs.reset_ids()
    again = figs.axle_figure(*args)
    assert fresh == first == again


@pytest.mark.filterwarnings("ignore:Glyph .* missing from font")  # matplotlib measures in DejaVu
def test_cjk_labels_in_figures_have_their_glyphs(tmp_path) -> None:
    """A train named in Chinese: its figure titles are text, drawn from a font that has it
    (the glyph-path labels drew empty boxes: matplotlib's DejaVu Sans has no CJK glyph)."""
    name = "京沪高铁"
    svg = figs.daf_figure(name, {"moving_load": ([100.0, 200.0], [1.0, 1.2])})
    html = (
        '<html><head><style>html{font-family:"DejaVu Sans","Noto Sans CJK SC",sans-serif}'
        f"</style></head><body>{svg_image_tag(svg)}</body></html>"
    )
    from bridgecheck.reporting.render import _weasyprint

    out = tmp_path / "fig.pdf"
    _weasyprint().HTML(string=html).write_pdf(out)
    assert name in "".join(p.extract_text() for p in pypdf.PdfReader(str(out)).pages)
    assert missing_glyphs(out) == []
