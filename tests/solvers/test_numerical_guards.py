"""Numerical guards (issue 8): time step, modes vs the acceleration cut-off, FE element size,
non-finite results — and a check never passes on a failed solve."""

from __future__ import annotations

import copy
import importlib

import numpy as np
import pytest

from bridgecheck.analysis.pipeline import check
from bridgecheck.cli.app import main
from bridgecheck.errors import InputError, SolverError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.project import project_from_mapping
from bridgecheck.model.train import Train
from bridgecheck.rules.results import Status
from bridgecheck.solvers import moving_load, solve
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.newmark import MIN_STEPS_PER_PERIOD, fastest_frequency_hz

from _support.projects import BASE, PROJECT_TOML

check_mod = importlib.import_module("bridgecheck.analysis.pipeline")  # the module


def paper_bridge(**kw) -> Bridge:
    return Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, **kw
    )


def test_fastest_frequency_axle_passing_governs():
    """v/d = 100 m/s / 2.5 m = 40 Hz beats a 19.6 Hz mode (exact arithmetic)."""
    f, what = fastest_frequency_hz(19.6, [50.0, 100.0], [0.0, 2.5, 20.0])
    assert f == pytest.approx(40.0, rel=1e-15) and "axle passing" in what
    f, what = fastest_frequency_hz(44.1, [50.0], [0.0, 2.5], vehicle_frequencies_hz=[60.0])
    assert f == 60.0 and "vehicle" in what


def test_project_time_step_limit_is_ten_steps_per_period():
    """Project: 20 m span, f1 = 5.0 Hz → f3 = 45.0 Hz governs the cut-off (HSLM-A1 at 220 km/h:
    61.1 m/s over d = 2.0 m → 30.6 Hz): limit 1/(10·45.0) = 2.22 ms. Just below loads, just
    above is refused naming the field and the maximum."""
    b = project_from_mapping(BASE).bridge
    f3 = float(b.frequency_hz(3))
    limit = 1.0 / (MIN_STEPS_PER_PERIOD * f3)
    ok = copy.deepcopy(BASE)
    ok["solver"]["time_step_s"] = limit * 0.999
    assert project_from_mapping(ok).solver.time_step_s == pytest.approx(limit * 0.999)
    bad = copy.deepcopy(BASE)
    bad["solver"]["time_step_s"] = limit * 1.01
    with pytest.raises(InputError) as e:
        project_from_mapping(bad)
    assert e.value.field == "solver.time_step_s"
    assert f"at most {limit:.4g} s" in str(e.value)


def test_project_time_step_axle_passing_frequency():
    """Few modes (n_modes = 1: f1 = 5 Hz) leave the axle passing frequency governing: a train
    with axles 0.5 m apart at 220 km/h → 122.2 Hz → limit 0.818 ms."""
    d = copy.deepcopy(BASE)
    d["solver"].update(n_modes=1, time_step_s=1e-3)
    pos = [0.0, 0.5, 1.0]
    d["trains"] = [{"name": "close.csv"}]
    import pathlib
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        pathlib.Path(tmp, "close.csv").write_text(
            "position_m,load_kn\n" + "".join(f"{x},100\n" for x in pos)
        )
        with pytest.raises(InputError) as e:
            project_from_mapping(d, base_dir=tmp)
    assert "axle passing frequency" in str(e.value)
    assert f"at most {1 / (10 * (220 / 3.6) / 0.5):.4g} s" in str(e.value)


def test_api_under_resolved_time_step_is_noted_and_aliasing_refused():
    """API: 5.7 steps per period of f3 = 44.08 Hz is kept for numerical studies but noted;
    under 2 steps per period (aliasing) is refused."""
    b, tr = paper_bridge(), Train.from_axles("t", [0.0, 3.0], 170e3)
    r = solve(b, tr, 50.0, "moving_mass", SolverSettings(time_step_s=0.004))
    assert any("under-resolved" in w for w in r.info["warnings"])
    r = solve(b, tr, 50.0, "moving_mass", SolverSettings())
    assert "warnings" not in r.info
    with pytest.raises(InputError, match=r"settings\.time_step_s"):
        solve(b, tr, 50.0, "moving_mass", SolverSettings(time_step_s=0.02))


def test_fe_element_size_at_most_quarter_span():
    """8 m on 32 m (the paper's coarsest, 4 elements) runs; 8.5 m is refused with the reason."""
    b, tr = paper_bridge(), Train.from_axles("t", [0.0, 3.0], 170e3)
    st = SolverSettings(discretisation="fe", element_size_m=8.0, n_modes=3)
    assert solve(b, tr, 50.0, settings=st).max_displacement_m > 0
    with pytest.raises(InputError) as e:
        solve(b, tr, 50.0, settings=SolverSettings(discretisation="fe", element_size_m=8.5))
    assert "span/4 = 8" in str(e.value) and "fewer than 4 elements" in str(e.value)


def _project(**solver):
    d = copy.deepcopy(BASE)
    d["solver"].update(solver)
    return project_from_mapping(d)


def _rule(report, rule_id):
    return next(r for r in report.results if r.rule_id == rule_id)


def test_too_few_modes_for_the_acceleration_cutoff_warns():
    """20 m span, f1 = 5.0 Hz: the cut-off max(30, 7.5, f3 = 45) Hz needs 3 modes. With
    n_modes = 2 the deck-acceleration rule may not pass silently: WARN naming n_modes; with the
    default 10 modes it is a plain PASS/FAIL."""
    rep = check(_project(n_modes=2), executor="serial")
    r = _rule(rep, "en1990-a2:A2.4.4.2.1")
    full = _rule(check(_project(), executor="serial"), "en1990-a2:A2.4.4.2.1")
    assert full.status is Status.PASS  # this small case passes with every mode kept
    assert r.status is Status.WARN
    assert "n_modes = 2" in r.note and "45.03 Hz" in r.note


def _nan_maxima(real):
    def fake(bridge, train, speeds, settings=None):
        mx = real(bridge, train, speeds, settings)
        bad = mx.max_acceleration_m_s2.copy()
        bad[-1] = np.nan
        return moving_load.ModalMaxima(**{**mx.__dict__, "max_acceleration_m_s2": bad})

    return fake


def test_check_never_passes_on_a_nan_solve(monkeypatch):
    """A solver that returns NaN at one speed: check() raises SolverError (no report, so no
    PASS), instead of the rules silently ignoring the NaN row."""
    monkeypatch.setattr(moving_load, "maxima_many", _nan_maxima(moving_load.maxima_many))
    with pytest.raises(SolverError, match="non-finite max_acceleration_ms2"):
        check(_project(), executor="serial")


def test_design_guard_behind_the_sweep_guard(monkeypatch):
    """Second line of defence: NaN design values that reach check() are refused too."""
    real = check_mod._design

    def nan_design(*a, **k):
        d = real(*a, **k)
        d.loc[0, "daf"] = np.nan
        return d

    monkeypatch.setattr(check_mod, "_design", nan_design)
    with pytest.raises(SolverError, match="design daf is not a finite number"):
        check(_project(), executor="serial")


def test_cli_exits_non_zero_on_a_nan_solve(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(moving_load, "maxima_many", _nan_maxima(moving_load.maxima_many))
    p = tmp_path / "p.toml"
    p.write_text(PROJECT_TOML)
    out = tmp_path / "r.json"
    code = main(["check", str(p), "--quiet", "--json", str(out)])
    err = capsys.readouterr().err
    assert code != 0 and "non-finite" in err and "Traceback" not in err
    assert not out.exists()


def test_newmark_divergence_is_a_solver_error(monkeypatch):
    """A NaN in the time integration is caught (per step) and reported as SolverError."""
    from bridgecheck.solvers import time_stepping

    b, tr = paper_bridge(), Train.from_axles("t", [0.0, 3.0], 170e3)
    real = time_stepping._integrate_batch

    def poisoned(basis, *a, **k):
        import dataclasses

        bad = dataclasses.replace(basis, stiffness=basis.stiffness * np.nan)
        return real(bad, *a, **k)

    monkeypatch.setattr(time_stepping, "_integrate_batch", poisoned)
    with pytest.raises(SolverError):
        solve(b, tr, 50.0, "moving_mass", SolverSettings(n_modes=2))
