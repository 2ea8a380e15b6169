"""Tests of the example pack with bridgecheck's harness (bridgecheck.rules.testing): no solver
runs, hand-built sweep results. Each rule: a worked example against a closed form, exactly at the
limit passes and just above fails, n/a without its inputs, bad data is an ERROR, and the National
Annex overlay changes the limit."""

import pytest
from bridgecheck_example_pack import PACK

from bridgecheck.model.train import Train
from bridgecheck.rules import Status, quantities
from bridgecheck.rules.testing import (
    design_frame,
    make_context,
    pack_data,
    paper_bridge,
    run,
    run_at_limit,
    with_overlay,
)

ACC = "example-code:5.1"
DEFL = "example-code:5.2"
BALLASTED = "example-code/deck_acceleration.ballasted"


def _acc_context(peak: float = 2.4, **kw):
    return make_context(design=design_frame("T", [300.0, 350.0], [1.2, 1.5], [1.0, peak]), **kw)


def test_deck_acceleration_worked_example():
    r = run(PACK, ACC, _acc_context())
    assert r.status is Status.PASS and r.demand == 2.4 and r.capacity == 3.0
    assert r.utilisation == pytest.approx(0.8, rel=1e-12)
    assert r.governing["speed_kmh"] == 350.0 and r.quantity == quantities.DECK_ACCELERATION
    ballastless = run(PACK, ACC, _acc_context(bridge=paper_bridge(track="ballastless")))
    assert ballastless.capacity == 4.5


def test_deck_acceleration_at_the_limit_passes_just_above_fails():
    at = run_at_limit(PACK, ACC, _acc_context(), BALLASTED)
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    over = run(PACK, ACC, _acc_context(peak=3.0 * (1 + 1e-9)))
    assert over.status is Status.FAIL


def test_deck_acceleration_na_and_bad_data():
    assert run(PACK, ACC, make_context()).status is Status.NOT_APPLICABLE  # no sweep results
    bad = run(PACK, ACC, _acc_context(), overrides={BALLASTED: 0.0})
    assert bad.status is Status.ERROR and "example-code" in bad.note


def test_national_annex_changes_the_limit():
    # the overlay file shipped with the pack (standards/example-code/na/xx.toml) ...
    xx = run(PACK, ACC, _acc_context(), data=pack_data(PACK, national_annex="XX"))
    assert xx.capacity == 2.5 and xx.status is Status.PASS
    # ... or one written in the test
    overlay = {
        "document": {"base": "example-code", "national_annex": "YY", "schema": 1},
        "deck_acceleration": {"ballasted": {"value": 2.0, "unit": "m/s2", "confidence": "H"}},
    }
    yy = run(PACK, ACC, _acc_context(), data=with_overlay(pack_data(PACK), overlay))
    assert yy.capacity == 2.0 and yy.status is Status.FAIL


def test_static_deflection_against_the_closed_form():
    # one axle P on a simple span: the midspan deflection peaks with the axle at midspan,
    # P·L³/(48·EI) (exact statics; the rule must find that position)
    bridge = paper_bridge()
    axle = Train.from_axles("P", [0.0], 200e3)
    r = run(PACK, DEFL, make_context(bridge=bridge, trains=(axle,)))
    expected_mm = 200e3 * bridge.span_m**3 / (48 * bridge.ei_nm2) * 1e3
    assert r.demand == pytest.approx(expected_mm, rel=1e-9)
    assert r.capacity == pytest.approx(32.0, rel=1e-12)  # L/1000 = 32 mm
    assert r.status is Status.PASS and r.governing["train"] == "P"
    assert r.unverified and r.confidence == "L"  # the span ratio is tagged L in the data file


def test_static_deflection_at_the_limit_and_bad_data():
    ctx = make_context(trains=(Train.from_axles("P", [0.0], 200e3),))
    at = run_at_limit(PACK, DEFL, ctx, "example-code/deflection.span_ratio")
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    bad = run(PACK, DEFL, ctx, overrides={"example-code/deflection.span_ratio": 0.0})
    assert bad.status is Status.ERROR and "ZeroDivisionError" in bad.note
