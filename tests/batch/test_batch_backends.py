"""The same inventory gives byte-identical result files on every backend.

Serial (this process), the local process pool (2 workers, BLAS pinned to 1 thread) and a
Dask LocalCluster (2 single-threaded worker processes) must write identical result.json and
summary.csv files: the per-bridge work is a pure function of the pickled project, and the files
hold no timestamps (sorted keys, repr floats). Compared with ``==`` on bytes: any difference in
floating-point work or in serialisation order fails.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bridgecheck.batch.runner import run_batch
from bridgecheck.runtime.executors import (
    ExecutorSpec,
    SerialExecutor,
    dask_available,
    open_executor,
)

from _support.batch_fakes import fake_check, fake_render

HEADER = "id,name,span_m,EI_Nm2,first_frequency_hz,damping_ratio,track,max_line_speed_kmh,trains"
ROWS = [
    "S10,s10,10,1.2e10,12,0.017,ballasted,250,HSLM-A1..A4",
    "S15,s15,15,2.6e10,9,0.0135,ballasted,250,HSLM-A5..A7",
    "S20,s20,20,5e10,6,0.010,ballastless,250,CRH3:8;HSLM-A10",
    "S32,s32,32,3.9377e11,4.898,0.02,ballasted,250,HSLM-A1..A10",
    "BAD,bad,-1,5e10,6,0.01,ballasted,250,HSLM-A1",
]


def _files(out: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(out)): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name in ("result.json", "summary.csv")
    }


@pytest.fixture(scope="module")
def inventory(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("inv") / "inv.csv"
    p.write_text("\n".join([HEADER, *ROWS]) + "\n")
    return p


@pytest.fixture(scope="module")
def serial_files(inventory: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    out = tmp_path_factory.mktemp("serial")
    run_batch(
        inventory,
        out,
        executor=SerialExecutor(),
        check_fn=fake_check,
        render_fn=fake_render,
        summary_pdf=False,
    )
    files = _files(out)
    assert len(files) == 5  # 4 results + summary
    return files


def test_process_pool_matches_serial_bit_for_bit(
    inventory: Path, tmp_path: Path, serial_files: dict[str, bytes]
) -> None:
    with open_executor(ExecutorSpec("process", workers=2)) as ex:
        s = run_batch(
            inventory,
            tmp_path,
            executor=ex,
            check_fn=fake_check,
            render_fn=fake_render,
            summary_pdf=False,
        )
    assert s.count("checked") == 4 and s.count("input_error") == 1
    assert _files(tmp_path) == serial_files


def test_dask_local_cluster_matches_serial_bit_for_bit(
    inventory: Path, tmp_path: Path, serial_files: dict[str, bytes]
) -> None:
    ok, why = dask_available()
    if not ok:
        pytest.skip(why)
    with open_executor(ExecutorSpec("dask", workers=2, dask_processes=True)) as ex:
        s = run_batch(
            inventory,
            tmp_path,
            executor=ex,
            check_fn=fake_check,
            render_fn=fake_render,
            summary_pdf=False,
        )
    assert s.count("checked") == 4
    assert _files(tmp_path) == serial_files


def _scratch_log_level() -> int:
    """In a worker: the level of Dask's scratch-space logger (named here, not imported from
    bridgecheck.runtime.dask_worker, whose import would set it)."""
    import logging

    return logging.getLogger("distributed.diskutils").getEffectiveLevel()


def test_dask_workers_do_not_log_the_scratch_folder_a_stop_removed() -> None:
    """A stop removes the scratch folder before Dask's workers end; their complaint about it
    (an ERROR of ``distributed.diskutils``) would follow the stop line: the workers quiet that
    one logger, and keep every other."""
    import logging

    ok, why = dask_available()
    if not ok:
        pytest.skip(f"the optional dask extra is not installed: {why}")
    from bridgecheck.runtime.dask_worker import SCRATCH_LOG_LEVEL, SCRATCH_LOGGER

    assert SCRATCH_LOGGER == "distributed.diskutils"
    with open_executor(ExecutorSpec("dask", workers=1, dask_processes=True)) as ex:
        level = ex.submit(_scratch_log_level).result(timeout=60)
        other = ex.submit(lambda: logging.getLogger("distributed.worker").getEffectiveLevel())
        assert other.result(timeout=60) < SCRATCH_LOG_LEVEL
    assert level == SCRATCH_LOG_LEVEL
