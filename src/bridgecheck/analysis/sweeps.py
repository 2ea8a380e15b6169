"""Speed sweeps: one passage per speed, as a pandas DataFrame, on any ``concurrent.futures``
executor.

The work is split into a *plan* of chunks (train, consecutive speeds) that depends only on the
inputs, never on the executor; each chunk is a pure, picklable function call; the results are put
back in plan order. A serial run and a process-pool run therefore give the same DataFrame bit for
bit (tested).

Resonance speeds for the refined grid: ``V_i = f1·d/i`` (paper eq. (15); EN 1991-2 6.4.6.2(3)),
from :mod:`bridgecheck.analysis.resonance` (the one implementation of eq. (15)).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from bridgecheck.analysis.resonance import MAX_ORDER, resonance_speed_kmh
from bridgecheck.analysis.span_columns import span_columns
from bridgecheck.errors import InputError, SolverError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.runtime.executors import process_pool, use_executor
from bridgecheck.solvers import solver_module
from bridgecheck.solvers.base import MODELS, SolverSettings
from bridgecheck.units import kmh_to_ms

__all__ = [
    "SWEEP_COLUMNS",
    "default_executor",
    "envelope",
    "refined_speed_grid",
    "speed_grid",
    "sweep",
    "sweep_many",
]

#: Columns every sweep DataFrame has (vbi adds max_body_acceleration_ms2, max_wheel_unloading;
#: a bridge of several spans adds the per-span and per-pier columns of
#: :mod:`bridgecheck.analysis.span_columns`).
SWEEP_COLUMNS: tuple[str, ...] = (
    "train",
    "model",
    "speed_kmh",
    "speed_m_s",
    "max_displacement_mm",
    "static_displacement_mm",
    "daf",
    "max_acceleration_ms2",
    "time_of_max_displacement_s",
    "time_of_max_acceleration_s",
)
_VEHICLE_COLUMNS = ("max_body_acceleration_ms2", "max_wheel_unloading")
#: Speeds per task: the exact modal moving load is vectorised over speeds (large chunks pay;
#: a task per train for up to 512 speeds).
_CHUNK = {"moving_load": 512}
#: Moving-load sweeps of at least this many passages run the compiled loops when
#: ``kernel="auto"`` (numpy path ≈ 0.33 ms, compiled ≈ 0.08 ms per HSLM passage on the 32 m
#: paper span; the compiled code costs ≈ 0.4 s once per process to load from the cache).
_COMPILED_MIN_PASSAGES = 2000
#: Time-stepped models integrate all speeds of a task as one batch with a common time step, so a
#: task costs about (steps of its slowest speed) × (per-step overhead + batch work): few, large,
#: contiguous chunks are cheapest. Each train's speeds are split into this many chunks (at least
#: _MIN_CHUNK speeds each) — a count fixed by the inputs, never by the executor, so results do
#: not depend on the number of workers. Measured (CRH3, 91 speeds, VBI, 5 modes, CPU time):
#: 8 speeds per chunk 10.8 s, 23 → 6.3 s, 91 → 4.6 s; identical results.
_TIME_STEPPED_CHUNKS = 4
_MIN_CHUNK = 16
_MAX_GRID = 1_000_000


# ---------------------------------------------------------------------------- speed grids
def speed_grid(from_kmh: float, to_kmh: float, step_kmh: float) -> NDArray[np.float64]:
    """Speeds from ``from_kmh`` to ``to_kmh`` inclusive every ``step_kmh`` [km/h].

    When the range is not a whole number of steps the end speed is appended, so both ends are
    always checked. Values are rounded to 1e-9 km/h to avoid float drift (50.000000000001).
    """
    a = v.speed_kmh("speeds.from_kmh", from_kmh)
    b = v.speed_kmh("speeds.to_kmh", to_kmh)
    h = v.positive("speeds.step_kmh", step_kmh, unit="km/h")
    if b < a:
        raise InputError("speeds.to_kmh", to_kmh, f"a speed ≥ from_kmh = {a:g} km/h")
    n = math.floor((b - a) / h + 1e-9)
    if n + 1 > _MAX_GRID:
        raise InputError(
            "speeds.step_kmh",
            step_kmh,
            f"a step giving at most {_MAX_GRID} speeds between {a:g} and {b:g} km/h",
        )
    grid = a + h * np.arange(n + 1)
    if b - grid[-1] > 1e-9 * max(1.0, b):
        grid = np.append(grid, b)
    return np.round(grid, 9)


def refined_speed_grid(
    from_kmh: float,
    to_kmh: float,
    step_kmh: float,
    *,
    first_frequency_hz: float,
    characteristic_length_m: float,
    fine_step_kmh: float | None = None,
    band: float = 0.05,
    orders: Iterable[int] = (1, 2, 3, 4),
) -> NDArray[np.float64]:
    """:func:`speed_grid` plus steps of ``fine_step_kmh`` (default step/5) within ±band·V_i of
    every resonance speed V_i = f1·d/i (paper eq. (15)) that lies in the range."""
    base = speed_grid(from_kmh, to_kmh, step_kmh)
    fine = (
        step_kmh / 5.0
        if fine_step_kmh is None
        else v.positive("speeds.fine_step_kmh", fine_step_kmh, unit="km/h")
    )
    bd = v.in_range("speeds.band", band, 0.0, 0.5, lo_open=True)
    f1 = v.positive("first_frequency_hz", first_frequency_hz, unit="Hz")
    d = v.positive("characteristic_length_m", characteristic_length_m, unit="m")
    parts = [base]
    for i in orders:
        vr = resonance_speed_kmh(f1, d, v.integer("orders[]", i, 1, MAX_ORDER))
        lo, hi = max(base[0], vr * (1 - bd)), min(base[-1], vr * (1 + bd))
        if hi < lo:
            continue
        n = math.floor((hi - lo) / fine + 1e-9)
        parts.append(lo + fine * np.arange(n + 1))
        parts.append(np.array([vr]) if base[0] <= vr <= base[-1] else np.array([]))
    grid = np.unique(np.round(np.concatenate(parts), 9)).astype(np.float64)
    if grid.size > _MAX_GRID:
        raise InputError("speeds.fine_step_kmh", fine, f"a step giving at most {_MAX_GRID} speeds")
    return grid


# ---------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class _Task:
    order: int
    bridge: Bridge
    train: Train
    speeds_kmh: tuple[float, ...]
    model: str
    settings: SolverSettings


#: Columns that must be finite in every sweep row (vbi: also the vehicle columns).
_FINITE_COLUMNS = ("max_displacement_mm", "static_displacement_mm", "daf", "max_acceleration_ms2")


def _run_task(task: _Task) -> dict[str, Any]:
    """The sweep rows of one chunk; SolverError if any result is not finite (never NaN rows)."""
    cols = _solve_task(task)
    names = _FINITE_COLUMNS + (_VEHICLE_COLUMNS if task.model == "vbi" else ())
    for name in names:
        vals = np.asarray(cols.get(name, ()), dtype=float)
        bad = ~np.isfinite(vals)
        if np.any(bad):
            sp = np.asarray(cols["speed_kmh"], dtype=float)[bad]
            raise SolverError(
                f"{task.model} solve of train {task.train.name!r} gave a non-finite "
                f"{name} at {sp.size} speed(s), first {sp[0]:.6g} km/h; refusing "
                "to report it"
            )
        if name == "static_displacement_mm" and np.any(vals <= 0):
            raise SolverError(
                f"train {task.train.name!r}: static midspan displacement is not "
                "positive, so the DAF is undefined"
            )
    return cols


def _solve_task(task: _Task) -> dict[str, Any]:
    """Pure function: the sweep rows of one chunk, as column arrays."""
    speeds_kmh = np.asarray(task.speeds_kmh, dtype=float)
    speeds = np.asarray(kmh_to_ms(speeds_kmh))
    st = task.settings
    mod = solver_module(task.model, st)
    cols: dict[str, Any] = {"speed_kmh": speeds_kmh, "speed_m_s": speeds}
    if task.model == "moving_load" and st.discretisation == "modal" and hasattr(mod, "maxima_many"):
        mx = mod.maxima_many(task.bridge, task.train, speeds, st)
        dmax = mx.max_displacement_m
        stat = np.full(speeds.size, mx.static_displacement_m)
        cols.update(
            max_displacement_mm=dmax * 1e3,
            static_displacement_mm=stat * 1e3,
            daf=dmax / stat,
            max_acceleration_ms2=mx.max_acceleration_m_s2,
            time_of_max_displacement_s=mx.time_of_max_displacement_s,
            time_of_max_acceleration_s=mx.time_of_max_acceleration_s,
        )
        cols.update(span_columns(mx.spans, mx.piers))
        return cols
    many = getattr(mod, "solve_many", None)
    if many is not None:
        res = list(many(task.bridge, task.train, speeds, st))
    else:
        res = [mod.solve(task.bridge, task.train, float(s), st) for s in speeds]
    dmax = np.array([r.max_displacement_m for r in res])
    stat = np.array([r.static_displacement_m for r in res])
    cols.update(
        max_displacement_mm=dmax * 1e3,
        static_displacement_mm=stat * 1e3,
        daf=dmax / stat,
        max_acceleration_ms2=np.array([r.max_acceleration_m_s2 for r in res]),
        time_of_max_displacement_s=np.array([r.time_of_max_displacement_s for r in res]),
        time_of_max_acceleration_s=np.array([r.time_of_max_acceleration_s for r in res]),
    )
    cols.update(span_columns([r.spans for r in res], [r.piers for r in res]))
    if task.model in ("vbi", "sprung_mass"):
        body, unload = [], []
        P = task.train.loads_n
        for r in res:
            b_val, u_val = math.nan, math.nan
            if r.vehicle is not None:
                ba = np.asarray(r.vehicle.body_acceleration_m_s2)
                if ba.size:
                    b_val = float(np.max(np.abs(ba)))
                cf = np.asarray(r.vehicle.contact_force_n)
                if cf.size:
                    u_val = float(np.max((P[None, :] - cf) / P[None, :]))
            if math.isnan(b_val) and "max_body_acceleration_m_s2" in r.info:
                b_val = float(np.max(np.abs(np.asarray(r.info["max_body_acceleration_m_s2"]))))
            if math.isnan(u_val) and "max_wheel_unloading_ratio" in r.info:
                u_val = float(np.asarray(r.info["max_wheel_unloading_ratio"], dtype=float))
            body.append(b_val)
            unload.append(u_val)
        if task.model == "vbi" or not all(math.isnan(x) for x in unload):
            cols["max_body_acceleration_ms2"] = np.array(body)
            cols["max_wheel_unloading"] = np.array(unload)
    return cols


def _plan(
    bridge: Bridge,
    trains: Sequence[Train],
    speeds_kmh: NDArray[np.float64],
    model: str,
    settings: SolverSettings,
    chunk_size: int | None,
) -> list[_Task]:
    if chunk_size is not None:
        size = v.integer("chunk_size", chunk_size, 1, 10**6)
    elif model in _CHUNK and settings.discretisation == "modal":
        size = _CHUNK[model]
    else:
        size = max(_MIN_CHUNK, -(-speeds_kmh.size // _TIME_STEPPED_CHUNKS))
    tasks: list[_Task] = []
    for tr in trains:
        for s in range(0, speeds_kmh.size, size):
            tasks.append(
                _Task(
                    len(tasks),
                    bridge,
                    tr,
                    tuple(float(x) for x in speeds_kmh[s : s + size]),
                    model,
                    settings,
                )
            )
    return tasks


def default_executor(max_workers: int | None = None) -> ProcessPoolExecutor:
    """The local process pool (:func:`bridgecheck.runtime.executors.process_pool`): one worker
    per core unless ``max_workers``, each pinned to one BLAS/OpenMP thread. The caller shuts it
    down (:func:`bridgecheck.runtime.executors.stop_pool`)."""
    if max_workers is not None:
        v.integer("max_workers", max_workers, 1, 1024)
    return process_pool(max_workers)


def _check_speeds(speeds_kmh: ArrayLike) -> NDArray[np.float64]:
    """The speeds [km/h] as a flat float array, each checked (a float array inside the
    limits at once)."""
    if isinstance(speeds_kmh, np.ndarray) and speeds_kmh.dtype == np.float64:
        flat = speeds_kmh.ravel()
        if flat.size and np.all((flat > 0.0) & (flat <= v.SPEED_LIMIT_KMH)):
            return flat.copy()
    arr = np.atleast_1d(np.asarray(speeds_kmh, dtype=object)).ravel()
    if arr.size == 0:
        raise InputError("speeds_kmh", "[]", "at least one speed (km/h)")
    out = np.empty(arr.size)
    for i, x in enumerate(arr):
        val = x.item() if isinstance(x, np.generic) else x
        out[i] = v.speed_kmh(f"speeds_kmh[{i}]", val)
    return out


def sweep_many(
    bridge: Bridge,
    trains: Sequence[Train],
    speeds_kmh: ArrayLike,
    model: str = "moving_load",
    settings: SolverSettings | None = None,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    serial: bool = False,
    max_workers: int | None = None,
    chunk_size: int | None = None,
) -> pd.DataFrame:
    """Sweep several trains over ``speeds_kmh``; rows ordered train by train, speed by speed.

    Args:
        executor: a ``concurrent.futures.Executor`` (used, not shut down), ``"serial"`` (in this
            process), or None → a process pool with ``max_workers`` (default all cores) unless
            ``serial`` is true.
        progress: optional ``callable(done_tasks, total_tasks)`` called as chunks complete.
        chunk_size: speeds per task (default by model); part of the plan, so results never
            depend on the executor.
    """
    trains = _check_inputs(bridge, trains, model)
    st = _sweep_settings(settings)
    solver_module(model, st)  # fail early on an unknown combination
    kmh = _check_speeds(speeds_kmh)
    st = _moving_load_kernel(st, model, len(trains) * kmh.size)
    tasks = _plan(bridge, trains, kmh, model, st, chunk_size)
    ex = _executor_argument(executor, serial)
    if ex is None and len(tasks) == 1:
        ex = "serial"
    results = _run_tasks(tasks, ex, max_workers, progress)
    return _assemble(tasks, results, model)


def _moving_load_kernel(st: SolverSettings, model: str, passages: int) -> SolverSettings:
    """``kernel="auto"`` of an exact modal moving-load sweep, decided once for the sweep (so
    every task and executor runs the same path): the compiled loops from
    :data:`_COMPILED_MIN_PASSAGES` passages, below that the numpy path, whose total is then
    less than the one-off start of the compiled code in a new process (numba ≈ 0.4 s)."""
    if model != "moving_load" or st.discretisation != "modal" or st.kernel != "auto":
        return st
    from bridgecheck.solvers.kernel import use_compiled

    fast = use_compiled("auto") and passages >= _COMPILED_MIN_PASSAGES
    return replace(st, kernel="compiled" if fast else "numpy")


def _check_inputs(bridge: Bridge, trains: Sequence[Train], model: str) -> list[Train]:
    """The bridge, the trains (at least one) and the model name, each checked; the trains as a
    list."""
    if not isinstance(bridge, Bridge):
        raise InputError("bridge", type(bridge).__name__, "a bridgecheck.Bridge")
    out = list(trains)
    if not out:
        raise InputError("trains", "[]", "at least one train")
    for i, tr in enumerate(out):
        if not isinstance(tr, Train):
            raise InputError(f"trains[{i}]", type(tr).__name__, "a bridgecheck Train")
    v.string("model", model, choices=MODELS)
    return out


def _sweep_settings(settings: SolverSettings | None) -> SolverSettings:
    """The solver settings of a sweep: maxima only (histories are never kept)."""
    st = SolverSettings(keep_histories=False) if settings is None else settings
    if not isinstance(st, SolverSettings):
        raise InputError("settings", type(st).__name__, "a SolverSettings instance")
    return replace(st, keep_histories=False) if st.keep_histories else st


def _executor_argument(executor: Executor | str | None, serial: bool) -> Executor | str | None:
    """``"serial"``, an Executor, or None (a pool made here); anything else is refused."""
    allowed = "'serial', None or a concurrent.futures.Executor"
    if isinstance(executor, str):
        if executor != "serial":
            raise InputError("executor", executor, allowed)
        return "serial"
    if executor is not None and not isinstance(executor, Executor):
        raise InputError("executor", type(executor).__name__, allowed)
    return "serial" if serial else executor


def _run_tasks(
    tasks: list[_Task],
    executor: Executor | str | None,
    max_workers: int | None,
    progress: Callable[[int, int], None] | None,
) -> list[dict[str, Any]]:
    """The columns of every task, in plan order, in this process (``"serial"``) or on the
    executor (None: a process pool of ``max_workers``)."""
    total = len(tasks)
    if executor == "serial":
        out = []
        for k, task in enumerate(tasks):
            out.append(_run_task(task))
            if progress is not None:
                progress(k + 1, total)
        return out
    if max_workers is not None and executor is None:
        v.integer("max_workers", max_workers, 1, 1024)
    results: list[dict[str, Any] | None] = [None] * total
    with use_executor(executor, max_workers) as ex:
        assert isinstance(ex, Executor)  # "serial" was handled above
        futs = {ex.submit(_run_task, task): task.order for task in tasks}
        for done, fut in enumerate(as_completed(futs), start=1):
            results[futs[fut]] = fut.result()
            if progress is not None:
                progress(done, total)
    assert all(r is not None for r in results)
    return [r for r in results if r is not None]


def _assemble(tasks: list[_Task], results: list[dict[str, Any]], model: str) -> pd.DataFrame:
    """One DataFrame: a row per train and speed, the sweep columns first."""
    frames = []
    for task, cols in zip(tasks, results, strict=True):
        df = pd.DataFrame(cols)
        df.insert(0, "model", model)
        df.insert(0, "train", task.train.name)
        frames.append(df)
    out = pd.concat(frames, ignore_index=True)
    extra = [c for c in out.columns if c not in SWEEP_COLUMNS]
    return out[list(SWEEP_COLUMNS) + extra]


def sweep(
    bridge: Bridge,
    train: Train,
    speeds_kmh: ArrayLike,
    model: str = "moving_load",
    settings: SolverSettings | None = None,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    serial: bool = False,
    max_workers: int | None = None,
    chunk_size: int | None = None,
) -> pd.DataFrame:
    """One row per speed for one train (see :func:`sweep_many` for the arguments).

    Columns: train, model, speed_kmh, speed_m_s, max_displacement_mm, static_displacement_mm,
    daf (= max dynamic / max static midspan displacement), max_acceleration_ms2,
    time_of_max_displacement_s, time_of_max_acceleration_s; vbi adds max_body_acceleration_ms2
    and max_wheel_unloading (ΔP/P = max over axles and time of (P − F_contact)/P). A bridge of
    several spans adds ``span_k_*`` and ``pier_k_*`` columns
    (:mod:`bridgecheck.analysis.span_columns`); the columns above are then the governing values.
    """
    return sweep_many(
        bridge,
        [train],
        speeds_kmh,
        model,
        settings,
        executor,
        progress,
        serial=serial,
        max_workers=max_workers,
        chunk_size=chunk_size,
    )


def envelope(df: pd.DataFrame) -> pd.DataFrame:
    """Per train (and model): maxima over the sweep and the governing speed of each.

    Columns: train, model, max_displacement_mm, speed_at_max_displacement_kmh, max_daf,
    speed_at_max_daf_kmh, max_acceleration_ms2, speed_at_max_acceleration_kmh (and the vehicle
    columns with their speeds when present). NaN values are ignored.
    """
    need = {"train", "model", "speed_kmh", "max_displacement_mm", "daf", "max_acceleration_ms2"}
    missing = sorted(need - set(df.columns))
    if missing:
        raise InputError(
            "sweep DataFrame",
            f"missing columns {missing}",
            "a DataFrame from bridgecheck.analysis.sweeps.sweep",
        )
    quantities = [
        ("max_displacement_mm", "max_displacement_mm", "displacement"),
        ("max_daf", "daf", "daf"),
        ("max_acceleration_ms2", "max_acceleration_ms2", "acceleration"),
    ]
    for c, short in zip(_VEHICLE_COLUMNS, ("body_acceleration", "wheel_unloading"), strict=True):
        if c in df.columns:
            quantities.append((c, c, short))
    rows = []
    for (train, model), g in df.groupby(["train", "model"], sort=False):
        row: dict[str, Any] = {"train": train, "model": model}
        for out_name, col, short in quantities:
            vals = g[col].to_numpy(dtype=float)
            if np.all(np.isnan(vals)):
                row[out_name], row[f"speed_at_max_{short}_kmh"] = math.nan, math.nan
                continue
            k = int(np.nanargmax(vals))
            row[out_name] = float(vals[k])
            row[f"speed_at_max_{short}_kmh"] = float(g["speed_kmh"].iloc[k])
        rows.append(row)
    return pd.DataFrame(rows)
