"""bridgecheck.check() end to end with the real solvers on a reduced paper case, and the CLI."""

import json

import numpy as np
import pytest

import bridgecheck
from bridgecheck.cli.app import main
from bridgecheck.model.project import project_from_mapping
from bridgecheck.rules.results import Status

from _support.projects import PAPER_GIRDER

BASE = {
    "bridge": dict(PAPER_GIRDER),
    "trains": [{"name": "CRH3", "cars": 8}],
    "analysis": {
        "speeds_kmh": {"from": 300, "to": 500, "step": 5},
        "max_line_speed_kmh": 350,
        "cross_check": "vbi",
        "standards": ["EN1991-2", "en 1990 a2", "UIC776-2", "TB10621"],
    },
    "cross_check": {"step_kmh": 20, "orders": 1},
    "solver": {"serial": True},
}


@pytest.fixture(scope="module")
def report():
    return bridgecheck.check(project_from_mapping(BASE))


def test_report_fields(report):
    ids = [r.rule_id for r in report.results]
    assert ids[:2] == ["paper:corrected-moving-load", "paper:vbi-cross-check"]
    assert len(ids) == len(set(ids)) == 2 + 8 + 4 + 2 + 6  # TB 10621: 6 rules with Sperling
    # the reduced grid starts at 300 km/h > 40 m/s: only the EN speed-range rule fails
    assert {r.rule_id for r in report.results if r.status is Status.FAIL} == {"en1991-2:6.4.6.2"}
    assert not any(r.status is Status.ERROR for r in report.results)
    sw = report.sweeps
    corr = sw[sw["model"] == "corrected_moving_load"]
    ml = sw[sw["model"] == "moving_load"].set_index("speed_kmh")
    v1 = 3.6 * 4.898 * 26.3
    inside = (corr["speed_kmh"] >= 0.9 * v1) & (corr["speed_kmh"] <= 1.05 * v1)
    assert (corr.loc[inside, "correction_factor"] == 1.10).all()
    assert (corr.loc[~inside, "correction_factor"] == 1.05).all()
    np.testing.assert_allclose(
        corr["daf"].to_numpy(),
        corr["correction_factor"].to_numpy() * ml.loc[corr["speed_kmh"], "daf"].to_numpy(),
        rtol=1e-12,
    )
    xc = report.cross_check
    assert set(xc["order"]) == {1} and len(xc) > 5
    np.testing.assert_allclose(
        xc["deviation_rate"], (xc["daf_corrected"] - xc["daf_vbi"]) / xc["daf_vbi"], rtol=1e-12
    )  # paper eq. (16)
    assert report.settings["corrected_model"]["factor_in_band"] == 1.10
    assert "paper" in report.settings["corrected_model"]["source"]
    assert {p.name for p in report.packs} >= {"en1991-2", "en1990-a2", "uic776-2", "tb10621"}
    assert any(d.confidence == "L" for d in report.data_values)
    assert all(r.unverified for r in report.results if r.pack == "tb10621")
    assert report.histories and all(h.time_s is not None for h in report.histories.values())
    assert report.timings["total_s"] > 0 and report.created
    assert list(report.governing["train"]) == ["CRH3"]


def test_hslm_cannot_be_cross_checked():
    proj = project_from_mapping(
        {
            **BASE,
            "trains": [{"name": "HSLM-A1"}],
            "analysis": {**BASE["analysis"], "standards": ["EN1990-A2"]},
        }
    )
    rep = bridgecheck.check(proj)
    xr = next(r for r in rep.results if r.rule_id == "paper:vbi-cross-check")
    assert xr.status is Status.NOT_APPLICABLE and "no vehicle data" in xr.note
    assert rep.cross_check is not None and len(rep.cross_check) == 0
    comfort = next(r for r in rep.results if r.rule_id == "en1990-a2:A2.4.4.3.1")
    assert comfort.status is Status.NOT_APPLICABLE


def test_cli_check_json_and_exit_codes(tmp_path, capsys):
    toml = tmp_path / "p.toml"
    toml.write_text("""
[bridge]
span_m = 32.0
E_Pa = 3.55e10
I_m4 = 11.092
first_frequency_hz = 4.898
type = "prestressed_concrete"
[[trains]]
name = "HSLM-A1"
[analysis]
speeds_kmh = { from = 140, to = 420, step = 20 }
max_line_speed_kmh = 350
standards = ["EN1991-2"]
[solver]
serial = true
""")
    out = tmp_path / "r.json"
    code = main(["check", str(toml), "--json", str(out), "--quiet"])
    data = json.loads(out.read_text())
    dmp = next(r for r in data["results"] if r["rule_id"] == "en1991-2:6.4.6.3.1")
    assert dmp["status"] == "fail"  # 2 % > Table 6.6 1.0 % for prestressed concrete
    assert code == 1
    bad = tmp_path / "bad.toml"
    bad.write_text(toml.read_text().replace('["EN1991-2"]', '["EN1991-3"]'))
    assert main(["check", str(bad), "--quiet"]) == 2
    assert "did you mean" in capsys.readouterr().err
    assert main(["rules", "list", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {"id", "clause", "pack", "distribution"} <= set(rows[0])
