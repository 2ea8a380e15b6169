"""The report's chapter on the mass, stiffness and damping bounds (EN 1991-2 6.4.6.3): plain
template context built from ``CheckReport.bounds`` (see
:class:`bridgecheck.analysis.bounds.BoundsOutcome`); ``{"ran": False}`` without bounds.

Numbers are formatted here with the helpers of :mod:`bridgecheck.reporting.context`; the
figures come from :mod:`bridgecheck.reporting.bounds_figures`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis import bounds as B
from bridgecheck.analysis.report import CheckReport
from bridgecheck.reporting import bounds_figures as bfigs
from bridgecheck.reporting.context import DASH, fmt_fixed, fmt_num, fmt_pct, fmt_speed, limits_of
from bridgecheck.rules.quantities import DECK_ACCELERATION

__all__ = ["bounds_section"]

#: Bounded inputs: (quantity, symbol, unit) as the report names them.
_INPUTS = {
    "mass_kg_per_m": ("Mass per unit length", "m̄", "kg/m"),
    "EI_Nm2": ("Bending stiffness", "EI", "N·m²"),
    "E_Pa": ("Young's modulus", "E", "Pa"),
    "damping_ratio": ("Damping ratio", "ζ", ""),
}
#: Design quantities: (label, unit, column of the case table).
_QUANTITIES = {
    "daf": ("Design DAF", "–", "max_daf"),
    "max_displacement_mm": ("Midspan deflection", "mm", "max_displacement_mm"),
    "max_acceleration_ms2": ("Deck acceleration", "m/s²", "max_acceleration_ms2"),
}
_KINDS = {
    "nominal": "nominal",
    "corner": "corner",
    "one-at-a-time": "one at a time",
    "interior": "interior",
}


def _value(key: str, x: Any) -> str:
    return fmt_pct(x, 2) if key == "damping_ratio" else fmt_num(x)


def _input_rows(report: CheckReport) -> list[dict[str, str]]:
    b = report.project.bounds
    rows = []
    for bound in b.inputs if b is not None else ():
        name, symbol, unit = _INPUTS[bound.key]
        upper = _value(bound.key, bound.upper)
        if bound.key == "damping_ratio":
            upper += " (not run: more damping lowers the response)"
        rows.append(
            {
                "quantity": name,
                "symbol": symbol,
                "key": bound.key,
                "lower": _value(bound.key, bound.lower),
                "nominal": _value(bound.key, bound.nominal),
                "upper": upper,
                "unit": unit,
                "origin": bound.origin,
            }
        )
    return rows


def _case_rows(out: B.BoundsOutcome) -> list[dict[str, Any]]:
    gov = {g["case"] for g in out.governing.values()}
    rows = []
    for case, r in zip(out.cases, out.case_table.to_dict(orient="records"), strict=True):
        rows.append(
            {
                "name": case.name,
                "tag": case.tag,
                "kind": _KINDS.get(case.kind, case.kind),
                "reason": case.reason,
                "values": [_value(k, case.values[k]) for k in out.keys],
                "f1": fmt_num(r["first_frequency_hz"]),
                "cutoff": fmt_num(r["acceleration_cutoff_hz"]),
                "daf": fmt_fixed(r["max_daf"]),
                "disp": fmt_fixed(r["max_displacement_mm"], 2),
                "acc": fmt_fixed(r["max_acceleration_ms2"]),
                "governing": case.name in gov,
            }
        )
    return rows


def _governing_rows(out: B.BoundsOutcome) -> list[dict[str, str]]:
    rows = []
    for q, g in out.governing.items():
        label, unit, _ = _QUANTITIES[q]
        rows.append(
            {
                "quantity": label,
                "value": fmt_fixed(g["value"], 2 if unit == "mm" else 3),
                "unit": unit,
                "case": str(g["case"]),
                "train": str(g["train"]),
                "speed": fmt_speed(g["speed_kmh"]),
            }
        )
    return rows


def _check_rows(report: CheckReport, out: B.BoundsOutcome) -> list[dict[str, str]]:
    """Each check with the case that governs it."""
    return [
        {"rule_id": r.rule_id, "status": str(r.status), "case": case.describe()}
        for r, case in zip(report.results, out.result_cases, strict=True)
    ]


def _resonance_rows(out: B.BoundsOutcome) -> list[dict[str, str]]:
    """Per case and train: the resonance speeds V_res,1…4 inside the checked range."""
    res = out.resonance
    if res is None or not len(res):
        return []
    rows = []
    for (case, train), g in res.groupby(["case", "train"], sort=False):
        inside = g[(g["in_range"].astype(bool)) & (g["order"] <= 4)]
        text = ", ".join(
            f"V{int(o)} = {fmt_speed(v)}"
            for o, v in zip(inside["order"], inside["speed_kmh"], strict=True)
        )
        rows.append({"case": str(case), "train": str(train), "speeds": text or DASH})
    return rows


def _curves(out: B.BoundsOutcome, grid_kmh: np.ndarray) -> list[bfigs.CaseCurve]:
    """Per case: the design values at the checked speeds (max over the trains; the extra VBI
    cross-check speeds differ between cases and are left out, so the envelope compares like with
    like) and its resonance speeds."""
    env = out.envelope
    env = env[np.isin(np.round(env["speed_kmh"].to_numpy(dtype=float), 6), np.round(grid_kmh, 6))]
    res = out.resonance if out.resonance is not None else pd.DataFrame()
    curves = []
    for case in out.cases:
        g = env[env["case"] == case.name].groupby("speed_kmh", sort=True)
        peaks = g[["daf", "max_acceleration_ms2"]].max()
        r = res[(res["case"] == case.name) & res["in_range"].astype(bool)] if len(res) else res
        curves.append(
            bfigs.CaseCurve(
                name=case.tag,
                speeds_kmh=peaks.index.to_numpy(dtype=float).tolist(),
                daf=peaks["daf"].to_numpy(dtype=float).tolist(),
                acceleration_ms2=peaks["max_acceleration_ms2"].to_numpy(dtype=float).tolist(),
                resonance_kmh=[
                    (int(o), float(v)) for o, v in zip(r["order"], r["speed_kmh"], strict=True)
                ]
                if len(r)
                else [],
            )
        )
    return curves


def _tornado_panels(out: B.BoundsOutcome) -> list[tuple[str, list[dict[str, Any]]]]:
    panels = []
    for q, (label, unit, _) in _QUANTITIES.items():
        sub = out.sensitivity[out.sensitivity["quantity"] == q]
        rows = [
            {
                "label": _INPUTS[str(r["input"])][1],
                "nominal": float(r["nominal"]),
                "lower": float(r["lower"]),
                "upper": float(r["upper"]),
            }
            for r in sub.to_dict(orient="records")
        ]
        panels.append((f"{label} [{unit}]", rows))
    return panels


def _sensitivity_rows(out: B.BoundsOutcome) -> list[dict[str, str]]:
    rows = []
    for r in out.sensitivity.to_dict(orient="records"):
        label, unit, _ = _QUANTITIES[str(r["quantity"])]
        rows.append(
            {
                "quantity": label,
                "input": _INPUTS[str(r["input"])][1],
                "nominal": fmt_num(r["nominal"]),
                "lower": fmt_num(r["lower"]) if math.isfinite(r["lower"]) else DASH,
                "upper": fmt_num(r["upper"]) if math.isfinite(r["upper"]) else DASH,
                "unit": unit,
            }
        )
    return rows


def _figures(report: CheckReport, out: B.BoundsOutcome) -> dict[str, str]:
    limits = limits_of(report.results, DECK_ACCELERATION, "m/s²")
    return {
        "figure": bfigs.cases_figure(
            _curves(out, report.project.analysis.speeds_kmh),
            [(lim.value, lim.label) for lim in limits],
        ),
        "tornado": bfigs.tornado_figure(_tornado_panels(out)),
    }


def _ratio_text(out: B.BoundsOutcome) -> str:
    f = out.case_table["first_frequency_hz"].to_numpy(dtype=float)
    lo, hi = out.speed_range_kmh
    return (
        f"f1 of the cases from {fmt_num(np.min(f))} to {fmt_num(np.max(f))} Hz (ratio "
        f"{fmt_num(np.max(f) / np.min(f))}); checked speeds {fmt_speed(lo)} … {fmt_speed(hi)} "
        f"km/h (ratio {fmt_num(hi / lo)})"
    )


def _data_rows(values: Sequence[Any]) -> list[dict[str, Any]]:
    return [
        {
            "key": d.key,
            "value": fmt_num(d.value),
            "unit": d.unit,
            "clause": d.clause,
            "confidence": d.confidence,
            "unverified": d.unverified,
        }
        for d in values
    ]


def _ballast_rows(ballast: Mapping[str, float]) -> list[dict[str, str]]:
    names = {
        "share": "Ballast share of the nominal mass",
        "nominal_density_kg_m3": "Nominal ballast density [kg/m³]",
        "density_factor_lower": "Density factor, lower bound",
        "density_factor_upper": "Density factor, upper bound",
        "depth_factor_lower": "Depth factor, lower bound",
        "depth_factor_upper": "Depth factor (with track lift), upper bound",
    }
    return [{"quantity": names.get(k, k), "value": fmt_num(v)} for k, v in ballast.items()]


def bounds_section(report: CheckReport, with_figures: bool = True) -> dict[str, Any]:
    """The context of ``templates/partials/bounds.html``."""
    out = report.bounds
    if out is None:
        return {"ran": False}
    b = report.project.bounds
    figures = _figures(report, out) if with_figures else {"figure": "", "tornado": ""}
    return {
        "ran": True,
        "n_cases": len(out.cases),
        "symbols": [_INPUTS[k][1] for k in out.keys],
        "inputs": _input_rows(report),
        "ballast": _ballast_rows(b.ballast) if b is not None else [],
        "cases": _case_rows(out),
        "governing": _governing_rows(out),
        "checks": _check_rows(report, out),
        "resonance": _resonance_rows(out),
        "sensitivity": _sensitivity_rows(out),
        "sufficiency": B.SUFFICIENCY,
        "windows_overlap": out.windows_overlap,
        "ratios": _ratio_text(out),
        "data_values": _data_rows(out.data_values),
        "unverified": any(d.unverified for d in out.data_values),
        **figures,
    }
