"""The ``bridgecheck`` command line.

Every command has ``--help``. Bad input prints one line ``bridgecheck: error: <field>: got <value>;
allowed: <what>`` on stderr and exits with status 2 — never a traceback.
Exit status: 0 success (all checks pass), 1 a check failed, 2 bad input; 130 / 143 stopped by
SIGINT (Ctrl-C) / SIGTERM — within a second, without partial outputs or temporary files, with one
line on stderr (:mod:`bridgecheck.runtime.interrupts`).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from bridgecheck import __version__
from bridgecheck.errors import BridgecheckError
from bridgecheck.runtime import interrupts

#: The command modules, in the order ``--help`` lists them: one module per command, each with
#: ``register(subparsers)``, which adds its parser and sets ``func`` (the function that runs the
#: command and returns the exit status) with ``set_defaults``.
COMMAND_MODULES: tuple[str, ...] = (
    "bridgecheck.cli.trains",
    "bridgecheck.cli.resonance",
    "bridgecheck.cli.modes",
    "bridgecheck.cli.sweep",
    "bridgecheck.cli.check",
    "bridgecheck.cli.rules",
    "bridgecheck.cli.study",
    "bridgecheck.cli.batch",
    "bridgecheck.cli.irregularity",
)


class _Parser(argparse.ArgumentParser):
    """argparse with exit status 2 and a single line on bad arguments."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bridgecheck",
        description="Train-induced vibration checks of simply supported railway bridges.",
    )
    parser.add_argument("--version", action="version", version=f"bridgecheck {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command and return its exit status.

    Signals are taken over for the whole run, imports and parsing included. ``argv`` None means
    this is the program itself (the ``bridgecheck`` script, ``python -m bridgecheck.cli``): after a
    stop it ends the process at once (:func:`bridgecheck.runtime.interrupts.exit_process`)
    instead of waiting for threads that have nothing left to do, and at the latest
    :data:`~bridgecheck.runtime.interrupts.HARD_STOP_AFTER_S` after the signal. Called with
    ``argv`` from Python, it returns the status and leaves the process to its caller.
    """
    interrupts.install(hard_stop=argv is None)
    try:
        try:
            return _run(argv)
        except KeyboardInterrupt as exc:
            status = _stopped(exc)
            if argv is None:
                interrupts.exit_process(status)
            return status
    finally:
        interrupts.uninstall()


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Any = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    try:
        return int(func(args) or 0)
    except BridgecheckError as exc:
        print(f"bridgecheck: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


def _stopped(exc: KeyboardInterrupt) -> int:
    """A stop reached the top: partial outputs and temporary files go, one line, 130 / 143."""
    signum = exc.signum if isinstance(exc, interrupts.Interrupted) else None
    signum = signum or interrupts.requested() or int(signal.SIGINT)
    interrupts.clean_up()
    interrupts.print_stop_line(signum)
    interrupts.finished()
    return interrupts.EXIT_STATUS.get(signum, 130)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
