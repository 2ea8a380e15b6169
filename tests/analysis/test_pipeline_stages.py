"""The stages of check(): their results, the cut-off taken from the loaded data, limits by
quantity for any pack (never by rule id or title words)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import bridgecheck
from bridgecheck.analysis import pipeline
from bridgecheck.model.project import project_from_mapping
from bridgecheck.reporting import build_context
from bridgecheck.rules import RulePack, registry_from_packs, rule
from bridgecheck.rules.quantities import DECK_ACCELERATION
from bridgecheck.rules.results import CheckResult, ClauseRef
from bridgecheck.rules.testing import with_value

BRIDGE = {
    "span_m": 32.0,
    "E_Pa": 3.55e10,
    "I_m4": 11.092,
    "first_frequency_hz": 4.898,
    "damping_ratio": 0.02,
    "track": "ballasted",
}
F1 = 4.898
V1_CRH3 = 3.6 * F1 * 26.3  # paper Table 3: 463.74 km/h


def _project(trains=({"name": "CRH3", "cars": 8},), standards=("EN1990-A2",), **analysis):
    a = {
        "speeds_kmh": {"from": 400, "to": 480, "step": 20},
        "max_line_speed_kmh": 350,
        "model": "moving_load",
        "standards": list(standards),
        **analysis,
    }
    return project_from_mapping(
        {"bridge": BRIDGE, "trains": list(trains), "analysis": a, "solver": {"serial": True}}
    )


def test_prepare_makes_the_cutoff_explicit_for_solvers_and_rules():
    p = _project()
    setup = pipeline.prepare(p)
    # max(30 Hz, 1.5·f1, f3 = 9·f1 = 44.082 Hz) from the EN 1990 A2 data loaded for the check
    assert setup.acceleration_cutoff_hz == pytest.approx(9 * F1, rel=1e-12)
    assert setup.solver.acceleration_cutoff_hz == setup.acceleration_cutoff_hz
    assert p.solver.acceleration_cutoff_hz is None  # the project itself is not changed
    assert [lp.pack.name for lp in setup.packs] == ["en1990-a2"]
    assert setup.corrected.factor_in_band == 1.10 and setup.cross.band_high == 1.20
    with pytest.raises(dataclasses.FrozenInstanceError):
        setup.acceleration_cutoff_hz = 1.0  # type: ignore[misc]  # stage results are frozen


def test_plan_names_every_train_that_cannot_be_cross_checked():
    p = _project(
        trains=({"name": "CRH3", "cars": 8}, {"name": "HSLM-A1"}),
        model="corrected_moving_load",
        cross_check="vbi",
    )
    plan = pipeline.plan_sweeps(p, pipeline.prepare(p))
    assert plan.sweep_model == "moving_load" and plan.cross_check and plan.corrected
    assert plan.range_kmh == (400.0, 480.0)
    assert [n for n, _ in plan.not_checked] == ["HSLM-A1"]
    assert "no vehicle data" in plan.not_checked[0][1]
    vbi = plan.vbi_speeds_kmh["CRH3"]
    # band 0.80–1.20 × V_res,1 clipped to the checked range; V_res,1 itself is a VBI speed
    assert vbi.min() >= 0.8 * V1_CRH3 - 1e-9 and vbi.max() <= 480.0
    assert np.isclose(vbi, V1_CRH3, rtol=0, atol=1e-6).any()
    merged = plan.speeds_for("CRH3")
    assert set(np.round(plan.grid_kmh, 6)) <= set(merged) and set(np.round(vbi, 6)) <= set(merged)
    np.testing.assert_array_equal(plan.speeds_for("HSLM-A1"), plan.grid_kmh)


def test_a_vbi_analysis_is_not_cross_checked():
    p = _project(model="vbi", cross_check="vbi")
    plan = pipeline.plan_sweeps(p, pipeline.prepare(p))
    assert not plan.cross_check and plan.sweep_model == "vbi" and not plan.vbi_speeds_kmh


def test_cutoff_from_the_loaded_data_reaches_the_results(monkeypatch):
    """A cut-off floor of 200 Hz keeps modes 1–6 (f6 = 36·f1 = 176 Hz) for deck acceleration
    instead of 1–3: the moving-load acceleration, the recorded setting and the rule context all
    change together (the data is the one the check loaded, so a National Annex would count)."""
    base = bridgecheck.check(_project())
    real = pipeline.load_data

    def high_floor(*a, **k):
        return with_value(real(*a, **k), "en1990-a2/deck_acceleration.cutoff_min", 200.0)

    monkeypatch.setattr(pipeline, "load_data", high_floor)
    rep = bridgecheck.check(_project())
    assert base.settings["acceleration_cutoff_hz"] == pytest.approx(9 * F1, rel=1e-12)
    assert rep.settings["acceleration_cutoff_hz"] == 200.0
    acc = rep.sweeps["max_acceleration_ms2"].to_numpy()
    acc0 = base.sweeps["max_acceleration_ms2"].to_numpy()
    assert not np.allclose(acc, acc0, rtol=1e-6)  # more modes in the acceleration
    np.testing.assert_allclose(rep.sweeps["daf"], base.sweeps["daf"], rtol=1e-12)  # not the DAF
    deck = next(r for r in rep.results if r.rule_id == "en1990-a2:A2.4.4.2.1")
    assert deck.inputs["acceleration_cutoff_hz"] == 200.0


# ---------------------------------------------------------------- limits by quantity, any pack
@rule(
    id="acme:deck",
    clause=ClauseRef("ACME code", "2030", "4.2"),
    title="Vertical platform vibration",  # no word of the title says what is checked
    quantity=DECK_ACCELERATION,
)
def _acme_deck(ctx, p):
    value, gov = ctx.envelope("max_acceleration_ms2")
    return CheckResult.from_demand_capacity(
        rule_id="acme:deck",
        clause=ClauseRef("ACME code", "2030", "4.2"),
        title="Vertical platform vibration",
        demand=value,
        capacity=2.75,
        unit="m/s2",
        governing=gov,
    )


@rule(
    id="acme:decoy",
    clause=ClauseRef("ACME code", "2030", "9.9"),
    title="Deck acceleration of the parapet",  # title words must not make it a deck limit
)
def _acme_decoy(ctx, p):
    return CheckResult.from_demand_capacity(
        rule_id="acme:decoy",
        clause=ClauseRef("ACME code", "2030", "9.9"),
        title="Deck acceleration of the parapet",
        demand=0.1,
        capacity=0.5,
        unit="m/s2",
    )


ACME = RulePack(name="acme", title="a third-party pack", rules=(_acme_deck, _acme_decoy))


def test_a_third_party_deck_limit_is_found_by_its_quantity():
    rep = bridgecheck.check(_project(standards=("acme",)), registry=registry_from_packs([ACME]))
    assert rep.settings["deck_acceleration_limit_ms2"] == 2.75
    # no EN 1990 data loaded: the cut-off falls back to the built-in EN 1990 values
    assert rep.settings["acceleration_cutoff_hz"] == pytest.approx(9 * F1, rel=1e-12)
    res = build_context(rep, figures=False)["results"]
    assert [lim["value"] for lim in res["acc_limits"]] == ["2.75"]
    assert res["acc_limit"] == "2.75" and "acme:deck" in res["acc_limit_label"]


@rule(
    id="other:a1",
    clause=ClauseRef("Other code", "2031", "A1"),
    title="Serviceability, item A1",
    quantity=DECK_ACCELERATION,
)
def _other_deck(ctx, p):
    value, gov = ctx.envelope("max_acceleration_ms2")
    return CheckResult.from_demand_capacity(
        rule_id="other:a1",
        clause=ClauseRef("Other code", "2031", "A1"),
        title="Serviceability, item A1",
        demand=value,
        capacity=1.9,
        unit="m/s2",
        governing=gov,
    )


OTHER = RulePack(name="other", title="another third-party pack", rules=(_other_deck,))


def test_every_deck_limit_is_drawn_and_the_strictest_recorded():
    reg = registry_from_packs([ACME, OTHER])
    rep = bridgecheck.check(_project(standards=("acme", "other")), registry=reg)
    assert rep.settings["deck_acceleration_limit_ms2"] == 1.9
    res = build_context(rep, figures=False)["results"]
    assert [lim["value"] for lim in res["acc_limits"]] == ["2.75", "1.9"]  # result order
    assert "acme:deck" in res["acc_limits"][0]["label"]
    assert "other:a1" in res["acc_limits"][1]["label"]
    assert res["acc_limit"] == "1.9" and "other:a1" in res["acc_limit_label"]
