"""The template context: plain data, correct formatting, and numbers taken from the tables."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.reporting import build_context, fmt_num, fmt_pct, fmt_speed
from bridgecheck.reporting import figures as figs
from bridgecheck.rules import quantities as q
from bridgecheck.rules.results import CheckResult, ClauseRef, DataValue, Status

from _support.standards_copy import changed_standards


def _parse(s: str) -> float:
    """Invert fmt_num's notation (unicode minus, × 10ⁿ superscripts)."""
    sup = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")
    s = s.replace("−", "-")
    if "× 10" in s:
        m, e = s.split(" × 10")
        return float(m) * 10 ** int(e.translate(sup))
    return float(s)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (1.485, "1.485"),
        (464.0, "464"),
        (0.02, "0.02"),
        (0.025, "0.025"),
        (3.5, "3.5"),
        (3.937660e11, "3.938 × 10¹¹"),
        (4.0e-4, "4 × 10⁻⁴"),
        (-0.07, "−0.07"),
        (0, "0"),
        (12, "12"),
        (None, "–"),
        (float("nan"), "–"),
        (99999.4, "99999"),
        (9.99996, "10"),
    ],
)
def test_fmt_num_examples(value, text):
    # hand-written expectations: 4 significant digits, trailing zeros dropped, unicode minus
    assert fmt_num(value) == text


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-1e15, max_value=1e15, allow_nan=False).filter(lambda x: abs(x) > 1e-12))
def test_fmt_num_round_trips_to_four_significant_digits(x):
    # 4 significant digits → relative rounding error ≤ 0.5e-3 (plus float noise); integers in the
    # fixed range 1e3..1e6 are printed with 0 decimals, so their error is ≤ 0.5 absolute.
    back = _parse(fmt_num(x))
    assert math.isclose(back, x, rel_tol=5.0001e-4, abs_tol=0.5 + 1e-9)


def test_fmt_speed_and_pct():
    assert fmt_speed(464.0) == "464"
    assert fmt_speed(463.67) == "463.7"
    assert fmt_pct(0.834) == "83.4 %"
    assert fmt_pct(-0.0523, 2) == "−5.23 %"


def _leaves(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            assert isinstance(k, str), path
            yield from _leaves(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _leaves(v, f"{path}[{i}]")
    else:
        yield path, obj


def test_context_is_plain_serialisable_data(crh3_report):
    ctx = build_context(crh3_report, figures=False)
    for path, leaf in _leaves(ctx):
        assert leaf is None or isinstance(leaf, (str, int, float, bool)), (path, type(leaf))
    json.dumps(ctx)  # must not raise


def test_context_lists_every_rule_and_sub_rule(crh3_report):
    ctx = build_context(crh3_report, figures=False)
    ids = [c["rule_id"] for c in ctx["checks_flat"]]
    expected = []
    for r in crh3_report.results:
        expected.append(r.rule_id)
        expected.extend(s.rule_id for s in r.sub_results)
    assert ids == expected
    # details: exactly the failing / warning / error top-level rules
    assert [d["rule_id"] for d in ctx["details"]] == [
        r.rule_id for r in crh3_report.results if str(r.status) in ("fail", "warn", "error")
    ]
    unverified = {c["rule_id"] for c in ctx["checks_flat"] if c["unverified"]}
    assert unverified == {r.rule_id for r in crh3_report.results if r.unverified}


def test_governing_values_come_from_the_sweep_table(crh3_report):
    # independent reduction with pandas: the max corrected DAF over all trains and its speed
    sw = crh3_report.sweeps
    corr = sw[sw.model == "corrected_moving_load"]
    i = corr.daf.idxmax()
    ctx = build_context(crh3_report, figures=False)
    g = ctx["results"]["governing"]
    assert g["daf"] == f"{corr.at[i, 'daf']:.3f}"  # DAF shown with 3 decimals
    assert g["daf_speed"] == fmt_speed(corr.at[i, "speed_kmh"])
    assert g["daf_train"] == corr.at[i, "train"]
    j = corr.max_acceleration_ms2.idxmax()
    assert g["acc"] == f"{corr.at[j, 'max_acceleration_ms2']:.3f}"


def test_method_states_the_corrected_factors_and_band(crh3_report):
    m = build_context(crh3_report, figures=False)["method"]
    assert (m["factor_in_band"], m["factor_elsewhere"], m["band_low"], m["band_high"]) == (
        "1.1",
        "1.05",
        "0.9",
        "1.05",
    )
    assert "paper §3.3" in m["source"]
    # resonance table: eq. (15) V = 3.6 f1 L_V / i, recomputed here from the bridge and train
    p = crh3_report.project
    f1 = float(p.bridge.frequency_hz(1))
    lv = p.trains[0].characteristic_length_m
    for row in m["resonance"]:
        assert row["speed_kmh"] == fmt_speed(3.6 * f1 * lv / row["order"])


def test_deck_limit_is_taken_from_the_acceleration_rule(crh3_report):
    res = build_context(crh3_report, figures=False)["results"]
    assert res["acc_limit"] == "3.5"
    assert "A2.4.4.2.1" in res["acc_limit_label"]


# ---------------------------------------------------------------- limits by quantity, numbers
def _with_results(report, *extra):
    return replace(report, results=tuple(report.results) + tuple(extra))


def _deck(rule_id, pack, capacity, quantity=q.DECK_ACCELERATION, title="Item 7"):
    return CheckResult.from_demand_capacity(
        rule_id=rule_id,
        clause=ClauseRef("Some code", "2030", "7"),
        title=title,
        demand=1.0,
        capacity=capacity,
        unit="m/s2",
        pack=pack,
        quantity=quantity,
    )


def test_limits_come_from_every_deck_acceleration_result_of_any_pack(crh3_report):
    rep = _with_results(
        crh3_report,
        _deck("acme:7", "acme", 2.5),
        # a sub-result counts too; its pack is named when its id does not start with it
        CheckResult(
            rule_id="wrapper",
            clause=ClauseRef("Some code"),
            title="group",
            status=Status.PASS,
            sub_results=(_deck("x:9", "other", 4.0),),
        ),
        # title words never make a limit: only the quantity does
        _deck("acme:decoy", "acme", 0.1, quantity="", title="Deck acceleration (parapet)"),
        _deck("acme:body", "acme", 0.2, quantity=q.CAR_BODY_ACCELERATION),
    )
    res = build_context(rep, figures=False)["results"]
    labels = [lim["label"] for lim in res["acc_limits"]]
    assert [lim["value"] for lim in res["acc_limits"]] == ["3.5", "2.5", "4"]
    assert "en1990-a2:A2.4.4.2.1" in labels[0] and "acme:7" in labels[1]
    assert "x:9, other" in labels[2]
    assert res["acc_limit"] == "2.5" and "acme:7" in res["acc_limit_label"]  # the strictest


def test_no_deck_acceleration_result_no_limit(crh3_report):
    rep = replace(
        crh3_report,
        results=tuple(r for r in crh3_report.results if r.quantity != "deck_acceleration"),
    )
    res = build_context(rep, figures=False)["results"]
    assert res["acc_limits"] == [] and res["acc_limit"] == "–" and res["acc_limit_label"] == ""


def test_figures_draw_one_limit_line_per_result(crh3_report, monkeypatch):
    seen = {}
    real_acc, real_hist = figs.acceleration_figure, figs.history_figure

    def acc(*a, **k):
        seen["acc"] = list(k["limits"])
        return real_acc(*a, **k)

    def hist(*a, **k):
        seen["hist"] = list(k["limits"])
        return real_hist(*a, **k)

    monkeypatch.setattr(figs, "acceleration_figure", acc)
    monkeypatch.setattr(figs, "history_figure", hist)
    rep = _with_results(crh3_report, _deck("acme:7", "acme", 2.5))
    ctx = build_context(rep, figures=True)
    assert [v for v, _ in seen["acc"]] == [3.5, 2.5] and seen["hist"] == seen["acc"]
    assert "acme:7" in seen["acc"][1][1]
    assert ctx["results"]["acc_figure"].startswith("<svg")


def test_design_speed_factor_text_is_the_value_the_run_used(crh3_report):
    # a National Annex (or a data file) with 1.25 instead of 1.2: the text follows the run's value
    used = DataValue(
        "en1991-2/speeds.design_speed_factor", 1.25, "-", "6.4.6.2", "NA test", "H", "NA xx"
    )
    rep = replace(crh3_report, data_values=(*crh3_report.data_values, used))
    rows = {r["quantity"]: r for r in build_context(rep, figures=False)["analysis"]}
    row = rows["1.25 × maximum line speed (EN 1991-2 6.4.6.2)"]
    assert row["value"] == "437.5"  # 1.25 × 350 km/h
    rows = {r["quantity"]: r for r in build_context(crh3_report, figures=False)["analysis"]}
    assert rows["1.2 × maximum line speed (EN 1991-2 6.4.6.2)"]["value"] == "420"


def test_acceleration_cutoff_text_is_built_from_the_values(crh3_report, tmp_path):
    def cutoff_row(rep):
        rows = {r["quantity"]: r for r in build_context(rep, figures=False)["analysis"]}
        return rows["Acceleration cut-off"]["value"]

    # f3 = 9 × 4.898 = 44.08 Hz governs the paper's span
    assert cutoff_row(crh3_report) == "44.08 = max(30 Hz, 1.5·f₁, f₃) (EN 1990 A2.4.4.2.1(4)P)"
    with changed_standards(tmp_path, {"en1990-a2/deck_acceleration.cutoff_min": 50.0}):
        assert cutoff_row(crh3_report).startswith("50 = max(50 Hz, 1.5·f₁, f₃)")


def test_method_defaults_are_the_standards_values_when_the_run_recorded_none(crh3_report, tmp_path):
    rep = replace(crh3_report, settings={})
    m = build_context(rep, figures=False)["method"]
    assert (m["factor_in_band"], m["band_low"]) == ("1.1", "0.9")
    assert "paper/corrected_model.factor_in_band" in m["source"]
    x = build_context(rep, figures=False)["cross_check"]["settings"][0]["value"]
    assert x == "0.8 … 1.2 × V_res,i"
    changes = {"paper/corrected_model.factor_in_band": 1.12, "paper/cross_check.band_low": 0.75}
    with changed_standards(tmp_path, changes):
        ctx = build_context(rep, figures=False)
    assert ctx["method"]["factor_in_band"] == "1.12"
    assert ctx["cross_check"]["settings"][0]["value"] == "0.75 … 1.2 × V_res,i"
