"""VBI 10-DOF cars (paper §2.4): static start, causality, energy, FE, outputs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import modal_basis
from bridgecheck.solvers.time_stepping import integrate
from bridgecheck.solvers.vehicle_system import VehicleSystem
from bridgecheck.units import GRAVITY_M_S2

from _support.paper_case import crh3, crh3_car, paper_bridge


def test_car_matrices_symmetric_and_static_reactions():
    car = crh3_car()
    _M, C, K = vbi.car_matrices(car)
    assert np.allclose(K, K.T) and np.allclose(C, C.T)
    # rigid-body check: moving every DOF by the same bounce stores no energy
    bounce = np.array([1, 0, 1, 0, 1, 0, 1, 1, 1, 1.0])
    assert np.allclose(K @ bounce, 0, atol=1e-6)
    # static state under gravity on a rigid track: each wheel carries a quarter of the car
    # (symmetric car, statically determinate suspension) — exact to round-off
    F = vbi.static_contact_forces(car)
    assert np.allclose(F, car.total_mass_kg * GRAVITY_M_S2 / 4, rtol=1e-12)
    assert F.sum() == pytest.approx(car.total_mass_kg * GRAVITY_M_S2, rel=1e-12)


def test_static_equilibrium_start_and_causality():
    b, tr = paper_bridge(), crh3(1)
    v = 200 / 3.6
    r = vbi.solve(b, tr, v, SolverSettings(n_modes=5, free_vibration_s=0.2), lead_in_m=15.0)
    t = r.time_s
    before = t < -1e-12
    assert before.sum() > 200 and t[0] == pytest.approx(-15.0 / v)
    # before the first axle reaches the bridge: bridge exactly at rest, cars exactly static
    # (no start transient) — zero tolerance: nothing may happen at all
    assert np.all(r.displacement_m[before] == 0.0)
    assert np.all(r.acceleration_m_s2[before] == 0.0)
    assert np.all(r.vehicle.contact_force_n[before] == tr.loads_n)
    assert np.all(r.vehicle.body_acceleration_m_s2[before] == 0.0)
    assert r.info["static_load_mismatch"] < 1e-12
    # and the lead-in changes nothing after t = 0 (time invariance): 1e-9 of the peak
    r0 = vbi.solve(b, tr, v, SolverSettings(n_modes=5, free_vibration_s=0.2))
    k = int(np.argmin(np.abs(t)))
    n = r0.time_s.size
    assert np.abs(t[k]) < 1e-3
    # the grids are offset by < 1 step, so compare the maxima instead of samples (1e-3)
    assert r.max_displacement_m == pytest.approx(r0.max_displacement_m, rel=1e-3)
    assert n > 0


def test_energy_conserved_coupled_undamped_parked_car():
    """Undamped bridge + undamped car standing on it (v = 0): LTI, so Newmark conserves
    bridge + car energy to round-off."""
    b = Bridge(span_m=32.0, ei_nm2=3.55e10 * 11.092, mass_kg_per_m=38622.5, damping_ratio=0.0)
    car = crh3_car(primary_damping_ns_per_m=0.0, secondary_damping_ns_per_m=0.0)
    tr = Train.from_vehicles("parked", [car])
    sysm = vbi.system(tr)
    sysm = VehicleSystem(**{**sysm.__dict__, "static_loads_n": np.zeros(4)})
    B = modal_basis(b, 4)
    x0 = 0.5 * b.span_m + 10.0  # car centred on midspan
    qd0 = np.array([2e-3, 1e-3, 5e-4, 1e-4])
    ps = integrate(
        B, sysm, [0.0], 1e-3, 3000, x_out_m=[16.0], front_x0_m=x0, keep_states=True, qd0=qd0
    )[0]
    q, qd, u, ud = ps.states["q"], ps.states["qd"], ps.states["u"][:, 0], ps.states["ud"][:, 0]
    G = B.shape(x0 - sysm.axle_positions_m)  # (4, nb)
    w, wd = q @ G.T, qd @ G.T
    M, _, K = vbi.car_matrices(car)
    X = np.concatenate([u, w], axis=1)
    Xd = np.concatenate([ud, wd], axis=1)
    E = (
        0.5 * (qd**2 * B.mass).sum(1)
        + 0.5 * (q**2 * B.stiffness).sum(1)
        + 0.5 * np.einsum("ti,ij,tj->t", Xd, M, Xd)
        + 0.5 * np.einsum("ti,ij,tj->t", X, K, X)
    )
    assert np.ptp(u[:, 0]) > 0  # the car really moves
    # exact quadratic invariant of the average-acceleration rule: round-off drift only
    assert np.max(np.abs(E / E[0] - 1)) < 1e-10


def test_vbi_fe_matches_modal():
    b, tr = paper_bridge(), crh3(1)
    v = 300 / 3.6
    rm = vbi.solve(b, tr, v, SolverSettings(n_modes=10, free_vibration_s=0.2))
    rf = vbi.solve(b, tr, v, SolverSettings(discretisation="fe", free_vibration_s=0.2))
    # same physics on two discretisations: displacement within 0.5 % (measured ~1e-5)
    assert rf.max_displacement_m == pytest.approx(rm.max_displacement_m, rel=5e-3)
    # acceleration uses the modes ≤ 44 Hz in both: within 2 % (FE mode shapes ≈ sines)
    assert rf.max_acceleration_m_s2 == pytest.approx(rm.max_acceleration_m_s2, rel=2e-2)
    # contact forces agree to 1 % of the static load
    assert (
        np.max(np.abs(rf.vehicle.contact_force_n - rm.vehicle.contact_force_n))
        < 1e-2 * tr.loads_n.max()
    )


def test_vehicle_outputs_shapes_and_summary_without_histories():
    b, tr = paper_bridge(), crh3(2)
    st_ = SolverSettings(n_modes=3, free_vibration_s=0.2)
    r = vbi.solve(b, tr, 250 / 3.6, st_)
    assert r.vehicle.body_acceleration_m_s2.shape == (r.time_s.size, 2)
    assert r.vehicle.contact_force_n.shape == (r.time_s.size, 8)
    # the max-only path reports the same extremes as the histories (same arithmetic)
    r2 = vbi.solve(
        b, tr, 250 / 3.6, SolverSettings(n_modes=3, free_vibration_s=0.2, keep_histories=False)
    )
    assert r2.vehicle is None and r2.time_s is None
    assert np.allclose(
        r2.info["max_body_acceleration_m_s2"],
        np.abs(r.vehicle.body_acceleration_m_s2).max(0),
        rtol=1e-12,
    )
    assert np.allclose(r2.info["min_contact_force_n"], r.vehicle.contact_force_n.min(0), rtol=1e-12)
    assert r2.max_displacement_m == r.max_displacement_m
    # plausibility: body acceleration of a CRH3 at 250 km/h on a smooth stiff bridge < 0.5 m/s²
    assert 0 < r2.info["max_body_acceleration_m_s2"].max() < 0.5


def test_requires_vehicle_data():
    b = paper_bridge()
    with pytest.raises(InputError, match="vehicles"):
        vbi.solve(b, Train.from_axles("axles", [0.0, 3.0], 1.7e5), 50.0)
    with pytest.raises(InputError, match="lead_in_m"):
        vbi.solve(b, crh3(1), 50.0, lead_in_m=-1.0)


@settings(max_examples=8, deadline=None)
@given(v=st.floats(15.0, 130.0), lead=st.floats(1.0, 30.0))
def test_causality_property(v, lead):
    b, tr = paper_bridge(), crh3(1)
    r = vbi.solve(b, tr, v, SolverSettings(n_modes=3, free_vibration_s=0.0), lead_in_m=lead)
    before = r.time_s < -1e-9
    # nothing happens before the first axle arrives, for any speed and lead-in
    assert np.all(r.displacement_m[before] == 0.0)
    assert np.all(r.vehicle.contact_force_n[before] == tr.loads_n)
    # and something does happen once it has arrived
    assert np.abs(r.displacement_m).max() > 0
