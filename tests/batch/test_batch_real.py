"""End to end with the real ``bridgecheck.check`` and ``write_report`` (short speed ranges).

- serial, a 2-worker local process pool and a 2-worker Dask LocalCluster write byte-identical
  result.json and summary.csv files with the real solvers and rule packs;
- the summary block of each result agrees with the CheckResults stored next to it (recomputed
  here from the JSON, independently of summarise_report);
- one bridge with the real PDF report: the PDF opens and holds the rule ids of its result file;
  a rerun skips it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bridgecheck.batch.runner import run_batch
from bridgecheck.runtime.executors import (
    ExecutorSpec,
    SerialExecutor,
    dask_available,
    open_executor,
)

HEADER = (
    "id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains,"
    "speeds_kmh,speed_step_kmh,model,standards"
)
ROWS = [
    "R12,12,1.5e10,10,0.015,ballasted,160,HSLM-A1;HSLM-A2,180..200,2,moving_load,EN1991-2;EN1990-A2",
    "R20,20,5e10,6,0.01,ballastless,160,HSLM-A4;CRH3:4,180..200,2,moving_load,",
    "R30,30,2.4e11,4.5,0.01,ballasted,160,HSLM-A7,170..200,3,,EN1991-2",
]


def _inv(d: Path, rows: list[str]) -> Path:
    p = d / "inv.csv"
    p.write_text("\n".join([HEADER, *rows]) + "\n")
    return p


def _files(out: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name in ("result.json", "summary.csv")
    }


def test_real_check_is_bit_identical_on_every_backend(tmp_path: Path) -> None:
    inv = _inv(tmp_path, ROWS)
    runs: dict[str, dict[str, bytes]] = {}
    s = run_batch(
        inv, tmp_path / "serial", executor=SerialExecutor(), report_format=None, summary_pdf=False
    )
    assert [o.state for o in s.outcomes] == ["checked"] * 3, [o.error for o in s.outcomes]
    runs["serial"] = _files(tmp_path / "serial")
    with open_executor(ExecutorSpec("process", workers=2)) as ex:
        run_batch(inv, tmp_path / "pool", executor=ex, report_format=None, summary_pdf=False)
    runs["pool"] = _files(tmp_path / "pool")
    ok, why = dask_available()
    if ok:
        with open_executor(ExecutorSpec("dask", workers=2)) as ex:
            run_batch(inv, tmp_path / "dask", executor=ex, report_format=None, summary_pdf=False)
        runs["dask"] = _files(tmp_path / "dask")
    assert len(runs["serial"]) == 4
    for name, files in runs.items():
        assert files == runs["serial"], name  # bytes, no tolerance
    if not ok:
        pytest.skip(f"pool == serial checked; Dask part skipped: {why}")


def test_result_summary_agrees_with_its_results(tmp_path: Path) -> None:
    inv = _inv(tmp_path, ROWS[:2])
    run_batch(inv, tmp_path, executor=SerialExecutor(), report_format=None, summary_pdf=False)
    for rid in ("R12", "R20"):
        doc = json.loads((tmp_path / rid / "result.json").read_text())
        res = doc["results"]
        assert res, "the real rule packs produced results"
        util = [
            r
            for r in res
            if r["utilisation"] is not None and r["status"] in ("pass", "fail", "warn")
        ]
        top = max(util, key=lambda r: r["utilisation"])
        assert doc["summary"]["governing_rule"] == top["rule_id"]
        assert doc["summary"]["governing_utilisation"] == top["utilisation"]
        if top["demand"] is not None and top["capacity"]:
            # utilisation = demand / capacity (or the inverse for '>=' checks): 1e-12 relative
            q = top["demand"] / top["capacity"]
            assert top["utilisation"] == pytest.approx(q, rel=1e-12) or top[
                "utilisation"
            ] == pytest.approx(1.0 / q, rel=1e-12)
        assert sorted(doc["summary"]["failing_rules"]) == sorted(
            r["rule_id"] for r in res if r["status"] == "fail"
        )
        worst = {"error": 4, "fail": 3, "warn": 2}
        expect = max((r["status"] for r in res), key=lambda s: worst.get(s, 0))
        assert doc["status"] == (expect if expect in worst else "pass")
        assert doc["n_speeds"] == 11 and doc["bridge"]["first_frequency_hz"] == pytest.approx(
            float(ROWS[0 if rid == "R12" else 1].split(",")[3]), rel=1e-12
        )


@pytest.mark.pdf
def test_real_pdf_report_end_to_end(tmp_path: Path) -> None:
    pypdf = pytest.importorskip("pypdf")
    inv = _inv(tmp_path, ROWS[:1])
    out = tmp_path / "out"
    s = run_batch(inv, out, executor=SerialExecutor(), report_format="pdf")
    assert s.outcomes[0].state == "checked", s.outcomes[0].error
    doc = json.loads((out / "R12" / "result.json").read_text())
    text = "".join(p.extract_text() for p in pypdf.PdfReader(out / "R12" / "report.pdf").pages)
    for r in doc["results"]:
        assert r["rule_id"] in text.replace("\n", "")
    summary = "".join(p.extract_text() for p in pypdf.PdfReader(out / "summary.pdf").pages)
    assert "R12" in summary and "Line check summary" in summary
    s2 = run_batch(inv, out, executor=SerialExecutor(), report_format="pdf")
    assert s2.outcomes[0].state == "skipped"


def test_progress_counts_passages_of_a_bridge_in_flight(tmp_path: Path) -> None:
    """On the local pool the progress passes on a bridge's passages while it is checked (its
    worker reports the share of its sweep tasks done): a record with part of the first
    bridge's passages and no bridge finished, never decreasing, below the bridge's total until
    it is recorded; the final record counts every passage."""
    rows = [
        "P1,20,5e10,6,0.01,ballasted,160,HSLM-A1..A10,150..400,5,moving_load,EN1991-2",
        "P2,12,1.5e10,10,0.015,ballasted,160,HSLM-A1..A3,150..300,5,moving_load,EN1991-2",
    ]
    seen: list[tuple[int, int, int]] = []
    s = run_batch(
        _inv(tmp_path, rows),
        tmp_path / "out",
        executor=None,  # the owned local pool: its workers report progress
        report_format=None,
        summary_pdf=False,
        progress=lambda p: seen.append((p.passages_done, p.bridges_done, p.passages_total)),
    )
    assert [o.state for o in s.outcomes] == ["checked", "checked"]
    total = seen[-1][2]
    assert seen[-1][:2] == (total, 2)
    done = [d for d, _, _ in seen]
    assert done == sorted(done)  # never decreasing
    assert any(0 < d < total and b == 0 for d, b, _ in seen), seen


def test_a_serial_batch_reports_per_bridge_only(tmp_path: Path) -> None:
    """Nothing runs in flight on the serial executor: every record counts finished bridges."""
    seen: list[tuple[int, int]] = []
    run_batch(
        _inv(tmp_path, ROWS[:2]),
        tmp_path / "out",
        executor=SerialExecutor(),
        report_format=None,
        summary_pdf=False,
        progress=lambda p: seen.append((p.passages_done, p.bridges_done)),
    )
    per_bridge = {b: d for d, b in seen}
    assert sorted(per_bridge) == [0, 1, 2] and per_bridge[0] == 0
