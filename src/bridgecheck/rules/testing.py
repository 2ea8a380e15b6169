"""The test harness for rule packs: run rules on hand-built inputs, without any solver.

For bridgecheck's own packs and for third-party packs (see ``docs/rule-packs.md``):

- inputs: :func:`paper_bridge` (a 32 m box girder, the seed paper's case), :func:`simple_train`,
  :func:`design_frame` (a hand-built ``CheckContext.design`` table), :func:`vbi_frame` (a
  ``CheckContext.vbi`` table), :func:`irregular_frame` (a ``CheckContext.irregular`` table of
  statistics over rail samples), :func:`make_context` (a CheckContext with sensible defaults);
- data: :func:`pack_data` (the pack's standards files, optionally with a National Annex
  overlay from the pack's ``na/`` folders), :func:`with_value` (one value replaced),
  :func:`with_overlay` (a National Annex overlay given as a mapping);
- running: :func:`run` (one rule through the engine: confidence tags and errors as in a real
  check), :func:`run_at_limit` (the same rule with one data value moved so that the demand sits
  exactly at the limit — it must pass).

Typical tests of a rule: a worked example against a closed form; exactly at the limit
(``run_at_limit``) passes and just above fails; n/a when its inputs are missing; bad data gives
``Status.ERROR``; a National Annex overlay changes the limit (``with_overlay``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from bridgecheck.errors import StandardDataError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.rules.context import CheckContext
from bridgecheck.rules.data import StandardsData, apply_overlay_data, load_standards
from bridgecheck.rules.engine import run_rule
from bridgecheck.rules.registry import RulePack
from bridgecheck.rules.results import CheckResult


def paper_bridge(**kw: Any) -> Bridge:
    """A test girder: the seed paper's 32 m box girder (f1 4.898 Hz, ζ 2 %, ballasted); any
    :meth:`Bridge.from_parameters` argument may be overridden."""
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
    """A test train of ``n_cars`` identical four-axle cars (bogies 18 m apart, wheelbase 2.5 m,
    one axle load); ``kind="hslm-a"`` makes it count as an HSLM train."""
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
    """A ``CheckContext.design`` table for one train: one row per speed with the given DAF and
    deck acceleration [m/s²]; displacements = DAF × ``static_mm``."""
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


def vbi_frame(
    train: str,
    speeds_kmh: Sequence[float],
    body_acc: Sequence[float],
    wheel_unloading: Sequence[float] | float = 0.1,
    daf: float = 1.0,
    deck_acc: float = 0.5,
) -> pd.DataFrame:
    """A ``CheckContext.vbi`` table for one train: car-body acceleration [m/s²] and wheel
    unloading ΔP/P per speed (the vehicle responses VBI rules check)."""
    n = len(speeds_kmh)
    unl = (
        [float(wheel_unloading)] * n
        if isinstance(wheel_unloading, (int, float))
        else wheel_unloading
    )
    return pd.DataFrame(
        {
            "train": train,
            "speed_kmh": list(speeds_kmh),
            "daf": daf,
            "max_acceleration_ms2": deck_acc,
            "max_body_acceleration_ms2": list(body_acc),
            "max_wheel_unloading": list(unl),
        }
    )


def irregular_frame(
    train: str,
    speeds_kmh: Sequence[float],
    samples: Mapping[str, Sequence[Sequence[float]]],
    track: Mapping[str, Sequence[Sequence[float]]] | None = None,
) -> pd.DataFrame:
    """A ``CheckContext.irregular`` table for one train from per-passage maxima:
    ``samples[quantity][i][j]`` = sample i at speed j on the bridge (quantities such as
    ``body_acceleration_m_s2``, ``sperling``, ``wheel_unloading``, ``contact_loss`` as 0/1),
    ``track`` the same on plain track. Statistics as the pipeline's: mean, std (n − 1), CoV,
    std/√n, 95th percentile (numpy, linear), min, max."""
    rows: list[dict[str, Any]] = []
    for where, table in (("bridge", samples), ("track", track or {})):
        for q, vals in table.items():
            a = np.asarray(vals, dtype=float)
            for j, v in enumerate(speeds_kmh):
                col = a[:, j]
                n = col.size
                std = float(col.std(ddof=1)) if n > 1 else math.nan
                mean = float(col.mean())
                rows.append(
                    {
                        "train": train,
                        "speed_kmh": float(v),
                        "quantity": q,
                        "where": where,
                        "n": float(n),
                        "mean": mean,
                        "std": std,
                        "cov": std / mean if n > 1 and mean != 0 else math.nan,
                        "std_error": std / math.sqrt(n) if n > 1 else math.nan,
                        "p95": float(np.percentile(col, 95.0)),
                        "min": float(col.min()),
                        "max": float(col.max()),
                    }
                )
    return pd.DataFrame(rows)


def make_context(**kw: Any) -> CheckContext:
    """A :class:`CheckContext` with the paper girder, one simple train, 350 km/h line speed and
    speeds 50–500 km/h; every field may be given (``design=``, ``vbi=``, ``bridge_type=``, …)."""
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
    """The standards data of ``packs`` (their ``data_files``), with the National Annex overlay
    ``na/<national_annex>.toml`` next to each file where one exists (as ``[analysis]
    national_annex`` does in a project)."""
    files: dict[str, Any] = {}
    for p in packs:
        files.update(p.data_paths())
    return load_standards(files, national_annex)


__all__ = [
    "design_frame",
    "irregular_frame",
    "make_context",
    "pack_data",
    "paper_bridge",
    "run",
    "run_at_limit",
    "simple_train",
    "vbi_frame",
    "with_overlay",
    "with_value",
]


def with_value(
    data: StandardsData, key: str, si: Any, confidence: str | None = None
) -> StandardsData:
    """Copy of ``data`` with the SI value of ``key`` (``<doc>/<group>.<name>``) replaced
    (``value`` set alike; ``confidence`` too when given)."""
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
    """Run rule ``rule_id`` of ``pack`` through the engine (confidence, quantity and errors as in
    a check), with the pack's data or ``data``, and ``overrides`` ``{key: SI value}`` applied."""
    d = pack_data(pack) if data is None else data
    for k, v in (overrides or {}).items():
        d = with_value(d, k, v)
    rules = {r.id: r for r in pack.rules}
    if rule_id not in rules:
        raise KeyError(f"pack {pack.name!r} has no rule {rule_id!r} (rules: {', '.join(rules)})")
    return run_rule(rules[rule_id], ctx, d, pack.name, "test")[0]


def with_overlay(data: StandardsData, overlay: Mapping[str, Any]) -> StandardsData:
    """Copy of ``data`` with a National Annex overlay applied, given as the mapping an
    ``na/<name>.toml`` file would hold::

        with_overlay(data, {
            "document": {"base": "mycode", "national_annex": "XX", "schema": 1},
            "deck": {"ballasted": {"value": 3.0, "unit": "m/s2", "confidence": "H"}},
        })

    Only values listed in their group's ``na_overridable`` may change (StandardDataError
    otherwise, as for a file)."""
    doc = overlay.get("document")
    base = str(doc.get("base")) if isinstance(doc, Mapping) else ""
    if base not in data.documents:
        raise StandardDataError(
            f"overlay [document] base = {base!r}: not a loaded document "
            f"({', '.join(sorted(data.documents)) or 'none'})"
        )
    docs = dict(data.documents)
    docs[base] = apply_overlay_data(data.documents[base], overlay, f"test overlay of {base}")
    return StandardsData(docs)


def run_at_limit(
    pack: RulePack,
    rule_id: str,
    ctx: CheckContext,
    key: str,
    data: StandardsData | None = None,
    max_iter: int = 50,
) -> CheckResult:
    """Rule ``rule_id`` run with the data value ``key`` moved so that its capacity equals its
    demand (utilisation 1 to round-off): "exactly at the limit passes".

    ``key`` must be a value the capacity depends on continuously and monotonically (a limit, a
    span ratio L/n, a classification factor, …). Found by secant iteration on the SI value,
    starting from the proportional guess. Raises ValueError when the rule gives no demand and
    capacity or the iteration does not converge.
    """
    d = pack_data(pack) if data is None else data
    v0 = float(d.get(key).si)

    def gap(v: float) -> tuple[float, CheckResult]:
        r = run(pack, rule_id, ctx, with_value(d, key, v))
        if r.demand is None or r.capacity is None:
            raise ValueError(f"{rule_id} gives no demand/capacity ({r.status}: {r.note})")
        return r.capacity - r.demand, r

    g0, r0 = gap(v0)
    assert r0.demand is not None and r0.capacity is not None
    v1 = v0 * r0.demand / r0.capacity if r0.capacity else v0 * 1.1
    g1, r1 = gap(v1)
    for _ in range(max_iter):
        if abs(g1) <= 1e-13 * max(abs(r1.demand or 0.0), 1e-300):
            return r1
        if g1 == g0:
            break
        v0, g0, v1 = v1, g1, v1 - g1 * (v1 - v0) / (g1 - g0)
        g1, r1 = gap(v1)
    raise ValueError(f"{rule_id}: no value of {key} puts the capacity at the demand")
