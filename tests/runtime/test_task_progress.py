"""The pool's task-progress channel: messages from workers, drained without waiting."""

from __future__ import annotations

import multiprocessing

from bridgecheck.runtime import task_progress
from bridgecheck.runtime.executors import owned_pool, process_pool


def _report_steps(key: str, n: int) -> int:
    for k in range(1, n + 1):
        task_progress.report(key, k / n)
    return n


def test_report_outside_a_worker_does_nothing() -> None:
    task_progress.report("x", 0.5)  # no channel installed in this process: no error, no effect


def test_drain_keeps_the_largest_fraction_per_key_and_never_waits() -> None:
    ch = task_progress.TaskProgressChannel(multiprocessing.get_context())
    assert ch.drain() == {}
    for key, f in (("a", 0.2), ("b", 0.7), ("a", 0.6), ("a", 0.4), ("b", float("nan"))):
        ch.send(key, f)
    assert ch.drain() == {"a": 0.6, "b": 0.7}
    assert ch.drain() == {}
    ch.close()


def test_a_worker_reports_before_its_result_and_is_throttled() -> None:
    """The first report of a key goes at once (written before the task's result, so the
    parent finds it when the future is done); the following ones at most every
    MIN_INTERVAL_S."""
    with owned_pool(1, progress_channel=True) as pool:
        channel = pool.progress_channel
        assert channel is not None
        assert pool.submit(_report_steps, "bridge-1", 1000).result() == 1000
        got = channel.drain()
    assert set(got) == {"bridge-1"} and 0.0 < got["bridge-1"] <= 1.0


def test_a_pool_without_a_channel_has_none() -> None:
    pool = process_pool(1)
    try:
        assert pool.progress_channel is None
        assert pool.submit(_report_steps, "k", 3).result() == 3  # report is a no-op there
    finally:
        pool.shutdown()
