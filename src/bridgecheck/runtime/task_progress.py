"""Progress from inside a running pool task: how far each bridge of a batch has got.

A task on a process pool reports only when it returns; a batch bridge takes seconds, so the
progress line would stand still for each of them. A :class:`TaskProgressChannel` (a pipe of the
pool, :class:`~bridgecheck.runtime.executors.WorkerPool` ``progress_channel=True``) carries
``(key, fraction)`` messages from the workers to the parent:

- in a worker, :func:`report` sends the fraction of its task done (at most every
  :data:`MIN_INTERVAL_S` per key, the first at once); outside a pool worker of such a pool it
  does nothing, so code that reports can run anywhere;
- in the parent, :meth:`TaskProgressChannel.drain` reads what has arrived without waiting and
  keeps the largest fraction per key.

A message is written before the task's result (same process, in order), so a parent that sees a
task finished finds its messages in the pipe. Fractions are estimates (the share of a check's
sweep tasks done), never counted as finished work.
"""

from __future__ import annotations

import math
import time
from multiprocessing.context import BaseContext
from typing import Any

__all__ = ["MIN_INTERVAL_S", "TaskProgressChannel", "install_in_worker", "report"]

#: Least time between two messages of one key [s] (bounds the pipe traffic).
MIN_INTERVAL_S = 0.1


class TaskProgressChannel:
    """One pool's pipe of ``(key, fraction)`` messages (module docstring)."""

    def __init__(self, context: BaseContext) -> None:
        self._queue: Any = context.SimpleQueue()

    def send(self, key: str, fraction: float) -> None:
        self._queue.put((str(key), float(fraction)))

    def drain(self) -> dict[str, float]:
        """Every message that has arrived (none waited for): key → largest fraction."""
        out: dict[str, float] = {}
        while not self._queue.empty():
            key, fraction = self._queue.get()
            if math.isfinite(fraction):
                out[key] = max(out.get(key, 0.0), fraction)
        return out

    def close(self) -> None:
        self._queue.close()


_CHANNEL: TaskProgressChannel | None = None
_LAST_SENT: dict[str, float] = {}


def install_in_worker(channel: TaskProgressChannel | None) -> None:
    """Called by the pool's worker initialiser: this process reports into ``channel``."""
    global _CHANNEL
    _CHANNEL = channel
    _LAST_SENT.clear()


def report(key: str, fraction: float) -> None:
    """``key``'s task is ``fraction`` (0–1) done; a no-op outside a worker with a channel."""
    if _CHANNEL is None:
        return
    now = time.monotonic()
    if now - _LAST_SENT.get(key, -math.inf) < MIN_INTERVAL_S:
        return
    _LAST_SENT[key] = now
    _CHANNEL.send(key, fraction)
