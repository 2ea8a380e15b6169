"""FE beam (solvers.discretisation): frequencies, statics, shape functions, nodal equivalence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import fe_basis, fe_beam, make_basis, modal_basis
from bridgecheck.solvers.newmark import newmark_linear
from bridgecheck.solvers.time_stepping import integrate
from bridgecheck.solvers.vehicle_system import VehicleSystem

from _support.paper_case import paper_bridge


def test_fe_frequencies_match_closed_form():
    b = paper_bridge()
    beam = fe_beam(b, 1.0)
    n = np.arange(1, 6)
    exact = (n * math.pi / b.span_m) ** 2 * math.sqrt(b.ei_nm2 / b.mass_kg_per_m) / (2 * math.pi)
    rel = beam.frequencies_hz[:5] / exact - 1
    # consistent-mass Hermite elements are a Rayleigh–Ritz upper bound (rel ≥ 0) converging
    # like (n·h/L)^4: with 32 elements mode 1 is exact to ~1e-9, mode 5 to ~1e-5
    assert np.all(rel >= -1e-12)
    assert rel[0] < 1e-7
    assert np.all(rel < 5e-5), rel


@pytest.mark.parametrize("h", [1.0, 4.0, 8.0])
def test_static_midspan_deflection_pl3_48ei(h):
    b = paper_bridge()
    beam = fe_beam(b, h)
    P = 1.0e5
    f = beam.load_vector(b.span_m / 2, P)
    w = np.linalg.solve(beam.stiffness, f)
    mid = 2 * (beam.n_elements // 2) - 1  # free-DOF index of the midspan w (node n_el/2)
    # Hermite elements reproduce the exact Euler–Bernoulli nodal deflection of point loads,
    # whatever the mesh: only round-off (1e-10) separates them from PL³/48EI
    assert w[mid] == pytest.approx(P * b.span_m**3 / (48 * b.ei_nm2), rel=1e-10)


def test_static_deflection_load_between_nodes_exact_at_nodes():
    b = paper_bridge()
    beam = fe_beam(b, 4.0)
    a = 9.3  # inside element 2
    w = np.linalg.solve(beam.stiffness, beam.load_vector(a, 1.0))
    mid = 2 * (beam.n_elements // 2) - 1
    # exact nodal values also for a load inside an element (consistent load vector): 1e-10
    assert w[mid] == pytest.approx(float(b.influence_deflection(16.0, [a])[0]), rel=1e-10)


def test_shape_function_row_interpolates_modes():
    b = paper_bridge()
    B = fe_basis(b, 1.0, n_modes=4)
    x = np.linspace(0, b.span_m, 257)
    N = B.shape(x)
    # mass-normalised FE mode 1 ≈ sin(πx/L)·sqrt(2/(m̄L)) up to sign: 1e-6 (mesh error ~h^4)
    ref = np.sin(math.pi * x / b.span_m) * math.sqrt(2 / (b.mass_kg_per_m * b.span_m))
    sgn = np.sign(N[128, 0])
    assert np.max(np.abs(sgn * N[:, 0] - ref)) < 1e-6 * ref.max()
    # derivative rows against central differences of the row itself (C¹ Hermite): 1e-5
    xi = np.linspace(0.3, 31.7, 50)
    e = 1e-4
    d1 = (B.shape(xi + e) - B.shape(xi - e)) / (2 * e)
    assert np.allclose(B.shape(xi, 1), d1, rtol=0, atol=1e-5 * np.abs(d1).max())
    # zero outside the span (axle on rigid ground)
    assert np.all(B.shape(np.array([-1.0, 33.0])) == 0)


def test_fe_acceleration_cutoff_keeps_third_mode():
    b = paper_bridge()
    # cut-off max(30, 1.5 f1, f3) = f3 = 44.08 Hz; the FE f3 lies a hair above it (upper bound)
    # and must still count, as in the modal basis
    assert fe_basis(b, 1.0).accel_mask.sum() == 3
    assert modal_basis(b, 10).accel_mask.sum() == 3


def test_element_size_validation():
    b = paper_bridge()
    with pytest.raises(InputError, match="element_size_m"):
        make_basis(b, SolverSettings(discretisation="fe", element_size_m=-1.0))
    with pytest.raises(InputError, match="element_size_m"):
        make_basis(b, SolverSettings(discretisation="fe", element_size_m=40.0))
    with pytest.raises(InputError, match="discretisation"):
        make_basis(b, SolverSettings(discretisation="fem"))  # type: ignore[arg-type]


def test_modal_eigenbasis_integration_equals_nodal_newmark():
    """Newmark in the full FE eigenbasis == Newmark on the nodal M, C, K (linear algebra)."""
    b = paper_bridge()
    beam = fe_beam(b, 4.0)
    B = fe_basis(b, 4.0)
    v, dt, n = 50.0, 1e-3, 700
    P = np.array([1.7e5, 1.7e5])
    pos = np.array([0.0, 2.5])
    F = np.zeros((n + 1, beam.free.size))
    for i in range(n + 1):
        for p, load in zip(pos, P, strict=False):
            x = v * i * dt - p
            if 0 <= x <= b.span_m:
                F[i] += beam.load_vector(x, load)
    x_nod, _, _ = newmark_linear(beam.mass, beam.damping, beam.stiffness, F, dt)
    mid = 2 * (beam.n_elements // 2) - 1
    sysm = VehicleSystem(axle_positions_m=pos, static_loads_n=P, wheel_mass_kg=np.zeros(2))
    ps = integrate(B, sysm, [v], dt, n, x_out_m=[16.0])[0]
    # identical up to round-off of the eigen-decomposition (1e-9 of the peak)
    err = np.max(np.abs(ps.displacement_m[:, 0] - x_nod[:, mid]))
    assert err < 1e-9 * np.abs(x_nod[:, mid]).max()


@settings(max_examples=12, deadline=None)
@given(span=st.floats(8.0, 60.0), n_el=st.integers(4, 40))
def test_fe_first_frequency_upper_bound_property(span, n_el):
    b = Bridge(span_m=span, ei_nm2=1e11, mass_kg_per_m=2e4)
    beam = fe_beam(b, span / n_el)
    rel = beam.frequencies_hz[0] / b.first_frequency_hz - 1
    # Rayleigh–Ritz: never below the exact value; fourth-order convergence: the error of the
    # first mode is ≈ 0.066/n_el⁴ (measured at 4 elements: 2.6e-4), bound 0.08/n_el⁴
    assert -1e-10 <= rel < 0.08 / n_el**4
