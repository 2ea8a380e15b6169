"""Hypothesis properties of the exact modal moving-load solver and of the sweep engine.

Strategies come from :mod:`bridgecheck.testing.strategies` (the ones users get). Each property
would fail for a plausible bug: wrong load scaling, state not carried across events, response
before the train arrives, asymmetric forcing, executor-dependent results.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from bridgecheck.analysis.sweeps import sweep_many
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.testing.strategies import bridges, speeds_m_s, trains

NOHIST = SolverSettings(keep_histories=False)


def _times(bridge, train, speed, n=400):
    t_end = (train.length_m + bridge.span_m) / speed + 2.0 / bridge.first_frequency_hz
    return np.linspace(-0.2 * t_end, t_end, n)


@given(bridges(), trains(), speeds_m_s(), st.floats(0.1, 4.0))
def test_linear_in_axle_load(bridge, train, speed, factor) -> None:
    """Scaling every axle load by f scales maxima and histories by f (1e-9 relative: rounding
    of the same arithmetic; maxima located by the same refinement)."""
    r1 = ml.solve(bridge, train, speed, NOHIST)
    r2 = ml.solve(bridge, train.scaled_loads(factor), speed, NOHIST)
    assert math.isclose(r2.max_displacement_m, factor * r1.max_displacement_m, rel_tol=1e-9)
    assert math.isclose(
        r2.max_acceleration_m_s2, factor * r1.max_acceleration_m_s2, rel_tol=1e-9, abs_tol=1e-15
    )
    t = _times(bridge, train, speed)
    y1 = ml.evaluate_history(bridge, train, speed, t)[0]
    y2 = ml.evaluate_history(bridge, train.scaled_loads(factor), speed, t)[0]
    assert np.allclose(y2, factor * y1, rtol=1e-9, atol=1e-12 * np.abs(y2).max())


@given(bridges(), trains(max_axles=4), trains(max_axles=4), speeds_m_s(), st.floats(0.5, 60.0))
def test_superposition_of_two_trains(bridge, a, b, speed, gap) -> None:
    """The response to train A followed (gap metres behind its first axle) by train B equals
    y_A(t) + y_B(t − gap/v): linear superposition with B's clock shifted. 1e-9 of the peak: the
    event state is propagated exactly, so only rounding differs."""
    pa, pb = a.positions_m, b.positions_m + gap
    allp = np.concatenate([pa, pb])
    assume(np.min(np.abs(pa[:, None] - pb[None, :])) > 1e-3)
    order = np.argsort(allp)
    merged = Train.from_axles("A+B", allp[order], np.concatenate([a.loads_n, b.loads_n])[order])
    t = _times(bridge, merged, speed)
    y = ml.evaluate_history(bridge, merged, speed, t)[0]
    ya = ml.evaluate_history(bridge, a, speed, t)[0]
    yb = ml.evaluate_history(bridge, b, speed, t - gap / speed)[0]
    peak = max(np.abs(y).max(), 1e-300)
    assert np.abs(y - ya - yb).max() <= 1e-9 * peak


@given(bridges(), trains(), speeds_m_s())
def test_causality(bridge, train, speed) -> None:
    """Nothing moves before the first axle reaches the bearing (t < 0): exactly zero; at t = 0
    the state is zero up to rounding of the particular/homogeneous cancellation (1e-12 of the
    static deflection, per second for the velocity); the maximum occurs at t ≥ 0."""
    t = np.linspace(-5.0, 0.0, 50, endpoint=False)
    y, vel, acc = ml.evaluate_history(bridge, train, speed, t)
    assert np.all(y == 0.0) and np.all(vel == 0.0) and np.all(acc == 0.0)
    y0, v0, _ = ml.evaluate_history(bridge, train, speed, [0.0])
    stat = bridge.max_static_deflection(train)[0]
    assert abs(y0[0, 0]) <= 1e-12 * stat and abs(v0[0, 0]) <= 1e-12 * stat * speed
    r = ml.solve(bridge, train, speed, NOHIST)
    assert r.time_of_max_displacement_s >= 0.0


@given(bridges(damping=(0.0, 0.0)), trains(max_axles=6), speeds_m_s())
def test_mirror_symmetry_undamped_residual_vibration(bridge, train, speed) -> None:
    """A train and its mirror force every mode with time-reversed loads,
    F'_n(t* − t) = (−1)^{n+1} F_n(t) (t* = time the last axle leaves); undamped, the residual
    free vibration amplitude |∫F e^{iωt}dt|/ω is therefore the same for both (one mode,
    amplitude √(y² + (ẏ/ω)²) after t*). Also the static maxima agree exactly (1e-12).
    Tolerance 1e-8 of the amplitude (plus 1e-6 of the static deflection for near-cancellation
    cases): two exact evaluations, rounding only."""
    st1 = SolverSettings(n_modes=1)
    mir = train.mirrored()
    t_star = (train.length_m + bridge.span_m) / speed
    t = np.array([t_star + 0.1, t_star + 0.37])
    w = bridge.circular_frequency(1)
    amps = []
    for tr in (train, mir):
        y, v, _ = ml.evaluate_history(bridge, tr, speed, t, settings=st1)
        amps.append(np.hypot(y[:, 0], v[:, 0] / w))
    stat = bridge.max_static_deflection(train)[0]
    assert np.allclose(amps[0], amps[1], rtol=1e-8, atol=1e-6 * stat)
    assert np.allclose(amps[0][0], amps[0][1], rtol=1e-9, atol=1e-9 * stat)  # undamped: constant
    assert math.isclose(bridge.max_static_deflection(mir)[0], stat, rel_tol=1e-12)


@given(bridges(damping=(0.0, 0.0)), trains(max_axles=4), speeds_m_s())
def test_energy_conserved_in_undamped_free_vibration(bridge, train, speed) -> None:
    """After the train has left an undamped bridge, each mode keeps ω²q² + q̇² constant; with one
    mode the midspan y² + (ẏ/ω)² is constant (1e-9: exact solution, rounding only)."""
    st1 = SolverSettings(n_modes=1)
    t_star = (train.length_m + bridge.span_m) / speed
    t = t_star + np.linspace(0.0, 3.0, 25)
    y, v, _ = ml.evaluate_history(bridge, train, speed, t, settings=st1)
    e = y[:, 0] ** 2 + (v[:, 0] / bridge.circular_frequency(1)) ** 2
    assert np.allclose(e, e[0], rtol=1e-9, atol=1e-12 * bridge.max_static_deflection(train)[0] ** 2)


@settings(max_examples=20)
@given(bridges(), trains(), speeds_m_s())
def test_reported_maximum_bounds_dense_samples(bridge, train, speed) -> None:
    """The maximum is never below any sample of the exact history (fine 20 µs grid) and exceeds
    the sampled maximum by no more than the sampling error of that grid plus the reported
    bound (the engine refines peaks between samples)."""
    r = ml.solve(bridge, train, speed, NOHIST)
    t_end = (train.length_m + bridge.span_m) / speed + 2.0 / bridge.first_frequency_hz
    t = np.arange(0.0, t_end, 2e-5)
    y = ml.evaluate_history(bridge, train, speed, t)[0][:, 0]
    ymax = np.abs(y).max()
    assert r.max_displacement_m >= ymax * (1 - 1e-12)
    f_top = bridge.frequency_hz(bridge.n_modes)
    sampling = (math.pi * f_top * 2e-5) ** 2  # relative error of a sampled sine peak
    assert (
        r.max_displacement_m
        <= ymax * (1 + sampling + 1e-9) + r.info["max_displacement_error_bound_m"]
    )


@settings(max_examples=3)
@given(bridges(max_modes=3), trains(max_axles=5), trains(max_axles=5))
def test_serial_sweep_equals_process_pool(bridge, a, b) -> None:
    """Same plan, same pure tasks: a serial sweep and a 2-worker process pool give the same
    DataFrame bit for bit."""
    b = Train.from_axles("other", b.positions_m, b.loads_n)
    kmh = np.linspace(80.0, 300.0, 12)
    ser = sweep_many(bridge, [a, b], kmh, executor="serial", chunk_size=5)
    par = sweep_many(bridge, [a, b], kmh, max_workers=2, chunk_size=5)
    pd.testing.assert_frame_equal(ser, par, check_exact=True)
