"""Helpers to test rules without running solvers (for bridgecheck's and third-party packs' tests).

- :func:`paper_bridge` — the seed paper's 32 m box girder;
- :func:`design_frame` — a hand-built ``CheckContext.design`` table;
- :func:`make_context` — a CheckContext with sensible defaults;
- :func:`with_value` — a copy of StandardsData with one value replaced (at-limit and bad-data tests);
- :func:`run` — run one rule of a pack on a context with the pack's data.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import pandas as pd

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.rules.context import CheckContext
from bridgecheck.rules.data import StandardsData, load_standards
from bridgecheck.rules.engine import run_rule
from bridgecheck.rules.registry import RulePack
from bridgecheck.rules.results import CheckResult


def paper_bridge(**kw: Any) -> Bridge:
    args: dict[str, Any] = dict(
        span_m=32.0,
        E_Pa=3.55e10,
        I_m4=11.092,
        first_frequency_hz=4.898,
        damping_ratio=0.02,
        track="ballasted",
    )
    args.update(kw)
    return Bridge.from_parameters(**args)


def simple_train(
    name: str = "T",
    n_cars: int = 8,
    car_length_m: float = 26.3,
    axle_load_n: float = 142245.0,
    kind: str = "user",
) -> Train:
    pos = []
    for k in range(n_cars):
        x0 = k * car_length_m
        pos += [x0, x0 + 2.5, x0 + 18.0, x0 + 20.5]
    return Train.from_axles(name, pos, axle_load_n, characteristic_length_m=car_length_m, kind=kind)


def design_frame(
    train: str,
    speeds_kmh: Sequence[float],
    daf: Sequence[float],
    acc: Sequence[float],
    static_mm: float = 1.0,
    source: str = "corrected_moving_load",
) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "train": train,
            "speed_kmh": list(speeds_kmh),
            "daf": list(daf),
            "daf_source": source,
            "max_displacement_mm": [d * static_mm for d in daf],
            "static_displacement_mm": static_mm,
            "max_acceleration_ms2": list(acc),
            "acceleration_source": source,
        }
    )


def make_context(**kw: Any) -> CheckContext:
    bridge = kw.pop("bridge", None) or paper_bridge()
    trains = kw.pop("trains", None) or (simple_train(),)
    args: dict[str, Any] = dict(
        bridge=bridge,
        trains=tuple(trains),
        max_line_speed_kmh=350.0,
        speeds_kmh=tuple(float(s) for s in range(50, 501)),
    )
    args.update(kw)
    if "acceleration_cutoff_hz" not in args:
        args["acceleration_cutoff_hz"] = bridge.acceleration_cutoff_hz()
    return CheckContext(**args)


def pack_data(*packs: RulePack, national_annex: str | None = None) -> StandardsData:
    files: dict[str, Any] = {}
    for p in packs:
        files.update(p.data_paths())
    return load_standards(files, national_annex)


def with_value(
    data: StandardsData, key: str, si: Any, confidence: str | None = None
) -> StandardsData:
    """Copy of ``data`` with the SI value of ``key`` replaced (``value`` set alike)."""
    doc_id, rest = key.split("/", 1)
    doc = data.documents[doc_id]
    old = doc.values[rest]
    new = replace(old, si=si, value=si, confidence=confidence or old.confidence)
    vals = dict(doc.values)
    vals[rest] = new
    docs = dict(data.documents)
    docs[doc_id] = replace(doc, values=vals)
    return StandardsData(docs)


def run(
    pack: RulePack,
    rule_id: str,
    ctx: CheckContext,
    data: StandardsData | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> CheckResult:
    """Run rule ``rule_id`` of ``pack`` (through the engine: confidence and errors as in a check)."""
    d = pack_data(pack) if data is None else data
    for k, v in (overrides or {}).items():
        d = with_value(d, k, v)
    rule = next(r for r in pack.rules if r.id == rule_id)
    return run_rule(rule, ctx, d, pack.name, "test")[0]
