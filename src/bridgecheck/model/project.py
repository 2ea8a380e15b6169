"""Project files: one TOML file describing the bridge, the trains and the analysis.

Every key is documented in ``docs/project-file.md``; unknown keys are refused with a
"did you mean" hint, and every value is validated with a message naming the field.

Minimal example (the paper's case, ``examples/crh3_32m.toml``)::

    [bridge]
    name = "32 m simply supported box girder"
    span_m = 32.0
    E_Pa = 3.55e10
    I_m4 = 11.092
    first_frequency_hz = 4.898
    damping_ratio = 0.02
    track = "ballasted"

    [[trains]]
    name = "CRH3"
    cars = 8

    [analysis]
    speeds_kmh = { from = 50, to = 500, step = 1 }
    max_line_speed_kmh = 350
    model = "corrected_moving_load"
    cross_check = "vbi"
    standards = ["EN1991-2", "EN1990-A2"]
"""

from __future__ import annotations

import hashlib
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bounds import BridgeBounds, bounds_from_table, corner_bridges
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.model.train_library import get_train
from bridgecheck.rules.data import builtin_value
from bridgecheck.solvers.base import DISCRETISATIONS, SolverSettings
from bridgecheck.units import kmh_to_ms, ms_to_kmh

if TYPE_CHECKING:
    from bridgecheck.irregularity.spec import IrregularitySpec

ANALYSIS_MODELS = ("corrected_moving_load", "moving_load", "moving_mass", "sprung_mass", "vbi")
CROSS_CHECKS = ("none", "vbi")
#: ``bridge.type``: the structural material, used by EN 1991-2 Table 6.6 (damping lower bounds).
BRIDGE_TYPES = ("steel", "composite", "prestressed_concrete", "reinforced_concrete", "filler_beam")
#: The one speed limit [km/h] (:data:`bridgecheck.model.validate.SPEED_LIMIT_KMH`, where its
#: reason is given).
MAX_SPEED_KMH = v.SPEED_LIMIT_KMH
MAX_SPEEDS = 20000
#: Sanity limit of ``solver.free_vibration_s`` [s] (default: 2 periods of f1, well under 1 s).
MAX_FREE_VIBRATION_S = 60.0

_TOP = (
    "project",
    "bridge",
    "trains",
    "analysis",
    "solver",
    "corrected_model",
    "cross_check",
    "report",
    "irregularity",
)
_PROJECT = ("name", "reference", "engineer", "checker", "description")
_BRIDGE = (
    "name",
    "span_m",
    "spans_m",
    "continuity",
    "E_Pa",
    "I_m4",
    "EI_Nm2",
    "mass_kg_per_m",
    "first_frequency_hz",
    "damping_ratio",
    "track",
    "n_modes",
    "type",
    "bounds",
)
_TRAIN = ("name", "cars", "n_forces", "spacing_m", "label")
_ANALYSIS = (
    "speeds_kmh",
    "max_line_speed_kmh",
    "model",
    "cross_check",
    "standards",
    "track_maintenance",
    "national_annex",
)
_SOLVER = (
    "n_modes",
    "acceleration_cutoff_hz",
    "discretisation",
    "element_size_m",
    "fe_load_model",
    "time_step_s",
    "free_vibration_s",
    "output_x_m",
    "convective_terms",
    "serial",
    "workers",
)
_CORRECTED = ("factor_in_band", "factor_elsewhere", "band_low", "band_high", "source")
_CROSS = ("band_low", "band_high", "step_kmh", "on_miss", "orders")
_REPORT = ("template", "title", "language", "figures")
_IRREGULARITY = (
    "profile",
    "spectrum",
    "wavelengths_m",
    "samples",
    "seed",
    "approach_m",
    "check_speeds",
)

#: Standards keys of the default speed range (EN 1991-2 6.4.6.2: from ``min_speed`` up to
#: ``design_speed_factor`` × the maximum line speed).
MIN_SPEED_KEY = "en1991-2/speeds.min_speed"
DESIGN_SPEED_FACTOR_KEY = "en1991-2/speeds.design_speed_factor"
#: Standards keys of the default bands, to check a project that overrides only one end.
CORRECTED_BAND_KEYS = {
    "band_low": "paper/corrected_model.band_low",
    "band_high": "paper/corrected_model.band_high",
}
CROSS_CHECK_BAND_KEYS = {
    "band_low": "paper/cross_check.band_low",
    "band_high": "paper/cross_check.band_high",
}


def _builtin(key: str) -> float:
    """A built-in standards number in SI (see :func:`bridgecheck.rules.data.builtin_value`)."""
    return float(builtin_value(key).si)


def default_speed_range_kmh(max_line_speed_kmh: float) -> tuple[float, float]:
    """(lowest, highest) speed checked when a project gives no ``speeds_kmh`` [km/h]: from the
    EN 1991-2 minimum speed (not above the highest) to design_speed_factor × max line speed."""
    hi = _builtin(DESIGN_SPEED_FACTOR_KEY) * max_line_speed_kmh
    lo = min(float(ms_to_kmh(_builtin(MIN_SPEED_KEY))), hi)
    return lo, hi


@dataclass(frozen=True)
class TrainSpec:
    """How a train was asked for in the project (for reports)."""

    name: str
    cars: int | None = None
    options: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Analysis:
    """The ``[analysis]`` table.

    Attributes:
        speeds: checked speeds [km/h] (tuple; see :attr:`speeds_kmh` for an array).
        max_line_speed_kmh: maximum line speed at the site; EN 1991-2 6.4.6.2 checks up to
            ``en1991-2/speeds.design_speed_factor`` × this speed.
        model: ``corrected_moving_load`` (default), or one of the four raw models.
        cross_check: ``"vbi"`` or ``None``.
        standards: rule packs to apply, e.g. ``("EN1991-2", "EN1990-A2")``.
        track_maintenance: ``"careful"`` (Φ2) or ``"standard"`` (Φ3, the EN default).
        national_annex: optional NA overlay name of the rule packs' data.
    """

    speeds: tuple[float, ...]
    max_line_speed_kmh: float
    model: str = "corrected_moving_load"
    cross_check: str | None = None
    standards: tuple[str, ...] = ("EN1991-2", "EN1990-A2")
    track_maintenance: str = "standard"
    national_annex: str | None = None

    @property
    def speeds_kmh(self) -> NDArray[np.float64]:
        return np.asarray(self.speeds, dtype=float)

    @property
    def speeds_m_s(self) -> NDArray[np.float64]:
        return np.asarray(kmh_to_ms(self.speeds_kmh))


@dataclass(frozen=True)
class Project:
    """A loaded, validated project."""

    name: str
    bridge: Bridge
    trains: tuple[Train, ...]
    train_specs: tuple[TrainSpec, ...]
    analysis: Analysis
    solver: SolverSettings
    corrected_model: Mapping[str, Any] = field(default_factory=dict)
    cross_check: Mapping[str, Any] = field(default_factory=dict)
    report: Mapping[str, Any] = field(default_factory=dict)
    meta: Mapping[str, Any] = field(default_factory=dict)
    workers: int | None = None
    serial: bool = False
    source_path: str | None = None
    input_hash: str = ""
    bridge_type: str | None = None  # ``[bridge] type`` (one of BRIDGE_TYPES) or None
    bounds: BridgeBounds | None = None  # ``[bridge.bounds]`` (EN 1991-2 6.4.6.3) or None
    #: ``[irregularity]``: the rail of the irregular-track VBI (None: not asked for). The
    #: solver settings do not carry it; the pipeline adds a profile where it runs on one
    #: (:func:`bridgecheck.irregularity.run_samples`).
    irregularity: IrregularitySpec | None = None


def load_project(path: str | Path) -> Project:
    """Read and validate a project TOML file."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError("project file", str(p), "an existing .toml file") from None
    except OSError as exc:
        raise InputError("project file", str(p), "a readable file", exc.strerror) from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("project file", str(p), "UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(
            f"project file {p.name}", "(invalid TOML)", "valid TOML", str(exc)
        ) from None
    return project_from_mapping(
        data, base_dir=p.parent, source_path=str(p), input_hash=_hash(raw, data, p.parent)
    )


def project_from_mapping(
    data: Mapping[str, Any],
    base_dir: str | Path = ".",
    source_path: str | None = None,
    input_hash: str | None = None,
) -> Project:
    """Validate a parsed project (e.g. from :func:`tomllib.loads` or built in Python)."""
    v.known_keys("", data, _TOP)
    if "bridge" not in data:
        raise InputError("bridge", None, "a [bridge] table")
    meta = dict(v.table("project", data.get("project", {})))
    v.known_keys("project", meta, _PROJECT)
    bridge = _bridge(v.table("bridge", data["bridge"]))
    btype = data["bridge"].get("type")
    if btype is not None:
        btype = v.string("bridge.type", btype, choices=BRIDGE_TYPES)
    trains, specs = _trains(data.get("trains"), Path(base_dir))
    analysis = _analysis(v.table("analysis", data.get("analysis", {})))
    solver_t = dict(v.table("solver", data.get("solver", {})))
    v.known_keys("solver", solver_t, _SOLVER)
    serial = bool(solver_t.pop("serial", False))
    workers = solver_t.pop("workers", None)
    if workers is not None:
        workers = v.integer("solver.workers", workers, 1, 256)
    solver = _solver(solver_t, bridge)
    _check_time_step(solver, bridge, trains, analysis)
    bounds = _bounds(data["bridge"], bridge, solver, trains, analysis)
    corrected = _corrected_model(data.get("corrected_model", {}))
    cross = _cross_check(data.get("cross_check", {}))
    report = dict(v.table("report", data.get("report", {})))
    v.known_keys("report", report, _REPORT)
    irregularity = _irregularity(
        data.get("irregularity"), Path(base_dir), bridge, trains, analysis, solver
    )
    name = str(meta.get("name", bridge.name))
    return Project(
        name=name,
        bridge=bridge,
        trains=trains,
        train_specs=specs,
        analysis=analysis,
        solver=solver,
        corrected_model=corrected,
        cross_check=cross,
        report=report,
        meta=meta,
        workers=workers,
        serial=serial,
        source_path=source_path,
        bridge_type=btype,
        bounds=bounds,
        input_hash=input_hash or _hash(repr(sorted(data.items())).encode(), data, Path(base_dir)),
        irregularity=irregularity,
    )


def _irregularity(
    raw: Any,
    base: Path,
    bridge: Bridge,
    trains: tuple[Train, ...],
    analysis: Analysis,
    solver: SolverSettings,
) -> IrregularitySpec | None:
    """The ``[irregularity]`` table: ``profile = "file.csv"`` (relative to the project file) or
    ``spectrum = "<preset>"`` with ``wavelengths_m``, ``samples``, ``seed``; ``approach_m``.
    A profile must cover the wheels' path at the highest checked speed."""
    if raw is None:
        return None
    from bridgecheck.irregularity.profile import Profile
    from bridgecheck.irregularity.sampling import MAX_SEED
    from bridgecheck.irregularity.spec import MAX_APPROACH_M, MAX_SAMPLES, IrregularitySpec

    t = dict(v.table("irregularity", raw))
    v.known_keys("irregularity", t, _IRREGULARITY)
    if ("profile" in t) == ("spectrum" in t):
        raise InputError(
            "irregularity",
            "both profile and spectrum" if "profile" in t else "neither profile nor spectrum",
            'either profile = "file.csv" (x_m,elevation_mm) or spectrum = "german-low"',
        )
    kw: dict[str, Any] = {}
    if "wavelengths_m" in t:
        wl = t["wavelengths_m"]
        if not isinstance(wl, list) or len(wl) != 2:
            raise InputError("irregularity.wavelengths_m", wl, "[min, max] wavelengths in m")
        kw["wavelengths_m"] = tuple(
            v.positive(f"irregularity.wavelengths_m[{i}]", x, unit="m") for i, x in enumerate(wl)
        )
    if "approach_m" in t:
        kw["approach_m"] = v.in_range(
            "irregularity.approach_m", t["approach_m"], 0.0, MAX_APPROACH_M, unit="m"
        )
    if "check_speeds" in t:
        kw["check_speeds"] = _irregularity_speeds(t["check_speeds"], analysis)
    if "spectrum" in t:
        kw["spectrum"] = v.string("irregularity.spectrum", t["spectrum"])
        if "samples" in t:
            kw["samples"] = v.integer("irregularity.samples", t["samples"], 1, MAX_SAMPLES)
        if "seed" in t:
            kw["seed"] = v.integer("irregularity.seed", t["seed"], 0, MAX_SEED)
        return IrregularitySpec(**kw)
    for key in ("samples", "seed"):
        if key in t:
            raise InputError(
                f"irregularity.{key}",
                t[key],
                'only with spectrum = "..." (a measured profile is one sample)',
            )
    name = v.string("irregularity.profile", t["profile"])
    path = Path(name) if Path(name).is_absolute() else base / name
    profile = Profile.from_csv(path, field_name="irregularity.profile")
    if "wavelengths_m" in kw:
        profile = Profile(
            profile.x_m,
            profile.elevations_m,
            shortest_wavelength_m=kw["wavelengths_m"][0],
            label=profile.label,
            field_name="irregularity.profile",
            info=profile.info,
        )
    spec = IrregularitySpec(profile=profile, origin=name, **kw)
    _check_profile_cover(spec, bridge, trains, analysis, solver)
    return spec


def _irregularity_speeds(raw: Any, analysis: Analysis) -> str | tuple[float, ...]:
    """``[irregularity] check_speeds``: ``"cross_check"``, ``"resonances"`` or a list of speeds in
    km/h inside the checked range."""
    from bridgecheck.irregularity.spec import SPEED_CHOICES

    if isinstance(raw, str):
        return v.string("irregularity.check_speeds", raw, choices=SPEED_CHOICES)
    if not isinstance(raw, list) or not raw:
        raise InputError(
            "irregularity.check_speeds",
            raw,
            " or ".join(f'"{c}"' for c in SPEED_CHOICES) + " or a list of speeds in km/h",
        )
    lo, hi = float(np.min(analysis.speeds_kmh)), float(np.max(analysis.speeds_kmh))
    return tuple(
        v.in_range(f"irregularity.check_speeds[{i}]", s, lo, hi, unit="km/h")
        for i, s in enumerate(raw)
    )


def _check_profile_cover(
    spec: IrregularitySpec,
    bridge: Bridge,
    trains: tuple[Train, ...],
    analysis: Analysis,
    solver: SolverSettings,
) -> None:
    """InputError naming ``irregularity.profile`` unless the profile covers the path of every
    train of 10-DOF cars at the highest checked speed."""
    from bridgecheck.irregularity.statistics import path_range

    v_max = float(np.max(analysis.speeds_m_s))
    for train in trains:
        if train.has_vehicle_data:
            x_from, x_to = path_range(bridge, train, [v_max], spec, solver)
            spec.profile_for(0, x_from, x_to)


def _ordered_band(section: str, table: Mapping[str, Any], defaults: Mapping[str, str]) -> None:
    """band_low < band_high, each end defaulting to its built-in standards value."""
    low = table.get("band_low", _builtin(defaults["band_low"]))
    high = table.get("band_high", _builtin(defaults["band_high"]))
    if low >= high:
        raise InputError(f"{section}.band_high", high, f"greater than band_low = {low}")


def _corrected_model(raw: Any) -> dict[str, Any]:
    """The ``[corrected_model]`` overrides: factors in [1, 2], an ordered band."""
    corrected = dict(v.table("corrected_model", raw))
    v.known_keys("corrected_model", corrected, _CORRECTED)
    for key in ("factor_in_band", "factor_elsewhere"):
        if key in corrected:
            corrected[key] = v.in_range(f"corrected_model.{key}", corrected[key], 1.0, 2.0)
    for key in ("band_low", "band_high"):
        if key in corrected:
            corrected[key] = v.in_range(f"corrected_model.{key}", corrected[key], 0.1, 3.0)
    _ordered_band("corrected_model", corrected, CORRECTED_BAND_KEYS)
    return corrected


def _cross_check(raw: Any) -> dict[str, Any]:
    """The ``[cross_check]`` overrides: an ordered band, step, status policy and orders."""
    cross = dict(v.table("cross_check", raw))
    v.known_keys("cross_check", cross, _CROSS)
    for key in ("band_low", "band_high"):
        if key in cross:
            cross[key] = v.in_range(f"cross_check.{key}", cross[key], 0.1, 3.0)
    _ordered_band("cross_check", cross, CROSS_CHECK_BAND_KEYS)
    if "step_kmh" in cross:
        cross["step_kmh"] = v.positive(
            "cross_check.step_kmh", cross["step_kmh"], unit="km/h", maximum=100.0
        )
    if "on_miss" in cross:
        cross["on_miss"] = v.string(
            "cross_check.on_miss", cross["on_miss"], choices=("warn", "fail")
        )
    if "orders" in cross:
        cross["orders"] = v.integer("cross_check.orders", cross["orders"], 1, 10)
    return cross


def _bridge(t: Mapping[str, Any]) -> Bridge:
    """``[bridge]``: one span (``span_m``) or several (``spans_m = [40, 56, 40]``, with
    ``continuity = "continuous"`` or ``"simple"``); ``EI_Nm2``, ``E_Pa``, ``I_m4`` and
    ``mass_kg_per_m`` one value or a list of one per span."""
    v.known_keys("bridge", t, _BRIDGE)
    if "span_m" not in t and "spans_m" not in t:
        raise InputError(
            "bridge.span_m", None, "a number > 0 (metres), or spans_m = [...] for several spans"
        )
    if "spans_m" in t and not isinstance(t["spans_m"], list):
        raise InputError("bridge.spans_m", t["spans_m"], "a list of span lengths in metres")
    for key in ("E_Pa", "I_m4", "EI_Nm2", "mass_kg_per_m"):
        if isinstance(t.get(key), list) and "spans_m" not in t:
            raise InputError(
                f"bridge.{key}", t[key], "one number for one span (a list needs spans_m)"
            )
    kw: dict[str, Any] = {
        k: t[k]
        for k in (
            "span_m",
            "spans_m",
            "E_Pa",
            "I_m4",
            "EI_Nm2",
            "mass_kg_per_m",
            "first_frequency_hz",
        )
        if k in t
    }
    if "continuity" in t:
        kw["continuity"] = v.string(
            "bridge.continuity", t["continuity"], choices=("continuous", "simple")
        )
    kw["damping_ratio"] = t.get("damping_ratio", 0.02)
    if "damping_ratio" in t:
        v.number("bridge.damping_ratio", t["damping_ratio"])
    kw["track"] = v.string(
        "bridge.track", t.get("track", "ballasted"), choices=("ballasted", "ballastless")
    )
    kw["n_modes"] = v.integer("bridge.n_modes", t.get("n_modes", 10), 1, 200)
    kw["name"] = str(t.get("name", "bridge"))
    return Bridge.from_parameters(**kw)


def _bounds(
    t: Mapping[str, Any],
    bridge: Bridge,
    solver: SolverSettings,
    trains: tuple[Train, ...],
    analysis: Analysis,
) -> BridgeBounds | None:
    """``[bridge.bounds]`` (see :mod:`bridgecheck.model.bounds`), with the time-step rule applied
    to the stiffest, lightest bound combination (its modes are the fastest)."""
    if "bounds" not in t:
        return None
    bounds = bounds_from_table(t["bounds"], t, bridge)
    _check_time_step(solver, corner_bridges(bounds, bridge)[1], trains, analysis)
    return bounds


def _trains(raw: Any, base: Path) -> tuple[tuple[Train, ...], tuple[TrainSpec, ...]]:
    if raw is None:
        raise InputError(
            "trains", None, "at least one [[trains]] table (name = library train or file)"
        )
    if not isinstance(raw, list) or not raw:
        raise InputError("trains", raw, "a non-empty array of [[trains]] tables")
    trains, specs = [], []
    for i, t in enumerate(raw):
        t = v.table(f"trains[{i}]", t)
        v.known_keys(f"trains[{i}]", t, _TRAIN)
        if "name" not in t:
            raise InputError(f"trains[{i}].name", None, "a library train name or a train file path")
        name = v.string(f"trains[{i}].name", t["name"])
        cars = v.integer(f"trains[{i}].cars", t["cars"], 1, 40) if "cars" in t else None
        opts = {k: t[k] for k in ("n_forces", "spacing_m") if k in t}
        key = name
        if Path(name).suffix.lower() in (".toml", ".csv"):
            key = str((base / name) if not Path(name).is_absolute() else Path(name))
        try:
            train = get_train(key, cars=cars, **opts)
        except InputError as exc:
            raise InputError(
                f"trains[{i}].{exc.field.split('.')[-1]}", exc.value, exc.allowed, exc.hint
            ) from None
        if "label" in t:
            from dataclasses import replace

            train = replace(train, name=v.string(f"trains[{i}].label", t["label"]))
        trains.append(train)
        specs.append(TrainSpec(name=name, cars=cars, options=opts))
    names = [tr.name for tr in trains]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise InputError(
            "trains", sorted(dup)[0], "each train once (use label = ... to tell copies apart)"
        )
    return tuple(trains), tuple(specs)


def _analysis(t: Mapping[str, Any]) -> Analysis:
    v.known_keys("analysis", t, _ANALYSIS)
    factor = _builtin(DESIGN_SPEED_FACTOR_KEY)
    if "max_line_speed_kmh" not in t:
        raise InputError(
            "analysis.max_line_speed_kmh",
            None,
            f"the maximum line speed at the site in km/h (checks go to {factor:g}×)",
        )
    vmax = v.positive(
        "analysis.max_line_speed_kmh",
        t["max_line_speed_kmh"],
        unit="km/h",
        maximum=MAX_SPEED_KMH / factor,
        hint_max=f"checks go to {factor:g}× it, at most {MAX_SPEED_KMH:g} km/h; "
        "is the speed in m/s or m/h?",
    )
    speeds = _speeds(t["speeds_kmh"]) if "speeds_kmh" in t else _default_speeds(vmax)
    model = v.string(
        "analysis.model", t.get("model", "corrected_moving_load"), choices=ANALYSIS_MODELS
    )
    cross = t.get("cross_check", "none")
    cross = v.string("analysis.cross_check", cross, choices=CROSS_CHECKS)
    std = t.get("standards", ["EN1991-2", "EN1990-A2"])
    if not isinstance(std, list) or not std or not all(isinstance(s, str) and s for s in std):
        raise InputError(
            "analysis.standards",
            std,
            "a non-empty list of rule pack names, "
            'e.g. ["EN1991-2", "EN1990-A2", "UIC776-2", "TB10621"]',
        )
    maint = v.string(
        "analysis.track_maintenance",
        t.get("track_maintenance", "standard"),
        choices=("careful", "standard"),
    )
    na = t.get("national_annex")
    if na is not None:
        na = v.string("analysis.national_annex", na)
    return Analysis(
        speeds=speeds,
        max_line_speed_kmh=vmax,
        model=model,
        cross_check=None if cross == "none" else cross,
        standards=tuple(std),
        track_maintenance=maint,
        national_annex=na,
    )


def _default_speeds(max_line_speed_kmh: float) -> tuple[float, ...]:
    """Every 1 km/h over :func:`default_speed_range_kmh`, both ends included."""
    lo, hi = default_speed_range_kmh(max_line_speed_kmh)
    speeds = tuple(float(x) for x in np.round(np.arange(lo, hi + 1e-9, 1.0), 9))
    if speeds[-1] < hi - 1e-9:
        speeds = speeds + (hi,)
    return speeds


def _speeds(raw: Any) -> tuple[float, ...]:
    f = "analysis.speeds_kmh"
    if isinstance(raw, Mapping):
        v.known_keys(f, raw, ("from", "to", "step"))
        for k in ("from", "to", "step"):
            if k not in raw:
                raise InputError(
                    f"{f}.{k}", None, "a number in km/h ({ from = 50, to = 500, step = 1 })"
                )
        lo = v.speed_kmh(f"{f}.from", raw["from"])
        hi = v.speed_kmh(f"{f}.to", raw["to"], hint="is the speed in m/s or m/h?")
        step = v.positive(f"{f}.step", raw["step"], unit="km/h", maximum=MAX_SPEED_KMH)
        if hi < lo:
            raise InputError(f"{f}.to", raw["to"], f"at least from = {lo:g} km/h")
        n = int(np.floor((hi - lo) / step + 1e-9)) + 1
        if n > MAX_SPEEDS:
            raise InputError(
                f"{f}.step",
                raw["step"],
                f"a step giving at most {MAX_SPEEDS} speeds (this gives {n})",
            )
        out = lo + step * np.arange(n)
        return tuple(float(x) for x in np.round(out, 9))
    if isinstance(raw, list):
        if not raw:
            raise InputError(f, raw, "a non-empty list of speeds or { from, to, step }")
        vals = [v.speed_kmh(f"{f}[{i}]", x) for i, x in enumerate(raw)]
        if len(vals) > MAX_SPEEDS:
            raise InputError(f, f"{len(vals)} speeds", f"at most {MAX_SPEEDS}")
        return tuple(sorted(set(vals)))
    raise InputError(f, raw, "{ from = ..., to = ..., step = ... } or a list of speeds in km/h")


def _solver(t: Mapping[str, Any], bridge: Bridge) -> SolverSettings:
    kw: dict[str, Any] = {}
    if "n_modes" in t:
        kw["n_modes"] = v.integer("solver.n_modes", t["n_modes"], 1, 200)
    if "acceleration_cutoff_hz" in t:
        kw["acceleration_cutoff_hz"] = v.positive(
            "solver.acceleration_cutoff_hz", t["acceleration_cutoff_hz"], unit="Hz", maximum=1000.0
        )
    if "discretisation" in t:
        kw["discretisation"] = v.string(
            "solver.discretisation", t["discretisation"], choices=DISCRETISATIONS
        )
    if "element_size_m" in t:
        es = v.positive(
            "solver.element_size_m",
            t["element_size_m"],
            unit="m",
            maximum=min(bridge.spans) / 4,
            hint_max="at least 4 elements over the (shortest) span; the paper uses 1 m",
        )
        kw["element_size_m"] = es
    if "time_step_s" in t:
        kw["time_step_s"] = v.positive(
            "solver.time_step_s", t["time_step_s"], unit="s", maximum=0.05
        )
    if "free_vibration_s" in t:
        kw["free_vibration_s"] = v.in_range(
            "solver.free_vibration_s", t["free_vibration_s"], 0.0, MAX_FREE_VIBRATION_S, unit="s"
        )
    if "output_x_m" in t:
        xs = t["output_x_m"]
        if not isinstance(xs, list):
            raise InputError("solver.output_x_m", xs, "a list of positions along the deck (m)")
        kw["output_x_m"] = tuple(
            v.in_range(f"solver.output_x_m[{i}]", x, 0.0, bridge.length_m, unit="m")
            for i, x in enumerate(xs)
        )
    if "fe_load_model" in t:
        kw["fe_load_model"] = v.string(
            "solver.fe_load_model", t["fe_load_model"], choices=("consistent", "nodal")
        )
    if "convective_terms" in t:
        if not isinstance(t["convective_terms"], bool):
            raise InputError("solver.convective_terms", t["convective_terms"], "true or false")
        kw["convective_terms"] = t["convective_terms"]
    return SolverSettings(**kw)


def _check_time_step(
    st: SolverSettings, bridge: Bridge, trains: tuple[Train, ...], analysis: Analysis
) -> None:
    """Refuse a ``solver.time_step_s`` giving fewer than 10 steps per period of the fastest
    phenomenon: the highest mode kept for deck acceleration (f_n = n²·f1 for modes up to the
    cut-off and ``n_modes``) and the axle passing frequency v_max/d_min of every train.
    (Vehicle frequencies, a few Hz for rail cars, are checked by the solvers themselves.)"""
    if st.time_step_s is None:
        return
    from bridgecheck.solvers.newmark import MIN_STEPS_PER_PERIOD, fastest_frequency_hz

    n_used = (bridge.n_modes if st.n_modes is None else st.n_modes) * bridge.n_spans
    cutoff = (
        bridge.acceleration_cutoff_hz()
        if st.acceleration_cutoff_hz is None
        else st.acceleration_cutoff_hz
    )
    n_acc = min(n_used, bridge.modes_below(cutoff))
    f_acc = float(bridge.frequency_hz(n_acc))
    v_max = float(kmh_to_ms(max(analysis.speeds)))
    worst = max(
        (fastest_frequency_hz(f_acc, [v_max], t.positions_m) for t in trains), key=lambda c: c[0]
    )
    f_fast, what = worst
    limit = 1.0 / (MIN_STEPS_PER_PERIOD * f_fast)
    if st.time_step_s > limit * (1 + 1e-9):
        raise InputError(
            "solver.time_step_s",
            st.time_step_s,
            f"at most {limit:.4g} s ({MIN_STEPS_PER_PERIOD} steps per period of the "
            f"{what}, {f_fast:.4g} Hz)",
            "leave time_step_s unset for the automatic step",
        )


def _hash(raw: bytes, data: Mapping[str, Any], base: Path) -> str:
    """SHA-256 of the project file and of every train and profile file it references (shown on
    the cover)."""
    h = hashlib.sha256(raw)
    irr = data.get("irregularity")
    if isinstance(irr, Mapping) and isinstance(irr.get("profile"), str):
        fp = base / irr["profile"]
        if fp.is_file():
            h.update(fp.read_bytes())
    for t in data.get("trains", []) or []:
        if isinstance(t, Mapping):
            name = str(t.get("name", ""))
            if Path(name).suffix.lower() in (".toml", ".csv"):
                fp = base / name
                if fp.is_file():
                    h.update(fp.read_bytes())
    return h.hexdigest()
