"""The report's chapter on a bridge of several spans (continuous girder or viaduct): plain
template context built from a :class:`~bridgecheck.analysis.report.CheckReport`;
``{"ran": False}`` for one span.

- the girder drawn (spans, supports, the points where maxima are taken, the piers);
- the modes of the whole structure with the span each dominates, which ones are significant
  (their resonance speeds count, :mod:`bridgecheck.analysis.significant_modes`) and the first
  resonance speed f_n·L_V of each for every train;
- per span: the design maxima over every train and speed of the analysis model (deflection,
  deflection DAF, deck acceleration, sagging moment and its DAF, each with its train and speed;
  the DAFs against the exact static value of the same train over the same points); per pier:
  the hogging moment and its DAF; the deflection and deck-acceleration envelopes along the
  girder at each train's governing speed (every span point). A viaduct of identical simple
  spans is checked on one deck: one row stands for every span;
- a viaduct: the car-body maximum against the number of spans crossed (its convergence).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.report import CheckReport
from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.analysis.significant_modes import PARTICIPATION_SHARE, significant_modes
from bridgecheck.analysis.span_columns import pier_numbers, span_numbers
from bridgecheck.model.decks import identical_decks
from bridgecheck.reporting import spans_figures as sfigs
from bridgecheck.reporting.context import DASH, fmt_num, fmt_speed

__all__ = ["spans_section"]

#: Modes tabled and drawn.
_MODES_SHOWN = 6
_CORRECTED = "corrected_moving_load"


def _model_rows(report: CheckReport) -> pd.DataFrame:
    """The analysis model's sweep rows (corrected moving load by default) on the grid."""
    sw = report.sweeps
    model = report.project.analysis.model
    rows = sw[sw["model"] == model]
    if "in_grid" in rows:
        rows = rows[rows["in_grid"].astype(bool)]
    return rows


def _filled(rows: pd.DataFrame) -> list[str]:
    """The columns the analysis model filled (the sweep table also holds other models')."""
    return [str(c) for c in rows.columns if rows[c].notna().any()]


def _at_max(rows: pd.DataFrame, col: str) -> tuple[str, str, str]:
    """(value, train, speed) at the maximum of ``col``."""
    if col not in rows or len(rows) == 0:
        return DASH, DASH, DASH
    vals = rows[col].to_numpy(dtype=float)
    if not np.any(np.isfinite(vals)):
        return DASH, DASH, DASH
    k = int(np.nanargmax(vals))
    return fmt_num(vals[k]), str(rows["train"].iloc[k]), fmt_speed(rows["speed_kmh"].iloc[k])


def _span_rows(report: CheckReport, rows: pd.DataFrame) -> list[dict[str, str]]:
    b = report.project.bridge
    nums = span_numbers(_filled(rows))
    out = []
    if not nums:  # one deck of identical simple spans, swept as one span
        d, dt, dv = _at_max(rows, "max_displacement_mm")
        f, ft, fv = _at_max(rows, "daf")
        a, at, av = _at_max(rows, "max_acceleration_ms2")
        label = f"1–{b.n_spans}" if identical_decks(b) else "1"
        out.append(
            {
                "span": label,
                "length": fmt_num(b.spans[0]),
                "disp": d,
                "disp_case": f"{dt} @ {dv}",
                "daf": f,
                "daf_case": f"{ft} @ {fv}",
                "acc": a,
                "acc_case": f"{at} @ {av}",
                "sag": DASH,
                "sag_static": DASH,
                "sag_case": "",
                "sag_daf": DASH,
                "sag_daf_case": "",
            }
        )
        return out
    for k in nums:
        d, dt, dv = _at_max(rows, f"span_{k}_max_displacement_mm")
        f, ft, fv = _at_max(rows, f"span_{k}_daf")
        a, at, av = _at_max(rows, f"span_{k}_max_acceleration_ms2")
        m, mt, mv = _at_max(rows, f"span_{k}_max_sagging_moment_knm")
        md, mdt, mdv = _at_max(rows, f"span_{k}_moment_daf")
        st: Any = (
            rows[rows["train"] == mt][f"span_{k}_static_sagging_moment_knm"] if mt != DASH else []
        )
        out.append(
            {
                "span": str(k),
                "length": fmt_num(b.spans[k - 1]),
                "disp": d,
                "disp_case": f"{dt} @ {dv}",
                "daf": f,
                "daf_case": f"{ft} @ {fv}",
                "acc": a,
                "acc_case": f"{at} @ {av}",
                "sag": m,
                "sag_static": fmt_num(float(np.max(st))) if len(st) else DASH,
                "sag_case": f"{mt} @ {mv}",
                "sag_daf": md,
                "sag_daf_case": f"{mdt} @ {mdv}",
            }
        )
    return out


def _pier_rows(report: CheckReport, rows: pd.DataFrame) -> list[dict[str, str]]:
    piers = report.project.bridge.pier_x_m
    out = []
    for k in pier_numbers(_filled(rows)):
        m, mt, mv = _at_max(rows, f"pier_{k}_max_moment_knm")
        f, ft, fv = _at_max(rows, f"pier_{k}_daf")
        st: Any = rows[rows["train"] == mt][f"pier_{k}_static_moment_knm"] if mt != DASH else []
        out.append(
            {
                "pier": str(k),
                "x": fmt_num(piers[k - 1]),
                "hog": m,
                "hog_case": f"{mt} @ {mv}",
                "hog_static": fmt_num(float(np.max(st))) if len(st) else DASH,
                "daf": f,
                "daf_case": f"{ft} @ {fv}",
            }
        )
    return out


def _modes(report: CheckReport, figures: bool) -> dict[str, Any]:
    b = report.project.bridge
    cutoff = report.settings.get("acceleration_cutoff_hz")
    sig = {m.mode: m for m in significant_modes(b, cutoff)}
    n = min(_MODES_SHOWN, b.n_modes_total)
    md = b.modes(n)
    edges = b.support_x_m
    x = np.linspace(0.0, b.length_m, 60 * b.n_spans + 1)
    shapes = md.shape(x).T
    probe = np.concatenate(
        [edges[k] + np.linspace(0.02, 0.98, 50) * L for k, L in enumerate(b.spans)]
    )
    dom = b.span_index(probe[np.argmax(np.abs(md.shape(probe)), axis=0)]) + 1
    rows = [
        {
            "mode": str(k + 1),
            "f": fmt_num(md.omega[k] / (2 * np.pi)),
            "span": str(int(dom[k])),
            "significant": "yes" if (k + 1) in sig else "no",
        }
        for k in range(n)
    ]
    res = []
    for t in report.project.trains:
        lv = t.characteristic_length_m
        if lv is None:
            continue
        res.append(
            {
                "train": t.name,
                "speeds": ", ".join(
                    f"mode {m.mode}: {fmt_speed(resonance_speed_kmh(m.frequency_hz, lv, 1))}"
                    for m in sig.values()
                ),
            }
        )
    fig = ""
    if figures:
        fig = sfigs.mode_shapes_figure(
            x.tolist(),
            shapes.tolist(),
            (md.omega / (2 * np.pi)).tolist(),
            [(k + 1) in sig for k in range(n)],
            edges.tolist(),
        )
    return {
        "rows": rows,
        "resonance": res,
        "figure": fig,
        "share": f"{100 * PARTICIPATION_SHARE:g} %",
        "cutoff": fmt_num(cutoff) if cutoff is not None else DASH,
    }


def _envelopes(report: CheckReport, figures: bool) -> str:
    """Envelope figure from the time histories that carry per-point maxima (the swept model at
    each train's governing speed); "" when there are none."""
    curves = []
    for label, r in dict(report.histories).items():
        spans = getattr(r, "spans", ())
        if not spans or "(vbi)" in label:
            continue
        x = [float(v) for s in spans for v in s.x_m]
        w = [1e3 * float(v) for s in spans for v in s.point_max_displacement_m]
        a = [float(v) for s in spans for v in s.point_max_acceleration_m_s2]
        curves.append((label, x, w, a))
    if not figures or not curves:
        return ""
    return sfigs.envelope_figure(curves, report.project.bridge.support_x_m.tolist())


def _study(report: CheckReport, figures: bool) -> dict[str, Any]:
    s = report.span_study
    if s is None:
        return {"ran": False}
    rows = [
        {"n": str(n), "body": fmt_num(a), "deck": fmt_num(d * 1e3)}
        for n, a, d in zip(
            s.n_spans, s.max_body_acceleration_m_s2, s.max_deck_displacement_m, strict=True
        )
    ]
    label = f"{s.train}, {fmt_speed(s.speed_m_s * 3.6)} km/h ({s.model.replace('_', ' ')})"
    fig = ""
    if figures:
        fig = sfigs.span_count_figure(
            list(s.n_spans),
            list(s.max_body_acceleration_m_s2),
            report.project.bridge.n_spans,
            label,
        )
    return {
        "ran": True,
        "rows": rows,
        "label": label,
        "figure": fig,
        "change": fmt_num(100 * s.last_change, 3),
    }


def spans_section(report: CheckReport, figures: bool = True) -> dict[str, Any]:
    """The chapter's context (module docstring); ``{"ran": False}`` for one span."""
    b = report.project.bridge
    if b.is_single_span:
        return {"ran": False}
    rows = _model_rows(report)
    edges = b.support_x_m
    u = np.arange(1, 10) / 10.0
    points = np.concatenate([edges[k] + u * L for k, L in enumerate(b.spans)])
    piers = b.pier_x_m if b.is_continuous else np.zeros(0)
    kind = "continuous girder" if b.is_continuous else "viaduct of simple spans"
    return {
        "ran": True,
        "kind": kind,
        "spans": " + ".join(f"{s:g}" for s in b.spans),
        "length": fmt_num(b.length_m),
        "n_spans": b.n_spans,
        "identical_decks": identical_decks(b),
        "girder_figure": sfigs.girder_figure(
            edges.tolist(), b.is_continuous, points.tolist(), piers.tolist()
        )
        if figures
        else "",
        "modes": _modes(report, figures),
        "span_rows": _span_rows(report, rows),
        "envelope_figure": _envelopes(report, figures),
        "pier_rows": _pier_rows(report, rows),
        "model": report.project.analysis.model.replace("_", " "),
        "study": _study(report, figures),
    }
