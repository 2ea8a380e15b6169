"""EN 1990 Annex A2 pack: worked example, exactly at the limit, n/a, bad data per rule."""

import pandas as pd
import pytest

from bridgecheck.packs.en1990_a2 import PACK
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import design_frame, make_context, paper_bridge, run

ACC = "en1990-a2:A2.4.4.2.1"
DEF = "en1990-a2:A2.4.4.2.3"
COM = "en1990-a2:A2.4.4.3.1"


def _vbi(body):
    return pd.DataFrame(
        {
            "train": "T",
            "speed_kmh": [400.0 + i for i in range(len(body))],
            "daf": 2.0,
            "max_acceleration_ms2": 1.0,
            "max_body_acceleration_ms2": body,
            "max_wheel_unloading": 0.1,
        }
    )


def test_deck_acceleration_worked_limit_ballastless_na():
    r = run(PACK, ACC, make_context(design=design_frame("T", [300, 460], [1.2, 2.0], [0.7, 1.75])))
    assert r.status is Status.PASS and r.demand == 1.75 and r.capacity == 3.5
    assert r.utilisation == pytest.approx(0.5) and r.governing["speed_kmh"] == 460
    at = run(PACK, ACC, make_context(design=design_frame("T", [460], [2.0], [3.5])))
    assert at.status is Status.PASS and at.utilisation == 1.0  # exactly at the limit
    over = run(PACK, ACC, make_context(design=design_frame("T", [460], [2.0], [3.5000001])))
    assert over.status is Status.FAIL
    bl = run(
        PACK,
        ACC,
        make_context(
            bridge=paper_bridge(track="ballastless"), design=design_frame("T", [460], [2.0], [4.0])
        ),
    )
    assert bl.status is Status.PASS and bl.capacity == 5.0
    assert run(PACK, ACC, make_context()).status is Status.NOT_APPLICABLE


def test_deck_acceleration_cutoff_too_low_warns_and_bad_data():
    # required: max(30, 1.5·4.898, 9·4.898 = 44.08) Hz; computed with 30 Hz → WARN
    r = run(
        PACK,
        ACC,
        make_context(design=design_frame("T", [460], [2.0], [1.0]), acceleration_cutoff_hz=30.0),
    )
    assert r.status is Status.WARN and r.inputs["required_cutoff_hz"] == pytest.approx(9 * 4.898)
    bad = run(
        PACK,
        ACC,
        make_context(design=design_frame("T", [460], [2.0], [1.0])),
        overrides={"en1990-a2/deck_acceleration.ballasted": 0.0},
    )
    assert bad.status is Status.ERROR


def test_deflection_worked_limit_bad():
    ctx = make_context()
    r = run(PACK, DEF, ctx)
    d_lm = F.load_model_effects(ctx.bridge, 250e3, 4, 1.6, 80e3, 0.8)["deflection_m"]
    # midspan LM71: 5qL⁴/384EI for full UDL would be 5·80e3·32⁴/(384·3.938e11) = 2.77 mm (sanity)
    assert r.demand == pytest.approx(F.phi3(32) * d_lm * 1e3, rel=1e-12)
    assert r.capacity == pytest.approx(32 / 600 * 1e3) and r.status is Status.PASS
    at = run(PACK, DEF, ctx, overrides={"en1990-a2/deflection.span_ratio": 32e3 / r.demand})
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    bad = run(PACK, DEF, ctx, overrides={"en1990-a2/deflection.span_ratio": 0.0})
    assert bad.status is Status.ERROR and "ZeroDivisionError" in bad.note


def test_deflection_lm71_udl_sanity():
    # full-span UDL only (no axles) must equal 5qL⁴/(384EI) exactly
    b = paper_bridge()
    eff = F.load_model_effects(b, 0.0, 1, 0.0, 80e3, 0.0)  # UDL on both sides of a dummy axle
    assert eff["deflection_m"] == pytest.approx(5 * 80e3 * 32**4 / (384 * b.ei_nm2), rel=1e-9)


def test_comfort_worked_limit_level_na_bad():
    """Smooth-track VBI only: within the limit is a lower bound, so WARN (never PASS); over the
    limit stays FAIL."""
    r = run(PACK, COM, make_context(vbi=_vbi([0.2, 0.45])))
    assert r.status is Status.WARN and r.demand == 0.45 and r.capacity == 1.0
    assert r.note.startswith("smooth track: lower bound")
    assert r.inputs["level_reached"] == "very_good"
    at = run(PACK, COM, make_context(vbi=_vbi([1.0])))
    assert at.status is Status.WARN and at.utilisation == 1.0
    good = run(PACK, COM, make_context(vbi=_vbi([1.2])))
    assert good.status is Status.FAIL and good.inputs["level_reached"] == "good"
    ok = run(PACK, COM, make_context(vbi=_vbi([1.2]), extra={"comfort_level": "good"}))
    assert ok.status is Status.WARN and ok.capacity == 1.3
    na = run(PACK, COM, make_context())
    assert na.status is Status.NOT_APPLICABLE and "VBI" in na.note
    bad = run(PACK, COM, make_context(vbi=_vbi([0.3]), extra={"comfort_level": "superb"}))
    assert bad.status is Status.ERROR and "comfort_level" in bad.note
