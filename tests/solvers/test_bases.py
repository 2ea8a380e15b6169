"""Bases beyond one simply supported span: segments, simple spans, FE on any nodes, rigid."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_mass, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.basis import segments_basis
from bridgecheck.solvers.discretisation import (
    fe_basis,
    fe_basis_from_beam,
    modal_basis,
    rigid_basis,
    simple_spans_basis,
)
from bridgecheck.solvers.fe_beam import fe_beam_from_nodes
from bridgecheck.solvers.passages import run_passages
from bridgecheck.solvers.time_stepping import integrate
from bridgecheck.solvers.vehicle_system import VehicleSystem

from _support.paper_case import crh3, paper_bridge


def _one_span(b: Bridge, n_modes: int):
    return simple_spans_basis(
        [b.span_m], b.ei_nm2, b.mass_kg_per_m, b.damping_ratio, n_modes, cutoff_hz=None
    )


def test_one_simple_span_equals_modal_basis():
    """A one-span viaduct is the modal basis: same matrices, shape rows within 1e-12 (the
    modal rows use the Chebyshev recurrence, the segments direct sines: n·ε apart)."""
    b = paper_bridge()
    m, s = modal_basis(b, 10), _one_span(b, 10)
    assert s.kind == "segments" and s.length_m == b.span_m
    for a in ("mass", "damping", "stiffness", "frequencies_hz"):
        np.testing.assert_allclose(getattr(s, a), getattr(m, a), rtol=1e-12)
    assert np.array_equal(s.accel_mask, m.accel_mask)
    x = np.linspace(-1.0, 33.0, 341)
    for d in (0, 1, 2):
        ref = m.shape(x, d)
        np.testing.assert_allclose(s.shape(x, d), ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert s.first_frequency_hz == pytest.approx(b.first_frequency_hz, rel=1e-14)


def test_one_simple_span_passages_equal_modal():
    """VBI and moving mass (with convective terms) through both bases: displacement and contact
    force histories within 1e-12 of their peak (same algebra, shape rows n·ε apart); deck
    acceleration within 1e-10 (ẍ = a₀(q_{n+1} − q_n) − … differences nearly equal numbers:
    round-off is amplified by ≈ 1/(ω₁Δt)² ≈ 1e3; measured 1.4e-11). On the compiled path the
    LU solve of the convective system accumulates to 1.04e-12 on displacement: bound 2e-12."""
    b, tr = paper_bridge(), crh3(2)
    st_ = SolverSettings(n_modes=6, free_vibration_s=0.2, convective_terms=True)
    sp = [150 / 3.6, 420 / 3.6]
    for mod in (vbi, moving_mass):
        ref = mod.solve_many(b, tr, sp, st_)
        sysm = mod.system(tr)
        freqs = sysm.static_frequencies_hz()
        seg = run_passages(
            mod.MODEL, b, tr, sysm, sp, st_, basis=_one_span(b, 6), vehicle_frequencies_hz=freqs
        )
        for r, s in zip(ref, seg, strict=True):
            assert s.time_s.shape == r.time_s.shape
            for a, c, tol in (
                (s.displacement_m, r.displacement_m, 2e-12),
                (s.acceleration_m_s2, r.acceleration_m_s2, 1e-10),
                (s.vehicle.contact_force_n, r.vehicle.contact_force_n, 2e-12),
            ):
                assert np.max(np.abs(a - c)) <= tol * np.abs(c).max()


def test_identical_simple_spans_repeat_the_single_span_response():
    """N independent identical spans under a moving load: span k responds exactly like the
    single span, delayed by the travel time k·L/v (here a whole number of steps, so the
    histories are compared sample by sample: 1e-9 of the peak; the axle positions differ only
    by round-off of v·t)."""
    b = Bridge.from_parameters(span_m=20.0, EI_Nm2=6e10, mass_kg_per_m=15000.0, damping_ratio=0.02)
    n_sp, L, v, dt = 4, 20.0, 50.0, 1e-3
    delay = round(L / v / dt)  # 400 steps
    tr = Train.from_axles("two", [0.0, 3.0, 12.0], 1.6e5)
    sysm = VehicleSystem(
        axle_positions_m=tr.positions_m, static_loads_n=tr.loads_n, wheel_mass_kg=np.zeros(3)
    )
    basis = simple_spans_basis([L] * n_sp, b.ei_nm2, b.mass_kg_per_m, 0.02, 5)
    n = delay * (n_sp + 1) + 500
    xs = [L * (k + 0.5) for k in range(n_sp)]
    many = integrate(basis, sysm, [v], dt, n, x_out_m=xs)[0]
    one = integrate(modal_basis(b, 5), sysm, [v], dt, n, x_out_m=[L / 2])[0]
    ref = one.displacement_m[:, 0]
    peak = np.abs(ref).max()
    assert peak > 0
    for k in range(n_sp):
        got = many.displacement_m[k * delay :, k]
        m = got.size
        assert np.max(np.abs(got - ref[:m])) < 1e-9 * peak
        assert np.all(many.displacement_m[: k * delay, k] == 0.0)  # nothing before arrival


def test_simple_spans_input_errors():
    with pytest.raises(InputError, match="spans_m"):
        simple_spans_basis([], 1e10, 1e4, 0.02, 3)
    with pytest.raises(InputError, match="spans_m"):
        simple_spans_basis([20.0, 0.5], 1e10, 1e4, 0.02, 3)
    with pytest.raises(InputError, match="EI_Nm2"):
        simple_spans_basis([20.0, 20.0], [1e10, 1e10, 1e10], 1e4, 0.02, 3)


def test_segments_basis_validation():
    ok = dict(
        edges_m=[0.0, 10.0],
        seg_ptr=[0, 1],
        seg_coord=[0],
        seg_terms=[[math.pi / 10, 1.0, 0.0, 0.0, 0.0]],
        mass=[1.0],
        damping=[0.1],
        stiffness=[100.0],
        cutoff_hz=30.0,
    )
    assert segments_basis(**ok).n == 1
    for field, bad in (
        ("edges_m", [1.0, 10.0]),
        ("seg_ptr", [0, 2]),
        ("seg_terms", [[1.0, 1.0, 0.0, 0.0]]),
        ("seg_coord", [3]),
    ):
        with pytest.raises(InputError, match=field):
            segments_basis(**{**ok, field: bad})
    with pytest.raises(InputError, match="at most once"):
        segments_basis(
            **{
                **ok,
                "seg_ptr": [0, 2],
                "seg_coord": [0, 0],
                "seg_terms": [[1.0, 1.0, 0, 0, 0]] * 2,
            }
        )


def test_segments_exponential_terms_and_derivatives():
    """C e^(−βξ) + D e^(−β(ℓ−ξ)) terms and the analytic derivatives against central
    differences (5e-7 of the row: the O(h²) difference error at h = 1e-4 m)."""
    beta = 0.3
    terms = [[beta, 0.4, -0.2, 0.7, -0.5], [2 * beta, 0.0, 1.0, -0.3, 0.2]]
    b = segments_basis(
        edges_m=[0.0, 12.0, 30.0],
        seg_ptr=[0, 1, 2],
        seg_coord=[0, 0],
        seg_terms=terms,
        mass=[1.0],
        damping=[0.0],
        stiffness=[1.0],
        cutoff_hz=30.0,
    )
    x = np.array([3.0, 11.0, 14.0, 29.0])
    xi = np.array([3.0, 11.0, 2.0, 17.0])
    ell = np.array([12.0, 12.0, 18.0, 18.0])
    t = np.array([terms[0], terms[0], terms[1], terms[1]])
    bt, A, B, C, D = t.T
    exact = (
        A * np.sin(bt * xi)
        + B * np.cos(bt * xi)
        + C * np.exp(-bt * xi)
        + D * np.exp(-bt * (ell - xi))
    )
    np.testing.assert_allclose(b.shape(x)[:, 0], exact, rtol=1e-14)
    h = 1e-4
    for d in (1, 2):
        fd = (b.shape(x + h, d - 1) - b.shape(x - h, d - 1)) / (2 * h)
        np.testing.assert_allclose(b.shape(x, d), fd, rtol=5e-7)


def test_two_span_continuous_fe_frequencies_closed_form():
    """Two equal continuous spans on three pinned supports: λ = 3.141593, 3.926602, 6.283185,
    7.068583 with ω = λ²√(EI/(mL⁴)), L one span. Hermite elements converge like h⁴ from above
    (Rayleigh–Ritz upper bound): with 32 elements per span the measured errors are 6.7e-8,
    1.6e-7, 1.0e-6, 1.7e-6 (16 per span: 16× more); bound 3e-6."""
    L, ei, m = 30.0, 8e10, 2e4
    n_per = 32
    nodes = np.linspace(0.0, 2 * L, 2 * n_per + 1)
    beam = fe_beam_from_nodes(nodes, ei, m, [0, n_per, 2 * n_per], 0.02)
    lam = np.array([3.141593, 3.926602, 6.283185, 7.068583])
    exact = lam**2 * math.sqrt(ei / (m * L**4))
    rel = beam.omega[:4] / exact - 1
    # λ is given to 7 digits: the closed form itself carries ≈ 2·(5e-7/λ) ≈ 3e-7
    assert np.all(rel > -5e-7) and np.all(rel < 3e-6), rel


def test_two_span_non_uniform_mesh_and_basis():
    """A graded mesh (elements 0.6 … 1.2 m, finer at the pier) against the closed form
    (measured 1.1e-7 … 2.5e-6 for the first four modes, bound 5e-6), and its basis
    evaluates by search: rows equal the nodal modes at the nodes, zero at the supports."""
    L, ei, m = 30.0, 8e10, 2e4
    left = L * (1 - np.cos(np.linspace(0, np.pi / 2, 33)))  # graded towards the pier at L
    left = 0.5 * (left + np.linspace(0, L, 33))
    nodes = np.concatenate([left, 2 * L - left[::-1][1:]])
    pier = left.size - 1
    beam = fe_beam_from_nodes(nodes, ei, m, [0, pier, nodes.size - 1], 0.02)
    assert beam.element_m == 0.0
    lam = np.array([3.141593, 3.926602, 6.283185, 7.068583])
    rel = beam.omega[:4] / (lam**2 * math.sqrt(ei / (m * L**4))) - 1
    assert np.all(rel > -5e-7) and np.all(rel < 5e-6), rel
    basis = fe_basis_from_beam(beam, damping_ratio=0.02, cutoff_hz=30.0, n_modes=6)
    np.testing.assert_allclose(basis.support_x_m, [0.0, L, 2 * L])
    assert basis.length_m == 2 * L
    # at the nodes the rows are the nodal displacements of the modes; zero at the supports
    np.testing.assert_allclose(basis.shape(nodes), basis.phi_w, atol=1e-14)
    assert np.all(np.abs(basis.shape(np.array([0.0, L, 2 * L]))) < 1e-12)
    # the consistent load vector and the row agree (same Hermite functions)
    x = 17.3
    f = beam.load_vector(x, 1.0)
    np.testing.assert_allclose(f @ beam.modes[:, :6], basis.shape(x), rtol=1e-12, atol=1e-18)


def test_fe_search_path_equals_uniform_division_path():
    """The same uniform mesh evaluated by division (element_m > 0) and by search: 1e-13."""
    b = paper_bridge()
    uni = fe_basis(b, 2.0, n_modes=8)
    beam = fe_beam_from_nodes(
        np.linspace(0, 32.0, 17) + 0.0, b.ei_nm2, b.mass_kg_per_m, [0, 16], 0.02
    )
    assert beam.element_m > 0  # np.linspace gives exactly equal steps here
    searched = fe_basis_from_beam(beam, damping_ratio=0.02, cutoff_hz=44.1, n_modes=8)
    forced = type(searched)(**{**searched.__dict__, "element_m": 0.0})
    x = np.linspace(0, 32, 201)
    for d in (0, 1, 2):
        a, c = forced.shape(x, d), searched.shape(x, d)
        assert np.max(np.abs(a - c)) <= 1e-13 * np.abs(c).max()
    # and the same modes as the Bridge path (up to sign)
    s = np.sign(uni.phi_w[8] * searched.phi_w[8])
    np.testing.assert_allclose(searched.phi_w * s, uni.phi_w, atol=1e-12 * np.abs(uni.phi_w).max())


def test_fe_from_nodes_input_errors():
    with pytest.raises(InputError, match="node_x_m"):
        fe_beam_from_nodes([0.0, 2.0, 1.0], 1e10, 1e4, [0, 2], 0.02)
    with pytest.raises(InputError, match="supported_nodes"):
        fe_beam_from_nodes([0.0, 1.0, 2.0], 1e10, 1e4, [0], 0.02)
    with pytest.raises(InputError, match="ei_nm2"):
        fe_beam_from_nodes([0.0, 1.0, 2.0], [1e10], 1e4, [0, 2], 0.02)


def test_rigid_basis_has_no_coordinates():
    r = rigid_basis()
    assert r.n == 0 and r.shape(np.array([1.0, 2.0])).shape == (2, 0)
    tr = crh3(1)
    ps = integrate(r, vbi.system(tr), [50.0], 1e-3, 300, x_out_m=[])[0]
    # smooth rigid ground: the car stays exactly in its static state
    assert np.all(ps.contact_force_n == tr.loads_n) and np.all(ps.body_acceleration_m_s2 == 0)
    assert ps.displacement_m.shape == (301, 0)


def test_passage_ends_after_the_whole_deck_line():
    """The passage lasts (length + train)/v + free vibration for a multi-span basis."""
    b, tr = paper_bridge(), crh3(1)
    basis = simple_spans_basis([32.0, 32.0, 24.0], b.ei_nm2, b.mass_kg_per_m, 0.02, 3)
    st_ = SolverSettings(free_vibration_s=0.1, time_step_s=1e-3, output_x_m=(80.0,))
    r = run_passages("moving_mass", b, tr, moving_mass.system(tr), [60.0], st_, basis=basis)[0]
    assert r.info["n_steps"] == math.ceil(((88.0 + tr.length_m) / 60.0 + 0.1) / 1e-3 - 1e-9)
    assert np.abs(r.displacement_m[:, 0]).max() > 0  # the third span responds
    with pytest.raises(InputError, match="output_x_m"):
        run_passages(
            "moving_mass",
            b,
            tr,
            moving_mass.system(tr),
            [60.0],
            SolverSettings(output_x_m=(90.0,)),
            basis=basis,
        )


@settings(max_examples=10, deadline=None)
@given(
    spans=st.lists(st.floats(5.0, 60.0), min_size=1, max_size=5),
    n_modes=st.integers(1, 6),
    frac=st.floats(0.0, 1.0),
)
def test_simple_spans_row_is_the_span_local_sine(spans, n_modes, frac):
    """Property: at any point the row holds sin(nπξ/L_k) of the span containing it and
    zeros for every other span (independent decks)."""
    basis = simple_spans_basis(spans, 1e11, 2e4, 0.02, n_modes)
    edges = np.concatenate([[0.0], np.cumsum(spans)])
    x = frac * edges[-1]
    k = min(int(np.searchsorted(edges, x, side="right")) - 1, len(spans) - 1)
    row = basis.shape(x).reshape(len(spans), n_modes)
    ref = np.sin(np.arange(1, n_modes + 1) * math.pi * (x - edges[k]) / spans[k])
    np.testing.assert_allclose(row[k], ref, atol=1e-12)
    assert np.all(np.delete(row, k, axis=0) == 0.0)
