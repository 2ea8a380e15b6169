"""Continuous girders: the exact modal solution against FE time stepping, convergence of the
moments, limits and invariants."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.statics import GirderStatics
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers import moving_load_segments as mls
from bridgecheck.solvers import solve, solve_many
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import simple_spans_basis

from _support.paper_case import crh3, paper_bridge

EI, M = 2.0e11, 2.5e4


def girder(spans=(40.0, 56.0, 40.0), **kw) -> Bridge:
    return Bridge.from_parameters(spans_m=list(spans), EI_Nm2=EI, mass_kg_per_m=M, **kw)


def short_train() -> Train:
    """Two CRH3 cars (8 axles, 52.6 m): short enough for FE time stepping in a unit test."""
    return crh3(2)


def test_one_span_engine_equals_the_sine_mode_solution():
    """The segments engine on one span is today's exact solution: histories 1e-12 of the peak
    (both exact; round-off), maxima within 1e-6 (the two maxima searches refine differently:
    bounded windows vs parabolic vertices)."""
    b = paper_bridge()
    t = short_train()
    basis = simple_spans_basis(
        [32.0], b.ei_nm2, b.mass_kg_per_m, 0.02, 10, b.acceleration_cutoff_hz()
    )
    model = mls.segment_model(basis, GirderStatics(np.array([32.0]), np.array([b.ei_nm2])))
    v = 280 / 3.6
    ts = np.linspace(0.0, 3.0, 1501)
    x = np.array([8.0, 16.0, 27.0])
    y0, v0, a0 = ml.evaluate_history(b, t, v, ts, x)
    y1, v1, a1, _ = mls.evaluate(model, t, v, 2 / 4.898, ts, x)
    for ref, got in ((y0, y1), (v0, v1), (a0, a1)):
        assert np.max(np.abs(got - ref)) < 1e-12 * np.max(np.abs(ref))
    r_today = ml.solve(b, t, v, SolverSettings(keep_histories=False))
    r_env = ml.solve(b, t, v, SolverSettings(keep_histories=False, envelopes=True))
    assert r_env.spans and r_today.spans == ()
    mid = r_env.spans[0].point_max_displacement_m[4]  # point 5 of 9 = midspan
    assert mid == pytest.approx(r_today.max_displacement_m, rel=1e-6)
    assert r_env.static_displacement_m >= r_today.static_displacement_m * (1 - 1e-12)


def test_single_span_default_path_is_unchanged():
    """spans_m = [L] goes through today's code: identical Responses."""
    a = paper_bridge()
    b = Bridge.from_parameters(spans_m=[32.0], EI_Nm2=a.ei_nm2, mass_kg_per_m=a.mass_kg_per_m)
    t = short_train()
    st_ = SolverSettings(keep_histories=False)
    ra, rb = solve(a, t, 70.0, settings=st_), solve(b, t, 70.0, settings=st_)
    assert ra.max_displacement_m == rb.max_displacement_m
    assert ra.max_acceleration_m_s2 == rb.max_acceleration_m_s2


@pytest.mark.slow
@pytest.mark.parametrize("spans", [(40.0, 56.0, 40.0), (32.0, 48.0, 32.0)])
def test_exact_modal_equals_fe_time_stepping(spans):
    """Two independent methods: the exact modal solution on the girder's exact modes vs Newmark
    on the FE girder (1 m Hermite elements, nodes at every support, all FE modes, Δt = 0.5 ms).
    Tolerances: displacements 5e-4 and moments 1e-3 of each maximum (FE h⁴ and Newmark
    (ωΔt)² errors, ~1e-4 measured); deck accelerations 5e-3 (the same Newmark error × ω² on
    modes up to 30 Hz: (2π·30·5e-4)²/12 = 7e-4 per cycle, accumulated)."""
    b = girder(spans)
    t = short_train()
    v = 250 / 3.6
    exact = solve(b, t, v, settings=SolverSettings(keep_histories=False))
    fe = solve(
        b,
        t,
        v,
        settings=SolverSettings(
            keep_histories=False, discretisation="fe", element_size_m=1.0, time_step_s=5e-4
        ),
    )
    assert fe.info["kernel"].startswith("numpy")
    for se, sf in zip(exact.spans, fe.spans, strict=True):
        assert sf.max_displacement_m == pytest.approx(se.max_displacement_m, rel=5e-4)
        assert sf.max_sagging_moment_nm == pytest.approx(se.max_sagging_moment_nm, rel=1e-3)
        assert sf.max_acceleration_m_s2 == pytest.approx(se.max_acceleration_m_s2, rel=5e-3)
        assert sf.static_displacement_m == se.static_displacement_m  # the same exact statics
    for pe, pf in zip(exact.piers, fe.piers, strict=True):
        assert pf.max_hogging_moment_nm == pytest.approx(pe.max_hogging_moment_nm, rel=1e-3)


def test_moments_converge_with_the_number_of_modes():
    """Pier moment at one instant against 48 modes per span: the mode-acceleration form
    converges fast (measured 4.0e-4, 3.7e-5, 2.9e-5, 1.8e-6 with 2, 4, 8, 16 modes per span),
    the plain modal sum −EI Σ φ″ q slowly (0.11, 0.11, 1.5e-2, 5.5e-3)."""
    t = short_train()
    v, time = 200 / 3.6, 1.1  # the train over the first pier
    x = np.array([40.0])
    ref = None
    errs_ma, errs_plain = {}, {}
    for per in (48, 2, 4, 8, 16):
        b = girder(n_modes=per)
        model = mls.girder_model(b, SolverSettings())
        tab = mls._speed_tables(model, t, v, 2.0)  # private: the plain modal sum needs q
        st_ = mls._state(model, t, tab, np.array([time]), (0,), moment_x=x)
        rows = mls._rows(model, x)
        ma = float((st_.static_moment + st_.dyn @ rows.curv.T)[0, 0])
        plain = float((st_.q @ rows.curv.T)[0, 0])
        if ref is None:
            ref = ma
            continue
        errs_ma[per] = abs(ma - ref) / abs(ref)
        errs_plain[per] = abs(plain - ref) / abs(ref)
    assert errs_ma[2] < 1e-3 and errs_ma[8] < 1e-4 and errs_ma[16] < 1e-5
    assert errs_ma[2] > errs_ma[8] > errs_ma[16]
    assert errs_plain[16] > 1e-3 and errs_plain[16] > 100 * errs_ma[16]
    assert all(errs_plain[n] > 10 * errs_ma[n] for n in (2, 4, 8, 16))


def test_fe_moments_converge_to_the_exact_pier_moment():
    """FE as a second method for the moment. With every FE mode kept, (a) the mode-acceleration
    moment of the FE model equals the exact pier moment within 2e-4 at h = 2 and 1 m (its
    static part is exact; the rest is the Newmark and h⁴ error), and (b) the plain FE element
    moment −EI N″ q (Hermite curvature, converges like h) approaches it as the mesh is refined.
    """
    from bridgecheck.solvers import moving_load_fe
    from bridgecheck.solvers.discretisation import fe_basis
    from bridgecheck.solvers.time_stepping import integrate

    t = Train.from_axles("two axles", [0.0, 2.5], [200e3, 200e3])
    b = girder((30.0, 30.0))
    v, dt = 60.0, 2.5e-4
    exact = solve(b, t, v, settings=SolverSettings(keep_histories=False)).piers[0]
    plain = []
    for h in (2.0, 1.0, 0.5):
        st_ = SolverSettings(
            keep_histories=False, discretisation="fe", element_size_m=h, time_step_s=dt
        )
        if h >= 1.0:
            fe = solve(b, t, v, settings=st_).piers[0]
            assert fe.max_hogging_moment_nm == pytest.approx(exact.max_hogging_moment_nm, rel=2e-4)
        basis = fe_basis(b, h)
        n_steps = int(np.ceil(((b.length_m + t.length_m) / v + 0.5) / dt))
        (ps,) = integrate(
            basis,
            moving_load_fe._system(t),
            [v],
            dt,
            n_steps,
            x_out_m=[30.0],
            keep_histories=False,
            keep_states=True,
            compiled=False,
        )
        curv = -b.ei_nm2 * basis.shape(np.array([30.0 - 1e-9]), 2)[0]  # end of the left element
        plain.append(abs(-(ps.states["q"] @ curv).min() / exact.max_hogging_moment_nm - 1))
    assert plain[0] > plain[1] > plain[2]
    assert plain[2] < 0.03


def test_quasi_static_passage_has_unit_daf_everywhere():
    """At walking speed the dynamic maxima are the static ones: DAF of every span (deflection,
    sagging moment) and pier (hogging) within 2e-3 of 1 (residual dynamics ∝ (v/(f L))²)."""
    r = solve(girder(), short_train(), 1.0, settings=SolverSettings(keep_histories=False))
    for s in r.spans:
        assert s.daf == pytest.approx(1.0, abs=2e-3)
        assert s.moment_daf == pytest.approx(1.0, abs=2e-3)
    for p in r.piers:
        assert p.daf == pytest.approx(1.0, abs=2e-3)
    assert r.info["governing_span"] == 2


def test_envelope_maxima_bound_dense_sampling():
    """The reported per-point maxima are ≥ a dense 0.5 ms sampling of the exact solution (less
    1e-8: the parabolic vertex through samples Δt/5 apart is good to O(h⁴), ~1e-9 measured) and
    exceed it by at most the dense sampling's own miss of the peak: 1e-5 for displacements
    (low modes), 2e-3 for accelerations (a 30 Hz mode sampled every 0.5 ms peaks up to
    (π·30·5e-4)²/2 = 1.1e-3 between samples)."""
    b = girder()
    t = short_train()
    v = 230 / 3.6
    r = solve(b, t, v, settings=SolverSettings(keep_histories=False))
    model = mls.girder_model(b, SolverSettings())
    xs = np.array(r.spans[0].x_m + r.spans[1].x_m)
    tt = np.arange(0.0, (b.length_m + t.length_m) / v + 2 / b.first_frequency_hz, 5e-4)
    w, _, a, _ = (np.abs(q) for q in mls.evaluate(model, t, v, 2 / b.first_frequency_hz, tt, xs))
    rep_w = np.array(r.spans[0].point_max_displacement_m + r.spans[1].point_max_displacement_m)
    rep_a = np.array(
        r.spans[0].point_max_acceleration_m_s2 + r.spans[1].point_max_acceleration_m_s2
    )
    assert np.all(rep_w >= w.max(0) * (1 - 1e-8)) and np.all(rep_w <= w.max(0) * (1 + 1e-5))
    assert np.all(rep_a >= a.max(0) * (1 - 1e-8)) and np.all(rep_a <= a.max(0) * (1 + 2e-3))


def test_histories_along_the_whole_girder():
    b = girder()
    r = solve(b, short_train(), 60.0, settings=SolverSettings(output_x_m=(20.0, 40.0, 120.0)))
    assert r.displacement_m.shape == r.bending_moment_nm.shape == (r.time_s.size, 3)
    assert np.max(np.abs(r.displacement_m[:, 1])) < 1e-12  # a support does not move
    assert np.min(r.bending_moment_nm[:, 1]) == pytest.approx(
        -r.piers[0].max_hogging_moment_nm, rel=1e-3
    )
    with pytest.raises(InputError, match=r"settings.output_x_m\[0\]"):
        solve(b, short_train(), 60.0, settings=SolverSettings(output_x_m=(140.0,)))


@settings(max_examples=10, deadline=None)
@given(st.floats(0.2, 5.0))
def test_linear_in_the_axle_loads(scale):
    """Every maximum of the exact solution scales with the loads (1e-9)."""
    t = short_train()
    t2 = Train.from_axles("scaled", t.positions_m, t.loads_n * scale)
    b = girder()
    st_ = SolverSettings(keep_histories=False)
    r1, r2 = solve(b, t, 75.0, settings=st_), solve(b, t2, 75.0, settings=st_)
    for s1, s2 in zip(r1.spans, r2.spans, strict=True):
        assert s2.max_displacement_m == pytest.approx(scale * s1.max_displacement_m, rel=1e-9)
        assert s2.max_sagging_moment_nm == pytest.approx(scale * s1.max_sagging_moment_nm, rel=1e-9)
    for p1, p2 in zip(r1.piers, r2.piers, strict=True):
        assert p2.max_hogging_moment_nm == pytest.approx(scale * p1.max_hogging_moment_nm, rel=1e-9)


def test_symmetric_girder_and_one_axle_give_mirrored_statics():
    """Mirror symmetry of the static envelopes of a single axle on a symmetric girder (1e-12)."""
    b = girder((30.0, 45.0, 30.0))
    t = Train.from_axles("one", [0.0], [100e3])
    x = np.linspace(1.0, 104.0, 12)
    e1, e2 = b.static_envelope(t, x), b.static_envelope(t, 105.0 - x)
    np.testing.assert_allclose(e1.deflection_down_m, e2.deflection_down_m, rtol=1e-12)
    np.testing.assert_allclose(e1.hogging_nm, e2.hogging_nm, rtol=1e-10)


def test_all_models_run_on_a_continuous_girder():
    """Moving mass, sprung mass and VBI on a continuous girder (time-stepping core, modal
    segments basis): with the masses → 0 the moving mass is the moving load (1e-4, linear in the
    mass); the vehicle models give the per-span and per-pier maxima with finite values."""
    b = girder(n_modes=4)
    t = short_train()
    v = 200 / 3.6
    load = solve(b, t, v, "moving_load", SolverSettings(keep_histories=False))
    from bridgecheck.solvers import moving_mass

    light = moving_mass.solve(
        b, t, v, SolverSettings(keep_histories=False, time_step_s=5e-4), masses_kg=1e-3
    )
    for sl, sm in zip(load.spans, light.spans, strict=True):
        assert sm.max_displacement_m == pytest.approx(sl.max_displacement_m, rel=1e-4)
    for model in ("moving_mass", "sprung_mass", "vbi"):
        r = solve(b, t, v, model, SolverSettings(keep_histories=False))
        assert len(r.spans) == 3 and len(r.piers) == 2
        assert all(np.isfinite(s.max_displacement_m) and s.max_displacement_m > 0 for s in r.spans)
        assert all(p.max_hogging_moment_nm > 0 for p in r.piers)
        # heavier vehicles change the response by a few percent, not by orders of magnitude
        assert r.max_displacement_m == pytest.approx(load.max_displacement_m, rel=0.2)


def test_maxima_many_carries_the_per_span_maxima():
    b = girder()
    mx = ml.maxima_many(b, short_train(), [50.0, 70.0])
    assert len(mx.spans) == 2 and len(mx.spans[0]) == 3 and len(mx.piers[1]) == 2
    rs = solve_many(b, short_train(), [50.0, 70.0], settings=SolverSettings(keep_histories=False))
    np.testing.assert_allclose(
        mx.max_displacement_m, [r.max_displacement_m for r in rs], rtol=1e-12
    )
