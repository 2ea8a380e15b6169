"""The compiled moving-load loops against the numpy path.

Both moving-load paths form every product and exponential alike; only the sums over the modes
are added in another order (and the fine nodes are first stepped, then the near-best ones
evaluated exactly), so every column agrees to a few 1e-15 (measured 2.6e-15 on the paper case,
HSLM-A1…A10 × 451 speeds); the bound is 1e-12 relative.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.analysis.sweeps import speed_grid, sweep_many
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers import moving_load_kernel as mk
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.kernel import KERNEL_ENV, compiled_available
from bridgecheck.testing.strategies import bridges, speeds_m_s, trains
from bridgecheck.units import kmh_to_ms

from _support.paper_case import paper_bridge

REL = 1e-12
#: ModalMaxima columns compared (every per-speed array)
COLUMNS = tuple(
    f.name
    for f in fields(ml.ModalMaxima)
    if f.name not in ("speeds_m_s", "spans", "piers", "static_displacement_m")
    and f.name not in ("n_modes", "n_acceleration_modes", "time_step_s")
)


def _both(bridge: Bridge, train: Train, speeds: np.ndarray, **kw: object) -> tuple:
    base = SolverSettings(keep_histories=False, **kw)  # type: ignore[arg-type]
    fast = ml.maxima_many(bridge, train, speeds, _with(base, "compiled"))
    ref = ml.maxima_many(bridge, train, speeds, _with(base, "numpy"))
    return fast, ref


def _with(s: SolverSettings, kernel: str) -> SolverSettings:
    from dataclasses import replace

    return replace(s, kernel=kernel)  # type: ignore[arg-type]


def _agree(fast: ml.ModalMaxima, ref: ml.ModalMaxima, skip: tuple[str, ...] = ()) -> None:
    assert fast.static_displacement_m == ref.static_displacement_m
    for name in COLUMNS:
        if name in skip:
            continue
        a, b = getattr(fast, name), getattr(ref, name)
        scale = np.maximum(np.abs(b), 1e-300)
        worst = float(np.max(np.abs(a - b) / scale)) if b.size else 0.0
        assert worst <= REL, (name, worst)


def _times_reach_maxima(
    bridge: Bridge, train: Train, fast: ml.ModalMaxima, st_: SolverSettings
) -> None:
    """Where a maximum is reached at several times (undamped free vibration, repeated
    vehicles) the time is decided by round-off: the compiled path's time must reach the
    maximum (exact solution evaluated there), not equal the numpy path's time."""
    for i, v in enumerate(fast.speeds_m_s):
        t = [fast.time_of_max_displacement_s[i], fast.time_of_max_acceleration_s[i]]
        y, _, acc = ml.evaluate_history(bridge, train, float(v), t, settings=st_)
        peak_y, peak_a = fast.max_displacement_m[i], fast.max_acceleration_m_s2[i]
        assert abs(y[0, 0]) == pytest.approx(peak_y, rel=1e-9, abs=1e-12 * peak_y)
        assert abs(acc[1, 0]) == pytest.approx(peak_a, rel=1e-9, abs=1e-12 * peak_a)


def test_numba_is_available() -> None:
    assert compiled_available()


@pytest.mark.parametrize("name", ["HSLM-A1", "HSLM-A10"])
def test_paper_span_hslm_both_paths(name: str) -> None:
    """The benchmark case (32 m paper span, 10 modes, 50–500 km/h at 1 km/h)."""
    bridge = paper_bridge(n_modes=10)
    fast, ref = _both(bridge, get_train(name), kmh_to_ms(speed_grid(50, 500, 1)))
    _agree(fast, ref)


def test_paper_span_all_modes_coarse_and_time_step() -> None:
    """Other settings: more modes, a given coarse step, a lower acceleration cut-off."""
    bridge = paper_bridge(n_modes=14)
    speeds = kmh_to_ms(np.arange(80.0, 480.0, 7.0))
    for kw in ({"time_step_s": 2e-3}, {"acceleration_cutoff_hz": 20.0}, {"n_modes": 3}):
        fast, ref = _both(bridge, get_train("HSLM-A4"), speeds, **kw)
        _agree(fast, ref)


def test_threads_give_the_same_numbers(monkeypatch: pytest.MonkeyPatch) -> None:
    """Speeds shared between threads: bit for bit the one-thread result."""
    bridge, train = paper_bridge(n_modes=10), get_train("HSLM-A7")
    speeds = kmh_to_ms(speed_grid(50, 500, 3))
    st_c = SolverSettings(keep_histories=False, kernel="compiled")
    monkeypatch.setattr(ml, "_threads", lambda n: 1)
    one = ml.maxima_many(bridge, train, speeds, st_c)
    monkeypatch.setattr(ml, "_threads", lambda n: min(3, n))
    three = ml.maxima_many(bridge, train, speeds, st_c)
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(one, name), getattr(three, name), err_msg=name)


def test_auto_follows_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """``kernel="auto"`` is the compiled path unless BRIDGECHECK_KERNEL=numpy."""
    st_auto = SolverSettings(keep_histories=False)
    monkeypatch.setenv(KERNEL_ENV, "numpy")
    assert not ml._use_compiled(st_auto)
    monkeypatch.delenv(KERNEL_ENV)
    assert ml._use_compiled(st_auto)
    assert not ml._use_compiled(SolverSettings(kernel="numpy"))


def test_sweep_rows_both_paths() -> None:
    """Through sweep_many: the same rows (columns within 1e-12, text columns equal)."""
    bridge = paper_bridge(n_modes=10)
    kmh = speed_grid(100, 400, 5)
    trains_ = [get_train("HSLM-A2"), get_train("HSLM-A9")]
    fast = sweep_many(bridge, trains_, kmh, settings=SolverSettings(kernel="compiled"))
    ref = sweep_many(
        bridge, trains_, kmh, settings=SolverSettings(kernel="numpy"), executor="serial"
    )
    assert list(fast.columns) == list(ref.columns)
    for col in fast.columns:
        if fast[col].dtype.kind == "f":
            np.testing.assert_allclose(fast[col], ref[col], rtol=REL, atol=0, err_msg=col)
        else:
            assert fast[col].equals(ref[col]), col


def test_warm_up_compiles_every_function() -> None:
    assert mk.warm_up() >= 0.0


@settings(max_examples=25, deadline=None)
@given(
    bridges(),
    trains(),
    st.lists(speeds_m_s(), min_size=1, max_size=6),
    st.integers(1, 12),
    st.one_of(st.none(), st.floats(10.0, 120.0)),
)
def test_random_cases_both_paths(bridge, train, speeds, n_modes, cutoff) -> None:
    """Hypothesis: random bridge, train, speeds, modes and acceleration cut-off; maxima and
    bounds within 1e-12, the times of the maxima reach the maxima (see _times_reach_maxima)."""
    kw = dict(n_modes=n_modes, acceleration_cutoff_hz=cutoff, free_vibration_s=0.2)
    fast, ref = _both(bridge, train, np.asarray(speeds, dtype=float), **kw)
    _agree(fast, ref, skip=("time_of_max_displacement_s", "time_of_max_acceleration_s"))
    _times_reach_maxima(bridge, train, fast, SolverSettings(**kw))  # type: ignore[arg-type]


def test_sweep_auto_decides_once_by_passages(monkeypatch: pytest.MonkeyPatch) -> None:
    """``kernel="auto"``: a small sweep runs the numpy path (no compiled-code start-up), a
    large one the compiled loops; the decision is the sweep's, the same on every executor."""
    from bridgecheck.analysis import sweeps

    bridge, trains_ = paper_bridge(n_modes=10), [get_train("HSLM-A3")]
    kmh = speed_grid(150, 250, 10)

    def run(kernel: str) -> object:
        st_ = SolverSettings(kernel=kernel)  # type: ignore[arg-type]
        return sweep_many(bridge, trains_, kmh, settings=st_, executor="serial")

    assert run("auto").equals(run("numpy"))
    monkeypatch.setattr(sweeps, "_COMPILED_MIN_PASSAGES", 5)
    assert run("auto").equals(run("compiled"))
    pool = sweep_many(bridge, trains_, kmh, settings=SolverSettings(), max_workers=2)
    assert pool.equals(run("compiled"))
