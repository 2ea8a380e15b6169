"""How fast every command stops on Ctrl-C / SIGTERM, and how fast orphaned workers go (Linux).

Usage::

    python benchmarks/bench_signals.py            # every case once
    python benchmarks/bench_signals.py --repeat 3

Each case starts the real ``bridgecheck`` command in a subprocess (its own session and TMPDIR, as
the tests in tests/robustness/ do), sends the signal well inside the work, and prints: exit status,
seconds from the signal to the exit (target ≤ 1 s), the stderr lines, whether a worker outlived it
and whether a temporary file is left. The last case kills a batch with SIGKILL and prints how long
its workers outlive it (target: gone within 5 s). Timings are of one shared machine: noisy.
"""

from __future__ import annotations

import argparse
import shutil
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from _support.processes import Run, alive, start, wait_for  # noqa: E402  (the tests' helper)

EXAMPLE = ROOT / "examples" / "crh3_32m.toml"
INVENTORY = """\
id,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains,speeds_kmh,speed_step_kmh,model,standards
K1,12,1.5e10,10,0.015,ballasted,160,HSLM-A1..A10,150..400,2,moving_load,EN1991-2;EN1990-A2
K2,20,5e10,6,0.01,ballastless,160,HSLM-A1..A10,150..400,2,moving_load,EN1991-2;EN1990-A2
K3,30,2.4e11,4.5,0.01,ballasted,160,HSLM-A1..A10,150..400,2,moving_load,EN1991-2
K4,25,1.2e11,5,0.01,ballasted,160,HSLM-A1..A10,150..400,2,moving_load,EN1991-2
"""
VBI = ["sweep", "p.toml", "--model", "vbi", "--speeds", "50:500:1", "--out", "s.csv", "--quiet"]
BATCH = ["batch", "inv.csv", "-o", "out", "--workers", "2", "--no-report", "--no-summary-pdf", "-q"]


def _after_workers(run: Run, extra_s: float) -> None:
    wait_for(lambda: len(run.watch_workers()) >= 2, 60.0)
    time.sleep(extra_s)


def _in_report(run: Run) -> None:
    _after_workers(run, 0.0)
    wait_for(lambda: not run.watch_workers() or run.proc.poll() is not None, 90.0)
    wait_for(lambda: (run.folder / "r.json").exists() or run.proc.poll() is not None, 90.0)
    time.sleep(0.3)


def _first_bridge(run: Run) -> None:
    wait_for(lambda: any((run.folder / "out").glob("*/manifest.json")), 120.0)


#: name -> (arguments, signal, to the whole group, SIGINT ignored at start, when to signal)
CASES: dict[str, tuple[list[str], int, bool, bool, Callable[[Run], None]]] = {
    "check, in the sweeps": (
        ["check", "p.toml", "-o", "r.pdf", "--quiet"],
        signal.SIGINT,
        False,
        False,
        lambda r: _after_workers(r, 0.5),
    ),
    "check, background job (SIGINT ignored)": (
        ["check", "p.toml", "-o", "r.pdf", "--quiet"],
        signal.SIGINT,
        False,
        True,
        lambda r: _after_workers(r, 0.5),
    ),
    "check, in the PDF": (
        ["check", "p.toml", "-o", "r.pdf", "--json", "r.json", "--quiet"],
        signal.SIGTERM,
        False,
        False,
        _in_report,
    ),
    "sweep vbi, Ctrl-C to the group": (
        VBI,
        signal.SIGINT,
        True,
        False,
        lambda r: _after_workers(r, 1.0),
    ),
    "sweep vbi --serial": (
        # four times the speeds: the serial sweep on the compiled kernel's threads would
        # otherwise be over (and the process tearing down) when the signal comes
        [*VBI[:5], "50:500:0.25", *VBI[6:], "--serial"],
        signal.SIGINT,
        False,
        False,
        lambda r: time.sleep(4.0),
    ),
    "study paper --quick": (
        ["study", "paper", "--quick", "-o", "st.pdf", "--quiet"],
        signal.SIGTERM,
        False,
        False,
        lambda r: _after_workers(r, 0.5),
    ),
    "batch, pool of 2": (BATCH, signal.SIGINT, False, False, _first_bridge),
}


def _prepare(folder: Path) -> None:
    shutil.copy(EXAMPLE, folder / "p.toml")
    (folder / "inv.csv").write_text(INVENTORY)


def _one(name: str, folder: Path) -> str:
    args, sig, group, ignored, when = CASES[name]
    _prepare(folder)
    run = start(args, folder, sigint_ignored=ignored)
    when(run)
    if run.proc.poll() is not None:
        return f"{name:<42} finished before the signal (make the job longer)"
    run.send(sig, group=group)
    status = run.wait()
    time.sleep(0.2)
    survivors = run.surviving_workers()
    run.stop_survivors()
    lines = run.stderr().strip().splitlines()
    return (
        f"{name:<42} status {status:3d}  {run.exited_after_s:5.2f} s  "
        f"workers {len(run.workers)} left {len(survivors)}  temp files {len(run.temp_files())}  "
        f"{len(lines)} line(s): {lines[0] if lines else ''}"
    )


def _killed(folder: Path) -> str:
    _prepare(folder)
    run = start(BATCH, folder)
    _first_bridge(run)
    workers = run.watch_workers()
    run.proc.kill()
    run.proc.wait()
    t0 = time.monotonic()
    gone = wait_for(lambda: not any(alive(p) for p in workers), 10.0, poll_s=0.01)
    dt = time.monotonic() - t0
    run.stop_survivors()
    state = f"gone after {dt:.2f} s" if gone else "STILL ALIVE after 10 s"
    return f"{'batch, kill -9 of the parent':<42} {len(workers)} workers {state}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    for _ in range(args.repeat):
        for name in CASES:
            with tempfile.TemporaryDirectory(prefix="bench-signals-") as d:
                print(_one(name, Path(d)), flush=True)
        with tempfile.TemporaryDirectory(prefix="bench-signals-") as d:
            print(_killed(Path(d)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
