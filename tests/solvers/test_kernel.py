"""The compiled kernel against the numpy path: same equations, round-off apart.

Bounds (each history relative to its own peak; maxima relative to themselves), measured on
the paper case and set with a margin:

- displacement 5e-12 (measured 1.8e-12 over 5,000 steps), contact force 1e-12 (1.6e-13):
  the two paths sum in different orders and solve S by LU (LAPACK) vs Cholesky; the
  difference is round-off that walks with the number of steps;
- velocity 1e-10 (3.4e-11), accelerations 5e-10 (deck 1.2e-10, body 2.0e-10, pitch 1.7e-10):
  Newmark forms ``ẍ_{n+1} = a₀(x_{n+1} − x_n) − a₂ẋ_n − ẍ_n`` (and ẋ alike with a₁), so the
  round-off of x is amplified by ≈ 1/(ωΔt)² (1/(ωΔt) for ẋ) — 1e-12 cannot be met there;
- maxima: displacement 5e-12 (8e-13 here; 2.3e-12 worst over the 451 speeds of
  benchmarks/bench_vbi.py, whose slowest passage has 17,800 steps), acceleration 1e-10 (7e-12;
  6.5e-11 over the sweep), min contact force 1e-12, max body acceleration 5e-10 (8.5e-11).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bridgecheck.errors import InputError, SolverError
from bridgecheck.solvers import moving_load_fe, moving_mass, sprung_mass, vbi
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.solvers.discretisation import (
    fe_basis,
    fe_basis_from_beam,
    modal_basis,
    rigid_basis,
    simple_spans_basis,
)
from bridgecheck.solvers.fe_beam import fe_beam_from_nodes
from bridgecheck.solvers.kernel import use_compiled
from bridgecheck.solvers.time_stepping import integrate

from _support.paper_case import crh3, paper_bridge
from _support.rail import SineProfile

HIST = {
    "displacement_m": 5e-12,
    "velocity_m_s": 1e-10,
    "acceleration_m_s2": 5e-10,
    "contact_force_n": 1e-12,
    "body_acceleration_m_s2": 5e-10,
    "body_pitch_acceleration_rad_s2": 5e-10,
}
MAXIMA = {
    "max_displacement_m": 5e-12,
    "max_acceleration_m_s2": 1e-10,
    "min_contact_force_n": 1e-12,
    "max_contact_force_n": 1e-12,
    "max_body_acceleration_m_s2": 5e-10,
    "max_body_pitch_acceleration_rad_s2": 5e-10,
}


def _agree(a, b, scale: float = 1.0) -> None:
    """Passage (or Response) a from the kernel against b from numpy."""
    for name, tol in HIST.items():
        x = getattr(a, name, None)
        if x is None and getattr(a, "vehicle", None) is not None:
            x = getattr(a.vehicle, name, None)
        y = getattr(b, name, None)
        if y is None and getattr(b, "vehicle", None) is not None:
            y = getattr(b.vehicle, name, None)
        assert (x is None) == (y is None), name
        if x is None or x.size == 0:
            continue
        peak = np.abs(y).max()
        assert np.max(np.abs(x - y)) <= scale * tol * peak, name
    for name, tol in MAXIMA.items():
        x = getattr(a, name, None)
        if x is None and hasattr(a, "info"):
            x = a.info.get(name)
        y = getattr(b, name, None)
        if y is None and hasattr(b, "info"):
            y = b.info.get(name)
        if x is None or y is None:
            continue
        x, y = np.asarray(x, float), np.asarray(y, float)
        assert np.all(np.abs(x - y) <= scale * tol * np.abs(y)), name


def test_paper_case_both_paths():
    """8-car CRH3 on the paper's 32 m span, 10 modes, 1 ms, below / at / near resonance."""
    b, tr = paper_bridge(), crh3(8)
    s = SolverSettings(n_modes=10, time_step_s=1e-3)
    speeds = np.array([100.0, 250.0, 460.0]) / 3.6
    fast = vbi.solve_many(b, tr, speeds, replace(s, kernel="compiled"))
    ref = vbi.solve_many(b, tr, speeds, replace(s, kernel="numpy"))
    for a, c in zip(fast, ref, strict=True):
        _agree(a, c)
        assert a.info["n_steps"] == c.info["n_steps"]
        assert abs(a.time_of_max_displacement_s - c.time_of_max_displacement_s) <= 1e-3 + 1e-12
    # maxima only (no histories): the same numbers as with histories on the compiled path
    lean = vbi.solve_many(b, tr, speeds, replace(s, kernel="compiled", keep_histories=False))
    for a, c in zip(lean, fast, strict=True):
        assert a.max_displacement_m == c.max_displacement_m
        assert np.array_equal(a.info["min_contact_force_n"], c.info["min_contact_force_n"])


def _nonuniform_basis():
    b = paper_bridge()
    x = 32.0 * (np.linspace(0, 1, 25) + 0.03 * np.sin(np.linspace(0, 2 * np.pi, 25)))
    beam = fe_beam_from_nodes(x, b.ei_nm2, b.mass_kg_per_m, [0, 24], b.damping_ratio)
    return fe_basis_from_beam(beam, damping_ratio=0.02, cutoff_hz=44.1, n_modes=8)


BASES = {
    "modal": lambda: modal_basis(paper_bridge(), 6),
    "fe": lambda: fe_basis(paper_bridge(), 2.0, n_modes=12),
    "fe-nodal": lambda: fe_basis(paper_bridge(), 4.0, load_model="nodal"),
    "fe-nonuniform": _nonuniform_basis,
    "segments": lambda: simple_spans_basis([20.0, 32.0], 3.9e11, 3.8e4, 0.02, 4),
    "rigid": rigid_basis,
}


@pytest.mark.parametrize("basis_name", sorted(BASES))
@pytest.mark.parametrize("model", ["moving_load", "moving_mass", "sprung_mass", "vbi"])
@pytest.mark.parametrize("convective", [False, True])
@pytest.mark.parametrize("rail", [False, True])
def test_every_feature_both_paths(basis_name, model, convective, rail):
    """Every basis kind × model × convective terms × rail profile, histories and states."""
    basis = BASES[basis_name]()
    tr = crh3(2)
    systems = {
        "moving_load": moving_load_fe._system(tr),
        "moving_mass": moving_mass.system(tr),
        "sprung_mass": sprung_mass.system(tr),
        "vbi": vbi.system(tr),
    }
    sysm = systems[model]
    kw = dict(
        x_out_m=[10.0, 16.0] if basis.n else [],
        front_x0_m=-8.0,
        convective=convective,
        keep_states=True,
        profile=SineProfile(1.5e-3, 11.0) if rail else None,
    )
    speeds, n = [35.0, 90.0], 900
    if convective and basis_name == "fe-nodal" and model != "moving_load":
        for path in (True, False):  # no shape derivatives: both paths refuse the same way
            with pytest.raises(SolverError, match="convective"):
                integrate(basis, sysm, speeds, 1e-3, n, compiled=path, **kw)
        return
    fast = integrate(basis, sysm, speeds, 1e-3, n, compiled=True, **kw)
    ref = integrate(basis, sysm, speeds, 1e-3, n, compiled=False, **kw)
    for a, c in zip(fast, ref, strict=True):
        _agree(a, c)
        for key in ("q", "qd", "u", "ud"):
            x, y = a.states[key], c.states[key]
            if y.size and np.abs(y).max() > 0:
                assert np.max(np.abs(x - y)) <= 1e-10 * np.abs(y).max(), key


@settings(max_examples=12, deadline=None)
@given(
    model=st.sampled_from(["moving_mass", "sprung_mass", "vbi"]),
    kind=st.sampled_from(["modal", "fe", "segments"]),
    n_modes=st.integers(1, 8),
    speeds=st.lists(st.floats(15.0, 120.0), min_size=1, max_size=3),
    convective=st.booleans(),
    amplitude=st.one_of(st.just(0.0), st.floats(1e-4, 3e-3)),
    wavelength=st.floats(3.0, 60.0),
    approach=st.floats(0.0, 30.0),
)
def test_random_cases_both_paths(
    model, kind, n_modes, speeds, convective, amplitude, wavelength, approach
):
    """Hypothesis: random model, basis, modes, speeds, convective terms, rail and approach;
    the two paths agree within the bounds of the module docstring (×10: short random runs
    at up to 120 m/s put the peaks of some quantities near round-off of others)."""
    b, tr = paper_bridge(), crh3(1)
    if kind == "fe":
        basis = fe_basis(b, 4.0, n_modes=n_modes)
    elif kind == "segments":
        basis = simple_spans_basis([16.0, 16.0], b.ei_nm2, b.mass_kg_per_m, 0.02, n_modes)
    else:
        basis = modal_basis(b, n_modes)
    mod = {"moving_mass": moving_mass, "sprung_mass": sprung_mass, "vbi": vbi}[model]
    s = SolverSettings(
        time_step_s=1e-3,
        free_vibration_s=0.1,
        convective_terms=convective,
        approach_m=approach,
        output_x_m=(8.0,),
        irregularity=SineProfile(amplitude, wavelength) if amplitude else None,
    )
    sysm = mod.system(tr)
    from bridgecheck.solvers.passages import run_passages

    def run(path):
        return run_passages(model, b, tr, sysm, speeds, replace(s, kernel=path), basis=basis)

    for a, c in zip(run("compiled"), run("numpy"), strict=True):
        _agree(a, c, scale=10.0)


def test_kernel_setting_and_environment(monkeypatch):
    assert use_compiled("compiled") and not use_compiled("numpy")
    monkeypatch.setenv("BRIDGECHECK_KERNEL", "numpy")
    assert not use_compiled("auto")
    monkeypatch.setenv("BRIDGECHECK_KERNEL", "")
    assert use_compiled("auto")
    with pytest.raises(InputError, match=r"settings\.kernel"):
        use_compiled("fortran")
    monkeypatch.setenv("BRIDGECHECK_KERNEL", " Compiled ")
    assert use_compiled("auto")
    monkeypatch.setenv("BRIDGECHECK_KERNEL", "nmupy")  # a typo is refused, not taken for auto
    with pytest.raises(InputError, match=r"BRIDGECHECK_KERNEL.*nmupy.*auto, compiled, numpy"):
        use_compiled("auto")
    assert not use_compiled("numpy")  # an explicit setting does not read the variable


def test_warm_up_compiles_or_loads_the_kernel():
    from bridgecheck.solvers.kernel import warm_up

    assert warm_up() >= 0.0
