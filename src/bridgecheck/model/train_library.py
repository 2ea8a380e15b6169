"""The train library: HSLM-A/B, the paper's CRH3 and real trains, all read from data files.

Library data live in ``standards/trains/`` (``hslm.toml``, ``crh3_paper.toml``, ``real/*.toml``).
Users add their own trains as TOML (same schema) or CSV files (columns ``position_m,load_kn``).

Train file schema (version 1)::

    schema = 1
    [train]        name, kind, description, source, confidence (H/M/L), characteristic_length_m,
                   max_speed_kmh, default_cars, notes
    [axles]        positions_m = [...], loads_kn = [...] | number        (an axle list), or
    [vehicles.X]   length_m, bogie_spacing_m, wheelbase_m, front_overhang_m, body_mass_kg,
                   body_pitch_inertia_kgm2, bogie_mass_kg, bogie_pitch_inertia_kgm2,
                   wheelset_mass_kg, primary_{stiffness,damping}_per_side_*,
                   secondary_{stiffness,damping}_per_side_*
    [formation]    cars = ["X", ...]  or  repeat = "X" (number of cars: ``cars=`` or default_cars)
    [reference]    values from the source, checked by the tests (ignored by the loader)
"""

from __future__ import annotations

import csv
import io
import tomllib
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.model import validate as v
from bridgecheck.model.train import Train, Vehicle
from bridgecheck.runtime.resources import standards_dir
from bridgecheck.units import kn_to_n

SCHEMA_VERSION = 1

_TRAIN_KEYS = (
    "name",
    "kind",
    "description",
    "source",
    "confidence",
    "characteristic_length_m",
    "max_speed_kmh",
    "default_cars",
    "notes",
)
_VEHICLE_KEYS = {
    "length_m": "length_m",
    "bogie_spacing_m": "bogie_spacing_m",
    "wheelbase_m": "wheelbase_m",
    "front_overhang_m": "front_overhang_m",
    "body_mass_kg": "body_mass_kg",
    "body_pitch_inertia_kgm2": "body_pitch_inertia_kgm2",
    "bogie_mass_kg": "bogie_mass_kg",
    "bogie_pitch_inertia_kgm2": "bogie_pitch_inertia_kgm2",
    "wheelset_mass_kg": "wheelset_mass_kg",
    "primary_stiffness_per_side_n_per_m": "primary_stiffness_n_per_m",
    "primary_damping_per_side_ns_per_m": "primary_damping_ns_per_m",
    "secondary_stiffness_per_side_n_per_m": "secondary_stiffness_n_per_m",
    "secondary_damping_per_side_ns_per_m": "secondary_damping_ns_per_m",
}
_PER_SIDE = {k for k in _VEHICLE_KEYS if "per_side" in k}
_OPTIONAL_VEHICLE = {"front_overhang_m"}


# ---------------------------------------------------------------------------- HSLM
@lru_cache(maxsize=1)
def _hslm_data() -> dict[str, Any]:
    return _read_toml(standards_dir() / "trains" / "hslm.toml")


def hslm_a_names() -> tuple[str, ...]:
    """Names of the HSLM-A trains of ``standards/trains/hslm.toml`` (HSLM-A1 … A10), in order."""
    return tuple(str(r["name"]) for r in _hslm_data()["hslm_a"]["train"])


def __getattr__(name: str) -> Any:
    """``HSLM_A_NAMES``: the HSLM-A names, read from the data file when first asked for."""
    if name == "HSLM_A_NAMES":
        return hslm_a_names()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def clear_caches() -> None:
    """Forget the parsed library files (after ``standards/`` moved or changed; tests)."""
    _hslm_data.cache_clear()
    _library_files.cache_clear()


def hslm_a_gaps(
    coaches: int,
    coach_length_m: float,
    bogie_axle_spacing_m: float,
    power_car_gaps_m: Sequence[float] | None = None,
    power_to_coach_gap_m: float | None = None,
) -> list[float]:
    """Gaps between consecutive axles of HSLM-A, from the front [EN1991-2] Figure 6.13.

    Power car (``power_car_gaps_m``), the gap g to the end coach (``power_to_coach_gap_m``), the
    end coach (d, D − 1.5·d − g/2), N intermediate coaches on shared bogies ([d, D − d] × N), the
    closing bogie d and the mirror image: 2N + 14 axles. The power-car gaps and g default to the
    values of ``standards/trains/hslm.toml``.
    """
    layout = _hslm_data()["hslm_a"]
    pc = [
        float(x)
        for x in (layout["power_car_gaps_m"] if power_car_gaps_m is None else power_car_gaps_m)
    ]
    g = float(
        layout["power_to_coach_gap_m"] if power_to_coach_gap_m is None else power_to_coach_gap_m
    )
    N, D, d = coaches, coach_length_m, bogie_axle_spacing_m
    end = D - 1.5 * d - g / 2.0
    return pc + [g, d, end] + [d, D - d] * N + [d, end, d, g] + pc[::-1]


def hslm_a(name: str) -> Train:
    """HSLM-A1 … A10 ([EN1991-2] Table 6.3) with the exact axle layout of :func:`hslm_a_gaps`."""
    data = _hslm_data()
    rows = {r["name"].upper(): r for r in data["hslm_a"]["train"]}
    row = rows.get(name.upper())
    if row is None:
        raise InputError(
            "train.name",
            name,
            "one of " + ", ".join(hslm_a_names()),
            v.did_you_mean(name.upper(), rows),
        )
    gaps = hslm_a_gaps(
        int(row["coaches"]), float(row["coach_length_m"]), float(row["bogie_axle_spacing_m"])
    )
    pos = np.concatenate([[0.0], np.cumsum(gaps)])
    clause = data["hslm_a"]["clause"]
    return Train.from_axles(
        row["name"],
        pos,
        kn_to_n(float(row["axle_load_kn"])),
        characteristic_length_m=float(row["coach_length_m"]),
        kind="hslm-a",
        source=f"{clause} ({data['document']['source']})",
        confidence=data["document"]["confidence"],
        notes=(
            f"N = {row['coaches']} coaches, D = {row['coach_length_m']} m, "
            f"d = {row['bogie_axle_spacing_m']} m, P = {row['axle_load_kn']} kN; "
            "static characteristic loads for dynamic analysis only (never multiplied by Φ)"
        ),
        meta={
            "coaches": int(row["coaches"]),
            "coach_length_m": float(row["coach_length_m"]),
            "bogie_axle_spacing_m": float(row["bogie_axle_spacing_m"]),
        },
    )


def hslm_b(n_forces: int, spacing_m: float) -> Train:
    """HSLM-B: ``n_forces`` point forces of 170 kN at uniform spacing ``spacing_m``.

    N and d are functions of the span given only graphically in EN 1991-2 Figure 6.14; read them
    from the figure — bridgecheck does not store it.
    """
    n = v.integer("hslm_b.n_forces", n_forces, 1, 100)
    d = v.positive("hslm_b.spacing_m", spacing_m, unit="m", maximum=10.0)
    data = _hslm_data()
    info = data["hslm_b"]
    return Train.from_axles(
        f"HSLM-B (N={n}, d={d:g} m)",
        np.arange(n) * d,
        kn_to_n(float(info["axle_load_kn"])),
        characteristic_length_m=d,
        kind="hslm-b",
        source=f"{info['clause']} ({data['document']['source']})",
        confidence=str(info.get("confidence", data["document"]["confidence"])),
        notes=f"N and d: {info['n_and_d_source']}",
    )


# ---------------------------------------------------------------------------- files
def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError("train file", str(path), "an existing .toml or .csv file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"train file {path}", "(invalid TOML)", "valid TOML", str(exc)) from None
    except OSError as exc:
        raise InputError("train file", str(path), "a readable file", exc.strerror) from None


def load_train_file(path: str | Path, cars: int | None = None) -> Train:
    """Load a user or library train from a ``.toml`` or ``.csv`` file (validated)."""
    p = Path(path)
    if p.suffix.lower() == ".csv":
        if cars is not None:
            raise InputError("trains.cars", cars, "no 'cars' for an axle-list CSV train")
        return _train_from_csv(p)
    if p.suffix.lower() != ".toml":
        raise InputError("train file", str(p), "a file ending in .toml or .csv")
    return train_from_mapping(_read_toml(p), origin=str(p), cars=cars)


def train_from_mapping(
    data: Mapping[str, Any], origin: str = "train file", cars: int | None = None
) -> Train:
    """Build a train from the parsed TOML schema (see module docstring)."""
    v.known_keys("", data, ("schema", "train", "axles", "vehicles", "formation", "reference"))
    schema = data.get("schema", SCHEMA_VERSION)
    if schema != SCHEMA_VERSION:
        raise InputError(f"{origin}: schema", schema, f"{SCHEMA_VERSION}")
    head = v.table(f"{origin}: [train]", data.get("train", {}))
    v.known_keys("train", head, _TRAIN_KEYS)
    name = v.string("train.name", head.get("name", Path(origin).stem))
    common = _train_metadata(head, origin)
    has_axles = "axles" in data
    has_veh = "vehicles" in data or "formation" in data
    if has_axles == has_veh:
        raise InputError(
            f"{origin}",
            "(train definition)",
            "exactly one of an [axles] table or [vehicles] + [formation] tables",
        )
    if has_axles:
        if cars is not None:
            raise InputError("trains.cars", cars, "no 'cars' for a train given as an axle list")
        pos, loads_kn = _axle_list(v.table("axles", data["axles"]))
        return Train.from_axles(name, pos, np.asarray(loads_kn) * kn_to_n(1.0), **common)
    vehicles = v.table("vehicles", data.get("vehicles", {}))
    if not vehicles:
        raise InputError("vehicles", "{}", "at least one [vehicles.NAME] table")
    types = {k: _vehicle(k, v.table(f"vehicles.{k}", t)) for k, t in vehicles.items()}
    form = v.table("formation", data.get("formation", {}))
    return Train.from_vehicles(name, _formation(form, types, head, cars), **common)


def _train_metadata(head: Mapping[str, Any], origin: str) -> dict[str, Any]:
    """The ``[train]`` keys every Train carries: kind, source, confidence, notes and the
    optional characteristic length and maximum speed."""
    common: dict[str, Any] = {
        "kind": head.get("kind", "user"),
        "source": str(head.get("source", origin)),
        "confidence": head.get("confidence", "M"),
        "notes": str(head.get("notes", "")).strip(),
    }
    if "characteristic_length_m" in head:
        common["characteristic_length_m"] = v.positive(
            "train.characteristic_length_m", head["characteristic_length_m"], unit="m"
        )
    if "max_speed_kmh" in head:
        common["max_speed_kmh"] = v.positive(
            "train.max_speed_kmh", head["max_speed_kmh"], unit="km/h", maximum=1000.0
        )
    if common["confidence"] not in ("H", "M", "L"):
        raise InputError("train.confidence", common["confidence"], "one of H, M, L")
    return common


def _axle_list(ax: Mapping[str, Any]) -> tuple[list[float], list[float]]:
    """``[axles]``: positions behind the first axle [m], one load per axle (or one for all) [kN]."""
    v.known_keys("axles", ax, ("positions_m", "loads_kn"))
    pos = _number_list("axles.positions_m", ax.get("positions_m"))
    loads_raw = ax.get("loads_kn")
    if isinstance(loads_raw, (int, float)) and not isinstance(loads_raw, bool):
        loads = [float(loads_raw)] * len(pos)
    else:
        loads = _number_list("axles.loads_kn", loads_raw)
    if len(loads) != len(pos):
        raise InputError(
            "axles.loads_kn",
            f"{len(loads)} values",
            f"one load per axle ({len(pos)} positions) or a single number",
        )
    for j, w in enumerate(loads):
        v.positive(
            f"axles.loads_kn[{j}]",
            w,
            unit="kN",
            maximum=1000.0,
            hint_max="is the load in N instead of kN?",
        )
    _check_order("axles.positions_m", pos)
    return pos, loads


def _formation(
    form: Mapping[str, Any],
    types: Mapping[str, Vehicle],
    head: Mapping[str, Any],
    cars: int | None,
) -> list[Vehicle]:
    """``[formation]``: either ``repeat = "TYPE"`` (``cars`` times, or the file's default) or an
    explicit ``cars = [...]`` list of vehicle type names."""
    v.known_keys("formation", form, ("cars", "repeat"))
    if ("cars" in form) == ("repeat" in form):
        raise InputError("formation", dict(form), 'exactly one of cars = [...] or repeat = "TYPE"')
    if "repeat" in form:
        t = v.string("formation.repeat", form["repeat"], choices=list(types))
        n = cars if cars is not None else head.get("default_cars", 1)
        n = v.integer("trains.cars", n, 1, 40)
        return [types[t]] * n
    if cars is not None:
        raise InputError(
            "trains.cars", cars, "no 'cars' for a train whose formation lists its cars"
        )
    names = form["cars"]
    if not isinstance(names, list) or not names:
        raise InputError("formation.cars", names, "a non-empty list of vehicle type names")
    return [
        types[v.string(f"formation.cars[{i}]", c, choices=list(types))] for i, c in enumerate(names)
    ]


def _vehicle(type_name: str, t: Mapping[str, Any]) -> Vehicle:
    v.known_keys(f"vehicles.{type_name}", t, list(_VEHICLE_KEYS))
    kw: dict[str, Any] = {"name": type_name}
    for key, attr in _VEHICLE_KEYS.items():
        if key not in t:
            if key in _OPTIONAL_VEHICLE:
                continue
            raise InputError(f"vehicles.{type_name}.{key}", None, "a number (required)")
        val = v.number(f"vehicles.{type_name}.{key}", t[key])
        kw[attr] = 2.0 * val if key in _PER_SIDE else val
    return Vehicle(**kw)


def _number_list(field: str, value: Any) -> list[float]:
    if not isinstance(value, list) or not value:
        raise InputError(field, value, "a non-empty list of numbers")
    return [v.number(f"{field}[{i}]", x) for i, x in enumerate(value)]


def _check_order(field: str, pos: list[float]) -> None:
    for j in range(1, len(pos)):
        if not pos[j] > pos[j - 1]:
            raise InputError(
                f"{field}[{j}]",
                pos[j],
                f"greater than the previous position {pos[j - 1]:g} m "
                "(axles in order from the front, no two at one place)",
            )


def _train_from_csv(p: Path) -> Train:
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("train file", str(p), "an existing .toml or .csv file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("train file", str(p), "a readable UTF-8 text file", str(exc)) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(io.StringIO("\n".join(lines)))
    cols = [c.strip() for c in (reader.fieldnames or [])]
    for need in ("position_m", "load_kn"):
        if need not in cols:
            raise InputError(
                f"{p.name}: columns",
                ",".join(cols) or "(none)",
                "a header with position_m and load_kn (optional axle)",
                v.did_you_mean(need, cols),
            )
    pos: list[float] = []
    loads: list[float] = []
    for i, row in enumerate(reader, start=2):
        row = {(k or "").strip(): (x or "").strip() for k, x in row.items()}
        for key, dest in (("position_m", pos), ("load_kn", loads)):
            try:
                dest.append(float(row[key]))
            except ValueError:
                raise InputError(f"{p.name}: row {i} {key}", row[key], "a number") from None
    if not pos:
        raise InputError(f"{p.name}", "(no rows)", "at least one axle row")
    for j, (x, w) in enumerate(zip(pos, loads, strict=True)):
        v.number(f"{p.name}: axle {j} position_m", x)
        v.positive(f"{p.name}: axle {j} load_kn", w, unit="kN", maximum=1000.0)
    _check_order(f"{p.name}: position_m", pos)
    return Train.from_axles(
        p.stem, pos, np.asarray(loads) * kn_to_n(1.0), kind="user", source=str(p), confidence="M"
    )


# ---------------------------------------------------------------------------- library
@lru_cache(maxsize=1)
def _library_files() -> dict[str, Path]:
    root = standards_dir() / "trains"
    out: dict[str, Path] = {}
    for f in [root / "crh3_paper.toml", *sorted((root / "real").glob("*.toml"))]:
        if not f.exists():
            continue
        data = _read_toml(f)
        try:
            name = data["train"]["name"]
        except (KeyError, TypeError):
            raise StandardDataError(f"{f}: missing [train].name") from None
        if name.upper() in {k.upper() for k in out}:
            raise StandardDataError(f"{f}: train name {name!r} is used twice in the library")
        out[name] = f
    return out


def list_trains() -> list[str]:
    """Names of every library train."""
    return [*hslm_a_names(), "HSLM-B", *_library_files()]


def get_train(name: str, cars: int | None = None, **kw: Any) -> Train:
    """A library train by name (case-insensitive), or a train file by path.

    ``cars`` sets the number of cars of trains formed by repeating one car (e.g. CRH3).
    ``HSLM-B`` needs ``n_forces`` and ``spacing_m``.
    """
    if not isinstance(name, str) or not name.strip():
        raise InputError("trains.name", name, "a library train name or a path to a .toml/.csv file")
    key = name.strip()
    if key.upper() in {n.upper() for n in hslm_a_names()}:
        if cars is not None:
            raise InputError("trains.cars", cars, f"no 'cars' for {key} (fixed composition)")
        return hslm_a(key)
    if key.upper() == "HSLM-B":
        if "n_forces" not in kw or "spacing_m" not in kw:
            raise InputError(
                "trains.HSLM-B",
                "(N, d missing)",
                "n_forces and spacing_m read from EN 1991-2 Figure 6.14",
            )
        return hslm_b(kw["n_forces"], kw["spacing_m"])
    files = _library_files()
    for lib_name, f in files.items():
        if lib_name.upper() == key.upper():
            return load_train_file(f, cars=cars)
    p = Path(key)
    if p.suffix.lower() in (".toml", ".csv"):
        return load_train_file(p, cars=cars)
    raise InputError(
        "trains.name",
        name,
        "a library train (" + ", ".join(list_trains()) + ") or a .toml/.csv file path",
        v.did_you_mean(key, list_trains()),
    )
