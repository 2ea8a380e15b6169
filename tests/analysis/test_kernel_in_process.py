"""Time-stepped sweeps given the local process pool run in the calling process when the compiled
kernel is used (analysis/pipeline.py::_kernel_in_process): the kernel's threads use the cores
the pool would, without forking workers that load the compiled code again.

The decision is checked case by case, and the numbers are compared with the same sweep run on the
pool's workers: identical DataFrames (bit for bit, no tolerance — the plan is the same and the
executor never changes a result).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pandas as pd

from bridgecheck import Bridge, get_train
from bridgecheck.analysis import pipeline
from bridgecheck.analysis.sweeps import sweep_many
from bridgecheck.solvers import kernel
from bridgecheck.solvers.base import SolverSettings


def test_which_sweeps_run_in_process(monkeypatch) -> None:
    st = SolverSettings()
    with ProcessPoolExecutor(max_workers=1) as pool:
        compiled = kernel.use_compiled("auto") and kernel.kernel_threads(2) > 1
        assert pipeline._kernel_in_process("vbi", st, pool) is compiled
        assert pipeline._kernel_in_process("moving_mass", st, pool) is compiled
        assert pipeline._kernel_in_process("moving_load", st, pool) is False
        numpy_path = SolverSettings(kernel="numpy")
        assert pipeline._kernel_in_process("vbi", numpy_path, pool) is False
        monkeypatch.setenv("OMP_NUM_THREADS", "1")  # threads pinned: the pool is the parallelism
        assert pipeline._kernel_in_process("vbi", st, pool) is False
    with ThreadPoolExecutor(max_workers=1) as threads:
        assert pipeline._kernel_in_process("vbi", st, threads) is False
    assert pipeline._kernel_in_process("vbi", st, "serial") is False


def test_vbi_in_process_equals_vbi_on_the_pool() -> None:
    bridge = Bridge.from_parameters(
        span_m=20.0, E_Pa=3.45e10, I_m4=0.80, mass_kg_per_m=17000.0, damping_ratio=0.01
    )
    train = get_train("CRH3", cars=2)
    speeds = np.array([200.0, 230.0, 260.0])
    st = SolverSettings(time_step_s=2e-3)
    with ProcessPoolExecutor(max_workers=2) as pool:
        here = pipeline._sweep(bridge, [train], speeds, "vbi", st, pool, None)
        there = sweep_many(bridge, [train], speeds, "vbi", st, pool)
    pd.testing.assert_frame_equal(here, there, check_exact=True)
