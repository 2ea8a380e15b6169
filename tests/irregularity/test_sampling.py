"""Random samples: harmonic superposition, σ and PSD against the spectrum, seed reproducibility."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import kstest

from bridgecheck.errors import InputError
from bridgecheck.irregularity import Spectrum, preset_names, sample
from bridgecheck.irregularity.estimate import welch_psd
from bridgecheck.irregularity.sampling import PERIOD_M, phases, series
from bridgecheck.solvers.track import RailProfile


def _band(name: str) -> tuple[float, float]:
    return (1.0, 120.0) if name.startswith("german") else Spectrum.preset(name).band_m


@pytest.mark.parametrize("name", preset_names())
def test_amplitudes_reproduce_the_variance(name):
    """Σ a_k²/2 = Σ S(Ω_k) ΔΩ, the midpoint rule of ∫S dΩ over ≈ 2,700–8,200 terms: within
    5e-4 (measured ≤ 6e-5 German, 2.4e-4 FRA, 3.7e-4 Chinese: the steep low ends, 1/Ω² and
    n^−3.4, are where the midpoint rule errs most)."""
    s = Spectrum.preset(name)
    ser = series(s, _band(name), seed=3)
    assert math.sqrt(ser.variance_m2) == pytest.approx(s.rms_m(_band(name)), rel=5e-4)


@pytest.mark.parametrize("name", preset_names())
def test_sigma_of_a_long_sample_is_the_spectrum_sigma(name):
    """A sample over one period (≈ 4,096 m): the cross terms of different harmonics vanish over
    it, the sum-frequency terms nearly, so its σ is the spectrum's within 2e-3 (measured
    ≤ 1.1e-3 over 8 seeds; the same sample over 700 m scatters by ±15 %)."""
    s = Spectrum.preset(name)
    p = sample(s, 0.0, PERIOD_M, _band(name), seed=5)
    x = np.arange(0.0, PERIOD_M, 0.02)
    sigma = float(np.sqrt(np.mean(p.elevation_m(x) ** 2)))
    assert sigma == pytest.approx(s.rms_m(_band(name)), rel=2e-3)


@pytest.mark.parametrize("name", ["german-low", "fra-4", "china-ballastless"])
def test_welch_psd_of_samples_follows_the_spectrum(name):
    """Welch PSD (256 m Hann segments) of 8 samples of 4,096 m, averaged over the seeds, in 8
    log-spaced bins from 4 Ω_lo to Ω_hi/1.5 (the band's edges are smeared by the segment
    window): each bin within 10 % of S (measured ≤ 6 %; a single sample scatters ≤ 15 %).
    A one-sided/two-sided or rad/cycle slip is a factor 2 or 2π."""
    s = Spectrum.preset(name)
    lo_lam, hi_lam = _band(name)
    lo, hi = 2 * math.pi / hi_lam, 2 * math.pi / lo_lam
    ratios = []
    for seed in range(8):
        om, est = welch_psd(sample(s, 0.0, PERIOD_M, (lo_lam, hi_lam), seed), segment_m=256.0)
        sel = (om > 4 * lo) & (om < hi / 1.5)
        ratios.append(est[sel] / s.psd(om[sel]))
    mean = np.mean(ratios, axis=0)
    edges = np.geomspace(om[sel][0], om[sel][-1] * (1 + 1e-9), 9)
    for a, b in itertools.pairwise(edges):
        inside = (om[sel] >= a) & (om[sel] < b)
        assert float(mean[inside].mean()) == pytest.approx(1.0, abs=0.10), (a, b)


def test_seed_reproduces_the_sample_bit_for_bit():
    a = sample("german-low", -300.0, 400.0, seed=1)
    b = sample("german-low", -300.0, 400.0, seed=1)
    c = sample("german-low", -300.0, 400.0, seed=2)
    assert np.array_equal(a.elevations_m, b.elevations_m)
    assert np.array_equal(a.series.phases_rad, b.series.phases_rad)
    assert not np.allclose(a.elevations_m, c.elevations_m)


def test_the_phase_stream_is_pinned():
    """The first phases and values of seed 1 (German low, 1–120 m): PCG64's raw stream is fixed
    by its algorithm, the mapping to [0, 2π) is bridgecheck's; a change of either shows here.
    Values to 1e-12 (the series sums 4,062 terms: round-off of the last digits may differ
    between BLAS builds, the sample does not)."""
    assert phases(1, 3) == pytest.approx(
        [3.2158701122134374, 5.971939531762716, 0.9057815605287021], abs=1e-15
    )
    p = sample("german-low", -300.0, 400.0, seed=1)
    assert p.series.n_terms == 4062
    r = p.evaluate_exact([-300.0, 0.0, 123.4])[0]
    assert r == pytest.approx(
        [-0.004542806189290922, -0.0010592920807936407, 0.003254029609055146], abs=1e-12
    )


def test_the_rail_does_not_depend_on_the_sampled_range():
    """Same spectrum, band and seed: the same series whatever range is sampled (the period is
    fixed), so the CLI's profile and a project's agree where both exist."""
    a = sample("german-low", -300.0, 400.0, seed=4)
    b = sample("german-low", -500.0, 900.0, seed=4)
    x = np.linspace(-300.0, 400.0, 1001)
    for u, w in zip(a.evaluate_exact(x), b.evaluate_exact(x), strict=True):
        np.testing.assert_array_equal(u, w)
    assert np.max(np.abs(a.elevation_m(x) - b.elevation_m(x))) < 1e-12


def test_period_is_longer_than_the_path():
    p = sample("german-low", 0.0, 10_000.0, seed=0)
    assert p.info["period_m"] >= 10_000.0
    x = np.linspace(0.0, 100.0, 101)
    assert not np.allclose(p.elevation_m(x), p.elevation_m(x + 4096.0 * 1.0000001), atol=1e-4)


def test_phases_are_uniform():
    """Kolmogorov–Smirnov against U[0, 2π) on 4,000 phases of seed 0 (fixed: the test is
    deterministic; p > 0.01 means no evidence against uniformity)."""
    assert kstest(phases(0, 4000) / (2 * math.pi), "uniform").pvalue > 0.01


def test_sample_is_a_rail_profile_with_its_band():
    p = sample("china-ballastless", -100.0, 300.0, (2.0, 200.0), seed=9)
    assert isinstance(p, RailProfile)
    assert p.x_min_m == -100.0 and p.x_max_m >= 300.0
    assert p.shortest_wavelength_m == pytest.approx(2.0, rel=1e-3)
    assert p.info["seed"] == 9 and p.info["spectrum"] == "china-ballastless"


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**40), lo=st.floats(1.0, 5.0), x0=st.floats(-1000.0, 1000.0))
def test_tabulation_matches_the_series(seed, lo, x0):
    """At random points the tabulated (quintic Hermite, h ≤ λ_min/32) r, r′, r″ are the
    series' within 1e-9, 1e-7, 2e-6 of each one's largest value (bounds ≈ (Ωh)^(6,5,4)/c:
    measured 8e-12, 2e-9, 3e-7)."""
    p = sample("german-high", x0, x0 + 300.0, (lo, 120.0), seed)
    x = np.random.default_rng(seed % 1000).uniform(x0, x0 + 300.0, 400)
    for tab, exact, tol in zip(p.evaluate(x), p.evaluate_exact(x), (1e-9, 1e-7, 2e-6), strict=True):
        assert np.max(np.abs(tab - exact)) <= tol * np.max(np.abs(exact))


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(seed=-1), "seed"),
        (dict(seed=1.5), "seed"),
        (dict(seed=True), "seed"),
        (dict(x_to_m=-400.0), "x_from_m"),
        (dict(wavelengths_m=(0.1, 120.0)), "wavelengths_m"),
    ],
)
def test_bad_sample_inputs(kw, field):
    args = dict(spectrum="german-low", x_from_m=-300.0, x_to_m=400.0) | kw
    with pytest.raises(InputError, match=field):
        sample(**args)
