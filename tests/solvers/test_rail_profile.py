"""Rail irregularities in the core: contact condition z = w − r, static start, outputs."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load, moving_load_fe, moving_mass, sprung_mass, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import modal_basis, rigid_basis
from bridgecheck.solvers.sprung_mass import SprungMassParameters
from bridgecheck.solvers.time_stepping import integrate
from bridgecheck.solvers.track import RailProfile
from bridgecheck.solvers.vehicle_system import VehicleSystem

from _support.paper_case import crh3, paper_bridge
from _support.rail import PolynomialProfile, SineProfile, SumProfile

ST = SolverSettings(n_modes=5, time_step_s=1e-3, free_vibration_s=0.2)
SPEEDS = np.array([160.0, 300.0]) / 3.6


def _hist_close(a, b, rel):
    return np.max(np.abs(a - b)) <= rel * np.abs(b).max()


def test_test_profiles_follow_the_protocol():
    assert isinstance(SineProfile(1e-3, 10.0), RailProfile)
    assert isinstance(PolynomialProfile(), RailProfile)


@pytest.mark.parametrize("module", [vbi, sprung_mass, moving_mass])
def test_zero_profile_is_the_smooth_track_bit_for_bit(module, kernel_path):
    """r ≡ 0 adds exact zeros to every term: on the numpy path the very same numbers as no
    profile. The compiled kernel integrates units on smooth rigid ground by a shorter exact
    form that a profile switches off, so there the two agree to round-off: 1e-12 of the peak
    (displacement, contact force), 1e-10 for accelerations (× 1/(ωΔt)², see
    test_kernel.py)."""
    b, tr = paper_bridge(), crh3(2)
    smooth = module.solve_many(b, tr, SPEEDS, ST)
    zero = module.solve_many(b, tr, SPEEDS, replace(ST, irregularity=PolynomialProfile()))
    for s, z in zip(smooth, zero, strict=True):
        pairs = (
            (s.displacement_m, z.displacement_m, 1e-12),
            (s.acceleration_m_s2, z.acceleration_m_s2, 1e-10),
            (s.vehicle.contact_force_n, z.vehicle.contact_force_n, 1e-12),
            (s.vehicle.body_acceleration_m_s2, z.vehicle.body_acceleration_m_s2, 1e-10),
        )
        for a, c, tol in pairs:
            if kernel_path == "compiled":
                assert np.max(np.abs(a - c), initial=0.0) <= tol * np.abs(a).max(initial=0.0)
            else:
                assert np.array_equal(a, c)


@pytest.mark.parametrize("module", [vbi, sprung_mass, moving_mass])
def test_constant_profile_is_the_smooth_track(module, kernel_path):
    """A constant elevation (5 mm) shifts the vehicles rigidly: the static start on it gives
    the smooth-track response. 1e-12 of each peak for displacement and contact force (the
    K·r terms cancel to round-off); deck acceleration 1e-10 of its peak (differences of nearly
    equal numbers, ×1/(ωΔt)²). The body displacement carries the 5 mm shift, so its
    acceleration a₀(u_{n+1} − u_n) − … has an absolute round-off ≈ a₀·ε·|r| = 4e6 · 2.2e-16 ·
    5e-3 ≈ 4e-12 m/s² per step (measured 1.1e-11): bound 1e-10 m/s². On the compiled path
    a profile switches off the kernel's shorter form for units on smooth rigid ground, so the
    two runs differ in arithmetic as the kernel and the numpy path do: displacement and
    contact force 5e-12 (the kernel-vs-numpy bound of test_kernel.py)."""
    tol = 5e-12 if kernel_path == "compiled" else 1e-12
    b, tr = paper_bridge(), crh3(2)
    smooth = module.solve_many(b, tr, SPEEDS, ST)
    const = module.solve_many(b, tr, SPEEDS, replace(ST, irregularity=PolynomialProfile(c0=5e-3)))
    for s, c in zip(smooth, const, strict=True):
        assert _hist_close(c.displacement_m, s.displacement_m, tol)
        assert _hist_close(c.acceleration_m_s2, s.acceleration_m_s2, 1e-10)
        assert _hist_close(c.vehicle.contact_force_n, s.vehicle.contact_force_n, tol)
        if module is not moving_mass:
            body_s, body_c = s.vehicle.body_acceleration_m_s2, c.vehicle.body_acceleration_m_s2
            assert np.max(np.abs(body_c - body_s)) <= 1e-10


@pytest.mark.parametrize("module", [vbi, sprung_mass])
def test_superposition_smooth_plus_profile_only(module):
    """Linear models: (gravity loads, smooth) + (no gravity loads, profile) = (both), 1e-9 of
    the peak of the deck histories and contact forces (round-off of three separate
    integrations; measured ≤ 3e-11). The body acceleration a₀(u_{n+1} − u_n) − … of a body
    displaced by the grade and the curve (|u| ≈ 5 cm) carries an absolute round-off
    ≈ a₀·ε·|u| ≈ 4e-11 m/s² per step (measured 1.6e-10): bound 1e-9 m/s²."""
    b, tr = paper_bridge(), crh3(2)
    basis = modal_basis(b, 5)
    prof = SumProfile((SineProfile(2e-3, 12.0), PolynomialProfile(c1=1e-4, c2=2e-6)))
    sysm = module.system(tr)
    unloaded = VehicleSystem(**{**sysm.__dict__, "static_loads_n": np.zeros(tr.n_axles)})
    args = dict(x_out_m=[8.0, 16.0], front_x0_m=-20.0)
    n = 2400
    full = integrate(basis, sysm, SPEEDS, 1e-3, n, profile=prof, **args)
    smooth = integrate(basis, sysm, SPEEDS, 1e-3, n, **args)
    rail = integrate(basis, unloaded, SPEEDS, 1e-3, n, profile=prof, **args)
    for f, s, r in zip(full, smooth, rail, strict=True):
        for a in ("displacement_m", "acceleration_m_s2"):
            assert _hist_close(getattr(s, a) + getattr(r, a), getattr(f, a), 1e-9), a
        body = s.body_acceleration_m_s2 + r.body_acceleration_m_s2 - f.body_acceleration_m_s2
        assert np.max(np.abs(body)) < 1e-9
        assert _hist_close(s.contact_force_n + r.contact_force_n, f.contact_force_n, 1e-9)
        assert np.abs(r.displacement_m).max() > 1e-3 * np.abs(s.displacement_m).max()


def test_sprung_mass_on_a_sine_matches_the_base_excited_oscillator():
    """One sprung mass on rigid ground over r = a sin(2πx/λ): after the start transient has
    decayed (ζ = c/(2√(kM₂)) = 0.25, 4 s ≈ e⁻¹³) the amplitudes are those of a base-excited
    1-DOF oscillator: |Z| = |z|·√(k² + (cω)²)/√((k − M₂ω²)² + (cω)²), body acceleration ω²|Z|,
    contact force F − P = −(M₁z̈ + M₂Z̈). ω = 2πv/λ = 2.0 Hz, near f_n = 2.07 Hz. Tolerance
    1e-3: Newmark's period error (ωΔt)²/12 ≈ 1e-5 shifts the resonance by that much, and the
    peak of a sampled sine is low by at most (ωΔt)²/8 ≈ 2e-5."""
    m1, m2, k, c, P = 2200.0, 12300.0, 2.08e6, 8e4, 1.4e5
    a, lam, v = 1e-3, 15.0, 30.0
    tr = Train.from_axles("one", [0.0], P)
    params = SprungMassParameters(
        unsprung_kg=m1, sprung_kg=m2, stiffness_n_per_m=k, damping_ns_per_m=c
    )
    st_ = SolverSettings(time_step_s=1e-3, irregularity=SineProfile(a, lam, -100.0, 400.0))
    r = sprung_mass.run_on_track(tr, v, 240.0, st_, params)
    w = 2 * math.pi * v / lam
    H = (k + 1j * c * w) / (k - m2 * w * w + 1j * c * w)
    late = r.time_s > r.time_s[-1] - 2.0  # four periods after 6 s
    body = np.abs(r.vehicle.body_acceleration_m_s2[late, 0]).max()
    force = np.abs(r.vehicle.contact_force_n[late, 0] - P).max()
    assert body == pytest.approx(w * w * a * abs(H), rel=1e-3)
    assert force == pytest.approx(w * w * a * abs(m1 + m2 * H), rel=1e-3)


def test_static_start_on_a_grade_has_no_transient():
    """On a uniform grade (1 %) the cars start in the static state of their wheels, moving
    with the grade: the steady state at once, so the contact force stays the axle load and
    the body acceleration zero over 400 m. Round-off: the wheels are up to 4 m high, so the
    spring forces K·z ≈ 8e6 N cancel to ≈ 1e-5 N: bound 1e-9 of P; the accelerations
    a₀(u_{n+1} − u_n) − … of bodies 4 m high carry ≈ a₀·ε·|u| ≈ 4e6·2.2e-16·4 ≈ 3.5e-9 m/s²
    per step (measured 5.4e-9): bound 1e-7 m/s² (rad/s²)."""
    tr = crh3(2)
    st_ = SolverSettings(irregularity=PolynomialProfile(c0=0.02, c1=0.01), approach_m=50.0)
    r = vbi.run_on_track(tr, 200 / 3.6, 350.0, st_)
    assert np.max(np.abs(r.vehicle.contact_force_n / tr.loads_n - 1)) < 1e-9
    assert np.max(np.abs(r.vehicle.body_acceleration_m_s2)) < 1e-7
    assert np.max(np.abs(r.vehicle.body_pitch_acceleration_rad_s2)) < 1e-7
    assert r.time_s[0] == pytest.approx(-50.0 / (200 / 3.6))


def test_start_on_a_vertical_curve_settles_to_the_curve_following_state():
    """Vertical curve r = x²/(2R), R = 5 km: the steady state is the whole car accelerating
    upward with v²/R (body z̈ = −v²/R in the downward-positive convention) and carrying
    Σ F = Σ P + M v²/R. The start is the static state with the grade's velocity, so the only
    transient is the one of the missing inertia load (bounded by v²/R) and it decays: after
    8 s the body acceleration is within 1e-5 m/s² (2e-5 of v²/R; measured 1.5e-6, still
    decaying) and Σ F within 1e-6 of the steady values."""
    tr = crh3(1)
    R, v = 5000.0, 50.0
    prof = PolynomialProfile(c2=1 / (2 * R), x_min_m=-400.0, x_max_m=700.0)
    r = vbi.run_on_track(tr, v, 500.0, SolverSettings(irregularity=prof, approach_m=100.0))
    g = v * v / R
    body = r.vehicle.body_acceleration_m_s2[:, 0]
    late = r.time_s > r.time_s[0] + 8.0
    assert np.max(np.abs(body[late] + g)) < 1e-5
    total = r.vehicle.contact_force_n.sum(axis=1)
    mass = tr.vehicles[0].total_mass_kg
    assert np.max(np.abs(total[late] / (tr.loads_n.sum() + mass * g) - 1)) < 1e-6
    assert np.max(np.abs(body + g)) <= 1.5 * g


def test_vbi_pitch_outputs():
    b, tr = paper_bridge(), crh3(2)
    r = vbi.solve(b, tr, 250 / 3.6, replace(ST, approach_m=10.0))
    pitch = r.vehicle.body_pitch_acceleration_rad_s2
    assert pitch.shape == (r.time_s.size, 2)
    assert np.all(pitch[r.time_s < 0] == 0.0) and np.abs(pitch).max() > 0
    r2 = vbi.solve(b, tr, 250 / 3.6, replace(ST, approach_m=10.0, keep_histories=False))
    np.testing.assert_allclose(
        r2.info["max_body_pitch_acceleration_rad_s2"], np.abs(pitch).max(0), rtol=1e-12
    )


def test_run_on_track_smooth_is_static():
    tr = crh3(1)
    r = vbi.run_on_track(tr, 60.0, 120.0)
    assert r.x_m.size == 0 and r.displacement_m.shape == (r.time_s.size, 0)
    assert np.all(r.vehicle.contact_force_n == tr.loads_n)
    assert np.all(r.vehicle.body_acceleration_m_s2 == 0.0)
    assert r.info["n_steps"] == math.ceil(120.0 / 60.0 / r.info["time_step_s"] - 1e-9)


def test_rigid_basis_equals_bridge_before_arrival():
    """Before the first axle reaches the deck the on-bridge run is the plain-track run."""
    b, tr = paper_bridge(), crh3(1)
    prof = SineProfile(1e-3, 8.0)
    st_ = replace(ST, irregularity=prof, approach_m=60.0)
    on = vbi.solve(b, tr, 50.0, st_)
    off = vbi.run_on_track(tr, 50.0, 20.0, st_)
    before = on.time_s < -1e-9
    k = int(before.sum())
    np.testing.assert_array_equal(on.vehicle.contact_force_n[:k], off.vehicle.contact_force_n[:k])
    assert rigid_basis().n == 0


def test_moving_loads_ignore_the_rail_with_a_warning():
    b, tr = paper_bridge(), crh3(1)
    st_ = SolverSettings(n_modes=5, irregularity=SineProfile(1e-3, 10.0))
    for mod, base in ((moving_load, SolverSettings(n_modes=5)), (moving_load_fe, None)):
        s = replace(st_, discretisation="fe") if base is None else st_
        with pytest.warns(UserWarning, match="moving a? ?load"):
            r = mod.solve(b, tr, 60.0, s)
        assert any("does not feel the rail" in w for w in r.info["warnings"])
        ref = mod.solve(b, tr, 60.0, replace(s, irregularity=None))
        assert r.max_displacement_m == ref.max_displacement_m


def test_bad_rail_inputs_are_one_line_input_errors():
    b, tr = paper_bridge(), crh3(1)
    with pytest.raises(InputError, match=r"settings\.irregularity"):
        vbi.solve(b, tr, 50.0, SolverSettings(irregularity=3.0))  # type: ignore[arg-type]
    short = SineProfile(1e-3, 10.0, x_min_m=-10.0, x_max_m=50.0)
    with pytest.raises(InputError, match=r"settings\.irregularity") as e:
        vbi.solve(b, tr, 50.0, SolverSettings(irregularity=short))
    assert "covering the wheels' path" in str(e.value)
    with pytest.raises(InputError, match=r"settings\.approach_m"):
        vbi.solve(b, tr, 50.0, SolverSettings(approach_m=-5.0))
    with pytest.raises(InputError, match="distance_m"):
        vbi.run_on_track(tr, 50.0, -1.0)


def test_profile_wavelength_sets_the_automatic_time_step():
    """A profile stating its shortest wavelength (1 m) at 100 m/s excites 100 Hz: the automatic
    step resolves it with 20 steps per period (0.5 ms)."""
    tr = crh3(1)
    r = vbi.run_on_track(tr, 100.0, 50.0, SolverSettings(irregularity=SineProfile(1e-4, 1.0)))
    assert r.info["time_step_s"] == pytest.approx(1 / (20 * 100.0))
