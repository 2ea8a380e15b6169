"""Profiles: C² spline through points, sines, quintic tabulation of series, CSV, bad input."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import PchipInterpolator

from bridgecheck.errors import InputError
from bridgecheck.irregularity import HarmonicProfile, HarmonicSeries, Profile, sample
from bridgecheck.solvers.track import RailProfile

LAM, AMP = 10.0, 1e-3
K = 2 * math.pi / LAM


def _sine_points(h: float) -> Profile:
    x = np.arange(-50.0, 150.0 + 1e-9, h)
    return Profile(x, AMP * np.sin(K * x))


def _errors(p: Profile, xx: np.ndarray) -> tuple[float, float, float]:
    r, r1, r2 = p.evaluate(xx)
    return (
        float(np.max(np.abs(r - AMP * np.sin(K * xx)))) / AMP,
        float(np.max(np.abs(r1 - AMP * K * np.cos(K * xx)))) / (AMP * K),
        float(np.max(np.abs(r2 + AMP * K * K * np.sin(K * xx)))) / (AMP * K * K),
    )


def test_spline_curvature_converges_and_pchip_does_not():
    """Points of a sine every λ/10, λ/20, λ/40: the not-a-knot spline's r″ error is ≈ (kh)²/12
    of the amplitude (3.2 %, 0.83 %, 0.21 % measured; bound 1.1 × (kh)²/12) and falls 4× per
    halving (order 2); pchip's r″ is off by more than 100 % at every spacing — why bridgecheck
    never uses it."""
    xx = np.linspace(0.0, 100.0, 20001)
    prev = None
    for h in (LAM / 10, LAM / 20, LAM / 40):
        e0, e1, e2 = _errors(_sine_points(h), xx)
        assert e2 <= 1.1 * (K * h) ** 2 / 12
        assert e1 <= e2 and e0 <= e2
        if prev is not None:
            assert prev / e2 == pytest.approx(4.0, rel=0.1)
        prev = e2
        x = np.arange(-50.0, 150.0 + 1e-9, h)
        pchip_r2 = PchipInterpolator(x, AMP * np.sin(K * x))(xx, 2)
        assert np.max(np.abs(pchip_r2 + AMP * K * K * np.sin(K * xx))) > AMP * K * K


def test_spline_is_c2_at_its_points():
    """r, r′, r″ continuous across every interior point (left and right limits within 1e-9 of
    each one's scale): the profile the wheels feel has no curvature jumps."""
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.2, 0.4, 200))
    p = Profile(x, 1e-3 * rng.standard_normal(200))
    eps = 1e-9
    left, right = p.evaluate(x[1:-1] - eps), p.evaluate(x[1:-1] + eps)
    for a, b, scale in zip(left, right, (1e-3, 1e-2, 1e-1), strict=True):
        assert np.max(np.abs(a - b)) < 1e-6 * scale


def test_sine_is_analytic():
    """r = a sin(k(x − x_from)) and its derivatives to round-off: the phase reaches 140 rad,
    so 140 ε ≈ 3e-14 of each amplitude (bound 1e-13)."""
    p = Profile.sine(AMP, LAM, -20.0, 200.0)
    xx = np.linspace(-20.0, 200.0, 5001)
    r, r1, r2 = p.evaluate(xx)
    ph = K * (xx + 20.0)
    np.testing.assert_allclose(r, AMP * np.sin(ph), rtol=0, atol=1e-13 * AMP)
    np.testing.assert_allclose(r1, AMP * K * np.cos(ph), rtol=0, atol=1e-13 * AMP * K)
    np.testing.assert_allclose(r2, -AMP * K * K * np.sin(ph), rtol=0, atol=1e-13 * AMP * K * K)
    assert p.shortest_wavelength_m == LAM and isinstance(p, RailProfile)
    assert p.elevation_m(-20.0) == pytest.approx(0.0, abs=1e-13 * AMP)


def test_quintic_tabulation_order():
    """A 64-term series tabulated at h and h/2: errors of r, r′, r″ fall ≈ 2⁶, 2⁵, 2⁴ (the
    quintic Hermite interpolant's orders; ratios within 35 %), and at the default h = λ/32 the
    r″ error is below (Ωh)⁴/1000 of its amplitude."""
    om = np.linspace(0.5, 2.0, 64)
    ser = HarmonicSeries(om, np.full(64, 1e-4), np.linspace(0, 6, 64))
    xx = np.random.default_rng(0).uniform(0.0, 100.0, 3000)
    exact = ser.evaluate(xx)
    errs = []
    lam = 2 * math.pi / 2.0
    for h in (lam / 8, lam / 16):
        p = HarmonicProfile(ser, 0.0, 100.0, node_spacing_m=h)
        errs.append([np.max(np.abs(a - b)) for a, b in zip(p.evaluate(xx), exact, strict=True)])
    for i, order in enumerate((6, 5, 4)):
        assert errs[0][i] / errs[1][i] == pytest.approx(2**order, rel=0.35)
    p = HarmonicProfile(ser, 0.0, 100.0)
    e2 = np.max(np.abs(p.evaluate(xx)[2] - exact[2]))
    assert e2 <= (2.0 * lam / 32) ** 4 / 1000 * np.max(np.abs(exact[2]))


def test_series_on_grid_by_fft_is_the_direct_sum():
    """The FFT tabulation of a sample's series is the term-by-term sum at the nodes (to the
    round-off of a 4,062-term sum, 1e-12 of σ)."""
    p = sample("german-low", -50.0, 50.0, seed=11)
    direct = p.series.evaluate(p.x_m)
    assert np.max(np.abs(direct[0] - p.elevations_m)) < 1e-12 * 2.6e-3


def test_evaluation_outside_the_profile_is_refused():
    p = Profile.sine(AMP, LAM, 0.0, 100.0)
    with pytest.raises(InputError, match="x_m"):
        p.evaluate([-1.0, 50.0])
    q = _sine_points(1.0)
    with pytest.raises(InputError, match="positions on the profile"):
        q.elevation_m(151.0)


def test_profiles_pickle_and_evaluate_the_same():
    for p in (_sine_points(0.5), sample("fra-6", 0.0, 200.0, (1.524, 100.0), seed=2)):
        q = pickle.loads(pickle.dumps(p))
        xx = np.linspace(p.x_min_m, p.x_max_m, 777)
        for a, b in zip(p.evaluate(xx), q.evaluate(xx), strict=True):
            np.testing.assert_array_equal(a, b)


def test_csv_round_trip(tmp_path):
    p = sample("german-high", -10.0, 90.0, seed=3)
    f = tmp_path / "p.csv"
    f.write_text(p.to_csv())
    q = Profile.from_csv(f)
    assert q.label == "p.csv"
    np.testing.assert_allclose(q.x_m, p.x_m, atol=1e-6)
    np.testing.assert_allclose(q.elevations_m, p.elevations_m, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.floats(-0.05, 0.05), min_size=4, max_size=40),
    st.floats(0.05, 2.0),
)
def test_spline_interpolates_its_points(values, h):
    """Any points: the profile passes through them (1e-15 m) and evaluate has the input's
    shape."""
    x = h * np.arange(len(values))
    p = Profile(x, values)
    np.testing.assert_allclose(p.elevation_m(x), values, atol=1e-15)
    assert p.evaluate(x.reshape(-1, 1))[2].shape == (len(values), 1)


BAD_FILES = [
    ("x_m,elevation_mm\n0,1\n1,2\n1,3\n2,1\n3,0\n", "x_m[2]", "repeated"),
    ("x_m,elevation_mm\n0,1\n2,2\n1,3\n3,1\n4,0\n", "x_m[2]", "decreasing"),
    ("x_m,elevation_mm\n0,1\n1,nan\n2,1\n3,0\n", "elevation_m[1]", "finite"),
    ("x_m,elevation_mm\n0,1\n1,2\n2,150000\n3,0\n", "elevation_m[2]", "is the value in mm?"),
    ("x_m,elevation_mm\n0,1\n1,2\n", "x_m", "at least 4 points"),
    ("x,r\n0,1\n1,2\n2,1\n3,0\n", "line 1", "x_m,elevation_mm"),
    ("x_m,elevation_mm\n0,1\n1,abc\n2,1\n3,0\n", "line 3", "two numbers"),
    ("", "p.csv", "header"),
]


@pytest.mark.parametrize("text, field, fragment", BAD_FILES)
def test_bad_profile_files_are_one_line(tmp_path, text, field, fragment):
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        Profile.from_csv(f)
    msg = str(e.value)
    assert field in e.value.field and fragment in msg and "\n" not in msg


def test_unit_slip_of_the_constructor_and_the_sine():
    x = np.arange(10.0)
    with pytest.raises(InputError, match="is the value in mm"):
        Profile(x, np.full(10, 2.0))  # 2 m: meant 2 mm
    with pytest.raises(InputError, match="is the value in mm"):
        Profile.sine(2.0, 10.0, 0.0, 100.0)
    with pytest.raises(InputError, match="profile file"):
        Profile.from_csv("does-not-exist.csv")


@pytest.mark.parametrize("kind", ["quintic-uniform", "spline-nonuniform"])
def test_compiled_and_numpy_evaluation_agree(kind):
    """The compiled loop does the numpy path's operations in the same order: identical to
    1e-15 of each output's scale (measured: bit for bit), on uniform and searched nodes."""
    rng = np.random.default_rng(5)
    if kind == "quintic-uniform":
        p = sample("german-low", -200.0, 300.0, seed=5)
    else:
        x = np.cumsum(rng.uniform(0.1, 0.3, 3000))
        p = Profile(x, 1e-3 * rng.standard_normal(3000))
    xx = rng.uniform(p.x_min_m, p.x_max_m, (5000, 4))
    fast = p.table.evaluate(xx, compiled=True)
    ref = p.table.evaluate(xx, compiled=False)
    for a, b in zip(fast, ref, strict=True):
        assert a.shape == xx.shape
        assert np.max(np.abs(a - b)) <= 1e-15 * np.max(np.abs(b))
