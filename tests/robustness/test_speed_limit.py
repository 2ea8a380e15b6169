"""One speed limit, checked where a speed enters, and honoured by every train model.

Before the fix the limits disagreed (project file 1000 km/h, sweeps 900 km/h, modal moving load
250 m/s, time-stepped models 200 m/s): a project at 800 km/h loaded, then failed deep in a solver.
Now :data:`bridgecheck.model.validate.SPEED_LIMIT_KMH` is the one limit: every boundary (project
file, ``sweep --speeds``, ``speed_grid``, ``sweep``, ``solve``) accepts the same speeds and refuses
the same speeds with a one-line InputError naming the field and the limit, and a speed at the
limit runs through every train model.
"""

from __future__ import annotations

import copy
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bridgecheck.analysis.sweeps import speed_grid, sweep
from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.project import project_from_mapping
from bridgecheck.model.train import Train
from bridgecheck.solvers import solve
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.units import kmh_to_ms

from _support.paper_case import crh3, paper_bridge
from _support.projects import BASE, PROJECT_TOML

LIMIT = v.SPEED_LIMIT_KMH


def _project(speeds_kmh: list[float]) -> Any:
    d = copy.deepcopy(BASE)
    d["analysis"]["speeds_kmh"] = speeds_kmh
    return project_from_mapping(d)


def _one_axle() -> Train:
    return Train.from_axles("one", [0.0], [1e5])


#: Every boundary where a speed in km/h enters, as a callable of that speed.
BOUNDARIES: dict[str, Callable[[float], object]] = {
    "project file": lambda s: _project([200.0, s]),
    "speed_grid": lambda s: speed_grid(min(100.0, s), s, 10.0),
    "sweep": lambda s: sweep(paper_bridge(), _one_axle(), [s], serial=True),
    "solve (modal moving load)": lambda s: solve(paper_bridge(), _one_axle(), kmh_to_ms(s)),
}


def test_the_limit_is_one_number_in_both_units() -> None:
    assert v.SPEED_LIMIT_M_S == kmh_to_ms(v.SPEED_LIMIT_KMH) == 200.0


def test_a_project_at_800_kmh_is_refused_when_it_loads() -> None:
    with pytest.raises(InputError) as e:
        _project([800.0])
    msg = str(e.value)
    assert "\n" not in msg and "analysis.speeds_kmh[0]" in msg and f"(0, {LIMIT:g}]" in msg


@pytest.mark.parametrize("name", sorted(BOUNDARIES))
def test_every_boundary_refuses_just_above_the_limit(name: str) -> None:
    with pytest.raises(InputError, match=rf"\(0, {LIMIT:g}\]|\(0, 200\]"):
        BOUNDARIES[name](LIMIT * (1 + 1e-9))


@given(st.floats(min_value=LIMIT * (1 + 1e-12), max_value=1e6))
def test_every_boundary_refuses_any_speed_above_the_limit(speed_kmh: float) -> None:
    for name, enter in BOUNDARIES.items():
        with pytest.raises(InputError):
            enter(speed_kmh)
        assert name


def test_the_cli_refuses_an_over_limit_sweep_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "p.toml").write_text(PROJECT_TOML)
    r = subprocess.run(
        [sys.executable, "-m", "bridgecheck.cli", "sweep", "p.toml", "--speeds", "700:800:10"]
        + ["--out", "s.csv"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--speeds TO" in lines[0] and f"(0, {LIMIT:g}]" in lines[0]


@pytest.mark.parametrize("model", ["moving_load", "moving_mass", "sprung_mass", "vbi"])
def test_a_speed_at_the_limit_runs_through_every_model(model: str) -> None:
    """What the boundaries let through, every solver accepts (a short span and a 1-car train
    keep the time-stepped passages short)."""
    bridge = paper_bridge()
    train = crh3(1)
    for enter in BOUNDARIES.values():
        enter(LIMIT)  # accepted everywhere
    settings = SolverSettings(n_modes=1, keep_histories=False)
    r = solve(bridge, train, kmh_to_ms(LIMIT), model, settings)
    assert r.max_displacement_m > 0.0
