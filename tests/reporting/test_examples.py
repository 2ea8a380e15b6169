"""Every bundled example goes through the real pipeline (check() → write_report) into a PDF.

The speed range is reduced (coarser step, same bounds; VBI cross-check on the first order with a
20 km/h step) to keep the suite fast; the full run is timed by benchmarks/report_end_to_end.py.
"""

from __future__ import annotations

import re
import tomllib

import pypdf
import pytest

from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting import write_report

from _support.synthetic_report import EXAMPLES


def _reduced(name: str, step_kmh: float):
    path = EXAMPLES / name
    data = tomllib.loads(path.read_text())
    a = data["analysis"]
    if "speeds_kmh" in a:
        a["speeds_kmh"] = {**a["speeds_kmh"], "step": step_kmh}
    else:
        a["speeds_kmh"] = {"from": 144, "to": 1.2 * a["max_line_speed_kmh"], "step": step_kmh}
    if a.get("cross_check") == "vbi":  # VBI dominates the run time: one order, coarse band
        data["cross_check"] = {"step_kmh": 20.0, "orders": 1}
    if "irregularity" in data:  # the rough rail: 3 samples instead of 10
        data["irregularity"]["samples"] = 3
    return project_from_mapping(data, base_dir=path.parent, source_path=str(path))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "step"),
    [("crh3_32m.toml", 10.0), ("hslm_a_20m.toml", 4.0), ("crh3_32m_irregular.toml", 10.0)],
)
def test_example_renders_from_the_real_check(name, step, tmp_path):
    from bridgecheck import check

    project = _reduced(name, step)
    report = check(project, executor="serial")
    out = tmp_path / "report.pdf"
    write_report(report, out)
    reader = pypdf.PdfReader(str(out))
    text = re.sub(r"\s+", "", "\n".join(p.extract_text() for p in reader.pages))
    for r in report.results:
        assert re.sub(r"\s+", "", r.rule_id) in text, r.rule_id
        assert re.sub(r"\s+", "", str(r.clause)) in text, str(r.clause)
    for t in project.trains:
        assert re.sub(r"\s+", "", t.name) in text
    g = report.governing
    i = g["max_daf"].astype(float).idxmax()
    assert f"{g.at[i, 'max_daf']:.3f}" in text  # the governing design DAF is printed
    if project.analysis.cross_check == "vbi":
        assert "VBIcross-check" in text and report.cross_check is not None
    else:
        assert "NoVBIcross-checkwasrequested" in text
    if project.irregularity is not None:
        assert "Vehicleresponseontheirregulartrack" in text and report.irregular is not None
    html = tmp_path / "report.html"
    write_report(report, html, fmt="html")
    assert html.read_text().count("<svg ") >= 4
