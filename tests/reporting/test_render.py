"""HTML and PDF rendering: StrictUndefined, escaping, the URL fetcher, PDF content, atomic
writes."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pypdf
import pytest

from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.reporting import (
    SafeURLFetcher,
    build_context,
    fmt_num,
    fmt_speed,
    render_html,
    render_pdf,
    resolve_template,
    write_report,
)
from bridgecheck.reporting import render as render_mod
from bridgecheck.runtime.resources import templates_dir

from _support.synthetic_report import evil_report

EVIL = '<img src="file:///etc/passwd">'


def _squash(s: str) -> str:
    """Text without any whitespace (PDF extraction breaks long ids across lines)."""
    return re.sub(r"\s+", "", s)


def _pdf_text(path: Path) -> str:
    return "\n".join(p.extract_text() for p in pypdf.PdfReader(str(path)).pages)


# ---------------------------------------------------------------------------------- HTML
def test_html_renders_every_section_with_strict_undefined(crh3_html, crh3_report):
    html = crh3_html
    for anchor in (
        "inputs",
        "method",
        "results",
        "summary",
        "details",
        "cross-check",
        "appendix-software",
        "appendix-data",
    ):
        assert f'id="{anchor}"' in html
    for r in crh3_report.results:
        assert r.rule_id in html
    # figures are inline SVG: 1 axle diagram + 1 DAF + 1 acceleration + 1 history + 1 deviation
    assert html.count("<svg ") == 5
    assert "<script" not in html and "<foreignObject" not in html


def test_missing_context_key_is_an_error_not_blank(crh3_report):
    ctx = build_context(crh3_report, figures=False)
    del ctx["meta"]["input_hash"]
    with pytest.raises(BridgecheckError, match="input_hash"):
        render_html(ctx)


def test_user_text_is_escaped_in_html(crh3_project):
    html = render_html(evil_report(crh3_project))
    assert EVIL not in html and "<script>alert(1)</script>" not in html
    assert "&lt;img src=&#34;file:///etc/passwd&#34;&gt;" in html
    assert "http://example.invalid" not in html.replace("&#34;http://example.invalid", "")
    assert "&lt;b&gt;&amp;amp;&lt;/b&gt;" in html  # engineer "<b>&amp;</b>" shown literally


# ---------------------------------------------------------------------------------- fetcher
def test_url_fetcher_serves_only_templates_and_data(tmp_path):
    f = SafeURLFetcher()
    css = (templates_dir() / "report.css").resolve()
    assert b"@page" in f(css.as_uri()).read()
    assert f("data:text/plain;base64,aGk=").read() == b"hi"
    outside = tmp_path / "secret.txt"
    outside.write_text("secret")
    bad = [
        "file:///etc/passwd",
        outside.as_uri(),
        "http://example.com/x.png",
        "https://example.com/a.css",
        "ftp://example.com/f",
        (templates_dir() / ".." / ".." / "etc" / "passwd").as_uri(),
        "file://otherhost/etc/passwd",
    ]
    for url in bad:
        with pytest.raises(ValueError, match="refused"):
            f(url)
    assert f.refused == bad


def test_injected_name_is_literal_in_pdf_and_nothing_is_fetched(crh3_project, tmp_path):
    rep = evil_report(crh3_project)
    fetcher = SafeURLFetcher()
    pdf = render_pdf(rep, fetcher=fetcher)
    out = tmp_path / "evil.pdf"
    out.write_bytes(pdf)
    text = _pdf_text(out)
    assert _squash(EVIL) in _squash(text)  # shown as text
    assert not [u for u in fetcher.requested if "passwd" in u or "example.invalid" in u]
    assert fetcher.refused == []


# ---------------------------------------------------------------------------------- PDF
def test_pdf_opens_and_contains_rules_clauses_and_governing_values(crh3_pdf, crh3_report):
    reader = pypdf.PdfReader(str(crh3_pdf))
    n = len(reader.pages)
    assert n >= 8
    text = _squash(_pdf_text(crh3_pdf))
    for r in crh3_report.results:
        assert _squash(r.rule_id) in text, r.rule_id
        assert _squash(str(r.clause)) in text, str(r.clause)
        for s in r.sub_results:
            assert _squash(s.rule_id) in text
    sw = crh3_report.sweeps
    corr = sw[sw.model == "corrected_moving_load"]
    i = corr.daf.idxmax()
    assert _squash(f"{corr.at[i, 'train']} at {fmt_speed(corr.at[i, 'speed_kmh'])} km/h") in text
    assert f"{corr.at[i, 'daf']:.3f}" in text  # DAF columns: 3 decimals
    for r in crh3_report.results:
        if r.demand is not None:
            assert _squash(fmt_num(r.demand)) in text
    assert crh3_report.project.input_hash in text
    # page x of y in the margin boxes of every page but the cover
    assert "Page1of" not in text and f"Page2of{n}" in text and f"Page{n}of{n}" in text


def test_toc_page_numbers_point_at_the_chapters(crh3_pdf):
    pages = [p.extract_text() for p in pypdf.PdfReader(str(crh3_pdf)).pages]
    toc = pages[1]
    for title in ("Inputs", "Method", "Results", "Check summary", "VBI cross-check"):
        m = re.search(rf"\d\s+{title}\s*\.+\s*(\d+)", toc)
        assert m, title
        page = int(m.group(1))
        # the chapter heading "<n> <title>" is on that page and its running header too
        assert re.search(rf"(?m)^\d\s+{title}\s*$", pages[page - 1]), (title, page)


def _path_ops(obj, seen) -> int:
    data = obj.get_data() if hasattr(obj, "get_data") else obj.get_contents().get_data()
    n = len(re.findall(rb"(?m) [lc]$", data))
    xo = (obj.get("/Resources") or {}).get("/XObject") or {}
    for name, ref in xo.items():
        x = ref.get_object()
        if x.get("/Subtype") == "/Form" and id(x) not in seen and name.encode() in data:
            seen.add(id(x))
            n += _path_ops(x, seen)
    return n


def test_pdf_figures_are_vector_paths(crh3_pdf):
    reader = pypdf.PdfReader(str(crh3_pdf))
    ops = [_path_ops(p, set()) for p in reader.pages]
    text = [p.extract_text() for p in reader.pages]
    fig_pages = [i for i, t in enumerate(text) if "Figure 3.1" in t or "Figure 3.2" in t]
    assert fig_pages
    # figure labels are PDF text (not glyph outlines), so the path segments are the drawing
    # itself: the DAF and acceleration curves over 226 speeds (after matplotlib's sub-pixel
    # simplification) give > 400 on their page; a page of tables has < 250 (cell rules, bars)
    others = [n for i, n in enumerate(ops) if "Figure" not in text[i]]
    for i in fig_pages:
        assert ops[i] > 400, (i, ops[i])
        assert ops[i] > 2 * max(others), (i, ops[i], max(others))
    assert sum(ops) > 2000


# ---------------------------------------------------------------------------------- writing
def test_write_is_atomic_on_render_failure(crh3_report, tmp_path, monkeypatch):
    out = tmp_path / "report.pdf"
    out.write_bytes(b"old report")

    def boom(*a, **k):
        raise RuntimeError("renderer crashed")

    monkeypatch.setattr(render_mod, "render_pdf", boom)
    with pytest.raises(RuntimeError, match="crashed"):
        write_report(crh3_report, out)
    assert out.read_bytes() == b"old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.pdf"]


def test_write_is_atomic_on_rename_failure(crh3_report, tmp_path, monkeypatch):
    out = tmp_path / "report.html"
    out.write_text("old")

    def fail_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(render_mod.os, "replace", fail_replace)
    with pytest.raises(OSError, match="disk full"):
        write_report(crh3_report, out, fmt="html")
    assert out.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]


def test_write_replaces_existing_report_on_success(crh3_report, tmp_path):
    out = tmp_path / "report.html"
    out.write_text("old")
    write_report(crh3_report, out, fmt="html")
    assert out.read_text().startswith("<!DOCTYPE html>")
    assert out.stat().st_mode & 0o044  # readable by others like any written file, not 0600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html"]


def test_write_rejects_bad_format_and_folder(crh3_report, tmp_path):
    with pytest.raises(InputError, match="format"):
        write_report(crh3_report, tmp_path / "r.docx", fmt="docx")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="output"):
        write_report(crh3_report, tmp_path / "missing" / "r.pdf")


def test_missing_weasyprint_names_the_system_libraries(crh3_report, tmp_path, monkeypatch):
    import sys

    render_mod._weasyprint.cache_clear()
    monkeypatch.setitem(sys.modules, "weasyprint", None)  # import now raises ImportError
    try:
        with pytest.raises(render_mod.PDFUnavailableError, match="Pango"):
            write_report(crh3_report, tmp_path / "r.pdf")
        assert not list(tmp_path.iterdir())
        write_report(crh3_report, tmp_path / "r.html", fmt="html")  # HTML still works
    finally:
        render_mod._weasyprint.cache_clear()


# ---------------------------------------------------------------------------------- templates
@pytest.mark.parametrize(
    "name",
    [
        "nope.html",
        "../pyproject.toml",
        "/etc/passwd",
        "partials/../../x",
        "report.css",
        "C:/x.html",
    ],
)
def test_unknown_or_escaping_template_is_an_input_error(name):
    with pytest.raises(InputError, match=r"report\.template") as e:
        resolve_template(name)
    assert "base.html" in str(e.value)  # lists what is allowed


def test_project_can_select_a_template_folder(crh3_report, tmp_path):
    root = tmp_path / "templates"
    shutil.copytree(templates_dir(), root)
    (root / "brief").mkdir()
    (root / "brief" / "base.html").write_text(
        "<html><style>{% include stylesheet %}</style><body><h1>{{ ctx.meta.project }}</h1>"
        "{% for c in ctx.checks %}<p>{{ c.rule_id }}: {{ c.status_label }}</p>{% endfor %}"
        "</body></html>"
    )
    (root / "brief" / "report.css").write_text("h1 { color: red; }")
    from dataclasses import replace

    rep = replace(crh3_report, project=replace(crh3_report.project, report={"template": "brief"}))
    html = render_html(rep, root=root)
    assert "color: red" in html and "<h1>Paper case: 32 m box girder, CRH3</h1>" in html
    assert resolve_template("brief/", root)[1] == "brief/base.html"


# ---------------------------------------------------------------------------------- preview
@pytest.mark.skipif(
    shutil.which("pdftoppm") is None, reason="pdftoppm (poppler-utils) not installed"
)
def test_first_page_renders_to_png(crh3_pdf, tmp_path):
    prefix = tmp_path / "page"
    subprocess.run(
        [
            "pdftoppm",
            "-png",
            "-r",
            "40",
            "-f",
            "1",
            "-l",
            "1",
            "-singlefile",
            str(crh3_pdf),
            str(prefix),
        ],
        check=True,
        timeout=60,
    )
    png = prefix.with_suffix(".png")
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert abs(h / w - 297 / 210) < 0.01  # an A4 page
