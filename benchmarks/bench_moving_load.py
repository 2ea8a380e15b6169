"""Benchmark: HSLM-A1…A10 envelope, moving load (exact modal, 10 modes), 32 m paper span.

    .venv/bin/python benchmarks/bench_moving_load.py [--reference-speeds 6] [--workers N]

Prints, in one run:
  1. the sweep of 10 trains × 451 speeds (50–500 km/h at 1 km/h) = 4,510 passages through
     ``bridgecheck.analysis.sweeps.sweep_many`` (default process pool, all cores) and serially,
     with wall time and peak memory (tracemalloc of the serial engine; max RSS of parent and
     workers);
  2. a straightforward per-speed reference — Newmark average acceleration on the same 10 modal
     equations, dt = 0.1 ms, Python loop over time steps — on a few speeds per train, its
     agreement with the engine and the time ratio scaled to 4,510 passages by simulated time.

Target: ≤ 0.3 s in process (serial) and ≤ 0.8 s through the CLI (``--cli N``: cold
``bridgecheck sweep`` of the same case, start-up included); the previous implementation
(``SolverSettings(kernel="numpy")``) is timed in the same run, alternating, and the ratio
printed. ``--first-compile`` times the kernel's compile with an empty numba cache.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd

from bridgecheck.analysis.sweeps import envelope, speed_grid, sweep_many
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.units import kmh_to_ms

HSLM_A = {  # EN 1991-2 Table E.1: N, D [m], d [m], P [kN]
    1: (18, 18, 2.0, 170),
    2: (17, 19, 3.5, 200),
    3: (16, 20, 2.0, 180),
    4: (15, 21, 3.0, 190),
    5: (14, 22, 2.0, 170),
    6: (13, 23, 2.0, 180),
    7: (13, 24, 2.0, 190),
    8: (12, 25, 2.5, 190),
    9: (11, 26, 2.0, 210),
    10: (11, 27, 2.0, 210),
}


TARGET_IN_PROCESS_S = 0.3
TARGET_CLI_S = 0.8
PROJECT = """[project]
name = "HSLM-A1..A10 on the paper 32 m span"

[bridge]
name = "paper 32 m box girder"
span_m = 32.0
E_Pa = 3.55e10
I_m4 = 11.092
first_frequency_hz = 4.898
damping_ratio = 0.02
n_modes = 10

[analysis]
speeds_kmh = { from = 50, to = 500, step = 1 }
max_line_speed_kmh = 420
model = "moving_load"
""" + "".join(f'\n[[trains]]\nname = "HSLM-A{i}"\n' for i in range(1, 11))


def _max_relative(a: pd.DataFrame, b: pd.DataFrame) -> float:
    """Largest relative difference over the numeric columns of two sweep frames."""
    worst = 0.0
    for col in a.columns:
        if a[col].dtype.kind != "f":
            continue
        x, y = a[col].to_numpy(), b[col].to_numpy()
        worst = max(worst, float(np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-300))))
    return worst


def _cli_once(project: Path, out: Path, kernel: str, serial: bool) -> float:
    """Wall time of one cold ``bridgecheck sweep`` (new interpreter, start-up included)."""
    env = dict(os.environ, BRIDGECHECK_KERNEL=kernel)
    exe = str(Path(sys.executable).parent / "bridgecheck")
    cmd = [exe, "sweep", str(project), "--out", str(out)]
    cmd += ["--quiet"] + (["--serial"] if serial else [])
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env)
    return time.perf_counter() - t0


def _cli_figures(n: int) -> None:
    """Cold ``bridgecheck sweep`` of the case, compiled and previous path alternating."""
    with tempfile.TemporaryDirectory() as tmp:
        project = Path(tmp) / "hslm_32m.toml"
        project.write_text(PROJECT, encoding="utf-8")
        for serial in (True, False):
            best = {"auto": np.inf, "numpy": np.inf}
            for _ in range(n):
                for kernel in ("numpy", "auto"):
                    out = Path(tmp) / f"{kernel}.csv"
                    best[kernel] = min(best[kernel], _cli_once(project, out, kernel, serial))
            diff = _max_relative(
                pd.read_csv(Path(tmp) / "auto.csv"), pd.read_csv(Path(tmp) / "numpy.csv")
            )
            mode = "--serial" if serial else "pool    "
            met = "met" if best["auto"] <= TARGET_CLI_S else "NOT met"
            print(
                f"CLI `bridgecheck sweep` {mode} (cold, best of {n}): compiled "
                f"{best['auto']:.3f} s, previous {best['numpy']:.3f} s (ratio "
                f"{best['numpy'] / best['auto']:.2f}x); target <= {TARGET_CLI_S} s: {met}; "
                f"CSV compiled vs previous: max relative difference {diff:.1e}"
            )


def _first_compile() -> None:
    """Compile of the moving-load kernel in a new interpreter with an empty numba cache."""
    code = (
        "import time; t0 = time.perf_counter(); "
        "from bridgecheck.solvers import moving_load_kernel as mk; t1 = time.perf_counter(); "
        "print(f'{t1 - t0:.2f} {mk.warm_up():.2f}')"
    )
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        run = subprocess.run(
            [sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True
        )
        imp, cold = run.stdout.split()
        run = subprocess.run(
            [sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True
        )
        _, warm = run.stdout.split()
    print(
        f"moving-load kernel: first compile {cold} s (empty cache), "
        f"load from the cache {warm} s (import {imp} s)"
    )


def hslm_a(i: int) -> Train:
    try:
        from bridgecheck.model.train_library import get_train

        return get_train(f"HSLM-A{i}")
    except ImportError:
        N, D, d, P = HSLM_A[i]
        gaps = (
            [3, 11, 3, 3.525, d, D - 1.5 * d - 3.525 / 2]
            + [d, D - d] * N
            + [d, D - 1.5 * d - 3.525 / 2, d, 3.525, 3, 11, 3]
        )
        pos = np.concatenate([[0.0], np.cumsum(gaps)])
        return Train.from_axles(f"HSLM-A{i}", pos, P * 1e3, characteristic_length_m=float(D))


def paper_bridge() -> Bridge:
    return Bridge.from_parameters(
        span_m=32.0,
        E_Pa=3.55e10,
        I_m4=11.092,
        first_frequency_hz=4.898,
        damping_ratio=0.02,
        n_modes=10,
        name="paper 32 m box girder",
    )


def newmark_reference(
    bridge: Bridge, train: Train, speed: float, dt: float = 1e-4
) -> tuple[float, float, float]:
    """Straightforward per-speed solution: modal Newmark (γ=1/2, β=1/4), Python time loop.

    Returns (max |y(L/2)| over all 10 modes, max |a(L/2)| over modes ≤ cutoff, simulated s).
    """
    L, m, z = bridge.span_m, bridge.mass_kg_per_m, bridge.damping_ratio
    n = np.arange(1, bridge.n_modes + 1, dtype=float)
    w = np.asarray(bridge.circular_frequency(n))
    phi = np.sin(n * np.pi / 2)
    acc_mask = w / (2 * np.pi) <= bridge.acceleration_cutoff_hz()
    p, P = train.positions_m, train.loads_n
    t_end = (train.length_m + L) / speed + 2.0 / bridge.first_frequency_hz
    steps = int(np.ceil(t_end / dt))
    c = 2.0 / (m * L)

    def force(t: float) -> np.ndarray:
        x = speed * t - p
        on = (x >= 0) & (x <= L)
        return c * np.sin(np.outer(n, x[on]) * np.pi / L) @ P[on]

    q = np.zeros_like(n)
    qd = np.zeros_like(n)
    qdd = force(0.0) - 2 * z * w * qd - w**2 * q
    keff = w**2 + 2 * z * w * 2 / dt + 4 / dt**2
    ymax = amax = 0.0
    for k in range(1, steps + 1):
        f = force(k * dt)
        rhs = f + (4 / dt**2 * q + 4 / dt * qd + qdd) + 2 * z * w * (2 / dt * q + qd)
        qn = rhs / keff
        qdn = 2 / dt * (qn - q) - qd
        qddn = 4 / dt**2 * (qn - q) - 4 / dt * qd - qdd
        q, qd, qdd = qn, qdn, qddn
        ymax = max(ymax, abs(float(phi @ q)))
        amax = max(amax, abs(float((phi * acc_mask) @ qdd)))
    return ymax, amax, t_end


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument(
        "--reference-speeds",
        type=int,
        default=3,
        help="speeds per train for the Newmark reference (default 3; 0 = skip)",
    )
    ap.add_argument(
        "--reference-trains",
        type=int,
        default=2,
        help="trains for the Newmark reference (default 2: A1 and A10)",
    )
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=3, help="repeat the timed sweeps (best of)")
    ap.add_argument(
        "--cli",
        type=int,
        default=0,
        metavar="N",
        help="also time N cold `bridgecheck sweep` commands per path (serial and pool)",
    )
    ap.add_argument(
        "--first-compile",
        action="store_true",
        help="also time the first compile of the moving-load kernel (empty numba cache)",
    )
    args = ap.parse_args()

    bridge = paper_bridge()
    trains = [hslm_a(i) for i in range(1, 11)]
    kmh = speed_grid(50, 500, 1)
    n_pass = len(trains) * kmh.size
    print(
        f"machine: {platform.platform()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}"
    )
    print(
        f"case: {len(trains)} trains x {kmh.size} speeds = {n_pass} passages, 32 m span, "
        f"f1 = {bridge.first_frequency_hz:.3f} Hz, 10 modes (displacement), acceleration modes "
        f"≤ {bridge.acceleration_cutoff_hz():.1f} Hz"
    )

    # warm-up (imports, JIT cache load) of both paths, then alternating timed runs
    compiled_st = SolverSettings(keep_histories=False, kernel="compiled")
    numpy_st = SolverSettings(keep_histories=False, kernel="numpy")
    for st in (compiled_st, numpy_st):
        sweep_many(bridge, trains[:1], kmh[:10], settings=st, executor="serial")
    wall = {"compiled": np.inf, "numpy": np.inf}
    cpu = dict(wall)
    frames = {}
    for _ in range(max(1, args.repeat)):
        for name, st in (("numpy", numpy_st), ("compiled", compiled_st)):
            t0, c0 = time.perf_counter(), time.process_time()
            frames[name] = sweep_many(bridge, trains, kmh, settings=st, executor="serial")
            wall[name] = min(wall[name], time.perf_counter() - t0)
            cpu[name] = min(cpu[name], time.process_time() - c0)
    df_s = frames["compiled"]
    best_ser = wall["compiled"]
    best_par = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        df = sweep_many(bridge, trains, kmh, settings=compiled_st, max_workers=args.workers)
        best_par = min(best_par, time.perf_counter() - t0)
    same = df.equals(df_s)
    tracemalloc.start()
    sweep_many(bridge, trains[:1], kmh, settings=compiled_st, executor="serial")
    _, peak_one = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss_self = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rss_kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(
        f"\nin process, serial (sweep_many, best of {args.repeat}, alternating): compiled "
        f"{wall['compiled']:.3f} s wall / {cpu['compiled']:.3f} s CPU; previous path "
        f"(kernel='numpy') {wall['numpy']:.3f} s wall / {cpu['numpy']:.3f} s CPU"
    )
    met = "met" if best_ser <= TARGET_IN_PROCESS_S else "NOT met"
    print(
        f"  target <= {TARGET_IN_PROCESS_S} s: {met} ({best_ser / TARGET_IN_PROCESS_S:.2f} x "
        "target); ratio previous / compiled: "
        f"{wall['numpy'] / best_ser:.2f}x wall, {cpu['numpy'] / cpu['compiled']:.2f}x CPU"
    )
    print(f"  compiled vs numpy: {_max_relative(frames['compiled'], frames['numpy']):.1e}")
    print(
        f"sweep_many, process pool ({args.workers or os.cpu_count()} workers, compiled): "
        f"{best_par:.3f} s wall (best of {args.repeat})  -> {n_pass / best_par:,.0f} passages/s"
    )
    print(
        f"load average during the run (1/5/15 min): {os.getloadavg()}  "
        "(> cores means the machine was shared and wall times are inflated)"
    )
    print(f"serial == parallel DataFrame (bit for bit): {same}")
    print(
        f"peak memory: tracemalloc one train x 451 speeds {peak_one / 2**20:.1f} MiB; "
        f"max RSS parent {rss_self:.0f} MiB, largest worker {rss_kids:.0f} MiB"
    )
    if args.cli:
        _cli_figures(args.cli)
    if args.first_compile:
        _first_compile()
    env = envelope(df)
    print("\nenvelope (moving load, no correction factor):")
    print(
        env[
            [
                "train",
                "max_displacement_mm",
                "speed_at_max_displacement_kmh",
                "max_daf",
                "max_acceleration_ms2",
                "speed_at_max_acceleration_kmh",
            ]
        ].to_string(index=False)
    )

    if args.reference_speeds <= 0:
        return
    print(
        f"\nreference: modal Newmark dt = 0.1 ms, Python loop, {args.reference_speeds} speeds "
        f"x {args.reference_trains} trains"
    )
    sel_trains = (
        [trains[0], trains[-1]][: args.reference_trains]
        if args.reference_trains <= 2
        else trains[: args.reference_trains]
    )
    ref_kmh = np.linspace(100, 480, args.reference_speeds).round()
    t_ref = sim_ref = 0.0
    worst_d = worst_a = 0.0
    for tr in sel_trains:
        mx = ml.maxima_many(bridge, tr, kmh_to_ms(ref_kmh), SolverSettings(keep_histories=False))
        for j, vk in enumerate(ref_kmh):
            t0 = time.perf_counter()
            yref, aref, sim = newmark_reference(bridge, tr, float(kmh_to_ms(vk)))
            t_ref += time.perf_counter() - t0
            sim_ref += sim
            dd = abs(mx.max_displacement_m[j] - yref) / yref
            da = abs(mx.max_acceleration_m_s2[j] - aref) / aref
            worst_d, worst_a = max(worst_d, dd), max(worst_a, da)
            print(
                f"  {tr.name:9s} {vk:5.0f} km/h: y {yref * 1e3:.5f} mm vs "
                f"{mx.max_displacement_m[j] * 1e3:.5f} (Δ {dd:.1e}); a {aref:.4f} vs "
                f"{mx.max_acceleration_m_s2[j]:.4f} m/s² (Δ {da:.1e})"
            )
    sim_all = float(
        sum(((tr.length_m + 32.0) / kmh_to_ms(kmh)).sum() for tr in trains)
        + n_pass * 2.0 / bridge.first_frequency_hz
    )
    scaled = t_ref / sim_ref * sim_all
    print(
        f"reference: {t_ref:.1f} s for {sim_ref:.1f} s simulated -> scaled to {n_pass} passages "
        f"({sim_all:,.0f} s simulated): {scaled:,.0f} s = {scaled / 3600:.2f} h"
    )
    print(
        f"agreement: max relative difference displacement {worst_d:.1e}, acceleration {worst_a:.1e}"
    )
    print(
        f"time ratio reference / engine (serial): {scaled / best_ser:,.0f}x; "
        f"(parallel): {scaled / best_par:,.0f}x"
    )


if __name__ == "__main__":
    main()
