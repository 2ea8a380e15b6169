"""Where the data folders ``standards/`` and ``templates/`` are.

Order: the environment overrides ``BRIDGECHECK_STANDARDS_PATH`` / ``BRIDGECHECK_TEMPLATES_PATH``;
then the copies inside an installed wheel (``bridgecheck/_data/...``, put there by hatchling's
force-include); then the source checkout root (editable installs, where the package resolves to
``src/bridgecheck`` and the wheel's ``_data`` does not exist).
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from bridgecheck.errors import StandardDataError

_PKG = Path(__file__).resolve().parents[1]  # the bridgecheck package folder


@cache
def data_dir(name: str) -> Path:
    """Absolute path of the ``standards`` or ``templates`` folder."""
    env = os.environ.get(f"BRIDGECHECK_{name.upper()}_PATH")
    candidates = ([Path(env)] if env else []) + [_PKG / "_data" / name, _PKG.parents[1] / name]
    for c in candidates:
        if c.is_dir():
            return c
    raise StandardDataError(
        f"cannot find the '{name}' folder; looked in: " + ", ".join(str(c) for c in candidates)
    )


def standards_dir() -> Path:
    return data_dir("standards")


def templates_dir() -> Path:
    return data_dir("templates")
