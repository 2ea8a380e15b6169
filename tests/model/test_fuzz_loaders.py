"""Fuzzing: any input either loads or raises a BridgecheckError — never another exception."""

import contextlib
import copy
import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bridgecheck.errors import BridgecheckError
from bridgecheck.model.project import project_from_mapping
from bridgecheck.model.train_library import load_train_file, train_from_mapping

BASE = {
    "bridge": {
        "name": "b",
        "span_m": 32.0,
        "E_Pa": 3.55e10,
        "I_m4": 11.092,
        "first_frequency_hz": 4.898,
        "damping_ratio": 0.02,
        "track": "ballasted",
    },
    "trains": [{"name": "HSLM-A1"}],
    "analysis": {
        "speeds_kmh": {"from": 150, "to": 200, "step": 5},
        "max_line_speed_kmh": 300,
        "model": "moving_load",
        "standards": ["EN1991-2"],
    },
    "solver": {"n_modes": 3},
}

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.lists(st.floats(allow_nan=True), max_size=4),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


def _paths(d, prefix=()):
    if isinstance(d, dict):
        for k, x in d.items():
            yield prefix + (k,)
            yield from _paths(x, prefix + (k,))
    elif isinstance(d, list):
        for i, x in enumerate(d):
            yield prefix + (i,)
            yield from _paths(x, prefix + (i,))


PATHS = list(_paths(BASE))


@st.composite
def mutated_projects(draw):
    d = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(PATHS))
        cur = d
        try:
            for k in path[:-1]:
                cur = cur[k]
            action = draw(st.sampled_from(["set", "delete", "add"]))
            if action == "set":
                cur[path[-1]] = draw(scalars)
            elif action == "delete" and isinstance(cur, dict):
                del cur[path[-1]]
            elif isinstance(cur, dict):
                cur[draw(st.text(min_size=1, max_size=8))] = draw(scalars)
        except (KeyError, IndexError, TypeError):
            pass
    return d


@settings(max_examples=300, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_projects())
def test_project_loader_never_crashes(data):
    try:
        p = project_from_mapping(data)
    except BridgecheckError:
        return
    # whatever loads is physically sensible
    assert p.bridge.span_m > 0 and math.isfinite(p.bridge.mass_kg_per_m)
    assert all(s > 0 for s in p.analysis.speeds)


@settings(max_examples=200)
@given(st.text(max_size=300))
def test_project_toml_text_never_crashes(text):
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return
    with contextlib.suppress(BridgecheckError):
        project_from_mapping(data)


TRAIN_BASE = {
    "schema": 1,
    "train": {"name": "x"},
    "axles": {"positions_m": [0.0, 3.0], "loads_kn": [200, 200]},
}
TRAIN_PATHS = list(_paths(TRAIN_BASE))


@st.composite
def mutated_trains(draw):
    d = copy.deepcopy(TRAIN_BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(TRAIN_PATHS))
        cur = d
        try:
            for k in path[:-1]:
                cur = cur[k]
            cur[path[-1]] = draw(scalars)
        except (KeyError, IndexError, TypeError):
            pass
    return d


@settings(max_examples=300)
@given(mutated_trains())
def test_train_mapping_never_crashes(data):
    try:
        t = train_from_mapping(data)
    except BridgecheckError:
        return
    assert t.n_axles >= 1 and all(w > 0 for w in t.axle_loads_n)


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=200), suffix=st.sampled_from([".csv", ".toml", ".txt"]))
def test_train_files_never_crash(tmp_path, text, suffix):
    f = tmp_path / f"t{suffix}"
    f.write_text(text, encoding="utf-8")
    with contextlib.suppress(BridgecheckError):
        load_train_file(f)


def test_binary_train_file(tmp_path):
    f = tmp_path / "t.csv"
    f.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(BridgecheckError):
        load_train_file(f)
