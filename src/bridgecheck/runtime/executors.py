"""Executors for batch runs, all behind :class:`concurrent.futures.Executor`.

Three backends do the same work and give bit-identical results (the per-bridge task is a pure
function of a pickled :class:`~bridgecheck.model.project.Project`; floats cross process boundaries
exactly through pickle):

- ``serial``: :class:`SerialExecutor`, runs each task in the calling process at ``submit``;
- ``process`` (default): a local :class:`~concurrent.futures.ProcessPoolExecutor` started with
  the ``spawn`` method, BLAS/OpenMP threads pinned to 1 in every worker (one worker per core
  already uses the cores; nested BLAS threads oversubscribe them and may change summation
  order);
- ``dask``: a Dask distributed cluster, either an existing scheduler (``tcp://HOST:PORT``) or a
  :class:`distributed.LocalCluster` of N single-threaded workers, used through
  ``Client.get_executor()`` (the concurrent.futures interface of Dask). Install with
  ``pip install bridgecheck[dask]``. Workers of a remote cluster need the same bridgecheck
  version installed; they do not need to see the inventory or the output folder (tasks carry
  the validated project and return the outputs' bytes, which the client writes).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

from bridgecheck.errors import BridgecheckError, InputError

__all__ = [
    "BLAS_THREAD_VARS",
    "ExecutorSpec",
    "SerialExecutor",
    "dask_available",
    "open_executor",
    "pinned_blas_env",
]

#: Environment variables read by OpenBLAS, MKL, BLIS, Apple Accelerate, numexpr and OpenMP at
#: start-up. Set to 1 in workers (architecture guide §9.7).
BLAS_THREAD_VARS: tuple[str, ...] = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)

_ENV_LOCK = threading.Lock()


class SerialExecutor(Executor):
    """Runs every task in the calling thread when it is submitted (tests, debugging, ``--serial``).

    Exceptions are stored in the returned future, as a pool would do.
    """

    def __init__(self) -> None:
        self._shutdown = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        if self._shutdown:
            raise RuntimeError("cannot submit after shutdown")
        fut: Future[Any] = Future()
        fut.set_running_or_notify_cancel()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            if isinstance(exc, (KeyboardInterrupt, SystemExit)):
                raise
            fut.set_exception(exc)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shutdown = True


def _pin_blas_threads() -> None:
    """Worker initializer: one BLAS/OpenMP thread per worker process.

    With the ``spawn`` start method the variables are already in the worker's environment at
    interpreter start (see :func:`pinned_blas_env`), before numpy loads its BLAS; setting them
    again here is a guard for libraries loaded later.
    """
    for name in BLAS_THREAD_VARS:
        os.environ[name] = "1"


@contextlib.contextmanager
def pinned_blas_env() -> Iterator[None]:
    """Set the BLAS thread variables to 1 in this process's environment while workers start.

    Child processes (spawned pool workers, Dask nannies) inherit them; the calling process's own
    BLAS, already loaded, is not affected. Restored on exit.
    """
    with _ENV_LOCK:
        saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARS}
        for k in BLAS_THREAD_VARS:
            os.environ[k] = "1"
    try:
        yield
    finally:
        with _ENV_LOCK:
            for k, val in saved.items():
                if val is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = val


def local_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A spawn-based process pool with BLAS threads pinned to 1 (call inside pinned_blas_env)."""
    n = workers or (os.cpu_count() or 1)
    return ProcessPoolExecutor(
        max_workers=n,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_pin_blas_threads,
    )


def dask_available() -> tuple[bool, str]:
    """(True, "") when dask.distributed imports, else (False, the reason)."""
    try:
        import distributed  # noqa: F401
    except Exception as exc:
        return False, f"dask.distributed cannot be imported ({type(exc).__name__}: {exc})"
    return True, ""


@dataclass(frozen=True)
class ExecutorSpec:
    """Which backend to use.

    Attributes:
        kind: ``"process"`` (default), ``"serial"`` or ``"dask"``.
        workers: process-pool size (None → every core) or LocalCluster size for Dask.
        scheduler: address of an existing Dask scheduler (``tcp://HOST:PORT``); None with
            ``kind="dask"`` starts a LocalCluster of ``workers`` single-threaded workers.
        dask_processes: LocalCluster workers are processes (True) or threads of this process.
    """

    kind: str = "process"
    workers: int | None = None
    scheduler: str | None = None
    dask_processes: bool = True

    def __post_init__(self) -> None:
        if self.kind not in ("process", "serial", "dask"):
            raise InputError("executor", self.kind, "'process', 'serial' or 'dask'")
        if self.workers is not None and (
            isinstance(self.workers, bool)
            or not isinstance(self.workers, int)
            or not 1 <= self.workers <= 1024
        ):
            raise InputError("workers", self.workers, "an integer in [1, 1024]")
        if self.scheduler is not None:
            if self.kind != "dask":
                raise InputError("scheduler", self.scheduler, "only with the dask backend")
            if not isinstance(self.scheduler, str) or "://" not in self.scheduler:
                raise InputError(
                    "--scheduler",
                    self.scheduler,
                    "a Dask scheduler address such as tcp://HOST:8786",
                )

    def describe(self) -> str:
        if self.kind == "serial":
            return "serial"
        if self.kind == "process":
            return f"process pool ({self.workers or os.cpu_count() or 1} workers)"
        if self.scheduler:
            return f"dask scheduler {self.scheduler}"
        mode = "processes" if self.dask_processes else "threads"
        return f"dask LocalCluster ({self.workers or 1} workers, {mode})"


@contextlib.contextmanager
def open_executor(spec: ExecutorSpec | None = None) -> Iterator[Executor]:
    """The executor described by ``spec``; shut down (and the Dask cluster closed) on exit."""
    spec = spec or ExecutorSpec()
    if spec.kind == "serial":
        ex = SerialExecutor()
        try:
            yield ex
        finally:
            ex.shutdown()
        return
    if spec.kind == "process":
        with pinned_blas_env():
            pool = local_pool(spec.workers)
            try:
                yield pool
            except BaseException:
                # Ctrl-C or an error: do not wait for running tasks (their results are lost,
                # finished ones are already written)
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            pool.shutdown(wait=True, cancel_futures=True)
        return
    ok, why = dask_available()
    if not ok:
        raise BridgecheckError(
            f"the dask backend needs the optional extra: pip install bridgecheck[dask] ({why})"
        )
    with _dask_client(spec) as client:
        ex = client.get_executor(pure=False)
        try:
            yield ex
        finally:
            ex.shutdown(wait=False)


@contextlib.contextmanager
def _dask_client(spec: ExecutorSpec) -> Iterator[Any]:
    from distributed import Client, LocalCluster

    if spec.scheduler:
        try:
            client = Client(spec.scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InputError(
                "--scheduler",
                spec.scheduler,
                "a reachable Dask scheduler",
                f"{type(exc).__name__}: {exc}",
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    # Worker settings for numerical batch work (the workers inherit this configuration):
    # - the statistical profiler samples every worker thread each 10 ms: diagnostics we do not
    #   show, paid on every passage;
    # - Dask's default MALLOC_TRIM_THRESHOLD_=65536 makes glibc give memory back to the system
    #   aggressively (and fixes the mmap threshold): every large temporary array of the solvers
    #   is then mmap-ed, page-faulted and unmapped again. Measured on this machine: the same
    #   bridge took ~45 % longer in a worker with it than without it (BENCHMARKS.md, Batch).
    with (
        pinned_blas_env(),
        dask.config.set(
            {
                "distributed.worker.profile.enabled": False,
                "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
            }
        ),
    ):
        cluster = LocalCluster(
            n_workers=spec.workers or 1,
            threads_per_worker=1,
            processes=spec.dask_processes,
            dashboard_address=None,
            silence_logs=40,
        )  # logging.ERROR
        try:
            client = Client(cluster)
            try:
                yield client
            finally:
                client.close()
        finally:
            cluster.close()
