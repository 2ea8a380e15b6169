"""Reduce a :class:`~bridgecheck.rules.results.CheckReport` to the plain template context of the report.

The context holds only dicts, lists, str, int, float, bool and None (plus the figures as SVG
strings under ``figures``): templates never call domain code, so layout stays separate from
logic (architecture.md §9.6). Every number is formatted here, with its unit, by the helpers
:func:`fmt_num`, :func:`fmt_speed`, :func:`fmt_pct`; templates print strings.

User text (project, bridge and train names, titles, notes) is passed through unchanged as plain
``str``: the jinja2 environment autoescapes it, so it can never become markup.
"""

from __future__ import annotations

import math
import platform
from collections.abc import Mapping, Sequence
from datetime import datetime
from typing import Any

import numpy as np

from bridgecheck import __version__
from bridgecheck.analysis.report import CheckReport
from bridgecheck.reporting import figures as figs
from bridgecheck.rules.results import CheckResult

__all__ = [
    "STATUS_LABELS",
    "build_context",
    "fmt_fixed",
    "fmt_num",
    "fmt_pct",
    "fmt_speed",
    "fmt_value",
]

STATUS_LABELS = {"pass": "PASS", "fail": "FAIL", "warn": "WARN", "n/a": "N/A", "error": "ERROR"}
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
DASH = "–"

#: Defaults shown when a run did not record a setting (paper §3.3 and Conclusions (2)).
_CORRECTED_DEFAULTS = {
    "factor_in_band": 1.10,
    "factor_elsewhere": 1.05,
    "band_low": 0.90,
    "band_high": 1.05,
    "source": "paper §3.3 and Conclusions (2) (standards/ default)",
}
_CROSS_DEFAULTS = {"band_low": 0.80, "band_high": 1.20, "on_miss": "warn"}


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


# ---------------------------------------------------------------------------------- sections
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
    return [dict(quantity=q, symbol=s, value=v, unit=u) for q, s, v, u in rows]


#: More trains than this: compact layout (one summary table, half-width axle diagrams, one
#: small-multiples DAF figure).
COMPACT_TRAINS = 3


def _trains(project: Any, with_figures: bool) -> list[dict[str, Any]]:
    compact = len(project.trains) > COMPACT_TRAINS
    specs = list(getattr(project, "train_specs", ()) or ())
    out = []
    for i, t in enumerate(project.trains):
        spec = specs[i] if i < len(specs) else None
        loads = np.asarray(t.loads_n, dtype=float)
        rows = [
            (
                "Requested as",
                str(spec.name) + (f", {spec.cars} cars" if spec and spec.cars else "")
                if spec
                else str(t.name),
                "",
            ),
            ("Kind", str(t.kind), ""),
            ("Axles", str(t.n_axles), ""),
            ("Length, first to last axle", fmt_num(t.length_m), "m"),
            ("Characteristic length L_V", fmt_num(t.characteristic_length_m), "m"),
            (
                "Axle load, max / min",
                f"{fmt_num(loads.max() / 1e3)} / {fmt_num(loads.min() / 1e3)}",
                "kN",
            ),
            ("Total static load", fmt_num(loads.sum() / 1e3), "kN"),
            ("Vehicle (VBI) data", "yes" if t.has_vehicle_data else "no", ""),
            ("Source", str(t.source), ""),
            ("Confidence", str(t.confidence), ""),
        ]
        out.append(
            {
                "name": str(t.name),
                "rows": [dict(quantity=q, value=v, unit=u) for q, v, u in rows],
                "confidence": str(t.confidence),
                "unverified": str(t.confidence) == "L",
                "notes": str(t.notes or ""),
                "kind": str(t.kind),
                "n_axles": str(t.n_axles),
                "length_m": fmt_num(t.length_m),
                "lv_m": fmt_num(t.characteristic_length_m),
                "max_axle_kn": fmt_num(loads.max() / 1e3),
                "total_kn": fmt_num(loads.sum() / 1e3),
                "vehicle_data": "yes" if t.has_vehicle_data else "no",
                "source": str(t.source),
                "figure": figs.axle_figure(
                    str(t.name),
                    t.positions_m,
                    loads / 1e3,
                    t.characteristic_length_m,
                    compact=compact,
                )
                if with_figures
                else "",
            }
        )
    return out


def _source_groups(project: Any) -> list[dict[str, str]]:
    """Trains grouped by identical source text (the HSLM family shares one)."""
    groups: dict[str, list[str]] = {}
    for t in project.trains:
        groups.setdefault(str(t.source), []).append(str(t.name))
    return [{"trains": ", ".join(v), "source": k} for k, v in groups.items()]


def _analysis(project: Any) -> list[dict[str, str]]:
    a = project.analysis
    sp = np.asarray(a.speeds, dtype=float)
    steps = np.diff(sp)
    step = fmt_speed(steps[0]) if steps.size and np.allclose(steps, steps[0]) else "variable"
    s = project.solver
    rows = [
        ("Speeds checked", f"{fmt_speed(sp.min())} … {fmt_speed(sp.max())}", "km/h"),
        ("Speed step / number of speeds", f"{step} / {sp.size}", "km/h / –"),
        ("Maximum line speed", fmt_speed(a.max_line_speed_kmh), "km/h"),
        (
            "1.2 × maximum line speed (EN 1991-2 6.4.6.2)",
            fmt_speed(1.2 * a.max_line_speed_kmh),
            "km/h",
        ),
        ("Design model", figs.MODEL_LABELS.get(a.model, a.model), ""),
        ("Cross-check", "VBI" if a.cross_check == "vbi" else "none", ""),
        ("Standards (rule packs)", ", ".join(a.standards), ""),
        ("Track maintenance", str(a.track_maintenance), ""),
        ("National annex", str(a.national_annex) if a.national_annex else "none", ""),
        ("Bridge discretisation", str(s.discretisation), ""),
        (
            "Modes for displacement",
            str(s.n_modes) if s.n_modes else f"{project.bridge.n_modes} (bridge)",
            "",
        ),
        (
            "Acceleration cut-off",
            fmt_num(s.acceleration_cutoff_hz)
            if s.acceleration_cutoff_hz
            else f"{fmt_num(project.bridge.acceleration_cutoff_hz())} (EN 1990 A2.4.4.2.1)",
            "Hz",
        ),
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


def _merged(report: CheckReport, key: str, defaults: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(defaults)
    proj = getattr(report.project, key, None) or {}
    out.update({k: v for k, v in dict(proj).items() if v is not None})
    rec = report.settings.get(key) if isinstance(report.settings, Mapping) else None
    if isinstance(rec, Mapping):
        out.update({k: v for k, v in rec.items() if v is not None})
    return out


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


def _deck_limit(report: CheckReport) -> tuple[float | None, str]:
    """The deck-acceleration limit: a recorded setting, else the capacity of the deck
    acceleration rule (EN 1990 A2.4.4.2.1 or a national equivalent)."""
    s = (
        report.settings.get("deck_acceleration_limit_ms2")
        if isinstance(report.settings, Mapping)
        else None
    )
    for r in _walk(report.results):
        if r.rule_id == "en1990-a2:A2.4.4.2.1" and r.capacity is not None:
            return float(s if s is not None else r.capacity), (
                f"limit {fmt_num(float(s if s is not None else r.capacity), 3)} m/s² ({r.clause})"
            )
    if s is not None:
        return float(s), f"limit {fmt_num(float(s), 3)} m/s²"
    for r in _walk(report.results):
        text = (r.rule_id + " " + r.title).lower()
        if (
            "accel" in text
            and "deck" in text
            and r.capacity is not None
            and "body" not in text
            and "comfort" not in text
        ):
            return float(r.capacity), f"limit {fmt_num(r.capacity, 3)} m/s² ({r.clause})"
    return None, ""


def _walk(results: Sequence[CheckResult]) -> list[CheckResult]:
    out: list[CheckResult] = []
    for r in results:
        out.append(r)
        out.extend(_walk(r.sub_results))
    return out


def _maxima(sweeps: Any) -> list[dict[str, Any]]:
    """Per train and model: the maxima of DAF, displacement and acceleration with their speed."""
    rows = []
    if sweeps is None or len(sweeps) == 0:
        return rows
    order = {m: i for i, m in enumerate(figs._MODEL_ORDER)}
    groups = sorted(
        sweeps.groupby(["train", "model"], sort=False),
        key=lambda kv: (list(sweeps["train"].unique()).index(kv[0][0]), order.get(kv[0][1], 99)),
    )
    for (train, model), g in groups:

        def at(col: str) -> tuple[float | None, float | None]:
            if col not in g or g[col].isna().all():
                return None, None
            i = g[col].astype(float).idxmax()
            return float(g.at[i, col]), float(g.at[i, "speed_kmh"])

        daf, v_daf = at("daf")
        disp, v_disp = at("max_displacement_mm")
        acc, v_acc = at("max_acceleration_ms2")
        rows.append(
            {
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
        )
    return rows


def _design_table(gov: Any) -> list[dict[str, Any]]:
    """Rows of the report's per-train design maxima (``check()``'s ``governing`` table)."""
    if gov is None or not hasattr(gov, "columns") or "max_daf" not in gov.columns:
        return []
    out = []
    for r in _rows(gov):

        def src(key: str) -> str:
            v = r.get(key)
            return figs.MODEL_LABELS.get(str(v), str(v)) if v is not None else DASH

        row = {
            "train": str(r["train"]),
            "daf": fmt_fixed(r.get("max_daf")),
            "daf_value": _f(r.get("max_daf")) or -math.inf,
            "daf_speed": fmt_speed(r.get("speed_at_max_daf_kmh")),
            "daf_source": src("daf_source"),
            "disp": fmt_fixed(r.get("max_displacement_mm"), 2),
            "disp_speed": fmt_speed(r.get("speed_at_max_displacement_kmh")),
            "acc": fmt_fixed(r.get("max_acceleration_ms2")),
            "acc_value": _f(r.get("max_acceleration_ms2")) or -math.inf,
            "acc_speed": fmt_speed(r.get("speed_at_max_acceleration_kmh")),
            "acc_source": src("acceleration_source"),
            "body": fmt_fixed(r.get("max_body_acceleration_ms2")),
            "unloading": fmt_fixed(r.get("max_wheel_unloading")),
            "governing": False,
        }
        out.append(row)
    return out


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
                "speed_ms": fmt_num(v / 3.6 if v is not None else None),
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


def _cross_check(
    report: CheckReport, settings: Mapping[str, Any], with_figures: bool
) -> dict[str, Any]:
    p = report.project
    requested = p.analysis.cross_check == "vbi"
    no_vehicle = [str(t.name) for t in p.trains if not t.has_vehicle_data]
    df = report.cross_check
    ran = df is not None and len(df) > 0
    rows, curves = [], {}
    if ran:
        for r in _rows(df.sort_values(["train", "order", "speed_kmh"])):
            dev = _f(r.get("deviation_rate"))
            rows.append(
                {
                    "train": str(r["train"]),
                    "order": int(r["order"]),
                    "speed": fmt_speed(r["speed_kmh"]),
                    "acc_ml": fmt_fixed(r.get("max_acceleration_ml_ms2")),
                    "acc_vbi": fmt_fixed(r.get("max_acceleration_vbi_ms2")),
                    "daf_corrected": fmt_fixed(r.get("daf_corrected")),
                    "daf_vbi": fmt_fixed(r.get("daf_vbi")),
                    "deviation": fmt_pct(dev, 2),
                    "envelops": bool(r.get("envelops")),
                }
            )
        for (train, order), g in df.groupby(["train", "order"], sort=True):
            curves[f"{train}, i = {order}"] = (
                g["speed_kmh"].astype(float).tolist(),
                g["deviation_rate"].astype(float).tolist(),
                g["envelops"].astype(bool).tolist(),
            )
    recorded = settings.get("not_checked") or []
    not_checked = [
        {"train": str(x[0]), "reason": str(x[1])}
        for x in recorded
        if isinstance(x, (list, tuple)) and len(x) >= 2
    ]
    n_miss = sum(not r["envelops"] for r in rows)
    dev_all = [float(x) for x in df["deviation_rate"]] if ran else []
    return {
        "requested": requested,
        "ran": ran,
        "reason": (
            ""
            if ran
            else 'not requested (analysis.cross_check = "none")'
            if not requested
            else "no train has vehicle data (HSLM and axle-load trains cannot be cross-checked)"
            if len(no_vehicle) == len(p.trains)
            else "no resonance speed of a train with vehicle data lies in the checked range"
        ),
        "no_vehicle_trains": no_vehicle,
        "not_checked": not_checked,
        "settings": [
            {
                "quantity": "Speed band around each V_res,i",
                "value": f"{fmt_num(settings['band_low'], 3)} … {fmt_num(settings['band_high'], 3)}"
                " × V_res,i",
                "unit": "",
            },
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
                "value": str(settings.get("on_miss", "warn")),
                "unit": "",
            },
        ],
        "rows": rows,
        "has_acc": ran and "max_acceleration_vbi_ms2" in df,
        "n_points": len(rows),
        "n_miss": n_miss,
        "min_deviation": fmt_pct(min(dev_all), 2) if dev_all else DASH,
        "max_deviation": fmt_pct(max(dev_all), 2) if dev_all else DASH,
        "figure": figs.deviation_figure(curves) if (ran and with_figures) else "",
    }


def _histories(
    report: CheckReport, limit: float | None, with_figures: bool, train: str | None
) -> list[dict[str, Any]]:
    """Time histories of the governing train (all of them when it has none), at most 3."""
    items = list(report.histories.items())
    mine = [kv for kv in items if train is not None and str(getattr(kv[1], "train", "")) == train]
    out = []
    for label, resp in (mine or items)[:3]:
        if resp is None or getattr(resp, "time_s", None) is None or resp.displacement_m is None:
            continue
        x = np.asarray(resp.x_m, dtype=float).ravel()
        j = int(np.argmin(np.abs(x - report.project.bridge.span_m / 2))) if x.size else 0
        disp = np.asarray(resp.displacement_m, dtype=float)
        disp = disp[:, j] if disp.ndim == 2 else disp
        acc = resp.acceleration_m_s2
        if acc is not None:
            acc = np.asarray(acc, dtype=float)
            acc = acc[:, j] if acc.ndim == 2 else acc
        out.append(
            {
                "label": str(label),
                "model": figs.MODEL_LABELS.get(str(resp.model), str(resp.model)),
                "speed": fmt_speed(resp.speed_m_s * 3.6),
                "max_disp": fmt_num(resp.max_displacement_m * 1e3),
                "max_acc": fmt_num(resp.max_acceleration_m_s2),
                "figure": figs.history_figure(str(label), resp.time_s, disp * 1e3, acc, limit)
                if with_figures
                else "",
            }
        )
    return out


def build_context(report: CheckReport, *, figures: bool = True) -> dict[str, Any]:
    """The template context of ``report`` (plain data; figures as sanitised SVG strings)."""
    figs.reset_ids()  # figure ids numbered per document: deterministic output
    p = report.project
    sweeps = report.sweeps
    speeds = np.asarray(p.analysis.speeds, dtype=float)
    corrected = _merged(report, "corrected_model", _CORRECTED_DEFAULTS)
    cross_settings = _merged(report, "cross_check", _CROSS_DEFAULTS)
    limit, limit_label = _deck_limit(report)

    checks = [_result_row(r) for r in report.results]
    flat = _flatten(checks)
    counts = {
        k: sum(1 for r in flat if r["status"] == k and r["level"] == 0) for k in STATUS_LABELS
    }
    details = [r for r in checks if r["status"] in ("fail", "warn", "error")]

    resonance = _resonance(report, speeds)
    maxima = _maxima(sweeps)
    design_model = _design_model(report) if sweeps is not None and len(sweeps) else p.analysis.model
    design_rows = [m for m in maxima if m["model_key"] == design_model]
    governing: dict[str, Any] = {}
    if design_rows:
        g = max(design_rows, key=lambda m: m["daf_value"] or -math.inf)
        g["governing"] = True
        a = max(design_rows, key=lambda m: m["acc_value"] or -math.inf)
        governing = {
            "model": figs.MODEL_LABELS.get(design_model, design_model),
            "daf": g["daf"],
            "daf_train": g["train"],
            "daf_speed": g["daf_speed"],
            "acc": a["acc"],
            "acc_train": a["train"],
            "acc_speed": a["acc_speed"],
        }

    design_table = _design_table(report.governing)
    if design_table:
        g = max(design_table, key=lambda m: m["daf_value"])
        a = max(design_table, key=lambda m: m["acc_value"])
        g["governing"] = True
        governing = {
            "model": "design value"
            + (
                " (corrected moving load / VBI)"
                if report.cross_check is not None
                else f" ({figs.MODEL_LABELS.get(design_model, design_model)})"
            ),
            "daf": g["daf"],
            "daf_train": g["train"],
            "daf_speed": g["daf_speed"],
            "acc": a["acc"],
            "acc_train": a["train"],
            "acc_speed": a["acc_speed"],
        }
    trains_names = [str(t.name) for t in p.trains]
    fig_daf, fig_acc, fig_grid = [], "", ""
    compact = len(p.trains) > COMPACT_TRAINS
    if figures and sweeps is not None and len(sweeps):
        cc = report.cross_check
        panels = []
        for t in p.trains:
            name = str(t.name)
            res = [
                (r["order"], r["speed_value"])
                for r in resonance
                if r["train"] == name and r["speed_value"] is not None
            ]
            v1 = next((v for i, v in res if i == 1), None)
            band = (corrected["band_low"] * v1, corrected["band_high"] * v1) if v1 else None
            vbi = None
            if cc is not None and len(cc) and "daf_vbi" in cc:
                sub = cc[cc["train"] == name]
                if len(sub):
                    vbi = (
                        sub["speed_kmh"].astype(float).tolist(),
                        sub["daf_vbi"].astype(float).tolist(),
                    )
            curves = _curves(sweeps, name, "daf")
            if vbi is not None and p.analysis.model != "vbi":
                curves.pop("vbi", None)  # shown as the cross-check points
            panels.append(
                {
                    "train": name,
                    "curves": curves,
                    "resonance_kmh": res,
                    "band_kmh": band,
                    "vbi_points": vbi,
                }
            )
        if compact:
            fig_grid = figs.daf_grid_figure(panels)
        else:
            fig_daf = [
                {
                    "train": q["train"],
                    "svg": figs.daf_figure(
                        q["train"], q["curves"], q["resonance_kmh"], q["band_kmh"], q["vbi_points"]
                    ),
                }
                for q in panels
            ]
        acc_model = "moving_load" if "moving_load" in set(sweeps["model"]) else design_model
        acc_curves = {}
        for name in trains_names:
            sub = sweeps[(sweeps["train"] == name) & (sweeps["model"] == acc_model)]
            if len(sub):
                sub = sub.sort_values("speed_kmh")
                acc_curves[name] = (
                    sub["speed_kmh"].astype(float).tolist(),
                    sub["max_acceleration_ms2"].astype(float).tolist(),
                )
        fig_acc = figs.acceleration_figure(
            acc_curves, limit, limit_label, envelope=len(acc_curves) > 4
        )

    packs = [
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
    data_values = [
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
    ]
    software = {"bridgecheck": __version__, "python": platform.python_version()}
    software.update({str(k): str(v) for k, v in dict(report.software).items()})

    meta = dict(p.meta)
    created = report.created or datetime.now().isoformat(timespec="seconds")
    title = str(p.report.get("title") or "Dynamic design check")
    status = str(report.status)
    return {
        "meta": {
            "title": title,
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
            "source": str(p.source_path or "(built in Python)")
            .replace("\\", "/")
            .rsplit("/", 1)[-1],
            "status": status,
            "status_label": STATUS_LABELS.get(status, status.upper()),
            "n_rules": len(checks),
            "counts": counts,
            "n_unverified": sum(1 for r in flat if r["unverified"]),
        },
        "bridge": _bridge(p),
        "trains": _trains(p, figures),
        "compact_trains": compact,
        "train_source_groups": _source_groups(p),
        "analysis": _analysis(p),
        "packs": packs,
        "method": {
            "design_model": figs.MODEL_LABELS.get(p.analysis.model, p.analysis.model),
            "factor_in_band": fmt_num(corrected["factor_in_band"], 3),
            "factor_elsewhere": fmt_num(corrected["factor_elsewhere"], 3),
            "band_low": fmt_num(corrected["band_low"], 3),
            "band_high": fmt_num(corrected["band_high"], 3),
            "source": str(corrected.get("source", "")),
            "overridden": bool(getattr(p, "corrected_model", None)),
            "resonance": resonance,
            "f1": fmt_num(p.bridge.frequency_hz(1)),
        },
        "results": {
            "design_model": figs.MODEL_LABELS.get(design_model, design_model),
            "maxima": maxima,
            "design_table": design_table,
            "has_vehicle_maxima": any(
                r["body"] != DASH or r["unloading"] != DASH for r in design_table
            ),
            "governing": governing,
            "daf_figures": fig_daf,
            "daf_grid": fig_grid,
            "acc_figure": fig_acc,
            "acc_limit": fmt_num(limit, 3) if limit is not None else DASH,
            "acc_limit_label": limit_label,
            "histories": _histories(report, limit, figures, governing.get("daf_train")),
        },
        "checks": checks,
        "checks_flat": flat,
        "details": details,
        "cross_check": _cross_check(report, cross_settings, figures),
        "appendix": {
            "software": [{"name": k, "version": v} for k, v in software.items()],
            "data_values": data_values,
            "train_sources": [
                {
                    "name": str(t.name),
                    "source": str(t.source),
                    "confidence": str(t.confidence),
                    "unverified": str(t.confidence) == "L",
                }
                for t in p.trains
            ],
            "timings": [
                {"stage": str(k), "seconds": fmt_num(v, 3)} for k, v in dict(report.timings).items()
            ],
        },
    }
