"""Irregular-track VBI benchmark, side by side with the smooth-track cross-check.

The bundled example ``examples/crh3_32m.toml`` (8-car CRH3, 32 m span): its VBI cross-check
speeds (the pipeline's plan), run

  1. on the smooth track, as the cross-check does (one batch, maxima only) — the reference time;
  2. on N samples (default 20) of the German low-interference spectrum, 1–120 m, each sample at
     every speed on the bridge and on plain track (``bridgecheck.irregularity.run_samples``),
     through a process pool (``--workers``, default every core) or serially.

Prints both wall times, the target (4 × the smooth time), the ratio to the target, and what a
passage costs (steps, time step, approach), so the gap can be read. ``--stride k`` runs every
k-th speed only and extrapolates by the number of steps (marked as an estimate).

``--floor`` adds the least any method of this kind must do: each sample integrated across the
bridge alone at every speed — starting on the entry support (no approach), no plain-track run,
maxima only, no figures — with the same compiled kernel and the same rail time step as the full
run. Its time over 4 × the smooth time is how far below the target stays out of reach while
every sample is integrated through the crossing at the rail's time step.

``--pair`` times, side by side in one process, each sample × speed as the two runs one after
the other (``vbi.solve`` then ``vbi.run_on_track``, the path before the shared approach) and as
``vbi.solve_with_track`` (the approach integrated once), alternating, and prints the ratio and
the largest difference of the vehicle histories.

``--rough-example`` takes the rail and the speeds of ``examples/crh3_32m_irregular.toml``
instead: its ``[irregularity]`` spectrum, band and seed (samples: ``--samples``, default the
project's) at the speeds ``bridgecheck check`` runs on it (``check_speeds = "resonances"``:
V_res,i of each cross-checked order and the highest cross-check speed); the smooth reference
stays the whole cross-check of the same bridge.

Run:  .venv/bin/python benchmarks/bench_irregularity.py [--samples 20] [--workers 2] [--stride 1]
      .venv/bin/python benchmarks/bench_irregularity.py --rough-example [--samples 20]
      .venv/bin/python benchmarks/bench_irregularity.py [--rough-example] --floor
      .venv/bin/python benchmarks/bench_irregularity.py --rough-example --pair [--samples 5]
Timings on a shared 2-core machine are noisy.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from bridgecheck.analysis.pipeline import plan_sweeps, prepare
from bridgecheck.irregularity import IrregularitySpec, run_samples
from bridgecheck.model.project import load_project
from bridgecheck.runtime.executors import SerialExecutor, process_pool
from bridgecheck.solvers import vbi
from bridgecheck.units import kmh_to_ms

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "crh3_32m.toml"
ROUGH_EXAMPLE = EXAMPLE.with_name("crh3_32m_irregular.toml")
TARGET_FACTOR = 4.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=None, help="default 20 (the project's)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="0: serial")
    ap.add_argument("--stride", type=int, default=1, help="every k-th speed (extrapolated)")
    ap.add_argument("--no-plain-track", action="store_true")
    ap.add_argument("--floor", action="store_true", help="also the bare crossings (docstring)")
    ap.add_argument("--pair", action="store_true", help="shared approach vs two runs only")
    ap.add_argument(
        "--rough-example", action="store_true", help=f"rail and speeds of {ROUGH_EXAMPLE.name}"
    )
    args = ap.parse_args()
    project = load_project(ROUGH_EXAMPLE if args.rough_example else EXAMPLE)
    setup = prepare(project)
    plan = plan_sweeps(project, setup)
    train = project.trains[0]
    speeds_kmh = plan.vbi_speeds_kmh[train.name]
    speeds = np.asarray(kmh_to_ms(speeds_kmh))
    st = setup.solver
    print(
        f"{train.name} {len(train.vehicles)} cars on {project.bridge.span_m:g} m: "
        f"{speeds.size} cross-check speeds {speeds_kmh.min():.0f}–{speeds_kmh.max():.0f} km/h "
        f"({os.cpu_count()} cores; timings on a shared machine are noisy)"
    )
    smooth_st = replace(st, keep_histories=False)
    vbi.solve_many(project.bridge, train, speeds[:2], smooth_st)  # compile / load the kernel
    t0 = time.perf_counter()
    smooth = vbi.solve_many(project.bridge, train, speeds, smooth_st)
    t_smooth = time.perf_counter() - t0
    smooth_steps = sum(int(r.info["n_steps"]) for r in smooth)
    print(f"  smooth track (the cross-check): {t_smooth:7.2f} s, {smooth_steps:,} steps")

    if args.rough_example:
        from bridgecheck.analysis.irregular_track import irregular_speeds_kmh

        assert project.irregularity is not None
        spec = project.irregularity
        if args.samples is not None:
            spec = replace(spec, samples=args.samples)
        rough_kmh, _ = irregular_speeds_kmh(project, train, speeds_kmh, setup.cross)
        sel = np.asarray(kmh_to_ms(rough_kmh))  # every one of them (--stride is ignored)
        print(f"  rail {spec.describe()}; speeds " + ", ".join(f"{v:.1f}" for v in rough_kmh))
    else:
        sel = speeds[:: args.stride]
        samples = 20 if args.samples is None else args.samples
        spec = IrregularitySpec(spectrum="german-low", samples=samples, seed=1)
    if args.pair:
        _print_pair(project, train, sel, spec, st)
        return
    executor = SerialExecutor() if args.workers == 0 else process_pool(args.workers)
    try:
        t0 = time.perf_counter()
        res = run_samples(
            project.bridge, train, sel, spec, st, executor, plain_track=not args.no_plain_track
        )
        t_irr = time.perf_counter() - t0
    finally:
        executor.shutdown()
    steps = sum(r.n_steps for rs in res.results for r in rs)
    per_step = t_irr / steps
    n_run = sel.size if args.rough_example else speeds.size
    if args.stride > 1 and not args.rough_example:  # extrapolate by the skipped speeds' steps
        frac = _step_fraction(res, sel, speeds)
        t_irr_all = t_irr / frac
        note = f" (every {args.stride}th speed: {t_irr:.1f} s, extrapolated by step count)"
    else:
        t_irr_all, note = t_irr, ""
    target = TARGET_FACTOR * t_smooth
    mode = "serial" if args.workers == 0 else f"{args.workers} workers"
    print(
        f"  irregular track: {spec.n_samples} samples × {n_run} speeds, "
        f"{'bridge only' if args.no_plain_track else 'bridge + plain track'}, {mode}: "
        f"{t_irr_all:8.1f} s{note}"
    )
    print(
        f"  target ≤ {TARGET_FACTOR:g} × smooth = {target:.2f} s; ratio to the target "
        f"{t_irr_all / target:.1f}×; irregular / smooth = {t_irr_all / t_smooth:.0f}×"
    )
    r0 = res.results[0]
    dt_ms = [r.time_step_s * 1e3 for r in r0]
    print(
        f"  per passage on the bridge: {steps / (len(res.results) * len(r0)):,.0f} steps on "
        f"average (smooth: {smooth_steps / speeds.size:,.0f}); Δt {min(dt_ms):.3f}"
        f"–{max(dt_ms):.3f} ms; approach "
        f"{min(r.approach_m for r in r0):.0f}–{max(r.approach_m for r in r0):.0f} m; "
        f"{per_step * 1e6:.1f} µs per passage-step (both runs and the figures included)"
    )
    if args.floor:
        _print_floor(project, train, sel, spec, st, res, t_smooth, smooth_steps, t_irr_all / t_irr)
    table = res.summary()
    worst = table[(table["where"] == "bridge")].groupby("quantity")["mean"].max()
    print("  largest mean over the speeds:", ", ".join(f"{k} {v:.3f}" for k, v in worst.items()))


def _print_pair(project, train, speeds: np.ndarray, spec, st) -> None:
    """Two runs one after the other against the shared approach (module docstring)."""
    from bridgecheck.irregularity.profile import as_rail_profile
    from bridgecheck.irregularity.statistics import path_range

    x_range = path_range(project.bridge, train, speeds, spec, st)
    t_two = t_pair = worst = 0.0
    for i in range(spec.n_samples):
        prof = as_rail_profile(spec.profile_for(i, *x_range))
        for v in speeds:
            s = replace(
                st, irregularity=prof, approach_m=spec.approach_for(train, v), keep_histories=True
            )
            if i == 0 and v == speeds[0]:  # load every kernel specialisation first
                vbi.solve_with_track(project.bridge, train, v, s)
                _two_runs(project.bridge, train, v, s)
            t0 = time.perf_counter()
            on0, off0 = _two_runs(project.bridge, train, v, s)
            t1 = time.perf_counter()
            on, off = vbi.solve_with_track(project.bridge, train, v, s)
            t2 = time.perf_counter()
            t_two, t_pair = t_two + t1 - t0, t_pair + t2 - t1
            for a, b in ((on, on0), (off, off0)):
                for x, y in (
                    (a.vehicle.body_acceleration_m_s2, b.vehicle.body_acceleration_m_s2),
                    (a.vehicle.contact_force_n, b.vehicle.contact_force_n),
                ):
                    worst = max(worst, float(np.max(np.abs(x - y)) / np.max(np.abs(y))))
    n = spec.n_samples * speeds.size
    print(
        f"  {n} passages (bridge + plain track, histories, no figures), serial: two runs "
        f"{t_two:.2f} s, shared approach {t_pair:.2f} s: {t_two / t_pair:.2f}× faster; vehicle "
        f"histories agree to {worst:.1e} of their peak"
    )


def _two_runs(bridge, train, v: float, s):
    on = vbi.solve(bridge, train, v, s)
    dt = float(on.info["time_step_s"])
    off = vbi.run_on_track(train, v, v * float(on.time_s[-1]), replace(s, time_step_s=dt))
    return on, off


def _floor_crossings(project, train, speeds: np.ndarray, spec, st, x_range) -> tuple[float, int]:
    """Wall time and steps of every sample crossing the bridge alone (module docstring): one
    in-process batch of all speeds per sample (the kernel's threads use every core), on the
    same rail and with the same time step rule as the full run, from the entry support."""
    from bridgecheck.irregularity.profile import as_rail_profile

    profiles = [as_rail_profile(spec.profile_for(i, *x_range)) for i in range(spec.n_samples)]
    bare = replace(st, approach_m=0.0, keep_histories=False)
    vbi.solve_many(project.bridge, train, speeds[:1], replace(bare, irregularity=profiles[0]))
    steps = 0
    t0 = time.perf_counter()
    for prof in profiles:
        out = vbi.solve_many(project.bridge, train, speeds, replace(bare, irregularity=prof))
        steps += sum(int(r.info["n_steps"]) for r in out)
    return time.perf_counter() - t0, steps


def _print_floor(
    project, train, sel, spec, st, res, t_smooth: float, smooth_steps: int, scale: float
) -> None:
    """The floor's figures; ``scale`` extrapolates a strided run to every speed (as the full
    run's time is)."""
    t_run, steps = _floor_crossings(project, train, sel, spec, st, res.x_range_m)
    t_floor = t_run * scale
    target = TARGET_FACTOR * t_smooth
    all_steps = steps * scale
    per_smooth_step = t_smooth / smooth_steps
    est = f" (run on {sel.size} speeds: {t_run:.1f} s, extrapolated)" if scale != 1.0 else ""
    print(
        f"  floor (each sample across the bridge alone, from the entry support, maxima only, "
        f"no plain track, no figures): {t_floor:.2f} s{est}, {steps:,} steps run = "
        f"{t_floor / t_smooth:.1f} × smooth, {t_floor / target:.2f} × the target"
    )
    at_smooth_cost = all_steps * per_smooth_step
    print(
        f"  steps alone: the crossings take {all_steps / smooth_steps:.1f} × the smooth run's "
        f"steps (the target allows {TARGET_FACTOR:g} ×); at the smooth run's cost per step they "
        f"would take {at_smooth_cost:.2f} s = {at_smooth_cost / target:.2f} × the target"
    )


def _step_fraction(res, sel: np.ndarray, speeds: np.ndarray) -> float:
    """Steps of the run speeds over the steps of all speeds, from steps ∝ path/(v Δt)."""
    r0 = res.results[0]
    rate = np.array([r.n_steps for r in r0], dtype=float)
    est = np.interp(speeds, sel, rate)
    return float(rate.sum() / est.sum())


if __name__ == "__main__":
    main()
