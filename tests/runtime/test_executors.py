"""The one process-pool factory: every worker runs one BLAS thread, pools stop as documented."""

from __future__ import annotations

import contextlib
import sys
import time
from concurrent.futures import CancelledError, ThreadPoolExecutor

import pytest

from bridgecheck.analysis.sweeps import default_executor
from bridgecheck.runtime import executors
from bridgecheck.runtime.executors import (
    blas_threads,
    owned_pool,
    stop_pool,
    use_executor,
)

#: Imported in the worker before counting, so a spawned worker has numpy's and scipy's BLAS.
_LOAD_BLAS = "import numpy, scipy.linalg"


@pytest.fixture
def parent_blas() -> dict[str, int]:
    counts = blas_threads()
    if not counts:
        if sys.platform.startswith("linux"):
            pytest.fail("no BLAS library found in the memory map, although numpy is imported")
        pytest.skip("BLAS libraries of this platform cannot be located")
    return counts


@pytest.mark.parametrize("start_method", ["fork", "spawn"])
def test_every_pool_worker_runs_one_blas_thread(
    start_method: str, parent_blas: dict[str, int], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(executors, "POOL_START_METHOD", start_method)
    with owned_pool(1) as pool:
        pool.submit(exec, _LOAD_BLAS).result()
        in_worker = pool.submit(blas_threads).result()
    assert in_worker, "the worker found no BLAS library to pin"
    assert set(in_worker.values()) == {1}
    assert blas_threads() == parent_blas  # the parent keeps its own thread count


def test_sweep_default_executor_is_the_factory_pool(parent_blas: dict[str, int]) -> None:
    pool = default_executor(1)
    try:
        in_worker = pool.submit(blas_threads).result()
    finally:
        stop_pool(pool)
    assert in_worker and set(in_worker.values()) == {1}


def test_use_executor_borrows_without_shutting_down() -> None:
    with ThreadPoolExecutor(1) as mine:
        with use_executor(mine) as ex:
            assert ex is mine
        assert mine.submit(int, "7").result() == 7  # still open: not ours to stop
        with use_executor("serial") as ex:
            assert ex == "serial"


def test_owned_pool_cancels_pending_tasks_when_the_block_raises() -> None:
    class Stop(Exception):
        pass

    futures = []
    pools = []  # CPython's pool manager cancels only while the pool object is alive

    def submit_then_fail() -> None:
        with owned_pool(1) as pool:
            pools.append(pool)
            futures.extend(pool.submit(time.sleep, 0.5) for _ in range(6))
            raise Stop

    with pytest.raises(Stop):
        submit_then_fail()
    for f in futures:  # the pool's manager thread cancels them after the block has left
        with contextlib.suppress(CancelledError):
            f.result()
    # one task runs and one waits in the call queue; the others never start
    assert sum(f.cancelled() for f in futures) >= 3
