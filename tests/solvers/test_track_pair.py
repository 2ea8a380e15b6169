"""A passage over the bridge and its plain-track twin sharing their approach
(bridgecheck.solvers.track_pair), against the two runs made separately; runs on both kernels
(conftest.py).

Tolerances: the shared approach is integrated once, on the rigid-ground code path, instead of
on the modal one; the same equations in another floating-point order. Histories agree to 1e-9
of their peak (seen: ≤ 6e-11 for car-body accelerations, whose peak is a difference of large
suspension forces; ≤ 4e-12 for displacements), the plain-track run bit for bit (the same
computation, its states kept besides).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bridgecheck.errors import SolverError
from bridgecheck.model.bridge import Bridge
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.time_stepping import UnitStart, integrate
from bridgecheck.solvers.track_pair import last_row_off_deck, unit_accelerations

from _support.paper_case import crh3, paper_bridge
from _support.rail import SineProfile, SumProfile

HISTORY_RTOL = 1e-9  # of each history's peak (module docstring)


def _rail(seed: int) -> SumProfile:
    """Two sines (8 m and 23 m waves, phases from the seed): a rough-enough rail, cheap steps."""
    rng = np.random.default_rng(seed)
    parts = (
        SineProfile(1.0e-3, 8.0, x_min_m=-2000.0 + 8.0 * rng.random()),
        SineProfile(3.0e-3, 23.0, x_min_m=-2000.0 + 23.0 * rng.random()),
    )
    return SumProfile(parts)


def _settings(seed: int, approach_m: float) -> SolverSettings:
    return SolverSettings(
        n_modes=3, time_step_s=2e-3, irregularity=_rail(seed), approach_m=approach_m
    )


def _separate(bridge, train, speed, s):
    on = vbi.solve(bridge, train, speed, replace(s, keep_histories=True))
    dt = float(on.info["time_step_s"])
    off = vbi.run_on_track(train, speed, speed * float(on.time_s[-1]), replace(s, time_step_s=dt))
    return on, off


def _close(a, b, rtol=HISTORY_RTOL):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    scale = max(float(np.max(np.abs(b))), 1e-300)
    assert float(np.max(np.abs(a - b))) <= rtol * scale


def _same_passage(pair, apart):
    (on, off), (on0, off0) = pair, apart
    assert on.info["shared_approach_steps"] > 0
    assert on.info["n_steps"] == on0.info["n_steps"]
    _close(on.time_s, on0.time_s, 1e-14)
    for name in ("body_acceleration_m_s2", "contact_force_n", "body_pitch_acceleration_rad_s2"):
        _close(getattr(on.vehicle, name), getattr(on0.vehicle, name))
    for name in ("displacement_m", "velocity_m_s", "acceleration_m_s2"):
        _close(getattr(on, name), getattr(on0, name))
    for name in ("max_displacement_m", "max_acceleration_m_s2", "daf"):
        assert getattr(on, name) == pytest.approx(getattr(on0, name), rel=HISTORY_RTOL)
    for name in ("min_contact_force_n", "max_contact_force_n", "max_body_acceleration_m_s2"):
        _close(on.info[name], on0.info[name])
    hist = on.vehicle  # the extremes are those of the whole run (approach included)
    np.testing.assert_array_equal(
        on.info["max_body_acceleration_m_s2"], np.abs(hist.body_acceleration_m_s2).max(axis=0)
    )
    np.testing.assert_array_equal(on.info["min_contact_force_n"], hist.contact_force_n.min(axis=0))
    np.testing.assert_array_equal(on.info["max_contact_force_n"], hist.contact_force_n.max(axis=0))
    dt = float(on0.info["time_step_s"])
    assert abs(on.time_of_max_displacement_s - on0.time_of_max_displacement_s) <= 1e-9 + dt
    np.testing.assert_array_equal(off.time_s, off0.time_s)
    for name in ("body_acceleration_m_s2", "contact_force_n", "body_pitch_acceleration_rad_s2"):
        np.testing.assert_array_equal(getattr(off.vehicle, name), getattr(off0.vehicle, name))


@settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    speed=st.floats(30.0, 110.0),
    approach=st.floats(5.0, 120.0),
    seed=st.integers(0, 10_000),
)
def test_the_pair_is_the_two_runs_made_separately(speed, approach, seed):
    b, tr = paper_bridge(), crh3(2)
    s = _settings(seed, approach)
    _same_passage(vbi.solve_with_track(b, tr, speed, s), _separate(b, tr, speed, s))


def test_the_pair_on_the_paper_train_at_resonance():
    """The 8-car train at the first resonance speed (paper eq. (15): f·L_V = 4.898 × 26.3 m)."""
    b, tr = paper_bridge(), crh3(8)
    speed = 4.898 * 26.3
    s = replace(_settings(3, 300.0), n_modes=5)
    _same_passage(vbi.solve_with_track(b, tr, speed, s), _separate(b, tr, speed, s))


def test_the_start_state_satisfies_the_units_equation_of_motion():
    """ü from eq. (4) at the plain-track state of a row equals the integrator's ü (the body
    acceleration it records): the Newmark step enforces the equation of motion at every step."""
    tr = crh3(2)
    s = _settings(7, 100.0)
    prof = s.irregularity
    sysm = vbi.system(tr)
    v, dt, x0, n = 60.0, 2e-3, -100.0, 400
    plain = integrate(
        _rigid(),
        sysm,
        [v],
        dt,
        n,
        x_out_m=np.zeros(0),
        front_x0_m=x0,
        keep_states=True,
        profile=prof,
    )[0]
    row = 250
    x = v * (row * dt) + (x0 - sysm.axle_positions_m)
    r, r1, _ = prof.evaluate(x)
    z = -np.asarray(r).reshape(sysm.n_units, sysm.n_w)
    zd = -v * np.asarray(r1).reshape(sysm.n_units, sysm.n_w)
    udd = unit_accelerations(sysm, plain.states["u"][row], plain.states["ud"][row], z, zd)
    body = plain.body_acceleration_m_s2
    _close(udd[:, sysm.body_dof], body[row], 1e-8)
    assert np.max(np.abs(body[row])) > 1e-3  # a moving car: the test can fail


def _rigid():
    from bridgecheck.solvers.discretisation import rigid_basis

    return rigid_basis()


@given(
    x0=st.floats(-500.0, -1e-3),
    v=st.floats(1.0, 150.0),
    dt=st.floats(1e-4, 2e-3),
)
def test_the_shared_rows_end_before_the_first_axle_reaches_the_deck(x0, v, dt):
    n = last_row_off_deck(x0, v, dt)
    assert n >= 0
    assert v * (n * dt) + x0 < 0 or n == 0
    assert v * ((n + 1) * dt) + x0 >= 0


def test_on_the_deck_from_the_start_nothing_is_shared():
    assert last_row_off_deck(0.0, 50.0, 1e-3) == 0
    assert last_row_off_deck(3.0, 50.0, 1e-3) == 0


@pytest.mark.parametrize(
    "case",
    ["smooth rail", "no approach", "two spans"],
)
def test_what_is_not_shared_is_run_separately(case):
    tr = crh3(2)
    b: Bridge = paper_bridge()
    s = _settings(5, 60.0)
    if case == "smooth rail":
        s = replace(s, irregularity=None)
    elif case == "no approach":
        s = replace(s, approach_m=0.0)
    else:
        b = Bridge.from_parameters(
            spans_m=[20.0, 20.0], EI_Nm2=b.ei_nm2, mass_kg_per_m=b.mass_kg_per_m
        )
    on, off = vbi.solve_with_track(b, tr, 70.0, s)
    assert on.info["shared_approach_steps"] == 0
    on0, off0 = _separate(b, tr, 70.0, s)
    np.testing.assert_array_equal(on.vehicle.contact_force_n, on0.vehicle.contact_force_n)
    np.testing.assert_array_equal(off.vehicle.contact_force_n, off0.vehicle.contact_force_n)


def _start(shape, value=0.0):
    a = np.full(shape, value)
    return UnitStart(u=a, ud=a.copy(), udd=a.copy())


def test_a_start_state_of_the_wrong_shape_or_not_finite_is_refused():
    tr = crh3(1)
    sysm = vbi.system(tr)
    basis = _rigid()
    args = dict(x_out_m=np.zeros(0), front_x0_m=-10.0)
    with pytest.raises(SolverError, match="unit start u: shape"):
        integrate(basis, sysm, [50.0], 1e-3, 10, unit_start=_start((1, 2, 6)), **args)
    bad = _start((1, sysm.n_units, sysm.n_u))
    bad.ud[0, 0, 0] = np.nan
    with pytest.raises(SolverError, match="unit start ud"):
        integrate(basis, sysm, [50.0], 1e-3, 10, unit_start=bad, **args)


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 10_000), speeds=st.lists(st.floats(20.0, 90.0), min_size=1, max_size=3))
def test_a_given_start_state_on_both_kernels(seed, speeds):
    """Cars moving at the start (random states, per speed) on a smooth track over the bridge:
    the compiled kernel and the numpy path agree (docs/validation.md: 1e-10 of the peak)."""
    from bridgecheck.solvers.discretisation import modal_basis

    tr = crh3(2)
    sysm = vbi.system(tr)
    rng = np.random.default_rng(seed)
    shape = (len(speeds), sysm.n_units, sysm.n_u)
    start = UnitStart(
        u=1e-3 * rng.standard_normal(shape),
        ud=1e-2 * rng.standard_normal(shape),
        udd=1e-1 * rng.standard_normal(shape),
    )
    basis = modal_basis(paper_bridge(), 3)
    runs = [
        integrate(
            basis,
            sysm,
            speeds,
            2e-3,
            300,
            x_out_m=[16.0],
            front_x0_m=-5.0,
            unit_start=start,
            compiled=compiled,
        )
        for compiled in (False, True)
    ]
    for a, c in zip(*runs, strict=True):
        _close(c.body_acceleration_m_s2, a.body_acceleration_m_s2, 1e-10)
        _close(c.contact_force_n, a.contact_force_n, 1e-10)
        _close(c.displacement_m, a.displacement_m, 1e-10)
        assert np.max(np.abs(a.body_acceleration_m_s2[0])) > 1e-3  # moving from the start


def test_a_start_at_rest_is_the_usual_start_on_a_smooth_track():
    """Zero states are the static state of a smooth track: the same passage bit for bit."""
    from bridgecheck.solvers.discretisation import modal_basis

    tr = crh3(2)
    sysm = vbi.system(tr)
    basis = modal_basis(paper_bridge(), 3)
    args = dict(x_out_m=[16.0], front_x0_m=-5.0)
    usual = integrate(basis, sysm, [60.0], 2e-3, 300, **args)[0]
    given_ = integrate(
        basis, sysm, [60.0], 2e-3, 300, unit_start=_start((1, sysm.n_units, sysm.n_u)), **args
    )[0]
    np.testing.assert_array_equal(usual.displacement_m, given_.displacement_m)
    np.testing.assert_array_equal(usual.contact_force_n, given_.contact_force_n)
