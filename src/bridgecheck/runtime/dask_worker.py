"""Imported by every worker of a Dask LocalCluster that bridgecheck starts
(``distributed.worker.preload``, :func:`bridgecheck.runtime.executors.open_executor`).

A stop removes the run's scratch folder at once (:mod:`bridgecheck.runtime.interrupts`), while
Dask's worker processes end on their own a moment later; a worker that closes after its folder
is gone cannot remove it and Dask logs that as an ERROR line on the terminal, after the one stop
line. The folder is gone, which is what the stop wanted: this quiets that one logger
(``distributed.diskutils``, the scratch-space bookkeeping) in the worker, nothing else.
"""

from __future__ import annotations

import logging

#: The logger of Dask's scratch-space bookkeeping, and the level it is set to in the workers.
SCRATCH_LOGGER = "distributed.diskutils"
SCRATCH_LOG_LEVEL = logging.CRITICAL

logging.getLogger(SCRATCH_LOGGER).setLevel(SCRATCH_LOG_LEVEL)


def dask_setup(worker: object) -> None:
    """Dask's preload hook (nothing to do per worker beyond the import)."""
