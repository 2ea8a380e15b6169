"""Chinese, Greek and Cyrillic names come out of the PDFs as the same characters, in real glyphs.

TB 10621 users write Chinese project names and notes. Before the fix the bundled fonts had no CJK
glyph: ``京沪高铁 32 m 简支箱梁`` came out as boxes (glyph ids beyond the DejaVu font), and the
broken text map made even the Greek and Cyrillic lines of the page unreadable to text extraction.
Now the set-up installs Noto Sans CJK and the templates' font stacks name it after the Latin
fonts. Checked on the design-check report (its stylesheet is also the paper study's) and on the
batch summary: the names are extracted exactly (pypdf), and every glyph shown comes from a font
that has it — no ``.notdef``, no id beyond the font, no character missing from the font's own map
(tests/_support/pdf_glyphs.py, fontTools).
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from bridgecheck.batch.outcomes import BatchSummary, BridgeOutcome
from bridgecheck.batch.summary import write_summary_pdf
from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting.render import write_report

from _support.pdf_glyphs import missing_glyphs, pdf_text
from _support.projects import BASE
from _support.synthetic_report import synthetic_report

CHINESE = "京沪高铁 32 m 简支箱梁"
GREEK = "Γέφυρα Αχελώου"
CYRILLIC = "Мост через Волгу"


def _squeeze(text: str) -> str:
    """Text extraction may break a long line; compare without line breaks."""
    return text.replace("\n", " ")


@pytest.fixture(scope="module")
def report_pdf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = copy.deepcopy(BASE)
    d["project"] = {"name": CHINESE, "reference": GREEK}
    d["bridge"]["name"] = CYRILLIC
    path = tmp_path_factory.mktemp("non_latin") / "report.pdf"
    write_report(synthetic_report(project_from_mapping(d)), path, fmt="pdf")
    return path


def test_report_names_come_out_as_the_same_characters(report_pdf: Path) -> None:
    text = _squeeze(pdf_text(report_pdf))
    for name in (CHINESE, GREEK, CYRILLIC):
        assert name in text, name
    assert text.count(CHINESE) >= 2  # the cover and the running headers


def test_every_report_glyph_comes_from_a_font_that_has_it(report_pdf: Path) -> None:
    assert missing_glyphs(report_pdf) == []


def test_batch_summary_names_and_glyphs(tmp_path: Path) -> None:
    outcomes = tuple(
        BridgeOutcome(id=bid, line=k + 2, state="error", status="error", error=f"{name}: error")
        for k, (bid, name) in enumerate(
            (("京沪-001", CHINESE), ("ΓΕΦ-2", GREEK), ("МСТ-3", CYRILLIC))
        )
    )
    summary = BatchSummary(str(tmp_path), outcomes, 0, 1.0, "serial")
    pdf = write_summary_pdf(summary, tmp_path / "summary.pdf", inventory="线路.csv")
    assert pdf is not None
    text = _squeeze(pdf_text(pdf))
    for s in ("京沪-001", "ΓΕΦ-2", "МСТ-3", CHINESE, GREEK, CYRILLIC):
        assert s in text, s
    assert missing_glyphs(pdf) == []
