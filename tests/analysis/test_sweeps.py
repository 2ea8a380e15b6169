"""Speed sweeps: grids, DataFrame contract, executors, envelope, CLI."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from bridgecheck.analysis.sweeps import (
    SWEEP_COLUMNS,
    envelope,
    refined_speed_grid,
    speed_grid,
    sweep,
    sweep_many,
)
from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers.base import SolverSettings


@pytest.fixture(scope="module")
def case() -> tuple[Bridge, Train, Train]:
    bridge = Bridge.from_parameters(
        span_m=20.0, EI_Nm2=5e10, first_frequency_hz=4.0, damping_ratio=0.02, n_modes=5
    )
    a = Train.from_axles("A", np.arange(10) * 10.0, 150e3)
    b = Train.from_axles("B", [0, 2.5, 15, 17.5], 170e3)
    return bridge, a, b


def test_speed_grid_inclusive_and_validated() -> None:
    g = speed_grid(50, 500, 1)
    assert g.size == 451 and g[0] == 50 and g[-1] == 500
    g = speed_grid(100, 110, 3)  # 100, 103, 106, 109 and the end 110
    assert list(g) == [100, 103, 106, 109, 110]
    assert list(speed_grid(80, 80, 5)) == [80]
    assert np.all(np.diff(speed_grid(50, 60, 0.1)) > 0)
    assert speed_grid(50, 60, 0.1)[-1] == 60.0  # no float drift at the end
    with pytest.raises(InputError, match=r"speeds\.to_kmh"):
        speed_grid(100, 50, 1)
    with pytest.raises(InputError, match=r"speeds\.step_kmh"):
        speed_grid(50, 100, 0)
    with pytest.raises(InputError, match=r"speeds\.from_kmh"):
        speed_grid(-5, 100, 1)


def test_refined_grid_adds_fine_steps_at_eq15_speeds() -> None:
    g = refined_speed_grid(
        50,
        500,
        10,
        first_frequency_hz=4.898,
        characteristic_length_m=26.3,
        fine_step_kmh=0.5,
        band=0.02,
    )
    v1 = 3.6 * 4.898 * 26.3  # 463.7 km/h, paper Table 3
    assert np.any(np.isclose(g, v1))
    near = g[(g > v1 * 0.98) & (g < v1 * 1.02)]
    assert np.allclose(np.diff(near), 0.5, atol=1e-6) or np.max(np.diff(near)) <= 0.5 + 1e-9
    assert set(speed_grid(50, 500, 10)) <= set(np.round(g, 9))


def test_sweep_dataframe_contract_and_values(case) -> None:
    bridge, a, _ = case
    kmh = speed_grid(100, 160, 5)
    df = sweep(bridge, a, kmh, executor="serial")
    assert list(df.columns[: len(SWEEP_COLUMNS)]) == list(SWEEP_COLUMNS)
    assert (
        len(df) == kmh.size and (df["model"] == "moving_load").all() and (df["train"] == "A").all()
    )
    np.testing.assert_allclose(df["speed_m_s"], kmh / 3.6, rtol=1e-15)
    # rows equal the solver's numbers (same engine: 1e-12) and DAF = max/static
    for i in (0, 6, 12):
        r = ml.solve(bridge, a, kmh[i] / 3.6, SolverSettings(keep_histories=False))
        assert df["max_displacement_mm"].iloc[i] == pytest.approx(
            r.max_displacement_m * 1e3, rel=1e-12
        )
        assert df["max_acceleration_ms2"].iloc[i] == pytest.approx(
            r.max_acceleration_m_s2, rel=1e-12
        )
    np.testing.assert_allclose(
        df["daf"], df["max_displacement_mm"] / df["static_displacement_mm"], rtol=1e-14
    )
    assert df["static_displacement_mm"].nunique() == 1


def test_executors_give_identical_frames(case) -> None:
    bridge, a, b = case
    kmh = speed_grid(100, 150, 2.5)
    ref = sweep_many(bridge, [a, b], kmh, executor="serial", chunk_size=4)
    with ThreadPoolExecutor(max_workers=2) as ex:
        thr = sweep_many(bridge, [a, b], kmh, executor=ex, chunk_size=4)
    pd.testing.assert_frame_equal(ref, thr, check_exact=True)
    assert list(ref["train"].unique()) == ["A", "B"]
    calls: list[tuple[int, int]] = []
    sweep_many(
        bridge,
        [a],
        kmh,
        executor="serial",
        chunk_size=7,
        progress=lambda d, t: calls.append((d, t)),
    )
    assert calls[-1] == (3, 3) and [c[0] for c in calls] == [1, 2, 3]


def test_envelope_governing_speed(case) -> None:
    bridge, a, b = case
    kmh = speed_grid(100, 170, 1)
    df = sweep_many(bridge, [a, b], kmh, executor="serial")
    env = envelope(df)
    assert list(env["train"]) == ["A", "B"]
    for _, row in env.iterrows():
        g = df[df["train"] == row["train"]]
        k = int(np.argmax(g["max_displacement_mm"].to_numpy()))
        assert row["max_displacement_mm"] == g["max_displacement_mm"].iloc[k]
        assert row["speed_at_max_displacement_kmh"] == g["speed_kmh"].iloc[k]
    # regular 10 m train on f1 = 4 Hz: governing speed at V1 = f1·d = 144 km/h (eq. (15)), 1.5 %
    assert env.loc[env["train"] == "A", "speed_at_max_daf_kmh"].item() == pytest.approx(
        144, rel=0.015
    )


def test_sweep_bad_inputs(case) -> None:
    bridge, a, _ = case
    with pytest.raises(InputError, match="model"):
        sweep(bridge, a, [100.0], model="movingload", executor="serial")
    with pytest.raises(InputError, match="speeds_kmh"):
        sweep(bridge, a, [], executor="serial")
    with pytest.raises(InputError, match=r"speeds_kmh\[1\]"):
        sweep(bridge, a, [100.0, -1.0], executor="serial")
    with pytest.raises(InputError, match="executor"):
        sweep(bridge, a, [100.0], executor="threads")
    with pytest.raises(InputError, match="missing columns"):
        envelope(pd.DataFrame({"x": [1]}))


def test_cli_speeds_parsing_and_atomic_csv(tmp_path) -> None:
    from bridgecheck.cli.sweep import parse_speeds, write_csv_atomic

    assert list(parse_speeds("100:110:5")) == [100, 105, 110]
    for bad, field in [
        ("100:110", "--speeds"),
        ("a:110:5", "--speeds FROM"),
        ("100:90:5", "--speeds TO"),
        ("100:110:0", "--speeds STEP"),
    ]:
        with pytest.raises(InputError) as exc:
            parse_speeds(bad)
        assert exc.value.field == field
    out = tmp_path / "o.csv"
    df = pd.DataFrame({"speed_kmh": [1.5, 2.0 / 3.0]})
    write_csv_atomic(df, out)
    assert pd.read_csv(out).equals(df)
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]  # no temp file left behind
    with pytest.raises(InputError, match="--out"):
        write_csv_atomic(df, tmp_path / "missing" / "o.csv")


def test_cli_sweep_end_to_end(tmp_path) -> None:
    """`bridgecheck sweep` on a small project."""
    from bridgecheck.cli.app import main

    proj = tmp_path / "p.toml"
    proj.write_text("""
[bridge]
span_m = 20.0
EI_Nm2 = 5e10
first_frequency_hz = 4.0
damping_ratio = 0.02

[[trains]]
name = "HSLM-A1"

[analysis]
speeds_kmh = { from = 100, to = 120, step = 10 }
max_line_speed_kmh = 300
""")
    out = tmp_path / "s.csv"
    rc = main(
        ["sweep", str(proj), "--model", "moving_load", "--serial", "--out", str(out), "--quiet"]
    )
    assert rc == 0
    df = pd.read_csv(out)
    assert list(df["speed_kmh"]) == [100, 110, 120] and (df["train"] == "HSLM-A1").all()
    rc = main(["sweep", str(proj), "--speeds", "100:x:1", "--out", str(out), "--quiet"])
    assert rc == 2


def test_vbi_sweep_vehicle_columns_match_contact_forces() -> None:
    """vbi rows carry car-body acceleration and ΔP/P; ΔP/P equals max over axles and time of
    (P − F_contact)/P recomputed from the solver's contact-force history (1e-9: the same
    forces, maxima taken on the same time grid)."""
    from bridgecheck.model import train_library as tl
    from bridgecheck.solvers import solve

    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, n_modes=3
    )
    train = tl.get_train("CRH3", cars=1)
    df = sweep(bridge, train, [250.0], model="vbi", executor="serial")
    assert {"max_body_acceleration_ms2", "max_wheel_unloading"} <= set(df.columns)
    r = solve(bridge, train, 250.0 / 3.6, model="vbi", settings=SolverSettings())
    assert r.vehicle is not None
    P = train.loads_n
    unload = float(np.max((P[None, :] - r.vehicle.contact_force_n) / P[None, :]))
    assert df["max_wheel_unloading"].item() == pytest.approx(unload, rel=1e-9)
    assert df["max_body_acceleration_ms2"].item() == pytest.approx(
        float(np.abs(r.vehicle.body_acceleration_m_s2).max()), rel=1e-9
    )
