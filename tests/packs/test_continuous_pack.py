"""EN 1991-2 and EN 1990 A2 rules on bridges of several spans.

Hand values: LΦ of Table 6.2 case 5.2 (k·L_m, at least the longest span); LM71 on two equal
spans with the distributed load only gives the pier moment qL²/8 (the pier's influence line is
negative on both spans); LM71 on one span through the girder routine equals the single-span
formula of today. Tolerances: 1e-12 for the determinant length (arithmetic); 1e-5 for the
distributed load integrated on the 5 cm midpoint grid (its error is O(h²) of a smooth cubic);
1e-9 for LM71 on one span (axles exact, the distributed load's influence line is positive
everywhere so both routines integrate the same region, to the grid's 1e-9 on a 32 m span).
"""

from __future__ import annotations

import numpy as np
import pytest

from bridgecheck import Bridge, get_train
from bridgecheck.packs.en1990_a2 import PACK as EN1990
from bridgecheck.packs.en1991_2 import PACK as EN1991
from bridgecheck.packs.en1991_2 import formulas as F
from bridgecheck.packs.en1991_2.continuous import (
    determinant_length,
    lm71_girder_effects,
    moment_effects,
)
from bridgecheck.rules.results import Status
from bridgecheck.rules.testing import design_frame, make_context, pack_data, run


class _P:
    """The rule's data access, over the built-in data with optional overrides."""

    def __init__(self, **over: float) -> None:
        self.data = pack_data(EN1991)
        self.over = over

    def value(self, key: str) -> float:
        if key in self.over:
            return self.over[key]
        return float(self.data.get(f"en1991-2/{key}").si)


def _girder(spans, continuity="continuous", **kw):
    return Bridge.from_parameters(
        spans_m=spans,
        EI_Nm2=kw.pop("EI_Nm2", 3.1e11),
        mass_kg_per_m=22000.0,
        damping_ratio=0.01,
        continuity=continuity,
        **kw,
    )


@pytest.mark.parametrize(
    "spans, expected",
    [
        ([40.0, 56.0, 40.0], 1.3 * 136.0 / 3),  # 58.933 m
        ([30.0, 30.0], 1.2 * 30.0),
        ([20.0, 30.0, 30.0, 20.0], 1.4 * 25.0),
        ([20.0] * 5, 1.5 * 20.0),
        ([20.0] * 7, 1.5 * 20.0),
        ([20.0, 60.0], 60.0),  # 1.2 × 40 = 48 < the longest span
    ],
)
def test_determinant_length_continuous(spans, expected):
    l_phi, how = determinant_length(_P(), _girder(spans))
    assert l_phi == pytest.approx(expected, rel=1e-12)
    assert "case 5.2" in how


def test_determinant_length_simple_and_viaduct():
    assert (
        determinant_length(_P(), Bridge.from_parameters(span_m=32, EI_Nm2=3e11, mass_kg_per_m=2e4))[
            0
        ]
        == 32
    )
    assert determinant_length(_P(), _girder([32.0, 24.0], "simple"))[0] == 24.0


def test_lm71_on_one_span_equals_the_single_span_formula():
    one = Bridge.from_parameters(span_m=32.0, EI_Nm2=3.9e11, mass_kg_per_m=2e4)
    girder = Bridge.from_parameters(spans_m=[32.0], EI_Nm2=3.9e11, mass_kg_per_m=2e4)
    p = _P()
    ref = F.load_model_effects(one, 250e3, 4, 1.6, 80e3, 0.8)
    g = lm71_girder_effects(p, girder)
    assert g.span_sagging_nm[0] == pytest.approx(ref["moment_nm"], rel=1e-9)
    assert g.span_deflection_m[0] == pytest.approx(ref["deflection_m"], rel=1e-6)


def test_lm71_distributed_load_over_a_pier_is_ql2_over_8():
    """Two equal spans, distributed load only (axle load 0, no clear gap): the pier hogging is
    qL²/8 (the whole influence line is negative)."""
    p = _P(**{"lm71.axle_load": 0.0, "lm71.clear_gap": 0.0})
    g = lm71_girder_effects(p, _girder([30.0, 30.0]))
    assert g.pier_hogging_nm[0] == pytest.approx(80e3 * 30.0**2 / 8, rel=1e-5)


def test_lm71_on_a_viaduct_is_the_single_deck():
    deck = Bridge.from_parameters(span_m=32.0, EI_Nm2=3.1e11, mass_kg_per_m=22000.0)
    ref = F.load_model_effects(deck, 250e3, 4, 1.6, 80e3, 0.8)
    g = lm71_girder_effects(_P(), _girder([32.0, 32.0, 32.0], "simple"))
    np.testing.assert_allclose(g.span_sagging_nm, ref["moment_nm"], rtol=1e-9)
    assert g.pier_hogging_nm.size == 0


def test_moment_effects_of_a_continuous_girder():
    b = _girder([40.0, 56.0, 40.0])
    effects = moment_effects(_P(), b)
    assert [e.label for e in effects] == [
        "span 1 sagging",
        "span 2 sagging",
        "span 3 sagging",
        "pier 1 hogging",
        "pier 2 hogging",
    ]
    t = get_train("HSLM-A1")
    hog, _ = b.max_static_hogging(t, 40.0)
    assert effects[3].static_nm(b, t) == pytest.approx(hog, rel=1e-12)


def _ctx(bridge, **kw):
    speeds = [200.0, 250.0, 300.0]
    design = design_frame("HSLM-A1", speeds, [1.1, 1.3, 1.2], [0.5, 1.5, 1.0])
    design["pier_1_daf"] = [0.9, 1.6, 1.1]
    args = {"max_line_speed_kmh": 250.0, **kw}
    return make_context(bridge=bridge, trains=(get_train("HSLM-A1"),), design=design, **args)


def test_design_effect_per_effect_on_a_continuous_girder():
    """Pier 1 takes its own DAF column (max 1.6), the others fall back to the governing DAF
    (max 1.3); demands recomputed from the exact statics."""
    b = _girder([30.0, 30.0])
    r = run(EN1991, "en1991-2:6.4.6.5-eq6.15", _ctx(b))
    subs = {s.inputs["effect"]: s for s in r.sub_results}
    assert set(subs) == {"span 1 sagging", "span 2 sagging", "pier 1 hogging"}
    t = get_train("HSLM-A1")
    share, phi2 = r.inputs["phi2_share"], r.inputs["phi_double_prime"]
    hog, _ = b.max_static_hogging(t, 30.0)
    assert subs["pier 1 hogging"].inputs["phi_prime_dyn"] == pytest.approx(0.6)
    assert subs["pier 1 hogging"].demand == pytest.approx((1.6 + share * phi2) * hog / 1e3)
    assert subs["span 1 sagging"].inputs["phi_prime_dyn"] == pytest.approx(0.3)
    assert r.status in (Status.PASS, Status.WARN)


def test_dynamic_factor_uses_the_determinant_length():
    b = _girder([40.0, 56.0, 40.0])
    r = run(EN1991, "en1991-2:6.4.5.2", _ctx(b))
    assert r.inputs["L_phi_m"] == pytest.approx(1.3 * 136 / 3)
    phi3 = 2.16 / (np.sqrt(1.3 * 136 / 3) - 0.2) + 0.73
    assert r.demand == pytest.approx(max(1.0, min(2.0, phi3)), rel=1e-12)


@pytest.mark.parametrize("v, word", [(160.0, "note 5"), (300.0, "Annex F")])
def test_flow_chart_continuous_branch(v, word):
    r = run(
        EN1991, "en1991-2:6.4.4-fig6.9", _ctx(_girder([40.0, 56.0, 40.0]), max_line_speed_kmh=v)
    )
    assert r.status is Status.PASS and "continuous structure" in r.note and word in r.note
    assert r.inputs["dynamic_analysis_required"] is True


def test_figure_6_10_uses_the_determinant_length():
    b = _girder([40.0, 56.0, 40.0])
    r = run(EN1991, "en1991-2:6.4.4-fig6.10", _ctx(b))
    lower, upper = F.frequency_limits_hz(1.3 * 136 / 3)
    assert r.demand == pytest.approx(b.first_frequency_hz)
    assert r.capacity in (pytest.approx(lower), pytest.approx(upper))


def test_table_6_4_needs_every_hslm_a_on_a_continuous_girder():
    b = _girder([40.0, 56.0, 40.0])
    few = run(EN1991, "en1991-2:6.4.6.1.1-table6.4", _ctx(b))
    assert few.status is Status.WARN and "HSLM-A10" in few.note
    all10 = tuple(get_train(f"HSLM-A{i}") for i in range(1, 11))
    ok = run(EN1991, "en1991-2:6.4.6.1.1-table6.4", make_context(bridge=b, trains=all10))
    assert ok.status is Status.PASS
    simple = run(EN1991, "en1991-2:6.4.6.1.1-table6.4", make_context(trains=all10[:1]))
    assert simple.status is Status.PASS


def test_damping_length_is_the_longest_span():
    b = _girder([12.0, 16.0, 12.0])
    r = run(EN1991, "en1991-2:6.4.6.3.1", _ctx(b, bridge_type="prestressed_concrete"))
    assert r.inputs["span_m"] == 16.0 and r.inputs["damping_length"] == "longest span"
    assert r.inputs["zeta_table_6_6"] == pytest.approx(0.01 + 0.0007 * (20 - 16))


@pytest.mark.parametrize(
    "spans, continuity, factor",
    [
        ([32.0], "continuous", 0.7),
        ([32.0, 32.0], "simple", 0.7),
        ([32.0, 32.0], "continuous", 0.7),
        ([32.0, 40.0, 32.0], "continuous", 0.9),
        ([32.0, 32.0, 32.0], "simple", 1.0),
    ],
)
def test_comfort_span_factor(spans, continuity, factor):
    b = (
        _girder(spans, continuity)
        if len(spans) > 1
        else Bridge.from_parameters(span_m=32.0, EI_Nm2=3e11, mass_kg_per_m=2e4)
    )
    r = run(EN1990, "en1990-a2:A2.4.4.3.2-spans", make_context(bridge=b))
    assert r.demand == pytest.approx(factor)


def test_deflection_per_span():
    b = _girder([40.0, 56.0, 40.0])
    r = run(EN1990, "en1990-a2:A2.4.4.2.3", _ctx(b))
    assert len(r.sub_results) == 3
    caps = [s.capacity for s in r.sub_results]
    assert caps == pytest.approx([40e3 / 600, 56e3 / 600, 40e3 / 600])
    assert r.utilisation == max(s.utilisation for s in r.sub_results)


def test_deck_acceleration_counts_modes_per_span():
    """n_modes is per span: 3 spans × 4 modes cover the 7 modes below 30 Hz (no WARN)."""
    b = _girder([40.0, 56.0, 40.0], EI_Nm2=3.105e11, n_modes=4)
    r = run(EN1990, "en1990-a2:A2.4.4.2.1", _ctx(b))
    assert r.status is Status.PASS, r.note
    b2 = _girder([40.0, 56.0, 40.0], EI_Nm2=3.105e11, n_modes=2)
    r2 = run(EN1990, "en1990-a2:A2.4.4.2.1", _ctx(b2))
    assert r2.status is Status.WARN and "n_modes = 2" in r2.note


def test_simple_span_tables_of_other_packs_are_not_applied_to_a_continuous_girder():
    from bridgecheck.packs.tb10621 import PACK as TB
    from bridgecheck.packs.uic776_2 import PACK as UIC

    ctx = _ctx(_girder([40.0, 56.0, 40.0]))
    for pack, rid in (
        (TB, "tb10621:deflection"),
        (TB, "tb10621:frequency"),
        (UIC, "uic776-2:frequency-limits"),
    ):
        r = run(pack, rid, ctx)
        assert r.status is Status.NOT_APPLICABLE and "continuous" in r.note, rid


def test_annex_c_per_effect_on_a_continuous_girder():
    """A real train on 40+56+40 m: one sub-result per effect, each demand = (1 + φ)·the exact
    static effect of the train (1e-9), with LΦ of Table 6.2 case 5.2 in K = v/(2·LΦ·n0)."""
    b = _girder([40.0, 56.0, 40.0])
    t = get_train("CRH3", cars=8)
    ctx = make_context(bridge=b, trains=(t,), max_line_speed_kmh=250.0)
    r = run(EN1991, "en1991-2:annexC", ctx)
    assert len(r.sub_results) == 5
    one_plus = r.inputs["one_plus_phi"]
    k = (250 / 3.6) / (2 * (1.3 * 136 / 3) * b.first_frequency_hz)
    assert r.inputs["K"] == pytest.approx(k, rel=1e-12)
    pier = next(s for s in r.sub_results if s.inputs["effect"] == "pier 1 hogging")
    hog, _ = b.max_static_hogging(t, 40.0)
    assert pier.demand == pytest.approx(one_plus * hog / 1e3, rel=1e-9)
