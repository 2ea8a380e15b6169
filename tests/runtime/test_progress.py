"""The CLI progress bar: one line on a TTY, silent otherwise."""

from __future__ import annotations

import io

from bridgecheck.runtime.progress import Progress, make_progress


class _TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_bar_shows_fraction_rate_and_eta_on_a_tty():
    out, clock = _TTY(), _Clock()
    p = Progress("sweep", stream=out, clock=clock, width=10, min_interval_s=0.0)
    p(0, 100)
    clock.t = 10.0
    p(50, 100)  # 50 tasks in 10 s → 5.0/s, 50 left → ETA 10 s
    last = out.getvalue().split("\r")[-1]
    assert "sweep [█████░░░░░]" in last
    assert " 50 %" in last and "50/100" in last and "5.0/s" in last and "ETA 0:10" in last
    clock.t = 20.0
    p(100, 100)
    text = out.getvalue()
    assert text.endswith("\n") and "done in 0:20" in text
    assert text.count("\n") == 1  # a single line, redrawn with \r


def test_silent_when_not_a_tty_or_quiet():
    plain = io.StringIO()  # isatty() is False
    p = make_progress("x", stream=plain)
    p(1, 2)
    p(2, 2)
    assert plain.getvalue() == ""
    tty = _TTY()
    q = make_progress("x", stream=tty, quiet=True)
    q(2, 2)
    assert tty.getvalue() == ""


def test_redraws_are_throttled_but_the_last_one_is_always_shown():
    out, clock = _TTY(), _Clock()
    p = Progress(stream=out, clock=clock, min_interval_s=1.0)
    for k in range(1, 100):
        clock.t = k * 0.01  # 99 updates within one second
        p(k, 100)
    assert out.getvalue().count("\r") == 1  # only the first drew
    clock.t = 1.0
    p(100, 100)
    assert out.getvalue().count("\r") == 2 and "100/100" in out.getvalue()
