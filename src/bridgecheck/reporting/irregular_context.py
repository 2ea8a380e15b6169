"""The report chapter of the irregular-track VBI (``[irregularity]``): plain template data.

:func:`irregular_section` turns ``CheckReport.irregular``
(:class:`bridgecheck.analysis.irregular_track.IrregularTrack`) into the context of
``templates/partials/irregular_track.html``: the rail (how it was made, σ per wavelength band
against the spectrum, a plot of sample 0), the statistics per train and speed on the bridge and
on plain track, the vehicle checks with the statistic each one used, the contact losses and the
DAF note (the design DAF keeps the smooth bridge run). ``{"ran": False}`` without it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from bridgecheck.analysis.report import CheckReport
from bridgecheck.reporting.context import DASH, fmt_num, fmt_pct, fmt_speed, limits_of
from bridgecheck.rules import quantities as Q
from bridgecheck.rules.results import walk_results
from bridgecheck.units import ms_to_kmh

__all__ = ["QUANTITIES", "irregular_section"]

#: The vehicle quantities of the chapter: (statistics name, check quantity, label, unit).
QUANTITIES: tuple[tuple[str, str, str, str], ...] = (
    ("body_acceleration_m_s2", Q.CAR_BODY_ACCELERATION, "b_v", "m/s²"),
    ("sperling", Q.RIDE_INDEX, "Sperling Wz", "-"),
    ("wheel_unloading", Q.WHEEL_UNLOADING, "ΔP/P", "-"),
)
#: Sub-bands of the sampled band whose σ is tabled [m] (cut where they fall inside it).
_BAND_CUTS_M = (3.0, 25.0, 70.0)
#: Points of the rail plot.
_PLOT_POINTS = 4000


def _bands(band: tuple[float, float]) -> list[tuple[float, float]]:
    lo, hi = band
    cuts = [lo, *(c for c in _BAND_CUTS_M if lo < c < hi), hi]
    return [band] + ([(a, b) for a, b in itertools.pairwise(cuts)] if len(cuts) > 2 else [])


def _sigma_rows(irr: Any, profile: Any) -> list[dict[str, str]]:
    """σ per band of the profile (sample 0) and of the spectrum."""
    from bridgecheck.irregularity.estimate import band_rms_m, resolvable

    spec = irr.spec
    if spec.wavelengths_m is None:
        return []
    preset = spec.spectrum_preset()
    rows = []
    for b in _bands(spec.wavelengths_m):
        ok, why = resolvable(profile, b)
        rows.append(
            {
                "band": f"{b[0]:g}–{b[1]:g}",
                "sample": fmt_num(band_rms_m(profile, b) * 1e3, 4) if ok else DASH,
                "spectrum": DASH if preset is None else fmt_num(preset.rms_m(b) * 1e3, 4),
                "note": why,
            }
        )
    return rows


def _rail_rows(irr: Any) -> list[dict[str, str]]:
    s = irr.spec
    rule = {
        "cross_check": "every VBI cross-check speed",
        "resonances": "V_res,i of each cross-checked order and the highest cross-check speed",
    }.get(s.check_speeds if isinstance(s.check_speeds, str) else "", "as listed in the project")
    run = "; ".join(
        f"{name}: " + ", ".join(fmt_speed(float(ms_to_kmh(v))) for v in st.speeds_m_s) + " km/h"
        for name, st in irr.runs.items()
    )
    speeds = f"{rule} ({run})"
    rows = [
        ("Rail", irr.description),
        ("Spectrum", s.spectrum or DASH),
        ("Measured profile", s.origin if s.profile is not None else DASH),
        (
            "Wavelength band",
            DASH if s.wavelengths_m is None else "{:g}–{:g} m".format(*s.wavelengths_m),
        ),
        ("Samples", str(s.n_samples)),
        (
            "Seeds",
            DASH
            if s.spectrum is None
            else f"{s.seed}…{s.seed + s.n_samples - 1} (sample i: seed + i)",
        ),
        (
            "Approach",
            f"{s.approach_m:g} m" if s.approach_m is not None else "max(30 m, 4 τ v) per speed",
        ),
        ("Speeds", speeds),
    ]
    return [{"quantity": k, "value": v} for k, v in rows]


def _stat(st: Any, q: str, stat: str, where: str) -> np.ndarray:
    if where != "bridge" and not st.has_plain_track:
        return np.full(st.speeds_m_s.size, math.nan)
    return np.asarray(st.statistic(q, stat, where), dtype=float)


def _speed_rows(name: str, st: Any) -> list[dict[str, Any]]:
    """One row per speed: mean, p95 and CoV on the bridge, mean on plain track, per quantity."""
    cols: dict[str, dict[str, np.ndarray]] = {}
    for q, _, _, _ in QUANTITIES:
        cols[q] = {k: _stat(st, q, k, "bridge") for k in ("mean", "p95", "cov")} | {
            "track": _stat(st, q, "mean", "track")
        }
    lost = _stat(st, "contact_loss", "mean", "bridge")
    daf = _stat(st, "daf", "mean", "bridge")
    rows = []
    for j, v in enumerate(st.speeds_m_s):
        row: dict[str, Any] = {"train": name, "speed": fmt_speed(float(ms_to_kmh(v)))}
        for q, c in cols.items():
            row[q] = {
                "mean": fmt_num(c["mean"][j], 3),
                "p95": fmt_num(c["p95"][j], 3),
                "cov": fmt_pct(c["cov"][j], 0),
                "track": fmt_num(c["track"][j], 3),
            }
        row["contact_loss"] = fmt_pct(lost[j], 0)
        row["lost"] = bool(lost[j] > 0)
        row["daf"] = fmt_num(daf[j], 4)
        rows.append(row)
    return rows


def _point_rows(irr: Any) -> tuple[list[str], list[dict[str, Any]]]:
    """b_v per body point: one row per train and speed, the mean on the bridge and on plain
    track for each point."""
    df = irr.body_points()
    if not len(df):
        return [], []
    points = list(dict.fromkeys(df["point"]))
    rows = []
    for (train, v), g in df.groupby(["train", "speed_kmh"], sort=False):
        cells = []
        for pt in points:
            for where in ("bridge", "track"):
                sel = g[(g["point"] == pt) & (g["where"] == where)]
                cells.append(fmt_num(float(sel["mean"].iloc[0]), 3) if len(sel) else DASH)
        rows.append({"train": train, "speed": fmt_speed(float(v)), "cells": cells})
    return points, rows


def _checks(report: CheckReport) -> list[dict[str, str]]:
    """The vehicle checks and the statistic each one used."""
    wanted = {q for _, q, _, _ in QUANTITIES}
    out = []
    for r, _ in walk_results(list(report.results)):
        if r.quantity not in wanted:
            continue
        label = str(r.inputs.get("statistic_label", ""))
        if not label and "contact_loss_speeds_kmh" in r.inputs:
            label = "wheel contact lost (any sample)"
        elif not label:
            label = "smooth-track VBI (lower bound)" if r.note.startswith("smooth track") else DASH
        out.append(
            {
                "rule": r.rule_id,
                "status": str(r.status),
                "statistic": label,
                "demand": fmt_num(r.demand, 4),
                "capacity": fmt_num(r.capacity, 4),
                "unit": r.unit,
                "speed": fmt_speed(r.governing.get("speed_kmh")),
            }
        )
    return out


def _smooth_daf(report: CheckReport, train: str, speeds_kmh: Sequence[float]) -> list[str]:
    df = report.sweeps
    if df is None or "model" not in df:
        return [DASH for _ in speeds_kmh]
    rows = df[(df["train"] == train) & (df["model"] == "vbi")]
    out = []
    for v in speeds_kmh:
        at = rows[np.isclose(rows["speed_kmh"].to_numpy(dtype=float), v, rtol=0, atol=1e-6)]
        out.append(fmt_num(float(at["daf"].iloc[0]), 4) if len(at) else DASH)
    return out


def _figures(report: CheckReport, irr: Any) -> tuple[str, str]:
    from bridgecheck.reporting import irregular_figures as F

    panels = []
    for q, quantity, label, unit in QUANTITIES:
        series = []
        for name, st in irr.runs.items():
            v = [float(ms_to_kmh(x)) for x in st.speeds_m_s]
            series.append(
                F.Series(
                    train=name,
                    speeds_kmh=v,
                    mean=_stat(st, q, "mean", "bridge"),
                    std=_stat(st, q, "std", "bridge"),
                    low=_stat(st, q, "min", "bridge"),
                    high=_stat(st, q, "max", "bridge"),
                    track_mean=_stat(st, q, "mean", "track") if st.has_plain_track else None,
                )
            )
        lims = [(lim.value, lim.label) for lim in limits_of(report.results, quantity, unit)]
        unit_txt = "" if unit == "-" else f" [{unit}]"
        panels.append(F.Panel(f"{label}{unit_txt}", series, lims))
    stats = F.statistics_figure(panels, "vehicle statistics on the irregular track")
    first = next(iter(irr.runs.values()))
    x0, x1 = first.x_range_m
    prof = irr.spec.profile_for(0, x0, x1)
    x = np.linspace(x0, x1, _PLOT_POINTS)
    deck = float(report.project.bridge.span_m)
    rail = F.rail_figure(x, prof.elevation_m(x) * 1e3, deck, "rail profile, sample 0")
    return rail, stats


def irregular_section(report: CheckReport, with_figures: bool = True) -> dict[str, Any]:
    """The chapter's context (module docstring)."""
    irr = report.irregular
    requested = getattr(report.project, "irregularity", None) is not None
    if irr is None or not irr.runs:
        reasons = [] if irr is None else [{"train": t, "why": w} for t, w in irr.not_run]
        return {"ran": False, "requested": requested, "not_run": reasons}
    first = next(iter(irr.runs.values()))
    prof = irr.spec.profile_for(0, *first.x_range_m)
    rail, stats = _figures(report, irr) if with_figures else ("", "")
    points, point_rows = _point_rows(irr)
    trains = []
    for name, st in irr.runs.items():
        rows = _speed_rows(name, st)
        smooth = _smooth_daf(report, name, [float(ms_to_kmh(v)) for v in st.speeds_m_s])
        for row, d in zip(rows, smooth, strict=True):
            row["daf_smooth"] = d
        trains.append(
            {"name": name, "rows": rows, "x_range": "{:.0f} … {:.0f} m".format(*st.x_range_m)}
        )
    return {
        "ran": True,
        "requested": requested,
        "rail": _rail_rows(irr),
        "sigma": _sigma_rows(irr, prof),
        "n_samples": irr.spec.n_samples,
        "trains": trains,
        "checks": _checks(report),
        "points": points,
        "point_rows": point_rows,
        "contact_losses": len(irr.contact_losses()),
        "not_run": [{"train": t, "why": w} for t, w in irr.not_run],
        "rail_figure": rail,
        "statistics_figure": stats,
    }
