"""``bridgecheck.check(project) -> CheckReport``: sweeps, corrected model, VBI cross-check, rules.

Stages (timed in ``CheckReport.timings``):

1. resolve the rule packs named in ``analysis.standards`` (entry points, did-you-mean on typos)
   and load their standards data (with the National Annex overlay if one is named);
2. sweep the analysis model over the checked speeds (plus the cross-check speeds) for every
   train; with the default ``corrected_moving_load`` the moving-load sweep is corrected
   (:mod:`bridgecheck.analysis.corrected_model`);
3. VBI cross-check near each resonance in range (:mod:`bridgecheck.analysis.cross_check`); where VBI is not
   enveloped, the VBI value governs the design DAF;
4. time histories at the governing speed; 5. every rule of every selected pack.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import replace
from datetime import UTC, datetime
from importlib import metadata
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis import corrected_model as corr
from bridgecheck.analysis import cross_check as xc
from bridgecheck.analysis.report import CheckReport
from bridgecheck.errors import InputError, SolverError
from bridgecheck.model.project import Project
from bridgecheck.rules.context import CheckContext
from bridgecheck.rules.data import StandardsData, load_standards
from bridgecheck.rules.engine import run_packs
from bridgecheck.rules.registry import LoadedPack, Registry, discover
from bridgecheck.rules.results import CheckResult, ClauseRef, DataValue, PackInfo, Status

PAPER_DATA = {"paper": "paper/corrected_model.toml"}
MAX_RESONANCE_ORDERS = 10


def _sweep(
    bridge: Any,
    trains: list[Any],
    speeds: np.ndarray,
    model: str,
    settings: Any,
    executor: Any,
    progress: Callable[[int, int], None] | None,
) -> pd.DataFrame:
    from bridgecheck.analysis.sweeps import sweep_many

    return sweep_many(bridge, trains, speeds, model, settings, executor, progress)


def _solve(bridge: Any, train: Any, speed_m_s: float, model: str, settings: Any) -> Any:
    from bridgecheck.solvers import solve

    return solve(bridge, train, speed_m_s, model, settings)


def _packages() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in ("bridgecheck", "numpy", "scipy", "pandas", "jinja2", "weasyprint", "matplotlib"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def _resonance_table(project: Project) -> pd.DataFrame:
    rows = []
    f1 = project.bridge.first_frequency_hz
    sp = project.analysis.speeds_kmh
    lo, hi = float(sp.min()), float(sp.max())
    for t in project.trains:
        if t.characteristic_length_m is None:
            continue
        for i in range(1, MAX_RESONANCE_ORDERS + 1):
            v = 3.6 * f1 * t.characteristic_length_m / i
            rows.append(
                {
                    "train": t.name,
                    "order": i,
                    "speed_kmh": v,
                    "speed_m_s": v / 3.6,
                    "characteristic_length_m": t.characteristic_length_m,
                    "frequency_hz": f1,
                    "in_range": bool(lo <= v <= hi),
                }
            )
            if v < lo:
                break
    return pd.DataFrame(
        rows,
        columns=[
            "train",
            "order",
            "speed_kmh",
            "speed_m_s",
            "characteristic_length_m",
            "frequency_hz",
            "in_range",
        ],
    )


def _executor(project: Project, executor: Executor | str | None) -> tuple[Any, Executor | None]:
    """(executor argument for sweeps, pool we own and must shut down)."""
    if executor is not None:
        return executor, None
    if project.serial or project.workers == 1:
        return "serial", None
    from bridgecheck.analysis.sweeps import default_executor

    pool = default_executor(project.workers)
    return pool, pool


def resolve_packs(project: Project, registry: Registry | None = None) -> list[LoadedPack]:
    reg = discover() if registry is None else registry
    return reg.resolve(project.analysis.standards)


def load_data(packs: list[LoadedPack], national_annex: str | None = None) -> StandardsData:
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


def check(
    project: Project,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    *,
    registry: Registry | None = None,
) -> CheckReport:
    """Run every check of ``project`` and return the :class:`~bridgecheck.rules.results.CheckReport`.

    Args:
        project: from :func:`bridgecheck.model.project.load_project`.
        executor: a ``concurrent.futures.Executor`` (used, not shut down) or ``"serial"``; None →
            the project's ``[solver] serial/workers`` settings (a process pool by default).
        progress: ``callable(done, total)`` over sweep tasks.
        registry: rule packs to use (default: every installed ``bridgecheck.rulepacks`` pack).
    """
    if not isinstance(project, Project):
        raise InputError("project", type(project).__name__, "a Project from load_project()")
    timings: dict[str, float] = {}
    t_all = time.perf_counter()

    t0 = time.perf_counter()
    packs = resolve_packs(project, registry)
    data = load_data(packs, project.analysis.national_annex)
    cm = corr.CorrectedModel.from_data(data, project.corrected_model)
    xs = xc.CrossCheckSettings.from_data(data, project.cross_check)
    timings["setup_s"] = time.perf_counter() - t0

    a = project.analysis
    bridge = project.bridge
    trains = list(project.trains)
    f1 = bridge.first_frequency_hz
    grid = a.speeds_kmh
    rng = (float(grid.min()), float(grid.max()))
    want_xc = a.cross_check == "vbi" and a.model != "vbi"
    xc_speeds: dict[str, np.ndarray] = {}
    not_checked: list[tuple[str, str]] = []
    if want_xc:
        for t in trains:
            if not t.has_vehicle_data:
                not_checked.append(
                    (
                        t.name,
                        "no vehicle data (masses and suspension): VBI "
                        "cannot be run, so it cannot be cross-checked",
                    )
                )
                continue
            if t.characteristic_length_m is None:
                not_checked.append((t.name, "no characteristic length, resonance speeds unknown"))
                continue
            s = xc.plan_speeds(t, f1, rng, xs)
            if s.size == 0:
                not_checked.append((t.name, "no resonance order inside the checked speed range"))
                continue
            xc_speeds[t.name] = s

    settings = project.solver
    sweep_model = "moving_load" if a.model == "corrected_moving_load" else a.model
    ex_arg, own = _executor(project, executor)
    try:
        t0 = time.perf_counter()
        frames = []
        for t in trains:
            speeds = (
                grid
                if t.name not in xc_speeds
                else np.unique(np.round(np.concatenate([grid, xc_speeds[t.name]]), 6))
            )
            frames.append(_sweep(bridge, [t], speeds, sweep_model, settings, ex_arg, progress))
        raw = pd.concat(frames, ignore_index=True)
        raw["in_grid"] = np.isin(
            np.round(raw["speed_kmh"].to_numpy(dtype=float), 6), np.round(grid, 6)
        )
        timings[f"sweep_{sweep_model}_s"] = time.perf_counter() - t0

        if a.model == "corrected_moving_load":
            parts = [
                corr.apply(raw[raw["train"] == t.name], cm, corr.first_resonance_kmh(t, f1))
                for t in trains
            ]
            model_rows = pd.concat(parts, ignore_index=True)
        else:
            model_rows = raw.copy()

        t0 = time.perf_counter()
        vbi_frames = []
        if a.model == "vbi":
            vbi_frames.append(raw.copy())
        for t in trains:
            if t.name in xc_speeds:
                df = _sweep(bridge, [t], xc_speeds[t.name], "vbi", settings, ex_arg, progress)
                df["in_grid"] = np.isin(
                    np.round(df["speed_kmh"].to_numpy(dtype=float), 6), np.round(grid, 6)
                )
                vbi_frames.append(df)
        vbi = pd.concat(vbi_frames, ignore_index=True) if vbi_frames else None
        timings["sweep_vbi_s"] = time.perf_counter() - t0

        cross = None
        if want_xc:
            tabs = [
                xc.compare(
                    t,
                    f1,
                    model_rows[model_rows["train"] == t.name],
                    vbi[(vbi["train"] == t.name) & (vbi["model"] == "vbi")],
                    xs,
                    rng,
                )
                for t in trains
                if t.name in xc_speeds
            ]
            cross = (
                pd.concat(tabs, ignore_index=True)
                if tabs
                else pd.DataFrame(columns=list(xc.TABLE_COLUMNS))
            )
        design = _design(model_rows, vbi if want_xc else None, a.model)
        _require_finite(design)
    finally:
        if own is not None:
            own.shutdown(wait=True, cancel_futures=True)

    label = {"corrected_moving_load": "corrected moving load"}.get(
        a.model, a.model.replace("_", " ")
    )
    method_results: list[CheckResult] = []
    if a.model == "corrected_moving_load":
        method_results.append(_corrected_result(cm, trains, f1))
    if want_xc:
        method_results.append(xc.result(cross, xs, not_checked, label))
    elif a.cross_check == "vbi" and a.model == "vbi":
        pass  # the analysis itself is VBI: nothing to cross-check

    sweeps = pd.concat(
        [raw]
        + ([model_rows] if a.model == "corrected_moving_load" else [])
        + ([vbi[vbi["model"] == "vbi"]] if (vbi is not None and a.model != "vbi") else []),
        ignore_index=True,
    )
    governing = _governing(design, vbi)

    t0 = time.perf_counter()
    histories = _histories(project, governing, sweep_model, want_xc and bool(xc_speeds))
    timings["histories_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    cutoff = settings.acceleration_cutoff_hz
    if cutoff is None:
        cutoff = bridge.acceleration_cutoff_hz()
    ctx = CheckContext(
        bridge=bridge,
        trains=tuple(trains),
        max_line_speed_kmh=a.max_line_speed_kmh,
        speeds_kmh=tuple(float(x) for x in grid),
        bridge_type=project.bridge_type,
        track_maintenance=a.track_maintenance,
        model=a.model,
        design=design,
        vbi=None if vbi is None else vbi[vbi["model"] == "vbi"].reset_index(drop=True),
        sweeps=sweeps,
        cross_check=cross,
        resonance=_resonance_table(project),
        solver=settings,
        acceleration_cutoff_hz=float(cutoff),
        project=project,
    )
    out = run_packs(packs, ctx, data)
    timings["rules_s"] = time.perf_counter() - t0

    used: dict[str, DataValue] = {d.key: d for d in out.data_values}
    for name, key in {**corr.DATA_KEYS, **xc.DATA_KEYS}.items():
        if key in data and (key.startswith("paper/corrected_model") or want_xc):
            sv = data.get(key)
            dv = sv.data_value()
            src = (cm.sources if key.startswith("paper/corrected_model") else xs.sources).get(
                name, ""
            )
            if src.startswith("project"):
                dv = replace(dv, overridden_by=src)
            used[key] = dv
    timings["total_s"] = time.perf_counter() - t_all
    pack_infos = tuple(lp.info() for lp in packs) + (
        PackInfo(
            name="bridgecheck",
            title="corrected moving-load model and VBI cross-check (seed paper)",
            distribution="bridgecheck",
            version=_packages().get("bridgecheck", ""),
            api_version=1,
            rules=len(method_results),
        ),
    )
    deck_lim = next(
        (
            r.capacity
            for r in out.results
            if r.rule_id == "en1990-a2:A2.4.4.2.1" and r.capacity is not None
        ),
        None,
    )
    settings_out: dict[str, Any] = {
        "analysis_model": a.model,
        "sweep_model": sweep_model,
        "corrected_model": {
            **cm.as_dict(),
            "source": "; ".join(f"{k}: {v}" for k, v in cm.sources.items()),
        }
        if a.model == "corrected_moving_load"
        else None,
        "cross_check": (
            {
                **xs.as_dict(),
                "not_checked": [list(x) for x in not_checked],
                "speeds": {k: len(v) for k, v in xc_speeds.items()},
            }
            if a.cross_check == "vbi"
            else None
        ),
        "solver": {k: getattr(settings, k) for k in settings.__dataclass_fields__},
        "acceleration_cutoff_hz": float(cutoff),
        "standards": list(a.standards),
        "national_annex": a.national_annex,
        "executor": ex_arg if isinstance(ex_arg, str) else type(ex_arg).__name__,
        "workers": project.workers,
    }
    if deck_lim is not None:
        settings_out["deck_acceleration_limit_ms2"] = float(deck_lim)
    return CheckReport(
        project=project,
        results=tuple(method_results) + out.results,
        sweeps=sweeps,
        resonance=ctx.resonance,
        cross_check=cross,
        governing=governing,
        histories=histories,
        packs=pack_infos,
        data_values=tuple(used[k] for k in sorted(used)),
        settings=settings_out,
        software=_packages(),
        created=datetime.now(UTC).isoformat(timespec="seconds"),
        timings={**timings, **{f"rules_{k}_s": v for k, v in out.seconds.items()}},
    )


def _design(model_rows: pd.DataFrame, vbi: pd.DataFrame | None, model: str) -> pd.DataFrame:
    """Per train and speed: the design DAF and deck acceleration (the larger of the analysis model
    and VBI where VBI was run for the cross-check)."""
    d = model_rows[
        [
            "train",
            "speed_kmh",
            "daf",
            "max_displacement_mm",
            "static_displacement_mm",
            "max_acceleration_ms2",
        ]
    ].copy()
    d["daf_source"] = model
    d["acceleration_source"] = model
    if vbi is not None and len(vbi):
        w = vbi[vbi["model"] == "vbi"][
            ["train", "speed_kmh", "daf", "max_displacement_mm", "max_acceleration_ms2"]
        ]
        d["_k"] = np.round(d["speed_kmh"].to_numpy(dtype=float), 6)
        w = w.assign(_k=np.round(w["speed_kmh"].to_numpy(dtype=float), 6)).drop(columns="speed_kmh")
        j = d.merge(w, on=["train", "_k"], how="left", suffixes=("", "_vbi"))
        has = j["daf_vbi"].notna()
        over = has & (j["daf_vbi"] > j["daf"])
        j.loc[over, "daf"] = j.loc[over, "daf_vbi"]
        j.loc[over, "max_displacement_mm"] = j.loc[over, "max_displacement_mm_vbi"]
        j.loc[over, "daf_source"] = "vbi"
        over_a = has & (j["max_acceleration_ms2_vbi"] > j["max_acceleration_ms2"])
        j.loc[over_a, "max_acceleration_ms2"] = j.loc[over_a, "max_acceleration_ms2_vbi"]
        j.loc[over_a, "acceleration_source"] = "vbi"
        d = j.drop(columns=["_k", "daf_vbi", "max_displacement_mm_vbi", "max_acceleration_ms2_vbi"])
    return d[list(_DESIGN)].reset_index(drop=True)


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


def _governing(design: pd.DataFrame, vbi: pd.DataFrame | None) -> pd.DataFrame:
    rows = []
    for train, g in design.groupby("train", sort=False):
        i = g["daf"].astype(float).idxmax()
        j = g["max_acceleration_ms2"].astype(float).idxmax()
        k = g["max_displacement_mm"].astype(float).idxmax()
        row: dict[str, Any] = {
            "train": train,
            "max_daf": float(g.at[i, "daf"]),
            "speed_at_max_daf_kmh": float(g.at[i, "speed_kmh"]),
            "daf_source": g.at[i, "daf_source"],
            "max_displacement_mm": float(g.at[k, "max_displacement_mm"]),
            "speed_at_max_displacement_kmh": float(g.at[k, "speed_kmh"]),
            "max_acceleration_ms2": float(g.at[j, "max_acceleration_ms2"]),
            "speed_at_max_acceleration_kmh": float(g.at[j, "speed_kmh"]),
            "acceleration_source": g.at[j, "acceleration_source"],
        }
        if vbi is not None and len(vbi):
            w = vbi[(vbi["train"] == train) & (vbi["model"] == "vbi")]
            for col in ("max_body_acceleration_ms2", "max_wheel_unloading"):
                if len(w) and col in w and w[col].notna().any():
                    m = w[col].astype(float).idxmax()
                    row[col] = float(w.at[m, col])
                    row[f"speed_at_{col}_kmh"] = float(w.at[m, "speed_kmh"])
        rows.append(row)
    return pd.DataFrame(rows)


def _histories(
    project: Project, governing: pd.DataFrame, sweep_model: str, with_vbi: bool
) -> dict[str, Any]:
    """Time histories at the governing (max design DAF) speed of each train, analysis model and
    VBI (when it was run). Keyed ``"<train> @ <speed> km/h (<model>)"``."""
    out: dict[str, Any] = {}
    st = replace(project.solver, keep_histories=True)
    by_name = {t.name: t for t in project.trains}
    for _, row in governing.iterrows():
        t = by_name[row["train"]]
        v = float(row["speed_at_max_daf_kmh"])
        models = [sweep_model] + (
            ["vbi"] if with_vbi and t.has_vehicle_data and sweep_model != "vbi" else []
        )
        for m in models:
            try:
                out[f"{t.name} @ {v:g} km/h ({m})"] = _solve(project.bridge, t, v / 3.6, m, st)
            except InputError:
                continue
    return out


def _corrected_result(cm: corr.CorrectedModel, trains: list[Any], f1: float) -> CheckResult:
    """A record (status PASS, no limit) of the correction used and its provenance."""
    bands = {}
    for t in trains:
        vr = corr.first_resonance_kmh(t, f1)
        bands[t.name] = (
            "no characteristic length: the larger factor applies at every speed"
            if vr is None
            else f"V_res,1 = {vr:.1f} km/h, band {cm.band_low * vr:.1f}–{cm.band_high * vr:.1f} km/h"
        )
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
