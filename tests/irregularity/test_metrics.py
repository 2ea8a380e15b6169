"""Vehicle figures of a passage: a sine on rigid track against the car's frequency response."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.irregularity import BODY_POINTS, Profile, as_rail_profile, vehicle_metrics
from bridgecheck.solvers import sprung_mass, vbi
from bridgecheck.solvers.base import SolverSettings

from _support.paper_case import crh3, paper_bridge


def steady_state(train, amplitude_m, wavelength_m, speed_m_s):
    """Steady-state amplitudes of one 10-DOF car over r = a sin(kx) on rigid ground, solved in
    the frequency domain (independent of the time stepping): the wheels follow z_j = −r(x_j),
    Z_j = −a e^{−ik p_j}; (K_uu + iωC_uu − ω²M_uu) U = −(K_uw + iωC_uw) Z; body acceleration
    −ω²(U_z ± l_c U_θ); contact force F − P = ω² m_w Z − (K_wu + iωC_wu) U − (K_ww + iωC_ww) Z.
    Returns (|a| above front bogie, centre, above rear bogie; |F − P|/P per axle)."""
    veh = train.vehicles[0]
    M, C, K = vbi.car_matrices(veh)
    k = 2 * math.pi / wavelength_m
    w = k * speed_m_s
    Z = -amplitude_m * np.exp(-1j * k * train.positions_m[:4])
    f, s = slice(0, 6), slice(6, 10)
    D = K + 1j * w * C
    U = np.linalg.solve(D[f, f] - w * w * M[f, f], -D[f, s] @ Z)
    lc = 0.5 * veh.bogie_spacing_m
    body = np.abs(-w * w * np.array([U[0] + lc * U[1], U[0], U[0] - lc * U[1]]))
    dF = w * w * np.diag(M)[6:] * Z - D[s, f] @ U - D[s, s] @ Z
    return body, np.abs(dF) / train.loads_n[:4]


@pytest.mark.parametrize(
    "wavelength_m, speed_m_s", [(20.0, 25.0), (10.0, 50.0), (3.0, 60.0)]
)  # 1.25 Hz (body), 5 Hz (bogie), 20 Hz (wheel inertia)
def test_sine_on_rigid_track_is_the_frequency_response(wavelength_m, speed_m_s):
    """After 10 s the start transient is gone (slowest τ = 0.63 s: e⁻¹⁶) and the last 3 s are
    the steady state: body accelerations at the three points and ΔP/P per axle within 2e-3 of
    the frequency-domain amplitudes. Error budget at Δt = 0.5 ms: Newmark's period error
    (ωΔt)²/12 ≤ 3e-4 (× the resonance amplification, Q ≤ 2.5), the sampled peak
    (ωΔt)²/8 ≤ 5e-4."""
    tr, a = crh3(1), 1e-3
    distance = 13.0 * speed_m_s
    prof = Profile.sine(a, wavelength_m, -60.0, distance + 10.0)
    st = SolverSettings(irregularity=as_rail_profile(prof), time_step_s=5e-4)
    r = vbi.run_on_track(tr, speed_m_s, distance, st)
    m = vehicle_metrics(r, tr, t_from_s=10.0)
    body, dpp = steady_state(tr, a, wavelength_m, speed_m_s)
    np.testing.assert_allclose(m.body_max_m_s2[0], body, rtol=2e-3)
    np.testing.assert_allclose(m.wheel_unloading, dpp, rtol=2e-3)
    assert m.window_s[0] >= 10.0 and not m.contact_lost


def test_smooth_track_gives_zero_figures():
    tr = crh3(2)
    r = vbi.run_on_track(tr, 60.0, 200.0)
    m = vehicle_metrics(r, tr)
    assert m.max_body_acceleration_m_s2 == 0.0 and m.max_wheel_unloading == 0.0
    assert m.max_sperling == 0.0 and m.body_max_m_s2.shape == (2, len(BODY_POINTS))


def test_body_points_are_centre_plus_minus_half_the_bogie_spacing():
    """Above the front bogie z̈ + l_c θ̈, above the rear z̈ − l_c θ̈ (the solvers' convention)."""
    b, tr = paper_bridge(), crh3(2)
    prof = Profile.sine(2e-3, 12.0, -300.0, 400.0)
    st = SolverSettings(n_modes=3, irregularity=as_rail_profile(prof), approach_m=50.0)
    r = vbi.solve(b, tr, 70.0, st)
    m = vehicle_metrics(r, tr)
    z = r.vehicle.body_acceleration_m_s2[r.time_s >= 0]
    th = r.vehicle.body_pitch_acceleration_rad_s2[r.time_s >= 0]
    lc = 9.0
    np.testing.assert_allclose(m.body_max_m_s2[:, 0], np.abs(z + lc * th).max(0), rtol=1e-14)
    np.testing.assert_allclose(m.body_max_m_s2[:, 1], np.abs(z).max(0), rtol=1e-14)
    np.testing.assert_allclose(m.body_max_m_s2[:, 2], np.abs(z - lc * th).max(0), rtol=1e-14)
    f = r.vehicle.contact_force_n[r.time_s >= 0]
    np.testing.assert_allclose(m.wheel_unloading, (tr.loads_n - f.min(0)) / tr.loads_n)
    assert m.window_s[0] == pytest.approx(0.0, abs=r.info["time_step_s"])
    assert np.all(m.body_max_lowpass_m_s2 <= m.body_max_m_s2 * 1.01)


def test_contact_loss_is_reported():
    """A 5 mm, 2 m wave at 80 m/s asks the wheelset for m_w v² a k² ≈ 700 kN upward, far more
    than its 145 kN load: the contact force crosses zero and the figures say so."""
    tr = crh3(1)
    prof = Profile.sine(5e-3, 2.0, -60.0, 300.0)
    r = vbi.run_on_track(tr, 80.0, 200.0, SolverSettings(irregularity=as_rail_profile(prof)))
    m = vehicle_metrics(r, tr)
    assert m.contact_lost and m.contact.axles == (0, 1, 2, 3)
    assert m.max_wheel_unloading > 1.0
    assert "contact lost" in m.contact.describe() and m.contact.first_time_s is not None
    assert m.as_dict()["contact_loss_axles"] == [0, 1, 2, 3]


def test_metrics_need_a_vbi_response_with_histories():
    tr = crh3(1)
    st = SolverSettings(keep_histories=False)
    with pytest.raises(InputError, match="keep_histories"):
        vehicle_metrics(
            vbi.run_on_track(tr, 50.0, 50.0).__class__(
                **{**vbi.run_on_track(tr, 50.0, 50.0).__dict__, "vehicle": None}
            ),
            tr,
        )
    r = sprung_mass.run_on_track(tr, 50.0, 50.0, st)
    with pytest.raises(InputError, match="response"):
        vehicle_metrics(r, tr)
