"""The template context: plain data, correct formatting, and numbers taken from the tables."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.reporting import build_context, fmt_num, fmt_pct, fmt_speed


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
