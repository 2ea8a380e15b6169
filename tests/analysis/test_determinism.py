"""Determinism (issue 8): the same inputs give bit-identical sweep CSV and check JSON, run twice
and on one process or a process pool; the HTML report is identical apart from the run's date
and wall-clock timings (normalised here). Comparisons are of bytes: no tolerance."""

from __future__ import annotations

import json
import re
from concurrent.futures import ProcessPoolExecutor

import pytest

from bridgecheck.analysis.pipeline import check
from bridgecheck.cli.app import main
from bridgecheck.cli.check import report_as_dict
from bridgecheck.model.project import load_project

from _support.projects import PROJECT_TOML

TWO_TRAINS = PROJECT_TOML.replace(
    'name = "HSLM-A1"', 'name = "HSLM-A1"\n[[trains]]\nname = "HSLM-A2"'
)


@pytest.fixture
def project_file(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text(TWO_TRAINS)
    return p


@pytest.mark.parametrize(
    "model,speeds", [("moving_load", "150:250:0.5"), ("moving_mass", "200:206:1")]
)
def test_sweep_csv_bit_identical_twice_and_serial_vs_pool(tmp_path, project_file, model, speeds):
    outs = []
    for k, extra in enumerate((["--serial"], ["--serial"], ["--workers", "2"])):
        out = tmp_path / f"s{k}.csv"
        assert (
            main(
                [
                    "sweep",
                    str(project_file),
                    "--model",
                    model,
                    "--speeds",
                    speeds,
                    "--quiet",
                    "--out",
                    str(out),
                ]
                + extra
            )
            == 0
        )
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    assert outs[0] == outs[2]
    assert outs[0].count(b"\n") == 1 + 2 * (201 if model == "moving_load" else 7)


def test_check_json_bit_identical_twice(tmp_path, project_file, capsys):
    outs = []
    for k in range(2):
        out = tmp_path / f"c{k}.json"
        assert main(["check", str(project_file), "--quiet", "--json", str(out)]) in (0, 1)
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    data = json.loads(outs[0])
    assert "created" not in data and "timings" not in data  # run metadata left out
    assert "executor" not in data["settings"]


def _normalise_html(text: str) -> str:
    text = re.sub(r"(<th>Date of the run</th><td>)[^<]*(</td>)", r"\1DATE\2", text)
    # the appendix's wall-clock table: "<td>stage_s</td><td class="num">0.0245</td>"
    return re.sub(r'(<td>[a-z0-9_\-]+_s</td><td class="num">)[^<]*(</td>)', r"\1T\2", text)


def test_check_serial_vs_pool_json_and_html(tmp_path, project_file):
    from bridgecheck.reporting.render import write_report

    project = load_project(project_file)
    serial = check(project, executor="serial")
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = check(project, executor=pool)
    a = json.dumps(report_as_dict(serial), indent=1, ensure_ascii=False)
    b = json.dumps(report_as_dict(pooled), indent=1, ensure_ascii=False)
    assert a == b
    ha, hb = tmp_path / "a.html", tmp_path / "b.html"
    write_report(serial, ha, fmt="html")
    write_report(pooled, hb, fmt="html")
    ta, tb = ha.read_text(encoding="utf-8"), hb.read_text(encoding="utf-8")
    na, nb = _normalise_html(ta), _normalise_html(tb)
    assert na.count("DATE") == 1 and na.count('class="num">T<') >= 3  # normalised what differs
    assert na == nb
