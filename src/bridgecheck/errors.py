"""One error hierarchy for bridgecheck.

Every error a user can cause derives from :class:`BridgecheckError`. The CLI turns any of them
into one line on stderr and exit status 2; the Python API lets them propagate.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BridgecheckError",
    "InputError",
    "RulePackError",
    "SolverError",
    "StandardDataError",
]


class BridgecheckError(Exception):
    """Root of every error raised on purpose by bridgecheck."""


class InputError(BridgecheckError, ValueError):
    """Bad user input: names the field, the value given and what is allowed.

    Example message: ``bridge.span_m: got -32.0; allowed: a finite number > 0 (metres)``.
    """

    def __init__(self, field: str, value: Any, allowed: str, hint: str | None = None) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        self.hint = hint
        msg = f"{field}: got {value!r}; allowed: {allowed}"
        if hint:
            msg += f" ({hint})"
        super().__init__(msg)

    def __reduce__(self) -> tuple[type[InputError], tuple[str, Any, str, str | None]]:
        # picklable with its four fields, so an error raised in a process-pool worker reaches
        # the parent as itself (the default reduce passes only the message to __init__, and
        # the failed unpickling broke the whole pool)
        return (type(self), (self.field, self.value, self.allowed, self.hint))


class StandardDataError(BridgecheckError):
    """A file under ``standards/`` (or a third-party pack's data) is missing, malformed or
    inconsistent."""


class RulePackError(BridgecheckError):
    """A rule pack could not be loaded or registered (names the distribution and entry point)."""


class SolverError(BridgecheckError):
    """A solve failed, diverged or was asked for settings it cannot honour."""
