"""EN 1991-2 pack: every rule with a worked example, exactly at the limit, n/a and bad data.
Expected numbers come from the closed forms of [EN1991-2] (vectors computed independently from
the formulas), not from the rule code."""

import math

import pytest

from bridgecheck.packs.en1991_2 import PACK
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import design_frame, make_context, paper_bridge, run, simple_train

UP32 = 94.76 * 32**-0.748  # 7.092 Hz
LO32 = 23.58 * 32**-0.592  # 3.030 Hz


# ---------------------------------------------------------------- Figure 6.10
def test_fig610_worked_example():
    r = run(PACK, "en1991-2:6.4.4-fig6.10", make_context())
    assert r.status is Status.PASS and r.demand == pytest.approx(4.898)
    assert r.capacity == pytest.approx(UP32, rel=1e-12)  # upper limit binds
    assert r.utilisation == pytest.approx(4.898 / UP32, rel=1e-12)
    assert r.confidence == "M" and not r.unverified and r.pack == "en1991-2"


def test_fig610_exactly_at_limits_and_outside():
    at_up = run(
        PACK, "en1991-2:6.4.4-fig6.10", make_context(bridge=paper_bridge(first_frequency_hz=UP32))
    )
    at_lo = run(
        PACK, "en1991-2:6.4.4-fig6.10", make_context(bridge=paper_bridge(first_frequency_hz=LO32))
    )
    assert at_up.status is Status.PASS and at_up.utilisation == pytest.approx(1.0, abs=1e-12)
    assert at_lo.status is Status.PASS and at_lo.utilisation == pytest.approx(1.0, abs=1e-12)
    hi = run(
        PACK, "en1991-2:6.4.4-fig6.10", make_context(bridge=paper_bridge(first_frequency_hz=8.0))
    )
    assert hi.status is Status.WARN and "dynamic analysis is required" in hi.note


def test_fig610_not_applicable_and_bad_data():
    na = run(
        PACK,
        "en1991-2:6.4.4-fig6.10",
        make_context(bridge=paper_bridge(span_m=3.0, I_m4=0.1, first_frequency_hz=30.0)),
    )
    assert na.status is Status.NOT_APPLICABLE and "outside" in na.note
    bad = run(
        PACK,
        "en1991-2:6.4.4-fig6.10",
        make_context(),
        overrides={"en1991-2/frequency_limits.upper_coefficient": -1.0},
    )
    assert bad.status is Status.ERROR and "en1991-2" in bad.note


# ---------------------------------------------------------------- Figure 6.9
def test_fig69_paper_case_is_undecidable():
    r = run(PACK, "en1991-2:6.4.4-fig6.9", make_context())
    assert r.status is Status.NOT_APPLICABLE and "nT" in r.note and "Annex F" in r.note
    assert r.unverified  # the L ≥ 40 m branch value is tagged L
    assert r.sub_results[0].rule_id == "en1991-2:6.4.4-fig6.9"


@pytest.mark.parametrize(
    "v, f1, span, required",
    [
        (160.0, 4.898, 32.0, False),  # V ≤ 200, within limits → not required
        (160.0, 8.0, 32.0, True),  # V ≤ 200, above upper limit → required
        (350.0, 8.0, 32.0, True),  # V > 200, L < 40, outside → required
        (350.0, 3.0, 45.0, False),  # V > 200, L ≥ 40, within (2.39…5.38 Hz) → not required
    ],
)
def test_fig69_branches(v, f1, span, required):
    ctx = make_context(
        bridge=paper_bridge(span_m=span, first_frequency_hz=f1), max_line_speed_kmh=v
    )
    r = run(PACK, "en1991-2:6.4.4-fig6.9", ctx)
    assert r.status is Status.PASS
    assert r.inputs["dynamic_analysis_required"] is required


def test_fig69_exactly_at_speed_threshold_takes_low_branch():
    r = run(PACK, "en1991-2:6.4.4-fig6.9", make_context(max_line_speed_kmh=200.0))
    assert r.status is Status.PASS and r.inputs["dynamic_analysis_required"] is False


def test_fig69_na_outside_span_range():
    r = run(
        PACK,
        "en1991-2:6.4.4-fig6.9",
        make_context(bridge=paper_bridge(span_m=120.0, I_m4=400.0, first_frequency_hz=1.0)),
    )
    assert r.status is Status.NOT_APPLICABLE


# ---------------------------------------------------------------- Φ
def test_phi_worked_and_careful():
    r = run(PACK, "en1991-2:6.4.5.2", make_context())
    assert r.status is Status.PASS and r.demand == pytest.approx(1.1258, abs=5e-5)  # §7 Φ3(32)
    c = run(PACK, "en1991-2:6.4.5.2", make_context(track_maintenance="careful"))
    assert c.demand == pytest.approx(1.0839, abs=5e-5)  # §7 Φ2(32)


def test_phi_at_cap_and_bad_data():
    short = make_context(bridge=paper_bridge(span_m=3.0, I_m4=0.05, first_frequency_hz=20.0))
    assert run(PACK, "en1991-2:6.4.5.2", short).demand == 2.0  # Φ3 cap exactly
    bad = run(
        PACK,
        "en1991-2:6.4.5.2",
        make_context(),
        overrides={"en1991-2/dynamic_factor.phi3_min": 3.0},
    )
    assert bad.status is Status.ERROR and "lower" in bad.note


# ---------------------------------------------------------------- speeds
def test_speeds_worked_at_limit_fail_and_na():
    r = run(PACK, "en1991-2:6.4.6.2", make_context())
    assert r.status is Status.PASS and r.demand == pytest.approx(420.0) and r.capacity == 500.0
    at = run(
        PACK, "en1991-2:6.4.6.2", make_context(speeds_kmh=tuple(float(s) for s in range(140, 421)))
    )
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0)
    short = run(PACK, "en1991-2:6.4.6.2", make_context(speeds_kmh=(150.0, 400.0)))
    assert short.status is Status.FAIL
    assert short.sub_results[0].status is Status.FAIL  # starts above 144 km/h
    na = run(PACK, "en1991-2:6.4.6.2", make_context(speeds_kmh=()))
    assert na.status is Status.NOT_APPLICABLE


# ---------------------------------------------------------------- damping
def test_damping_worked_paper_bridge_uses_too_much():
    r = run(PACK, "en1991-2:6.4.6.3.1", make_context(bridge_type="prestressed_concrete"))
    # Table 6.6: prestressed, L ≥ 20 m → 1.0 %; Δζ = 0 for L ≥ 30 m; the paper uses 2 %
    assert (
        r.status is Status.FAIL
        and r.capacity == pytest.approx(0.01)
        and r.utilisation == pytest.approx(2.0)
    )
    assert "unconservative" in r.note


def test_damping_at_limit_short_span_and_na_and_bad():
    at = run(
        PACK,
        "en1991-2:6.4.6.3.1",
        make_context(bridge=paper_bridge(damping_ratio=0.01), bridge_type="prestressed_concrete"),
    )
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    b10 = paper_bridge(span_m=10.0, I_m4=0.5, first_frequency_hz=10.0, damping_ratio=0.02)
    r10 = run(
        PACK, "en1991-2:6.4.6.3.1", make_context(bridge=b10, bridge_type="prestressed_concrete")
    )
    # §7: ζ(10) = 1.700 %, Δζ(10) = 0.329 % → 2.029 % ≥ 2 %
    assert r10.status is Status.PASS and 100 * r10.capacity == pytest.approx(2.029, abs=5e-4)
    assert r10.confidence == "M"  # Δζ coefficients are M
    na = run(PACK, "en1991-2:6.4.6.3.1", make_context())
    assert na.status is Status.NOT_APPLICABLE and "bridge.type" in na.note
    bad = run(
        PACK,
        "en1991-2:6.4.6.3.1",
        make_context(bridge=b10, bridge_type="steel"),
        overrides={"en1991-2/additional_damping.b3": -1.0},
    )
    assert bad.status is Status.ERROR and "denominator" in bad.note


# ---------------------------------------------------------------- Annex C
def _annex_c_expected(train, bridge, v_kmh=350.0):
    k = v_kmh / 3.6 / (2 * 32.0 * 4.898)
    phi1 = k / (1 - k + k**4)
    phi2 = (1 / 100) * (
        56 * math.exp(-((32 / 10) ** 2)) + 50 * (32 * 4.898 / 80 - 1) * math.exp(-((32 / 20) ** 2))
    )
    m_rt = bridge.max_static_moment(train)[0]
    lm = F.load_model_effects(bridge, 250e3, 4, 1.6, 80e3, 0.8)["moment_nm"]
    return (1 + phi1 + phi2) * m_rt / 1e3, F.phi3(32.0) * lm / 1e3, k


def test_annex_c_worked_example():
    ctx = make_context()
    r = run(PACK, "en1991-2:annexC", ctx)
    d, c, k = _annex_c_expected(ctx.trains[0], ctx.bridge)
    assert r.inputs["K"] == pytest.approx(k, rel=1e-12) and k == pytest.approx(0.3101, abs=5e-5)
    assert r.demand == pytest.approx(d, rel=1e-9) and r.capacity == pytest.approx(c, rel=1e-9)
    assert r.status is Status.PASS


def test_annex_c_at_limit_na_bad():
    ctx = make_context()
    d, c, _ = _annex_c_expected(ctx.trains[0], ctx.bridge)
    at = run(PACK, "en1991-2:annexC", ctx, overrides={"en1991-2/lm71.alpha": d / c})
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-9)
    hslm = make_context(trains=(simple_train("HSLM-X", kind="hslm-a"),))
    assert run(PACK, "en1991-2:annexC", hslm).status is Status.NOT_APPLICABLE
    bad = run(PACK, "en1991-2:annexC", ctx, overrides={"en1991-2/lm71.alpha": 0.0})
    assert bad.status is Status.ERROR


# ---------------------------------------------------------------- Eq. 6.15
def test_eq615_worked_at_limit_warn_na():
    ctx = make_context(design=design_frame("T", [300.0, 460.0], [1.2, 2.0], [0.5, 1.5]))
    r = run(PACK, "en1991-2:6.4.6.5-eq6.15", ctx)
    phi2 = (1 / 100) * (
        56 * math.exp(-((32 / 10) ** 2)) + 50 * (32 * 4.898 / 80 - 1) * math.exp(-((32 / 20) ** 2))
    )
    m_t = ctx.bridge.max_static_moment(ctx.trains[0])[0]
    expect = (1 + 1.0 + 1.0 * phi2) * m_t / 1e3  # φ′dyn = 2.0 − 1; standard: full φ″
    assert r.demand == pytest.approx(expect, rel=1e-9)
    assert r.governing["speed_kmh"] == 460.0 and r.status is Status.PASS
    assert r.unverified  # standard_phi2_share is tagged L
    careful = run(
        PACK,
        "en1991-2:6.4.6.5-eq6.15",
        make_context(design=ctx.design, track_maintenance="careful"),
    )
    assert careful.inputs["phi2_share"] == 0.5 and not careful.unverified
    lm = F.load_model_effects(ctx.bridge, 250e3, 4, 1.6, 80e3, 0.8)["moment_nm"] * F.phi3(32) / 1e3
    at = run(PACK, "en1991-2:6.4.6.5-eq6.15", ctx, overrides={"en1991-2/lm71.alpha": expect / lm})
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-9)
    big = make_context(design=design_frame("T", [460.0], [8.0], [1.0]))
    w = run(PACK, "en1991-2:6.4.6.5-eq6.15", big)
    assert w.status is Status.WARN and "design for the dynamic effect" in w.note
    assert run(PACK, "en1991-2:6.4.6.5-eq6.15", make_context()).status is Status.NOT_APPLICABLE
    bad = run(PACK, "en1991-2:6.4.6.5-eq6.15", ctx, overrides={"en1991-2/lm71.axle_count": 0})
    assert bad.status is Status.ERROR
