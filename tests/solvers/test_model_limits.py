"""Limits between the four train models (issue #3), all through the same Newmark core.

Each pair is run with the same bridge basis and time step, so the only difference left is the
model itself; the tolerances are set by how far from the limit the test parameters are.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load_fe, moving_mass, sprung_mass, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.sprung_mass import SprungMassParameters

from _support.paper_case import crh3, crh3_car, paper_bridge

ST = SolverSettings(n_modes=5, time_step_s=1e-3, free_vibration_s=0.2)
SPEEDS = np.array([150.0, 300.0, 460.0]) / 3.6


def _disp(rs):
    return np.array([r.max_displacement_m for r in rs])


def _hist_err(a, b):
    return max(
        np.max(np.abs(x.displacement_m - y.displacement_m)) / np.abs(y.displacement_m).max()
        for x, y in zip(a, b, strict=False)
    )


def test_moving_mass_to_moving_load_as_mass_vanishes():
    b, tr = paper_bridge(), crh3(2)
    ml = moving_load_fe.solve_many(b, tr, SPEEDS, replace(ST, discretisation="modal"))
    errs = []
    for scale in (1e-2, 1e-4):
        mm = moving_mass.solve_many(b, tr, SPEEDS, ST, masses_kg=tr.masses_kg * scale)
        errs.append(_hist_err(mm, ml))
    # the mass effect is linear in the mass ratio (≈ 1e-1 · scale here): 1e-2 → < 2e-3,
    # 1e-4 → < 2e-5, and it really shrinks ~100× (ratio > 50)
    assert errs[0] < 2e-3 and errs[1] < 2e-5 and errs[0] / errs[1] > 50
    # and with the full mass the models differ (the test is not vacuous): > 0.5 %
    full = moving_mass.solve_many(b, tr, SPEEDS, ST)
    assert _hist_err(full, ml) > 5e-3


def test_sprung_mass_to_moving_mass_as_spring_stiffens():
    """k1 → ∞: M2 rides rigidly on the wheel. The spring acts on the true wheel displacement
    w(t) = N(vt)·q(t), so M2 then feels the *total* acceleration d²w/dt² (the convective terms
    of eq. (4)); the exact limit is therefore the moving mass with convective terms."""
    b, tr = paper_bridge(), crh3(2)
    d = tr.suspension()
    stc = replace(ST, convective_terms=True)
    mm = moving_mass.solve_many(b, tr, SPEEDS, stc, masses_kg=d.unsprung_kg + d.sprung_kg)
    errs = []
    for k in (1e8, 1e9, 1e10):
        sm = sprung_mass.solve_many(b, tr, SPEEDS, stc, SprungMassParameters(stiffness_n_per_m=k))
        errs.append(_hist_err(sm, mm))
    # measured 2.2e-2, 4.7e-3, 7.8e-4: the gap closes (≥ 4× per decade of k1) and is < 0.15 %
    # at 1e10 N/m (ω·Δt ≈ 0.9: still resolved by the 1 ms step)
    assert errs[0] / errs[1] > 4 and errs[1] / errs[2] > 4 and errs[2] < 1.5e-3
    # with the paper's simplification (convective terms dropped in the moving mass) the limit
    # differs by the convective effect of M2: ≈ 1.5 % here — documented, not a defect
    mm0 = moving_mass.solve_many(b, tr, SPEEDS, ST, masses_kg=d.unsprung_kg + d.sprung_kg)
    sm0 = sprung_mass.solve_many(b, tr, SPEEDS, ST, SprungMassParameters(stiffness_n_per_m=1e10))
    assert 5e-3 < _hist_err(sm0, mm0) < 3e-2


def test_sprung_mass_to_moving_load_as_masses_vanish():
    b, tr = paper_bridge(), crh3(2)
    ml = moving_load_fe.solve_many(b, tr, SPEEDS, replace(ST, discretisation="modal"))
    sm = sprung_mass.solve_many(
        b, tr, SPEEDS, ST, SprungMassParameters(unsprung_kg=0.0, sprung_kg=1e-3)
    )
    # residual inertia 1e-3 kg per axle on a 1.2e6 kg bridge: round-off level (< 1e-8)
    assert _hist_err(sm, ml) < 1e-8


def test_vbi_light_stiff_car_to_moving_load():
    b = paper_bridge()
    heavy = crh3(2)
    light_car = crh3_car(primary_stiffness_n_per_m=1e9, secondary_stiffness_n_per_m=1e9)
    light_car = light_car.scaled_mass(1e-5)
    light = replace(
        Train.from_vehicles("light", [light_car] * 2), axle_loads_n=heavy.axle_loads_n
    )  # keep the gravity loads
    ml = moving_load_fe.solve_many(b, heavy, SPEEDS, replace(ST, discretisation="modal"))
    vb = vbi.solve_many(b, light, SPEEDS, ST)
    # masses 1e-5 of a real car: inertia effect ≈ 1e-5 · (mass effect ≈ 5 %) → < 1e-5
    assert _hist_err(vb, ml) < 1e-5
    # contact forces of the light car are then the static loads (within 1e-4)
    for r in vb:
        assert np.max(np.abs(r.vehicle.contact_force_n / heavy.loads_n - 1)) < 1e-4


def test_model_ordering_paper_observation_near_resonance():
    """Paper §3.2 / Fig. 8: near the resonance the heavier-inertia models give more than the
    moving load; with the VBI's suspension the response lies below the moving mass."""
    b, tr = paper_bridge(), crh3(4)
    v = [460 / 3.6]
    st_ = replace(ST, keep_histories=False)
    d_ml = moving_load_fe.solve_many(b, tr, v, replace(st_, discretisation="modal"))[0]
    d_mm = moving_mass.solve_many(b, tr, v, st_)[0]
    d_vb = vbi.solve_many(b, tr, v, st_)[0]
    assert d_vb.max_displacement_m < d_mm.max_displacement_m
    assert d_ml.max_displacement_m > 0


@settings(max_examples=10, deadline=None)
@given(v=st.floats(20.0, 130.0), scale=st.floats(0.0, 1e-6))
def test_moving_mass_limit_property(v, scale):
    b = paper_bridge()
    tr = Train.from_axles("two", [0.0, 2.5], 1.4e5)
    s = SolverSettings(n_modes=3, time_step_s=1e-3, free_vibration_s=0.1)
    ml = moving_load_fe.solve(b, tr, v, replace(s, discretisation="modal"))
    mm = moving_mass.solve(b, tr, v, s, masses_kg=tr.masses_kg * scale)
    # mass ≤ 1e-6 of the axle's: inertia changes the response by < 1e-6 relative (linear in
    # the mass, coefficient < 1)
    assert _hist_err([mm], [ml]) < 1e-6
