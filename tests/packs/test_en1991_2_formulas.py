"""Helper formulas against test vectors computed independently from the [EN1991-2] formulas
(the project's research notes; tolerance = half a unit of the last printed digit)."""

import math

import pytest

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.packs.en1990_a2.clause_a2_4_4_2_1 import required_cutoff_hz
from bridgecheck.packs.en1991_2 import formulas as F

# L, Φ2, Φ3, n0_up, n0_lo, Δζ [%], ζ PSC [%]   (test vectors)
VECTORS = [
    (5, 1.5272, 1.7909, 28.431, 16.000, 0.111, 2.050),
    (10, 1.3061, 1.4592, 16.929, 8.000, 0.329, 1.700),
    (20, 1.1571, 1.2356, 10.080, 4.000, 0.297, 1.000),
    (24, 1.1264, 1.1897, 8.795, 3.593, 0.086, 1.000),
    (32, 1.0839, 1.1258, 7.092, 3.030, 0.0, 1.000),
    (40, 1.0551, 1.0827, 6.002, 2.655, 0.0, 1.000),
]


@pytest.mark.parametrize("L, p2, p3, up, lo, dz, z", VECTORS)
def test_vectors(L, p2, p3, up, lo, dz, z):
    assert F.phi2(L) == pytest.approx(p2, abs=5e-5)  # 4 printed decimals
    assert F.phi3(L) == pytest.approx(p3, abs=5e-5)
    low, upp = F.frequency_limits_hz(L)
    assert upp == pytest.approx(up, abs=5e-4)  # 3 printed decimals
    assert low == pytest.approx(lo, abs=5e-4)
    # Δζ: the table prints 0.111 / 0.297 where the formula gives 0.11050 / 0.29648 — one unit of
    # the last printed digit (rounding in the source table), hence abs = 1e-3
    assert 100 * F.additional_damping(L) == pytest.approx(dz, abs=1e-3)
    assert 100 * F.damping_lower_bound(L, 0.01, 0.0007) == pytest.approx(z, abs=5e-4)


def test_caps_at_short_span():
    # L = 3.61 m: Φ2 = 1.6671 → capped 1.67? printed "1.6671→1.67 cap": 1.6671 < 1.67, so no cap
    assert F.phi2(3.61) == pytest.approx(1.6671, abs=5e-5)
    assert F.phi3(3.61) == 2.0  # raw 2.27 capped to 2.00
    assert F.phi2(1.0) == 1.67 and F.phi3(1.0) == 2.0
    assert F.phi2(1e4) == 1.0  # lower cap
    assert 100 * F.additional_damping(3.61) == pytest.approx(0.074, abs=5e-4)
    assert 100 * F.damping_lower_bound(3.61, 0.01, 0.0007) == pytest.approx(2.147, abs=5e-4)


def test_annex_c_vectors():
    # test vectors: v = 200/3.6, LΦ = 20, n0 = 5 → K 0.2778, φ′ 0.3815, φ″ 0.0562
    k = F.annex_c_k(200 / 3.6, 20, 5)
    assert k == pytest.approx(0.2778, abs=5e-5)
    assert F.annex_c_phi1(k) == pytest.approx(0.3815, abs=5e-5)
    assert F.annex_c_phi2(200 / 3.6, 20, 5) == pytest.approx(0.0562, abs=5e-5)
    k = F.annex_c_k(100 / 3.6, 10, 10)
    assert k == pytest.approx(0.1389, abs=5e-5)
    assert F.annex_c_phi1(k) == pytest.approx(0.1612, abs=5e-5)
    assert F.annex_c_phi2(100 / 3.6, 10, 10) == pytest.approx(0.3034, abs=5e-5)
    assert F.annex_c_phi1(0.76) == 1.325 and F.annex_c_phi1(0.7599) < 1.325 + 0.5
    # α = v/22 below 22 m/s: φ″ scales linearly with v there
    assert F.annex_c_phi2(11.0, 10, 10) == pytest.approx(
        0.5 * F.annex_c_phi2(22.0, 10, 10), rel=1e-12
    )


def test_damping_table_rows():
    # Table 6.6 at L = 10 m: steel 0.5 + 0.125·10 = 1.75 %, RC 1.5 + 0.07·10 = 2.2 %
    assert 100 * F.damping_lower_bound(10, 0.005, 0.00125) == pytest.approx(1.75, abs=1e-12)
    assert 100 * F.damping_lower_bound(10, 0.015, 0.0007) == pytest.approx(2.2, abs=1e-12)
    assert F.damping_lower_bound(20, 0.01, 0.0007) == 0.01  # continuous at the break


def test_delta_zeta_tends_to_zero_near_30m():
    # Eq. (6.13) coefficients are self-consistent, Δζ → 0 at L ≈ 30 m
    # (numerator a1 L − a2 L² = 0 at 29.2 m)
    assert 100 * F.additional_damping(29.0) < 0.01
    assert F.additional_damping(30.0) == 0.0


def test_bad_inputs():
    with pytest.raises(InputError):
        F.phi2(-1.0)
    with pytest.raises(InputError):
        F.phi2(0.03)  # √LΦ − 0.2 < 0
    with pytest.raises(InputError):
        F.frequency_limits_hz(3.0)
    with pytest.raises(StandardDataError):
        F.dynamic_factor(10, 1.44, 0.82, 1.67, 1.0)
    with pytest.raises(InputError):
        F.annex_c_k(math.nan, 10, 5)


def test_acceleration_cutoff():
    # EN 1990 A2.4.4.2.1(4)P: max(30, 1.5 f1, f3); paper bridge f3 = 9 f1 = 44.08 Hz
    assert required_cutoff_hz(4.898, 9 * 4.898) == pytest.approx(44.082, abs=1e-9)
    assert required_cutoff_hz(2.0, 18.0) == 30.0


def test_lm71_midspan_closed_form():
    """Midspan moment of LM71 on 32 m from the triangular influence line η(a) = a/2 (a ≤ L/2),
    written out here independently of bridge.influence_moment; maximum over group positions on a
    1 mm grid. The governing position puts an axle at midspan (axles 14.4…19.2 m): M = 13.7792 MN·m
    (the symmetric position gives only 13.7536 MN·m). Tolerance: exact arithmetic, rel 1e-9."""
    import numpy as np

    from bridgecheck.rules.testing import paper_bridge

    b = paper_bridge()
    L = 32.0

    def eta(a):
        return np.where(a <= L / 2, a / 2, (L - a) / 2) * ((a >= 0) & (a <= L))

    def udl(lo, hi):  # ∫ η over [lo, hi] ∩ [0, L], piecewise-linear → exact with fine trapezoid
        lo, hi = max(lo, 0.0), min(hi, L)
        if hi <= lo:
            return 0.0
        xs = np.unique(np.r_[np.linspace(lo, hi, 3), [L / 2] if lo < L / 2 < hi else []])
        return float(np.trapezoid(eta(xs), xs))

    best = 0.0
    for s0 in np.arange(10.0, 18.0, 0.001):
        axles = s0 + 1.6 * np.arange(4)
        m = 250e3 * float(eta(axles).sum()) + 80e3 * (udl(-1e9, s0 - 0.8) + udl(s0 + 5.6, 1e9))
        best = max(best, m)
    eff = F.load_model_effects(b, 250e3, 4, 1.6, 80e3, 0.8)
    assert best == pytest.approx(13.7792e6, rel=1e-9)
    assert eff["moment_nm"] == pytest.approx(best, rel=1e-9)
    # deflection at the symmetric position (the maximum by symmetry and convexity of the
    # deflection influence line): point loads + UDL by fine numerical integration
    xs = np.linspace(0, 12.8, 20001)
    udl_d = 2 * 80e3 * np.trapezoid(b.influence_deflection(16.0, xs), xs)
    pts = b.static_deflection(16.0, [13.6, 15.2, 16.8, 18.4], [250e3] * 4)
    assert eff["deflection_m"] == pytest.approx(pts + udl_d, rel=1e-6)  # trapezoid error ~1e-9
    assert eff["deflection_m"] * 1e3 == pytest.approx(3.606, abs=5e-3)  # 4.0595 mm / Φ3 1.1258
