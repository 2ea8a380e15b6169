"""PDF report speed: one report warm in a process, and the cold ``bridgecheck check -o``.

Usage::

    python benchmarks/bench_report.py                      # warm PDFs + cold CLI, best of 3
    python benchmarks/bench_report.py --old-rev ad864dd    # cold CLI also on an older commit
    python benchmarks/bench_report.py --skip-cold --repeat 5

1. **Warm PDF** (``write_report`` of a report in a process that has already written one, as every
   bridge after the first in a batch worker): the bundled example (CRH3, 32 m, VBI cross-check,
   22 pages) and a batch bridge (25 m span × HSLM-A1…A10 × 217 speeds, the bridge of
   ``bench_batch.py`` in the middle of the 200-bridge line, 18 pages). Rendered with the previous
   settings (:data:`bridgecheck.reporting.speed.PREVIOUS`: glyph-path labels, inline SVG,
   constrained grid layout, every point, nothing reused) and the current ones, alternating, in
   the same process; best of ``--repeat``, wall and CPU seconds, split into context + figures
   (matplotlib), HTML (jinja2) and PDF (weasyprint).
2. **Cold CLI**: ``bridgecheck check examples/crh3_32m.toml -o report.pdf`` in a fresh process,
   wall time and the process's peak RSS (imports, numba cache load, sweeps, VBI cross-check and
   the PDF); with ``--old-rev`` the same command on that commit (a temporary git worktree,
   ``PYTHONPATH`` pointing at it), alternating.

Targets (issue 16): one bridge's PDF in a batch ≤ 1 s; cold check with PDF ≤ 4 s; no target
above 1 GiB peak memory. The 1-minute load average is printed: the machine may be shared, and
CPU seconds are the fairer comparison when it is.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

TARGET_BATCH_PDF_S = 1.0
TARGET_COLD_S = 4.0
TARGET_RSS_MIB = 1024.0


def _reports() -> dict[str, Any]:
    """The two reports to render (checked once, serially)."""
    from bench_batch import make_inventory
    from bridgecheck import check
    from bridgecheck.batch.inventory import load_inventory
    from bridgecheck.model.project import load_project

    out = {"example crh3_32m": check(load_project(ROOT / "examples/crh3_32m.toml"), "serial")}
    with tempfile.TemporaryDirectory() as d:
        inv_path = Path(d) / "inventory.csv"
        make_inventory(inv_path, 200)
        row = load_inventory(inv_path).rows[100]
    out[f"batch bridge {row.id}"] = check(row.project, "serial")
    return out


def _render_once(report: Any, settings: Any, out: Path) -> dict[str, float]:
    from bridgecheck.reporting import speed, write_report

    stages: dict[str, float] = {}
    with speed.using(settings):
        w0, c0 = time.perf_counter(), time.process_time()
        write_report(report, out, timings=stages)
        stages["wall_s"] = time.perf_counter() - w0
        stages["cpu_s"] = time.process_time() - c0
    return stages


def warm_pdfs(repeat: int) -> dict[str, dict[str, dict[str, float]]]:
    from bridgecheck.reporting import speed

    reports = _reports()
    variants = {"previous": speed.PREVIOUS, "current": speed.CURRENT}
    best: dict[str, dict[str, dict[str, float]]] = {}
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "report.pdf"
        for name, report in reports.items():
            for st in variants.values():  # one report each first: the next ones are warm
                _render_once(report, st, out)
            best[name] = {}
            for _ in range(repeat):
                for label, st in variants.items():
                    t = _render_once(report, st, out)
                    if t["wall_s"] < best[name].get(label, {"wall_s": float("inf")})["wall_s"]:
                        best[name][label] = t
    return best


def _tree(rev: str, where: Path) -> Path:
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(where), rev], check=True
    )
    return where


def _cold_cli(tree: Path, out: Path) -> tuple[float, float, float]:
    """(wall seconds, CPU seconds, peak RSS MiB) of one cold ``bridgecheck check ... -o``
    (CPU and RSS from wait4: the command and the pool workers it waited for)."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "bridgecheck.cli",
            "check",
            "examples/crh3_32m.toml",
            "-o",
            str(out),
        ],
        cwd=tree,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode not in (0, 1):
        raise RuntimeError(f"check failed in {tree}: {proc.stderr.read().decode()[-400:]}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def cold(repeat: int, old_rev: str | None) -> dict[str, tuple[float, float, float]]:
    scratch = Path(tempfile.mkdtemp(prefix="bc-bench-report-"))
    trees = {"current": ROOT}
    if old_rev:
        trees = {f"old {old_rev}": _tree(old_rev, scratch / "old"), **trees}
    best: dict[str, tuple[float, float, float]] = {}
    try:
        for _ in range(repeat):
            for label, tree in trees.items():
                wall, cpu, rss = _cold_cli(tree, scratch / "r.pdf")
                prev = best.get(label, (float("inf"), float("inf"), 0.0))
                best[label] = (min(prev[0], wall), min(prev[1], cpu), max(prev[2], rss))
    finally:
        if old_rev:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(scratch / "old")],
                check=False,
            )
    return best


def _print_warm(best: dict[str, dict[str, dict[str, float]]]) -> None:
    print(f"{'report':<22} {'settings':<9} {'wall':>6} {'cpu':>6} {'html+figs':>9} {'pdf':>6}")
    for name, rows in best.items():
        for label, t in rows.items():
            print(
                f"{name:<22} {label:<9} {t['wall_s']:6.2f} {t['cpu_s']:6.2f} "
                f"{t['html_s']:9.2f} {t['pdf_s']:6.2f}"
            )
        old, new = rows["previous"], rows["current"]
        print(
            f"{'':<22} ratio previous/current: wall {old['wall_s'] / new['wall_s']:.2f}×, "
            f"cpu {old['cpu_s'] / new['cpu_s']:.2f}×"
        )
    batch = next(v for k, v in best.items() if k.startswith("batch"))["current"]
    print(
        f"one bridge's PDF in a batch (warm): {batch['wall_s']:.2f} s wall, {batch['cpu_s']:.2f} s"
        f" CPU; target ≤ {TARGET_BATCH_PDF_S:g} s: {batch['wall_s'] / TARGET_BATCH_PDF_S:.2f}× "
        "the target"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--old-rev", default=None, help="also run the cold CLI on this commit")
    ap.add_argument("--skip-cold", action="store_true")
    ap.add_argument("--skip-warm", action="store_true")
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}; cpu_count={os.cpu_count()}")
    # the cold runs first: a child's peak RSS (wait4) counts the pages of this process at fork
    if not args.skip_cold:
        rows = cold(args.repeat, args.old_rev)
        print(
            f"cold `bridgecheck check examples/crh3_32m.toml -o report.pdf`, best of {args.repeat}"
        )
        for label, (wall, cpu, rss) in rows.items():
            print(
                f"  {label:<16} {wall:6.2f} s wall, {cpu:6.2f} s CPU (target ≤ {TARGET_COLD_S:g} s:"
                f" {wall / TARGET_COLD_S:.2f}×)  peak RSS {rss:.0f} MiB"
            )
        if args.old_rev:
            old, new = rows[f"old {args.old_rev}"], rows["current"]
            print(f"  ratio old/current: wall {old[0] / new[0]:.2f}×, CPU {old[1] / new[1]:.2f}×")
    if not args.skip_warm:
        _print_warm(warm_pdfs(args.repeat))
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        print(f"peak RSS of this process: {rss:.0f} MiB (target ≤ {TARGET_RSS_MIB:.0f} MiB)")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
