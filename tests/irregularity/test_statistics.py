"""Samples × speeds: ensemble σ against the frequency domain, approach, executors, statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bridgecheck.errors import InputError
from bridgecheck.irregularity import (
    IrregularitySpec,
    Spectrum,
    as_rail_profile,
    path_range,
    run_passage,
    run_samples,
    sample,
    settling_time_s,
)
from bridgecheck.runtime.executors import process_pool
from bridgecheck.solvers import vbi
from bridgecheck.solvers.base import SolverSettings

from _support.paper_case import crh3, paper_bridge


def _transfer(train, speed_m_s, omega):
    """Per unit rail elevation e^{iΩx}: body-centre acceleration and (F₁ − P)/P of the first
    axle of the first car, steady state in the frequency domain (ω = vΩ)."""
    M, C, K = vbi.car_matrices(train.vehicles[0])
    f, s = slice(0, 6), slice(6, 10)
    out = np.zeros((omega.size, 2), dtype=complex)
    for i, om in enumerate(omega):
        w = speed_m_s * om
        Z = -np.exp(-1j * om * train.positions_m[:4])
        D = K + 1j * w * C
        U = np.linalg.solve(D[f, f] - w * w * M[f, f], -D[f, s] @ Z)
        dF = w * w * np.diag(M)[6:] * Z - D[s, f] @ U - D[s, s] @ Z
        out[i] = (-w * w * U[0], dF[0] / train.loads_n[0])
    return out


def test_ensemble_sigma_on_plain_track_is_the_frequency_domain_sigma():
    """20 samples of German low (1–120 m) under one CRH3 car at 50 m/s on rigid ground, mean
    squares over 20 s after 5 s: the ensemble mean of σ² of the body-centre acceleration and of
    ΔP/P (first axle) against σ² = ∫|H(vΩ)|² S(Ω) dΩ. Tolerance: three standard errors of the
    ensemble mean (from the samples' own spread: 2.8 % of σ² for the body — narrow band near
    1 Hz, few independent cycles — and 0.6 % for the force) plus 1 % for the integration (20
    steps per period of the 1 m waves) and the start; both standard errors must also be small
    (≤ 5 %, ≤ 1.5 %) so that the test can fail. Measured: σ² −0.2 % (body), −0.7 % (ΔP/P)."""
    tr, v, band = crh3(1), 50.0, (1.0, 120.0)
    spec = Spectrum.preset("german-low")
    om = np.linspace(2 * math.pi / band[1], 2 * math.pi / band[0], 40001)
    h = _transfer(tr, v, om)
    theory = np.trapezoid(np.abs(h) ** 2 * spec.psd(om)[:, None], om, axis=0)
    t0, t1 = 5.0, 25.0
    ms = []
    for seed in range(20):
        p = sample(spec, -100.0, v * t1 + 50.0, band, seed)
        st = SolverSettings(irregularity=as_rail_profile(p), approach_m=0.0)
        r = vbi.run_on_track(tr, v, v * t1, st)
        late = r.time_s >= t0
        body = r.vehicle.body_acceleration_m_s2[late, 0]
        dpp = r.vehicle.contact_force_n[late, 0] / tr.loads_n[0] - 1
        ms.append((np.mean(body**2), np.mean(dpp**2)))
    ms = np.array(ms)
    mean, se = ms.mean(axis=0), ms.std(axis=0, ddof=1) / math.sqrt(len(ms))
    assert se[0] / theory[0] < 0.05 and se[1] / theory[1] < 0.015
    for j in range(2):
        assert abs(mean[j] / theory[j] - 1) <= 3 * se[j] / theory[j] + 0.01, j


def test_settling_time_of_the_paper_car():
    """The slowest car-body mode of the CRH3 car on rigid ground: bounce at 0.906 Hz with
    ζ = 0.281, τ = 1/(ζω) = 0.626 s (eigenvalues of the damped 6-DOF car)."""
    tau = settling_time_s(crh3(2))
    assert tau == pytest.approx(1 / (0.281 * 2 * math.pi * 0.906), rel=5e-3)
    spec = IrregularitySpec(spectrum="german-low")
    assert spec.approach_for(crh3(2), 97.0) == pytest.approx(4 * tau * 97.0)
    assert spec.approach_for(crh3(2), 5.0) == 30.0
    assert IrregularitySpec(spectrum="german-low", approach_m=75.0).approach_for(crh3(2), 97) == 75


@pytest.mark.parametrize("seed", [0, 2, 4])
def test_the_automatic_approach_lets_the_start_transient_decay(seed):
    """The same rail, started 4 τ v and 12 τ v before the bridge (approaches whole numbers of
    steps, so both runs share their time grid): from t = 0 on the body-centre and pitch
    histories of two cars at 97 m/s differ by ≤ 5 % of their peak and the maxima by ≤ 2 %
    (measured ≤ 3.9 % and 0.6 % over six seeds; with 3 τ the maxima differed by up to 7 %)."""
    tr, v = crh3(2), 97.0
    tau = settling_time_s(tr)
    dt = 1.0 / (20 * v)  # the automatic step of 1 m waves at 97 m/s
    long_ap = round(12 * tau * v / (v * dt)) * v * dt
    p = sample("german-low", -long_ap - 100.0, 400.0, seed=seed)
    out = []
    for n in (4, 12):
        ap = round(n * tau * v / (v * dt)) * v * dt
        st = SolverSettings(irregularity=as_rail_profile(p), approach_m=ap)
        r = vbi.run_on_track(tr, v, 300.0, st)
        late = r.time_s >= -1e-9
        out.append(
            (r.vehicle.body_acceleration_m_s2[late], r.vehicle.body_pitch_acceleration_rad_s2[late])
        )
    for a, b in zip(out[0], out[1], strict=True):
        assert np.max(np.abs(a - b)) <= 0.05 * np.max(np.abs(b))
        np.testing.assert_allclose(np.abs(a).max(0), np.abs(b).max(0), rtol=0.02)


SMALL = dict(band=(3.0, 120.0), speeds=(40.0, 60.0))


def _small_run(executor):
    spec = IrregularitySpec(spectrum="german-high", wavelengths_m=SMALL["band"], samples=2, seed=7)
    st = SolverSettings(n_modes=3)
    return run_samples(paper_bridge(), crh3(2), SMALL["speeds"], spec, st, executor), spec, st


@pytest.mark.slow
def test_serial_and_process_pool_give_the_same_numbers():
    serial, _, _ = _small_run("serial")
    pool = process_pool(2)
    try:
        pooled, _, _ = _small_run(pool)
    finally:
        pool.shutdown()
    for q in ("body_acceleration_m_s2", "sperling", "wheel_unloading"):
        for where in ("bridge", "track"):
            np.testing.assert_array_equal(serial.values(q, where), pooled.values(q, where))
    np.testing.assert_array_equal(serial.values("daf"), pooled.values("daf"))


def test_samples_statistics_and_the_same_rail_for_every_speed():
    res, spec, st = _small_run("serial")
    b, tr = paper_bridge(), crh3(2)
    assert res.values("sperling").shape == (2, 2) and res.seeds == (7, 8)
    # every speed of sample 1 ran on the same rail: rerun one by hand on profile_for(1)
    xr = path_range(b, tr, SMALL["speeds"], spec, st)
    assert xr == res.x_range_m
    prof = spec.profile_for(1, *xr)
    again = run_passage(b, tr, 40.0, prof, spec.approach_for(tr, 40.0), st, sample=1, seed=8)
    first = res.results[1][0]
    np.testing.assert_array_equal(again.on_bridge.sperling, first.on_bridge.sperling)
    np.testing.assert_array_equal(again.plain_track.body_max_m_s2, first.plain_track.body_max_m_s2)
    # statistics are those of the values
    vals = res.values("wheel_unloading")
    np.testing.assert_allclose(res.statistic("wheel_unloading", "mean"), vals.mean(0))
    np.testing.assert_allclose(res.statistic("wheel_unloading", "std"), vals.std(0, ddof=1))
    np.testing.assert_allclose(
        res.statistic("wheel_unloading", "cov"), vals.std(0, ddof=1) / vals.mean(0)
    )
    np.testing.assert_allclose(res.statistic("wheel_unloading", "p95"), np.percentile(vals, 95, 0))
    np.testing.assert_allclose(
        res.values("body_acceleration_m_s2", "ratio"),
        res.values("body_acceleration_m_s2") / res.values("body_acceleration_m_s2", "track"),
    )
    table = res.summary()
    assert set(table["where"]) == {"bridge", "track", "ratio"}
    assert {"mean", "p95", "cov", "std_error"} <= set(table.columns)
    assert res.results[0][1].approach_m == pytest.approx(4 * settling_time_s(tr) * 60.0)


def test_a_measured_profile_is_one_sample(tmp_path):
    p = sample("german-low", -400.0, 300.0, (2.0, 120.0), seed=3)
    spec = IrregularitySpec(profile=p, approach_m=100.0)
    res = run_samples(paper_bridge(), crh3(1), [50.0], spec, SolverSettings(n_modes=3))
    assert res.n_samples == 1 and res.seeds == (None,)
    assert math.isnan(res.statistic("sperling", "cov")[0])


def test_bad_statistics_requests():
    res, _, _ = _small_run("serial")
    with pytest.raises(InputError, match="quantity"):
        res.values("comfort")
    with pytest.raises(InputError, match="where"):
        res.values("daf", "track")
    with pytest.raises(InputError, match="stat"):
        res.statistic("sperling", "median")
    short = IrregularitySpec(profile=sample("german-low", -50.0, 50.0, seed=0))
    with pytest.raises(InputError, match=r"irregularity\.profile"):
        run_samples(paper_bridge(), crh3(1), [50.0], short)


def test_the_rail_is_evaluated_once_for_the_bridge_and_the_plain_track_run(monkeypatch):
    """The two runs of a passage go over the same rail at the same speed and step: the rail is
    evaluated once — for the plain-track run; the bridge run, which starts where the train
    reaches the deck, reads a block of its rows — and every figure equals that of the two runs
    made separately, each with its rail evaluated afresh (to 1e-9 relative: the shared approach
    is integrated on the rigid-ground code path and the rows are the values at the plain-track
    run's positions, round-off ≈ 1e-11)."""
    from dataclasses import replace

    from bridgecheck.irregularity.metrics import vehicle_metrics
    from bridgecheck.irregularity.profile import as_rail_profile
    from bridgecheck.solvers import kernel

    b, tr = paper_bridge(), crh3(2)
    spec = IrregularitySpec(spectrum="german-low", wavelengths_m=(2.0, 80.0), samples=1, seed=4)
    st = SolverSettings(n_modes=3, time_step_s=2e-3, kernel="compiled")
    xr = path_range(b, tr, [60.0], spec, st)
    prof = spec.profile_for(0, *xr)
    calls = []
    real = kernel._evaluate_track
    monkeypatch.setattr(kernel, "_evaluate_track", lambda s, n: calls.append(n) or real(s, n))
    kernel._TRACK_MEMO.clear()
    shared = run_passage(b, tr, 60.0, prof, 150.0, st)
    assert len(calls) == 1
    kernel._TRACK_MEMO.clear()
    alone = run_passage(b, tr, 60.0, prof, 150.0, st, plain_track=False)  # the bridge alone
    track_st = replace(st, irregularity=as_rail_profile(prof), approach_m=150.0)
    distance = 60.0 * shared.on_bridge.window_s[1]
    kernel._TRACK_MEMO.clear()
    plain = vehicle_metrics(vbi.run_on_track(tr, 60.0, distance, track_st), tr)
    kernel._TRACK_MEMO.clear()
    assert len(calls) == 3
    assert shared.plain_track is not None
    for name in ("body_max_m_s2", "sperling", "wheel_unloading", "min_contact_force_n"):
        np.testing.assert_allclose(
            getattr(shared.on_bridge, name), getattr(alone.on_bridge, name), rtol=1e-9
        )
        np.testing.assert_allclose(
            getattr(shared.plain_track, name), getattr(plain, name), rtol=1e-9
        )
    assert shared.daf == pytest.approx(alone.daf, rel=1e-9)
