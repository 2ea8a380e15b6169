"""Newmark core: SDOF closed forms, second-order convergence, energy, batch == single."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load_fe, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import modal_basis
from bridgecheck.solvers.newmark import MAX_TIME_STEP_S, auto_time_step, newmark_linear
from bridgecheck.solvers.time_stepping import integrate
from bridgecheck.solvers.vehicle_system import VehicleSystem

from _support.paper_case import crh3_car, paper_bridge


def _sdof_free_error(dt: float) -> float:
    w = 2 * math.pi * 5.0
    T = 1.0
    n = round(T / dt)
    x, _, _ = newmark_linear([[1.0]], [[0.0]], [[w * w]], np.zeros((n + 1, 1)), dt, x0=[1.0])
    t = np.arange(n + 1) * dt
    return float(np.max(np.abs(x[:, 0] - np.cos(w * t))))


def test_sdof_free_vibration_second_order():
    e1, e2, e3 = (_sdof_free_error(dt) for dt in (2e-3, 1e-3, 5e-4))
    # average acceleration: phase error ∝ (ωΔt)² → halving Δt divides the error by 4
    # (ratio within [3.6, 4.4]: asymptotic regime, ωΔt ≤ 0.063); absolute error at 1 ms < 1e-2
    assert 3.6 < e1 / e2 < 4.4 and 3.6 < e2 / e3 < 4.4
    assert e2 < 1e-2


def test_sdof_damped_harmonic_vs_closed_form():
    m, w, z = 2.0, 2 * math.pi * 3.0, 0.05
    k, c = m * w * w, 2 * z * w * m
    Om, F0 = 2 * math.pi * 2.0, 10.0
    dt, T = 2.5e-4, 3.0
    t = np.arange(round(T / dt) + 1) * dt
    x, _, _ = newmark_linear([[m]], [[c]], [[k]], (F0 * np.sin(Om * t))[:, None], dt)
    # closed form (Clough & Penzien eq. 3-29 family): steady part + free transient fitted to
    # x(0) = 0, ẋ(0) = 0
    r = Om / w
    den = (1 - r * r) ** 2 + (2 * z * r) ** 2
    xs = F0 / k / den * ((1 - r * r) * np.sin(Om * t) - 2 * z * r * np.cos(Om * t))
    wd = w * math.sqrt(1 - z * z)
    B = F0 / k / den * 2 * z * r
    A = (-F0 / k / den * (1 - r * r) * Om + z * w * B) / wd
    xt = np.exp(-z * w * t) * (A * np.sin(wd * t) + B * np.cos(wd * t))
    ref = xs + xt
    # (ωΔt)² ≈ 2.2e-3 → phase error after 9 cycles ≈ 1e-3 of the amplitude; allow 2e-3
    assert np.max(np.abs(x[:, 0] - ref)) < 2e-3 * np.max(np.abs(ref))


def test_core_energy_conserved_undamped_free_vibration():
    b = Bridge(span_m=32.0, ei_nm2=3.55e10 * 11.092, mass_kg_per_m=38622.5, damping_ratio=0.0)
    B = modal_basis(b, 5)
    sysm = VehicleSystem(
        axle_positions_m=np.array([0.0]), static_loads_n=np.array([1.0]), wheel_mass_kg=np.zeros(1)
    )
    q0 = np.array([1e-3, 0, 2e-4, 0, 1e-5])
    # the axle stays off the bridge (front at −1e4 m at speed ~0)
    ps = integrate(
        B, sysm, [1e-9], 1e-3, 2000, x_out_m=[16.0], front_x0_m=-1e4, keep_states=True, q0=q0
    )[0]
    q, qd = ps.states["q"], ps.states["qd"]
    E = 0.5 * (qd**2 * B.mass).sum(1) + 0.5 * (q**2 * B.stiffness).sum(1)
    # average acceleration conserves the quadratic energy of an undamped LTI system exactly:
    # drift only from round-off (1e-12 relative over 2000 steps)
    assert np.max(np.abs(E / E[0] - 1)) < 1e-12


def test_core_equals_reference_newmark_for_modal_moving_load():
    b = paper_bridge()
    B = modal_basis(b, 3)
    v, dt, n = 60.0, 1e-3, 900
    P = np.array([1.5e5, 1.5e5, 1.5e5])
    pos = np.array([0.0, 2.5, 18.0])
    F = np.zeros((n + 1, 3))
    for i in range(n + 1):
        F[i] = (P[:, None] * B.shape(v * i * dt - pos)).sum(0)
    x, _, _ = newmark_linear(np.diag(B.mass), np.diag(B.damping), np.diag(B.stiffness), F, dt)
    sysm = VehicleSystem(axle_positions_m=pos, static_loads_n=P, wheel_mass_kg=np.zeros(3))
    ps = integrate(B, sysm, [v], dt, n, x_out_m=[16.0])[0]
    ref = x @ B.shape(16.0)
    # same scheme, same algebra: round-off only
    assert np.max(np.abs(ps.displacement_m[:, 0] - ref)) < 1e-12 * np.abs(ref).max()


def test_batch_equals_single_speed_runs():
    b = paper_bridge()
    tr = Train.from_vehicles("CRH3x1", [crh3_car()])
    st = SolverSettings(n_modes=4, free_vibration_s=0.1)
    speeds = [40.0, 70.0, 110.0]
    many = vbi.solve_many(b, tr, speeds, st)
    for v, r in zip(speeds, many, strict=False):
        one = vbi.solve(b, tr, v, st)
        assert r.speed_m_s == v
        # identical arithmetic per speed; batching only changes BLAS blocking (1e-12)
        assert np.allclose(
            r.displacement_m,
            one.displacement_m,
            rtol=0,
            atol=1e-12 * np.abs(one.displacement_m).max(),
        )
        assert r.max_displacement_m == pytest.approx(one.max_displacement_m, rel=1e-12)
        assert np.allclose(r.vehicle.contact_force_n, one.vehicle.contact_force_n, rtol=1e-12)


def test_auto_time_step_rule():
    b = paper_bridge()
    B = modal_basis(b, 10)
    dt = auto_time_step(B)
    # ≤ 1 ms and ≥ 20 steps per period of the highest acceleration mode (f3 = 44.08 Hz)
    assert dt <= MAX_TIME_STEP_S
    assert dt <= 1 / (20 * 44.08) + 1e-15
    assert auto_time_step(B, [100.0]) == pytest.approx(1 / 2000)
    r = moving_load_fe.solve(
        b, Train.from_axles("one", [0.0], [1e5]), 50.0, SolverSettings(discretisation="modal")
    )
    assert r.info["time_step_s"] == dt


def test_bad_speed_and_time_step_raise_input_error():
    b = paper_bridge()
    tr = Train.from_axles("one", [0.0], [1e5])
    with pytest.raises(InputError, match="speed_m_s"):
        moving_load_fe.solve(b, tr, -3.0)
    with pytest.raises(InputError, match="speed_m_s"):
        moving_load_fe.solve(b, tr, float("nan"))
    with pytest.raises(InputError, match="time_step_s"):
        moving_load_fe.solve(b, tr, 50.0, SolverSettings(time_step_s=0.0))
    with pytest.raises(InputError, match="output_x_m"):
        moving_load_fe.solve(b, tr, 50.0, SolverSettings(output_x_m=(40.0,)))
