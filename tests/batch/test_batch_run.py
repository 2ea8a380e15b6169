"""Batch runs with a fake check: resumability, atomic writes, bad rows, killed workers, CLI."""

from __future__ import annotations

import errno
import io
import json
import os
import shutil
from pathlib import Path
from typing import Any

import pytest

from bridgecheck.batch import hashing, outputs, task
from bridgecheck.batch.hashing import canonical_json
from bridgecheck.batch.layout import TMP_PREFIX
from bridgecheck.batch.outcomes import BatchSummary
from bridgecheck.batch.outputs import atomic_write_bytes
from bridgecheck.batch.runner import run_batch
from bridgecheck.cli.app import main
from bridgecheck.cli.batch import ProgressLine
from bridgecheck.runtime.executors import SerialExecutor

from _support.batch_fakes import CALLS_DIR_ENV, fake_check, fake_render

HEADER = "id,name,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains"


def _row(
    i: str, name: str = "", span: float = 20.0, trains: str = "HSLM-A1..A3", f1: float = 6.0
) -> str:
    return f"{i},{name or 'bridge ' + i},{span},5e10,{f1},0.01,ballasted,200,{trains}"


def _inventory(tmp_path: Path, rows: list[str], name: str = "inv.csv") -> Path:
    p = tmp_path / name
    p.write_text("\n".join([HEADER, *rows]) + "\n", encoding="utf-8")
    return p


ROWS = [
    _row("A", span=12.0, f1=9.0),
    _row("B"),
    _row("C", span=30.0, f1=4.0, trains="HSLM-A4;CRH3:8"),
]


def _run(inv: Path, out: Path, **kw: Any) -> BatchSummary:
    kw.setdefault("executor", SerialExecutor())
    return run_batch(inv, out, check_fn=fake_check, render_fn=fake_render, **kw)


def _calls(d: Path) -> list[str]:
    return sorted(p.name.split(".")[0] for p in d.iterdir())


def _no_temp_files(root: Path) -> bool:
    return not list(root.rglob(f"{TMP_PREFIX}*"))


@pytest.fixture
def calls(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    d = tmp_path / "calls"
    d.mkdir()
    monkeypatch.setenv(CALLS_DIR_ENV, str(d))
    return d


def test_run_writes_every_output_and_rerun_skips_everything(tmp_path: Path, calls: Path) -> None:
    inv, out = _inventory(tmp_path, ROWS), tmp_path / "out"
    s1 = _run(inv, out)
    assert [o.state for o in s1.outcomes] == ["checked"] * 3
    assert s1.exit_code == 0
    for i in "ABC":
        doc = json.loads((out / i / "result.json").read_text())
        assert doc["id"] == i and doc["status"] == "pass"
        assert {r["rule_id"] for r in doc["results"]} == {"FAKE:deflection", "FAKE:frequency"}
        assert (out / i / "report.pdf").read_bytes().startswith(b"%FAKE-pdf")
        man = json.loads((out / i / "manifest.json").read_text())
        assert set(man["outputs"]) == {"result.json", "report.pdf"}
        assert "finished_utc" in man  # timestamps live in the manifest only ...
        assert "utc" not in (out / i / "result.json").read_text()  # ... never in results
    assert _calls(calls) == ["A", "B", "C"]
    csv1 = (out / "summary.csv").read_bytes()
    s2 = _run(inv, out)
    assert [o.state for o in s2.outcomes] == ["skipped"] * 3
    assert _calls(calls) == ["A", "B", "C"]  # the check did not run again
    assert (out / "summary.csv").read_bytes() == csv1  # same summary from the stored results
    assert (out / "summary.pdf").read_bytes().startswith(b"%PDF")


def test_changed_row_and_deleted_or_corrupt_output_are_redone(tmp_path: Path, calls: Path) -> None:
    out = tmp_path / "out"
    _run(_inventory(tmp_path, ROWS), out)
    for f in calls.iterdir():
        f.unlink()
    # one row changed (damping 0.01 → 0.012), one report deleted, one result truncated
    rows = [ROWS[0].replace(",0.01,", ",0.012,"), ROWS[1], ROWS[2]]
    inv2 = _inventory(tmp_path, rows, "inv2.csv")
    (out / "B" / "report.pdf").unlink()
    res_c = out / "C" / "result.json"
    res_c.write_bytes(res_c.read_bytes()[:50])
    s = _run(inv2, out)
    assert {o.id: o.state for o in s.outcomes} == {"A": "checked", "B": "checked", "C": "checked"}
    assert _calls(calls) == ["A", "B", "C"]
    for f in calls.iterdir():
        f.unlink()
    (out / "A" / "manifest.json").unlink()  # interrupted before the manifest: redo only A
    s = _run(inv2, out)
    assert {o.id: o.state for o in s.outcomes} == {"A": "checked", "B": "skipped", "C": "skipped"}
    assert _calls(calls) == ["A"]
    # asking for a report format that was never written redoes every bridge
    s = _run(inv2, out, report_format="html")
    assert all(o.state == "checked" for o in s.outcomes)


def test_full_disk_mid_write_leaves_no_partial_file(
    tmp_path: Path, calls: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    inv, out = _inventory(tmp_path, ROWS), tmp_path / "out"
    _run(inv, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    # the inputs change (new version of the rule data), then the disk fills up while the 2nd
    # bridge's result is being written
    monkeypatch.setattr(hashing, "standards_digest", lambda: "new standards data")
    real_replace = os.replace
    n = {"calls": 0}

    def replace_fails(src: str, dst: str) -> None:
        n["calls"] += 1
        if n["calls"] == 4:  # A: result, report, manifest; B: result → ENOSPC
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace_fails)
    s = _run(inv, out, summary_pdf=False)
    assert s.aborted and s.exit_code == 3
    states = {o.id: o.state for o in s.outcomes}
    assert states == {"A": "checked", "B": "error", "C": "not_run"}
    assert "No space left" in next(o.error for o in s.outcomes if o.id == "B")
    assert _no_temp_files(out)
    # B keeps its previous complete result (the old content, byte for byte), C is untouched
    for p in (out / "B" / "result.json", out / "C" / "result.json", out / "C" / "report.pdf"):
        assert p.read_bytes() == before[p]
    monkeypatch.setattr(os, "replace", real_replace)
    for f in calls.iterdir():
        f.unlink()
    s = _run(inv, out)
    assert {o.id: o.state for o in s.outcomes} == {"A": "skipped", "B": "checked", "C": "checked"}
    assert _calls(calls) == ["B", "C"]


def test_ctrl_c_mid_write_keeps_finished_bridges(
    tmp_path: Path, calls: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    inv, out = _inventory(tmp_path, ROWS), tmp_path / "out"
    real_fsync = os.fsync
    n = {"calls": 0}

    def fsync_interrupted(fd: int) -> None:
        n["calls"] += 1
        if n["calls"] == 5:  # in the middle of B's report
            raise KeyboardInterrupt
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync_interrupted)
    with pytest.raises(KeyboardInterrupt):
        _run(inv, out, summary_pdf=False)
    monkeypatch.setattr(os, "fsync", real_fsync)
    assert _no_temp_files(out)
    assert (out / "A" / "manifest.json").exists()
    assert not (out / "B" / "manifest.json").exists() and not (out / "B" / "report.pdf").exists()
    assert not (out / "C").exists()
    summary = (out / "summary.csv").read_text()  # written on the way out
    assert ",not_run," in summary and "interrupted" in summary
    for f in calls.iterdir():
        f.unlink()
    s = _run(inv, out)
    assert {o.id: o.state for o in s.outcomes} == {"A": "skipped", "B": "checked", "C": "checked"}
    assert _calls(calls) == ["B", "C"]


def test_stop_right_after_a_manifest_counts_that_bridge_done(
    tmp_path: Path, calls: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C between B's manifest landing and the progress record of B: the stop line counts
    what the disk holds (2 bridges; the progress record said 1, which failed on CI)."""
    from bridgecheck.batch.inventory import load_inventory
    from bridgecheck.cli.batch import stop_detail

    inv, out = _inventory(tmp_path, ROWS), tmp_path / "out"
    real_replace = os.replace

    def replace_then_interrupt(src: Any, dst: Any) -> None:
        real_replace(src, dst)
        if Path(dst) == out / "B" / "manifest.json":
            raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", replace_then_interrupt)
    seen: list[int] = []
    with pytest.raises(KeyboardInterrupt):
        _run(inv, out, summary_pdf=False, progress=lambda p: seen.append(p.bridges_done))
    monkeypatch.setattr(os, "replace", real_replace)
    assert seen[-1] == 1  # the last progress record predates B's manifest
    rows = load_inventory(inv, check_fn=fake_check).rows
    engine = hashing.check_fn_name(fake_check)
    assert stop_detail(rows, str(out), "pdf", engine).startswith("2 of 3 bridges done, kept in ")
    (out / "A" / "report.pdf").write_bytes(b"changed")  # a cheap count: manifests, not digests
    assert outputs.bridges_done(rows, out, "pdf", engine) == 2
    assert outputs.bridges_done(rows, out, "html", engine) == 0  # no report of that format
    assert stop_detail(rows, str(out), "pdf").startswith("0 of 3")  # another engine's manifests


def test_atomic_write_failure_keeps_old_content(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "f.json"
    atomic_write_bytes(target, b"old")

    class Boom(Exception):
        pass

    def fail(*_a: object) -> None:
        raise Boom

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(Boom):
        atomic_write_bytes(target, b"new content that never lands")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]
    # stale temporary files of a SIGKILLed run are removed by the next run
    (tmp_path / f"{TMP_PREFIX}result.json.x.tmp").write_bytes(b"partial")
    outputs.clean_temp(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]


def test_bad_rows_and_failing_bridges_do_not_stop_the_others(tmp_path: Path) -> None:
    rows = [
        _row("OK1"),
        _row("BADSPAN", span=-3),
        _row("BOOM", name="boom here"),
        _row("BUG", name="a bug"),
        _row("NOREPORT", name="badreport"),
        _row("XSS", name="x").replace("ballasted", '"<img src=file:///etc/passwd>"'),
        _row("OK2", span=8.0, f1=15.0),
    ]
    out = tmp_path / "out"
    s = _run(_inventory(tmp_path, rows), out)
    by = {o.id: o for o in s.outcomes}
    assert by["OK1"].state == by["OK2"].state == "checked"
    assert by["BADSPAN"].state == "input_error" and "column span_m" in by["BADSPAN"].error
    assert by["BOOM"].state == "error" and "SolverError" in by["BOOM"].error
    assert by["BUG"].state == "error" and "ZeroDivisionError" in by["BUG"].error
    assert by["NOREPORT"].state == "error" and "fake renderer broke" in by["NOREPORT"].error
    assert (out / "NOREPORT" / "result.json").exists()  # results kept ...
    assert not (out / "NOREPORT" / "manifest.json").exists()  # ... but incomplete: redone next
    assert by["XSS"].state == "input_error"
    assert s.exit_code == 1
    csv_text = (out / "summary.csv").read_text()
    for i in ("BADSPAN", "BOOM", "BUG", "NOREPORT", "XSS"):
        assert i in csv_text
    # ranked by governing utilisation, highest first; only bridges with results are ranked
    ranked = [ln.split(",")[1] for ln in csv_text.splitlines()[1:] if ln.split(",")[0]]
    utils = [float(ln.split(",")[5]) for ln in csv_text.splitlines()[1:] if ln.split(",")[0]]
    assert utils == sorted(utils, reverse=True) and set(ranked) == {"OK1", "OK2"}
    pypdf = pytest.importorskip("pypdf")
    text = "".join(pg.extract_text() for pg in pypdf.PdfReader(out / "summary.pdf").pages)
    assert "BADSPAN" in text and "SolverError" in text
    assert "<img src=file:///etc/passwd>" in text.replace("\n", "")  # literal text, not markup


def test_killed_worker_restarts_the_pool_and_finishes(
    tmp_path: Path, calls: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    crash = tmp_path / "crash"
    crash.mkdir()
    monkeypatch.setenv("BRIDGECHECK_TEST_CRASH_DIR", str(crash))
    rows = [_row("A"), _row("DIES", name="crash-once"), _row("C")]
    out = tmp_path / "out"
    s = run_batch(
        _inventory(tmp_path, rows),
        out,
        executor=None,
        check_fn=fake_check,
        render_fn=fake_render,
        summary_pdf=False,
    )
    assert (crash / "DIES").exists()  # the worker really died once
    assert [o.state for o in s.outcomes] == ["checked"] * 3
    assert _no_temp_files(out)


def test_bridge_that_always_kills_its_worker_is_isolated(tmp_path: Path) -> None:
    """The bridges in flight when a worker died are rerun one at a time; the one that kills its
    worker alone is reported, every other bridge is checked."""
    rows = [_row("A"), _row("POISON", name="crash-always"), _row("C"), _row("D"), _row("E")]
    out = tmp_path / "out"
    s = run_batch(
        _inventory(tmp_path, rows),
        out,
        executor=None,
        check_fn=fake_check,
        render_fn=fake_render,
        summary_pdf=False,
    )
    by = {o.id: o for o in s.outcomes}
    assert {i: o.state for i, o in by.items()} == {
        "A": "checked",
        "POISON": "error",
        "C": "checked",
        "D": "checked",
        "E": "checked",
    }
    assert "died while checking this bridge alone" in by["POISON"].error
    assert not (out / "POISON").exists() and _no_temp_files(out)


def test_progress_reports_passages(tmp_path: Path) -> None:
    seen = []
    _run(_inventory(tmp_path, ROWS), tmp_path / "out", progress=seen.append, summary_pdf=False)
    # trains × speeds: 144 .. 1.2 × 200 = 240 km/h at 1 km/h is 97 speeds; 3 + 3 + 2 trains
    total = seen[-1].passages_total
    assert total == (3 + 3 + 2) * 97
    done = [p.passages_done for p in seen]
    assert done == sorted(done) and done[-1] == total
    assert seen[-1].bridges_done == seen[-1].bridges_total == 3
    assert seen[-1].eta_s == 0.0
    # every bridge reports the seconds of its check and of its report, measured in the worker
    finished = [p for p in seen if p.last_id]  # (a round starts with an empty record)
    assert [p.last_id for p in finished] == ["A", "B", "C"]
    assert all(p.last_timings["check_s"] >= 0 <= p.last_timings["report_s"] for p in finished)


def test_progress_line_only_on_a_tty() -> None:
    from bridgecheck.batch.outcomes import BatchProgress

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    quiet_stream, tty = io.StringIO(), Tty()
    p = BatchProgress(500, 1000, 1, 2, 10.0)
    ProgressLine(quiet_stream)(p)
    ProgressLine(Tty(), quiet=True)(p)
    line = ProgressLine(tty)
    line(p)
    assert quiet_stream.getvalue() == ""
    out = tty.getvalue()
    # 500 of 1000 passages in 10 s: 50 passages/s, 10 s left
    assert "500/1000" in out and "50.0 passages/s" in out and "left 00:10" in out
    # the last finished bridge and its check and report seconds in the worker
    tty2 = Tty()
    ProgressLine(tty2)(
        BatchProgress(500, 1000, 1, 2, 10.0, "L0007", {"check_s": 1.44, "report_s": 2.06})
    )
    assert "| L0007 1.4 s + report 2.1 s" in tty2.getvalue()


def test_cli_batch_exit_codes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # the CLI's default check replaced (it also takes the key its progress is reported under)
    monkeypatch.setattr(task, "_default_check", lambda p, executor=None, **_: fake_check(p))
    monkeypatch.setattr(task, "_default_render", fake_render)
    inv = _inventory(tmp_path, ROWS)
    out = tmp_path / "cli_out"
    assert main(["batch", str(inv), "-o", str(out), "--serial", "--quiet", "--no-summary-pdf"]) == 0
    assert "3 checked" in capsys.readouterr().out
    assert main(["batch", str(inv), "-o", str(out), "--serial", "--no-summary-pdf"]) == 0
    assert "3 unchanged" in capsys.readouterr().out
    bad = _inventory(tmp_path, [*ROWS, _row("D", span=-1)], "bad.csv")
    assert main(["batch", str(bad), "-o", str(out), "--serial", "-q", "--no-summary-pdf"]) == 1
    hdr = tmp_path / "hdr.csv"
    hdr.write_text("id,spam\nA,1\n")
    assert main(["batch", str(hdr), "-o", str(out), "--serial"]) == 2
    err = capsys.readouterr().err
    assert "bridgecheck: error:" in err and "spam" in err and "Traceback" not in err
    assert main(["batch", str(inv), "-o", str(out), "--workers", "0"]) == 2


def test_canonical_json_is_stable() -> None:
    import numpy as np

    a = canonical_json(
        {
            "b": np.float64(0.1) + np.float64(0.2),
            "a": [np.int64(3), float("nan")],
            "c": {2: np.bool_(True)},
        }
    )
    assert a == (
        '{\n "a": [\n  3,\n  null\n ],\n "b": 0.30000000000000004,\n "c": {\n  "2": true\n }\n}\n'
    )


def test_example_inventory_with_the_fake_check(tmp_path: Path) -> None:
    example = Path(__file__).resolve().parents[2] / "examples" / "line_inventory.csv"
    shutil.copy(example, tmp_path / "line.csv")
    s = _run(tmp_path / "line.csv", tmp_path / "out", report_format=None, summary_pdf=False)
    assert [o.state for o in s.outcomes] == ["checked"] * 6
