"""A one-line progress bar for long CLI runs.

``progress = make_progress("sweep", quiet=args.quiet)`` returns a callable ``progress(done, total)``
that redraws ``sweep [██████░░░░]  60 % 1200/2000  310/s  ETA 0:03`` on stderr when stderr is a
terminal, and does nothing when it is not (CI logs, pipes) or when ``quiet`` is true. It
throttles redraws (at most one per ``min_interval_s``) and finishes the line when done == total.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["Progress", "make_progress"]


def _fmt_eta(seconds: float) -> str:
    s = round(max(seconds, 0.0))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Callable ``(done, total)`` progress reporter (see module docstring)."""

    def __init__(
        self,
        label: str = "",
        *,
        stream: TextIO | None = None,
        quiet: bool = False,
        width: int = 24,
        min_interval_s: float = 0.1,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = (not quiet) and bool(isatty and isatty())
        self.width = width
        self.min_interval_s = min_interval_s
        self._clock = clock
        self._start: float | None = None
        self._last = -float("inf")
        self._finished = False
        self._last_len = 0

    def line(self, done: int, total: int) -> str:
        """The text of the bar for ``done`` of ``total`` (also used by tests)."""
        now = self._clock()
        if self._start is None:
            self._start = now
        total = max(int(total), 0)
        done = min(max(int(done), 0), total) if total else max(int(done), 0)
        frac = done / total if total else 1.0
        filled = round(frac * self.width)
        bar = "█" * filled + "░" * (self.width - filled)
        elapsed = now - self._start
        rate = done / elapsed if elapsed > 0 else 0.0
        if done >= total:
            tail = f"done in {_fmt_eta(elapsed)}"
        elif rate > 0:
            tail = f"ETA {_fmt_eta((total - done) / rate)}"
        else:
            tail = "ETA –"
        rate_s = f"{rate:.1f}/s" if rate < 100 else f"{rate:.0f}/s"
        head = f"{self.label} " if self.label else ""
        return f"{head}[{bar}] {100 * frac:3.0f} % {done}/{total}  {rate_s}  {tail}"

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or self._finished:
            if self._start is None:
                self._start = self._clock()
            return
        now = self._clock()
        if self._start is None:
            self._start = now
        final = total > 0 and done >= total
        if not final and now - self._last < self.min_interval_s:
            return
        self._last = now
        text = self.line(done, total)
        pad = " " * max(self._last_len - len(text), 0)
        self._last_len = len(text)
        self.stream.write("\r" + text + pad + ("\n" if final else ""))
        self.stream.flush()
        if final:
            self._finished = True


def make_progress(
    label: str = "", *, quiet: bool = False, stream: TextIO | None = None
) -> Progress:
    """A :class:`Progress` writing to stderr (or ``stream``); silent off a TTY or when quiet."""
    return Progress(label, stream=stream, quiet=quiet)
