"""The command line imports only what a command needs (start-up: benchmarks/bench_startup.py).

Before: building the parser imported pandas, numpy and the solvers (every command module imported
its heavy dependencies at the top), so ``bridgecheck trains list`` took about 1 s.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bridgecheck.cli.sweep import MODEL_CHOICES
from bridgecheck.solvers.base import MODELS

HEAVY = ("numpy", "pandas", "scipy", "matplotlib", "weasyprint", "numba", "jinja2", "distributed")


def _loaded_after(code: str) -> list[str]:
    """Top-level packages of HEAVY imported by ``code`` in a fresh interpreter."""
    probe = (
        f"{code}\nimport json, sys\n"
        f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True
    ).stdout
    return list(json.loads(out.strip().splitlines()[-1]))


def test_building_the_parser_imports_nothing_heavy() -> None:
    assert _loaded_after("from bridgecheck.cli.app import build_parser; build_parser()") == []


@pytest.mark.parametrize(
    ("argv", "allowed"),
    [
        (["trains", "list"], ["numpy"]),  # trains are built: numpy only
        (["resonance", "--frequency", "4.898", "--spacing", "26.3"], ["numpy"]),
        (["batch", "--help"], []),
    ],
)
def test_a_light_command_imports_only_what_it_needs(argv: list[str], allowed: list[str]) -> None:
    code = (
        "import contextlib, io\nfrom bridgecheck.cli.app import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        main({argv!r})\n"
        "    except SystemExit:\n"
        "        pass"
    )
    assert _loaded_after(code) == allowed


def test_the_model_choices_of_sweep_are_the_solvers_models() -> None:
    assert MODEL_CHOICES == MODELS
