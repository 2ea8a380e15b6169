"""``bridgecheck.check(project) -> CheckReport``: the check pipeline, one stage per function.

:func:`check` reads top to bottom as the stages below. Each stage is a function with typed inputs
and a frozen result, so a feature that needs another step (bounds on mass and stiffness, rail
irregularities, continuous girders) adds to one stage without touching the others.

1. :func:`prepare` → :class:`Setup`: the rule packs named in ``analysis.standards`` (entry
   points, did-you-mean on typos), their standards data (with the National Annex overlay if one is
   named), the corrected-model factors, the cross-check settings and the deck-acceleration
   cut-off frequency (EN 1990 A2.4.4.2.1 from the loaded data).
2. :func:`plan_sweeps` → :class:`SweepPlan`: the checked speeds, the model swept and, per train,
   the VBI speeds of the cross-check (or why a train cannot be cross-checked).
3. :func:`run_sweeps` → :class:`SweepResults`: the analysis model over the checked speeds (plus
   the cross-check speeds) and VBI at the cross-check speeds.
4. :func:`correct_rows`: the corrected moving-load rows
   (:mod:`bridgecheck.analysis.corrected_model`) or the swept rows for another model.
5. :func:`cross_check_table`: VBI against the analysis model near each resonance in range
   (:mod:`bridgecheck.analysis.cross_check`).
6. :func:`design_values` → :class:`DesignValues`: per train and speed the design DAF and deck
   acceleration (VBI governs where it was run and is larger) and the governing cases.
7. :func:`collect_tables` → :class:`AnalysisTables`: every table the rules and the report see;
   with ``[irregularity]``, :func:`irregular_stage` adds the irregular-track VBI (samples ×
   cross-check speeds on the bridge and on plain track,
   :mod:`bridgecheck.analysis.irregular_track`) that the vehicle checks read.
8. :func:`time_histories`: time histories at the governing speed.
9. :func:`run_rules` → :class:`RuleResults`: the pipeline's own records (corrected model,
   cross-check) and every rule of every selected pack.
10. :func:`assemble_report`: provenance, settings and timings → :class:`CheckReport`.

Stage durations are recorded in ``CheckReport.timings`` (summed over the cases of the bounds).

With ``[bridge.bounds]`` (EN 1991-2 6.4.6.3), stages 2–7 and 9 run once per case of
:func:`bridgecheck.analysis.bounds.plan_cases` (:func:`run_case`, each with its own bridge and
deck-acceleration cut-off, on one executor); :func:`bridgecheck.analysis.bounds.combine` then
takes each check at its governing case, the time histories are those of the governing case and
``CheckReport.bounds`` holds every case. Without bounds the one case is the nominal bridge and
the report is what it always was.
"""

from __future__ import annotations

import contextlib
import platform
import re
import time
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from importlib import metadata
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from bridgecheck.analysis import bounds
from bridgecheck.analysis import corrected_model as corr
from bridgecheck.analysis import cross_check as xc
from bridgecheck.analysis import irregular_track as irr
from bridgecheck.analysis import multispan as ms
from bridgecheck.analysis.report import CheckReport
from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.analysis.significant_modes import significant_modes
from bridgecheck.analysis.span_columns import PIER_COLUMN, SPAN_COLUMN
from bridgecheck.errors import InputError, SolverError
from bridgecheck.model.bridge import AccelerationCutoff, Bridge
from bridgecheck.model.project import Project
from bridgecheck.model.train import Train
from bridgecheck.rules.context import CheckContext
from bridgecheck.rules.data import StandardsData, builtin_value, load_standards
from bridgecheck.rules.engine import EngineOutput, run_packs
from bridgecheck.rules.quantities import DECK_ACCELERATION
from bridgecheck.rules.registry import LoadedPack, Registry, discover
from bridgecheck.rules.results import (
    CheckResult,
    ClauseRef,
    DataValue,
    PackInfo,
    Status,
    walk_results,
)
from bridgecheck.solvers.base import Response, SolverSettings
from bridgecheck.units import kmh_to_ms

PAPER_DATA = {"paper": "paper/corrected_model.toml"}
MAX_RESONANCE_ORDERS = 10
#: Speeds are matched between sweeps after rounding to this many decimals of a km/h.
SPEED_DECIMALS = 6
CORRECTED = "corrected_moving_load"


# ------------------------------------------------------------------------------ stage results
@dataclass(frozen=True, eq=False)
class Setup:
    """Stage 1: what the check runs with.

    Attributes:
        packs: the resolved rule packs, in the order of ``analysis.standards``.
        data: their standards data and the paper's (National Annex overlay applied).
        corrected: factors and band of the corrected moving-load model, with provenance.
        cross: the VBI cross-check settings, with provenance.
        acceleration_cutoff_hz: highest frequency kept for deck acceleration (``solver`` setting,
            else EN 1990 A2.4.4.2.1 from ``data``).
        solver: the project's solver settings with that cut-off made explicit, so the solvers and
            the rules use the same number.
    """

    packs: tuple[LoadedPack, ...]
    data: StandardsData
    corrected: corr.CorrectedModel
    cross: xc.CrossCheckSettings
    acceleration_cutoff_hz: float
    solver: SolverSettings


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """Stage 2: which model is swept at which speeds.

    Attributes:
        grid_kmh: the checked speeds [km/h].
        analysis_model: ``analysis.model`` (e.g. ``corrected_moving_load``).
        sweep_model: the solver model swept (``moving_load`` for the corrected model).
        cross_check: True when VBI is run to cross-check the analysis model.
        vbi_speeds_kmh: per train, the speeds of its VBI cross-check [km/h].
        not_checked: (train, reason) of the trains that cannot be cross-checked.
    """

    grid_kmh: NDArray[np.float64]
    analysis_model: str
    sweep_model: str
    cross_check: bool
    vbi_speeds_kmh: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    not_checked: tuple[tuple[str, str], ...] = ()

    @property
    def range_kmh(self) -> tuple[float, float]:
        return float(self.grid_kmh.min()), float(self.grid_kmh.max())

    @property
    def corrected(self) -> bool:
        return self.analysis_model == CORRECTED

    def speeds_for(self, train: str) -> NDArray[np.float64]:
        """The analysis-model speeds of one train: the grid plus its cross-check speeds."""
        extra = self.vbi_speeds_kmh.get(train)
        if extra is None:
            return self.grid_kmh
        return np.unique(np.round(np.concatenate([self.grid_kmh, extra]), SPEED_DECIMALS))


@dataclass(frozen=True, eq=False)
class SweepResults:
    """Stage 3: the swept rows (each with ``in_grid``: the speed is one of the checked speeds).

    Attributes:
        raw: the swept model's rows over the grid and the cross-check speeds.
        vbi: VBI rows (the analysis itself when the model is VBI, plus the cross-check speeds), or
            None when VBI was not run.
    """

    raw: pd.DataFrame
    vbi: pd.DataFrame | None

    @property
    def vbi_rows(self) -> pd.DataFrame | None:
        """Only the rows with ``model == "vbi"`` (None when VBI was not run)."""
        if self.vbi is None:
            return None
        return self.vbi[self.vbi["model"] == "vbi"]


@dataclass(frozen=True, eq=False)
class DesignValues:
    """Stage 6: the design table (per train and speed) and the governing case of each train."""

    table: pd.DataFrame
    governing: pd.DataFrame


@dataclass(frozen=True, eq=False)
class AnalysisTables:
    """Stage 7: every table the rules and the report see.

    Attributes:
        sweeps: every sweep row (swept model, corrected rows, VBI cross-check rows).
        model_rows: the analysis model's rows (corrected moving load by default).
        vbi: VBI rows only, or None.
        cross_check: the cross-check table, or None when no cross-check was asked for.
        design: see :class:`DesignValues`; governing: its governing cases.
        resonance: resonance speeds per train (paper eq. (15)).
        irregular: the irregular-track VBI (:mod:`bridgecheck.analysis.irregular_track`), or
            None without ``[irregularity]``.
    """

    sweeps: pd.DataFrame
    model_rows: pd.DataFrame
    vbi: pd.DataFrame | None
    cross_check: pd.DataFrame | None
    design: pd.DataFrame
    governing: pd.DataFrame
    resonance: pd.DataFrame
    irregular: irr.IrregularTrack | None = None


@dataclass(frozen=True, eq=False)
class RuleResults:
    """Stage 9: the pipeline's own records and the packs' results.

    Attributes:
        method: results of the method itself (corrected model applied, VBI cross-check).
        packs: what the rule engine returned for the selected packs.
    """

    method: tuple[CheckResult, ...]
    packs: EngineOutput

    @property
    def all(self) -> tuple[CheckResult, ...]:
        return self.method + self.packs.results


class _Stopwatch:
    """Seconds per named stage, in the order the stages ran."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.start = time.perf_counter()

    @contextlib.contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        try:
            yield
        finally:  # summed over calls: a bounded check runs the stages once per case
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - t0

    def total(self) -> float:
        return time.perf_counter() - self.start


# ------------------------------------------------------------------------------ the pipeline
def check(
    project: Project,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    registry: Registry | None = None,
) -> CheckReport:
    """Run every check of ``project`` and return its :class:`CheckReport`.

    Args:
        project: from :func:`bridgecheck.model.project.load_project`.
        executor: a ``concurrent.futures.Executor`` (used, not shut down) or ``"serial"``; None →
            the project's ``[solver] serial/workers`` settings (a process pool by default).
        progress: ``callable(done, total)`` over sweep tasks.
        registry: rule packs to use (default: every installed ``bridgecheck.rulepacks`` pack).
    """
    if not isinstance(project, Project):
        raise InputError("project", type(project).__name__, "a Project from load_project()")
    clock = _Stopwatch()
    with clock("setup_s"):
        setup = prepare(project, registry)
    cases = bounds.plan_cases(project, _interior_case_orders(setup))
    with _sweep_executor(project, executor) as ex:
        runs = [run_case(project, setup, c, ex, progress, clock) for c in cases]
    label = _executor_label(ex)
    if project.bounds is None:
        run = runs[0]
        assert run.rules is not None  # run_case ran the rules
        with clock("histories_s"):
            histories = time_histories(project, setup, run.plan, run.tables.governing)
        with clock("span_study_s"):
            study = ms.span_count_study(
                project.bridge,
                project.trains,
                run.tables.governing,
                setup.solver,
                run.plan.cross_check or run.plan.analysis_model == "vbi",
            )
        report = assemble_report(
            project, setup, run.plan, run.tables, histories, run.rules, label, clock
        )
        return report if study is None else replace(report, span_study=study)
    return _bounded_report(runs, setup, label, clock)


# ------------------------------------------------------------------------------ cases
@dataclass(frozen=True, eq=False)
class CaseRun:
    """Stages 2–7 and 9 of one case of the bounds (the nominal bridge when there are none).

    Attributes:
        case: the case (:mod:`bridgecheck.analysis.bounds`).
        project: the project with the case's bridge; setup: with the case's cut-off frequency.
        plan, tables: the case's sweep plan and tables; rules: its rule results (None when the
            rules were not run).
    """

    case: bounds.Case
    project: Project
    setup: Setup
    plan: SweepPlan
    tables: AnalysisTables
    rules: RuleResults | None


def for_case(setup: Setup, project: Project) -> Setup:
    """``setup`` with the deck-acceleration cut-off of ``project``'s bridge (EN 1990
    A2.4.4.2.1 depends on f1 and f3), unless the solver settings fix it."""
    if project.solver.acceleration_cutoff_hz is not None:
        return setup
    cutoff = float(AccelerationCutoff.from_data(setup.data).of(project.bridge))
    if cutoff == setup.acceleration_cutoff_hz:
        return setup
    return replace(
        setup,
        acceleration_cutoff_hz=cutoff,
        solver=replace(setup.solver, acceleration_cutoff_hz=cutoff),
    )


def run_case(
    project: Project,
    setup: Setup,
    case: bounds.Case,
    executor: Executor | str,
    progress: Callable[[int, int], None] | None,
    clock: _Stopwatch,
    *,
    with_rules: bool = True,
) -> CaseRun:
    """Stages 2–7 (and 9 unless ``with_rules`` is False) for one case of the bounds."""
    p = bounds.case_project(project, case)
    s = for_case(setup, p)
    plan = plan_sweeps(p, s)
    swept = run_sweeps(p, s, plan, executor, progress, clock)
    model_rows = correct_rows(p, s, plan, swept)
    cross = cross_check_table(p, s, plan, model_rows, swept)
    design = design_values(plan, model_rows, swept)
    tables = collect_tables(p, plan, swept, model_rows, cross, design)
    if p.irregularity is not None:
        with clock("irregular_track_s"):
            tables = replace(tables, irregular=irregular_stage(p, s, plan, executor, progress))
    rules = None
    if with_rules:
        with clock("rules_s"):
            rules = run_rules(p, s, plan, tables)
    return CaseRun(case, p, s, plan, tables, rules)


def run_cases(
    project: Project,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    with_rules: bool = True,
    registry: Registry | None = None,
) -> list[CaseRun]:
    """Every case of ``project`` (:func:`bridgecheck.analysis.bounds.plan_cases`) through
    stages 1–7 (and 9), on one executor."""
    setup = prepare(project, registry)
    cases = bounds.plan_cases(project, _interior_case_orders(setup))
    clock = _Stopwatch()
    with _sweep_executor(project, executor) as ex:
        return [
            run_case(project, setup, c, ex, progress, clock, with_rules=with_rules) for c in cases
        ]


def _bounded_histories(runs: list[CaseRun], governing: pd.DataFrame) -> dict[str, Response]:
    """Time histories at the governing DAF of each train, in the case it comes from; labels
    ``"<train> @ <speed> km/h (<model>; <case>)"``."""
    out: dict[str, Response] = {}
    by_name = {r.case.name: r for r in runs}
    for name, rows in governing.groupby("daf_case", sort=False):
        r = by_name[str(name)]
        for label, resp in time_histories(r.project, r.setup, r.plan, rows).items():
            out[label[:-1] + f"; {name})"] = resp
    return out


def _bounded_report(
    runs: list[CaseRun], setup: Setup, executor_label: str, clock: _Stopwatch
) -> CheckReport:
    """The report of a check with ``[bridge.bounds]``: every check at its governing case."""
    nominal = runs[0]
    assert nominal.rules is not None  # run_case ran the rules
    combined = bounds.combine(runs)
    used: dict[str, DataValue] = {}
    for r in runs:
        assert r.rules is not None
        used.update({d.key: d for d in r.rules.packs.data_values})
    seconds: dict[str, float] = {}
    for r in runs:
        assert r.rules is not None
        for k, v in r.rules.packs.seconds.items():
            seconds[k] = seconds.get(k, 0.0) + v
    packs = EngineOutput(combined.packs, tuple(used[k] for k in sorted(used)), seconds)
    rules = RuleResults(method=combined.method, packs=packs)
    tables = replace(nominal.tables, governing=combined.governing)
    with clock("histories_s"):
        histories = _bounded_histories(runs, combined.governing)
    return assemble_report(
        nominal.project,
        setup,
        nominal.plan,
        tables,
        histories,
        rules,
        executor_label,
        clock,
        bounded=combined.outcome,
    )


# ------------------------------------------------------------------------------ 1. setup
def _interior_case_orders(setup: Setup) -> int:
    """Resonance orders whose entry into the speed range makes an interior bounds case: the
    orders EN 1991-2 6.4.6.2 asks to consider (``en1991-2/speeds.max_resonance_order``, from the
    loaded data when the pack is selected, else the built-in document)."""
    key = "en1991-2/speeds.max_resonance_order"
    value = setup.data.get(key) if key in setup.data else builtin_value(key)
    return int(value.si)


def resolve_packs(project: Project, registry: Registry | None = None) -> list[LoadedPack]:
    """The rule packs named in ``analysis.standards`` (InputError with a hint on typos)."""
    reg = discover() if registry is None else registry
    return reg.resolve(project.analysis.standards)


def load_data(packs: list[LoadedPack], national_annex: str | None = None) -> StandardsData:
    """The standards data of ``packs`` and of the paper, with the National Annex overlay."""
    files: dict[str, Any] = {}
    for lp in packs:
        for k, pth in lp.pack.data_paths().items():
            if k in files and files[k] != pth:
                raise InputError(
                    "analysis.standards",
                    lp.pack.name,
                    f"packs that agree on the file of document {k!r} ({files[k]} vs {pth})",
                )
            files[k] = pth
    from bridgecheck.runtime.resources import standards_dir

    for k, rel in PAPER_DATA.items():
        files.setdefault(k, standards_dir() / rel)
    return load_standards(files, national_annex)


def prepare(project: Project, registry: Registry | None = None) -> Setup:
    """Stage 1: packs, standards data, corrected-model and cross-check settings, cut-off."""
    packs = resolve_packs(project, registry)
    data = load_data(packs, project.analysis.national_annex)
    cutoff = project.solver.acceleration_cutoff_hz
    if cutoff is None:
        cutoff = AccelerationCutoff.from_data(data).of(project.bridge)
    return Setup(
        packs=tuple(packs),
        data=data,
        corrected=corr.CorrectedModel.from_data(data, project.corrected_model),
        cross=xc.CrossCheckSettings.from_data(data, project.cross_check),
        acceleration_cutoff_hz=float(cutoff),
        solver=replace(project.solver, acceleration_cutoff_hz=float(cutoff)),
    )


# ------------------------------------------------------------------------------ 2. plan
def plan_sweeps(project: Project, setup: Setup) -> SweepPlan:
    """Stage 2: the checked speeds, the swept model and the cross-check speeds per train."""
    a = project.analysis
    grid = a.speeds_kmh
    want_xc = a.cross_check == "vbi" and a.model != "vbi"
    speeds: dict[str, NDArray[np.float64]] = {}
    not_checked: list[tuple[str, str]] = []
    if want_xc:
        rng = (float(grid.min()), float(grid.max()))
        for t in project.trains:
            s, why = _cross_check_speeds(
                t, project.bridge, rng, setup.cross, setup.acceleration_cutoff_hz
            )
            if why:
                not_checked.append((t.name, why))
            else:
                speeds[t.name] = s
    return SweepPlan(
        grid_kmh=grid,
        analysis_model=a.model,
        sweep_model="moving_load" if a.model == CORRECTED else a.model,
        cross_check=want_xc,
        vbi_speeds_kmh=speeds,
        not_checked=tuple(not_checked),
    )


def _cross_check_speeds(
    train: Train,
    bridge: Bridge,
    range_kmh: tuple[float, float],
    settings: xc.CrossCheckSettings,
    cutoff_hz: float | None = None,
) -> tuple[NDArray[np.float64], str]:
    """(VBI speeds of ``train``, "") or (empty, why it cannot be cross-checked); near the
    resonances of every significant mode (:mod:`bridgecheck.analysis.multispan`)."""
    none = np.array([], dtype=float)
    if not train.has_vehicle_data:
        return none, (
            "no vehicle data (masses and suspension): VBI cannot be run, so it cannot be "
            "cross-checked"
        )
    if train.characteristic_length_m is None:
        return none, "no characteristic length, resonance speeds unknown"
    s = ms.cross_check_speeds(
        train, ms.resonance_frequencies_hz(bridge, cutoff_hz), range_kmh, settings
    )
    if s.size == 0:
        return none, "no resonance order inside the checked speed range"
    return s, ""


# ------------------------------------------------------------------------------ 3. sweeps
def _sweep(
    bridge: Bridge,
    trains: list[Train],
    speeds: NDArray[np.float64],
    model: str,
    settings: SolverSettings,
    executor: Executor | str,
    progress: Callable[[int, int], None] | None,
) -> pd.DataFrame:
    from bridgecheck.analysis.sweeps import sweep_many

    if _kernel_in_process(model, settings, executor):
        executor = "serial"
    return sweep_many(bridge, trains, speeds, model, settings, executor, progress)


def _kernel_in_process(model: str, settings: SolverSettings, executor: Executor | str) -> bool:
    """True when a time-stepped sweep given the local process pool is better run here: the
    compiled kernel shares the speeds between threads on every core of this machine (what the
    pool would give), without forking workers that each load the compiled code again and
    without sending the results back. Same plan, same numbers (the executor never changes a
    result); Dask and other executors are used as given."""
    from concurrent.futures import ProcessPoolExecutor

    if model == "moving_load" or not isinstance(executor, ProcessPoolExecutor):
        return False
    from bridgecheck.solvers.kernel import kernel_threads, use_compiled

    return use_compiled(settings.kernel) and kernel_threads(2) > 1


@contextlib.contextmanager
def _sweep_executor(project: Project, executor: Executor | str | None) -> Iterator[Executor | str]:
    """The executor argument of the sweeps; a pool created here is shut down on exit."""
    if executor is not None:
        yield executor
        return
    if project.serial or project.workers == 1:
        yield "serial"
        return
    from bridgecheck.runtime.executors import owned_pool

    with owned_pool(project.workers) as pool:  # on Ctrl-C its workers are killed, not awaited
        yield pool


def _executor_label(executor: Executor | str) -> str:
    return executor if isinstance(executor, str) else type(executor).__name__


def _mark_grid(df: pd.DataFrame, grid_kmh: NDArray[np.float64]) -> pd.DataFrame:
    """Add ``in_grid``: the row's speed is one of the checked speeds."""
    speeds = np.round(df["speed_kmh"].to_numpy(dtype=float), SPEED_DECIMALS)
    df["in_grid"] = np.isin(speeds, np.round(grid_kmh, SPEED_DECIMALS))
    return df


def run_sweeps(
    project: Project,
    setup: Setup,
    plan: SweepPlan,
    executor: Executor | str,
    progress: Callable[[int, int], None] | None,
    clock: _Stopwatch,
) -> SweepResults:
    """Stage 3: the swept model over each train's speeds, then VBI at the cross-check speeds.

    A viaduct of identical simple spans sweeps its deck models on one deck (exact,
    :func:`bridgecheck.analysis.multispan.deck_for_checks`); VBI runs over every span."""
    bridge, settings = project.bridge, setup.solver
    deck, deck_settings = bridge, settings
    if plan.sweep_model in ("moving_load", "moving_mass") and ms.identical_decks(bridge):
        deck, deck_settings = ms.deck_for_checks(bridge), replace(settings, output_x_m=())
    with clock(f"sweep_{plan.sweep_model}_s"):
        frames = [
            _sweep(
                deck,
                [t],
                plan.speeds_for(t.name),
                plan.sweep_model,
                deck_settings,
                executor,
                progress,
            )
            for t in project.trains
        ]
        raw = _mark_grid(pd.concat(frames, ignore_index=True), plan.grid_kmh)
    with clock("sweep_vbi_s"):
        vbi_frames = [raw.copy()] if plan.analysis_model == "vbi" else []
        for t in project.trains:
            if t.name in plan.vbi_speeds_kmh:
                df = _sweep(
                    bridge, [t], plan.vbi_speeds_kmh[t.name], "vbi", settings, executor, progress
                )
                vbi_frames.append(_mark_grid(df, plan.grid_kmh))
        vbi = pd.concat(vbi_frames, ignore_index=True) if vbi_frames else None
    return SweepResults(raw=raw, vbi=vbi)


# ------------------------------------------------------------------------------ 4. correction
def correct_rows(
    project: Project, setup: Setup, plan: SweepPlan, swept: SweepResults
) -> pd.DataFrame:
    """Stage 4: the analysis model's rows: the corrected moving-load rows of every train, or a
    copy of the swept rows for another model."""
    if not plan.corrected:
        return swept.raw.copy()
    f1 = project.bridge.first_frequency_hz
    parts = [
        corr.apply(
            swept.raw[swept.raw["train"] == t.name],
            setup.corrected,
            corr.first_resonance_kmh(t, f1),
            ms.other_resonances_kmh(t, project.bridge, setup.acceleration_cutoff_hz),
        )
        for t in project.trains
    ]
    return pd.concat(parts, ignore_index=True)


# ------------------------------------------------------------------------------ 5. cross-check
def cross_check_table(
    project: Project,
    setup: Setup,
    plan: SweepPlan,
    model_rows: pd.DataFrame,
    swept: SweepResults,
) -> pd.DataFrame | None:
    """Stage 5: the cross-check table of every cross-checked train (None when not asked for)."""
    vbi = swept.vbi_rows
    if not plan.cross_check:
        return None
    modes = significant_modes(project.bridge, setup.acceleration_cutoff_hz)
    tabs = [
        ms.compare(
            t,
            modes,
            model_rows[model_rows["train"] == t.name],
            vbi[vbi["train"] == t.name],
            setup.cross,
            plan.range_kmh,
        )
        for t in project.trains
        if t.name in plan.vbi_speeds_kmh and vbi is not None
    ]
    if not tabs:
        return pd.DataFrame(columns=list(xc.TABLE_COLUMNS))
    return pd.concat(tabs, ignore_index=True)


# ------------------------------------------------------------------------------ 6. design values
_DESIGN = (
    "train",
    "speed_kmh",
    "daf",
    "daf_source",
    "max_displacement_mm",
    "static_displacement_mm",
    "max_acceleration_ms2",
    "acceleration_source",
)


def design_values(plan: SweepPlan, model_rows: pd.DataFrame, swept: SweepResults) -> DesignValues:
    """Stage 6: the design table (VBI governs where it was run for the cross-check and is
    larger) and the governing case of each train; SolverError on any non-finite design value."""
    table = _design(model_rows, swept.vbi if plan.cross_check else None, plan.analysis_model)
    _require_finite(table)
    return DesignValues(table=table, governing=_governing(table, swept.vbi))


def _design(model_rows: pd.DataFrame, vbi: pd.DataFrame | None, model: str) -> pd.DataFrame:
    """Per train and speed: the design DAF and deck acceleration (the larger of the analysis model
    and VBI where VBI was run for the cross-check), and on a bridge of several spans the
    analysis model's per-span and per-pier columns (:mod:`bridgecheck.analysis.span_columns`)."""
    spans = [c for c in model_rows.columns if SPAN_COLUMN.match(c) or PIER_COLUMN.match(c)]
    d = model_rows[
        [
            "train",
            "speed_kmh",
            "daf",
            "max_displacement_mm",
            "static_displacement_mm",
            "max_acceleration_ms2",
            *spans,
        ]
    ].copy()
    d["daf_source"] = model
    d["acceleration_source"] = model
    if vbi is not None and len(vbi):
        d = _vbi_governs_where_larger(d, vbi)
    return d[list(_DESIGN) + spans].reset_index(drop=True)


def _vbi_governs_where_larger(d: pd.DataFrame, vbi: pd.DataFrame) -> pd.DataFrame:
    """Replace DAF (with its displacement) and deck acceleration by VBI's where VBI is larger;
    on several spans each per-span / per-pier DAF and maximum likewise, column by column
    (:func:`_span_columns_where_larger`)."""
    spans = _shared_span_columns(d, vbi)
    w = vbi[vbi["model"] == "vbi"][
        ["train", "speed_kmh", "daf", "max_displacement_mm", "max_acceleration_ms2", *spans]
    ]
    d["_k"] = np.round(d["speed_kmh"].to_numpy(dtype=float), SPEED_DECIMALS)
    w = w.assign(_k=np.round(w["speed_kmh"].to_numpy(dtype=float), SPEED_DECIMALS)).drop(
        columns="speed_kmh"
    )
    j = d.merge(w, on=["train", "_k"], how="left", suffixes=("", "_vbi"))
    has = j["daf_vbi"].notna()
    over = has & (j["daf_vbi"] > j["daf"])
    j.loc[over, "daf"] = j.loc[over, "daf_vbi"]
    j.loc[over, "max_displacement_mm"] = j.loc[over, "max_displacement_mm_vbi"]
    j.loc[over, "daf_source"] = "vbi"
    over_a = has & (j["max_acceleration_ms2_vbi"] > j["max_acceleration_ms2"])
    j.loc[over_a, "max_acceleration_ms2"] = j.loc[over_a, "max_acceleration_ms2_vbi"]
    j.loc[over_a, "acceleration_source"] = "vbi"
    _span_columns_where_larger(j, spans)
    return j.drop(
        columns=["_k", "daf_vbi", "max_displacement_mm_vbi", "max_acceleration_ms2_vbi"]
        + [f"{c}_vbi" for c in spans]
    )


#: Per-span / per-pier quantities VBI replaces where larger (its dynamic values; the static
#: values are the same train's exact statics in both models).
_SPAN_DYNAMIC = re.compile(
    r"^(span_\d+_(daf|moment_daf|max_displacement_mm|max_acceleration_ms2|max_sagging_moment_knm)"
    r"|pier_\d+_(daf|max_moment_knm))$"
)


def _shared_span_columns(d: pd.DataFrame, vbi: pd.DataFrame) -> list[str]:
    """Dynamic per-span / per-pier columns both the design rows and VBI have."""
    return [c for c in d.columns if _SPAN_DYNAMIC.match(str(c)) and c in vbi.columns]


def _span_columns_where_larger(j: pd.DataFrame, spans: list[str]) -> None:
    """In place: each per-span / per-pier dynamic value is VBI's where VBI ran and is larger."""
    for c in spans:
        other = j[f"{c}_vbi"]
        over = other.notna() & (other > j[c])
        j.loc[over, c] = other[over]


def _require_finite(design: pd.DataFrame) -> None:
    """A check never passes on a failed solve: every design value must be a finite number."""
    for col in ("daf", "max_displacement_mm", "max_acceleration_ms2"):
        vals = pd.to_numeric(design[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(vals)
        if len(vals) == 0 or np.any(bad):
            row = design[bad].iloc[0] if np.any(bad) else None
            where = (
                "no rows"
                if row is None
                else f"train {row['train']!r} at {float(row['speed_kmh']):.6g} km/h"
            )
            raise SolverError(
                f"design {col} is not a finite number ({where}); "
                "no check is reported on a failed solve"
            )


def _governing(design: pd.DataFrame, vbi: pd.DataFrame | None) -> pd.DataFrame:
    """Per train: the maximum design DAF, displacement and deck acceleration with their speeds
    (and the VBI vehicle maxima where VBI was run)."""
    rows = []
    for train, g in design.groupby("train", sort=False):
        row = _design_maxima(g)
        row["train"] = train
        if vbi is not None and len(vbi):
            row.update(_vehicle_maxima(vbi[(vbi["train"] == train) & (vbi["model"] == "vbi")]))
        rows.append(row)
    return pd.DataFrame(rows)


def _at_max(g: pd.DataFrame, col: str) -> tuple[float, float, int]:
    """(max of ``col``, its speed, its row position) in ``g``; NaN values are skipped."""
    vals = g[col].to_numpy(dtype=float)
    k = int(np.nanargmax(vals))
    return float(vals[k]), float(g["speed_kmh"].to_numpy(dtype=float)[k]), k


def _design_maxima(g: pd.DataFrame) -> dict[str, Any]:
    daf, v_daf, i = _at_max(g, "daf")
    disp, v_disp, _ = _at_max(g, "max_displacement_mm")
    acc, v_acc, j = _at_max(g, "max_acceleration_ms2")
    return {
        "train": None,
        "max_daf": daf,
        "speed_at_max_daf_kmh": v_daf,
        "daf_source": g["daf_source"].iloc[i],
        "max_displacement_mm": disp,
        "speed_at_max_displacement_kmh": v_disp,
        "max_acceleration_ms2": acc,
        "speed_at_max_acceleration_kmh": v_acc,
        "acceleration_source": g["acceleration_source"].iloc[j],
    }


def _vehicle_maxima(w: pd.DataFrame) -> dict[str, float]:
    out: dict[str, float] = {}
    for col in ("max_body_acceleration_ms2", "max_wheel_unloading"):
        if len(w) and col in w and w[col].notna().any():
            value, speed, _ = _at_max(w, col)
            out[col] = value
            out[f"speed_at_{col}_kmh"] = speed
    return out


# ------------------------------------------------------------------------------ 7. tables
def collect_tables(
    project: Project,
    plan: SweepPlan,
    swept: SweepResults,
    model_rows: pd.DataFrame,
    cross: pd.DataFrame | None,
    design: DesignValues,
) -> AnalysisTables:
    """Stage 7: every sweep row in one table (swept, corrected, VBI cross-check rows) and the
    resonance table, next to the design values."""
    parts = [swept.raw]
    if plan.corrected:
        parts.append(model_rows)
    vbi = swept.vbi_rows
    if vbi is not None and plan.analysis_model != "vbi":
        parts.append(vbi)
    return AnalysisTables(
        sweeps=pd.concat(parts, ignore_index=True),
        model_rows=model_rows,
        vbi=None if vbi is None else vbi.reset_index(drop=True),
        cross_check=cross,
        design=design.table,
        governing=design.governing,
        resonance=_resonance_table(project),
    )


_RESONANCE_COLUMNS = (
    "train",
    "order",
    "speed_kmh",
    "speed_m_s",
    "characteristic_length_m",
    "frequency_hz",
    "in_range",
)


def _resonance_table(project: Project) -> pd.DataFrame:
    """Resonance speeds V_res,i = f1·L_V/i (paper eq. (15)) of every train, orders 1 … 10 down to
    the first one below the checked range."""
    rows = []
    f1 = project.bridge.first_frequency_hz
    sp = project.analysis.speeds_kmh
    lo, hi = float(sp.min()), float(sp.max())
    for t in project.trains:
        lv = t.characteristic_length_m
        if lv is None:
            continue
        for i in range(1, MAX_RESONANCE_ORDERS + 1):
            v = resonance_speed_kmh(f1, lv, i)
            rows.append(
                {
                    "train": t.name,
                    "order": i,
                    "speed_kmh": v,
                    "speed_m_s": float(kmh_to_ms(v)),
                    "characteristic_length_m": lv,
                    "frequency_hz": f1,
                    "in_range": bool(lo <= v <= hi),
                }
            )
            if v < lo:
                break
    return pd.DataFrame(rows, columns=list(_RESONANCE_COLUMNS))


# ------------------------------------------------------------------------------ 7b. rough rail
def irregular_stage(
    project: Project,
    setup: Setup,
    plan: SweepPlan,
    executor: Executor | str,
    progress: Callable[[int, int], None] | None,
) -> irr.IrregularTrack | None:
    """Stage 7b (with ``[irregularity]``): the irregular-track VBI at the cross-check speeds
    (:mod:`bridgecheck.analysis.irregular_track`), its progress on a bar of its own."""
    from bridgecheck.runtime.progress import Progress

    bar = progress
    if isinstance(progress, Progress):
        bar = Progress("irregular track", stream=progress.stream, quiet=not progress.enabled)
    return irr.run(project, setup.solver, setup.cross, plan.vbi_speeds_kmh, executor, bar)


# ------------------------------------------------------------------------------ 8. histories
def _solve(
    bridge: Bridge, train: Train, speed_m_s: float, model: str, settings: SolverSettings
) -> Response:
    from bridgecheck.solvers import solve

    return solve(bridge, train, speed_m_s, model, settings)


def time_histories(
    project: Project, setup: Setup, plan: SweepPlan, governing: pd.DataFrame
) -> dict[str, Response]:
    """Stage 8: time histories at the governing (max design DAF) speed of each train, swept model
    and VBI (when it was run for the cross-check). Keyed ``"<train> @ <speed> km/h (<model>)"``."""
    out: dict[str, Response] = {}
    st = replace(setup.solver, keep_histories=True)
    with_vbi = plan.cross_check and bool(plan.vbi_speeds_kmh)
    by_name = {t.name: t for t in project.trains}
    for _, row in governing.iterrows():
        t = by_name[row["train"]]
        v = float(row["speed_at_max_daf_kmh"])
        models = [plan.sweep_model]
        if with_vbi and t.has_vehicle_data and plan.sweep_model != "vbi":
            models.append("vbi")
        for m in models:
            try:
                out[f"{t.name} @ {v:g} km/h ({m})"] = _solve(
                    project.bridge, t, float(kmh_to_ms(v)), m, st
                )
            except InputError:
                continue
    return out


# ------------------------------------------------------------------------------ 9. rules
def run_rules(
    project: Project, setup: Setup, plan: SweepPlan, tables: AnalysisTables
) -> RuleResults:
    """Stage 9: the pipeline's own records, then every rule of every selected pack."""
    return RuleResults(
        method=_method_results(project, setup, plan, tables.cross_check),
        packs=run_packs(setup.packs, _rule_context(project, setup, tables), setup.data),
    )


def _rule_context(project: Project, setup: Setup, tables: AnalysisTables) -> CheckContext:
    a = project.analysis
    return CheckContext(
        bridge=project.bridge,
        trains=tuple(project.trains),
        max_line_speed_kmh=a.max_line_speed_kmh,
        speeds_kmh=tuple(float(x) for x in a.speeds_kmh),
        bridge_type=project.bridge_type,
        track_maintenance=a.track_maintenance,
        model=a.model,
        design=tables.design,
        vbi=tables.vbi,
        sweeps=tables.sweeps,
        cross_check=tables.cross_check,
        resonance=tables.resonance,
        solver=project.solver,
        acceleration_cutoff_hz=setup.acceleration_cutoff_hz,
        project=project,
        irregular=None if tables.irregular is None else tables.irregular.table(),
        irregular_rail="" if tables.irregular is None else tables.irregular.description,
    )


def _method_results(
    project: Project, setup: Setup, plan: SweepPlan, cross: pd.DataFrame | None
) -> tuple[CheckResult, ...]:
    """The corrected model's record and the VBI cross-check result (when they apply). When the
    analysis itself is VBI there is nothing to cross-check."""
    out: list[CheckResult] = []
    if plan.corrected:
        out.append(
            _corrected_result(
                setup.corrected, list(project.trains), project.bridge.first_frequency_hz
            )
        )
    if plan.cross_check:
        label = {CORRECTED: "corrected moving load"}.get(
            plan.analysis_model, plan.analysis_model.replace("_", " ")
        )
        out.append(xc.result(cross, setup.cross, plan.not_checked, label))
    return tuple(out)


def _corrected_result(cm: corr.CorrectedModel, trains: list[Train], f1: float) -> CheckResult:
    """A record (status PASS, no limit) of the correction used and its provenance."""
    bands = {}
    for t in trains:
        vr = corr.first_resonance_kmh(t, f1)
        if vr is None:
            bands[t.name] = "no characteristic length: the larger factor applies at every speed"
        else:
            lo, hi = cm.band_kmh(vr)
            bands[t.name] = f"V_res,1 = {vr:.1f} km/h, band {lo:.1f}–{hi:.1f} km/h"
    return CheckResult(
        rule_id="paper:corrected-moving-load",
        clause=ClauseRef("Seed paper", "", "§3.3", item="Figure 18; Conclusions (2)"),
        title="Corrected moving-load model applied (DAF and derived load effects)",
        status=Status.PASS,
        pack="bridgecheck",
        confidence=cm.confidence,
        inputs={
            "factor_in_band": cm.factor_in_band,
            "factor_elsewhere": cm.factor_elsewhere,
            "band_low": cm.band_low,
            "band_high": cm.band_high,
            **{f"source:{k}": v for k, v in cm.sources.items()},
            **{f"band:{k}": v for k, v in bands.items()},
        },
        note=(
            f"DAF × {cm.factor_in_band:g} for {cm.band_low:g}–{cm.band_high:g} × V_res,1, "
            f"× {cm.factor_elsewhere:g} elsewhere; deck acceleration not corrected"
        ),
    )


# ------------------------------------------------------------------------------ 10. report
def _packages() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in ("bridgecheck", "numpy", "scipy", "pandas", "jinja2", "weasyprint", "matplotlib"):
        with contextlib.suppress(metadata.PackageNotFoundError):
            out[name] = metadata.version(name)
    return out


def assemble_report(
    project: Project,
    setup: Setup,
    plan: SweepPlan,
    tables: AnalysisTables,
    histories: Mapping[str, Response],
    rules: RuleResults,
    executor_label: str,
    clock: _Stopwatch,
    bounded: bounds.BoundsOutcome | None = None,
) -> CheckReport:
    """Stage 10: the report with the data values used, the settings and the timings (and the
    bounds' outcome of a check with ``[bridge.bounds]``)."""
    clock.seconds["total_s"] = clock.total()
    software = _packages()
    data_values = _data_values_used(setup, plan, rules)
    settings = _settings_record(project, setup, plan, tables, rules, executor_label)
    if bounded is not None:
        data_values = _with_bounds_data(data_values, bounded)
        settings["bounds"] = _bounds_settings(bounded)
    return CheckReport(
        project=project,
        results=rules.all,
        sweeps=tables.sweeps,
        resonance=tables.resonance,
        cross_check=tables.cross_check,
        governing=tables.governing,
        histories=dict(histories),
        packs=_pack_infos(setup, rules, software.get("bridgecheck", "")),
        data_values=data_values,
        settings=settings,
        software=software,
        created=datetime.now(UTC).isoformat(timespec="seconds"),
        timings={**clock.seconds, **{f"rules_{k}_s": v for k, v in rules.packs.seconds.items()}},
        bounds=bounded,
        irregular=tables.irregular,
    )


def _with_bounds_data(
    values: tuple[DataValue, ...], bounded: bounds.BoundsOutcome
) -> tuple[DataValue, ...]:
    """The data values used, with the standards values of the bounds, sorted by key."""
    used = {d.key: d for d in values} | {d.key: d for d in bounded.data_values}
    return tuple(used[k] for k in sorted(used))


def _bounds_settings(bounded: bounds.BoundsOutcome) -> dict[str, Any]:
    """``CheckReport.settings["bounds"]``: the bounded inputs and the cases run."""
    return {
        "inputs": list(bounded.keys),
        "cases": [c.name for c in bounded.cases],
        "windows_overlap": bounded.windows_overlap,
    }


def _pack_infos(setup: Setup, rules: RuleResults, version: str) -> tuple[PackInfo, ...]:
    """The selected packs and bridgecheck's own method records."""
    own = PackInfo(
        name="bridgecheck",
        title="corrected moving-load model and VBI cross-check (seed paper)",
        distribution="bridgecheck",
        version=version,
        api_version=1,
        rules=len(rules.method),
    )
    return tuple(lp.info() for lp in setup.packs) + (own,)


def _data_values_used(setup: Setup, plan: SweepPlan, rules: RuleResults) -> tuple[DataValue, ...]:
    """Every standards value the rules read, plus the corrected model's and (when cross-checked)
    the cross-check band's, marked where the project overrode them; sorted by key."""
    used: dict[str, DataValue] = {d.key: d for d in rules.packs.data_values}
    for name, key in corr.DATA_KEYS.items():
        used[key] = _data_value(setup.data, key, setup.corrected.sources.get(name, ""))
    if plan.cross_check:
        for name, key in xc.DATA_KEYS.items():
            used[key] = _data_value(setup.data, key, setup.cross.sources.get(name, ""))
    return tuple(used[k] for k in sorted(used))


def _data_value(data: StandardsData, key: str, source: str) -> DataValue:
    dv = data.get(key).data_value()
    return replace(dv, overridden_by=source) if source.startswith("project") else dv


def _deck_acceleration_limit(results: tuple[CheckResult, ...]) -> float | None:
    """The strictest capacity of the results that check the deck acceleration (any pack)."""
    limits = [
        float(r.capacity)
        for r, _ in walk_results(results)
        if r.quantity == DECK_ACCELERATION and r.capacity is not None
    ]
    return min(limits) if limits else None


def _settings_record(
    project: Project,
    setup: Setup,
    plan: SweepPlan,
    tables: AnalysisTables,
    rules: RuleResults,
    executor_label: str,
) -> dict[str, Any]:
    """``CheckReport.settings``: what the run used, as plain data."""
    a = project.analysis
    cm = setup.corrected
    out: dict[str, Any] = {
        "analysis_model": a.model,
        "sweep_model": plan.sweep_model,
        "corrected_model": {
            **cm.as_dict(),
            "source": "; ".join(f"{k}: {v}" for k, v in cm.sources.items()),
        }
        if plan.corrected
        else None,
        "cross_check": {
            **setup.cross.as_dict(),
            "not_checked": [list(x) for x in plan.not_checked],
            "speeds": {k: len(v) for k, v in plan.vbi_speeds_kmh.items()},
        }
        if a.cross_check == "vbi"
        else None,
        "solver": {k: getattr(project.solver, k) for k in project.solver.__dataclass_fields__},
        "acceleration_cutoff_hz": setup.acceleration_cutoff_hz,
        "standards": list(a.standards),
        "national_annex": a.national_annex,
        "executor": executor_label,
        "workers": project.workers,
    }
    if project.irregularity is not None:
        irregular = tables.irregular
        out["irregularity"] = None if irregular is None else irregular.as_dict()
    limit = _deck_acceleration_limit(rules.packs.results)
    if limit is not None:
        out["deck_acceleration_limit_ms2"] = limit
    return out
