"""FE moving load vs modal (paper §3.2), convergence in Δt / modes / element size, moving mass."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bridgecheck.errors import InputError
from bridgecheck.solvers import moving_load_fe, moving_mass
from bridgecheck.solvers.base import SolverSettings
from bridgecheck.study.element_size import element_size_study

from _support.paper_case import crh3, paper_bridge

# paper case: 8-car CRH3 on the 32 m span; speeds incl. the first resonance (≈ 460 km/h)
PAPER_SPEEDS_KMH = np.array([200.0, 300.0, 460.0])


def test_fe_1m_vs_modal_within_half_percent_paper_case(record_property):
    b, tr = paper_bridge(), crh3(8)
    v = PAPER_SPEEDS_KMH / 3.6
    fe = moving_load_fe.solve_many(
        b, tr, v, SolverSettings(discretisation="fe", keep_histories=False)
    )
    mo = moving_load_fe.solve_many(
        b, tr, v, SolverSettings(discretisation="modal", n_modes=20, keep_histories=False)
    )
    err = [
        abs(a.max_displacement_m / c.max_displacement_m - 1) for a, c in zip(fe, mo, strict=True)
    ]
    record_property("fe_vs_modal_rel_err", max(err))
    # issue #3: within 0.5 %; measured ~1e-6 (Hermite elements are nearly exact at 1 m)
    assert max(err) < 5e-3
    assert max(err) < 1e-4  # tighter: what the method actually achieves, so regressions show


def test_fe_vs_exact_modal_solution_of_h1():
    from bridgecheck.solvers import moving_load as ml

    b, tr = paper_bridge(), crh3(8)
    v = PAPER_SPEEDS_KMH / 3.6
    fe = moving_load_fe.solve_many(
        b, tr, v, SolverSettings(discretisation="fe", keep_histories=False)
    )
    ex = ml.solve_many(b, tr, v, SolverSettings(n_modes=20, keep_histories=False))
    for a, c in zip(fe, ex, strict=False):
        # issue #3: FE at 1 m within 0.5 % of the exact modal solution (Newmark at 1 ms adds
        # ≈ 1e-4 phase error, peak sampling at 1 ms ≈ 1e-4)
        assert a.max_displacement_m == pytest.approx(c.max_displacement_m, rel=5e-3)


def test_time_step_convergence_second_order(record_property):
    b, tr = paper_bridge(), crh3(2)
    v = [460 / 3.6]
    dts = [4e-3, 2e-3, 1e-3]
    ref = moving_load_fe.solve_many(
        b, tr, v, SolverSettings(discretisation="modal", n_modes=3, time_step_s=1.25e-4)
    )[0]
    t_ref = ref.time_s
    errs = []
    for dt in dts:
        r = moving_load_fe.solve_many(
            b, tr, v, SolverSettings(discretisation="modal", n_modes=3, time_step_s=dt)
        )[0]
        # compare whole histories on the common time grid (every dt/1.25e-4 reference sample)
        k = round(dt / 1.25e-4)
        n = min(r.displacement_m.shape[0], ref.displacement_m[::k].shape[0])
        errs.append(np.max(np.abs(r.displacement_m[:n, 0] - ref.displacement_m[::k][:n, 0])))
    peak = np.abs(ref.displacement_m).max()
    record_property("dt_errors_rel", [e / peak for e in errs])
    # second order: each halving of Δt divides the error by ≈ 4 (band [3, 5]; the reference
    # has its own error 1/64 of the 1 ms one)
    assert 3.0 < errs[0] / errs[1] < 5.0 and 3.0 < errs[1] / errs[2] < 5.0
    # at the default 1 ms the history error is < 0.5 % of the peak
    assert errs[2] / peak < 5e-3
    assert t_ref[0] == 0.0


def test_mode_number_convergence(record_property):
    b, tr = paper_bridge(), crh3(2)
    v = [300 / 3.6]
    res = {
        n: moving_load_fe.solve_many(
            b, tr, v, SolverSettings(discretisation="modal", n_modes=n, keep_histories=False)
        )[0].max_displacement_m
        for n in (1, 3, 5, 10, 30)
    }
    err = {n: abs(res[n] / res[30] - 1) for n in (1, 3, 5, 10)}
    record_property("mode_errors_rel", err)
    # midspan: even modes vanish; the odd-mode static series Σ1/n⁴ bounds the truncation by
    # ≈ 1.3 % for 1 mode and 0.2 % for 3 (dynamic terms may partly cancel, so no monotonicity
    # is asserted); 10 modes (the default) are converged to 1e-4
    assert err[1] < 0.03 and err[3] < 5e-3 and err[5] < 2e-3 and err[10] < 1e-4


def test_element_size_study_dataframe_and_convergence(record_property):
    b, tr = paper_bridge(), crh3(1)
    df = element_size_study(
        b, tr, speeds_kmh=[150.0, 300.0], element_sizes_m=(1.0, 8.0), n_modes=20, reference_modes=20
    )
    assert isinstance(df, pd.DataFrame)
    assert set(df.columns) >= {
        "element_size_m",
        "n_elements",
        "speed_kmh",
        "max_displacement_mm",
        "daf",
        "reference_mm",
        "error_pct",
    }
    assert len(df) == 4
    e = df.groupby("element_size_m").error_pct.apply(lambda s: s.abs().max())
    record_property("element_errors_pct", e.to_dict())
    # 1 m elements converged (< 0.01 %), 8 m (4 elements) visibly worse but < 1 %
    assert e[1.0] < 1e-2 and e[8.0] > e[1.0] and e[8.0] < 1.0


def test_moving_mass_convective_terms_option():
    b, tr = paper_bridge(), crh3(1)
    v = 300 / 3.6
    st = SolverSettings(n_modes=5, free_vibration_s=0.1)
    r0 = moving_mass.solve(b, tr, v, st)
    r1 = moving_mass.solve(
        b, tr, v, SolverSettings(n_modes=5, free_vibration_s=0.1, convective_terms=True)
    )
    rel = abs(r1.max_displacement_m / r0.max_displacement_m - 1)
    # the paper calls the convective terms small (§2.2): here < 2 %, but not zero (the option
    # does change the model)
    assert 1e-7 < rel < 0.02
    assert r1.info["convective_terms"] is True


def test_moving_mass_contact_force_and_mass_override():
    b, tr = paper_bridge(), crh3(1)
    r = moving_mass.solve(b, tr, 250 / 3.6, SolverSettings(n_modes=5))
    F = r.vehicle.contact_force_n
    P = tr.loads_n
    # before the axles arrive F = P exactly (mass on rigid ground); on the bridge F = M(g − ÿ)
    assert np.all(F[0] == P)
    assert np.max(np.abs(F / P - 1)) < 0.2
    with pytest.raises(InputError, match="masses_kg"):
        moving_mass.solve(b, tr, 50.0, masses_kg=[1.0, 2.0])
    with pytest.raises(InputError, match="masses_kg"):
        moving_mass.solve(b, tr, 50.0, masses_kg=-1.0)
