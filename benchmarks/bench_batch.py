"""Batch throughput: N bridges × HSLM-A1…A10 × 1 km/h speed steps.

Usage::

    python benchmarks/bench_batch.py                  # 200 bridges (the reference benchmark)
    python benchmarks/bench_batch.py --bridges 20     # quicker, same per-passage figures
    python benchmarks/bench_batch.py --backends pool2,dask2

Inventory: N simply supported spans from 10 to 40 m, first frequency halfway between the
EN 1991-2 Figure 6.10 limits, damping from Table 6.6 (prestressed concrete), ballasted, max line
speed 300 km/h → 144 … 360 km/h at 1 km/h (217 speeds) × 10 HSLM-A trains = 2170 passages per
bridge, default model (corrected moving load), no per-bridge PDF unless ``--reports pdf`` (then
each worker renders its bridges' reports, as ``bridgecheck batch`` does, and the wall time is
also given per bridge and extrapolated to 200 bridges). Each backend writes to a fresh folder;
the result files of every backend are compared byte for byte with the first one.

Backends: ``pool1``/``pool2`` (the local process pool of every command), ``dask1``/``dask2``
(Dask LocalCluster of single-threaded worker processes), ``serial``. The load average
(os.getloadavg) is printed before and after each run: the machine may be shared.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import os
import sys
import tempfile
import time
from pathlib import Path


def make_inventory(path: Path, n: int) -> None:
    lines = ["id,span_m,EI_Nm2,mass_kg_per_m,damping_ratio,track,max_line_speed_kmh,trains"]
    for k in range(n):
        span = 10.0 + 30.0 * k / max(n - 1, 1)
        lower = 80.0 / span if span <= 20 else 23.58 * span**-0.592
        upper = 94.76 * span**-0.748
        f1 = 0.5 * (lower + upper)
        mass = 12000.0 + 800.0 * span  # kg/m, a deck growing with span
        ei = mass * (2 * math.pi * f1) ** 2 / (math.pi / span) ** 4
        zeta = (1.0 + 0.07 * (20 - span)) / 100 if span < 20 else 0.01
        lines.append(
            f"L{k:04d},{span:.3f},{ei:.6g},{mass:.6g},{zeta:.5f},ballasted,300,HSLM-A1..A10"
        )
    path.write_text("\n".join(lines) + "\n")


def _digest(out: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(out.rglob("result.json")):
        h.update(p.read_bytes())
    h.update((out / "summary.csv").read_bytes())
    return h.hexdigest()


def _code_digest() -> str:
    """Digest of the bridgecheck sources and standards data (the repo may change under us)."""
    import bridgecheck
    from bridgecheck.runtime.resources import standards_dir

    h = hashlib.sha256()
    for root in (Path(bridgecheck.__file__).parent, standards_dir()):
        for p in sorted(root.rglob("*")):
            if p.is_file() and p.suffix in (".py", ".toml"):
                h.update(p.read_bytes())
    return h.hexdigest()


def _cpu_s() -> float:
    """User + system CPU seconds of this process and of its children that have ended."""
    import resource

    me, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bridges", type=int, default=200)
    ap.add_argument("--backends", default="pool1,pool2,dask1,dask2")
    ap.add_argument("--keep", action="store_true", help="keep the output folders")
    ap.add_argument(
        "--reports",
        choices=("pdf", "html"),
        default=None,
        help="also write each bridge's report (rendered in the workers, as `bridgecheck batch`)",
    )
    ap.add_argument(
        "--previous-rendering",
        action="store_true",
        help="render the reports with the previous settings (bridgecheck.reporting.speed."
        "PREVIOUS; inherited by forked pool workers, so Linux process pools only)",
    )
    args = ap.parse_args()

    from bridgecheck.batch.inventory import load_inventory
    from bridgecheck.batch.runner import run_batch
    from bridgecheck.runtime.executors import ExecutorSpec, open_executor

    work = Path(tempfile.mkdtemp(prefix="bench-batch-"))
    inv_path = work / "inventory.csv"
    make_inventory(inv_path, args.bridges)
    inv = load_inventory(inv_path)
    assert not inv.errors, inv.errors[:3]
    print(
        f"{args.bridges} bridges, {inv.passages} passages "
        f"({inv.passages // args.bridges} per bridge); cpu_count={os.cpu_count()}"
    )
    print(
        f"{'backend':<8} {'workers':>7} {'wall_s':>8} {'passages/s':>11} {'load before':>12} "
        f"{'load after':>11}  results"
    )
    ref = None
    code0 = _code_digest()
    from bridgecheck.reporting import speed

    settings = speed.PREVIOUS if args.previous_rendering else speed.CURRENT
    if args.reports:
        print(f"report rendering: {'previous' if args.previous_rendering else 'current'}")
    for name in args.backends.split(","):
        kind = {"pool": "process", "dask": "dask", "serial": "serial"}[name.rstrip("0123456789")]
        workers = int(name[len(name.rstrip("0123456789")) :] or 1)
        spec = ExecutorSpec(kind, workers=workers if kind != "serial" else None)
        rendering = speed.using(settings)
        out = work / name
        load0 = os.getloadavg()[0]
        cpu0 = _cpu_s()
        t0 = time.perf_counter()
        with rendering, open_executor(spec) as ex:  # start-up of workers/cluster is included
            s = run_batch(
                inv,
                out,
                executor=ex,
                report_format=args.reports,
                summary_pdf=False,
                backend=spec.describe(),
            )
        wall = time.perf_counter() - t0
        cpu = _cpu_s() - cpu0  # this process and its finished workers
        load1 = os.getloadavg()[0]
        bad = [o for o in s.outcomes if o.state != "checked"]
        assert not bad, bad[:2]
        if args.reports:
            n_reports = len(list(out.rglob(f"report.{args.reports}")))
            assert n_reports == args.bridges, (n_reports, args.bridges)
        d = _digest(out)
        ref = ref or d
        same = "identical" if d == ref else "DIFFERENT"
        if _code_digest() != code0:
            same += " (sources changed during the benchmark: not comparable)"
        print(
            f"{name:<8} {workers:>7} {wall:8.1f} {inv.passages / wall:11.1f} {load0:12.2f} "
            f"{load1:11.2f}  {same}",
            flush=True,
        )
        per, per_cpu = wall / args.bridges, cpu / args.bridges
        print(
            f"{'':<8} per bridge: {per:.2f} s wall, {per_cpu:.2f} s CPU (all processes); "
            f"200 bridges ≈ {200 * per / 60:.1f} min at this load, "
            f"≈ {200 * per_cpu / max(workers, 1) / 60:.1f} min if every worker had its core"
            + (
                f" (with {args.reports} reports; target with PDFs, 2 workers: ≤ 4 min)"
                if args.reports
                else ""
            ),
            flush=True,
        )
    if not args.keep:
        import shutil

        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
