"""The report's chapter on the mass, stiffness and damping bounds: what it shows, that its numbers
are the run's, and that a report without bounds has no such chapter."""

import re

import pytest

import bridgecheck
from bridgecheck.analysis.bounds import SUFFICIENCY
from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting.bounds_context import bounds_section
from bridgecheck.reporting.context import build_context
from bridgecheck.reporting.render import render_html

from _support.bounds_projects import SMALL, with_bounds

CHAPTER = "Mass, stiffness and damping bounds"
BOUNDS = {
    "ballast_share": 0.3,
    "ballast_density_kg_m3": [1700.0, 2100.0],
    "EI_Nm2": [2.5e10, 3.0e10],
    "damping_ratio": [0.008, 0.012],
}


@pytest.fixture(scope="module")
def report():
    return bridgecheck.check(project_from_mapping(with_bounds(BOUNDS)), executor="serial")


@pytest.fixture(scope="module")
def html(report):
    return render_html(report)


def test_the_chapter_shows_cases_envelope_figures_and_the_governing_case_of_each_check(
    report, html
):
    assert html.count(f"{CHAPTER}</a>") == 1  # in the contents
    assert f"</span> {CHAPTER}</h1>" in html
    for case in report.bounds.cases:
        assert case.name in html
    assert 'aria-label="design DAF and deck acceleration of every case against speed"' in html
    assert 'aria-label="sensitivity of the governing quantities to each bounded input"' in html
    assert SUFFICIENCY.split(";")[0] in html
    for g in report.bounds.governing.values():
        assert g["case"] in html
    # every check is listed with the case that governs it
    section = html[html.index(f"</span> {CHAPTER}</h1>") :]
    for r, case in zip(report.results, report.bounds.result_cases, strict=True):
        assert re.search(rf"{re.escape(r.rule_id)}</td><td>{r.status}</td><td>[^<]*", section)
        assert case.describe() in section
    assert "unverified" in section  # the ballast defaults are tagged L


def test_the_chapter_numbers_are_the_runs(report):
    ctx = bounds_section(report, with_figures=False)
    table = report.bounds.case_table.set_index("case")
    rows = {r["name"]: r for r in ctx["cases"]}
    for name, r in rows.items():
        assert float(r["daf"]) == pytest.approx(table.loc[name, "max_daf"], abs=5e-4)  # 3 decimals
    sens = report.bounds.sensitivity
    mass = sens[(sens["quantity"] == "max_acceleration_ms2") & (sens["input"] == "mass_kg_per_m")]
    assert mass["lower"].iloc[0] == table.loc["lower-bound mass", "max_acceleration_ms2"]
    assert mass["upper"].iloc[0] == table.loc["upper-bound mass", "max_acceleration_ms2"]
    damping = sens[sens["input"] == "damping_ratio"]
    assert damping["upper"].isna().all()  # the upper damping bound is not run
    assert {d["key"] for d in ctx["data_values"]} == {
        "en1991-2/mass_bounds.ballast_unit_weight",
        "en1991-2/mass_bounds.ballast_depth_deviation",
    }
    assert ctx["ballast"] and ctx["unverified"]


def test_the_design_values_and_the_appendix_cover_the_bounds(report, html):
    gov = report.governing.iloc[0]
    cases = report.bounds.case_table.set_index("case")
    assert gov["max_daf"] == cases["max_daf"].max()
    assert gov["daf_case"] == cases["max_daf"].idxmax()
    keys = {d.key for d in report.data_values}
    assert "en1991-2/mass_bounds.ballast_unit_weight" in keys
    assert "Design values are maxima over the" in html


def test_a_report_without_bounds_has_no_bounds_chapter():
    rep = bridgecheck.check(project_from_mapping(SMALL), executor="serial")
    assert build_context(rep, figures=False)["bounds"] == {"ran": False}
    assert CHAPTER not in render_html(rep, figures=False)
