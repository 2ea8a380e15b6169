"""Bridges of several spans through the check pipeline: sweep columns per span and pier, the
significant modes, the corrected model and the VBI cross-check on them, viaduct decks checked on
one deck, and the one-span case unchanged.

Tolerances: 1e-12 where two paths compute the same numbers in a different order (governing
values against the per-span columns, a viaduct deck against its single span, a one-span project
given as ``spans_m``); 1e-9 relative where a value is formed by a different route
(the corrected rows against factor × raw rows).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bridgecheck
from bridgecheck import Bridge, get_train
from bridgecheck.analysis import corrected_model as corr
from bridgecheck.analysis import cross_check as xc
from bridgecheck.analysis import multispan as ms
from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.analysis.significant_modes import PARTICIPATION_SHARE, significant_modes
from bridgecheck.analysis.span_columns import corrected_columns, pier_numbers, span_numbers
from bridgecheck.analysis.sweeps import sweep
from bridgecheck.model.decks import deck_for_checks, identical_decks
from bridgecheck.model.project import project_from_mapping

GIRDER = dict(spans_m=[40.0, 56.0, 40.0], EI_Nm2=3.105e11, mass_kg_per_m=22000.0, n_modes=3)


def _girder(**kw) -> Bridge:
    args = {**GIRDER, "damping_ratio": 0.01, **kw}
    return Bridge.from_parameters(**args)


@pytest.fixture(scope="module")
def girder_sweep():
    train = get_train("HSLM-A1")
    return sweep(_girder(), train, [200.0, 288.0], "moving_load", executor="serial")


def test_sweep_has_per_span_and_per_pier_columns(girder_sweep):
    cols = list(girder_sweep.columns)
    assert span_numbers(cols) == [1, 2, 3] and pier_numbers(cols) == [1, 2]
    for k in (1, 2, 3):
        for q in ("max_displacement_mm", "daf", "max_acceleration_ms2"):
            assert f"span_{k}_{q}" in cols
    assert "pier_1_max_moment_knm" in cols and "pier_2_daf" in cols


def test_governing_columns_are_the_maxima_over_the_spans(girder_sweep):
    """Today's columns stay, as governing values: max over the spans (1e-12); the envelope DAF
    (largest dynamic over largest static |w|) is never above the largest span DAF."""
    df = girder_sweep
    for q in ("max_displacement_mm", "max_acceleration_ms2"):
        span_max = df[[f"span_{k}_{q}" for k in (1, 2, 3)]].max(axis=1).to_numpy()
        np.testing.assert_allclose(df[q].to_numpy(), span_max, rtol=1e-12)
    span_daf = df[[f"span_{k}_daf" for k in (1, 2, 3)]].max(axis=1).to_numpy()
    assert np.all(df["daf"].to_numpy() <= span_daf * (1 + 1e-12))
    static = df[[f"span_{k}_static_displacement_mm" for k in (1, 2, 3)]].max(axis=1)
    np.testing.assert_allclose(df["static_displacement_mm"], static, rtol=1e-12)


def test_per_span_daf_is_dynamic_over_static(girder_sweep):
    df = girder_sweep
    for k in (1, 2, 3):
        np.testing.assert_allclose(
            df[f"span_{k}_daf"],
            df[f"span_{k}_max_displacement_mm"] / df[f"span_{k}_static_displacement_mm"],
            rtol=1e-12,
        )
    for k in (1, 2):
        np.testing.assert_allclose(
            df[f"pier_{k}_daf"],
            df[f"pier_{k}_max_moment_knm"] / df[f"pier_{k}_static_moment_knm"],
            rtol=1e-12,
        )


def test_static_pier_moment_is_the_exact_static_hogging(girder_sweep):
    """The static value of each pier DAF is the exact static hogging of the same train
    (three-moment influence lines, validated against pycba in §9), 1e-9."""
    b, train = _girder(), get_train("HSLM-A1")
    for k, x in enumerate(b.pier_x_m, start=1):
        hog, _ = b.max_static_hogging(train, float(x))
        assert girder_sweep[f"pier_{k}_static_moment_knm"].iloc[0] == pytest.approx(
            hog / 1e3, rel=1e-9
        )


def test_corrected_model_scales_dynamic_span_columns_only(girder_sweep):
    cm = corr.CorrectedModel()
    v1 = 300.0
    out = corr.apply(girder_sweep, cm, v1, other_resonances_kmh=[200.0])
    f = out["correction_factor"].to_numpy()
    assert np.all(f == cm.factor_in_band)  # 200 is in the band of the second resonance
    for c in corrected_columns(list(girder_sweep.columns)):
        np.testing.assert_allclose(out[c], girder_sweep[c] * f, rtol=1e-12)
    for c in (
        "span_2_static_displacement_mm",
        "pier_1_static_moment_knm",
        "span_1_max_acceleration_ms2",
    ):
        np.testing.assert_array_equal(out[c], girder_sweep[c])


def test_corrected_model_without_other_resonances_is_the_papers():
    """One span: no other resonances, exactly today's factors."""
    cm = corr.CorrectedModel()
    speeds = np.arange(300.0, 520.0, 5.0)
    import pandas as pd

    df = pd.DataFrame(
        {
            "train": "t",
            "model": "moving_load",
            "speed_kmh": speeds,
            "daf": 1.0 + speeds / 1000,
            "max_displacement_mm": speeds / 100,
        }
    )
    a = corr.apply(df, cm, 463.7)
    np.testing.assert_array_equal(a["correction_factor"], cm.factors(speeds, 463.7))


# ----------------------------------------------------------------------------- significant modes
def test_significant_modes_of_one_span_is_mode_1_only():
    b = Bridge.from_parameters(span_m=32.0, EI_Nm2=3.9e11, mass_kg_per_m=20000.0)
    (m,) = significant_modes(b)
    assert m.mode == 1 and m.frequency_hz == b.first_frequency_hz


def test_significant_modes_of_40_56_40():
    """Modes 1–3 (the first family: centre span, then the side spans in and out of phase);
    mode 4 has s4/s1 ≈ 0.07 < 10 %. The participation of mode 2 is recomputed independently
    from the peak² / ω² of the mass-normalised shape."""
    b = _girder()
    sig = significant_modes(b)
    assert [m.mode for m in sig] == [1, 2, 3]
    assert sig[0].span == 2 and sig[1].span in (1, 3)
    md = b.modes(4)
    x = np.linspace(0.0, b.length_m, 20001)
    s = np.max(md.shape(x) ** 2, axis=0) / md.omega**2
    assert sig[1].participation == pytest.approx(s[1] / s[0], rel=1e-3)
    assert s[3] / s[0] < PARTICIPATION_SHARE


def test_identical_viaduct_decks_give_one_resonance():
    b = Bridge.from_parameters(
        spans_m=[32.0] * 4, EI_Nm2=3.9e11, mass_kg_per_m=20000.0, continuity="simple"
    )
    assert identical_decks(b) and deck_for_checks(b).is_single_span
    assert len(significant_modes(b)) == 1
    uneq = Bridge.from_parameters(
        spans_m=[32.0, 24.0], EI_Nm2=3.9e11, mass_kg_per_m=20000.0, continuity="simple"
    )
    assert not identical_decks(uneq) and deck_for_checks(uneq) is uneq


@settings(max_examples=15, deadline=None)
@given(
    spans=st.lists(st.floats(10.0, 60.0), min_size=2, max_size=4),
    ei=st.floats(0.5, 2.0),
)
def test_significant_modes_invariants(spans, ei):
    """Mode 1 always counts; frequencies ascend and stay below the cut-off; participations in
    [share, 1]."""
    b = Bridge.from_parameters(spans_m=spans, EI_Nm2=2e11 * ei, mass_kg_per_m=20000.0)
    sig = significant_modes(b)
    assert sig[0].mode == 1 and sig[0].participation == pytest.approx(1.0)
    f = [m.frequency_hz for m in sig]
    assert f == sorted(f) and f[-1] <= b.acceleration_cutoff_hz() * (1 + 1e-12)
    assert all(PARTICIPATION_SHARE <= m.participation <= 1 + 1e-12 for m in sig)


def test_cross_check_speeds_cover_every_significant_mode():
    b = _girder()
    t = get_train("CRH3", cars=2)
    s = xc.CrossCheckSettings()
    freqs = ms.resonance_frequencies_hz(b)
    union = ms.cross_check_speeds(t, freqs, (144.0, 420.0), s)
    first = xc.plan_speeds(t, freqs[0], (144.0, 420.0), s)
    assert set(np.round(first, 6)) <= set(np.round(union, 6))
    for f in freqs:
        v = resonance_speed_kmh(f, t.characteristic_length_m, 1)
        if 144.0 <= v <= 420.0:
            assert np.min(np.abs(union - v)) < 1e-6  # each mode's V_res,1 is itself a speed
    one = Bridge.from_parameters(span_m=32.0, EI_Nm2=3.9e11, mass_kg_per_m=20000.0)
    np.testing.assert_array_equal(
        ms.cross_check_speeds(t, ms.resonance_frequencies_hz(one), (144.0, 420.0), s),
        xc.plan_speeds(t, one.first_frequency_hz, (144.0, 420.0), s),
    )


def test_study_counts():
    assert ms.study_counts(5) == (1, 2, 3, 4, 5, 10)
    assert ms.study_counts(20) == tuple(range(1, 21)) + (30,)


# ----------------------------------------------------------------------------- the pipeline
def _project(bridge: dict, trains=("HSLM-A1",), **analysis) -> dict:
    return {
        "bridge": {
            "name": "b",
            "damping_ratio": 0.01,
            "track": "ballasted",
            "type": "prestressed_concrete",
            **bridge,
        },
        "trains": [{"name": t} for t in trains],
        "analysis": {
            "speeds_kmh": {"from": 250, "to": 330, "step": 40},
            "max_line_speed_kmh": 250,
            "model": "corrected_moving_load",
            "cross_check": "none",
            "standards": ["EN1991-2", "EN1990-A2"],
            **analysis,
        },
    }


def _json_numbers(report) -> list[tuple[str, float | None, float | None]]:
    return [(r.rule_id, r.demand, r.capacity) for r in report.results]


def test_one_span_as_spans_m_gives_todays_numbers():
    """``spans_m = [L]`` through the new code = ``span_m = L`` (1e-9, in fact identical)."""
    one = dict(span_m=20.0, E_Pa=3.45e10, I_m4=0.8, mass_kg_per_m=17000.0)
    a = bridgecheck.check(project_from_mapping(_project(one)), executor="serial")
    two = dict(one)
    two["spans_m"] = [two.pop("span_m")]
    b = bridgecheck.check(project_from_mapping(_project(two)), executor="serial")
    for (ia, da, ca), (ib, db, cb) in zip(_json_numbers(a), _json_numbers(b), strict=True):
        assert ia == ib
        for x, y in ((da, db), (ca, cb)):
            assert (x is None and y is None) or x == pytest.approx(y, rel=1e-9)
    np.testing.assert_allclose(a.sweeps["daf"], b.sweeps["daf"], rtol=1e-9)
    assert not span_numbers(list(a.sweeps.columns))


def test_viaduct_of_identical_decks_is_checked_on_one_deck():
    """The deck rows of a 3 × 20 m viaduct equal those of the single 20 m span (1e-12), and the
    deck checks give the same demands."""
    deck = dict(E_Pa=3.45e10, I_m4=0.8, mass_kg_per_m=17000.0)
    single = bridgecheck.check(
        project_from_mapping(_project({**deck, "span_m": 20.0})), executor="serial"
    )
    via = bridgecheck.check(
        project_from_mapping(_project({**deck, "spans_m": [20.0] * 3, "continuity": "simple"})),
        executor="serial",
    )
    for col in ("daf", "max_displacement_mm", "max_acceleration_ms2"):
        np.testing.assert_allclose(via.sweeps[col], single.sweeps[col], rtol=1e-12)
    by_id = {r.rule_id: r for r in single.results}
    for r in via.results:
        if r.rule_id in ("en1991-2:6.4.6.5-eq6.15", "en1990-a2:A2.4.4.2.3", "en1990-a2:A2.4.4.2.1"):
            assert r.demand == pytest.approx(by_id[r.rule_id].demand, rel=1e-12), r.rule_id
    assert via.span_study is None  # HSLM has no vehicle: no car-body study


def test_continuous_check_uses_each_effect():
    """40+56+40: the 6.4.6.5 result has one sub-result per effect (3 spans + 2 piers), and the
    governing demand is recomputed from the design rows and the exact statics of the train."""
    proj = project_from_mapping(_project(GIRDER, speeds_kmh={"from": 200, "to": 300, "step": 50}))
    rep = bridgecheck.check(proj, executor="serial")
    r = next(x for x in rep.results if x.rule_id == "en1991-2:6.4.6.5-eq6.15")
    labels = [s.inputs["effect"] for s in r.sub_results]
    assert labels == [
        "span 1 sagging",
        "span 2 sagging",
        "span 3 sagging",
        "pier 1 hogging",
        "pier 2 hogging",
    ]
    rows = rep.sweeps[rep.sweeps["model"] == "corrected_moving_load"]
    train = proj.trains[0]
    pier = next(s for s in r.sub_results if s.inputs["effect"] == "pier 2 hogging")
    phi_dyn = float(rows["pier_2_daf"].max()) - 1.0
    hog, _ = proj.bridge.max_static_hogging(train, float(proj.bridge.pier_x_m[1]))
    share, phi2 = r.inputs["phi2_share"], r.inputs["phi_double_prime"]
    assert pier.demand == pytest.approx((1 + phi_dyn + share * phi2) * hog / 1e3, rel=1e-9)
    assert math.isfinite(r.utilisation) and r.utilisation == max(
        s.utilisation for s in r.sub_results
    )


def test_continuous_girder_corrected_bands_follow_each_significant_mode():
    proj = project_from_mapping(
        _project(GIRDER, trains=("HSLM-A1",), speeds_kmh={"from": 150, "to": 350, "step": 10})
    )
    rep = bridgecheck.check(proj, executor="serial")
    rows = rep.sweeps[rep.sweeps["model"] == "corrected_moving_load"]
    lv = proj.trains[0].characteristic_length_m
    cm = corr.CorrectedModel()
    band = np.zeros(len(rows), dtype=bool)
    for m in significant_modes(proj.bridge):
        band |= cm.in_band(rows["speed_kmh"].to_numpy(), resonance_speed_kmh(m.frequency_hz, lv, 1))
    np.testing.assert_array_equal(rows["in_band"].to_numpy(), band)
    assert band.sum() > cm.in_band(rows["speed_kmh"].to_numpy(), rows["v_res1_kmh"].iloc[0]).sum()


def test_project_dict_is_not_mutated():
    d = _project(GIRDER)
    before = copy.deepcopy(d)
    project_from_mapping(d)
    assert d == before


def test_cross_check_compare_assigns_each_speed_to_the_nearest_mode():
    """Synthetic rows at the planned speeds of two significant modes: every VBI speed is
    compared at the resonance of the mode it is nearest to, and the note names that mode."""
    import pandas as pd

    from bridgecheck.analysis.significant_modes import SignificantMode

    t = get_train("CRH3", cars=2)
    lv = t.characteristic_length_m
    s = xc.CrossCheckSettings()
    modes = (SignificantMode(1, 2.5, 2, 1.0), SignificantMode(2, 3.5, 1, 0.3))
    rng = (144.0, 420.0)
    speeds = ms.cross_check_speeds(t, [m.frequency_hz for m in modes], rng, s)
    rows = pd.DataFrame(
        {"speed_kmh": speeds, "daf": 1.2, "max_acceleration_ms2": 1.0, "train": t.name}
    )
    vbi = rows.assign(daf=1.1, max_acceleration_ms2=0.9)
    tab = ms.compare(t, modes, rows, vbi, s, rng)
    assert len(tab) == speeds.size
    v1 = [resonance_speed_kmh(m.frequency_hz, lv, 1) for m in modes]
    for _, r in tab.iterrows():
        mode = 1 if "mode 1" in r["note"] else 2
        others = [
            resonance_speed_kmh(m.frequency_hz, lv, i)
            for m in modes
            for i in range(1, 4)
            if m.mode != mode
        ]
        own = abs(r["speed_kmh"] / r["v_res_kmh"] - 1)
        assert all(own <= abs(r["speed_kmh"] / o - 1) + 1e-12 for o in others)
    assert {("mode 1" in n) for n in tab["note"]} == {True, False}
    assert tab["deviation_rate"].to_numpy() == pytest.approx((1.2 - 1.1) / 1.1)
    assert v1[0] < v1[1]


def test_vbi_governs_each_span_and_pier_column_where_larger():
    """The design rows take VBI's per-span / per-pier dynamic value where VBI ran and is
    larger, column by column; static values stay; speeds without VBI keep the model's."""
    import pandas as pd

    from bridgecheck.analysis.pipeline import _design

    model = pd.DataFrame(
        {
            "train": "t",
            "model": "corrected_moving_load",
            "speed_kmh": [200.0, 250.0],
            "daf": [1.2, 1.3],
            "max_displacement_mm": [5.0, 6.0],
            "static_displacement_mm": [4.0, 4.0],
            "max_acceleration_ms2": [1.0, 2.0],
            "span_1_daf": [1.2, 1.3],
            "pier_1_daf": [1.1, 1.5],
            "pier_1_static_moment_knm": [100.0, 100.0],
        }
    )
    vbi = model.assign(
        model="vbi",
        daf=[1.0, 1.25],
        span_1_daf=[1.5, 1.0],
        pier_1_daf=[1.0, 1.7],
        pier_1_static_moment_knm=[999.0, 999.0],
    ).iloc[[1]]
    d = _design(model, vbi, "corrected_moving_load")
    assert d["span_1_daf"].tolist() == [1.2, 1.3]  # VBI ran at 250 only, and is smaller there
    assert d["pier_1_daf"].tolist() == [1.1, 1.7]
    assert d["pier_1_static_moment_knm"].tolist() == [100.0, 100.0]
    assert d["daf"].tolist() == [1.2, 1.3]
