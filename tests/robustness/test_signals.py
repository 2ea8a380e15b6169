"""Ctrl-C and SIGTERM stop every command at once, cleanly (the real CLI, in a subprocess).

For each case: exit status 130 (SIGINT) or 143 (SIGTERM); the process is gone within
:data:`STOP_BUDGET_S` + :data:`CI_MARGIN_S` of the signal (the margin is for the shared CI machine;
see tests/_support/processes.py); exactly one line on stderr, no traceback; no output file and no
temporary file (the command runs with its own TMPDIR); no worker process left.

Before the fix: ``check`` ignored SIGINT when started with SIGINT ignored, and took 1-5 s (the
pool's ``shutdown(wait=True)``) or wrote the report regardless (a KeyboardInterrupt swallowed
during the PDF); ``sweep --model vbi`` stopped only when the running chunks had finished (5-20 s);
a signal during the imports printed a traceback; SIGTERM left the pool's workers running.
"""

from __future__ import annotations

import shutil
import signal
import time
from pathlib import Path

import pytest

from _support.processes import assert_clean_stop, on_linux, start, wait_for

pytestmark = pytest.mark.skipif(not on_linux(), reason="reads the process tree from /proc")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "crh3_32m.toml"


@pytest.fixture
def example(tmp_path: Path) -> Path:
    shutil.copy(EXAMPLE, tmp_path / "p.toml")
    return tmp_path


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_check_stops_during_the_sweeps(example: Path, sig: int) -> None:
    run = start(["check", "p.toml", "-o", "report.pdf", "--json", "r.json", "--quiet"], example)
    run.wait_for_workers(2)
    time.sleep(0.5)  # well inside the sweeps
    run.send(sig)
    assert_clean_stop(run, sig, keep={"p.toml"})


def test_check_started_as_a_background_job_still_stops(example: Path) -> None:
    """A shell script's ``bridgecheck check ... &`` inherits SIGINT ignored; ``kill -INT`` must
    still stop it (it used to run on and write the report)."""
    run = start(["check", "p.toml", "-o", "report.pdf", "--quiet"], example, sigint_ignored=True)
    run.wait_for_workers(2)
    time.sleep(0.5)
    run.send(signal.SIGINT)
    assert_clean_stop(run, signal.SIGINT, keep={"p.toml"})


def test_check_stops_during_the_report(example: Path) -> None:
    """After the pool is gone: time histories, rules and the PDF run in the parent; the JSON,
    written before the report, goes too (the outputs of a check belong together)."""
    run = start(["check", "p.toml", "-o", "report.pdf", "--json", "r.json", "--quiet"], example)
    run.wait_for_workers(2)
    assert wait_for(lambda: not run.watch_workers() or run.proc.poll() is not None, 90.0)
    json_out = example / "r.json"
    assert wait_for(lambda: json_out.exists() or run.proc.poll() is not None, 90.0)
    assert run.proc.poll() is None, "finished before the report could be interrupted"
    time.sleep(0.3)  # inside the PDF rendering, which takes seconds
    run.send(signal.SIGINT)
    assert_clean_stop(run, signal.SIGINT, keep={"p.toml"})


def test_sweep_vbi_stops_on_a_ctrl_c_of_the_whole_group(example: Path) -> None:
    """A terminal's Ctrl-C reaches the workers too: they leave it to the parent."""
    args = ["sweep", "p.toml", "--model", "vbi", "--speeds", "50:500:1", "--out", "s.csv"]
    run = start([*args, "--quiet"], example)
    run.wait_for_workers(2)
    time.sleep(1.0)
    run.send(signal.SIGINT, group=True)
    assert_clean_stop(run, signal.SIGINT, keep={"p.toml"})


def test_serial_vbi_sweep_stops_although_compiled_loops_run_in_threads(example: Path) -> None:
    """No pool: the parent itself runs the compiled kernel in a thread pool, whose shutdown
    waits for loops that never return to the interpreter; the stop ends the process anyway."""
    # 4,501 speeds: ≈ 10 s of integration on an idle 2-core machine, ≈ 30 s loaded, so the
    # signal 4 s after the start always falls inside the integration (1 km/h steps finished
    # within the 4 s on an idle machine once the kernel got faster).
    args = ["sweep", "p.toml", "--model", "vbi", "--speeds", "50:500:0.1", "--out", "s.csv"]
    run = start([*args, "--serial", "--quiet"], example)
    time.sleep(4.0)  # imports done, integrating
    assert run.proc.poll() is None
    run.send(signal.SIGINT)
    assert_clean_stop(run, signal.SIGINT, keep={"p.toml"}, with_workers=False)


def test_study_stops(tmp_path: Path) -> None:
    run = start(["study", "paper", "--quick", "-o", "study.pdf", "--quiet"], tmp_path)
    run.wait_for_workers(2)
    time.sleep(0.5)
    run.send(signal.SIGTERM)
    assert_clean_stop(run, signal.SIGTERM)


@pytest.mark.parametrize("delay_s", [0.3, 0.6])
def test_a_signal_during_start_up_gives_one_line(tmp_path: Path, delay_s: float) -> None:
    """Imports and parsing are covered too: either the command finished, or one line."""
    run = start(["trains", "list"], tmp_path)
    wait_for(lambda: run.proc.poll() is not None, delay_s)
    run.send(signal.SIGINT)
    status = run.wait()
    err = run.stderr()
    assert "Traceback" not in err, err
    if status == 0:
        assert "CRH3" in run.stdout()
    else:
        assert status == 130 and err.strip() == "bridgecheck: interrupted (SIGINT)", err
