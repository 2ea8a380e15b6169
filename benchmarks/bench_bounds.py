"""Cost of the mass, stiffness and damping bounds: ``bridgecheck.check`` of the paper's 32 m girder
(``examples/crh3_32m.toml``: 8-car CRH3, 50–500 km/h at 1 km/h, corrected moving load with the VBI
cross-check, four rule packs) without bounds and with two sets of ``[bridge.bounds]``, side by side
in one process.

Prints for each run: wall time (best of ``--repeat``), the number of cases, the ratio to the
nominal run and that ratio per case (1.0 = the bounds multiply the work by the number of cases and
nothing more), plus the sweep and rules stage times. The kernel is warmed up (compiled or loaded)
by one nominal run first. Timings on a shared 2-core machine are noisy.

Run:  .venv/bin/python benchmarks/bench_bounds.py [--repeat 2] [--serial]
"""

from __future__ import annotations

import argparse
import copy
import time
import tomllib
from pathlib import Path
from typing import Any

from bridgecheck.analysis.pipeline import check
from bridgecheck.analysis.report import CheckReport
from bridgecheck.model.project import Project, project_from_mapping

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "crh3_32m.toml"


def project(data: dict[str, Any], bounds: dict[str, list[float]] | None = None) -> Project:
    """The example (parsed TOML ``data``) with ``[bridge.bounds] = bounds``."""
    d = copy.deepcopy(data)
    if bounds is not None:
        d["bridge"]["bounds"] = bounds
    return project_from_mapping(d, base_dir=EXAMPLE.parent)


def timed(p: Project, executor: str | None, repeat: int) -> tuple[float, CheckReport]:
    """(best wall time of ``repeat`` checks, the report of that run)."""
    runs = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        report = check(p, executor=executor)
        runs.append((time.perf_counter() - t0, report))
    return min(runs, key=lambda r: r[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--serial", action="store_true", help="run every sweep in this process")
    args = ap.parse_args()
    executor = "serial" if args.serial else None
    data = tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))
    nominal = project(data)
    m0 = nominal.bridge.mass_kg_per_m
    runs = {
        "nominal (no bounds)": nominal,
        "mass ±10 %": project(data, {"mass_kg_per_m": [0.9 * m0, 1.1 * m0]}),
        "mass ±10 %, E 3.2–3.9e10 Pa, ζ 1–2 %": project(
            data,
            {
                "mass_kg_per_m": [0.9 * m0, 1.1 * m0],
                "E_Pa": [3.2e10, 3.9e10],
                "damping_ratio": [0.01, 0.02],
            },
        ),
    }
    check(nominal, executor=executor)  # warm-up: kernel compiled or loaded, data parsed
    print(f"{EXAMPLE.name}, executor: {'serial' if args.serial else 'default (process pool)'}")
    print(f"{'run':40s} {'cases':>5s} {'wall [s]':>9s} {'ratio':>6s} {'per case':>8s}  stages [s]")
    t_nominal = None
    for name, p in runs.items():
        t, report = timed(p, executor, args.repeat)
        cases = len(report.bounds.cases) if report.bounds is not None else 1
        t_nominal = t if t_nominal is None else t_nominal
        ratio = t / t_nominal
        tm = report.timings
        stages = ", ".join(
            f"{k[:-2]} {tm[k]:.2f}"
            for k in ("sweep_moving_load_s", "sweep_vbi_s", "rules_s", "histories_s")
            if k in tm
        )
        print(f"{name:40s} {cases:5d} {t:9.2f} {ratio:6.2f} {ratio / cases:8.2f}  {stages}")


if __name__ == "__main__":
    main()
