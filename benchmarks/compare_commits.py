"""Side by side: the same workloads on two commits, in one run, alternating.

    .venv/bin/python benchmarks/compare_commits.py [--old REV] [--new REV] [--repeat 3]
                                                   [--only NAME[,NAME...]]

Each commit is checked out into a temporary ``git worktree`` (detached, removed afterwards) and
every workload runs in a fresh Python process of this virtual environment with ``PYTHONPATH``
pointing at that checkout's ``src`` (each checkout finds its own ``standards/`` and
``templates/``). Runs alternate old, new, old, new … so that a change of machine load hits both
alike; the best of ``--repeat`` runs is reported with the ratio new / old (below 1 = faster).

Workloads use only names both commits have (the top-level API and the CLI):

- ``moving_load``: HSLM-A1…A10 envelope, 32 m paper span, 50–500 km/h at 1 km/h (4,510 passages),
  exact modal moving load, serial, in process (wall time of the sweep only);
- ``vbi``: 8-car CRH3, 451 speeds, 10 modes, dt = 1 ms, maxima only, in process (solve only);
- ``kernel_jit``: the cold compile of the time-stepping kernel, ``kernel.warm_up()`` in a fresh
  process with an empty numba cache (``NUMBA_CACHE_DIR`` a new folder);
- ``check_pdf``: ``bridgecheck check examples/crh3_32m.toml -o report.pdf`` (whole command);
- ``trains_list``: ``bridgecheck trains list`` (import and start-up);
- ``batch``: ``bridgecheck batch examples/line_inventory.csv -o DIR`` (whole command, fresh folder).

The defaults compare the last commit before the package layout was reorganised with ``HEAD``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The last commit of the flat layout (before the reorganisation into model/, analysis/, ...).
DEFAULT_OLD = "ad864dd"

MOVING_LOAD = """
import time
import numpy as np
from bridgecheck import Bridge, get_train, sweep_many
b = Bridge.from_parameters(span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898,
                           damping_ratio=0.02, n_modes=10)
trains = [get_train(f"HSLM-A{i}") for i in range(1, 11)]
v = np.arange(50.0, 501.0, 1.0)
sweep_many(b, trains[:1], v[:5], executor="serial")          # warm-up (imports, caches)
t0 = time.perf_counter()
sweep_many(b, trains, v, executor="serial")
print(time.perf_counter() - t0)
"""

VBI = """
import time
import numpy as np
from bridgecheck import Bridge, get_train
from bridgecheck.solvers import solve_many
from bridgecheck.solvers.base import SolverSettings
b = Bridge.from_parameters(span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898,
                           damping_ratio=0.02, n_modes=10)
t = get_train("CRH3", cars=8)
st = SolverSettings(time_step_s=1e-3, keep_histories=False)
v = np.arange(50.0, 501.0, 1.0) / 3.6
solve_many(b, t, v[:2], "vbi", st)                          # warm-up (imports, compile cache)
t0 = time.perf_counter()
solve_many(b, t, v, "vbi", st)
print(time.perf_counter() - t0)
"""


JIT = """
from bridgecheck.solvers.kernel import warm_up
print(warm_up())
"""


def _python(tree: Path, code: str, env_extra: dict[str, str] | None = None) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), **(env_extra or {})}
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def _command(tree: Path, args: list[str], ok: tuple[int, ...] = (0, 1)) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "bridgecheck.cli", *args],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
    )
    dt = time.perf_counter() - t0
    if out.returncode not in ok:
        raise RuntimeError(f"{args} failed in {tree}: {out.stderr.strip()[-400:]}")
    return dt


def workloads(scratch: Path) -> dict[str, Callable[[Path], float]]:
    def check_pdf(tree: Path) -> float:
        return _command(tree, ["check", "examples/crh3_32m.toml", "-o", str(scratch / "r.pdf")])

    def batch(tree: Path) -> float:
        out = scratch / f"batch-{time.monotonic_ns()}"
        return _command(tree, ["batch", "examples/line_inventory.csv", "-o", str(out), "--quiet"])

    def kernel_jit(tree: Path) -> float:
        cache = tempfile.mkdtemp(prefix="numba-", dir=scratch)
        return _python(tree, JIT, {"NUMBA_CACHE_DIR": cache})

    return {
        "moving_load": lambda tree: _python(tree, MOVING_LOAD),
        "vbi": lambda tree: _python(tree, VBI),
        "kernel_jit": kernel_jit,
        "check_pdf": check_pdf,
        "trains_list": lambda tree: _command(tree, ["trains", "list"], ok=(0,)),
        "batch": batch,
    }


def _worktree(rev: str, where: Path) -> Path:
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(where), rev], check=True
    )
    return where


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--old", default=DEFAULT_OLD)
    ap.add_argument("--new", default="HEAD")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated workload names")
    args = ap.parse_args()
    commits = {}
    for label, rev in (("old", args.old), ("new", args.new)):
        commits[label] = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", rev],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    scratch = Path(tempfile.mkdtemp(prefix="bc-compare-"))
    trees = {label: _worktree(rev, scratch / label) for label, rev in commits.items()}
    try:
        jobs = workloads(scratch)
        names = [n for n in jobs if not args.only or n in args.only.split(",")]
        print(f"old = {commits['old']}, new = {commits['new']}; best of {args.repeat}, alternating")
        print(f"load average before: {os.getloadavg()}")
        print(f"{'workload':<12} {'old [s]':>9} {'new [s]':>9} {'new/old':>8}")
        for name in names:
            best = {"old": float("inf"), "new": float("inf")}
            for _ in range(args.repeat):
                for label in ("old", "new"):
                    best[label] = min(best[label], jobs[name](trees[label]))
            print(
                f"{name:<12} {best['old']:9.3f} {best['new']:9.3f} {best['new'] / best['old']:8.2f}"
            )
        print(f"load average after: {os.getloadavg()}")
    finally:
        for tree in trees.values():
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=False
            )
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
