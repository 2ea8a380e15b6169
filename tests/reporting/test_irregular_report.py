"""The report chapter of the irregular-track VBI, from a real (reduced) check.

The printed statistics are compared with numpy's of the stage's per-passage maxima (formatted
as the table formats them: 3 significant digits), and the PDF's extracted text must hold the
chapter, the rail, the statistic each vehicle check used and the DAF statement.
"""

from __future__ import annotations

import re

import numpy as np
import pypdf
import pytest

import bridgecheck
from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting import fmt_num, render_html, write_report

from _support.projects import IRREGULAR_BASE


@pytest.fixture(scope="module")
def rough_report():
    return bridgecheck.check(project_from_mapping(IRREGULAR_BASE))


def _squash(s: str) -> str:
    return re.sub(r"\s+", "", s)


def test_html_has_the_chapter_its_figures_and_the_statistics(rough_report):
    html = render_html(rough_report)
    assert 'id="irregular-track"' in html and 'href="#irregular-track"' in html
    chapter = html[html.index('id="irregular-track"') :]
    chapter = chapter[: chapter.index("</section>")]
    assert chapter.count("<svg ") == 2  # the rail and the statistics per speed
    st = rough_report.irregular.runs["CRH3"]
    body = np.array([[r.on_bridge.max_body_acceleration_m_s2 for r in rs] for rs in st.results])
    for j in range(body.shape[1]):
        assert f">{fmt_num(body[:, j].mean(), 3)}<" in chapter
        assert f">{fmt_num(np.percentile(body[:, j], 95.0), 3)}<" in chapter
    track = np.array([[r.plain_track.max_wheel_unloading for r in rs] for rs in st.results])
    assert f">{fmt_num(track[:, 0].mean(), 3)}<" in chapter
    for rid in ("en1990-a2:A2.4.4.3.1", "tb10621:sperling", "tb10621:wheel-unloading"):
        assert rid in chapter
    assert "95th percentile of the maxima over 3 samples" in chapter  # TB 10621 ΔP/P
    assert "mean of the maxima over 3 samples" in chapter
    centre = rough_report.irregular.body_points()
    centre = centre[(centre["point"] == "centre") & (centre["where"] == "bridge")]
    assert "b_v centre [m/s²]" in chapter
    for m in centre["mean"]:
        assert f">{fmt_num(m, 3)}<" in chapter


def test_pdf_text_holds_the_chapter(rough_report, tmp_path):
    out = tmp_path / "r.pdf"
    write_report(rough_report, out)
    text = _squash("\n".join(p.extract_text() for p in pypdf.PdfReader(str(out)).pages))
    for needle in (
        "Vehicleresponseontheirregulartrack",
        "3sample(s)ofgerman-low,2–120m,seeds5…7",
        "σofthespectrum[mm]",
        "keepthesmooth-trackbridgeresponse",
        "Vehiclechecksandthestatisticeachuses",
        "meanofthemaximaover3samples",
        "DAFsmooth",
    ):
        assert needle in text, needle


def test_smooth_report_has_no_chapter(crh3_html):
    assert 'id="irregular-track"' not in crh3_html
