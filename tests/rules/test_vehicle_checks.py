"""Vehicle checks on the irregular-track statistics (``bridgecheck.rules.vehicle_checks``).

Every expected number is computed here with numpy from the per-passage maxima given to
:func:`irregular_frame`, not read back from the builder: the demand is the pack's statistic of
those maxima (exact: 1e-12 relative, float round-off only).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.packs.en1990_a2 import PACK as EN1990
from bridgecheck.packs.tb10621 import PACK as TB
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import irregular_frame, make_context, run, vbi_frame

SPEEDS = [200.0, 300.0, 400.0]
#: b_v maxima [m/s²] of 4 samples (rows) at 3 speeds (columns).
BODY = [[0.30, 0.55, 0.70], [0.35, 0.60, 0.95], [0.28, 0.50, 0.66], [0.33, 0.58, 0.81]]
WZ = [[2.0, 2.3, 2.6], [2.1, 2.4, 2.9], [1.9, 2.2, 2.5], [2.05, 2.35, 2.7]]
DPP = [[0.10, 0.20, 0.40], [0.12, 0.25, 0.55], [0.09, 0.18, 0.35], [0.11, 0.22, 0.45]]
NO_LOSS = [[0.0] * 3] * 4


def _ctx(body=BODY, wz=WZ, dpp=DPP, loss=NO_LOSS, track=None, **kw):
    frame = irregular_frame(
        "T",
        SPEEDS,
        {
            "body_acceleration_m_s2": body,
            "sperling": wz,
            "wheel_unloading": dpp,
            "contact_loss": loss,
        },
        track,
    )
    return make_context(
        vbi=vbi_frame("T", SPEEDS, [0.2, 0.3, 0.4], [0.05, 0.1, 0.2]),
        irregular=frame,
        irregular_rail="4 sample(s) of test",
        **kw,
    )


CASES = [
    # (pack, rule, data of the statistic, per-sample maxima, default statistic)
    (EN1990, "en1990-a2:A2.4.4.3.1", "en1990-a2/irregular_track.statistic", BODY, "mean"),
    (
        TB,
        "tb10621:car-body-acceleration",
        "tb10621/irregular_track.comfort_statistic",
        BODY,
        "mean",
    ),
    (TB, "tb10621:sperling", "tb10621/irregular_track.comfort_statistic", WZ, "mean"),
    (TB, "tb10621:wheel-unloading", "tb10621/irregular_track.safety_statistic", DPP, "p95"),
]


def _expected(values, stat):
    a = np.asarray(values)
    per_speed = {
        "mean": a.mean(axis=0),
        "p95": np.percentile(a, 95.0, axis=0),
        "max": a.max(axis=0),
    }[stat]
    j = int(np.argmax(per_speed))
    return float(per_speed[j]), SPEEDS[j]


@pytest.mark.parametrize("pack, rid, key, values, default", CASES)
def test_demand_is_the_packs_statistic_of_the_maxima(pack, rid, key, values, default):
    """The demand equals the statistic named in standards/ (computed here with numpy), the
    result names it, and changing the statistic in the data changes the demand."""
    r = run(pack, rid, _ctx())
    value, speed = _expected(values, default)
    assert r.demand == pytest.approx(value, rel=1e-12)
    assert r.governing["speed_kmh"] == speed and r.governing["statistic"] == default
    assert r.inputs["statistic"] == default and r.inputs["n_samples"] == 4
    assert "over 4 samples" in r.note and "irregular track" in r.note
    assert r.status in (Status.PASS, Status.FAIL)
    seen = {default: r.demand}
    for stat in ("mean", "p95", "max"):
        other = run(pack, rid, _ctx(), overrides={key: stat})
        assert other.demand == pytest.approx(_expected(values, stat)[0], rel=1e-12)
        assert other.inputs["statistic"] == stat
        seen[stat] = other.demand
    assert len(set(seen.values())) == 3  # the three statistics differ on these data


def test_pass_and_fail_follow_the_statistic():
    """b_v: the mean of the maxima at 400 km/h, 0.78 ≤ 1.0 (very good), passes; the same
    maxima × 1.3 (mean 1.014) fail very good and reach good."""
    r = run(EN1990, "en1990-a2:A2.4.4.3.1", _ctx())
    assert r.status is Status.PASS and r.capacity == 1.0
    assert r.demand == pytest.approx(np.mean([0.70, 0.95, 0.66, 0.81]), rel=1e-12)
    high = [[x * 1.3 for x in row] for row in BODY]  # mean at 400 km/h: 1.014 > 1.0
    f = run(EN1990, "en1990-a2:A2.4.4.3.1", _ctx(body=high))
    assert f.status is Status.FAIL and f.demand == pytest.approx(1.3 * 0.78, rel=1e-12)
    assert f.inputs["level_reached"] == "good"


def test_plain_track_and_spread_are_reported():
    track = {"body_acceleration_m_s2": [[x * 0.9 for x in row] for row in BODY]}
    r = run(TB, "tb10621:car-body-acceleration", _ctx(track=track))
    assert r.inputs["plain_track"] == pytest.approx(0.9 * 0.78, rel=1e-12)
    col = np.array(BODY)[:, 2]
    assert r.inputs["cov"] == pytest.approx(col.std(ddof=1) / col.mean(), rel=1e-12)
    assert r.inputs["p95"] == pytest.approx(np.percentile(col, 95.0), rel=1e-12)


def test_contact_loss_fails_with_its_speed():
    loss = [[0.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
    dpp = [[0.1, 0.2, 0.4], [0.12, 1.05, 1.2], [0.09, 0.18, 1.01], [0.11, 0.22, 0.45]]
    r = run(TB, "tb10621:wheel-unloading", _ctx(dpp=dpp, loss=loss))
    assert r.status is Status.FAIL
    assert r.governing["speed_kmh"] == 300.0  # the first speed with a loss
    assert r.inputs["contact_loss_speeds_kmh"] == [300.0, 400.0]
    assert r.inputs["samples_with_loss_at_first_speed"] == pytest.approx(0.25)
    assert r.demand == pytest.approx(1.05) and "contact lost" in r.note
    assert "not on plain track" in r.note
    # the same ΔP/P maxima without the flag: no contact-loss FAIL, the statistic governs
    ok = run(TB, "tb10621:wheel-unloading", _ctx(dpp=dpp))
    assert "contact lost" not in ok.note


def test_contact_loss_on_plain_track_is_named():
    loss = [[0.0, 0.0, 1.0]] * 4
    r = run(TB, "tb10621:wheel-unloading", _ctx(loss=loss, track={"contact_loss": loss}))
    assert r.status is Status.FAIL and "on plain track at 400 km/h as well" in r.note


@pytest.mark.parametrize(
    "pack, rid", [(EN1990, "en1990-a2:A2.4.4.3.1"), (TB, "tb10621:car-body-acceleration")]
)
def test_smooth_track_only_warns_never_passes(pack, rid):
    ctx = make_context(vbi=vbi_frame("T", SPEEDS, [0.2, 0.3, 0.4], [0.05, 0.1, 0.2]))
    r = run(pack, rid, ctx)
    assert r.status is Status.WARN and r.demand == 0.4
    assert r.note.startswith("smooth track: lower bound") and "[irregularity]" in r.note
    over = make_context(vbi=vbi_frame("T", SPEEDS, [0.2, 0.3, 1.6]))
    assert run(pack, rid, over).status is Status.FAIL  # a lower bound over the limit fails


def test_smooth_track_wheel_unloading_warns():
    ctx = make_context(vbi=vbi_frame("T", SPEEDS, [0.2, 0.3, 0.4], [0.05, 0.1, 0.2]))
    r = run(TB, "tb10621:wheel-unloading", ctx)
    assert r.status is Status.WARN and r.demand == 0.2


def test_sperling_smooth_warns_without_demand_and_grades():
    ctx = make_context(vbi=vbi_frame("T", SPEEDS, [0.2, 0.3, 0.4]))
    r = run(TB, "tb10621:sperling", ctx)
    assert r.status is Status.WARN and r.demand is None and r.capacity == 3.0
    assert "no Sperling" in r.note
    assert run(TB, "tb10621:sperling", make_context()).status is Status.NOT_APPLICABLE
    g = run(TB, "tb10621:sperling", _ctx())  # mean at 400 km/h: 2.675 → good (≤ 2.75)
    assert g.demand == pytest.approx(2.675, rel=1e-12) and g.status is Status.PASS
    assert g.inputs["grade_reached"] == "good" and g.unverified
    strict = run(TB, "tb10621:sperling", _ctx(extra={"sperling_grade": "excellent"}))
    assert strict.status is Status.FAIL and strict.capacity == 2.5
    bad = run(TB, "tb10621:sperling", _ctx(extra={"sperling_grade": "superb"}))
    assert bad.status is Status.ERROR and "sperling_grade" in bad.note


def test_unknown_statistic_in_the_data_is_an_error():
    r = run(
        EN1990,
        "en1990-a2:A2.4.4.3.1",
        _ctx(),
        overrides={"en1990-a2/irregular_track.statistic": "median"},
    )
    assert r.status is Status.ERROR and "mean, p95, max" in r.note


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.lists(st.floats(0.01, 3.0), min_size=3, max_size=3), min_size=2, max_size=8),
    st.sampled_from(["mean", "p95", "max"]),
)
def test_demand_is_within_the_samples_and_monotone_in_the_statistic(values, stat):
    """For any maxima: min ≤ demand ≤ max over the samples at the governing speed, and
    mean ≤ max, p95 ≤ max (the statistics are ordered)."""
    ctx = _ctx(body=values, loss=[[0.0] * 3] * len(values), wz=values, dpp=values)
    key = "en1990-a2/irregular_track.statistic"
    r = run(EN1990, "en1990-a2:A2.4.4.3.1", ctx, overrides={key: stat})
    a = np.asarray(values)
    j = SPEEDS.index(r.governing["speed_kmh"])
    assert a[:, j].min() - 1e-12 <= r.demand <= a[:, j].max() + 1e-12
    top = run(EN1990, "en1990-a2:A2.4.4.3.1", ctx, overrides={key: "max"})
    assert r.demand <= top.demand + 1e-12
    assert top.demand == pytest.approx(float(a.max()), rel=1e-12)
