"""Exact modes of continuous girders against closed forms and an independent FE count."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.modes import continuous_modes, count_modes_below, span_values
from bridgecheck.solvers.discretisation import fe_girder

EI, M = 1.0e11, 2.0e4
L = 40.0

#: λ = βL of equal-span girders, N = 1…5 spans, from the dynamic three-moment equation
#: (printed to 6 decimals: a half unit of the last digit is 5e-7).
TABLE = {
    1: [3.141593, 6.283185, 9.424778, 12.566371, 15.707963, 18.849556],
    2: [3.141593, 3.926602, 6.283185, 7.068583, 9.424778, 10.210176],
    3: [3.141593, 3.556408, 4.297530, 6.283185, 6.707596, 7.429541],
    4: [3.141593, 3.393231, 3.926602, 4.463324, 6.283185, 6.545414],
    5: [3.141593, 3.309052, 3.700360, 4.152944, 4.550434, 6.283185],
}


def lam(omega: np.ndarray, span: float = L) -> np.ndarray:
    return np.sqrt(omega / math.sqrt(EI / M)) * span


@pytest.mark.parametrize("n_spans", sorted(TABLE))
def test_equal_spans_match_the_frequency_table(n_spans):
    md = continuous_modes([L] * n_spans, EI, M, 6)
    # tolerance 6e-7: the table's rounding (5e-7) plus float rounding
    np.testing.assert_allclose(lam(md.omega), TABLE[n_spans], atol=6e-7)


@pytest.mark.parametrize("n_spans", [2, 3, 4, 5])
def test_equal_spans_satisfy_the_three_moment_frequency_equation(n_spans):
    """Every root is nπ or a root of (coth λ − cot λ) + cos(jπ/N)(csc λ − csch λ) = 0."""
    md = continuous_modes([L] * n_spans, EI, M, 4 * n_spans)
    for x in lam(md.omega):
        if abs(x / math.pi - round(x / math.pi)) < 1e-9:
            continue
        f = (1 / math.tanh(x) - 1 / math.tan(x)) + np.cos(
            np.arange(1, n_spans) * math.pi / n_spans
        ) * (1 / math.sin(x) - 1 / math.sinh(x))
        # 1e-8: the equation's terms are O(1); λ is exact to ~1e-15, so any j root shows
        assert np.min(np.abs(f)) < 1e-8, (x, f)


def test_two_spans_closed_form_shapes():
    """Mode 1: sin(πx/L) over both spans (antisymmetric, zero pier curvature); mode 2: the
    clamped–pinned root of tan λ = tanh λ with φ = sin(λx/L) − (sin λ/sinh λ) sinh(λx/L)."""
    md = continuous_modes([L, L], EI, M, 2)
    x = np.linspace(0.0, 2 * L, 161)
    phi = md.shape(x)
    # mass-normalised: ∫ m (sin πx/L)² over 2L = mL
    ref1 = np.sin(np.pi * x / L) / math.sqrt(M * L)
    assert np.max(np.abs(np.abs(phi[:, 0]) - np.abs(ref1))) < 1e-12 / math.sqrt(M * L) * 100
    assert abs(md.shape(np.array([L]), 2)[0, 0]) < 1e-10 * np.max(np.abs(md.shape(x, 2)[:, 0]))
    lam2 = brentq(lambda z: math.tan(z) - math.tanh(z), 3.5, 4.5, xtol=1e-15)
    assert lam(md.omega)[1] == pytest.approx(lam2, rel=1e-12)
    assert lam2 == pytest.approx(3.926602, abs=5e-7)
    xs = np.linspace(1.0, L - 1.0, 41)
    ref2 = np.sin(lam2 * xs / L) - math.sin(lam2) / math.sinh(lam2) * np.sinh(lam2 * xs / L)
    ratio = md.shape(xs)[:, 1] / ref2
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)  # same shape up to the scale
    # symmetric about the pier
    np.testing.assert_allclose(md.shape(L + xs)[:, 1], md.shape(L - xs)[:, 1], atol=1e-12)


def test_three_spans_mode_one_alternates():
    """3 equal spans, mode 1 (λ = π): midspan values −1, +1, −1 (scaled to a unit peak)."""
    b = Bridge.from_parameters(spans_m=[L] * 3, EI_Nm2=EI, mass_kg_per_m=M)
    vals = b.mode_shape(1, [L / 2, 1.5 * L, 2.5 * L])
    assert np.allclose(np.abs(vals), 1.0, atol=1e-9)
    assert vals[0] * vals[1] < 0 and vals[1] * vals[2] < 0


def test_one_span_is_the_sine_series():
    md = continuous_modes([32.0], EI, M, 8)
    w = (np.arange(1, 9) * np.pi / 32.0) ** 2 * math.sqrt(EI / M)
    np.testing.assert_allclose(md.omega, w, rtol=1e-13)
    x = np.linspace(0, 32, 33)
    ref = np.sin(np.outer(x, np.arange(1, 9)) * np.pi / 32) * math.sqrt(2 / (M * 32))
    got = md.shape(x)
    sign = np.sign(np.sum(got * ref, axis=0))  # the shape's sign is a convention
    np.testing.assert_allclose(got * sign, ref, atol=1e-11 * math.sqrt(2 / (M * 32)))


def _fe_frequencies(spans, per_span_elements=40):
    b = Bridge.from_parameters(spans_m=list(spans), EI_Nm2=EI, mass_kg_per_m=M)
    return fe_girder(b, min(spans) / per_span_elements).frequencies_hz


@pytest.mark.parametrize(
    "spans", [[40.0, 56.0, 40.0], [32.0, 48.0, 32.0], [30.0, 45.0], [40.0] * 10]
)
def test_count_below_equals_an_independent_fe_count(spans):
    """Commensurate spans (32+48+32, 30+45: modes with every support moment zero), a cluster
    (10 × 40 m: ten modes within a few percent) and unequal spans: the Wittrick–Williams count
    below f equals the number of FE eigenvalues below f (40 Hermite elements on the shortest
    span) at frequencies between the FE roots, and every exact frequency lies just below its
    FE one (consistent mass converges from above; its h⁴ error grows like λ⁴: < 1e-4 for the
    four lowest families, βh ≤ 0.5)."""
    fe = _fe_frequencies(spans)
    n = 4 * len(spans)
    exact = continuous_modes(spans, EI, M, n).frequencies_hz
    assert np.all(exact <= fe[:n] * (1 + 1e-12))
    np.testing.assert_allclose(exact, fe[:n], rtol=1e-4)
    probes = np.sort(np.concatenate([0.5 * (fe[:n] + fe[1 : n + 1]), fe[:n] * (1 - 1e-4)]))
    counts = count_modes_below(spans, EI, M, 2 * np.pi * probes)
    fe_counts = np.searchsorted(fe, probes)
    np.testing.assert_array_equal(counts, fe_counts)


def test_cluster_of_ten_spans_misses_no_mode():
    """10 × 40 m: the first family holds ten modes between λ = π and 4.73 (within 2.2 %
    neighbour gaps); each is found, distinct and counted."""
    md = continuous_modes([L] * 10, EI, M, 20)
    f = md.frequencies_hz
    assert np.all(np.diff(f) > 0)
    counts = count_modes_below([L] * 10, EI, M, md.omega * (1 + 1e-9))
    np.testing.assert_array_equal(counts, np.arange(1, 21))
    x = lam(md.omega)
    assert np.all((x[:10] >= math.pi - 1e-9) & (x[:10] < 4.7300408))  # below clamped–clamped
    assert abs(x[0] - math.pi) < 1e-9


def _checks(md):
    """Support conditions of every mode: φ = 0 at supports, φ″ = 0 at the ends, slope and
    EI φ″ continuous at the piers (relative to each mode's scale)."""
    edges = md.edges_m
    n = md.spans_m.size
    for s in range(n):
        ell = md.spans_m[s]
        for xi in (0.0, ell):
            val = span_values(np.array([xi]), md.beta[:, s], md.coef[:, s], ell, 0)[0]
            assert np.all(
                np.abs(val) < 1e-9 * np.abs(md.coef[:, s]).max(axis=1).clip(1e-300) + 1e-14
            )
    scale2 = np.abs(md.shape(np.linspace(0, edges[-1], 400), 2)).max(axis=0)
    first = span_values(np.array([0.0]), md.beta[:, 0], md.coef[:, 0], md.spans_m[0], 2)[0]
    assert np.all(np.abs(first) < 1e-8 * scale2)
    for s in range(n - 1):
        ell = md.spans_m[s]
        for d, fac in ((1, (1.0, 1.0)), (2, (md.ei_nm2[s], md.ei_nm2[s + 1]))):
            left = span_values(np.array([ell]), md.beta[:, s], md.coef[:, s], ell, d)[0]
            right = span_values(
                np.array([0.0]), md.beta[:, s + 1], md.coef[:, s + 1], md.spans_m[s + 1], d
            )[0]
            scale = np.abs(md.shape(np.linspace(0, edges[-1], 400), d)).max(axis=0) * max(fac)
            assert np.all(np.abs(fac[0] * left - fac[1] * right) < 1e-8 * scale)


girders = st.lists(st.floats(5.0, 80.0), min_size=2, max_size=5).flatmap(
    lambda spans: st.tuples(
        st.just(spans),
        st.lists(st.floats(0.5, 2.0), min_size=len(spans), max_size=len(spans)),
        st.lists(st.floats(0.5, 2.0), min_size=len(spans), max_size=len(spans)),
    )
)


@settings(max_examples=25, deadline=None)
@given(girders)
def test_modes_are_mass_orthonormal_and_satisfy_the_supports(case):
    """Any spans 5–80 m, EI and mass varying ×0.5–2 between spans: ∫ m φ_i φ_j = δ_ij (1e-10,
    Gauss–Legendre round-off), ∫ EI φ_i″ φ_j″ = ω_i² δ_ij (1e-8 relative), support conditions."""
    spans, fe, fm = case
    ei, mass = EI * np.array(fe), M * np.array(fm)
    md = continuous_modes(spans, ei, mass, 8)
    np.testing.assert_allclose(md.mass_matrix(), np.eye(8), atol=1e-10)
    g, w = np.polynomial.legendre.leggauss(64)
    k = np.zeros((8, 8))
    for s, ell in enumerate(md.spans_m):
        xi = 0.5 * ell * (g + 1)
        c = span_values(xi, md.beta[:, s], md.coef[:, s], ell, 2)
        k += ei[s] * (c * (0.5 * ell * w)[:, None]).T @ c
    np.testing.assert_allclose(k / md.omega[None, :] ** 2, np.eye(8), atol=1e-8)
    _checks(md)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(10.0, 60.0), min_size=1, max_size=3))
def test_symmetric_girder_modes_are_symmetric_or_antisymmetric(half):
    """Mirror symmetry: a symmetric span arrangement has |φ(x)| = |φ(L − x)| for every mode."""
    spans = half + half[::-1]
    md = continuous_modes(spans, EI, M, 6)
    groups = np.diff(md.omega) / md.omega[1:] > 1e-7
    x = np.linspace(0, sum(spans), 97)
    a, b = md.shape(x), md.shape(x[::-1])
    for k in range(6):
        if (k > 0 and not groups[k - 1]) or (k < 5 and not groups[k]):
            continue  # a repeated frequency: any combination is a mode
        assert np.max(np.abs(np.abs(a[:, k]) - np.abs(b[:, k]))) < 1e-8 * np.abs(a[:, k]).max()
