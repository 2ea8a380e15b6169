"""Mass, stiffness and damping bounds (EN 1991-2 6.4.6.3): the cases, their envelope and the
governing case of every check.

EN 1991-2 6.4.6.3 [EN1991-2] asks for the dynamic analysis with lower and upper bound estimates
of the mass (6.4.6.3.2), a realistic range of stiffness (6.4.6.3.3) and the Table 6.6 damping
(6.4.6.3.1). ``[bridge.bounds]`` (:mod:`bridgecheck.model.bounds`) states the bounds; this
module plans the cases (:func:`plan_cases`), and after :func:`bridgecheck.check` has run every
model of every case, takes the envelope and names the governing case of each check
(:func:`combine`). :func:`envelope` gives the design values of every case as one table.

The cases:

1. ``nominal``: the ``[bridge]`` values;
2. corners: every combination of the lower and upper bound of the mass and of the stiffness,
   each with the lower damping bound;
3. one-at-a-time (with two or more bounded inputs): each input at each of its bounds, the others
   nominal; they give the sensitivity chart;
4. interior: where a resonance V_res,i = f1·L_V/i (paper eq. (15)) of a train crosses a limit of
   the checked speed range between the bounds, the mass (at the lower EI) that puts it at the
   highest speed, and the EI (at the lower mass) that puts it at the lowest speed.

:data:`SUFFICIENCY` says why this set suffices for a linear beam and what it assumes.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.model.bounds import (
    DAMPING,
    EI,
    MASS,
    Bound,
    BridgeBounds,
    bridge_with,
)
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.project import Project
from bridgecheck.rules.quantities import DAMPING as DAMPING_QUANTITY
from bridgecheck.rules.results import CheckResult, ClauseRef, DataValue, Status

if TYPE_CHECKING:
    from collections.abc import Callable
    from concurrent.futures import Executor

    from bridgecheck.analysis.pipeline import CaseRun

__all__ = [
    "ENVELOPE_QUANTITIES",
    "LEVELS",
    "SUFFICIENCY",
    "BoundsOutcome",
    "Case",
    "Combined",
    "case_project",
    "combine",
    "envelope",
    "governing_of",
    "plan_cases",
]

LOWER, NOMINAL, UPPER, INTERIOR = "lower", "nominal", "upper", "interior"
#: The levels a bounded input takes in a case (``interior``: a value between its bounds).
LEVELS = (LOWER, NOMINAL, UPPER, INTERIOR)
NOMINAL_CASE = "nominal"
CORNER, ONE_AT_A_TIME = "corner", "one-at-a-time"
#: Design quantities of the envelope (columns of :func:`envelope`).
ENVELOPE_QUANTITIES = ("daf", "max_displacement_mm", "max_acceleration_ms2")
#: Words for each bounded key in case names, and its unit.
_WORDS = {MASS: "mass", EI: "EI", "E_Pa": "E", DAMPING: "damping"}
_UNITS = {MASS: "kg/m", EI: "N·m²", "E_Pa": "Pa", DAMPING: ""}
_SYMBOLS = {MASS: "m", EI: "EI", "E_Pa": "E", DAMPING: "ζ"}
#: Severity of a status when choosing the governing case of a check (higher governs).
_SEVERITY = {
    Status.ERROR: 4,
    Status.FAIL: 3,
    Status.WARN: 2,
    Status.PASS: 1,
    Status.NOT_APPLICABLE: 0,
}

SUFFICIENCY = (
    "For a linear beam under moving loads the response depends on the speed v through the "
    "scaled speed u = v/f1 and on the damping: the DAF is a function of u, the peak deck "
    "acceleration is (function of u)/m and the peak deflection (function of u)/EI, with "
    "f1 ∝ √(EI/m). Over the checked speeds [v_lo, v_hi] a case sees u in [v_lo/f1, v_hi/f1]; "
    "the extreme f1 of the corners bound every window an interior point of the bounds can see, "
    "and less damping never lowers a resonant peak, so the corners take the lower damping bound "
    "only. What the corners can miss is a resonance u_i = L_V/i that leaves the speed range "
    "between the bounds: there the worst mass is the smallest one that keeps the resonance at "
    "or below v_hi (peak acceleration ∝ 1/m, the smallest such mass at the lower EI), and the "
    "worst EI the smallest one that keeps it at or above v_lo (peak deflection ∝ 1/EI, at the "
    "lower mass). These interior cases are added for every train and resonance order that "
    "crosses a limit. Assumed: the governing response is a resonant peak or lies inside the "
    "window of a corner (true when f1,max/f1,min ≤ v_hi/v_lo, stated per run); the speed grid "
    "resolves the peaks; the vehicle–bridge interaction (VBI) model and the corrected moving-load "
    "model depend on the mass ratio only weakly, as the paper's comparison shows."
)


# ---------------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class Case:
    """One combination of the bounded inputs.

    Attributes:
        name: e.g. ``"lower-bound mass, upper-bound EI"``; ``"nominal"`` for the nominal bridge.
        kind: ``nominal``, ``corner``, ``one-at-a-time`` or ``interior``.
        levels: each bounded key → ``lower`` / ``nominal`` / ``upper`` / ``interior``.
        values: each bounded key → its value in the key's unit.
        mass_kg_per_m, ei_nm2, damping_ratio: the bridge's values in this case.
        reason: for an interior case, the resonance it places at a range limit.
    """

    name: str
    kind: str
    levels: Mapping[str, str]
    values: Mapping[str, float]
    mass_kg_per_m: float
    ei_nm2: float
    damping_ratio: float
    reason: str = ""

    def bridge(self, nominal: Bridge) -> Bridge:
        """The case's bridge (the nominal bridge itself for the nominal values)."""
        return bridge_with(nominal, self.mass_kg_per_m, self.ei_nm2, self.damping_ratio)

    def describe(self) -> str:
        """The name, with the reason of an interior case."""
        return f"{self.name} ({self.reason})" if self.reason else self.name

    @property
    def tag(self) -> str:
        """A short label for figure legends, e.g. ``m− EI+ ζ−`` (− lower, + upper bound; an
        interior value written out; nominal inputs left out)."""
        marks = {LOWER: "−", UPPER: "+"}
        parts = []
        for k, level in self.levels.items():
            if level == INTERIOR:
                parts.append(f"{_SYMBOLS[k]}={self.values[k]:.4g}")
            elif level in marks:
                parts.append(f"{_SYMBOLS[k]}{marks[level]}")
        return " ".join(parts) or NOMINAL_CASE


def _level_word(key: str, level: str, value: float) -> str:
    word = _WORDS[key]
    if level == INTERIOR:
        return f"{word} = {value:.6g} {_UNITS[key]}".rstrip()
    return f"{level}-bound {word}" if level in (LOWER, UPPER) else f"nominal {word}"


def _case_name(levels: Mapping[str, str], values: Mapping[str, float]) -> str:
    parts = [_level_word(k, lv, values[k]) for k, lv in levels.items() if lv != NOMINAL]
    return ", ".join(parts) if parts else NOMINAL_CASE


def _make_case(
    bridge: Bridge,
    bounds: BridgeBounds,
    levels: Mapping[str, str],
    kind: str,
    interior: Mapping[str, float] | None = None,
    reason: str = "",
) -> Case:
    """A case from a level per bounded key (``interior`` gives the values of interior keys)."""
    values: dict[str, float] = {}
    bridge_values = {
        "mass_kg_per_m": bridge.mass_kg_per_m,
        "ei_nm2": bridge.ei_nm2,
        "damping_ratio": bridge.damping_ratio,
    }
    for b in bounds.inputs:
        level = levels[b.key]
        value = (interior or {}).get(b.key) if level == INTERIOR else getattr(b, level)
        assert value is not None  # an interior level always comes with its value
        values[b.key] = float(value)
        if level != NOMINAL:  # the nominal bridge keeps its own numbers (exact)
            bridge_values[b.attribute] = b.bridge_value(float(value))
    return Case(
        name=_case_name(levels, values),
        kind=kind,
        levels=dict(levels),
        values=values,
        mass_kg_per_m=bridge_values["mass_kg_per_m"],
        ei_nm2=bridge_values["ei_nm2"],
        damping_ratio=bridge_values["damping_ratio"],
        reason=reason,
    )


def _corner_levels(b: Bound) -> tuple[str, ...]:
    """Damping: its lower bound only (less damping is never favourable); mass, stiffness: both."""
    return (LOWER,) if b.key == DAMPING else (LOWER, UPPER)


def _corners(bridge: Bridge, bounds: BridgeBounds) -> list[Case]:
    keys = bounds.keys
    combos = itertools.product(*(_corner_levels(b) for b in bounds.inputs))
    return [
        _make_case(bridge, bounds, dict(zip(keys, combo, strict=True)), CORNER) for combo in combos
    ]


def _one_at_a_time(bridge: Bridge, bounds: BridgeBounds) -> list[Case]:
    if len(bounds.inputs) < 2:
        return []
    out = []
    for b in bounds.inputs:
        for level in _corner_levels(b):
            levels = {k: (level if k == b.key else NOMINAL) for k in bounds.keys}
            out.append(_make_case(bridge, bounds, levels, ONE_AT_A_TIME))
    return out


def _resonance_frequency_hz(speed_kmh: float, spacing_m: float, order: int) -> float:
    """The first frequency that puts V_res,i (paper eq. (15), linear in f1) at ``speed_kmh``."""
    return speed_kmh / resonance_speed_kmh(1.0, spacing_m, order)


def _interior_levels(bounds: BridgeBounds, key: str, other: str) -> dict[str, str]:
    """Levels of an interior case: ``key`` interior, the other of mass/stiffness at ``other``,
    damping at its lower bound."""
    levels = {}
    for b in bounds.inputs:
        if b.key == key:
            levels[b.key] = INTERIOR
        elif b.key == DAMPING:
            levels[b.key] = LOWER
        else:
            levels[b.key] = other
    return levels


def _level_of(b: Bound | None, level: str, nominal: float) -> float:
    return nominal if b is None else b.bridge_value(getattr(b, level))


def _interior_mass(
    bridge: Bridge, bounds: BridgeBounds, f_target: float, reason: str
) -> Case | None:
    """The mass (at the lower EI) whose f1 puts a resonance at the highest checked speed:
    m̄ = m̄₀·(EI/EI₀)·(f1₀/f)², from f1 ∝ √(EI/m̄); None when it is not strictly between the
    mass bounds."""
    b = bounds.mass
    if b is None:
        return None
    ei = _level_of(bounds.stiffness, LOWER, bridge.ei_nm2)
    m = bridge.mass_kg_per_m * (ei / bridge.ei_nm2) * (bridge.first_frequency_hz / f_target) ** 2
    if not b.lower < m < b.upper:
        return None
    levels = _interior_levels(bounds, MASS, LOWER)
    return _make_case(bridge, bounds, levels, INTERIOR, {MASS: m}, reason)


def _interior_stiffness(
    bridge: Bridge, bounds: BridgeBounds, f_target: float, reason: str
) -> Case | None:
    """The stiffness (at the lower mass) whose f1 puts a resonance at the lowest checked speed:
    EI = EI₀·(m̄/m̄₀)·(f/f1₀)²; None when it is not strictly between the stiffness bounds."""
    b = bounds.stiffness
    if b is None:
        return None
    m = _level_of(bounds.mass, LOWER, bridge.mass_kg_per_m)
    ei = bridge.ei_nm2 * (m / bridge.mass_kg_per_m) * (f_target / bridge.first_frequency_hz) ** 2
    value = ei / b.scale
    if not b.lower < value < b.upper:
        return None
    levels = _interior_levels(bounds, b.key, LOWER)
    return _make_case(bridge, bounds, levels, INTERIOR, {b.key: value}, reason)


def _interior(project: Project, bounds: BridgeBounds, orders: int) -> list[Case]:
    """Interior cases of every train and resonance order 1 … ``orders`` that crosses a limit of
    the checked speed range between the bounds (see the module docstring)."""
    grid = project.analysis.speeds_kmh
    v_lo, v_hi = float(grid.min()), float(grid.max())
    out: list[Case] = []
    for t in project.trains:
        lv = t.characteristic_length_m
        if lv is None:
            continue
        for i in range(1, orders + 1):
            for v_lim, make in ((v_hi, _interior_mass), (v_lo, _interior_stiffness)):
                why = f"V_res,{i} of {t.name} at {v_lim:g} km/h"
                case = make(project.bridge, bounds, _resonance_frequency_hz(v_lim, lv, i), why)
                if case is not None:
                    out.append(case)
    return out


def _unique(cases: Iterable[Case]) -> tuple[Case, ...]:
    """Cases with distinct bridges (mass, EI, damping), the first of each kept."""
    seen: set[tuple[float, float, float]] = set()
    out = []
    for c in cases:
        key = (c.mass_kg_per_m, c.ei_nm2, c.damping_ratio)
        if key not in seen:
            seen.add(key)
            out.append(c)
    return tuple(out)


def nominal_case(project: Project) -> Case:
    """The nominal bridge as a case (every bounded key at ``nominal``)."""
    bounds = project.bounds if project.bounds is not None else BridgeBounds()
    levels = dict.fromkeys(bounds.keys, NOMINAL)
    return _make_case(project.bridge, bounds, levels, NOMINAL_CASE)


def plan_cases(project: Project, orders: int) -> tuple[Case, ...]:
    """Every case to run, the nominal one first (only it without ``[bridge.bounds]``): corners,
    one-at-a-time cases, interior cases of resonance orders 1 … ``orders``; duplicates dropped."""
    nominal = nominal_case(project)
    b = project.bounds
    if b is None:
        return (nominal,)
    bridge = project.bridge
    return _unique(
        [nominal, *_corners(bridge, b), *_one_at_a_time(bridge, b), *_interior(project, b, orders)]
    )


def case_project(project: Project, case: Case) -> Project:
    """``project`` with the case's bridge (the project itself for the nominal bridge)."""
    bridge = case.bridge(project.bridge)
    return project if bridge is project.bridge else replace(project, bridge=bridge)


# ---------------------------------------------------------------------------------- envelope
def envelope_table(runs: Sequence[CaseRun]) -> pd.DataFrame:
    """One row per case, train and speed: the bounded inputs' values, ``case``, ``train``,
    ``speed_kmh``, the design ``daf``, ``max_displacement_mm``, ``max_acceleration_ms2`` (the
    values the rules check), ``first_frequency_hz`` of the case and the design sources."""
    keys = list(runs[0].case.values)
    parts = []
    for r in runs:
        d = r.tables.design
        part = pd.DataFrame({k: r.case.values[k] for k in keys}, index=d.index)
        part["case"] = r.case.name
        part = pd.concat([part, d[["train", "speed_kmh", *ENVELOPE_QUANTITIES]]], axis=1).assign(
            first_frequency_hz=r.project.bridge.first_frequency_hz,
            daf_source=d["daf_source"],
            acceleration_source=d["acceleration_source"],
        )
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def governing_of(table: pd.DataFrame, cases: Sequence[Case] = ()) -> dict[str, dict[str, Any]]:
    """Per quantity of :data:`ENVELOPE_QUANTITIES`: the largest value of an envelope table with
    its ``case``, ``train``, ``speed_kmh`` and (when ``cases`` are given) the case's ``levels``
    (first row on ties: the nominal case comes first)."""
    by_name = {c.name: c for c in cases}
    out: dict[str, dict[str, Any]] = {}
    for q in ENVELOPE_QUANTITIES:
        vals = pd.to_numeric(table[q], errors="coerce").to_numpy(dtype=float)
        if not len(vals) or not np.isfinite(vals).any():
            continue
        k = int(np.nanargmax(vals))
        row = table.iloc[k]
        case = by_name.get(str(row["case"]))
        out[q] = {
            "value": float(vals[k]),
            "case": str(row["case"]),
            "train": str(row["train"]),
            "speed_kmh": float(row["speed_kmh"]),
            "levels": dict(case.levels) if case is not None else {},
        }
    return out


def envelope(
    project: Project,
    executor: Executor | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """The design values of every case of ``project`` (see :func:`envelope_table`), with the
    governing case of each quantity in ``DataFrame.attrs["governing"]`` (the mapping of
    :func:`governing_of`, which recomputes it from the table alone). Runs every model of every
    case as :func:`bridgecheck.check` does, without the rules and the time histories."""
    from bridgecheck.analysis import pipeline

    runs = pipeline.run_cases(project, executor, progress, with_rules=False)
    table = envelope_table(runs)
    table.attrs["governing"] = governing_of(table, [r.case for r in runs])
    return table


# ---------------------------------------------------------------------------------- governing
def _rank(r: CheckResult) -> tuple[int, float, float]:
    """Severity of a result: status, then utilisation, then demand (higher governs)."""
    util = -math.inf if r.utilisation is None else float(r.utilisation)
    demand = -math.inf if r.demand is None else float(r.demand)
    return _SEVERITY.get(r.status, 0), util, demand


def _choose(candidates: Sequence[CheckResult], cases: Sequence[Case]) -> tuple[int, str]:
    """(index of the governing case, how it was chosen: ``same``, ``tie``, ``worst`` or
    ``damping``) of one check over the cases (the nominal case first)."""
    if all(c.as_dict() == candidates[0].as_dict() for c in candidates[1:]):
        return 0, "same"
    if candidates[0].quantity == DAMPING_QUANTITY:
        return min(range(len(cases)), key=lambda i: cases[i].damping_ratio), "damping"
    ranks = [_rank(c) for c in candidates]
    best = max(range(len(ranks)), key=lambda i: (ranks[i], -i))
    if all(r == ranks[best] for r in ranks):
        return 0, "tie"
    return best, "worst"


def _governed_note(r: CheckResult, case: Case, how: str, n: int) -> str:
    if how == "same":
        tail = f"the same in all {n} cases of the bounds"
    elif how == "tie":
        tail = f"the same status and utilisation in all {n} cases (nominal case shown)"
    elif how == "damping":
        tail = (
            f"evaluated at the least damping of the {n} cases, ζ = {case.damping_ratio:.4g} "
            f"({case.name})"
        )
    else:
        speed = r.governing.get("speed_kmh")
        at = f" at {float(speed):.6g} km/h" if isinstance(speed, (int, float)) else ""
        tail = f"governed by {case.describe()}{at}"
    return f"{r.note} — {tail}" if r.note else tail[0].upper() + tail[1:]


def _govern_one(
    candidates: Sequence[CheckResult], cases: Sequence[Case]
) -> tuple[CheckResult, Case]:
    i, how = _choose(candidates, cases)
    r, case = candidates[i], cases[i]
    governed = replace(
        r,
        governing={**dict(r.governing), "case": case.name},
        note=_governed_note(r, case, how, len(cases)),
    )
    return governed, case


def govern_results(
    per_case: Sequence[Sequence[CheckResult]], cases: Sequence[Case]
) -> tuple[tuple[CheckResult, ...], tuple[Case, ...]]:
    """The governing result of every check over the cases, its note and ``governing`` naming
    the case, and the governing case of each (aligned with the results). Every case ran the
    same rules in the same order."""
    ids = [[r.rule_id for r in rs] for rs in per_case]
    if any(x != ids[0] for x in ids[1:]):
        raise RuntimeError("the cases of the bounds ran different rules")  # pragma: no cover
    out: list[CheckResult] = []
    which: list[Case] = []
    for k in range(len(ids[0])):
        r, case = _govern_one([rs[k] for rs in per_case], cases)
        out.append(r)
        which.append(case)
    return tuple(out), tuple(which)


# ---------------------------------------------------------------------------------- per train
#: (value column, its companion columns, the column naming its case) of the per-train maxima.
_GOVERNING_GROUPS = (
    ("max_daf", ("speed_at_max_daf_kmh", "daf_source"), "daf_case"),
    ("max_displacement_mm", ("speed_at_max_displacement_kmh",), "displacement_case"),
    (
        "max_acceleration_ms2",
        ("speed_at_max_acceleration_kmh", "acceleration_source"),
        "acceleration_case",
    ),
    (
        "max_body_acceleration_ms2",
        ("speed_at_max_body_acceleration_ms2_kmh",),
        "body_acceleration_case",
    ),
    ("max_wheel_unloading", ("speed_at_max_wheel_unloading_kmh",), "wheel_unloading_case"),
)


def _best_row(runs: Sequence[CaseRun], train: str, col: str) -> tuple[pd.Series, Case] | None:
    best: tuple[float, pd.Series, Case] | None = None
    for r in runs:
        g = r.tables.governing
        if col not in g.columns:
            continue
        sub = g[g["train"] == train]
        if not len(sub) or pd.isna(sub.iloc[0][col]):
            continue
        val = float(sub.iloc[0][col])
        if best is None or val > best[0]:
            best = (val, sub.iloc[0], r.case)
    return None if best is None else (best[1], best[2])


def governing_table(runs: Sequence[CaseRun]) -> pd.DataFrame:
    """Per train: the maxima over every case (the columns of the nominal ``governing`` table)
    and, per quantity, the case it comes from (``daf_case``, ``acceleration_case``, …)."""
    rows = []
    for train in runs[0].tables.governing["train"]:
        row: dict[str, Any] = {"train": train}
        for col, companions, case_col in _GOVERNING_GROUPS:
            best = _best_row(runs, str(train), col)
            if best is None:
                continue
            series, case = best
            row[col] = series[col]
            row.update({c: series[c] for c in companions if c in series.index})
            row[case_col] = case.name
        rows.append(row)
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------- outcome
@dataclass(frozen=True, eq=False)
class BoundsOutcome:
    """What the bounds added to a check (``CheckReport.bounds``).

    Attributes:
        keys: the bounded inputs (project keys: ``mass_kg_per_m``, ``EI_Nm2`` or ``E_Pa``,
            ``damping_ratio``).
        cases: every case run, the nominal one first.
        case_table: one row per case: name, kind, levels and values, f1, acceleration cut-off,
            maxima of the design values and the reason of an interior case.
        envelope: :func:`envelope_table` of the run.
        governing: :func:`governing_of` the envelope (per design quantity).
        sensitivity: per design quantity and bounded input, its maximum with the input at each
            bound, the others nominal (one-at-a-time cases, or the corners with one input).
        resonance: resonance speeds of every case (paper eq. (15)), with ``case``.
        sweeps: every sweep row of every case, with ``case``.
        cross_check: the VBI cross-check tables of every case with ``case``, or None.
        result_cases: the governing case of each of ``CheckReport.results``.
        speed_range_kmh: the checked speeds' range.
        windows_overlap: f1,max/f1,min ≤ v_hi/v_lo (the assumption of :data:`SUFFICIENCY`).
        data_values: standards values the bounds used (ballast defaults).
    """

    keys: tuple[str, ...]
    cases: tuple[Case, ...]
    case_table: pd.DataFrame
    envelope: pd.DataFrame
    governing: Mapping[str, Mapping[str, Any]]
    sensitivity: pd.DataFrame
    resonance: pd.DataFrame
    sweeps: pd.DataFrame
    cross_check: pd.DataFrame | None
    result_cases: tuple[Case, ...] = ()
    speed_range_kmh: tuple[float, float] = (math.nan, math.nan)
    windows_overlap: bool = True
    data_values: tuple[DataValue, ...] = field(default_factory=tuple)

    def governing_case(self, index: int) -> dict[str, str]:
        """The levels of the governing case of ``CheckReport.results[index]``."""
        return dict(self.result_cases[index].levels)


def _with_case(frames: Iterable[tuple[Case, pd.DataFrame | None]]) -> pd.DataFrame | None:
    """The tables of every case stacked, with a ``case`` column (None when no case has one)."""
    parts = [df.assign(case=c.name) for c, df in frames if df is not None]
    return pd.concat(parts, ignore_index=True) if parts else None


def _stacked(frames: Iterable[tuple[Case, pd.DataFrame]]) -> pd.DataFrame:
    out = _with_case(frames)
    return pd.DataFrame() if out is None else out


def _case_row(r: CaseRun) -> dict[str, Any]:
    c = r.case
    d = r.tables.design
    row: dict[str, Any] = {"case": c.name, "kind": c.kind}
    for k in c.values:
        row[k] = c.values[k]
        row[f"{k}_level"] = c.levels[k]
    row.update(
        first_frequency_hz=r.project.bridge.first_frequency_hz,
        acceleration_cutoff_hz=r.setup.acceleration_cutoff_hz,
        **{f"max_{q}" if q == "daf" else q: float(d[q].max()) for q in ENVELOPE_QUANTITIES},
        reason=c.reason,
    )
    return row


def _sensitivity(case_table: pd.DataFrame, cases: Sequence[Case]) -> pd.DataFrame:
    """Per design quantity and bounded input: the case maxima with the input at its lower /
    upper bound and every other input nominal (NaN where that case was not run)."""
    cols = {"daf": "max_daf"} | {q: q for q in ENVELOPE_QUANTITIES[1:]}
    keys = list(cases[0].values)
    by_levels = {tuple(sorted(c.levels.items())): i for i, c in enumerate(cases)}
    rows = []
    for q, col in cols.items():
        nominal = float(case_table[col].iloc[0])
        for k in keys:
            row: dict[str, Any] = {"quantity": q, "input": k, "nominal": nominal}
            for level in (LOWER, UPPER):
                want = tuple(sorted({**dict.fromkeys(keys, NOMINAL), k: level}.items()))
                i = by_levels.get(want)
                if i is None and len(keys) == 1:
                    i = by_levels.get(((k, level),))
                row[level] = float(case_table[col].iloc[i]) if i is not None else math.nan
            rows.append(row)
    return pd.DataFrame(rows, columns=["quantity", "input", "nominal", LOWER, UPPER])


def _windows_overlap(runs: Sequence[CaseRun], range_kmh: tuple[float, float]) -> bool:
    f = [r.project.bridge.first_frequency_hz for r in runs]
    return max(f) / min(f) <= range_kmh[1] / range_kmh[0] * (1 + 1e-12)


def outcome(runs: Sequence[CaseRun], result_cases: tuple[Case, ...] = ()) -> BoundsOutcome:
    """The :class:`BoundsOutcome` of the cases' runs (nominal first)."""
    cases = tuple(r.case for r in runs)
    table = envelope_table(runs)
    case_table = pd.DataFrame([_case_row(r) for r in runs])
    grid = runs[0].plan.grid_kmh
    rng = (float(grid.min()), float(grid.max()))
    b = runs[0].project.bounds
    return BoundsOutcome(
        keys=tuple(cases[0].values),
        cases=cases,
        case_table=case_table,
        envelope=table,
        governing=governing_of(table, cases),
        sensitivity=_sensitivity(case_table, cases),
        resonance=_stacked((r.case, r.tables.resonance) for r in runs),
        sweeps=_stacked((r.case, r.tables.sweeps) for r in runs),
        cross_check=_with_case((r.case, r.tables.cross_check) for r in runs),
        result_cases=result_cases,
        speed_range_kmh=rng,
        windows_overlap=_windows_overlap(runs, rng),
        data_values=b.data_values if b is not None else (),
    )


# ---------------------------------------------------------------------------------- combine
@dataclass(frozen=True, eq=False)
class Combined:
    """The governed parts of a bounded check (assembled into the report by the pipeline).

    Attributes:
        method: the pipeline's own records, governed, plus the bounds record.
        packs: every rule pack's results, governed.
        governing: per train maxima over the cases (:func:`governing_table`).
        outcome: the :class:`BoundsOutcome`.
    """

    method: tuple[CheckResult, ...]
    packs: tuple[CheckResult, ...]
    governing: pd.DataFrame
    outcome: BoundsOutcome


def _clause() -> ClauseRef:
    from bridgecheck.rules.data import builtin_document

    doc = builtin_document("en1991-2")
    return ClauseRef(doc.document, doc.edition, "6.4.6.3", item="6.4.6.3.1–6.4.6.3.3")


def bounds_record(out: BoundsOutcome, confidence: str) -> CheckResult:
    """A record (status PASS, no limit) of the cases run and the governing case of each design
    quantity."""
    words = {"daf": "DAF", "max_displacement_mm": "deflection", "max_acceleration_ms2": "deck acc."}
    gov = "; ".join(
        f"{words[q]}: {g['case']} ({g['train']} at {g['speed_kmh']:.6g} km/h)"
        for q, g in out.governing.items()
    )
    kinds = {k: sum(c.kind == k for c in out.cases) for k in (CORNER, ONE_AT_A_TIME, INTERIOR)}
    counts = ", ".join(f"{n} {k}" for k, n in kinds.items() if n)
    return CheckResult(
        rule_id="bridgecheck:bounds",
        clause=_clause(),
        title="Mass, stiffness and damping bounds: every model run for every case",
        status=Status.PASS,
        pack="bridgecheck",
        confidence=confidence,
        unverified=confidence == "L",
        inputs={
            "bounded_inputs": list(out.keys),
            **{f"case:{c.name}": dict(c.values) for c in out.cases},
        },
        note=f"{len(out.cases)} cases (nominal{', ' + counts if counts else ''}); governing {gov}",
    )


def combine(runs: Sequence[CaseRun]) -> Combined:
    """The governing result of every check over the cases (see :func:`govern_results`), the
    per-train maxima over the cases and the :class:`BoundsOutcome`."""
    cases = [r.case for r in runs]
    rules = [r.rules for r in runs]
    if any(x is None for x in rules):
        raise RuntimeError("combine() needs the rules of every case")  # pragma: no cover
    method, m_cases = govern_results([x.method for x in rules if x is not None], cases)
    packs, p_cases = govern_results([x.packs.results for x in rules if x is not None], cases)
    out = outcome(runs)
    b = runs[0].project.bounds
    record = bounds_record(out, b.confidence if b is not None else "H")
    daf_case = out.governing.get("daf", {}).get("case", NOMINAL_CASE)
    record_case = next((c for c in cases if c.name == daf_case), cases[0])
    record = replace(record, governing={"case": record_case.name})
    result_cases = (*m_cases, record_case, *p_cases)
    return Combined(
        method=(*method, record),
        packs=packs,
        governing=governing_table(runs),
        outcome=replace(out, result_cases=result_cases),
    )
