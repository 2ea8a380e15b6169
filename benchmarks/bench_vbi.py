"""VBI speed sweep benchmark (issue #3): 8-car CRH3 on the paper's 32 m span, 50–500 km/h at
1 km/h (451 passages), time step 1 ms, keep_histories=False.

Prints wall time, passages/s and peak memory of the batched solver (bridgecheck.solvers.vbi),
and, side by side, a straightforward per-speed implementation (assemble the full coupled
M(t), C(t), K(t) every step and solve it densely) on a few speeds: time ratio and agreement.

Run:  .venv/bin/python benchmarks/bench_vbi.py [--modes 3 10]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train, Vehicle
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import modal_basis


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
    sysm = vbi.system(train)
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--modes", type=int, nargs="+", default=[3, 10])
    ap.add_argument("--check-speeds-kmh", type=float, nargs="+", default=[200.0, 300.0, 460.0])
    args = ap.parse_args()
    bridge, train = paper_case()
    speeds = np.arange(50.0, 500.0 + 1e-9, 1.0) / 3.6
    print(
        f"VBI sweep: {train.name} {len(train.vehicles)} cars, {train.n_axles} axles, "
        f"L = {bridge.span_m} m, {speeds.size} speeds 50–500 km/h, dt = 1 ms"
    )
    for nm in args.modes:
        st = SolverSettings(n_modes=nm, time_step_s=1e-3, keep_histories=False)
        t0 = time.perf_counter()
        res = vbi.solve_many(bridge, train, speeds, st)
        wall = time.perf_counter() - t0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        steps = sum(int(r.info["n_steps"]) for r in res)
        daf = np.array([r.daf for r in res])
        k = int(np.argmax(daf))
        print(
            f"  batched, {nm:2d} modes: wall {wall:6.2f} s, {speeds.size / wall:6.1f} passages/s, "
            f"{steps:,} passage-steps, "
            f"peak memory (process max RSS) {rss:.0f} MiB; max DAF {daf[k]:.4f} at {res[k].speed_kmh:.0f} km/h"
        )
        # straightforward per-speed implementation on a few speeds
        t_sf = 0.0
        worst = 0.0
        for vk in args.check_speeds_kmh:
            t1 = time.perf_counter()
            d_sf = straightforward(
                bridge, train, vk / 3.6, nm, 1e-3, float(res[0].info["free_vibration_s"])
            )
            t_sf += time.perf_counter() - t1
            j = int(round(vk - 50))
            worst = max(worst, abs(res[j].max_displacement_m / d_sf - 1))
        # extrapolate the per-speed cost to the 451 speeds (cost ∝ number of steps ∝ 1/v)
        sel = [int(round(vk - 50)) for vk in args.check_speeds_kmh]
        frac = sum(res[j].info["n_steps"] for j in sel) / steps
        t_sf_all = t_sf / frac
        print(
            f"  straightforward, {nm:2d} modes: {t_sf:6.2f} s for {len(sel)} speeds "
            f"→ ≈ {t_sf_all:7.0f} s for the sweep (extrapolated by step count); "
            f"time ratio ≈ {t_sf_all / wall:5.0f}×; max |Δ max displacement| = {worst:.2e} (relative)"
        )


if __name__ == "__main__":
    main()
