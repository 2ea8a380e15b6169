"""Per-span and per-pier sweep columns by two independent methods on a continuous girder: the
exact modal moving-load solution (segments engine) and the FE girder time-stepped by Newmark
(1 m Hermite elements with nodes at every support, Δt = 0.5 ms, every FE mode).

Tolerances (validation §9, the same model pair): deflections and their DAF 1e-3, sagging and
pier hogging moments and their DAF 2e-3 (FE h⁴ and Newmark (ωΔt)² errors, measured below
2e-4), deck acceleration 1e-2 (the Newmark period error × ω² on the 20–30 Hz modes).
"""

from __future__ import annotations

import numpy as np
import pytest

from bridgecheck import Bridge, get_train
from bridgecheck.analysis.sweeps import sweep
from bridgecheck.solvers.base import SolverSettings


@pytest.mark.slow
def test_pier_moment_daf_fe_against_exact_modal():
    b = Bridge.from_parameters(
        spans_m=[40.0, 56.0, 40.0], EI_Nm2=3.105e11, mass_kg_per_m=22000.0, damping_ratio=0.01
    )
    train = get_train("CRH3", cars=2)
    speeds = [250.0]
    exact = sweep(b, train, speeds, "moving_load", executor="serial")
    fe = sweep(
        b,
        train,
        speeds,
        "moving_load",
        SolverSettings(discretisation="fe", element_size_m=1.0, time_step_s=5e-4),
        executor="serial",
    )
    tol = {
        "max_displacement_mm": 1e-3,
        "daf": 1e-3,
        "max_sagging_moment_knm": 2e-3,
        "moment_daf": 2e-3,
        "max_acceleration_ms2": 1e-2,
    }
    for k in (1, 2, 3):
        for q, rtol in tol.items():
            c = f"span_{k}_{q}"
            np.testing.assert_allclose(fe[c], exact[c], rtol=rtol, err_msg=c)
    for k in (1, 2):
        for q in ("max_moment_knm", "daf"):
            c = f"pier_{k}_{q}"
            np.testing.assert_allclose(fe[c], exact[c], rtol=2e-3, err_msg=c)
        np.testing.assert_array_equal(
            fe[f"pier_{k}_static_moment_knm"], exact[f"pier_{k}_static_moment_knm"]
        )
