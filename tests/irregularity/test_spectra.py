"""Spectra: the one-sided m²/(rad/m) convention, worked σ per preset, closed forms, bad input."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.irregularity import Spectrum, preset_names
from bridgecheck.rules.data import clear_caches
from bridgecheck.runtime.resources import standards_dir

#: Worked σ [mm] reproduced from each formula with the one-sided, rad/m convention (σ² = ∫S dΩ)
#: and independently of bridgecheck: German low/high over 1–120 m and 2–200 m, FRA classes over
#: their band 1.524–304.8 m (5–1000 ft), the Chinese ballastless spectrum over 2–200 m. A factor
#: 2 (two-sided), 2π (cycles vs rad) or 4 slip moves σ by √2, √(2π) or 2: far outside the
#: tolerance of half a unit of the last printed digit (≤ 8e-4 relative).
WORKED_MM = [
    ("german-low", (1.0, 120.0), "2.570"),
    ("german-low", (2.0, 200.0), "3.258"),
    ("german-high", (1.0, 120.0), "4.206"),
    ("german-high", (2.0, 200.0), "5.332"),
    ("fra-1", (1.524, 304.8), "37.57"),
    ("fra-2", (1.524, 304.8), "34.45"),
    ("fra-3", (1.524, 304.8), "28.19"),
    ("fra-4", (1.524, 304.8), "25.03"),
    ("fra-5", (1.524, 304.8), "15.63"),
    ("fra-6", (1.524, 304.8), "6.29"),
    ("china-ballastless", (2.0, 200.0), "1.220"),
]


def test_every_preset_has_a_worked_sigma():
    assert {w[0] for w in WORKED_MM} == set(preset_names())
    assert {"german-low", "german-high", "china-ballastless"} <= set(preset_names())
    assert {f"fra-{i}" for i in range(1, 7)} <= set(preset_names())


@pytest.mark.parametrize("name, band, sigma_mm", WORKED_MM)
def test_worked_sigma_per_preset(name, band, sigma_mm):
    half_digit = 0.5 * 10.0 ** -len(sigma_mm.split(".")[1])  # half a unit of the last digit
    assert Spectrum.preset(name).rms_m(band) * 1e3 == pytest.approx(float(sigma_mm), abs=half_digit)


@pytest.mark.parametrize("name", preset_names())
def test_closed_form_integral_against_quadrature(name):
    """The closed form (partial fractions, power-law segments) against adaptive quadrature of
    psd() over the defined band and two sub-bands: 1e-9 (quadrature set to 1e-12)."""
    s = Spectrum.preset(name)
    lo, hi = s.band_m
    mid = math.sqrt(lo * hi)
    for band in ((lo, hi), (lo, mid), (mid, hi)):
        a, b = 2 * math.pi / band[1], 2 * math.pi / band[0]
        pts = None
        if s.form == "power-law":
            pts = [2 * math.pi * n for n in s.parameters["n_breaks"] if a < 2 * math.pi * n < b]
        num, _ = quad(lambda w: float(s.psd(w)), a, b, points=pts, limit=400, epsrel=1e-12)
        assert s.variance_m2(band) == pytest.approx(num, rel=1e-9)


def test_native_units_are_converted_explicitly():
    """Each form at one wavenumber, by hand from the native constants: German (m·rad → already
    m²/(rad/m)), FRA (cm² → ×1e-4), Chinese (S(n) mm²/(1/m) → S(Ω) = S_n(Ω/2π)·1e-6/2π)."""
    om = 0.5
    g = Spectrum.preset("german-low")
    assert float(g.psd(om)) == pytest.approx(
        4.032e-7 * 0.8246**2 / ((om**2 + 0.0206**2) * (om**2 + 0.8246**2)), rel=1e-12
    )
    f = Spectrum.preset("fra-6")
    assert float(f.psd(om)) == pytest.approx(
        0.25 * 0.0339 * 0.8245**2 / (om**2 * (om**2 + 0.8245**2)) * 1e-4, rel=1e-12
    )
    c = Spectrum.preset("china-ballastless")
    n = om / (2 * math.pi)  # 0.0796 1/m: the third segment [0.0474, 0.1533]
    assert float(c.psd(om)) == pytest.approx(
        1.9784e-2 / n**1.3643 * 1e-6 / (2 * math.pi), rel=1e-12
    )


def test_chinese_segments_join_and_the_band_is_the_segment_ends():
    """The four power laws meet at the breaks within 0.4 % (rounding of the published A_i, k_i);
    the defined band is 2–200 m."""
    c = Spectrum.preset("china-ballastless")
    assert c.band_m == pytest.approx((2.0, 200.0))
    for n in c.parameters["n_breaks"][1:-1]:
        om = 2 * math.pi * n
        below, above = c.psd(om * (1 - 1e-9)), c.psd(om * (1 + 1e-9))
        assert float(below) == pytest.approx(float(above), rel=4e-3)


def test_psd_is_nan_outside_the_defined_band():
    s = Spectrum.preset("china-ballastless")
    lo, hi = s.omega_band_rad_m
    vals = s.psd([lo / 2, lo, hi, 2 * hi])
    assert np.isnan(vals[0]) and np.isnan(vals[3]) and np.all(vals[1:3] > 0)


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(preset_names()),
    u=st.floats(0.0, 1.0),
    w=st.floats(0.0, 1.0),
    z=st.floats(0.0, 1.0),
)
def test_variance_adds_over_adjacent_bands(name, u, w, z):
    """σ²(a, c) = σ²(a, b) + σ²(b, c) for any a < b < c in the band (the integral is additive)
    and a wider band never has a smaller σ."""
    s = Spectrum.preset(name)
    lo, hi = s.band_m
    lam = sorted(lo * (hi / lo) ** t for t in (u, w, z))
    if not lam[0] < lam[1] < lam[2]:
        return
    whole = s.variance_m2((lam[0], lam[2]))
    parts = s.variance_m2((lam[0], lam[1])) + s.variance_m2((lam[1], lam[2]))
    assert whole == pytest.approx(parts, rel=1e-9)
    assert s.rms_m((lo, hi)) >= s.rms_m((lam[0], lam[2]))


def test_unknown_spectrum_is_one_line_with_the_list():
    with pytest.raises(InputError, match="spectrum") as e:
        Spectrum.preset("german-lo")
    assert "german-low" in str(e.value) and "fra-6" in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize(
    "name, band, fragment",
    [
        ("china-ballastless", (1.0, 120.0), "2–200 m"),
        ("fra-1", (1.0, 120.0), "1.524–304.8 m"),
        ("german-low", (1.0, 300.0), "0.5–200 m"),
        ("german-low", (120.0, 1.0), "min < max"),
        ("german-low", (1.0,), "min < max"),
        ("german-low", (0.0, 10.0), "min < max"),
    ],
)
def test_band_outside_the_defined_range_is_refused(name, band, fragment):
    with pytest.raises(InputError, match="wavelengths_m") as e:
        Spectrum.preset(name).rms_m(band)
    assert fragment in str(e.value)


def test_a_unit_slip_in_the_data_file_is_refused(tmp_path, monkeypatch):
    """The conversion is written for the native unit: a file stating A_v in another unit is a
    StandardDataError naming the value, never a silently wrong spectrum."""
    root = tmp_path / "standards"
    shutil.copytree(standards_dir(), root)
    f = root / "irregularity" / "german.toml"
    f.write_text(f.read_text().replace('unit = "m*rad"', 'unit = "mm*rad"', 1))
    monkeypatch.setenv("BRIDGECHECK_STANDARDS_PATH", str(root))
    clear_caches()
    try:
        with pytest.raises(StandardDataError, match=r"A_v is in 'mm\*rad'"):
            Spectrum.preset("german-low")
    finally:
        monkeypatch.undo()
        clear_caches()


def test_spectra_carry_source_band_and_confidence():
    for name in preset_names():
        s = Spectrum.preset(name)
        assert s.source and s.confidence in ("H", "M", "L") and s.data_keys
        assert s.band_m[0] < s.band_m[1] and s.native
    assert "[Guo2012]" in Spectrum.preset("german-low").source


def test_every_irregularity_value_has_unit_clause_source_and_tag():
    """The standards rule of every data file, for the irregularity documents (read by their
    own loader, which keeps native units)."""
    from bridgecheck.irregularity.data import DOCUMENTS, load_named

    for doc_id in DOCUMENTS:
        doc = load_named(doc_id)
        for group in doc.groups.values():
            for v in group.values():
                assert v.unit and v.clause and v.source and v.confidence in ("H", "M", "L"), v.key
