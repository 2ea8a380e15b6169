"""``bridgecheck sweep PROJECT.toml --model M [--speeds FROM:TO:STEP] [--serial] --out FILE.csv``.

One row per (train, speed) of the project's trains (see
:func:`bridgecheck.analysis.sweeps.sweep_many`), written atomically (temporary file in the target
directory, then ``os.replace``).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from bridgecheck.errors import InputError

if TYPE_CHECKING:  # imported when the command runs: the parser stays cheap to build
    import numpy as np
    import pandas as pd

#: The train models ``--model`` accepts: :data:`bridgecheck.solvers.base.MODELS` (kept equal by
#: a test; written out so that building the parser imports no solver).
MODEL_CHOICES: tuple[str, ...] = ("moving_load", "moving_mass", "sprung_mass", "vbi")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "sweep",
        help="speed sweep of one train model over the project's trains",
        description="Run one passage per speed for every train of the project and write the "
        "maxima (midspan displacement, DAF, deck acceleration; vbi: car-body acceleration and "
        "wheel unloading) to a CSV file. On a bridge of several spans the columns are the "
        "governing values and span_k_* / pier_k_* columns give every span and pier.",
    )
    p.add_argument("project", metavar="PROJECT.toml", help="project file")
    p.add_argument(
        "--model",
        choices=MODEL_CHOICES,
        default="moving_load",
        help="train model (default moving_load)",
    )
    p.add_argument(
        "--speeds",
        default=None,
        metavar="FROM:TO:STEP",
        help="speeds in km/h, end included (default: the project's [analysis] speeds)",
    )
    p.add_argument("--serial", action="store_true", help="run in this process (no worker pool)")
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes (default: the project's, else all cores)",
    )
    p.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV file")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument(
        "--element-sizes",
        default=None,
        metavar="H1,H2,...",
        help="instead of a sweep, the paper's element-size study (Fig. 5): FE moving "
        "load with these element sizes in m, e.g. 0.1,0.5,1,2,4,8; one row per "
        "(train, element size, speed) with the error against the exact modal solution",
    )
    p.set_defaults(func=run)


def parse_element_sizes(text: str, span_m: float) -> list[float]:
    """``"0.1,0.5,1"`` → sizes in m, each in (0, span]; InputError naming ``--element-sizes``."""
    out = []
    for part in str(text).split(","):
        try:
            h = float(part)
        except ValueError:
            raise InputError(
                "--element-sizes", part, "comma-separated element sizes in m, e.g. 0.1,0.5,1,2,4,8"
            ) from None
        if not (math.isfinite(h) and 0.0 < h <= span_m):
            raise InputError(
                "--element-sizes", part, f"an element size in (0, {span_m:g}] m (the span)"
            )
        out.append(h)
    return out


def parse_speeds(text: str) -> np.ndarray:
    """``"FROM:TO:STEP"`` in km/h → inclusive grid; InputError naming ``--speeds`` otherwise."""
    from bridgecheck.analysis.sweeps import speed_grid

    parts = str(text).split(":")
    if len(parts) != 3:
        raise InputError("--speeds", text, "FROM:TO:STEP in km/h, e.g. 50:500:1")
    vals = []
    for name, part in zip(("FROM", "TO", "STEP"), parts, strict=True):
        try:
            vals.append(float(part))
        except ValueError:
            raise InputError(f"--speeds {name}", part, "a number in km/h (FROM:TO:STEP)") from None
    try:
        return speed_grid(*vals)
    except InputError as exc:
        field = (
            exc.field.replace("speeds.", "--speeds ")
            .replace("from_kmh", "FROM")
            .replace("to_kmh", "TO")
            .replace("step_kmh", "STEP")
        )
        raise InputError(field, exc.value, exc.allowed, exc.hint) from None


def write_csv_atomic(df: pd.DataFrame, path: str | Path) -> None:
    """Write ``df`` to ``path`` via a temporary file in the same directory and os.replace."""
    from bridgecheck.runtime.files import atomic_write_bytes, check_target

    target = check_target("--out", path)
    atomic_write_bytes(target, df.to_csv(index=False).encode("utf-8"))  # shortest round-trip floats


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from bridgecheck.analysis.sweeps import sweep_many
    from bridgecheck.model.project import load_project
    from bridgecheck.runtime import interrupts
    from bridgecheck.runtime.files import check_target
    from bridgecheck.solvers.base import SolverSettings

    check_target("--out", args.out)  # before any work: a bad path costs no sweep
    interrupts.discard_on_interrupt(args.out)
    project = load_project(args.project)
    speeds = (
        parse_speeds(args.speeds)
        if args.speeds is not None
        else np.asarray(project.analysis.speeds_kmh, dtype=float)
    )
    settings = (
        getattr(project.analysis, "solver", None)
        or getattr(project, "solver", None)
        or SolverSettings()
    )
    serial = bool(args.serial or getattr(project, "serial", False))
    workers = args.workers if args.workers is not None else getattr(project, "workers", None)
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise InputError("--workers", workers, "an integer ≥ 1")

    def progress(done: int, total: int) -> None:
        if not args.quiet and sys.stderr.isatty():
            print(
                f"\rsweep: {done}/{total} chunks",
                end="" if done < total else "\n",
                file=sys.stderr,
                flush=True,
            )

    if args.element_sizes is not None:
        import pandas as pd

        from bridgecheck.study.element_size import element_size_study

        sizes = parse_element_sizes(args.element_sizes, project.bridge.span_m)
        frames = []
        for tr in project.trains:
            part = element_size_study(project.bridge, tr, speeds, sizes)
            part.insert(0, "train", tr.name)
            frames.append(part)
        df = pd.concat(frames, ignore_index=True)
    else:
        df = sweep_many(
            project.bridge,
            project.trains,
            speeds,
            args.model,
            settings,
            executor="serial" if serial else None,
            progress=progress,
            max_workers=workers,
        )
    write_csv_atomic(df, args.out)
    if not args.quiet:
        print(f"wrote {len(df)} rows to {args.out}", file=sys.stderr)
    return 0
