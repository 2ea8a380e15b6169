"""VBI cross-check of the (corrected) moving-load model near resonance.

For each resonance order i whose ``V_res,i = f1·L_V/i`` (paper eq. (15)) lies inside the checked
speed range (and i ≤ ``orders``), the VBI model is run over ``[band_low, band_high] × V_res,i``
(``paper/cross_check.band_low`` / ``band_high`` in standards/, 0.80–1.20 in the paper: the band
where it found the simplified models unreliable, §3.3 and Conclusions (3)), clipped to the
checked range, every ``step_kmh`` plus a finer grid (step/2.5) within ±``fine_band`` of V_res,i.
Per speed the table gives the corrected moving-load DAF, the VBI DAF, the deviation rate
``D = (DAF_corrected − DAF_VBI)/DAF_VBI`` (paper eq. (16)) and whether the corrected model
envelops VBI (D ≥ 0). Where it does not, the check is WARN or FAIL
(``on_miss``) and the VBI value governs the design DAF.

A train without vehicle data (HSLM, axle lists) cannot be cross-checked; the table and the result
say so — nothing is faked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.train import Train
from bridgecheck.rules.data import StandardsData, builtin_value, weakest
from bridgecheck.rules.results import CheckResult, ClauseRef, Status
from bridgecheck.solvers.base import deviation_rate

RULE_ID = "paper:vbi-cross-check"
CLAUSE = ClauseRef("Seed paper", "", "§3.3", item="Eq. (16)")
TITLE = "Corrected moving-load DAF envelops the VBI DAF near resonance"
DATA_KEYS = {"band_low": "paper/cross_check.band_low", "band_high": "paper/cross_check.band_high"}
#: bridgecheck defaults (not from a standard or the paper; stated as such in the report).
DEFAULTS = {"step_kmh": 5.0, "on_miss": "warn", "orders": 4, "fine_band": 0.03}
TABLE_COLUMNS = (
    "train",
    "order",
    "v_res_kmh",
    "speed_kmh",
    "daf_corrected",
    "daf_vbi",
    "deviation_rate",
    "envelops",
    "max_acceleration_ml_ms2",
    "max_acceleration_vbi_ms2",
    "acceleration_deviation_rate",
    "note",
)


def builtin_band(name: str) -> float:
    """The built-in (standards/) ``band_low`` or ``band_high`` of the cross-check."""
    return float(builtin_value(DATA_KEYS[name]).si)


@dataclass(frozen=True)
class CrossCheckSettings:
    """Band, speed step and status policy of the VBI cross-check, with provenance (defaults: the
    built-in standards band and the bridgecheck defaults :data:`DEFAULTS`)."""

    band_low: float = field(default_factory=lambda: builtin_band("band_low"))
    band_high: float = field(default_factory=lambda: builtin_band("band_high"))
    step_kmh: float = 5.0
    on_miss: str = "warn"
    orders: int = 4
    fine_band: float = 0.03
    sources: Mapping[str, str] = field(default_factory=dict)
    confidence: str = "H"

    def __post_init__(self) -> None:
        if not 0.0 < self.band_low < 1.0 < self.band_high:
            raise InputError(
                "cross_check.band_low",
                self.band_low,
                f"0 < band_low < 1 < band_high (band_high = {self.band_high})",
            )
        v.positive("cross_check.step_kmh", self.step_kmh, unit="km/h", maximum=100.0)
        v.string("cross_check.on_miss", self.on_miss, choices=("warn", "fail"))
        v.integer("cross_check.orders", self.orders, 1, 10)

    @classmethod
    def from_data(
        cls, data: StandardsData, overrides: Mapping[str, Any] | None = None
    ) -> CrossCheckSettings:
        ov = dict(overrides or {})
        vals: dict[str, Any] = {}
        sources: dict[str, str] = {}
        confs = []
        for name, key in DATA_KEYS.items():
            if name in ov:
                vals[name] = float(ov[name])
                sources[name] = "project [cross_check]"
            else:
                sv = data.get(key)
                vals[name] = float(sv.si)
                sources[name] = f"{sv.source} [{key}, {sv.confidence}]"
                confs.append(sv.confidence)
        for name, default in DEFAULTS.items():
            vals[name] = ov.get(name, default)
            sources[name] = "project [cross_check]" if name in ov else "bridgecheck default"
        return cls(**vals, sources=sources, confidence=weakest(confs))

    def as_dict(self) -> dict[str, Any]:
        return {
            "band_low": self.band_low,
            "band_high": self.band_high,
            "step_kmh": self.step_kmh,
            "on_miss": self.on_miss,
            "orders": self.orders,
            "fine_band": self.fine_band,
            "sources": dict(self.sources),
            "confidence": self.confidence,
        }


@dataclass(frozen=True)
class Band:
    order: int
    v_res_kmh: float
    low_kmh: float
    high_kmh: float
    included: bool
    reason: str = ""


def bands(
    train: Train,
    first_frequency_hz: float,
    range_kmh: tuple[float, float],
    settings: CrossCheckSettings,
) -> list[Band]:
    """The resonance orders of ``train`` considered, with their (clipped) bands."""
    if train.characteristic_length_m is None:
        return []
    lo, hi = range_kmh
    out = []
    i = 1
    while True:
        vr = resonance_speed_kmh(first_frequency_hz, train.characteristic_length_m, i)
        if vr < lo:
            break
        inside = vr <= hi
        if not inside:
            out.append(Band(i, vr, math.nan, math.nan, False, "V_res outside the checked range"))
        elif i > settings.orders:
            out.append(
                Band(
                    i,
                    vr,
                    math.nan,
                    math.nan,
                    False,
                    f"order above cross_check.orders = {settings.orders}",
                )
            )
        else:
            out.append(
                Band(i, vr, max(lo, settings.band_low * vr), min(hi, settings.band_high * vr), True)
            )
        i += 1
        if i > 100:
            break
    return out


def plan_speeds(
    train: Train,
    first_frequency_hz: float,
    range_kmh: tuple[float, float],
    settings: CrossCheckSettings,
) -> np.ndarray:
    """VBI speeds [km/h]: multiples of step_kmh inside each band, both band ends, a step/2.5 grid
    within ±fine_band·V_res,i and V_res,i itself (rounded to 1e-6 km/h, sorted, unique)."""
    parts: list[np.ndarray] = []
    h = settings.step_kmh
    for b in bands(train, first_frequency_hz, range_kmh, settings):
        if not b.included:
            continue
        k0, k1 = math.ceil(b.low_kmh / h - 1e-9), math.floor(b.high_kmh / h + 1e-9)
        parts.append(h * np.arange(k0, k1 + 1, dtype=float))
        parts.append(np.array([b.low_kmh, b.high_kmh, b.v_res_kmh]))
        fine = h / 2.5
        f_lo = max(b.low_kmh, b.v_res_kmh * (1 - settings.fine_band))
        f_hi = min(b.high_kmh, b.v_res_kmh * (1 + settings.fine_band))
        j0, j1 = math.ceil(f_lo / fine - 1e-9), math.floor(f_hi / fine + 1e-9)
        parts.append(fine * np.arange(j0, j1 + 1, dtype=float))
    if not parts:
        return np.array([], dtype=float)
    s = np.unique(np.round(np.concatenate(parts), 6))
    return s[(s >= range_kmh[0] - 1e-9) & (s <= range_kmh[1] + 1e-9)]


def compare(
    train: Train,
    first_frequency_hz: float,
    model_rows: pd.DataFrame,
    vbi_rows: pd.DataFrame,
    settings: CrossCheckSettings,
    range_kmh: tuple[float, float],
) -> pd.DataFrame:
    """The cross-check table of one train (columns :data:`TABLE_COLUMNS`).

    ``model_rows``: the analysis model's rows (corrected moving load by default) with speed_kmh,
    daf, max_acceleration_ms2; ``vbi_rows``: VBI rows at the planned speeds. Speeds are matched
    exactly (to 1e-6 km/h); each speed is assigned to the nearest resonance order.
    """
    bl = [b for b in bands(train, first_frequency_hz, range_kmh, settings) if b.included]
    m = model_rows.assign(_k=np.round(model_rows["speed_kmh"].to_numpy(dtype=float), 6))
    w = vbi_rows.assign(_k=np.round(vbi_rows["speed_kmh"].to_numpy(dtype=float), 6))
    j = w.merge(m, on="_k", suffixes=("_vbi", "_ml"), how="left")
    if j["daf_ml"].isna().any():
        miss = j.loc[j["daf_ml"].isna(), "_k"].tolist()[:3]
        raise InputError(
            "cross_check", f"speeds {miss} km/h", "speeds swept by both the analysis model and VBI"
        )
    rows = []
    for _, r in j.iterrows():
        s = float(r["_k"])
        b = min(bl, key=lambda b: abs(s / b.v_res_kmh - 1.0)) if bl else None
        d = float(deviation_rate(float(r["daf_ml"]), float(r["daf_vbi"])))
        a_ml, a_vbi = float(r["max_acceleration_ms2_ml"]), float(r["max_acceleration_ms2_vbi"])
        rows.append(
            {
                "train": train.name,
                "order": b.order if b else 0,
                "v_res_kmh": b.v_res_kmh if b else math.nan,
                "speed_kmh": s,
                "daf_corrected": float(r["daf_ml"]),
                "daf_vbi": float(r["daf_vbi"]),
                "deviation_rate": d,
                "envelops": bool(float(r["daf_ml"]) >= float(r["daf_vbi"])),
                "max_acceleration_ml_ms2": a_ml,
                "max_acceleration_vbi_ms2": a_vbi,
                "acceleration_deviation_rate": float(deviation_rate(a_ml, a_vbi))
                if a_vbi > 0
                else math.nan,
                "note": "",
            }
        )
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def not_checkable_row(train: Train, reason: str) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(TABLE_COLUMNS, math.nan)
    row.update(train=train.name, order=0, envelops=None, note=reason)
    return row


def result(
    table: pd.DataFrame | None,
    settings: CrossCheckSettings,
    not_checked: Sequence[tuple[str, str]] = (),
    model_label: str = "corrected moving load",
) -> CheckResult:
    """The cross-check as a CheckResult: utilisation = max DAF_VBI/DAF_model over compared speeds;
    not enveloped → WARN or FAIL per ``on_miss`` (the VBI value governs the design DAF)."""
    skipped = "; ".join(f"{n}: {why}" for n, why in not_checked)
    base: dict[str, Any] = {
        "rule_id": RULE_ID,
        "clause": CLAUSE,
        "title": TITLE,
        "pack": "bridgecheck",
        "confidence": settings.confidence,
    }
    done = None if table is None else table[table["daf_vbi"].notna()]
    if done is None or len(done) == 0:
        return CheckResult.not_applicable(
            reason="not cross-checked: "
            + (skipped or "no VBI speeds (no resonance order inside the checked range)"),
            **base,
        )
    worst = done.iloc[int(np.argmax((done["daf_vbi"] / done["daf_corrected"]).to_numpy(float)))]
    n_miss = int((~done["envelops"].astype(bool)).sum())
    res = CheckResult.from_demand_capacity(
        demand=float(worst["daf_vbi"]),
        capacity=float(worst["daf_corrected"]),
        unit="-",
        governing={
            "train": str(worst["train"]),
            "speed_kmh": float(worst["speed_kmh"]),
            "order": int(worst["order"]),
            "model": "vbi",
        },
        inputs=_result_inputs(done, settings, n_miss),
        **base,
    )
    tail = f"; not cross-checked: {skipped}" if skipped else ""
    if res.status is Status.FAIL:
        return replace(
            res,
            status=Status.FAIL if settings.on_miss == "fail" else Status.WARN,
            note=f"the {model_label} model does NOT envelop VBI at {n_miss} of "
            f"{len(done)} speeds (worst D = {float(worst['deviation_rate']):+.2%} at "
            f"{float(worst['speed_kmh']):g} km/h, order {int(worst['order'])}); the "
            f"VBI DAF governs there" + tail,
        )
    return replace(
        res,
        note=f"the {model_label} model envelops VBI at all {len(done)} speeds "
        f"(min D = {float(done['deviation_rate'].min()):+.2%})" + tail,
    )


def _result_inputs(done: pd.DataFrame, settings: CrossCheckSettings, n_miss: int) -> dict[str, Any]:
    """The traceability inputs of the cross-check result."""
    acc_dev = done["acceleration_deviation_rate"].to_numpy(dtype=float)
    return {
        "speeds_compared": len(done),
        "speeds_not_enveloped": n_miss,
        "min_deviation_rate": float(done["deviation_rate"].min()),
        "max_abs_acceleration_deviation_rate": float(np.nanmax(np.abs(acc_dev)))
        if done["acceleration_deviation_rate"].notna().any()
        else None,
        **{f"setting:{k}": v for k, v in settings.as_dict().items() if k != "sources"},
    }
