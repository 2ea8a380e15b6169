"""VBI speed sweep benchmark: 8-car CRH3 on the paper's 32 m span, 50–500 km/h at 1 km/h
(451 passages), time step 1 ms, keep_histories=False.

Prints, measured side by side in one run:
  1. the compiled kernel (SolverSettings.kernel = "compiled"): warm wall time, the target
     (1.5 s with 10 modes) and the ratio to the numpy path, peak memory;
  2. the numpy path (kernel = "numpy") on the same sweep, and the largest difference of the
     maxima between the two;
  3. cold figures of the compiled kernel in fresh processes: with an empty compile cache (JIT
     included) and with the cache written by the first (the usual cold start);
  4. optionally (--straightforward) a per-speed dense assembly of the whole coupled system on a
     few speeds: time ratio (extrapolated by step count) and agreement.

Run:  .venv/bin/python benchmarks/bench_vbi.py [--modes 10 3] [--straightforward]
Timings on a shared 2-core machine are noisy.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train, Vehicle
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import modal_basis
from bridgecheck.units import kmh_to_ms, ms_to_kmh

TARGET_S = 1.5  # 10 modes, in process


def paper_case(cars: int = 8) -> tuple[Bridge, Train]:
    try:
        from bridgecheck.model.train_library import get_train

        train = get_train("CRH3", cars=cars)
    except Exception:  # library not available: build the paper's Table 2 car directly
        car = Vehicle(
            name="CRH3",
            length_m=26.3,
            bogie_spacing_m=18.0,
            wheelbase_m=2.5,
            body_mass_kg=42400,
            body_pitch_inertia_kgm2=2.74e6,
            bogie_mass_kg=3400,
            bogie_pitch_inertia_kgm2=6800,
            wheelset_mass_kg=2200,
            primary_stiffness_n_per_m=2.08e6,
            primary_damping_ns_per_m=8e4,
            secondary_stiffness_n_per_m=0.8e6,
            secondary_damping_ns_per_m=9e4,
        )
        train = Train.from_vehicles("CRH3", [car] * cars, characteristic_length_m=26.3)
    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, damping_ratio=0.02
    )
    return bridge, train


def straightforward(
    bridge: Bridge, train: Train, speed: float, n_modes: int, dt: float, free_s: float
) -> float:
    """Per-speed, per-step assembly of the whole coupled system (bridge modes + 6 free DOFs
    per car, wheels eliminated by the contact constraint) and a dense solve. Returns the max
    midspan displacement. Independent of the condensed core (checks it as well)."""
    B = modal_basis(bridge, n_modes)
    nb, nc = B.n, len(train.vehicles)
    n = nb + 6 * nc
    mats = [vbi.car_matrices(v) for v in train.vehicles]
    P = train.loads_n
    p = train.positions_m
    L = bridge.span_m
    T = (L + train.length_m) / speed + free_s
    nsteps = int(np.ceil(T / dt - 1e-9))
    phi_mid = B.shape(0.5 * L)
    a0, a1, a2 = 4 / dt**2, 2 / dt, 4 / dt
    x = np.zeros(n)
    xd = np.zeros(n)
    xdd = np.zeros(n)
    best = 0.0
    for k in range(1, nsteps + 1):
        t = k * dt
        G = B.shape(speed * t - p)  # (n_ax, nb)
        M = np.zeros((n, n))
        C = np.zeros((n, n))
        K = np.zeros((n, n))
        M[:nb, :nb] = np.diag(B.mass)
        C[:nb, :nb] = np.diag(B.damping)
        K[:nb, :nb] = np.diag(B.stiffness)
        for c, (Mc, Cc, Kc) in enumerate(mats):
            # DOF map of the car: [u (6) | w (4) = G_c q]
            Tm = np.zeros((10, n))
            Tm[:6, nb + 6 * c : nb + 6 * c + 6] = np.eye(6)
            Tm[6:, :nb] = G[4 * c : 4 * c + 4]
            M += Tm.T @ Mc @ Tm
            C += Tm.T @ Cc @ Tm
            K += Tm.T @ Kc @ Tm
        F = np.zeros(n)
        F[:nb] = G.T @ P
        Kh = K + a0 * M + a1 * C
        r = F + M @ (a0 * x + a2 * xd + xdd) + C @ (a1 * x + xd)
        xn = np.linalg.solve(Kh, r)
        xddn = a0 * (xn - x) - a2 * xd - xdd
        xd = xd + 0.5 * dt * (xdd + xddn)
        x, xdd = xn, xddn
        best = max(best, abs(float(x[:nb] @ phi_mid)))
    return best


def _sweep(
    bridge: Bridge, train: Train, speeds: np.ndarray, st: SolverSettings
) -> tuple[list, float]:
    t0 = time.perf_counter()
    res = vbi.solve_many(bridge, train, speeds, st)
    return res, time.perf_counter() - t0


COLD = """
import time, numpy as np
t0 = time.perf_counter()
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings
import bench_vbi
b, tr = bench_vbi.paper_case()
speeds = np.arange(50.0, 500.0 + 1e-9, 1.0) / 3.6
vbi.solve_many(b, tr, speeds, SolverSettings(n_modes={nm}, time_step_s=1e-3,
               keep_histories=False, kernel="compiled"))
print(time.perf_counter() - t0)
"""


def _cold(n_modes: int, cache_dir: str | None) -> float:
    """Wall time of import + the sweep in a fresh process (numba cache dir optional)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run(
        [sys.executable, "-c", COLD.format(nm=n_modes)],
        env=env,
        cwd=os.path.dirname(os.path.abspath(__file__)),
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--modes", type=int, nargs="+", default=[10, 3])
    ap.add_argument("--straightforward", action="store_true")
    ap.add_argument("--check-speeds-kmh", type=float, nargs="+", default=[200.0, 300.0, 460.0])
    ap.add_argument("--no-cold", action="store_true", help="skip the fresh-process figures")
    args = ap.parse_args()
    bridge, train = paper_case()
    speeds = np.asarray(kmh_to_ms(np.arange(50.0, 500.0 + 1e-9, 1.0)))
    print(
        f"VBI sweep: {train.name} {len(train.vehicles)} cars, {train.n_axles} axles, "
        f"L = {bridge.span_m} m, {speeds.size} speeds 50–500 km/h, dt = 1 ms "
        f"({os.cpu_count()} cores; timings on a shared machine are noisy)"
    )
    for nm in args.modes:
        st = SolverSettings(n_modes=nm, time_step_s=1e-3, keep_histories=False)
        fast_st = replace(st, kernel="compiled")
        vbi.solve_many(bridge, train, speeds[:2], fast_st)  # load / compile once
        fast, wall = _sweep(bridge, train, speeds, fast_st)
        ref, wall_np = _sweep(bridge, train, speeds, replace(st, kernel="numpy"))
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        steps = sum(int(r.info["n_steps"]) for r in fast)
        daf = np.array([r.daf for r in fast])
        k = int(np.argmax(daf))
        d_max = max(
            abs(a.max_displacement_m / c.max_displacement_m - 1)
            for a, c in zip(fast, ref, strict=True)
        )
        a_max = max(
            abs(a.max_acceleration_m_s2 / c.max_acceleration_m_s2 - 1)
            for a, c in zip(fast, ref, strict=True)
        )
        target = f", target ≤ {TARGET_S} s ({wall / TARGET_S:.2f}× the target)" if nm == 10 else ""
        print(
            f"  compiled, {nm:2d} modes: warm {wall:6.2f} s{target}; numpy path {wall_np:6.2f} s "
            f"→ {wall_np / wall:5.1f}× faster; {steps:,} passage-steps "
            f"({wall / steps * 1e6:.2f} µs each); peak memory (max RSS) {rss:.0f} MiB"
        )
        print(
            f"    max DAF {daf[k]:.4f} at {ms_to_kmh(fast[k].speed_m_s):.0f} km/h; "
            f"|Δ| compiled vs numpy: max displacement {d_max:.1e}, max acceleration {a_max:.1e}"
        )
        if not args.no_cold:
            with tempfile.TemporaryDirectory() as tmp:
                jit = _cold(nm, tmp)
                cached = _cold(nm, tmp)
            print(
                f"    cold (fresh process, import + sweep): {jit:6.2f} s with an empty compile "
                f"cache (JIT), {cached:6.2f} s with the cache"
            )
        if args.straightforward:
            _straightforward_report(bridge, train, fast, wall, nm, args.check_speeds_kmh)


def _straightforward_report(
    bridge: Bridge, train: Train, res: list, wall: float, nm: int, check_kmh: list[float]
) -> None:
    steps = sum(int(r.info["n_steps"]) for r in res)
    t_sf = 0.0
    worst = 0.0
    for vk in check_kmh:
        t1 = time.perf_counter()
        j = round(vk - 50)
        free = float(res[0].info["free_vibration_s"])
        d_sf = straightforward(bridge, train, float(kmh_to_ms(vk)), nm, 1e-3, free)
        t_sf += time.perf_counter() - t1
        worst = max(worst, abs(res[j].max_displacement_m / d_sf - 1))
    sel = [round(vk - 50) for vk in check_kmh]
    frac = sum(res[j].info["n_steps"] for j in sel) / steps
    t_sf_all = t_sf / frac
    print(
        f"    straightforward: {t_sf:6.2f} s for {len(sel)} speeds → ≈ {t_sf_all:7.0f} s for the "
        f"sweep (extrapolated by step count); ratio ≈ {t_sf_all / wall:5.0f}×; "
        f"max |Δ max displacement| = {worst:.2e}"
    )


if __name__ == "__main__":
    main()
