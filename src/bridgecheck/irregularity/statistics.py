"""Irregular-track VBI over samples and speeds: the vehicle figures and their statistics.

:func:`run_samples` runs, for every profile of an :class:`~.spec.IrregularitySpec` (N samples
of a spectrum, or one measured profile) and every speed, one VBI passage over the bridge and —
for the comparison — the same cars over the same rail on plain track
(same speed, approach, time step and end; :func:`bridgecheck.solvers.vbi.solve_with_track`,
which integrates the approach the two runs share once), and keeps the figures of
:func:`~.metrics.vehicle_metrics` for both.

- **Same phases for every speed.** Sample i is one rail (seed + i, generated once over the
  range every speed's path needs, :func:`path_range`); every speed runs on it.
- **Per speed**: its own approach (:meth:`~.spec.IrregularitySpec.approach_for`) and the
  solvers' automatic time step for that speed (it resolves v/λ_min with 20 steps per period).
- **Executors.** Work goes to a :class:`concurrent.futures.Executor` in tasks of one sample ×
  a block of speeds; each task is a pure function of its pickled inputs (the sample is
  regenerated from its seed in the worker), so serial and pool runs give the same numbers
  bit for bit (tested).
- **Statistics** (:class:`SampleStatistics`) per speed and quantity over the samples: mean,
  sample standard deviation (n − 1), coefficient of variation std/mean, the standard error of
  the mean std/√n, the 95th percentile (:data:`PERCENTILE`; numpy's linear interpolation
  between order statistics — with 20 samples it lies between the two largest, so treat it as
  indicative; percentiles need ≥ 50 samples) and the extremes; ``where`` is ``"bridge"``,
  ``"track"`` (plain track) or ``"ratio"`` (bridge/track of each sample).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.irregularity.metrics import VehicleMetrics, vehicle_metrics
from bridgecheck.irregularity.profile import Profile, as_rail_profile
from bridgecheck.irregularity.spec import IrregularitySpec
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.units import ms_to_kmh

__all__ = [
    "PERCENTILE",
    "QUANTITIES",
    "PassageResult",
    "SampleStatistics",
    "path_range",
    "run_passage",
    "run_samples",
]

Array = NDArray[np.float64]

#: The high percentile of the statistics [%].
PERCENTILE = 95.0
#: Vehicle quantities of the statistics (``VehicleMetrics.summary`` keys) and the bridge's own.
QUANTITIES: tuple[str, ...] = (
    "body_acceleration_m_s2",
    "body_acceleration_lowpass_m_s2",
    "sperling",
    "wheel_unloading",
    "contact_loss",
)
BRIDGE_QUANTITIES: tuple[str, ...] = ("daf", "deck_acceleration_m_s2")
WHERE: tuple[str, ...] = ("bridge", "track", "ratio")
#: Margin added to each end of the sampled range [m] (the last step may pass the end by v·Δt).
_RANGE_MARGIN_M = 2.0


@dataclass(frozen=True, eq=False)
class PassageResult:
    """One sample at one speed: the vehicle figures on the bridge and on plain track.

    Attributes:
        sample: index of the profile. seed: its seed (None: a measured profile).
        speed_m_s: speed. approach_m: track run before the entry support.
        on_bridge, plain_track: :class:`VehicleMetrics` (plain_track None when not run).
        daf: midspan dynamic coefficient of the irregular-track passage.
        deck_acceleration_m_s2: peak deck acceleration of that passage.
        time_step_s, n_steps: of the passage.
    """

    sample: int
    seed: int | None
    speed_m_s: float
    approach_m: float
    on_bridge: VehicleMetrics
    plain_track: VehicleMetrics | None
    daf: float
    deck_acceleration_m_s2: float
    time_step_s: float
    n_steps: int


# ------------------------------------------------------------------------------ one passage
def _free_vibration_s(bridge: Bridge, settings: SolverSettings) -> float:
    from bridgecheck.solvers.discretisation import make_basis
    from bridgecheck.solvers.passages import free_vibration_time

    return free_vibration_time(make_basis(bridge, settings), settings)


def _deck_length_m(bridge: Bridge, settings: SolverSettings) -> float:
    from bridgecheck.solvers.discretisation import make_basis

    return float(make_basis(bridge, settings).length_m)


def path_range(
    bridge: Bridge,
    train: Train,
    speeds_m_s: Sequence[float],
    spec: IrregularitySpec,
    settings: SolverSettings | None = None,
) -> tuple[float, float]:
    """The rail every passage of :func:`run_samples` runs on: from the last axle at the start
    of the longest approach to the first axle at the end of the fastest run (deck, train and
    free vibration), with a 2 m margin at each end [m]."""
    st = SolverSettings() if settings is None else settings
    v = np.asarray(speeds_m_s, dtype=float)
    approach = max(spec.approach_for(train, float(s)) for s in v)
    free = _free_vibration_s(bridge, st)
    x_from = -approach - train.length_m - _RANGE_MARGIN_M
    x_to = _deck_length_m(bridge, st) + train.length_m + float(v.max()) * free + _RANGE_MARGIN_M
    return x_from, x_to


def run_passage(
    bridge: Bridge,
    train: Train,
    speed_m_s: float,
    profile: Profile,
    approach_m: float,
    settings: SolverSettings,
    *,
    plain_track: bool = True,
    sample: int = 0,
    seed: int | None = None,
) -> PassageResult:
    """One VBI passage on ``profile`` and, with ``plain_track``, the same on rigid ground
    (:func:`bridgecheck.solvers.vbi.solve_with_track`: the approach, the same in both runs, is
    integrated once)."""
    from bridgecheck.solvers import vbi

    st = replace(
        settings, irregularity=as_rail_profile(profile), approach_m=approach_m, keep_histories=True
    )
    off: Response | None = None
    if plain_track:
        on, off = vbi.solve_with_track(bridge, train, speed_m_s, st)
    else:
        on = vbi.solve(bridge, train, speed_m_s, st)
    return PassageResult(
        sample=sample,
        seed=seed,
        speed_m_s=float(speed_m_s),
        approach_m=float(approach_m),
        on_bridge=vehicle_metrics(on, train),
        plain_track=None if off is None else vehicle_metrics(off, train),
        daf=float(on.daf),
        deck_acceleration_m_s2=float(on.max_acceleration_m_s2),
        time_step_s=float(on.info["time_step_s"]),  # type: ignore[arg-type]  # info is dict[str, object]; the solvers put a float here
        n_steps=int(on.info["n_steps"]),  # type: ignore[call-overload]  # an int from the solvers
    )


def _task(
    bridge: Bridge,
    train: Train,
    spec: IrregularitySpec,
    settings: SolverSettings,
    index: int,
    speeds: tuple[float, ...],
    x_range: tuple[float, float],
    plain_track: bool,
) -> list[PassageResult]:
    """One sample × a block of speeds (runs in a worker: regenerates the sample)."""
    profile = spec.profile_for(index, *x_range)
    seed = spec.seeds[index]
    return [
        run_passage(
            bridge,
            train,
            v,
            profile,
            spec.approach_for(train, v),
            settings,
            plain_track=plain_track,
            sample=index,
            seed=seed,
        )
        for v in speeds
    ]


# ---------------------------------------------------------------------------- the samples
def _blocks(speeds: tuple[float, ...], n_samples: int) -> list[tuple[float, ...]]:
    """Speed blocks: all speeds per task when there are ≥ 4 samples, else ≈ 8 tasks in all."""
    per = max(1, math.ceil(8 / n_samples))
    size = max(1, math.ceil(len(speeds) / per))
    return [speeds[i : i + size] for i in range(0, len(speeds), size)]


def run_samples(
    bridge: Bridge,
    train: Train,
    speeds_m_s: ArrayLike,
    spec: IrregularitySpec,
    settings: SolverSettings | None = None,
    executor: Executor | str | None = "serial",
    *,
    plain_track: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> SampleStatistics:
    """Every sample of ``spec`` at every speed, on the bridge and on plain track (module
    docstring). ``executor``: an Executor, ``"serial"``, or None (a process pool owned here)."""
    from bridgecheck.runtime.executors import SerialExecutor, use_executor
    from bridgecheck.solvers.passages import check_speeds

    if not train.has_vehicle_data:
        raise InputError(
            f"train[{train.name}]", "(axle loads only)", "a train of 10-DOF cars (VBI)"
        )
    st = SolverSettings() if settings is None else settings
    speeds = tuple(float(s) for s in check_speeds(speeds_m_s))
    x_range = path_range(bridge, train, speeds, spec, st)
    blocks = _blocks(speeds, spec.n_samples)
    jobs = [(i, b) for i in range(spec.n_samples) for b in blocks]
    ex_arg: Executor | str | None = SerialExecutor() if executor == "serial" else executor
    results: list[list[PassageResult]] = [[] for _ in range(spec.n_samples)]
    with use_executor(ex_arg) as ex:
        assert isinstance(ex, Executor)
        futures = [
            ex.submit(_task, bridge, train, spec, st, i, b, x_range, plain_track) for i, b in jobs
        ]
        for done, ((i, _), fut) in enumerate(zip(jobs, futures, strict=True), 1):
            results[i].extend(fut.result())
            if progress is not None:
                progress(done, len(jobs))
    return SampleStatistics(
        speeds_m_s=np.array(speeds),
        seeds=spec.seeds,
        description=spec.describe(),
        x_range_m=x_range,
        results=tuple(tuple(r) for r in results),
    )


# ----------------------------------------------------------------------------- statistics
def _stats(values: Array) -> dict[str, float]:
    """Statistics of one speed's values over the samples (module docstring)."""
    n = values.size
    mean = float(values.mean())
    std = float(values.std(ddof=1)) if n > 1 else math.nan
    return {
        "n": float(n),
        "mean": mean,
        "std": std,
        "cov": std / mean if n > 1 and mean != 0 else math.nan,
        "std_error": std / math.sqrt(n) if n > 1 else math.nan,
        "p95": float(np.percentile(values, PERCENTILE)),
        "min": float(values.min()),
        "max": float(values.max()),
    }


@dataclass(frozen=True, eq=False)
class SampleStatistics:
    """The results of :func:`run_samples`: ``results[sample][speed]`` and their statistics.

    Attributes:
        speeds_m_s: the speeds, in the order of each sample's results.
        seeds: seed of each sample (None: a measured profile).
        description: the rail (``IrregularitySpec.describe``).
        x_range_m: the range of x every profile covers.
        results: :class:`PassageResult` per sample and speed.
    """

    speeds_m_s: Array
    seeds: tuple[int | None, ...]
    description: str
    x_range_m: tuple[float, float]
    results: tuple[tuple[PassageResult, ...], ...]

    @property
    def n_samples(self) -> int:
        return len(self.results)

    @property
    def has_plain_track(self) -> bool:
        return all(r.plain_track is not None for rs in self.results for r in rs)

    def values(self, quantity: str, where: str = "bridge") -> Array:
        """(n_samples, n_speeds) values of ``quantity`` (:data:`QUANTITIES` or
        :data:`BRIDGE_QUANTITIES`) ``where`` = bridge, track or ratio (bridge/track)."""
        if where not in WHERE:
            raise InputError("where", where, "one of " + ", ".join(WHERE))
        if quantity in BRIDGE_QUANTITIES:
            if where != "bridge":
                raise InputError("where", where, f"'bridge' for {quantity}")
            key = "deck_acceleration_m_s2" if quantity != "daf" else "daf"
            return np.array([[getattr(r, key) for r in rs] for rs in self.results])
        if quantity not in QUANTITIES:
            raise InputError(
                "quantity", quantity, "one of " + ", ".join(QUANTITIES + BRIDGE_QUANTITIES)
            )
        if where == "ratio":
            return self.values(quantity, "bridge") / self.values(quantity, "track")
        return np.array([[_figures(r, where)[quantity] for r in rs] for rs in self.results])

    def statistic(self, quantity: str, stat: str, where: str = "bridge") -> Array:
        """Per speed: ``stat`` ∈ mean, std, cov, std_error, p95, min, max of ``quantity``."""
        vals = self.values(quantity, where)
        out = [_stats(vals[:, j]) for j in range(vals.shape[1])]
        if stat not in out[0]:
            raise InputError("stat", stat, "one of " + ", ".join(k for k in out[0] if k != "n"))
        return np.array([o[stat] for o in out])

    def summary(self) -> pd.DataFrame:
        """One row per speed, quantity and place with every statistic."""
        rows: list[dict[str, Any]] = []
        places = WHERE if self.has_plain_track else ("bridge",)
        for where in places:
            names = QUANTITIES + (BRIDGE_QUANTITIES if where == "bridge" else ())
            for q in names:
                if where == "ratio" and q == "contact_loss":
                    continue
                vals = self.values(q, where)
                for j, v in enumerate(self.speeds_m_s):
                    rows.append(
                        {
                            "speed_kmh": float(ms_to_kmh(v)),
                            "quantity": q,
                            "where": where,
                            **_stats(vals[:, j]),
                        }
                    )
        return pd.DataFrame(rows)


def _figures(r: PassageResult, where: str) -> dict[str, float]:
    m = r.on_bridge if where == "bridge" else r.plain_track
    if m is None:
        raise InputError("where", where, "'bridge' (the plain-track runs were not made)")
    return m.summary()
