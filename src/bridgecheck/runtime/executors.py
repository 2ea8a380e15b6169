"""Executors: the one local process pool of every command, a serial executor and Dask.

Every parallel run of bridgecheck goes through a :class:`concurrent.futures.Executor`. Backends
do the same work and give bit-identical results (each task is a pure function of pickled inputs;
floats cross process boundaries exactly through pickle):

- ``serial``: :class:`SerialExecutor`, runs each task in the calling process at ``submit``;
- ``process`` (default): :func:`process_pool`, the local pool shared by ``sweep``, ``check``,
  ``study`` and ``batch``. Every worker runs :func:`_worker_init`, which pins BLAS/OpenMP to one
  thread (one worker per core already uses the cores; nested BLAS threads oversubscribe them),
  leaves Ctrl-C to the parent (SIGINT ignored, SIGTERM default: the parent decides and kills
  the workers, see :mod:`bridgecheck.runtime.interrupts`), makes its temporary files in a folder
  the pool owns and removes, and exits on its own when its parent dies (:class:`_OrphanWatch`).
  Owned pools are opened and stopped through :func:`owned_pool` / :func:`stop_pool`, so what a
  worker does at start and how a pool stops are each written once;
- ``dask``: a Dask distributed cluster, either an existing scheduler (``tcp://HOST:PORT``) or a
  :class:`distributed.LocalCluster` of N single-threaded workers, used through
  ``Client.get_executor()`` (the concurrent.futures interface of Dask). Install with
  ``pip install bridgecheck[dask]``. Workers of a remote cluster need the same bridgecheck
  version installed; they do not need to see the inventory or the output folder (tasks carry
  the validated project and return the outputs' bytes, which the client writes).
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import importlib
import multiprocessing
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bridgecheck.errors import BridgecheckError, InputError
from bridgecheck.model import validate as v
from bridgecheck.runtime import interrupts, task_progress
from bridgecheck.runtime.files import temp_folder
from bridgecheck.runtime.task_progress import TaskProgressChannel

__all__ = [
    "BLAS_THREAD_VARS",
    "ORPHAN_POLL_S",
    "POOL_START_METHOD",
    "ExecutorSpec",
    "SerialExecutor",
    "WorkerPool",
    "blas_threads",
    "dask_available",
    "open_executor",
    "owned_pool",
    "pin_blas_threads",
    "pinned_blas_env",
    "process_pool",
    "stop_pool",
    "use_executor",
]

#: Environment variables read by OpenBLAS, MKL, BLIS, Apple Accelerate, numexpr and OpenMP at
#: start-up. Set to 1 in every pool worker.
BLAS_THREAD_VARS: tuple[str, ...] = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)

#: How pool workers start: ``fork`` on Linux (a worker is ready in milliseconds with the
#: parent's modules already imported; a 2-worker moving-load sweep of 4,510 passages costs
#: about a second more with ``spawn``), ``spawn`` elsewhere (macOS system libraries are not
#: fork-safe; Windows has only ``spawn``).
POOL_START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"

#: How often a pool worker checks that its parent is alive [s]: an orphan exits within this.
ORPHAN_POLL_S = 0.25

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


def _worker_init(
    parent_pid: int | None = None,
    temp_root: str | None = None,
    progress: TaskProgressChannel | None = None,
) -> None:
    """Initializer of every worker of :func:`process_pool`: the one place for per-worker set-up.

    - one BLAS/OpenMP thread (:func:`pin_blas_threads`);
    - SIGINT ignored and SIGTERM at its default: a Ctrl-C reaches the whole process group, and a
      worker that turned it into a KeyboardInterrupt would hand it back to the pool as the task's
      result (``concurrent.futures`` catches every exception of a task) and go on; the parent
      decides, and kills the workers (:mod:`bridgecheck.runtime.interrupts`);
    - temporary files in ``temp_root`` (removed with the pool, also after a kill);
    - exits on its own when ``parent_pid`` dies (:class:`_OrphanWatch`);
    - reports task progress into ``progress`` (:mod:`bridgecheck.runtime.task_progress`).
    """
    pin_blas_threads()
    with contextlib.suppress(ValueError, OSError):  # not the main thread of an exotic host
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if temp_root is not None and os.path.isdir(temp_root):
        tempfile.tempdir = temp_root
    task_progress.install_in_worker(progress)
    if parent_pid is not None:
        _OrphanWatch(parent_pid, temp_root).start()


class _OrphanWatch(threading.Thread):
    """A daemon thread of a pool worker: when the parent process is gone (killed with SIGKILL,
    crashed), remove the pool's temporary folder and end the worker.

    Polls every :data:`ORPHAN_POLL_S` whether this process was re-parented (``os.getppid()`` no
    longer the pool's owner: Linux, macOS, also under a sub-reaper). The ``fork`` and ``spawn``
    workers of :func:`process_pool` are children of the pool's owner, so a worker that starts
    with another parent was orphaned before it got here (under load a worker can start after
    its parent died). Portable, unlike ``prctl(PR_SET_PDEATHSIG)``, which also fires when the
    *thread* that forked the worker ends, although the pool lives on; and unlike ``kill(pid,
    0)``, which takes a dead parent that nobody has reaped yet (a zombie) for a live one.
    """

    def __init__(self, parent_pid: int, temp_root: str | None) -> None:
        super().__init__(name="bridgecheck-orphan-watch", daemon=True)
        self.parent_pid = parent_pid
        self.temp_root = temp_root

    def parent_alive(self) -> bool:
        return os.getppid() == self.parent_pid

    def run(self) -> None:
        while self.parent_alive():
            time.sleep(ORPHAN_POLL_S)
        if self.temp_root:
            shutil.rmtree(self.temp_root, ignore_errors=True)
        os._exit(1)


def pin_blas_threads(threads: int = 1) -> None:
    """Limit this process to ``threads`` BLAS/OpenMP threads.

    Sets :data:`BLAS_THREAD_VARS` (read by libraries loaded later) and calls the thread setter
    of every BLAS/OpenMP library already loaded (a forked worker inherits numpy's OpenBLAS,
    which read the environment when the parent imported numpy).
    """
    for name in BLAS_THREAD_VARS:
        os.environ[name] = str(threads)
    for lib in _thread_libraries():
        lib.set(threads)


def blas_threads() -> dict[str, int]:
    """Threads each loaded BLAS/OpenMP library of this process will use (name → threads)."""
    return {lib.name: lib.get() for lib in _thread_libraries()}


@dataclass(frozen=True)
class _ThreadLibrary:
    name: str
    setter: Any
    getter: Any

    def set(self, threads: int) -> None:
        self.setter(threads)

    def get(self) -> int:
        return int(self.getter())


#: (setter, getter, C type of the argument) of the libraries that run their own thread pool.
_THREAD_API: tuple[tuple[str, str, Any], ...] = (
    ("openblas_set_num_threads", "openblas_get_num_threads", ctypes.c_int),
    ("openblas_set_num_threads64_", "openblas_get_num_threads64_", ctypes.c_int),
    ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads", ctypes.c_int),
    ("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_", ctypes.c_int),
    ("MKL_Set_Num_Threads", "MKL_Get_Max_Threads", ctypes.c_int),
    ("bli_thread_set_num_threads", "bli_thread_get_num_threads", ctypes.c_int64),
    ("omp_set_num_threads", "omp_get_max_threads", ctypes.c_int),
)
_THREAD_LIB_NAME = re.compile(r"(openblas|mkl_rt|libmkl|blis|gomp|libomp|iomp)", re.IGNORECASE)


def _thread_libraries() -> list[_ThreadLibrary]:
    """The loaded shared libraries that expose a thread setter of :data:`_THREAD_API`."""
    found = []
    for path in _loaded_library_paths():
        try:
            lib = ctypes.CDLL(path)  # already loaded: returns the same handle
        except OSError:
            continue
        for set_name, get_name, arg in _THREAD_API:
            setter, getter = getattr(lib, set_name, None), getattr(lib, get_name, None)
            if setter is None or getter is None:
                continue
            setter.argtypes, setter.restype = [arg], None
            getter.argtypes, getter.restype = [], ctypes.c_int
            found.append(_ThreadLibrary(f"{Path(path).name}:{set_name}", setter, getter))
            break
    return found


def _loaded_library_paths() -> list[str]:
    """Paths of loaded BLAS/OpenMP libraries: the memory map on Linux; elsewhere the libraries
    bundled with the imported numpy and scipy wheels (``numpy.libs``, ``numpy/.dylibs``)."""
    maps = Path("/proc/self/maps")
    if maps.is_file():
        paths = {ln.split()[-1] for ln in maps.read_text().splitlines() if "/" in ln}
    else:
        paths = set()
        for pkg in ("numpy", "scipy"):
            file = getattr(sys.modules.get(pkg), "__file__", None)
            if not file:
                continue
            root = Path(file).parent
            for folder in (root / ".dylibs", root.parent / f"{pkg}.libs", root / ".libs"):
                if folder.is_dir():
                    paths.update(str(f) for f in folder.iterdir() if f.is_file())
    return sorted(p for p in paths if _THREAD_LIB_NAME.search(Path(p).name))


@contextlib.contextmanager
def pinned_blas_env() -> Iterator[None]:
    """Set the BLAS thread variables to 1 in this process's environment while workers start.

    For worker processes that bridgecheck does not initialise itself (Dask nannies): they
    inherit the variables. The calling process's own BLAS, already loaded, is not affected.
    Restored on exit.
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


class WorkerPool(ProcessPoolExecutor):
    """The process pool of every command: a :class:`ProcessPoolExecutor` whose workers run
    :func:`_worker_init`, with a temporary folder of its own and :meth:`kill_workers`.

    Registered with :mod:`bridgecheck.runtime.interrupts`, so that a stop kills its workers at
    once. Its temporary folder goes when the pool shuts down with ``wait=True``, when its
    workers are killed, or at exit.
    """

    def __init__(self, max_workers: int, *, progress_channel: bool = False) -> None:
        self.temp_root = temp_folder("bridgecheck-pool-")  # registered with interrupts
        _POOL_ROOTS.add(self.temp_root)
        context = multiprocessing.get_context(POOL_START_METHOD)
        #: The workers' task progress (:mod:`bridgecheck.runtime.task_progress`), or None.
        self.progress_channel = TaskProgressChannel(context) if progress_channel else None
        super().__init__(
            max_workers=max_workers,
            mp_context=context,
            initializer=_worker_init,
            initargs=(os.getpid(), self.temp_root, self.progress_channel),
        )
        interrupts.register_pool(self)

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        fut = super().submit(fn, *args, **kwargs)
        if sys.version_info < (3, 12):
            fut.__class__ = _CancelSafeFuture
        return fut

    def kill_workers(self) -> None:
        """Kill every worker now (SIGKILL): running tasks are lost, pending ones cancelled; the
        pool is then broken and its manager thread ends within milliseconds."""
        procs = dict(getattr(self, "_processes", None) or {})
        for proc in procs.values():
            with contextlib.suppress(Exception):
                proc.kill()
        for proc in procs.values():
            with contextlib.suppress(Exception):
                proc.join(1.0)
        self._remove_temp_root()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        super().shutdown(wait=wait, cancel_futures=cancel_futures)
        interrupts.unregister_pool(self)
        if wait:
            self._remove_temp_root()
            if self.progress_channel is not None:  # every worker has ended: nobody writes
                self.progress_channel.close()

    def _remove_temp_root(self) -> None:
        shutil.rmtree(self.temp_root, ignore_errors=True)
        interrupts.unregister_temp(self.temp_root)
        _POOL_ROOTS.discard(self.temp_root)


class _CancelSafeFuture(Future[Any]):
    """A future whose ``set_exception`` leaves a cancelled future alone.

    Python 3.11's pool manager marks every pending future failed when a worker dies; one that the
    caller has just cancelled (a run stopping) makes it raise InvalidStateError, which ends the
    manager thread with a traceback on stderr. Python 3.12 ignores that case; so does this.
    """

    def set_exception(self, exception: BaseException | None) -> None:
        if self.cancelled():
            return
        super().set_exception(exception)


#: Temporary folders of the pools of this process not yet removed (see :func:`_remove_roots`).
_POOL_ROOTS: set[str] = set()


@atexit.register
def _remove_roots() -> None:
    """At exit (after ``concurrent.futures`` has joined the pools): the folders of pools shut
    down without waiting."""
    for root in list(_POOL_ROOTS):
        shutil.rmtree(root, ignore_errors=True)
    _POOL_ROOTS.clear()


def process_pool(workers: int | None = None, *, progress_channel: bool = False) -> WorkerPool:
    """The local process pool of every command (sweep, check, study, batch).

    ``workers`` processes (None: one per core), started with :data:`POOL_START_METHOD`, each
    initialised by :func:`_worker_init` (one BLAS/OpenMP thread, Ctrl-C left to the parent, exit
    when the parent dies). The caller owns the pool: use :func:`owned_pool` (or
    :func:`stop_pool`) to shut it down. ``progress_channel``: the workers can report how far
    their task has got (:attr:`WorkerPool.progress_channel`).
    """
    if workers is None:
        n = os.cpu_count() or 1
    else:
        n = v.integer("workers", workers, 1, 1024)
    return WorkerPool(n, progress_channel=progress_channel)


def stop_pool(pool: Executor, *, interrupted: bool = False, kill: bool = False) -> None:
    """Shut down a pool the caller owns; pending tasks are cancelled.

    Normally the running tasks finish first. ``interrupted`` (an error in the caller): return at
    once, the results of running tasks are lost. ``kill`` (Ctrl-C, SIGTERM): also kill the
    workers (:meth:`WorkerPool.kill_workers`), so that nothing — not the interpreter's exit,
    which joins every pool — waits for their running tasks.
    """
    if kill and isinstance(pool, WorkerPool):
        pool.kill_workers()
    pool.shutdown(wait=not (interrupted or kill), cancel_futures=True)


@contextlib.contextmanager
def owned_pool(
    workers: int | None = None, *, progress_channel: bool = False
) -> Iterator[WorkerPool]:
    """:func:`process_pool`, stopped on exit (at once when the block raises; its workers killed
    when the block is interrupted)."""
    pool = process_pool(workers, progress_channel=progress_channel)
    try:
        yield pool
    except (KeyboardInterrupt, SystemExit):
        stop_pool(pool, kill=True)
        raise
    except BaseException:
        stop_pool(pool, interrupted=True)
        raise
    stop_pool(pool)


def use_executor(
    executor: Executor | str | None, workers: int | None = None
) -> contextlib.AbstractContextManager[Executor | str]:
    """``executor`` unchanged (the caller's: not shut down), or an :func:`owned_pool` for None."""
    if executor is None:
        return owned_pool(workers)
    return contextlib.nullcontext(executor)


def dask_available() -> tuple[bool, str]:
    """(True, "") when dask.distributed imports, else (False, the reason)."""
    try:
        importlib.import_module("distributed")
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
        with owned_pool(spec.workers) as pool:
            yield pool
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
    # - the workers' scratch space ("dask-scratch-space" with its lock files) goes in a folder of
    #   this run, removed afterwards and by a stop (Dask's default keeps it in the temp folder);
    #   a worker closing after a stop removed it would log an ERROR line about it: the workers
    #   import bridgecheck.runtime.dask_worker (quiets that one logger), and so does this process.
    from bridgecheck.runtime import dask_worker

    scratch = temp_folder("bridgecheck-dask-")  # registered with interrupts
    with (
        pinned_blas_env(),
        dask.config.set(
            {
                "distributed.worker.profile.enabled": False,
                "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                "distributed.worker.preload": [dask_worker.__name__],
                "temporary-directory": scratch,
            }
        ),
        _removed_after(scratch),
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


@contextlib.contextmanager
def _removed_after(folder: str) -> Iterator[None]:
    try:
        yield
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        interrupts.unregister_temp(folder)
