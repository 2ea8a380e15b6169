"""The irregular-track stage of ``check()``: VBI on a rough rail at the cross-check speeds.

With ``[irregularity]`` in the project (``project.irregularity``, an
:class:`~bridgecheck.irregularity.IrregularitySpec`), :func:`run` runs
:func:`bridgecheck.irregularity.run_samples` for every train with vehicle data: each sample of
the rail (or the one measured profile) at each of the train's irregular-track speeds, on the
bridge and — for the comparison — on plain track (the same cars, rail, approach and time step on
rigid ground), on the sweeps' executor. The vehicle checks (EN 1990 A2.4.4.3.1, TB 10621
car-body acceleration, ΔP/P and Sperling) read the statistics of :meth:`IrregularTrack.table`.

**Speeds** (``[irregularity] check_speeds``, :data:`bridgecheck.irregularity.spec.SPEED_CHOICES`):

- ``"cross_check"`` (default) — every speed of the train's smooth VBI cross-check (the speeds in
  the bands around each resonance, :func:`bridgecheck.analysis.cross_check.plan_speeds`); with
  ``analysis.model = "vbi"`` the checked grid;
- ``"resonances"`` — V_res,i of each cross-checked order (paper eq. (15)) and the highest of
  those speeds: one speed per resonance, for a shorter run;
- a list of speeds [km/h] inside the checked range.

**What stays smooth.** The design DAF and deck acceleration and the VBI cross-check keep the
smooth-track bridge response: EN 1991-2 6.4.6 covers the rail's effect on the bridge by
(1 + φ″/2) on top of the smooth-track dynamic analysis, so running the bridge on the rough rail
as well would count the irregularity twice. The irregular-track DAF is kept as information
(``quantity = "daf"``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from bridgecheck.analysis import cross_check as xc
from bridgecheck.irregularity.spec import IrregularitySpec
from bridgecheck.irregularity.statistics import SampleStatistics
from bridgecheck.model.project import Project
from bridgecheck.model.train import Train
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.units import kmh_to_ms, ms_to_kmh

__all__ = ["TABLE_COLUMNS", "IrregularTrack", "irregular_speeds_kmh", "run"]

#: Columns of :meth:`IrregularTrack.table`: one row per train, speed, quantity and place
#: (``where`` = bridge, track, ratio) with the statistics over the samples.
TABLE_COLUMNS: tuple[str, ...] = (
    "train",
    "speed_kmh",
    "quantity",
    "where",
    "n",
    "mean",
    "std",
    "cov",
    "std_error",
    "p95",
    "min",
    "max",
)


@dataclass(frozen=True, eq=False)
class IrregularTrack:
    """What the irregular-track stage ran and found.

    Attributes:
        spec: the project's ``[irregularity]``.
        runs: per train, the :class:`SampleStatistics` of its samples × speeds.
        not_run: (train, why) of the trains not run on the rail.
        speeds: the speed rule used (``spec.check_speeds``).
    """

    spec: IrregularitySpec
    runs: Mapping[str, SampleStatistics]
    not_run: tuple[tuple[str, str], ...] = ()

    @property
    def speeds(self) -> str | tuple[float, ...]:
        return self.spec.check_speeds

    @property
    def description(self) -> str:
        return self.spec.describe()

    def table(self) -> pd.DataFrame:
        """Every statistic of every train (columns :data:`TABLE_COLUMNS`)."""
        parts = []
        for name, st in self.runs.items():
            df = st.summary()
            df.insert(0, "train", name)
            parts.append(df)
        if not parts:
            return pd.DataFrame(columns=list(TABLE_COLUMNS))
        out = pd.concat(parts, ignore_index=True)
        return out[list(TABLE_COLUMNS)]

    def body_points(self) -> pd.DataFrame:
        """b_v per body point (EN 1990 A2.4.4.3: above the front bogie, at the centre, above the
        rear bogie): per train, speed and point the mean and the largest over the samples of
        each passage's maximum over the cars, on the bridge and on plain track."""
        from bridgecheck.irregularity.metrics import BODY_POINTS

        rows = []
        for name, st in self.runs.items():
            for j, v in enumerate(st.speeds_m_s):
                for where in ("bridge", "track"):
                    ms = [_metrics(rs[j], where) for rs in st.results]
                    if any(m is None for m in ms):
                        continue
                    per = np.array([m.body_max_m_s2.max(axis=0) for m in ms if m is not None])
                    for k, point in enumerate(BODY_POINTS):
                        rows.append(
                            {
                                "train": name,
                                "speed_kmh": float(ms_to_kmh(v)),
                                "where": where,
                                "point": point,
                                "mean": float(per[:, k].mean()),
                                "max": float(per[:, k].max()),
                            }
                        )
        return pd.DataFrame(rows)

    def contact_losses(self) -> list[dict[str, Any]]:
        """Every passage on the bridge that lost wheel contact: train, speed, sample, seed,
        axles, first time [s]."""
        out = []
        for name, st in self.runs.items():
            for rs in st.results:
                for r in rs:
                    c = r.on_bridge.contact
                    if c.lost:
                        out.append(
                            {
                                "train": name,
                                "speed_kmh": float(ms_to_kmh(r.speed_m_s)),
                                "sample": r.sample,
                                "seed": r.seed,
                                "axles": list(c.axles),
                                "first_time_s": c.first_time_s,
                            }
                        )
        return out

    def as_dict(self) -> dict[str, Any]:
        """Plain settings record (for ``CheckReport.settings`` and the JSON)."""
        s = self.spec
        return {
            "rail": self.description,
            "spectrum": s.spectrum,
            "profile": s.origin if s.profile is not None else None,
            "wavelengths_m": None if s.wavelengths_m is None else list(s.wavelengths_m),
            "samples": s.n_samples,
            "seeds": [x for x in s.seeds if x is not None],
            "approach_m": s.approach_m,
            "check_speeds": s.check_speeds
            if isinstance(s.check_speeds, str)
            else list(s.check_speeds),
            "speeds_kmh": {
                k: [float(ms_to_kmh(v)) for v in st.speeds_m_s] for k, st in self.runs.items()
            },
            "not_run": [list(x) for x in self.not_run],
            "contact_losses": self.contact_losses(),
        }


def _metrics(r: Any, where: str) -> Any:
    return r.on_bridge if where == "bridge" else r.plain_track


def irregular_speeds_kmh(
    project: Project,
    train: Train,
    cross_speeds_kmh: NDArray[np.float64] | None,
    cross: xc.CrossCheckSettings,
) -> tuple[NDArray[np.float64], str]:
    """(the speeds of ``train`` on the rail [km/h], "") or (empty, why not) — module docstring."""
    spec = project.irregularity
    assert spec is not None
    none = np.array([], dtype=float)
    if not train.has_vehicle_data:
        return none, "no vehicle data (masses and suspension): VBI cannot be run"
    if isinstance(spec.check_speeds, tuple):
        return np.unique(np.asarray(spec.check_speeds, dtype=float)), ""
    grid = project.analysis.speeds_kmh
    base = grid if project.analysis.model == "vbi" else cross_speeds_kmh
    if base is None or len(base) == 0:
        return none, "no VBI cross-check speeds (see the VBI cross-check)"
    if spec.check_speeds == "cross_check":
        return np.asarray(base, dtype=float), ""
    rng = (float(grid.min()), float(grid.max()))
    f1 = project.bridge.first_frequency_hz
    res = [b.v_res_kmh for b in xc.bands(train, f1, rng, cross) if b.included]
    return np.unique(np.round(np.array([*res, float(np.max(base))]), 6)), ""


def run(
    project: Project,
    settings: SolverSettings,
    cross: xc.CrossCheckSettings,
    cross_speeds_kmh: Mapping[str, NDArray[np.float64]],
    executor: Executor | str,
    progress: Callable[[int, int], None] | None = None,
) -> IrregularTrack | None:
    """The irregular-track stage (module docstring); None without ``[irregularity]``."""
    from bridgecheck.irregularity.statistics import run_samples

    spec = project.irregularity
    if spec is None:
        return None
    runs: dict[str, SampleStatistics] = {}
    not_run: list[tuple[str, str]] = []
    for t in project.trains:
        speeds, why = irregular_speeds_kmh(project, t, cross_speeds_kmh.get(t.name), cross)
        if why:
            not_run.append((t.name, why))
            continue
        runs[t.name] = run_samples(
            project.bridge,
            t,
            kmh_to_ms(speeds),
            spec,
            settings,
            executor,
            progress=progress,
        )
    return IrregularTrack(spec=spec, runs=runs, not_run=tuple(not_run))
