"""The report of a bridge of several spans: the chapter "Spans and piers" with the girder
drawing, the modes, the per-span and per-pier tables (found by PDF text extraction), and the
car-body convergence of a viaduct."""

from __future__ import annotations

import re

import pypdf
import pytest

import bridgecheck
from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting import write_report
from bridgecheck.reporting.render import render_html


def _project(bridge: dict, trains: list[dict], **analysis) -> dict:
    return {
        "bridge": {"name": "b", "damping_ratio": 0.01, "track": "ballasted", **bridge},
        "trains": trains,
        "analysis": {
            "speeds_kmh": {"from": 200, "to": 300, "step": 50},
            "max_line_speed_kmh": 250,
            "model": "corrected_moving_load",
            "cross_check": "none",
            "standards": ["EN1991-2", "EN1990-A2"],
            **analysis,
        },
    }


@pytest.fixture(scope="module")
def girder_report():
    d = _project(
        {"spans_m": [30.0, 40.0, 30.0], "EI_Nm2": 2.5e11, "mass_kg_per_m": 20000.0, "n_modes": 3},
        [{"name": "HSLM-A1"}],
    )
    return bridgecheck.check(project_from_mapping(d), executor="serial")


def _text(path) -> str:
    return re.sub(r"\s+", " ", " ".join(p.extract_text() for p in pypdf.PdfReader(str(path)).pages))


def test_pdf_has_the_per_span_and_per_pier_tables(girder_report, tmp_path):
    out = tmp_path / "r.pdf"
    write_report(girder_report, out)
    text = _text(out)
    for needle in ("Spans and piers", "Results per span", "Results per pier", "The girder"):
        assert needle in text, needle
    rows = girder_report.sweeps
    rows = rows[rows["model"] == "corrected_moving_load"]
    hog = rows["pier_2_max_moment_knm"].max()
    assert f"{hog:.4g}".replace("e+0", "e+") in text or f"{hog:.0f}" in text
    assert "HSLM-A1 @" in text


def test_html_chapter_has_three_figures_and_the_mode_table(girder_report):
    html = render_html(girder_report)
    chapter = html[html.index('id="spans"') :]
    chapter = chapter[: chapter.index("</section>")]
    # girder, mode shapes, envelopes along the girder (no car-body study: HSLM has no vehicle)
    assert chapter.count("<svg ") == 3
    assert "significant" in chapter and "Results per pier" in chapter


def test_one_span_has_no_spans_chapter():
    d = _project(
        {"span_m": 20.0, "E_Pa": 3.45e10, "I_m4": 0.8, "mass_kg_per_m": 17000.0},
        [{"name": "HSLM-A1"}],
    )
    rep = bridgecheck.check(project_from_mapping(d), executor="serial")
    assert 'id="spans"' not in render_html(rep)


@pytest.mark.slow
def test_viaduct_report_shows_the_car_body_convergence(tmp_path):
    d = _project(
        {
            "spans_m": [32.0] * 3,
            "continuity": "simple",
            "E_Pa": 3.55e10,
            "I_m4": 11.092,
            "mass_kg_per_m": 38600.0,
            "n_modes": 2,
        },
        [{"name": "CRH3", "cars": 2}],
        speeds_kmh={"from": 200, "to": 260, "step": 30},
        cross_check="vbi",
    )
    d["cross_check"] = {"step_kmh": 20.0, "orders": 2}
    proj = project_from_mapping(d)
    rep = bridgecheck.check(proj, executor="serial")
    s = rep.span_study
    assert s is not None and s.n_spans == (1, 2, 3, 6)
    # independent decks: the deck maximum does not change with the count (1 %: the vehicle's
    # carried oscillation changes the contact forces a little, validation §9)
    deck = s.max_deck_displacement_m
    assert max(deck) / min(deck) - 1 < 1e-2
    from bridgecheck.reporting.spans_context import spans_section

    (row,) = spans_section(rep, figures=False)["span_rows"]  # one deck stands for every span
    assert row["span"] == "1–3" and row["disp"] != "–" and row["daf"] != "–"
    out = tmp_path / "v.pdf"
    write_report(rep, out)
    text = _text(out)
    assert "Car-body acceleration against the number of spans" in text
    assert "ran once, on one deck" in text


@pytest.mark.parametrize(
    "name, spans, continuous",
    [
        ("continuous_40_56_40.toml", (40.0, 56.0, 40.0), True),
        ("viaduct_5x32.toml", (32.0,) * 5, False),
    ],
)
def test_multi_span_examples_load(name, spans, continuous):
    """The two examples (their full checks are timed by benchmarks/bench_spans.py)."""
    from pathlib import Path

    from bridgecheck.model.project import load_project

    root = Path(__file__).resolve().parents[2]
    p = load_project(root / "examples" / name)
    assert p.bridge.spans == spans and p.bridge.is_continuous is continuous
    assert name in (root / "README.md").read_text(encoding="utf-8")
    if continuous:
        assert [t.name for t in p.trains] == [f"HSLM-A{i}" for i in range(1, 11)]
