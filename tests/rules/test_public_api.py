"""The pack-author API: what bridgecheck.rules exports, the generic check builders and the harness
helpers (envelope_limit_check, vbi_frame, with_overlay, run_at_limit, to_unit)."""

import math

import pytest

import bridgecheck.rules as R
from bridgecheck.errors import StandardDataError
from bridgecheck.packs.en1990_a2 import PACK as EN1990
from bridgecheck.rules import ClauseRef, RulePack, Status, quantities, rule
from bridgecheck.rules.checks import envelope_limit_check, frequency_band_check
from bridgecheck.rules.data import apply_overlay_data, to_unit
from bridgecheck.rules.testing import (
    design_frame,
    make_context,
    pack_data,
    paper_bridge,
    run,
    run_at_limit,
    vbi_frame,
    with_overlay,
)

ACC = "en1990-a2:A2.4.4.2.1"
DEF = "en1990-a2:A2.4.4.2.3"
BALLASTED = "en1990-a2/deck_acceleration.ballasted"


def test_everything_a_pack_author_needs_is_exported():
    for name in (
        "rule",
        "Rule",
        "RulePack",
        "API_VERSION",
        "CheckContext",
        "Params",
        "CheckResult",
        "ClauseRef",
        "Status",
        "to_unit",
        "quantities",
        "checks",
        "deck_acceleration_check",
        "frequency_band_check",
        "vbi_maximum_check",
        "envelope_limit_check",
        "builtin_value",
    ):
        assert name in R.__all__ and hasattr(R, name), name
    for name in R.__all__:
        obj = getattr(R, name)
        if callable(obj) or isinstance(obj, type(R)):
            assert obj.__doc__ and obj.__doc__ is not type(obj).__doc__, f"{name}: no docstring"


# a tiny pack built only from the public API: the envelope of the design DAF against a limit
@rule(
    id="t:daf",
    clause=ClauseRef("Test", "1", "1"),
    title="Design DAF",
    data=("en1990-a2/deck_acceleration.ballasted",),  # any document value serves as a limit
    quantity=quantities.DAF,
)
def daf_limit(ctx, p):
    return envelope_limit_check(
        ctx, p, column="daf", limit_key="deck_acceleration.ballasted", unit="-"
    )


PACK = RulePack(name="t", title="test", rules=(daf_limit,), data_files=dict(EN1990.data_files))


def test_envelope_limit_check_worked_limit_na():
    ctx = make_context(design=design_frame("T", [300.0, 350.0], [1.2, 2.8], [0.1, 0.1]))
    r = run(PACK, "t:daf", ctx)
    assert r.status is Status.PASS and r.demand == 2.8 and r.capacity == 3.5
    assert r.governing == {
        "train": "T",
        "speed_kmh": 350.0,
        "daf_source": "corrected_moving_load",
        "acceleration_source": "corrected_moving_load",
    }
    assert r.quantity == quantities.DAF  # copied by the engine
    at = run(PACK, "t:daf", ctx, overrides={BALLASTED: 2.8})
    assert at.status is Status.PASS and at.utilisation == 1.0
    assert run(PACK, "t:daf", ctx, overrides={BALLASTED: 2.79}).status is Status.FAIL
    assert run(PACK, "t:daf", make_context()).status is Status.NOT_APPLICABLE


def test_frequency_band_check_minimum_only():
    @rule(id="t:n0", clause=ClauseRef("Test"), title="n0 minimum")
    def n0_min(ctx, p):
        return frequency_band_check(ctx, p, 5.0, math.inf, "needs a dynamic analysis")

    pack = RulePack(name="t", title="t", rules=(n0_min,))
    low = run(pack, "t:n0", make_context(), data=pack_data(EN1990))  # n0 = 4.898 Hz < 5
    assert low.status is Status.WARN and "needs a dynamic analysis" in low.note
    ok = run(
        pack,
        "t:n0",
        make_context(bridge=paper_bridge(first_frequency_hz=5.0)),
        data=pack_data(EN1990),
    )
    assert ok.status is Status.PASS and ok.utilisation == pytest.approx(1.0)  # at the limit
    assert "upper_hz" not in ok.inputs


def test_run_at_limit_for_a_limit_and_for_a_span_ratio():
    ctx = make_context(design=design_frame("T", [460.0], [2.0], [1.7]))
    at = run_at_limit(EN1990, ACC, ctx, BALLASTED)
    assert at.status is Status.PASS and at.utilisation == pytest.approx(1.0, abs=1e-12)
    assert at.capacity == pytest.approx(1.7, rel=1e-12)
    # capacity = L/n depends inversely on the span ratio: the secant still lands on it
    d = run_at_limit(EN1990, DEF, make_context(), "en1990-a2/deflection.span_ratio")
    assert d.status is Status.PASS and d.utilisation == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError, match="no demand"):
        run_at_limit(EN1990, ACC, make_context(), BALLASTED)  # n/a: nothing to put at the limit


def test_with_overlay_changes_only_overridable_values():
    data = pack_data(EN1990)
    overlay = {
        "document": {"base": "en1990-a2", "national_annex": "ZZ", "schema": 1},
        "deck_acceleration": {"ballasted": {"value": 3.0, "unit": "m/s2", "confidence": "H"}},
    }
    zz = with_overlay(data, overlay)
    v = zz.get(BALLASTED)
    assert v.si == 3.0 and "ZZ" in v.overridden_by
    ctx = make_context(design=design_frame("T", [460.0], [2.0], [3.2]))
    assert run(EN1990, ACC, ctx).status is Status.PASS
    assert run(EN1990, ACC, ctx, data=zz).status is Status.FAIL  # the annex's limit applies
    bad = {**overlay, "deflection": {"span_ratio": {"value": 500.0, "unit": "-"}}}
    with pytest.raises(StandardDataError, match="may not be changed by a National Annex"):
        with_overlay(data, bad)
    with pytest.raises(StandardDataError, match="not a loaded document"):
        with_overlay(data, {"document": {"base": "nope", "schema": 1}})
    with pytest.raises(StandardDataError, match="schema"):
        apply_overlay_data(data.documents["en1990-a2"], {"document": {"base": "en1990-a2"}})


def test_vbi_frame_feeds_vbi_rules():
    r = run(
        EN1990, "en1990-a2:A2.4.4.3.1", make_context(vbi=vbi_frame("T", [300.0, 320.0], [0.4, 0.9]))
    )
    # a smooth-track VBI is a lower bound of the vehicle response: WARN, never PASS
    assert r.status is Status.WARN and r.demand == 0.9 and r.governing["speed_kmh"] == 320.0
    assert r.quantity == quantities.CAR_BODY_ACCELERATION


def test_to_unit_is_the_inverse_of_the_data_loader():
    assert to_unit(0.0036, "mm") == pytest.approx(3.6, rel=1e-15)
    assert to_unit(250e3, "kN") == pytest.approx(250.0, rel=1e-15)
    assert to_unit(100 / 3.6, "km/h") == pytest.approx(100.0, rel=1e-15)
    assert to_unit(0.012, "%") == pytest.approx(1.2, rel=1e-15)
    with pytest.raises(StandardDataError, match="unknown unit"):
        to_unit(1.0, "furlong")


def test_run_names_an_unknown_rule():
    with pytest.raises(KeyError, match="has no rule"):
        run(EN1990, "en1990-a2:nope", make_context())
