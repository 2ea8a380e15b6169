"""``bridgecheck batch INVENTORY.csv -o OUTDIR``: check every bridge of a line (resumable).

Exit status: 0 every bridge checked and none fails; 1 a check fails, a bridge errored or a row is
bad (all listed in OUTDIR/summary.csv); 2 the inventory (file, header) or an option is bad;
3 the run stopped early (disk full); 130 / 143 interrupted by SIGINT / SIGTERM (finished bridges
are kept, the line says how many; the same command resumes). A second run on an output folder in
use exits 2 at once, naming the folder and the pid of the run that holds it.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from bridgecheck.model import validate as v
from bridgecheck.runtime import interrupts


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "batch",
        help="check every bridge of an inventory CSV (resumable, local pool or Dask)",
        description="Check every bridge of INVENTORY.csv (one row per bridge) and write "
        "OUTDIR/<id>/result.json, report.pdf and manifest.json, plus OUTDIR/summary.csv and "
        "summary.pdf ranking the spans by governing utilisation. A rerun skips bridges whose "
        "outputs are complete and whose inputs have not changed.",
        epilog="Columns: id, span_m, EI_Nm2 (or E_Pa and I_m4), mass_kg_per_m (or "
        "first_frequency_hz), damping_ratio, track, max_line_speed_kmh, trains (e.g. "
        "'HSLM-A1..A10' or 'CRH3;ICE2'); optional name, type, n_modes, speeds_kmh (FROM..TO or "
        "v1;v2), speed_step_kmh, model, cross_check, standards, track_maintenance. "
        "See examples/line_inventory.csv.",
    )
    p.add_argument("inventory", metavar="INVENTORY.csv", help="the bridge inventory")
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output folder")
    p.add_argument(
        "--defaults",
        metavar="FILE.toml",
        default=None,
        help="project tables ([analysis], [solver], [corrected_model], [cross_check], "
        "...) applied to every row unless the row sets the value",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local process-pool size (default: every core)",
    )
    g.add_argument("--serial", action="store_true", help="run in this process (debugging)")
    g.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        default=None,
        help="run on an existing Dask scheduler (pip install bridgecheck[dask])",
    )
    g.add_argument(
        "--dask-local",
        type=int,
        default=None,
        metavar="N",
        help="run on a Dask LocalCluster of N single-threaded worker processes",
    )
    p.add_argument("--no-report", action="store_true", help="no per-bridge PDF report")
    p.add_argument("--html", action="store_true", help="per-bridge reports as HTML, not PDF")
    p.add_argument("--no-summary-pdf", action="store_true", help="only summary.csv")
    p.add_argument("--force", action="store_true", help="redo every bridge, even unchanged ones")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def _hms(seconds: float | None) -> str:
    if seconds is None:
        return "--:--"
    s = round(seconds)
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def _last_bridge(p: Any) -> str:
    """`` | L0012 1.4 s + report 2.1 s``: the last finished bridge and its time in the worker."""
    t = getattr(p, "last_timings", None) or {}
    if not p.last_id or "check_s" not in t:
        return ""
    report = f" + report {t['report_s']:.1f} s" if t.get("report_s", 0.0) >= 0.05 else ""
    return f" | {p.last_id[:24]} {t['check_s']:.1f} s{report}"


class ProgressLine:
    """``passages done/total (pct) | bridges | rate | time left`` on one terminal line.

    Writes only when ``stream`` is a TTY (and not ``quiet``); at most 4 updates per second.
    """

    def __init__(self, stream: IO[str] | None = None, quiet: bool = False) -> None:
        self.stream = stream or sys.stderr
        self.enabled = not quiet and bool(getattr(self.stream, "isatty", lambda: False)())
        self._last = 0.0
        self._shown = False

    def __call__(self, p: Any) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        final = p.bridges_done == p.bridges_total
        if not final and now - self._last < 0.25:
            return
        self._last = now
        pct = 100.0 * p.passages_done / p.passages_total if p.passages_total else 100.0
        line = (
            f"passages {p.passages_done}/{p.passages_total} ({pct:4.1f} %) | bridges "
            f"{p.bridges_done}/{p.bridges_total} | {p.rate_passages_per_s:7.1f} passages/s | "
            f"elapsed {_hms(p.elapsed_s)} | left {_hms(p.eta_s)}" + _last_bridge(p)
        )
        self.stream.write("\r" + line[:190].ljust(100))
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False


def run(args: argparse.Namespace) -> int:
    from bridgecheck.batch.inventory import load_defaults, load_inventory
    from bridgecheck.runtime.executors import ExecutorSpec
    from bridgecheck.runtime.locks import folder_lock

    if args.workers is not None:
        v.integer("--workers", args.workers, 1, 1024)
    if args.dask_local is not None:
        v.integer("--dask-local", args.dask_local, 1, 1024)
    if args.scheduler is not None or args.dask_local is not None:
        spec = ExecutorSpec("dask", workers=args.dask_local, scheduler=args.scheduler)
    elif args.serial:
        spec = ExecutorSpec("serial")
    else:
        spec = ExecutorSpec("process", workers=args.workers)
    defaults = load_defaults(args.defaults) if args.defaults else None
    inv = load_inventory(args.inventory, defaults)
    fmt = None if args.no_report else ("html" if args.html else "pdf")
    progress = ProgressLine(quiet=args.quiet)
    interrupts.set_stop_detail(lambda: stop_detail(inv.rows, args.output, fmt), "bridgecheck batch")
    with folder_lock(args.output, "bridgecheck batch", create=True) as lock:  # before any worker
        if lock.took_over:
            print(f"bridgecheck batch: {lock.took_over}", file=sys.stderr)
        if not args.quiet:
            print(
                f"bridgecheck batch: {len(inv.rows) + len(inv.errors)} bridges "
                f"({len(inv.errors)} bad rows), {inv.passages} passages at most, on "
                f"{spec.describe()}",
                file=sys.stderr,
            )
        try:
            summary = _run(inv, args, spec, fmt, progress)
        finally:
            progress.close()
    _print_summary(summary, quiet=args.quiet)
    return summary.exit_code


def _run(inv: Any, args: argparse.Namespace, spec: Any, fmt: str | None, progress: Any) -> Any:
    """run_batch on the executor of ``spec`` (an owned process pool: run_batch restarts it if
    a worker dies)."""
    from bridgecheck.batch.runner import run_batch
    from bridgecheck.runtime.executors import open_executor

    options = {
        "progress": progress,
        "report_format": fmt,
        "force": args.force,
        "summary_pdf": not args.no_summary_pdf,
        "backend": spec.describe(),
    }
    if spec.kind == "process":
        return run_batch(inv, args.output, executor=None, **options)
    with open_executor(spec) as ex:
        return run_batch(inv, args.output, executor=ex, **options)


def stop_detail(
    rows: Sequence[Any], outdir: str, report_format: str | None, engine: str = ""
) -> str:
    """What an interrupted batch says after the signal: the bridges done (complete on disk,
    from this run or an earlier one; ``engine`` as in the manifests, default the real check)
    and how to resume."""
    from bridgecheck.batch.hashing import DEFAULT_CHECK_NAME
    from bridgecheck.batch.outputs import bridges_done

    done = bridges_done(rows, Path(outdir), report_format, engine or DEFAULT_CHECK_NAME)
    return (
        f"{done} of {len(rows)} bridges done, kept in {outdir}; "
        "run the same command again to resume"
    )


def _print_summary(summary: Any, quiet: bool) -> None:
    from bridgecheck.batch.summary import ranked

    out = sys.stdout
    c = summary.count
    print(
        f"{len(summary.outcomes)} bridges: {c('checked')} checked, {c('skipped')} unchanged, "
        f"{c('input_error')} bad rows, {c('error')} errors, {c('not_run')} not run; "
        f"{summary.passages_run} passages in {summary.elapsed_s:.1f} s "
        f"({summary.rate_passages_per_s:.1f}/s). Summary: {summary.outdir}/summary.csv",
        file=out,
    )
    if summary.aborted:
        print(f"bridgecheck batch: {summary.aborted}", file=sys.stderr)
    if quiet:
        return
    top = [(r, o) for r, o in ranked(summary) if r is not None][:10]
    if top:
        print(f"{'#':>3}  {'id':<16} {'status':<6} {'util.':>7}  governing rule", file=out)
        for r, o in top:
            u = o.summary.get("governing_utilisation")
            print(
                f"{r:>3}  {o.id:<16} {o.status:<6} {u:7.3f}  {o.summary.get('governing_rule')}",
                file=out,
            )
    for o in summary.outcomes:
        if o.state in ("input_error", "error"):
            print(f"  {o.state}: {o.error}", file=sys.stderr)
