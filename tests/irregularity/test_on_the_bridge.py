"""Profiles on the bridge: a ramp against an independent ODE solution, and superposition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bridgecheck.irregularity import Profile, as_rail_profile, sample
from bridgecheck.model.train import Train
from bridgecheck.solvers import sprung_mass, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.sprung_mass import SprungMassParameters

from _support.paper_case import crh3, paper_bridge
from _support.rail import SumProfile

M1, M2, K1, C1, P = 2200.0, 12300.0, 2.08e6, 8e4, 1.4e5
X1, X2, H = 5.0, 15.0, 10e-3  # ramp: 10 mm up over 5…15 m, on the deck


def _smoothstep(x):
    """r = H s(ξ), s = 10ξ³ − 15ξ⁴ + 6ξ⁵ (C²: r″ = 0 at both ends), and r′, r″."""
    xi = np.clip((np.asarray(x, dtype=float) - X1) / (X2 - X1), 0.0, 1.0)
    ell = X2 - X1
    s = xi**3 * (10 - 15 * xi + 6 * xi * xi)
    s1 = 30 * xi**2 * (1 - xi) ** 2 / ell
    s2 = 60 * xi * (1 - xi) * (1 - 2 * xi) / ell**2
    return H * s, H * s1, H * s2


def _ode_solution(bridge, n_modes, v, t_span, t_eval):
    """One sprung mass over the modal beam, eq. (8)–(12) with the rail: the wheel follows
    z = Σφ_n q_n − r, ż = Σφ_n q̇_n − v r′, z̈ = Σφ_n q̈_n − v² r″ (downward positive, no
    convective terms, as the solvers); F = P − M₁z̈ + k(Z − z) + c(Ż − ż); the beam's modes
    m_n q̈_n + c_n q̇_n + k_n q_n = φ_n F. Solved by scipy's DOP853 (rtol 1e-10) from the
    static state on the flat approach. Returns midspan deflection, Z̈ and F at t_eval."""
    L, n = bridge.span_m, np.arange(1, n_modes + 1)
    m = bridge.modal_mass_kg
    w = np.asarray(bridge.circular_frequency(n))
    c = 2 * bridge.damping_ratio * w * m
    k = w * w * m

    def parts(t, y):
        x = v * t
        q, qd, Z, Zd = y[:n_modes], y[n_modes : 2 * n_modes], y[-2], y[-1]
        phi = np.asarray(bridge.mode_shape(n, x))
        r, r1, r2 = (float(a) for a in _smoothstep(x))
        z, zd = phi @ q - r, phi @ qd - v * r1
        spring = K1 * (Z - z) + C1 * (Zd - zd)
        A = np.diag(np.full(n_modes, m)) + M1 * np.outer(phi, phi)
        qdd = np.linalg.solve(A, -c * qd - k * q + phi * (P + M1 * v * v * r2 + spring))
        zdd = phi @ qdd - v * v * r2
        return qdd, -spring / M2, P - M1 * zdd + spring

    def rhs(t, y):
        qdd, Zdd, _ = parts(t, y)
        return np.concatenate([y[n_modes : 2 * n_modes], qdd, [y[-1], Zdd]])

    y0 = np.zeros(2 * n_modes + 2)
    sol = solve_ivp(
        rhs, t_span, y0, method="DOP853", rtol=1e-10, atol=1e-13, t_eval=t_eval, max_step=2e-3
    )
    mid = np.asarray(bridge.mode_shape(n, 0.5 * L))
    defl = mid @ sol.y[:n_modes]
    zdd, force = zip(*[parts(t, y)[1:] for t, y in zip(sol.t, sol.y.T, strict=True)], strict=True)
    return defl, np.array(zdd), np.array(force)


def test_ramp_on_the_bridge_against_the_ode_solution():
    """A 10 mm smooth ramp on the deck under one sprung mass at 40 m/s (3 modes), through the
    library's Profile (spline through points every 0.05 m) and the time-stepped solver at
    Δt = 0.2 ms, against the ODE of the same model (independent integration, exact ramp):
    midspan deflection, sprung-mass acceleration and contact force within 2e-4 of each one's
    peak dynamic amplitude (Newmark's error (ωΔt)²/12 ≈ 2.5e-4 at the third mode, 44 Hz, which
    carries little of the response; the spline's r″ error at 0.05 m is ≈ 1e-4 of the ramp's;
    measured 1.2e-5, 2.6e-6, 3.2e-5). The ramp changes the contact force by more than 5 % of P
    against the smooth track, so the comparison sees it."""
    bridge, v = paper_bridge(), 40.0
    x = np.arange(-120.0, 200.0 + 1e-9, 0.05)
    prof = Profile(x, _smoothstep(x)[0])
    tr = Train.from_axles("one", [0.0], P)
    params = SprungMassParameters(
        unsprung_kg=M1, sprung_kg=M2, stiffness_n_per_m=K1, damping_ns_per_m=C1
    )
    st = SolverSettings(
        n_modes=3,
        time_step_s=2e-4,
        free_vibration_s=0.5,
        irregularity=as_rail_profile(prof),
        approach_m=100.0,
    )
    r = sprung_mass.solve(bridge, tr, v, st, params)
    t = r.time_s
    defl, zdd, force = _ode_solution(bridge, 3, v, (t[0], t[-1]), t)
    got = (
        r.displacement_m[:, 0],
        r.vehicle.body_acceleration_m_s2[:, 0],
        r.vehicle.contact_force_n[:, 0],
    )
    for a, b, base in zip(got, (defl, zdd, force), (0.0, 0.0, P), strict=True):
        amp = np.max(np.abs(b - base))
        assert np.max(np.abs(a - b)) <= 2e-4 * amp
    smooth = sprung_mass.solve(
        bridge,
        tr,
        v,
        SolverSettings(n_modes=3, time_step_s=2e-4, free_vibration_s=0.5, approach_m=100.0),
        params,
    )
    assert np.max(np.abs(smooth.vehicle.contact_force_n[:, 0] - force)) > 0.05 * P


@pytest.mark.parametrize("module", [vbi, sprung_mass])
def test_superposition_of_two_profiles(module):
    """Linear models: R(A + B) = R(A) + R(B) − R(smooth) for a random sample A and a sine B
    (library profiles), histories within 1e-9 of their peak (round-off of four integrations;
    the body acceleration of cars displaced by the rail carries a₀·ε·|u|, bound 1e-9 m/s²;
    measured 2.7e-11 of the peak and 3.3e-11 m/s²)."""
    b, tr = paper_bridge(), crh3(2)
    a_prof = sample("german-high", -300.0, 400.0, (2.0, 120.0), seed=6)
    b_prof = Profile.sine(1.5e-3, 7.0, -300.0, 400.0)
    st = SolverSettings(n_modes=5, time_step_s=1e-3, free_vibration_s=0.3, approach_m=60.0)

    def run(profile):
        from dataclasses import replace

        return module.solve(b, tr, 60.0, replace(st, irregularity=profile))

    both = run(SumProfile((a_prof, b_prof), x_min_m=-300.0, x_max_m=400.0))
    ra, rb, r0 = run(as_rail_profile(a_prof)), run(as_rail_profile(b_prof)), run(None)
    for name in ("displacement_m", "acceleration_m_s2"):
        lin = getattr(ra, name) + getattr(rb, name) - getattr(r0, name)
        full = getattr(both, name)
        assert np.max(np.abs(lin - full)) <= 1e-9 * np.max(np.abs(full)), name
    F = ra.vehicle.contact_force_n + rb.vehicle.contact_force_n - r0.vehicle.contact_force_n
    assert np.max(np.abs(F - both.vehicle.contact_force_n)) <= 1e-9 * tr.loads_n.max()
    body = (
        ra.vehicle.body_acceleration_m_s2
        + rb.vehicle.body_acceleration_m_s2
        - r0.vehicle.body_acceleration_m_s2
    )
    assert np.max(np.abs(body - both.vehicle.body_acceleration_m_s2)) < 1e-9
    assert math.isfinite(both.daf)
