"""Reduce a :class:`~bridgecheck.analysis.report.CheckReport` to the plain template context.

The context holds only dicts, lists, str, int, float, bool and None (plus the figures as SVG
strings under ``figures``): templates never call domain code, so layout stays separate from
logic. Every number is formatted here, with its unit, by the helpers :func:`fmt_num`,
:func:`fmt_speed`, :func:`fmt_pct`; templates print strings.

Limits drawn on figures are found by quantity (:mod:`bridgecheck.rules.quantities`), never by
rule id: every result of quantity ``DECK_ACCELERATION`` with a capacity gives one limit line,
labelled with its rule id, whichever pack produced it. The method's numbers shown as text
(corrected-model factors and band, cross-check band, design speed factor, acceleration cut-off)
are those the run recorded, else the built-in standards values, so the text never contradicts
the check.

User text (project, bridge and train names, titles, notes) is passed through unchanged as plain
``str``: the jinja2 environment autoescapes it, so it can never become markup.
"""

from __future__ import annotations

import math
import platform
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck import __version__
from bridgecheck.analysis import corrected_model as corr
from bridgecheck.analysis import cross_check as xc
from bridgecheck.analysis.report import CheckReport
from bridgecheck.model.bridge import AccelerationCutoff
from bridgecheck.model.project import DESIGN_SPEED_FACTOR_KEY
from bridgecheck.reporting import figures as figs
from bridgecheck.rules.data import StandardsData, builtin_document, builtin_value
from bridgecheck.rules.quantities import DECK_ACCELERATION
from bridgecheck.rules.results import CheckResult, walk_results
from bridgecheck.units import kmh_to_ms, ms_to_kmh, n_to_kn

__all__ = [
    "STATUS_LABELS",
    "Limit",
    "build_context",
    "fmt_fixed",
    "fmt_num",
    "fmt_pct",
    "fmt_speed",
    "fmt_value",
    "limits_of",
]

STATUS_LABELS = {"pass": "PASS", "fail": "FAIL", "warn": "WARN", "n/a": "N/A", "error": "ERROR"}
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
DASH = "–"
#: More trains than this: compact layout (one summary table, half-width axle diagrams, one
#: small-multiples DAF figure).
COMPACT_TRAINS = 3


# ---------------------------------------------------------------------------------- formatting
def fmt_num(x: Any, sig: int = 4) -> str:
    """Format a number for a table: ``sig`` significant digits, fixed notation between 1e-3 and
    1e6, otherwise ``a.bcd × 10ⁿ``; None / NaN → an en dash; ints stay ints."""
    if x is None:
        return DASH
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(v):
        return DASH if math.isnan(v) else ("∞" if v > 0 else "−∞")
    if v == 0:
        return "0"
    a = abs(v)
    e = math.floor(math.log10(a))
    if -3 <= e < 6:
        decimals = max(0, sig - 1 - e)
        s = f"{v:.{decimals}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
    else:
        m = v / 10**e
        if round(abs(m), sig - 1) >= 10:
            m, e = m / 10, e + 1
        mant = f"{m:.{sig - 1}f}".rstrip("0").rstrip(".")
        s = f"{mant} × 10{str(e).translate(_SUPERSCRIPT)}"
    return s.replace("-", "−")


def fmt_fixed(x: Any, decimals: int = 3) -> str:
    """Fixed decimals for table columns (DAF, accelerations), so a column lines up."""
    v = _f(x)
    if v is None:
        return DASH
    return f"{v:.{decimals}f}".replace("-", "−")


def fmt_speed(x: Any) -> str:
    """Speeds in km/h: whole numbers without decimals, else one decimal."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return DASH
    v = float(x)
    return f"{v:.0f}" if abs(v - round(v)) < 0.05 else f"{v:.1f}"


def fmt_pct(x: Any, decimals: int = 1) -> str:
    """A ratio as a percentage: 0.834 → ``83.4 %``."""
    if x is None:
        return DASH
    v = float(x)
    if not math.isfinite(v):
        return DASH
    return f"{100 * v:.{decimals}f} %".replace("-", "−")


def fmt_value(x: Any) -> str:
    """Any input value (number, str, list, mapping) as one line of text."""
    if isinstance(x, (list, tuple)):
        if len(x) > 8:
            return ", ".join(fmt_value(i) for i in x[:6]) + f", … ({len(x)} values)"
        return ", ".join(fmt_value(i) for i in x)
    if isinstance(x, Mapping):
        return "; ".join(f"{k} = {fmt_value(i)}" for k, i in x.items())
    if isinstance(x, (float, np.floating)) or (
        isinstance(x, (int, np.integer)) and not isinstance(x, bool)
    ):
        return fmt_num(x)
    if isinstance(x, bool):
        return "yes" if x else "no"
    if x is None:
        return DASH
    return str(x)


def _f(x: Any) -> float | None:
    """Plain float or None (for the serialisable context)."""
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _governing_text(g: Mapping[str, Any]) -> str:
    parts = []
    for k, v in g.items():
        if k == "speed_kmh":
            parts.append(f"{fmt_speed(v)} km/h")
        elif k == "train":
            parts.insert(0, str(v))
        elif k == "model":
            parts.append(figs.MODEL_LABELS.get(str(v), str(v)))
        elif k == "x_m":
            parts.append(f"x = {fmt_num(v)} m")
        else:
            parts.append(f"{k} = {fmt_value(v)}")
    return ", ".join(parts) if parts else DASH


# ------------------------------------------------------------------------- numbers of the method
def _builtin_paper() -> StandardsData:
    return StandardsData({"paper": builtin_document("paper")})


def _corrected_defaults() -> dict[str, Any]:
    """The corrected model's factors and band from the built-in standards, with their source."""
    cm = corr.CorrectedModel.from_data(_builtin_paper())
    return {**cm.as_dict(), "source": "; ".join(f"{k}: {v}" for k, v in cm.sources.items())}


def _cross_defaults() -> dict[str, Any]:
    """The cross-check band from the built-in standards and bridgecheck's default status policy."""
    return {
        "band_low": xc.builtin_band("band_low"),
        "band_high": xc.builtin_band("band_high"),
        "on_miss": xc.DEFAULTS["on_miss"],
    }


def _merged(report: CheckReport, key: str, defaults: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults, then the project's overrides, then what the run recorded under ``key``."""
    out = dict(defaults)
    proj = getattr(report.project, key, None) or {}
    out.update({k: v for k, v in dict(proj).items() if v is not None})
    rec = report.settings.get(key) if isinstance(report.settings, Mapping) else None
    if isinstance(rec, Mapping):
        out.update({k: v for k, v in rec.items() if v is not None})
    return out


def _standard_number(report: CheckReport, key: str) -> tuple[float, str]:
    """(value, clause) of a standards number as the run's rules used it (National Annex
    included), else its built-in value."""
    for d in report.data_values:
        if d.key == key:
            return float(d.value), d.clause
    sv = builtin_value(key)
    return float(sv.si), sv.clause


def _document_name(doc_id: str) -> str:
    return builtin_document(doc_id).document


# ---------------------------------------------------------------------------------- limits
@dataclass(frozen=True)
class Limit:
    """One limit line of a figure: the capacity of one result of the figure's quantity."""

    value: float
    label: str
    rule_id: str
    pack: str


def _limit_label(r: CheckResult, unit: str) -> str:
    capacity = float(r.capacity) if r.capacity is not None else math.nan
    who = (
        r.rule_id if not r.pack or r.rule_id.startswith(f"{r.pack}:") else f"{r.rule_id}, {r.pack}"
    )
    return f"limit {fmt_num(capacity, 3)} {unit} ({who})"


def limits_of(results: Sequence[CheckResult], quantity: str, unit: str) -> list[Limit]:
    """One :class:`Limit` per result (sub-results included) of ``quantity`` with a capacity, in
    result order, whatever pack produced it; ``unit`` is printed in the labels."""
    return [
        Limit(float(r.capacity), _limit_label(r, unit), r.rule_id, r.pack)
        for r, _ in walk_results(list(results))
        if r.quantity == quantity and r.capacity is not None
    ]


def _strictest(limits: Sequence[Limit]) -> Limit | None:
    return min(limits, key=lambda lim: lim.value) if limits else None


# ---------------------------------------------------------------------------------- inputs
def _rows(df: Any) -> list[dict[str, Any]]:
    if df is None:
        return []
    try:
        return [dict(r) for r in df.to_dict(orient="records")]
    except AttributeError:
        return [dict(r) for r in df]


def _bridge(project: Any) -> list[dict[str, str]]:
    b = project.bridge
    f = [float(b.frequency_hz(n)) for n in (1, 2, 3)]
    rows = [
        ("Name", "", str(b.name), ""),
        ("Span", "L", fmt_num(b.span_m), "m"),
        ("Bending stiffness", "EI", fmt_num(b.ei_nm2), "N·m²"),
        ("Mass per unit length", "m̄", fmt_num(b.mass_kg_per_m), "kg/m"),
        ("First natural frequency", "f₁", fmt_num(f[0]), "Hz"),
        ("Second / third natural frequency", "f₂ / f₃", f"{fmt_num(f[1])} / {fmt_num(f[2])}", "Hz"),
        ("Damping ratio", "ζ", fmt_pct(b.damping_ratio, 2), ""),
        ("Track", "", str(b.track), ""),
        ("Modes retained", "n", str(b.n_modes), ""),
        ("Acceleration cut-off frequency", "f_cut", fmt_num(b.acceleration_cutoff_hz()), "Hz"),
    ]
    if not b.is_single_span:  # several spans: the spans, and what "span", EI and m̄ are
        kind = "continuous girder" if b.is_continuous else "viaduct of simple spans"
        spans = " + ".join(fmt_num(x) for x in b.spans)
        rows[1:2] = [
            ("Spans", "L₁ … Lₙ", f"{spans} ({kind})", "m"),
            ("Longest span (EI, m̄ below are its)", "L", fmt_num(b.span_m), "m"),
        ]
        rows[-2] = ("Modes retained (per span)", "n", f"{b.n_modes} × {b.n_spans}", "")
    return [dict(quantity=q, symbol=s, value=v, unit=u) for q, s, v, u in rows]


def _kn(load_n: float) -> str:
    return fmt_num(n_to_kn(load_n))


def _train_rows(t: Any, spec: Any) -> list[dict[str, str]]:
    loads = np.asarray(t.loads_n, dtype=float)
    asked = str(spec.name) + (f", {spec.cars} cars" if spec.cars else "") if spec else str(t.name)
    rows = [
        ("Requested as", asked, ""),
        ("Kind", str(t.kind), ""),
        ("Axles", str(t.n_axles), ""),
        ("Length, first to last axle", fmt_num(t.length_m), "m"),
        ("Characteristic length L_V", fmt_num(t.characteristic_length_m), "m"),
        ("Axle load, max / min", f"{_kn(loads.max())} / {_kn(loads.min())}", "kN"),
        ("Total static load", _kn(loads.sum()), "kN"),
        ("Vehicle (VBI) data", "yes" if t.has_vehicle_data else "no", ""),
        ("Source", str(t.source), ""),
        ("Confidence", str(t.confidence), ""),
    ]
    return [dict(quantity=q, value=v, unit=u) for q, v, u in rows]


def _train(t: Any, spec: Any, compact: bool, with_figures: bool) -> dict[str, Any]:
    loads = np.asarray(t.loads_n, dtype=float)
    figure = ""
    if with_figures:
        loads_kn = np.array([n_to_kn(x) for x in loads])
        figure = figs.axle_figure(
            str(t.name), t.positions_m, loads_kn, t.characteristic_length_m, compact=compact
        )
    return {
        "name": str(t.name),
        "rows": _train_rows(t, spec),
        "confidence": str(t.confidence),
        "unverified": str(t.confidence) == "L",
        "notes": str(t.notes or ""),
        "kind": str(t.kind),
        "n_axles": str(t.n_axles),
        "length_m": fmt_num(t.length_m),
        "lv_m": fmt_num(t.characteristic_length_m),
        "max_axle_kn": _kn(loads.max()),
        "total_kn": _kn(loads.sum()),
        "vehicle_data": "yes" if t.has_vehicle_data else "no",
        "source": str(t.source),
        "figure": figure,
    }


def _trains(project: Any, with_figures: bool) -> list[dict[str, Any]]:
    compact = len(project.trains) > COMPACT_TRAINS
    specs = list(getattr(project, "train_specs", ()) or ())
    return [
        _train(t, specs[i] if i < len(specs) else None, compact, with_figures)
        for i, t in enumerate(project.trains)
    ]


def _source_groups(project: Any) -> list[dict[str, str]]:
    """Trains grouped by identical source text (the HSLM family shares one)."""
    groups: dict[str, list[str]] = {}
    for t in project.trains:
        groups.setdefault(str(t.source), []).append(str(t.name))
    return [{"trains": ", ".join(v), "source": k} for k, v in groups.items()]


def _design_speed_row(report: CheckReport) -> tuple[str, str, str]:
    """The highest speed to check, with the factor the run used (EN 1991-2 6.4.6.2)."""
    factor, clause = _standard_number(report, DESIGN_SPEED_FACTOR_KEY)
    doc = _document_name(DESIGN_SPEED_FACTOR_KEY.partition("/")[0])
    vmax = report.project.analysis.max_line_speed_kmh
    return (
        f"{fmt_num(factor)} × maximum line speed ({doc} {clause})",
        fmt_speed(factor * vmax),
        "km/h",
    )


def _cutoff_row(report: CheckReport) -> tuple[str, str, str]:
    """The solver's acceleration cut-off, or the EN 1990 rule with the values it used."""
    p = report.project
    s = p.solver
    if s.acceleration_cutoff_hz:
        return ("Acceleration cut-off", fmt_num(s.acceleration_cutoff_hz), "Hz")
    rule = AccelerationCutoff.from_data()
    rec = (
        report.settings.get("acceleration_cutoff_hz")
        if isinstance(report.settings, Mapping)
        else None
    )
    value = float(rec) if rec is not None else rule.of(p.bridge)
    doc = _document_name("en1990-a2")
    return (
        "Acceleration cut-off",
        f"{fmt_num(value)} = {rule.formula()} ({doc} {rule.clause})",
        "Hz",
    )


def _analysis(report: CheckReport) -> list[dict[str, str]]:
    p = report.project
    a = p.analysis
    sp = np.asarray(a.speeds, dtype=float)
    steps = np.diff(sp)
    step = fmt_speed(steps[0]) if steps.size and np.allclose(steps, steps[0]) else "variable"
    s = p.solver
    rows = [
        ("Speeds checked", f"{fmt_speed(sp.min())} … {fmt_speed(sp.max())}", "km/h"),
        ("Speed step / number of speeds", f"{step} / {sp.size}", "km/h / –"),
        ("Maximum line speed", fmt_speed(a.max_line_speed_kmh), "km/h"),
        _design_speed_row(report),
        ("Design model", figs.MODEL_LABELS.get(a.model, a.model), ""),
        ("Cross-check", "VBI" if a.cross_check == "vbi" else "none", ""),
        ("Standards (rule packs)", ", ".join(a.standards), ""),
        ("Track maintenance", str(a.track_maintenance), ""),
        ("National annex", str(a.national_annex) if a.national_annex else "none", ""),
        ("Bridge discretisation", str(s.discretisation), ""),
        (
            "Modes for displacement",
            str(s.n_modes) if s.n_modes else f"{p.bridge.n_modes} (bridge)",
            "",
        ),
        _cutoff_row(report),
        ("Time step", fmt_num(s.time_step_s) if s.time_step_s else "automatic", "s"),
        (
            "Free vibration after exit",
            fmt_num(s.free_vibration_s) if s.free_vibration_s is not None else "2 periods of f₁",
            "s",
        ),
    ]
    if s.discretisation == "fe":
        rows.append(("Element size", fmt_num(s.element_size_m), "m"))
    return [dict(quantity=q, value=v, unit=u) for q, v, u in rows]


# ---------------------------------------------------------------------------------- checks
def _result_row(r: CheckResult, level: int = 0) -> dict[str, Any]:
    util = _f(r.utilisation)
    status = str(r.status)
    return {
        "rule_id": r.rule_id,
        "anchor": "rule-" + "".join(c if c.isalnum() else "-" for c in r.rule_id),
        "clause": str(r.clause),
        "document": r.clause.document,
        "title": r.title,
        "status": status,
        "status_label": STATUS_LABELS.get(status, status.upper()),
        "demand": fmt_num(r.demand),
        "capacity": fmt_num(r.capacity),
        "unit": r.unit,
        "utilisation": fmt_pct(util, 0) if util is not None else DASH,
        "bar_pct": 0.0 if util is None else round(min(max(util, 0.0), 1.0) * 100.0, 1),
        "over": util is not None and util > 1.0,
        "has_bar": util is not None,
        "governing": _governing_text(r.governing),
        "inputs": [{"name": str(k), "value": fmt_value(v)} for k, v in r.inputs.items()],
        "note": r.note,
        "pack": r.pack,
        "confidence": r.confidence,
        "unverified": bool(r.unverified),
        "level": level,
        "children": [_result_row(s, level + 1) for s in r.sub_results],
    }


def _flatten(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for r in rows:
        out.append(r)
        out.extend(_flatten(r["children"]))
    return out


def _status_counts(flat: Sequence[Mapping[str, Any]]) -> dict[str, int]:
    """Top-level results per status."""
    return {k: sum(1 for r in flat if r["status"] == k and r["level"] == 0) for k in STATUS_LABELS}


# ---------------------------------------------------------------------------------- results
def _at_max(g: pd.DataFrame, col: str) -> tuple[float | None, float | None]:
    """(max of ``col``, its speed) in ``g``; (None, None) when the column is missing or empty."""
    if col not in g or g[col].isna().all():
        return None, None
    vals = g[col].to_numpy(dtype=float)
    k = int(np.nanargmax(vals))
    return float(vals[k]), float(g["speed_kmh"].to_numpy(dtype=float)[k])


def _maxima_row(train: Any, model: Any, g: pd.DataFrame) -> dict[str, Any]:
    daf, v_daf = _at_max(g, "daf")
    disp, v_disp = _at_max(g, "max_displacement_mm")
    acc, v_acc = _at_max(g, "max_acceleration_ms2")
    return {
        "train": str(train),
        "model": figs.MODEL_LABELS.get(str(model), str(model)),
        "model_key": str(model),
        "daf": fmt_fixed(daf),
        "daf_value": daf,
        "daf_speed": fmt_speed(v_daf),
        "disp": fmt_fixed(disp, 2),
        "disp_speed": fmt_speed(v_disp),
        "acc": fmt_fixed(acc),
        "acc_value": acc,
        "acc_speed": fmt_speed(v_acc),
        "governing": False,
    }


def _maxima(sweeps: Any) -> list[dict[str, Any]]:
    """Per train and model: the maxima of DAF, displacement and acceleration with their speed."""
    if sweeps is None or len(sweeps) == 0:
        return []
    order = {m: i for i, m in enumerate(figs._MODEL_ORDER)}
    trains = list(sweeps["train"].unique())
    groups = sorted(
        sweeps.groupby(["train", "model"], sort=False),
        key=lambda kv: (trains.index(kv[0][0]), order.get(kv[0][1], 99)),
    )
    return [_maxima_row(train, model, g) for (train, model), g in groups]


def _source_label(value: Any) -> str:
    return figs.MODEL_LABELS.get(str(value), str(value)) if value is not None else DASH


def _design_row(r: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "train": str(r["train"]),
        "daf": fmt_fixed(r.get("max_daf")),
        "daf_value": _f(r.get("max_daf")) or -math.inf,
        "daf_speed": fmt_speed(r.get("speed_at_max_daf_kmh")),
        "daf_source": _source_label(r.get("daf_source")),
        "disp": fmt_fixed(r.get("max_displacement_mm"), 2),
        "disp_speed": fmt_speed(r.get("speed_at_max_displacement_kmh")),
        "acc": fmt_fixed(r.get("max_acceleration_ms2")),
        "acc_value": _f(r.get("max_acceleration_ms2")) or -math.inf,
        "acc_speed": fmt_speed(r.get("speed_at_max_acceleration_kmh")),
        "acc_source": _source_label(r.get("acceleration_source")),
        "body": fmt_fixed(r.get("max_body_acceleration_ms2")),
        "unloading": fmt_fixed(r.get("max_wheel_unloading")),
        "governing": False,
    }


def _design_table(gov: Any) -> list[dict[str, Any]]:
    """Rows of the report's per-train design maxima (``check()``'s ``governing`` table)."""
    if gov is None or not hasattr(gov, "columns") or "max_daf" not in gov.columns:
        return []
    return [_design_row(r) for r in _rows(gov)]


def _design_model(report: CheckReport) -> str:
    models = (
        set(report.sweeps["model"].unique())
        if report.sweeps is not None and len(report.sweeps)
        else set()
    )
    m = report.project.analysis.model
    if m in models:
        return m
    for cand in ("corrected_moving_load", "moving_load"):
        if cand in models:
            return cand
    return next(iter(models), m)


def _mark_governing(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mark the row of the largest DAF (``governing = True``); its DAF and the largest deck
    acceleration of ``rows`` with their trains and speeds."""
    g = max(rows, key=lambda m: m["daf_value"] or -math.inf)
    a = max(rows, key=lambda m: m["acc_value"] or -math.inf)
    g["governing"] = True
    return {
        "daf": g["daf"],
        "daf_train": g["train"],
        "daf_speed": g["daf_speed"],
        "acc": a["acc"],
        "acc_train": a["train"],
        "acc_speed": a["acc_speed"],
    }


def _governing_summary(
    report: CheckReport,
    maxima: list[dict[str, Any]],
    design_table: list[dict[str, Any]],
    design_model: str,
) -> dict[str, Any]:
    """The governing DAF and deck acceleration: from the design table when the run has one
    (check() always does), else from the design model's sweep maxima. The governing rows of
    both tables are marked."""
    label = figs.MODEL_LABELS.get(design_model, design_model)
    summary: dict[str, Any] = {}
    design_rows = [m for m in maxima if m["model_key"] == design_model]
    if design_rows:
        summary = {"model": label, **_mark_governing(design_rows)}
    if design_table:
        how = " (corrected moving load / VBI)" if report.cross_check is not None else f" ({label})"
        summary = {"model": "design value" + how, **_mark_governing(design_table)}
    return summary


def _curves(sweeps: Any, train: str, value: str) -> dict[str, tuple[list[float], list[float]]]:
    out = {}
    sub = sweeps[sweeps["train"] == train]
    for model, g in sub.groupby("model", sort=False):
        g = g.sort_values("speed_kmh")
        out[str(model)] = (g["speed_kmh"].astype(float).tolist(), g[value].astype(float).tolist())
    return out


def _resonance(report: CheckReport, speeds: np.ndarray) -> list[dict[str, Any]]:
    rows = []
    for r in _rows(report.resonance):
        v = _f(r.get("speed_kmh"))
        inside = v is not None and speeds.size > 0 and speeds.min() <= v <= speeds.max()
        lv = _f(r.get("characteristic_length_m"))
        rows.append(
            {
                "train": str(r.get("train", "")),
                "order": int(r.get("order", 0)),
                "speed_kmh": fmt_speed(v),
                "speed_value": v,
                "speed_ms": fmt_num(None if v is None else float(kmh_to_ms(v))),
                "length_m": fmt_num(lv),
                "in_range": bool(inside),
                "frequency_hz": fmt_num(
                    _f(r.get("frequency_hz"))
                    if r.get("frequency_hz") is not None
                    else report.project.bridge.frequency_hz(1)
                ),
            }
        )
    return rows


# ---------------------------------------------------------------------------------- figures
@dataclass(frozen=True)
class _DafPanel:
    train: str
    curves: dict[str, tuple[list[float], list[float]]]
    resonance_kmh: list[tuple[int, float]]
    band_kmh: tuple[float, float] | None
    vbi_points: tuple[list[float], list[float]] | None

    def as_dict(self) -> dict[str, Any]:
        return {
            "train": self.train,
            "curves": self.curves,
            "resonance_kmh": self.resonance_kmh,
            "band_kmh": self.band_kmh,
            "vbi_points": self.vbi_points,
        }


def _vbi_points(report: CheckReport, train: str) -> tuple[list[float], list[float]] | None:
    """(speeds, VBI DAF) of the cross-check of ``train``, or None."""
    cc = report.cross_check
    if cc is None or not len(cc) or "daf_vbi" not in cc:
        return None
    sub = cc[cc["train"] == train]
    if not len(sub):
        return None
    return sub["speed_kmh"].astype(float).tolist(), sub["daf_vbi"].astype(float).tolist()


def _daf_panel(
    report: CheckReport, train: str, resonance: list[dict[str, Any]], corrected: Mapping[str, Any]
) -> _DafPanel:
    """DAF curves of one train with its resonance speeds, correction band and VBI points."""
    res = [
        (r["order"], r["speed_value"])
        for r in resonance
        if r["train"] == train and r["speed_value"] is not None
    ]
    v1 = next((v for i, v in res if i == 1), None)
    band = (corrected["band_low"] * v1, corrected["band_high"] * v1) if v1 else None
    vbi = _vbi_points(report, train)
    curves = _curves(report.sweeps, train, "daf")
    if vbi is not None and report.project.analysis.model != "vbi":
        curves.pop("vbi", None)  # shown as the cross-check points
    return _DafPanel(train, curves, res, band, vbi)


def _daf_figures(panels: list[_DafPanel], compact: bool) -> tuple[list[dict[str, str]], str]:
    """(one figure per train, "") or ([], one small-multiples figure) for many trains."""
    if compact:
        return [], figs.daf_grid_figure([p.as_dict() for p in panels])
    return [
        {
            "train": p.train,
            "svg": figs.daf_figure(p.train, p.curves, p.resonance_kmh, p.band_kmh, p.vbi_points),
        }
        for p in panels
    ], ""


def _acceleration_figure(report: CheckReport, design_model: str, limits: list[Limit]) -> str:
    """Peak deck acceleration per train (moving-load model when swept) with every limit."""
    sweeps = report.sweeps
    acc_model = "moving_load" if "moving_load" in set(sweeps["model"]) else design_model
    curves = {}
    for t in report.project.trains:
        sub = sweeps[(sweeps["train"] == str(t.name)) & (sweeps["model"] == acc_model)]
        if len(sub):
            sub = sub.sort_values("speed_kmh")
            curves[str(t.name)] = (
                sub["speed_kmh"].astype(float).tolist(),
                sub["max_acceleration_ms2"].astype(float).tolist(),
            )
    return figs.acceleration_figure(
        curves,
        None,
        envelope=len(curves) > 4,
        limits=[(lim.value, lim.label) for lim in limits],
    )


def _figures(
    report: CheckReport,
    resonance: list[dict[str, Any]],
    corrected: Mapping[str, Any],
    design_model: str,
    limits: list[Limit],
) -> dict[str, Any]:
    """The DAF figures (per train, or one grid for many trains) and the acceleration figure."""
    sweeps = report.sweeps
    if sweeps is None or not len(sweeps):
        return {"daf_figures": [], "daf_grid": "", "acc_figure": ""}
    compact = len(report.project.trains) > COMPACT_TRAINS
    panels = [_daf_panel(report, str(t.name), resonance, corrected) for t in report.project.trains]
    per_train, grid = _daf_figures(panels, compact)
    return {
        "daf_figures": per_train,
        "daf_grid": grid,
        "acc_figure": _acceleration_figure(report, design_model, limits),
    }


# ---------------------------------------------------------------------------------- cross-check
def _cross_rows(df: pd.DataFrame) -> list[dict[str, Any]]:
    rows = []
    for r in _rows(df.sort_values(["train", "order", "speed_kmh"])):
        rows.append(
            {
                "train": str(r["train"]),
                "order": int(r["order"]),
                "speed": fmt_speed(r["speed_kmh"]),
                "acc_ml": fmt_fixed(r.get("max_acceleration_ml_ms2")),
                "acc_vbi": fmt_fixed(r.get("max_acceleration_vbi_ms2")),
                "daf_corrected": fmt_fixed(r.get("daf_corrected")),
                "daf_vbi": fmt_fixed(r.get("daf_vbi")),
                "deviation": fmt_pct(_f(r.get("deviation_rate")), 2),
                "envelops": bool(r.get("envelops")),
            }
        )
    return rows


def _cross_curves(df: pd.DataFrame) -> dict[str, tuple[list[float], list[float], list[bool]]]:
    """Deviation rate against speed per train and resonance order."""
    return {
        f"{train}, i = {order}": (
            g["speed_kmh"].astype(float).tolist(),
            g["deviation_rate"].astype(float).tolist(),
            g["envelops"].astype(bool).tolist(),
        )
        for (train, order), g in df.groupby(["train", "order"], sort=True)
    }


def _not_checked(settings: Mapping[str, Any]) -> list[dict[str, str]]:
    recorded = settings.get("not_checked") or []
    return [
        {"train": str(x[0]), "reason": str(x[1])}
        for x in recorded
        if isinstance(x, (list, tuple)) and len(x) >= 2
    ]


def _why_not_run(requested: bool, no_vehicle: list[str], n_trains: int) -> str:
    if not requested:
        return 'not requested (analysis.cross_check = "none")'
    if len(no_vehicle) == n_trains:
        return "no train has vehicle data (HSLM and axle-load trains cannot be cross-checked)"
    return "no resonance speed of a train with vehicle data lies in the checked range"


def _cross_settings_rows(settings: Mapping[str, Any]) -> list[dict[str, str]]:
    band = f"{fmt_num(settings['band_low'], 3)} … {fmt_num(settings['band_high'], 3)} × V_res,i"
    return [
        {"quantity": "Speed band around each V_res,i", "value": band, "unit": ""},
        {
            "quantity": "Speed step",
            "value": fmt_value(settings.get("step_kmh", "as the sweep")),
            "unit": "km/h",
        },
        {
            "quantity": "Resonance orders",
            "value": fmt_value(settings.get("orders", "all in range")),
            "unit": "",
        },
        {
            "quantity": "Status when the corrected model does not envelop VBI",
            "value": str(settings.get("on_miss", xc.DEFAULTS["on_miss"])),
            "unit": "",
        },
    ]


def _cross_check(
    report: CheckReport, settings: Mapping[str, Any], with_figures: bool
) -> dict[str, Any]:
    p = report.project
    requested = p.analysis.cross_check == "vbi"
    no_vehicle = [str(t.name) for t in p.trains if not t.has_vehicle_data]
    df = report.cross_check
    ran = df is not None and len(df) > 0
    rows = _cross_rows(df) if df is not None and ran else []
    dev_all = [float(x) for x in df["deviation_rate"]] if df is not None and ran else []
    band = figs.DEVIATION_BAND
    return {
        "requested": requested,
        "ran": ran,
        "reason": "" if ran else _why_not_run(requested, no_vehicle, len(p.trains)),
        "no_vehicle_trains": no_vehicle,
        "not_checked": _not_checked(settings),
        "settings": _cross_settings_rows(settings),
        "rows": rows,
        "has_acc": ran and df is not None and "max_acceleration_vbi_ms2" in df,
        "n_points": len(rows),
        "n_miss": sum(not r["envelops"] for r in rows),
        "min_deviation": fmt_pct(min(dev_all), 2) if dev_all else DASH,
        "max_deviation": fmt_pct(max(dev_all), 2) if dev_all else DASH,
        "band": f"±{fmt_pct(band, 0)}",
        "figure": figs.deviation_figure(_cross_curves(df), band)
        if (df is not None and ran and with_figures)
        else "",
    }


# ---------------------------------------------------------------------------------- histories
def _midspan(values: Any, j: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    return arr[:, j] if arr.ndim == 2 else arr


def _history(
    report: CheckReport, label: str, resp: Any, limits: list[Limit], with_figures: bool
) -> dict[str, Any]:
    x = np.asarray(resp.x_m, dtype=float).ravel()
    j = int(np.argmin(np.abs(x - report.project.bridge.span_m / 2))) if x.size else 0
    disp_mm = _midspan(resp.displacement_m, j) * 1e3
    acc = None if resp.acceleration_m_s2 is None else _midspan(resp.acceleration_m_s2, j)
    figure = ""
    if with_figures:
        figure = figs.history_figure(
            label, resp.time_s, disp_mm, acc, limits=[(lim.value, lim.label) for lim in limits]
        )
    return {
        "label": label,
        "model": figs.MODEL_LABELS.get(str(resp.model), str(resp.model)),
        "speed": fmt_speed(float(ms_to_kmh(resp.speed_m_s))),
        "max_disp": fmt_num(resp.max_displacement_m * 1e3),
        "max_acc": fmt_num(resp.max_acceleration_m_s2),
        "figure": figure,
    }


def _histories(
    report: CheckReport, limits: list[Limit], with_figures: bool, train: str | None
) -> list[dict[str, Any]]:
    """Time histories of the governing train (all of them when it has none), at most 3."""
    items = list(report.histories.items())
    mine = [kv for kv in items if train is not None and str(getattr(kv[1], "train", "")) == train]
    return [
        _history(report, str(label), resp, limits, with_figures)
        for label, resp in (mine or items)[:3]
        if resp is not None
        and getattr(resp, "time_s", None) is not None
        and resp.displacement_m is not None
    ]


# ---------------------------------------------------------------------------------- the context
def _meta(
    report: CheckReport, checks: list[dict[str, Any]], flat: list[dict[str, Any]]
) -> dict[str, Any]:
    p = report.project
    meta = dict(p.meta)
    created = report.created or datetime.now().isoformat(timespec="seconds")
    status = str(report.status)
    return {
        "title": str(p.report.get("title") or "Dynamic design check"),
        "project": str(p.name),
        "reference": str(meta.get("reference", "")),
        "engineer": str(meta.get("engineer", "")),
        "checker": str(meta.get("checker", "")),
        "description": str(meta.get("description", "")),
        "bridge": str(p.bridge.name),
        "date": created[:10],
        "created": created,
        "software": f"bridgecheck {__version__}",
        "input_hash": str(p.input_hash or ""),
        "source": str(p.source_path or "(built in Python)").replace("\\", "/").rsplit("/", 1)[-1],
        "status": status,
        "status_label": STATUS_LABELS.get(status, status.upper()),
        "n_rules": len(checks),
        "counts": _status_counts(flat),
        "n_unverified": sum(1 for r in flat if r["unverified"]),
    }


def _method(
    report: CheckReport, corrected: Mapping[str, Any], resonance: list[dict[str, Any]]
) -> dict[str, Any]:
    p = report.project
    return {
        "design_model": figs.MODEL_LABELS.get(p.analysis.model, p.analysis.model),
        "factor_in_band": fmt_num(corrected["factor_in_band"], 3),
        "factor_elsewhere": fmt_num(corrected["factor_elsewhere"], 3),
        "band_low": fmt_num(corrected["band_low"], 3),
        "band_high": fmt_num(corrected["band_high"], 3),
        "source": str(corrected.get("source", "")),
        "overridden": bool(getattr(p, "corrected_model", None)),
        "resonance": resonance,
        "f1": fmt_num(p.bridge.frequency_hz(1)),
    }


def _results(
    report: CheckReport,
    corrected: Mapping[str, Any],
    resonance: list[dict[str, Any]],
    with_figures: bool,
) -> dict[str, Any]:
    """Results chapter: maxima, the design table, the governing values, figures, histories."""
    sweeps = report.sweeps
    has_sweeps = sweeps is not None and len(sweeps) > 0
    design_model = _design_model(report) if has_sweeps else report.project.analysis.model
    maxima = _maxima(sweeps)
    design_table = _design_table(report.governing)
    governing = _governing_summary(report, maxima, design_table, design_model)
    limits = limits_of(report.results, DECK_ACCELERATION, "m/s²")
    strictest = _strictest(limits)
    figures: dict[str, Any] = {"daf_figures": [], "daf_grid": "", "acc_figure": ""}
    if with_figures:
        figures = _figures(report, resonance, corrected, design_model, limits)
    return {
        "design_model": figs.MODEL_LABELS.get(design_model, design_model),
        "maxima": maxima,
        "design_table": design_table,
        "has_vehicle_maxima": any(
            r["body"] != DASH or r["unloading"] != DASH for r in design_table
        ),
        "governing": governing,
        **figures,
        "acc_limit": fmt_num(strictest.value, 3) if strictest else DASH,
        "acc_limit_label": strictest.label if strictest else "",
        "acc_limits": [{"value": fmt_num(lim.value, 3), "label": lim.label} for lim in limits],
        "histories": _histories(report, limits, with_figures, governing.get("daf_train")),
    }


def _packs(report: CheckReport) -> list[dict[str, str]]:
    return [
        {
            "name": k.name,
            "title": k.title,
            "distribution": k.distribution,
            "version": k.version,
            "api_version": str(k.api_version),
            "rules": str(k.rules),
        }
        for k in report.packs
    ]


def _appendix(report: CheckReport) -> dict[str, Any]:
    software = {"bridgecheck": __version__, "python": platform.python_version()}
    software.update({str(k): str(v) for k, v in dict(report.software).items()})
    return {
        "software": [{"name": k, "version": v} for k, v in software.items()],
        "data_values": [
            {
                "key": d.key,
                "value": fmt_value(d.value),
                "unit": d.unit,
                "clause": d.clause,
                "source": d.source,
                "confidence": d.confidence,
                "unverified": d.unverified,
                "overridden_by": d.overridden_by,
            }
            for d in report.data_values
        ],
        "train_sources": [
            {
                "name": str(t.name),
                "source": str(t.source),
                "confidence": str(t.confidence),
                "unverified": str(t.confidence) == "L",
            }
            for t in report.project.trains
        ],
        "timings": [
            {"stage": str(k), "seconds": fmt_num(v, 3)} for k, v in dict(report.timings).items()
        ],
    }


def build_context(report: CheckReport, *, figures: bool = True) -> dict[str, Any]:
    """The template context of ``report`` (plain data; figures as sanitised SVG strings)."""
    figs.reset_ids()  # figure ids numbered per document: deterministic output
    p = report.project
    corrected = _merged(report, "corrected_model", _corrected_defaults())
    checks = [_result_row(r) for r in report.results]
    flat = _flatten(checks)
    resonance = _resonance(report, np.asarray(p.analysis.speeds, dtype=float))
    return {
        "meta": _meta(report, checks, flat),
        "bridge": _bridge(p),
        "trains": _trains(p, figures),
        "compact_trains": len(p.trains) > COMPACT_TRAINS,
        "train_source_groups": _source_groups(p),
        "analysis": _analysis(report),
        "packs": _packs(report),
        "method": _method(report, corrected, resonance),
        "results": _results(report, corrected, resonance, figures),
        "checks": checks,
        "checks_flat": flat,
        "details": [r for r in checks if r["status"] in ("fail", "warn", "error")],
        "cross_check": _cross_check(
            report, _merged(report, "cross_check", _cross_defaults()), figures
        ),
        "appendix": _appendix(report),
        "bounds": _bounds(report, figures),
        "irregular": _irregular(report, figures),
        "spans": _spans(report, figures),
    }


def _irregular(report: CheckReport, figures: bool) -> dict[str, Any]:
    """The chapter on the irregular-track VBI (:mod:`bridgecheck.reporting.irregular_context`);
    ``{"ran": False}`` without ``[irregularity]``."""
    from bridgecheck.reporting.irregular_context import irregular_section

    return irregular_section(report, figures)


def _bounds(report: CheckReport, figures: bool) -> dict[str, Any]:
    """The chapter on ``[bridge.bounds]`` (:mod:`bridgecheck.reporting.bounds_context`, which
    imports this module's formatters); ``{"ran": False}`` without bounds."""
    from bridgecheck.reporting.bounds_context import bounds_section

    return bounds_section(report, figures)


def _spans(report: CheckReport, figures: bool) -> dict[str, Any]:
    """The chapter on a bridge of several spans (:mod:`bridgecheck.reporting.spans_context`);
    ``{"ran": False}`` for one span."""
    from bridgecheck.reporting.spans_context import spans_section

    return spans_section(report, figures)
