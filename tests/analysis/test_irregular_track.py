"""``check()`` with ``[irregularity]``: the irregular-track stage and the vehicle checks on it.

A reduced paper case (32 m girder, a 2-car CRH3, 300–500 km/h, cross-check of order 1 only) on
3 samples of German low at two speeds. The checks' demands are compared with the statistics
computed here with numpy from the stage's own per-passage results (exact up to round-off:
1e-12 relative), and one passage is re-run outside the pipeline with
:func:`bridgecheck.irregularity.run_passage` (bit for bit: the same inputs and code path).
Without ``[irregularity]`` the same vehicle checks WARN (smooth track: lower bound).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import bridgecheck
from bridgecheck.analysis.pipeline import prepare
from bridgecheck.cli.check import report_as_dict
from bridgecheck.irregularity import run_passage
from bridgecheck.model.project import project_from_mapping
from bridgecheck.rules.results import Status

from _support.projects import IRREGULAR_BASE, IRREGULAR_SPEEDS_KMH

SPEEDS = IRREGULAR_SPEEDS_KMH
BASE = {k: v for k, v in IRREGULAR_BASE.items() if k != "irregularity"}
IRREGULAR = IRREGULAR_BASE["irregularity"]
VEHICLE_RULES = (
    "en1990-a2:A2.4.4.3.1",
    "tb10621:car-body-acceleration",
    "tb10621:wheel-unloading",
    "tb10621:sperling",
)


def _project(irregular: dict | None):
    data = copy.deepcopy(BASE)
    if irregular is not None:
        data["irregularity"] = irregular
    return project_from_mapping(data)


@pytest.fixture(scope="module")
def rough():
    project = _project(IRREGULAR)
    return project, bridgecheck.check(project)


@pytest.fixture(scope="module")
def smooth():
    return bridgecheck.check(_project(None))


def _result(report, rid):
    return next(r for r in report.results if r.rule_id == rid)


def _maxima(report, attr):
    """(n_samples, n_speeds) of one VehicleMetrics property, from the raw passages."""
    st = report.irregular.runs["CRH3"]
    return np.array([[getattr(r.on_bridge, attr) for r in rs] for rs in st.results])


def test_the_stage_ran_every_sample_at_every_speed_on_bridge_and_track(rough):
    _, rep = rough
    st = rep.irregular.runs["CRH3"]
    assert st.n_samples == 3 and st.seeds == (5, 6, 7) and st.has_plain_track
    assert np.allclose(st.speeds_m_s * 3.6, SPEEDS, rtol=0, atol=1e-9)
    assert rep.settings["irregularity"]["speeds_kmh"]["CRH3"] == pytest.approx(SPEEDS)
    assert "irregular_track_s" in rep.timings


@pytest.mark.parametrize(
    "rid, attr, stat",
    [
        ("en1990-a2:A2.4.4.3.1", "max_body_acceleration_m_s2", "mean"),
        ("tb10621:car-body-acceleration", "max_body_acceleration_m_s2", "mean"),
        ("tb10621:sperling", "max_sperling", "mean"),
        ("tb10621:wheel-unloading", "max_wheel_unloading", "p95"),
    ],
)
def test_vehicle_checks_use_the_statistic_of_the_samples(rough, rid, attr, stat):
    """demand = max over speeds of the pack's statistic of the per-passage maxima; PASS/FAIL
    follows it against the capacity."""
    _, rep = rough
    a = _maxima(rep, attr)
    per_speed = a.mean(axis=0) if stat == "mean" else np.percentile(a, 95.0, axis=0)
    r = _result(rep, rid)
    assert not _maxima(rep, "contact_lost").any()  # otherwise ΔP/P would fail on the loss
    assert r.demand == pytest.approx(float(per_speed.max()), rel=1e-12)
    assert r.governing["speed_kmh"] == pytest.approx(SPEEDS[int(np.argmax(per_speed))])
    assert r.inputs["statistic"] == stat and r.inputs["n_samples"] == 3
    want = Status.PASS if r.demand <= r.capacity else Status.FAIL
    assert r.status is want


def test_one_passage_rerun_outside_the_pipeline_is_identical(rough):
    project, rep = rough
    spec = project.irregularity
    train = project.trains[0]
    st = rep.irregular.runs["CRH3"]
    v = float(st.speeds_m_s[1])
    settings = prepare(project).solver
    again = run_passage(
        project.bridge,
        train,
        v,
        spec.profile_for(2, *st.x_range_m),
        spec.approach_for(train, v),
        settings,
        sample=2,
        seed=7,
    )
    stored = st.results[2][1]
    for attr in ("max_body_acceleration_m_s2", "max_sperling", "max_wheel_unloading"):
        assert getattr(again.on_bridge, attr) == getattr(stored.on_bridge, attr), attr
        assert getattr(again.plain_track, attr) == getattr(stored.plain_track, attr), attr


def test_smooth_track_vehicle_checks_warn_never_pass(smooth):
    for rid in VEHICLE_RULES:
        r = _result(smooth, rid)
        assert r.status is Status.WARN, (rid, r.status, r.note)
        assert r.note.startswith("smooth track: lower bound"), rid
    assert smooth.irregular is None and "irregularity" not in smooth.settings


def test_the_design_daf_keeps_the_smooth_bridge_run(rough, smooth):
    """The design values and the cross-check are the smooth run's (stated in the report)."""
    _, rep = rough
    assert rep.governing["max_daf"].tolist() == smooth.governing["max_daf"].tolist()
    assert rep.cross_check["daf_vbi"].tolist() == smooth.cross_check["daf_vbi"].tolist()


def test_json_carries_the_inputs_of_the_vehicle_checks(rough):
    _, rep = rough
    d = report_as_dict(rep)
    res = {r["rule_id"]: r for r in d["results"]}
    for rid in VEHICLE_RULES:
        inputs = res[rid]["inputs"]
        assert inputs["statistic_label"].endswith("over 3 samples"), rid
        assert inputs["rail"].startswith("3 sample(s) of german-low"), rid
        assert math.isfinite(inputs["plain_track"]) and inputs["irregular_speeds"] == 2
    irr = d["settings"]["irregularity"]
    assert irr["seeds"] == [5, 6, 7] and irr["wavelengths_m"] == [2.0, 120.0]
    assert irr["contact_losses"] == []


def test_resonance_speeds_rule():
    """``check_speeds = "resonances"``: V_res,i of each cross-checked order plus the highest
    cross-check speed (here order 1 only; its band is clipped at 500 km/h)."""
    from bridgecheck.analysis.irregular_track import irregular_speeds_kmh

    project = _project({**IRREGULAR, "check_speeds": "resonances"})
    setup = prepare(project)
    train = project.trains[0]
    v1 = 4.898 * train.characteristic_length_m * 3.6
    cross = np.array([v1 * 0.9, v1, 500.0])
    speeds, why = irregular_speeds_kmh(project, train, cross, setup.cross)
    assert why == "" and speeds == pytest.approx([v1, 500.0], abs=1e-6)
    every, _ = irregular_speeds_kmh(
        _project({**IRREGULAR, "check_speeds": "cross_check"}), train, cross, setup.cross
    )
    assert every.tolist() == cross.tolist()


def test_body_points_table(rough):
    """b_v per body point: the mean over the samples of the per-car maximum at each point (numpy
    from the raw passages, 1e-12); the largest point of each passage is the b_v the checks use."""
    _, rep = rough
    df = rep.irregular.body_points()
    st = rep.irregular.runs["CRH3"]
    for j, v in enumerate(SPEEDS):
        per = np.array([rs[j].on_bridge.body_max_m_s2.max(axis=0) for rs in st.results])
        assert per.max(axis=1).tolist() == [
            rs[j].on_bridge.max_body_acceleration_m_s2 for rs in st.results
        ]
        for k, point in enumerate(("front bogie", "centre", "rear bogie")):
            row = df[
                np.isclose(df["speed_kmh"], v, rtol=0, atol=1e-9)
                & (df["point"] == point)
                & (df["where"] == "bridge")
            ]
            assert float(row["mean"].iloc[0]) == pytest.approx(per[:, k].mean(), rel=1e-12)
    assert set(df["where"]) == {"bridge", "track"}
